"""Rules read off sampled signals, shared by every layer that measures a response.

:func:`settling_time` is the one settling rule of the package: the run metrics
(:mod:`flexarm.analysis.metrics`), the actuator-limit bound (:mod:`flexarm.analysis.bounds`) and the
free-decay calibration of the plant (:mod:`flexarm.plant.damping`) all read it.  It sits at the
bottom layer, next to :mod:`flexarm.linear`, because the plant, below the analysis, needs it.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ConfigError

__all__ = ["settling_time"]


def settling_time(t: np.ndarray, deviation: np.ndarray, bound: float, hold_fraction: float = 0.0) -> float:
    """Time [s] after which ``|deviation| < bound`` for good; ``inf`` if it never settles.

    The returned time is the first sample after the last one at or beyond ``bound``
    (``t[0]`` when none is); a NaN (diverged) sample counts as beyond.  With ``hold_fraction > 0``
    the signal must also stay inside the band for at least that share of the record at its end
    (``t[-1] - t_s >= hold_fraction (t[-1] - t[0])``) and for at least as long as any earlier stay
    inside it that ended in a new excursion (the quiet start before the first one aside), else it has
    not settled (``inf``): a record that only just re-entered the band at its end says nothing about
    staying there.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s], ``(P,)``.
    deviation : numpy.ndarray
        The signal at ``t``, ``(P,)``, in the unit of ``bound``.
    bound : float
        > 0.
    hold_fraction : float
        In ``[0, 1)``: the share of the record the signal must end inside the band [-] (default 0).
    """
    t = np.asarray(t, dtype=float)
    d = np.abs(np.asarray(deviation, dtype=float))
    if t.shape != d.shape or t.ndim != 1 or len(t) == 0:
        raise ConfigError("deviation", d.shape, f"the shape of t {t.shape}")
    if not bound > 0.0:
        raise ConfigError("bound", bound, "a bound > 0")
    if not 0.0 <= hold_fraction < 1.0:
        raise ConfigError("hold_fraction", hold_fraction, "a share in [0, 1)")
    beyond = np.nonzero(~(d < bound))[0]
    if len(beyond) == 0:
        return float(t[0])
    if beyond[-1] == len(t) - 1:
        return math.inf
    ts = float(t[beyond[-1] + 1])
    if hold_fraction > 0.0:
        held = t[-1] - ts
        if held < hold_fraction * (t[-1] - t[0]):
            return math.inf
        gaps = np.diff(beyond)                       # stays inside between two excursions: index gaps > 1
        inside = np.nonzero(gaps > 1)[0]
        if len(inside) and held < float(np.max(t[beyond[inside + 1]] - t[beyond[inside] + 1])):
            return math.inf
    return ts
