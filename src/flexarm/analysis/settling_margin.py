"""How close a settling time was: the margin beside each below-N-deg time.

A settling time ``t_s`` (the first sample after the last one with ``|d| >= bound``,
:func:`flexarm.analysis.metrics.settling_time`) jumps by a whole vibration period when one peak
crosses the band: a peak of 1.003 deg counts, one of 0.999 deg does not.  Three numbers say how
close it was:

- ``last_peak_ratio``: the largest ``|d|`` of the last excursion beyond the band (the one that
  decides ``t_s``) over ``bound``; 1.003 says that the time rests on a 0.3 % overshoot;
- ``after_ratio``: the largest peak of ``|d|`` after ``t_s`` (after the descent from the last
  excursion) over ``bound``; 0.99 says that a 1 % larger signal would have moved ``t_s`` to that
  later peak;
- ``envelope_time``: where the decaying envelope of the peaks crosses ``bound``.  The envelope
  joins the "record" peaks (each larger than every peak after it) by straight lines in
  ``log |d|``, as an exponential decay between them; its crossing moves continuously with the
  signal, whereas ``t_s`` jumps.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import ConfigError
from .metrics import HOLD_FRACTION, settling_time

__all__ = ["SettlingMargin", "settling_margin", "tip_settling_margins"]


@dataclass(frozen=True)
class SettlingMargin:
    """See the module text; times [s], ratios [-].

    Attributes
    ----------
    bound : float
        In the unit of the deviation.
    settle_time : float
        ``inf`` when the signal is beyond the bound at the end or has been inside it for less than
        :data:`flexarm.analysis.metrics.HOLD_FRACTION` of the record at its end (the run metrics' rule).
    last_peak_ratio : float
        NaN when the signal never reached the bound.
    after_ratio : float
        NaN when it never settles.
    envelope_time : float
        ``t[0]`` when no peak reaches the bound, ``inf`` when it never settles.
    """

    bound: float
    settle_time: float
    last_peak_ratio: float
    after_ratio: float
    envelope_time: float

    def as_dict(self) -> dict:
        return asdict(self)


def _record_peaks(t: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Local maxima of ``d`` that are larger than everything after them (times, values)."""
    inner = np.nonzero((d[1:-1] >= d[:-2]) & (d[1:-1] > d[2:]))[0] + 1
    idx = np.concatenate([[0], inner, [len(d) - 1]]) if len(d) > 2 else np.arange(len(d))
    later_max = np.maximum.accumulate(d[::-1])[::-1]             # max of d[i:]
    after = np.concatenate([later_max[1:], [-np.inf]])           # max of d[i+1:]
    keep = idx[d[idx] > after[idx]]
    return t[keep], d[keep]


def settling_margin(t, deviation, bound: float) -> SettlingMargin:
    """The settling time of ``|deviation| < bound`` and how close it was (see the module text).

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    deviation : numpy.ndarray
        The signal (a NaN counts as beyond the bound).
    bound : float
        > 0, in the signal's unit.
    """
    t = np.asarray(t, dtype=float)
    d = np.abs(np.asarray(deviation, dtype=float))
    ts = settling_time(t, d, bound, HOLD_FRACTION)   # validates shapes and bound
    d = np.where(np.isfinite(d), d, np.inf)
    beyond = np.nonzero(d >= bound)[0]
    if math.isinf(ts):
        # beyond the band at the end, or back inside for less than HOLD_FRACTION of the run: the ratio
        # is that of the last excursion (of the last sample when it is still beyond)
        if len(beyond) and beyond[-1] < len(d) - 1:
            last, start = beyond[-1], beyond[-1]
            while start > 0 and d[start - 1] >= bound:
                start -= 1
            return SettlingMargin(bound, ts, float(np.max(d[start:last + 1]) / bound), math.nan, math.inf)
        return SettlingMargin(bound, ts, float(d[-1] / bound), math.nan, math.inf)
    if len(beyond) == 0:
        return SettlingMargin(bound, ts, math.nan, float(np.max(d) / bound) if len(d) else math.nan, float(t[0]))
    last = beyond[-1]
    start = last
    while start > 0 and d[start - 1] >= bound:
        start -= 1
    last_peak = float(np.max(d[start:last + 1]))
    j = last + 1                                     # the descent from that excursion is not a peak after it
    while j + 1 < len(d) and d[j + 1] <= d[j]:
        j += 1
    after = float(np.max(d[j:]))
    tp, vp = _record_peaks(t, d)
    i = int(np.nonzero(vp >= bound)[0][-1])
    if i + 1 >= len(tp) or not np.isfinite(vp[i]):
        t_env = float(t[last + 1])
    else:
        t0, t1 = tp[i], tp[i + 1]
        v0, v1 = vp[i], max(vp[i + 1], 1e-300)
        share = math.log(v0 / bound) / math.log(v0 / v1) if v0 > v1 else 0.0
        t_env = float(t0 + share * (t1 - t0))
    return SettlingMargin(bound, ts, last_peak / bound, after / bound, t_env)


def tip_settling_margins(result, bounds_deg=(3.0, 1.0)) -> dict:
    """``{bound_deg: SettlingMargin}`` of a :class:`flexarm.sim.SimulationResult`'s tip-angle
    deviation (in degrees), for the bounds of :func:`flexarm.analysis.metrics.run_metrics`."""
    if not all(b > 0 for b in bounds_deg):
        raise ConfigError("bounds_deg", bounds_deg, "bounds > 0 deg")
    tip = np.degrees(result["dtheta_tip"])
    return {float(b): settling_margin(result.t, tip, float(b)) for b in bounds_deg}
