"""A move planned in the cylinder's stroke, and the duty that drives it: the electric cylinder's side of a plan.

A cylinder from the chassis pin ``A = (x_A, y_A)`` to the rod pin at ``a`` from O on rod 1 has the
pin-to-pin length ``L(th)`` with ``L^2 = a^2 + |A|^2 - 2 a |A| cos(th - beta)``, ``beta = atan2(y_A, x_A)``
(:meth:`flexarm.arm.DriveSpec.length`), and the moment arm ``r = dL/dth`` changes with the
elevation (0.528 m at 20 deg, 0.466 m at 45 deg on the packaged cylinder).  Its speed limit is on
``L' = r th'``, so a move that keeps the cylinder at a constant speed is one planned in ``L``:

- :func:`root_path`: ``L(t) = L_from + (L_to - L_from) phi(t)`` for a transition ``phi`` (for example
  :func:`flexarm.planning.profiles.cruise_transition`), and ``th(t) = beta + sign arccos((a^2 + |A|^2
  - L^2) / (2 a |A|))``, with every time derivative of ``th`` exact: composed as truncated Taylor
  series per sample (``th' = -u' / sqrt(1 - u^2)``, ``u`` the cosine), so the flat plan built on it
  (:func:`flexarm.planning.plan_flat`, :func:`flexarm.planning.plan_scheduled`) has the derivatives it
  needs.  ``th``'s derivatives vanish at the ends wherever ``L``'s do (the chain rule).
- :func:`duty_feedforward`: the duty that moves the nut along ``s(t)`` against the axial load ``F(t)``
  on the cylinder's model (docs/drive.md): the motor's line ``F_i0 (d - s'/v0)`` (``F_i0 =
  stall_force / efficiency``), the reflected inertia ``m s''``, the screw's Coulomb friction
  ``kappa |F|`` against the motion (``kappa = 1/efficiency - 1``; none at rest, where the self-locking
  screw holds with ``d = 0``, another with the duty of the stick band's edge nearest 0): ``d = (m s'' + (F_i0/v0 + c_n) s' + F + kappa |F| sign(s')) / F_i0``.

Imports the arm's drive spec only (the layer of ``controllers`` and ``plant``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..arm import DriveSpec
from ..errors import ConfigError
from .profiles import Transition

__all__ = ["StrokeGeometry", "root_path", "duty_feedforward", "DutyFeedforward"]


@dataclass(frozen=True)
class StrokeGeometry:
    """The cylinder's pins: the rod pin at ``a`` [m] from O, the chassis pin at ``|A|`` [m] and angle
    ``beta`` [rad] from O."""

    a: float
    A: float
    beta: float

    @classmethod
    def of(cls, drive: DriveSpec, root_length: float) -> "StrokeGeometry":
        if not drive.is_cylinder:
            raise ConfigError("drive.type", drive.type, "a cylinder (the stroke geometry)")
        xa, ya = drive.anchor
        return cls(float(drive.attach_distance(root_length)), math.hypot(xa, ya), math.atan2(ya, xa))

    def length(self, theta) -> np.ndarray:
        """``L(th)`` [m] at rod-1 angles ``theta`` [rad]."""
        th = np.asarray(theta, dtype=float)
        return np.sqrt(self.a ** 2 + self.A ** 2 - 2.0 * self.a * self.A * np.cos(th - self.beta))

    def moment_arm(self, theta) -> np.ndarray:
        """``r = dL/dth`` [m]."""
        th = np.asarray(theta, dtype=float)
        return self.a * self.A * np.sin(th - self.beta) / self.length(th)

    def moment_arm_slope(self, theta) -> np.ndarray:
        """``r' = d^2L/dth^2`` [m/rad]."""
        th = np.asarray(theta, dtype=float)
        r = self.moment_arm(th)
        return (self.a * self.A * np.cos(th - self.beta) - r * r) / self.length(th)


# ----------------------------------------------------------------- truncated Taylor series per sample
# a series is an array (N, m): coefficient k (of tau^k) at each of m samples

def _mul(x, y):
    n = x.shape[0]
    out = np.zeros_like(x)
    for k in range(n):
        out[k] = sum(x[i] * y[k - i] for i in range(k + 1))
    return out


def _sqrt(x):
    n = x.shape[0]
    out = np.zeros_like(x)
    out[0] = np.sqrt(x[0])
    for k in range(1, n):
        out[k] = (x[k] - sum(out[i] * out[k - i] for i in range(1, k))) / (2.0 * out[0])
    return out


def _div(x, y):
    n = x.shape[0]
    out = np.zeros_like(x)
    for k in range(n):
        out[k] = (x[k] - sum(y[i] * out[k - i] for i in range(1, k + 1))) / y[0]
    return out


def root_path(geometry: StrokeGeometry, theta_from: float, theta_to: float, transition: Transition) -> np.ndarray:
    """The rod-1 motion whose cylinder length follows ``transition`` from ``L(theta_from)`` to
    ``L(theta_to)`` (module text).

    Returns
    -------
    numpy.ndarray
        ``(order + 1, m)``: ``th(t) - theta_from`` [rad] and its time derivatives [rad/s^j].
    """
    g = geometry
    sign = math.copysign(1.0, math.sin(theta_from - g.beta))
    if math.sin(theta_to - g.beta) * sign <= 0.0 or abs(math.sin(theta_from - g.beta)) < 1e-9:
        raise ConfigError("move", f"{math.degrees(theta_from):.3g} -> {math.degrees(theta_to):.3g} deg",
                          "a move on which the cylinder's moment arm keeps its sign (the cylinder off the line of rod 1)")
    L0, L1 = (float(g.length(x)) for x in (theta_from, theta_to))
    N = transition.order + 1
    fact = np.array([math.factorial(k) for k in range(N)], dtype=float)[:, None]
    ell = (L1 - L0) * transition.derivatives / fact          # Taylor coefficients of L(t + tau) - L0
    ell[0] += L0
    two_aA = 2.0 * g.a * g.A
    u = -_mul(ell, ell) / two_aA                             # cos(th - beta)
    u[0] += (g.a ** 2 + g.A ** 2) / two_aA
    u[0] = np.clip(u[0], -1.0, 1.0)
    du = np.zeros_like(u)
    du[:-1] = u[1:] * np.arange(1, N)[:, None]               # the series of u'
    w = -_mul(u, u)
    w[0] += 1.0
    q = _div(du, _sqrt(w))                                   # (arccos u)' = -u' / sqrt(1 - u^2)
    th = np.zeros_like(u)
    th[0] = g.beta + sign * np.arccos(u[0])
    th[1:] = -sign * q[:-1] / np.arange(1, N)[:, None]
    out = th * fact
    out[0] = out[0] - theta_from
    return out


@dataclass(frozen=True)
class DutyFeedforward:
    """The duty along a plan and what it asks of the cylinder.

    Attributes
    ----------
    duty : numpy.ndarray
        ``(m,)`` the duty [-].
    force : numpy.ndarray
        ``(m,)`` the axial load ``F`` (compression > 0) [N].
    speed : numpy.ndarray
        ``(m,)`` the nut speed ``s'`` [m/s].
    travel : numpy.ndarray
        ``(m,)`` the nut travel from the start ``s`` [m].
    """

    duty: np.ndarray
    force: np.ndarray
    speed: np.ndarray
    travel: np.ndarray


def duty_feedforward(drive: DriveSpec, travel, speed, acceleration, force) -> DutyFeedforward:
    """The duty that moves the nut along ``travel`` [m] (``speed`` [m/s], ``acceleration`` [m/s^2])
    against the axial load ``force`` [N] on the electric cylinder ``drive`` (module text)."""
    if not drive.is_cylinder or drive.hydraulic:
        raise ConfigError("drive.type", drive.type, '"electric_cylinder" (the duty feedforward)')
    s, v, acc, F = (np.asarray(x, dtype=float) for x in (travel, speed, acceleration, force))
    F_i0 = drive.motor_stall_force
    moving = np.abs(v) > 1e-6 * drive.speed   # below: at rest (a micrometre per second at 1 m/s)
    friction = np.where(moving, drive.friction_ratio * np.abs(F) * np.sign(v), 0.0)
    # at rest the duty nearest 0 in the stick band (F -+ kappa |F|) / F_i0: 0 for a self-locking screw
    band = np.sort(np.stack([F - drive.friction_ratio * np.abs(F), F + drive.friction_ratio * np.abs(F)]), axis=0)
    rest = np.clip(0.0, band[0], band[1]) / F_i0
    duty = np.where(moving, (drive.nut_mass * acc + drive.nut_damping * v + F + friction) / F_i0, rest)
    for a in (duty, F, v, s):
        a.setflags(write=False)
    return DutyFeedforward(duty, F, v, s)
