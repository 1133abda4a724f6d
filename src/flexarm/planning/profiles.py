"""Rest-to-rest transitions of one scalar from 0 to 1 in a time ``T``, and their derivatives.

Two kinds, both sampled at given times with the derivatives the planner needs:

- :func:`polynomial_transition`: ``phi(s)``, ``s = t/T``, the polynomial of degree ``2r+1`` with
  ``phi(0) = 0``, ``phi(1) = 1`` and its derivatives ``1..r`` zero at both ends (the "smoothstep"
  of order ``r``)::

      phi(s) = s^(r+1) sum_{k=0..r} C(r+k, k) (1-s)^k

  so ``d^j/dt^j phi(t/T) = phi^(j)(s) / T^j`` is continuous everywhere for ``j <= r``.  A flat
  output of a model of ``n`` coordinates needs ``r >= 2n`` (the input holds ``F^(2n)``; ``r = 2n+1``
  also makes the input's rate continuous).
- :func:`trapezoid_transition`: constant speed with constant-acceleration ramps (what an
  operator's joystick gives), ``ramp_fraction`` of ``T`` accelerating and as much braking; its
  speed is continuous, its acceleration jumps.
- :func:`cruise_transition`: a constant speed between two smooth ramps of ``ramp`` [s] each,
  ``phi'(t) = [p(t/ramp) - p((t - T + ramp)/ramp)] / (T - ramp)`` with ``p`` the smoothstep of
  order ``r - 1``, so that ``phi``'s derivatives ``1..r`` vanish at both ends as the polynomial's do,
  and its peak speed is ``1/(T - ramp)`` (``1.0`` times the mean when ``ramp -> 0``, against the
  degree-15 polynomial's 3.1): the shape for a move whose speed is limited.

Values outside ``[0, T]`` are held (0 before, 1 after, derivatives 0).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = ["Transition", "polynomial_transition", "trapezoid_transition", "cruise_transition"]


@dataclass(frozen=True)
class Transition:
    """A transition ``0 -> 1`` sampled: ``derivatives[j]`` is its ``j``-th time derivative.

    Attributes
    ----------
    t : numpy.ndarray
        ``(m,)`` sample times [s].
    derivatives : numpy.ndarray
        ``(order+1, m)``: the value [-] and its time derivatives [1/s^j].
    duration : float
        ``T`` [s].
    kind : str
    """

    t: np.ndarray
    derivatives: np.ndarray
    duration: float
    kind: str

    @property
    def order(self) -> int:
        """The highest derivative held."""
        return int(self.derivatives.shape[0] - 1)


def _check(t, duration: float) -> np.ndarray:
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0.0):
        raise ConfigError("time", duration, "a move time > 0 s")
    t = np.asarray(t, dtype=float).reshape(-1)
    if not np.all(np.isfinite(t)):
        raise ConfigError("t", "non-finite", "finite sample times [s]")
    return t


@functools.lru_cache(maxsize=32)
def smoothstep_polynomial(r: int) -> np.polynomial.Polynomial:
    """``phi(s) = s^(r+1) sum_k C(r+k, k) (1-s)^k`` (degree ``2r+1``) as a numpy polynomial in ``s``."""
    if not (isinstance(r, int) and r >= 1):
        raise ConfigError("smoothness", r, "an integer >= 1 (derivatives zero at both ends)")
    P = np.polynomial.Polynomial
    s, one_minus = P([0.0, 1.0]), P([1.0, -1.0])
    total = P([0.0])
    for k in range(r + 1):
        total = total + math.comb(r + k, k) * one_minus ** k
    return s ** (r + 1) * total


def polynomial_transition(t, duration: float, smoothness: int, order: int | None = None) -> Transition:
    """The polynomial rest-to-rest transition (module text) and its derivatives ``0..order``.

    Parameters
    ----------
    t : array_like
        Sample times [s].
    duration : float
        ``T`` [s].
    smoothness : int
        ``r``: derivatives ``1..r`` vanish at ``t = 0`` and ``t = T``.
    order : int, optional
        Highest derivative returned (default ``r``).
    """
    t = _check(t, duration)
    order = smoothness if order is None else int(order)
    poly = smoothstep_polynomial(smoothness)
    s = np.clip(t / duration, 0.0, 1.0)
    # phi(s) = 1 - phi(1 - s): evaluate near s = 0 only, where the power basis does not cancel
    late = s > 0.5
    sm = np.where(late, 1.0 - s, s)
    inside = (t > 0.0) & (t < duration)
    out = np.zeros((order + 1, t.size))
    p = poly
    for j in range(order + 1):
        vals = p(sm)
        if j == 0:
            out[0] = np.where(late, 1.0 - vals, vals)
        else:
            vals = np.where(late, (-1.0) ** (j + 1) * vals, vals) / duration ** j
            out[j] = np.where(inside, vals, 0.0)
        p = p.deriv()
    out[0] = np.where(t <= 0.0, 0.0, np.where(t >= duration, 1.0, out[0]))
    return Transition(t, out, float(duration), f"polynomial r={smoothness}")


def trapezoid_transition(t, duration: float, ramp_fraction: float = 0.25) -> Transition:
    """Constant speed between two constant-acceleration ramps of ``ramp_fraction * T`` each.

    Returns the value, the speed and the acceleration (``order = 2``).
    """
    t = _check(t, duration)
    if not (isinstance(ramp_fraction, (int, float)) and 0.0 < ramp_fraction <= 0.5):
        raise ConfigError("ramp_fraction", ramp_fraction, "a fraction of the move time in (0, 0.5]")
    ta = ramp_fraction * duration
    v = 1.0 / (duration - ta)  # peak speed [1/s]: area v (T - ta) = 1
    a = v / ta
    tt = np.clip(t, 0.0, duration)
    pos = np.where(tt < ta, 0.5 * a * tt ** 2,
                   np.where(tt <= duration - ta, 0.5 * a * ta ** 2 + v * (tt - ta),
                            1.0 - 0.5 * a * (duration - tt) ** 2))
    vel = np.where(tt < ta, a * tt, np.where(tt <= duration - ta, v, a * (duration - tt)))
    acc = np.where(tt < ta, a, np.where(tt <= duration - ta, 0.0, -a))
    inside = (t > 0.0) & (t < duration)
    out = np.vstack([pos, np.where(inside, vel, 0.0), np.where(inside, acc, 0.0)])
    return Transition(t, out, float(duration), f"trapezoid ramps {ramp_fraction:g} T")


def cruise_transition(t, duration: float, ramp: float, smoothness: int, order: int | None = None) -> Transition:
    """The speed-limited transition (module text): a cruise at ``1/(T - ramp)`` between smooth ramps.

    Parameters
    ----------
    t : array_like
        Sample times [s].
    duration : float
        ``T`` [s].
    ramp : float
        Duration of the acceleration (and of the braking) [s], in ``(0, T/2]`` (``T/2``: no cruise).
    smoothness : int
        ``r >= 2``: derivatives ``1..r`` vanish at ``t = 0`` and ``t = T``.
    order : int, optional
        Highest derivative returned (default ``r``).
    """
    t = _check(t, duration)
    if not (isinstance(ramp, (int, float)) and math.isfinite(ramp) and 0.0 < ramp <= 0.5 * duration * (1 + 1e-12)):
        raise ConfigError("ramp", ramp, f"a ramp time in (0, {0.5 * duration:g}] s (half the move time)")
    if not (isinstance(smoothness, int) and smoothness >= 2):
        raise ConfigError("smoothness", smoothness, "an integer >= 2 (derivatives zero at both ends)")
    ramp = min(float(ramp), 0.5 * duration)
    order = smoothness if order is None else int(order)
    p = smoothstep_polynomial(smoothness - 1)   # the speed's shape on a ramp, 0 -> 1
    P = p.integ()                               # P(0) = 0, P(1) = 1/2 (p is point-symmetric about 1/2)
    c = 1.0 / (duration - ramp)

    def phi(tau):
        """The integral of the ramp's speed shape from 0 to ``tau`` and its derivatives 1..order."""
        s = np.clip(tau / ramp, 0.0, 1.0)
        inside = (tau > 0.0) & (tau < ramp)
        out = np.zeros((order + 1, tau.size))
        out[0] = np.where(tau >= ramp, tau - 0.5 * ramp, ramp * P(s))
        out[0] = np.where(tau <= 0.0, 0.0, out[0])
        if order >= 1:
            out[1] = np.where(tau >= ramp, 1.0, np.where(tau <= 0.0, 0.0, p(s)))
        q = p
        for j in range(2, order + 1):
            q = q.deriv()
            out[j] = np.where(inside, q(s) / ramp ** (j - 1), 0.0)
        return out

    out = c * (phi(t) - phi(t - (duration - ramp)))
    out[0] = np.where(t <= 0.0, 0.0, np.where(t >= duration, 1.0, out[0]))
    return Transition(t, out, float(duration), f"cruise ramps {ramp:.3g} s, r={smoothness}")
