"""Input shapers: impulse sequences that cancel a mode's vibration (Singer and Seering; Singhose).

A shaper is ``sum_i A_i delta(t - t_i)`` with ``sum A_i = 1``; a command convolved with it moves
the same distance and, for the mode it is designed on (undamped frequency ``omega`` [rad/s],
damping ratio ``zeta``), leaves the residual vibration :func:`residual_vibration` (the ratio of the
shaped to the unshaped command's vibration amplitude after the last impulse):

- ``zv``: two impulses half a damped period apart, zero vibration at the design mode;
- ``zvd``: three impulses over one period, zero vibration *and* zero slope at the design mode
  (robust to a frequency error of about +-20 %);
- ``ei``: the extra-insensitive shaper, three impulses over one period, the vibration held at
  ``tolerance`` (5 %) at the design mode with its maximum there, so that it stays below
  ``tolerance`` over a band about twice as wide as ZVD's.  The amplitudes are Singhose's undamped
  closed form ``((1+V)/4, (1-V)/2, (1+V)/4)`` with the damping factor ``K`` applied per impulse
  as in ZVD (exact for ``zeta = 0``, an approximation for light damping).

``K = exp(-zeta pi / sqrt(1 - zeta^2))``, the damped period ``Td = 2 pi / (omega sqrt(1 - zeta^2))``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = ["Shaper", "SHAPERS", "design_shaper", "residual_vibration"]

SHAPERS = ("zv", "zvd", "ei")


@dataclass(frozen=True)
class Shaper:
    """An impulse sequence.

    Attributes
    ----------
    name : str
    amplitudes : numpy.ndarray
        ``(m,)`` [-], summing to 1.
    times : numpy.ndarray
        ``(m,)`` [s], from 0, increasing.
    omega : float
        Design mode's undamped frequency [rad/s].
    zeta : float
        Its damping ratio [-].
    """

    name: str
    amplitudes: np.ndarray
    times: np.ndarray
    omega: float
    zeta: float

    @property
    def duration(self) -> float:
        """Time of the last impulse [s] (the delay the shaper adds to a move)."""
        return float(self.times[-1])

    def apply(self, signal, t) -> np.ndarray:
        """``sum_i A_i signal(t - t_i)`` for a callable ``signal(t) -> array`` (last axis time)."""
        t = np.asarray(t, dtype=float)
        return sum(a * np.asarray(signal(t - ti)) for a, ti in zip(self.amplitudes, self.times))


def design_shaper(name: str, omega: float, zeta: float = 0.0, tolerance: float = 0.05) -> Shaper:
    """The shaper ``name`` (:data:`SHAPERS`) for the mode ``omega`` [rad/s], ``zeta`` [-].

    Parameters
    ----------
    tolerance : float
        The EI shaper's vibration at the design mode [-] (Singhose's ``V``; 0.05 by default).
    """
    if name not in SHAPERS:
        raise ConfigError("shaper", name, f"one of {', '.join(SHAPERS)}")
    if not (math.isfinite(omega) and omega > 0.0):
        raise ConfigError("shaper omega", omega, "a mode frequency > 0 rad/s")
    if not (math.isfinite(zeta) and 0.0 <= zeta < 1.0):
        raise ConfigError("shaper zeta", zeta, "a damping ratio in [0, 1)")
    if not (0.0 < tolerance < 1.0):
        raise ConfigError("shaper tolerance", tolerance, "a vibration ratio in (0, 1)")
    root = math.sqrt(1.0 - zeta ** 2)
    K = math.exp(-zeta * math.pi / root)
    half = math.pi / (omega * root)
    if name == "zv":
        A = np.array([1.0, K])
        times = np.array([0.0, half])
    elif name == "zvd":
        A = np.array([1.0, 2.0 * K, K ** 2])
        times = np.array([0.0, half, 2.0 * half])
    else:
        V = tolerance
        A = np.array([(1.0 + V) / 4.0, (1.0 - V) / 2.0 * K, (1.0 + V) / 4.0 * K ** 2])
        times = np.array([0.0, half, 2.0 * half])
    return Shaper(name, A / A.sum(), times, float(omega), float(zeta))


def residual_vibration(shaper: Shaper, omega, zeta: float = 0.0) -> np.ndarray:
    """The shaper's residual vibration ratio [-] on a mode ``omega`` [rad/s] (array), ``zeta`` [-]:
    ``exp(-zeta w t_N) |sum_i A_i exp((zeta w + i wd) t_i)|`` with ``wd = w sqrt(1 - zeta^2)``."""
    w = np.asarray(omega, dtype=float)[..., None]
    wd = w * math.sqrt(1.0 - zeta ** 2)
    terms = shaper.amplitudes * np.exp(zeta * w * shaper.times) * np.exp(1j * wd * shaper.times)
    return np.exp(-zeta * w[..., 0] * shaper.duration) * np.abs(terms.sum(axis=-1))
