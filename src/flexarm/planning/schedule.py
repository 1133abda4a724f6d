"""A flat move planned over the elevation: the design models of several elevations, interpolated.

A move of tens of degrees crosses linear models that differ (above all the gravity terms: the
holding torque and the static sag change with the elevation; the modes a little).  An
:class:`ElevationSchedule` holds, on a grid of rod-1 angles, the static state of one nonlinear
model (angles and holding torque) and the flat output of its linearisation there.
:func:`plan_scheduled` plans the move with the root following the polynomial transition
``theta1(t) = theta_from + (theta_to - theta_from) phi(t/T)``:

- the quasi-static part exactly, from the schedule's statics: ``q_s(theta1(t))`` and the holding
  torque ``tau_s(theta1(t))`` (cubic interpolation between the grid points);
- the dynamic part from the local flat parameterisation, frozen at the current elevation:
  ``F^(j) = s theta1^(j)`` (``s = c^T dq_s/dtheta1``, the flat output's change per radian of rod 1
  along the static path), ``u = tau_s + sum_k>=1 a_2k F^(2k)``,
  ``q = q_s + O^-1 [0, F'', ..., F^(2n-2)]``, ``q' = (dq_s/dtheta1) theta1' + O^-1 [0, F''', ...]``,
  with ``a`` and ``O^-1`` interpolated linearly between the grid points.

``frozen_dynamics`` keeps the dynamic coefficients of one grid point (the statics still
scheduled), to tell which part of the schedule matters.  Absolute angles and torque out.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ..errors import ConfigError
from ..flatness import FlatOutput
from .profiles import Transition, polynomial_transition

__all__ = ["ElevationSchedule", "ScheduledPlan", "plan_scheduled", "static_path"]


@dataclass(frozen=True)
class ElevationSchedule:
    """Static states and flat outputs on a grid of rod-1 angles.

    Attributes
    ----------
    elevations : numpy.ndarray
        ``(k,)`` rod-1 angles [rad], increasing, ``k >= 2``.
    static_angles : numpy.ndarray
        ``(k, n)`` the static angles there [rad].
    holding_torques : numpy.ndarray
        ``(k,)`` [N m].
    flats : tuple of FlatOutput
        The flat output of the linearisation at each grid point.
    """

    elevations: np.ndarray
    static_angles: np.ndarray
    holding_torques: np.ndarray
    flats: tuple

    def __post_init__(self):
        e = np.asarray(self.elevations, dtype=float)
        if e.ndim != 1 or e.size < 2 or np.any(np.diff(e) <= 0):
            raise ConfigError("schedule elevations", e.tolist(), "at least 2 increasing rod-1 angles [rad]")
        if len(self.flats) != e.size or np.shape(self.static_angles)[0] != e.size:
            raise ConfigError("schedule", len(self.flats), f"{e.size} flat outputs and static states")

    @functools.cached_property
    def splines(self):
        """The cubic splines of the static angles and of the holding torque over the elevations."""
        e = np.asarray(self.elevations, dtype=float)
        return (CubicSpline(e, np.asarray(self.static_angles, dtype=float), axis=0),
                CubicSpline(e, np.asarray(self.holding_torques, dtype=float)))


@dataclass(frozen=True)
class ScheduledPlan:
    """The scheduled move, absolute: angles ``(m, n)`` [rad], rates [rad/s], torque ``(m,)`` [N m]."""

    t: np.ndarray
    angles: np.ndarray
    rates: np.ndarray
    torque: np.ndarray
    duration: float


def _lin(e_grid, values, e):
    """Linear interpolation of ``values`` (``(k, ...)``) at ``e`` (``(m,)``), clamped."""
    v = np.asarray(values, dtype=float)
    flat = v.reshape(v.shape[0], -1)
    out = np.column_stack([np.interp(e, e_grid, flat[:, j]) for j in range(flat.shape[1])])
    return out.reshape((e.size,) + v.shape[1:])


def static_path(schedule: ElevationSchedule, theta) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The static angles ``(m, n)`` [rad], their slope ``dq_s/dtheta1`` [-] and the holding torque
    ``(m,)`` [N m] at rod-1 angles ``theta`` [rad] (cubic interpolation of the schedule)."""
    qs_spline, tau_spline = schedule.splines
    th = np.asarray(theta, dtype=float)
    return qs_spline(th), qs_spline(th, 1), tau_spline(th)


def plan_scheduled(schedule: ElevationSchedule, theta_from: float, theta_to: float, duration: float, t,
                   frozen_dynamics: int | None = None, transition: Transition | None = None) -> ScheduledPlan:
    """The move of rod 1 from ``theta_from`` to ``theta_to`` [rad] in ``duration`` [s] (module text).

    ``transition``: the shape of ``(theta1 - theta_from) / (theta_to - theta_from)`` instead of the
    polynomial (its derivatives up to ``2n``, zero at both ends)."""
    e = np.asarray(schedule.elevations, dtype=float)
    lo, hi = min(theta_from, theta_to), max(theta_from, theta_to)
    if lo < e[0] - 1e-12 or hi > e[-1] + 1e-12:
        raise ConfigError("schedule", f"{np.degrees(e[0]):.3g}..{np.degrees(e[-1]):.3g} deg",
                          f"a grid covering the move {np.degrees(theta_from):.3g} -> {np.degrees(theta_to):.3g} deg")
    flats: tuple[FlatOutput, ...] = schedule.flats
    n = flats[0].n
    r = 2 * n + 1
    if transition is not None:
        if transition.order < 2 * n:
            raise ConfigError("transition", transition.kind, f"one with its derivatives up to {2 * n}")
        tr = transition
    else:
        tr = polynomial_transition(t, duration, r)
    D = (theta_to - theta_from) * tr.derivatives  # rod-1 angle's derivatives
    th = theta_from + D[0]
    qs, dqs, tau_s = static_path(schedule, th)
    if frozen_dynamics is None:
        a = _lin(e, [f.a for f in flats], th)
        Oinv = _lin(e, [np.linalg.inv(f.O) for f in flats], th)
        c = _lin(e, [f.c for f in flats], th)
    else:
        f = flats[int(frozen_dynamics)]
        a = np.broadcast_to(f.a, (th.size, n + 1))
        Oinv = np.broadcast_to(np.linalg.inv(f.O), (th.size, n, n))
        c = np.broadcast_to(f.c, (th.size, n))
    s = np.einsum("mi,mi->m", c, dqs)  # dF/dtheta1 along the static path
    Fd = s[None, :] * D  # F^(j), j >= 1 (F^(0) unused)
    even = np.stack([np.zeros_like(th)] + [Fd[2 * k] for k in range(1, n)], axis=1)
    odd = np.stack([np.zeros_like(th)] + [Fd[2 * k + 1] for k in range(1, n)], axis=1)
    angles = qs + np.einsum("mij,mj->mi", Oinv, even)
    rates = dqs * D[1][:, None] + np.einsum("mij,mj->mi", Oinv, odd)
    torque = tau_s + sum(a[:, k] * Fd[2 * k] for k in range(1, n + 1))
    return ScheduledPlan(tr.t, angles, rates, torque, float(duration))
