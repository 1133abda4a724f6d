"""What an accelerometer and a gyro at each sensor point of the equivalent mechanism read: linear outputs.

The design model's three tilt readings are the three rod angles (``C_out = I3``,
:mod:`.linearize`): sensor 1 on rod 1 at O' (its end, ``l1`` from O), sensor 2 at A2 (``A2`` from
O' along the beam, on rod 2 when ``A2 <= l2 = A1``, else on rod 3), sensor 3 at the tip (the end
of rod 3).  A sensor at a point of rod ``k`` at ``s`` from its lower hinge sits at

    r = sum_{j<k} l_j e(th_j) + s e(th_k),        e(th) = (cos th, sin th),

and reads (the conventions of the test arm's :mod:`flexarm.plant.inertial`): the specific force
``a - g_vec`` (``g_vec = (0, -g)``) along its axis ``x = e(psi)`` and ``y = n(psi) = (-sin psi,
cos psi)``, ``psi = phi + mu`` with ``phi`` the reading's rod angle and ``mu`` a mounting
misalignment, and the rate ``phi'``.  Linearised about the static state (zero velocity; the
centripetal terms ``-l_j e(th_j) th_j'^2`` are of second order):

    d a     = J dth'',     J = [l_j n(th_sj) for j < k, s n(th_sk) at k, 0 after],
    dth''   = M^-1 (-K dth - C dth' + e1 dtau)      (the design model's own dynamics),
    d f_x   = e . d a + g cos(psi0) dphi,    d f_y = n . d a - g sin(psi0) dphi,   d rate = dphi',

rows ``C x + D dtau`` of ``x = [dth, dth']``, exact for the linear model (the accelerations from
its equations, nothing differenced).  At rest the sensor reads ``g (sin psi0, cos psi0)``.  The
controllers that take the raw accelerometer and gyro readings on this model are in
:func:`flexarm.controllers.lqg_model.equivalent_measurement_model`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..linear import LinearModel
from .mechanism import EquivalentModel
from .statics import StaticState

__all__ = ["PointOutputs", "sensor_points", "point_outputs", "POINT_OUTPUTS"]

#: Row order of :attr:`PointOutputs.C`: per sensor (1, 2, 3) the specific force along its ``x``
#: and ``y`` axes [m/s^2] and the rate [rad/s] (the order of the test arm's inertial outputs).
POINT_OUTPUTS = tuple(f"{name}{i}" for i in (1, 2, 3) for name in ("fx", "fy", "rate"))


@dataclass(frozen=True, eq=False)
class PointOutputs:
    """Specific force and rate at the three sensor points as linear outputs of the equivalent model.

    Attributes
    ----------
    C : numpy.ndarray
        ``(9, 6)`` on ``x = [dth, dth']``; rows :data:`POINT_OUTPUTS` (deviations) [m/s^2, rad/s].
    D : numpy.ndarray
        ``(9,)`` feedthrough of the torque increment ``dtau`` [m/s^2 per N m].
    acceleration_rows : numpy.ndarray
        ``(9, 3)`` the rows' dependence on ``dth''`` (``e . J``, ``n . J``, 0 for the rates).
    kinematic_rows : numpy.ndarray
        ``(9, 6)`` the rest (gravity turned with the frame, the rates): ``C = kinematic_rows +
        acceleration_rows Aq``, ``D = acceleration_rows Bq`` with ``dth'' = Aq x + Bq dtau``.
    jacobian : numpy.ndarray
        ``(3, 2, 3)`` ``dr/dth`` of each sensor point at the static state [m/rad].
    positions : numpy.ndarray
        ``(3, 2)`` static positions of the points relative to O [m].
    static_force : numpy.ndarray
        ``(3, 2)`` specific force ``(f_x, f_y)`` at rest [m/s^2].
    frame_angles : numpy.ndarray
        ``(3,)`` ``psi0`` of each sensor's ``x`` axis [rad].
    """

    C: np.ndarray
    D: np.ndarray
    acceleration_rows: np.ndarray
    kinematic_rows: np.ndarray
    jacobian: np.ndarray
    positions: np.ndarray
    static_force: np.ndarray
    frame_angles: np.ndarray


def sensor_points(model: EquivalentModel, A2: float) -> tuple[tuple[int, float], ...]:
    """``((rod, s), ...)`` of the three sensors: rod index (0, 1, 2) and distance from its lower
    hinge [m]: O' (the end of rod 1), A2 [m from O'] on rod 2 (or rod 3 beyond A1), the tip."""
    l1, l2, l3 = model.lengths
    a2 = float(A2)
    if not (np.isfinite(a2) and 0.0 <= a2 <= l2 + l3):
        raise ConfigError("A2", A2, f"a distance in [0, {l2 + l3:g}] m from O' along the beam")
    p2 = (1, a2) if a2 <= l2 else (2, a2 - l2)
    return ((0, l1), p2, (2, l3))


def _position(lengths, q, rod: int, s: float) -> np.ndarray:
    r = np.zeros(2)
    for j in range(rod):
        r += lengths[j] * np.array([np.cos(q[j]), np.sin(q[j])])
    return r + s * np.array([np.cos(q[rod]), np.sin(q[rod])])


def point_outputs(model: EquivalentModel, state: StaticState, linear: LinearModel, A2: float,
                  misalignment=0.0) -> PointOutputs:
    """The accelerometer and gyro outputs of the three sensors of ``model`` (module text).

    Parameters
    ----------
    model : EquivalentModel
    state : StaticState
        The static state ``linear`` is linearised about.
    linear : LinearModel
        ``linearize(model, state)`` (its ``M``, ``C``, ``K``, ``B``; the tilt rows ``C_out[:3]``).
    A2 : float
        Sensor 2's place along the beam from O' [m] (``fit.targets.A2``).
    misalignment : float or array_like
        Each sensor frame's mounting misalignment [rad] (one value, or three).

    Returns
    -------
    PointOutputs
    """
    n = linear.n
    if n != 3:
        raise ConfigError("linear.n", n, "the equivalent model's 3 coordinates")
    mu = np.broadcast_to(np.asarray(misalignment, dtype=float), (3,)).copy()
    q0 = np.asarray(state.angles, dtype=float)
    pts = sensor_points(model, A2)
    J = np.zeros((3, 2, 3))
    positions = np.zeros((3, 2))
    for i, (rod, s) in enumerate(pts):
        for j in range(rod + 1):
            length = model.lengths[j] if j < rod else s
            J[i, :, j] = length * np.array([-np.sin(q0[j]), np.cos(q0[j])])
        positions[i] = _position(model.lengths, q0, rod, s)
    tilt_rows = np.asarray(linear.C_out[:3], dtype=float)
    Minv = np.linalg.inv(linear.M)
    Aq = np.hstack([-Minv @ linear.K, -Minv @ linear.C])
    Bq = Minv @ np.asarray(linear.B, dtype=float)
    g = model.gravity
    psi0 = tilt_rows @ q0 + mu
    Ca, C0 = np.zeros((9, n)), np.zeros((9, 2 * n))
    for i in range(3):
        e = np.array([np.cos(psi0[i]), np.sin(psi0[i])])
        nrm = np.array([-np.sin(psi0[i]), np.cos(psi0[i])])
        tilt = np.concatenate([tilt_rows[i], np.zeros(n)])
        Ca[3 * i], Ca[3 * i + 1] = e @ J[i], nrm @ J[i]
        C0[3 * i] = g * np.cos(psi0[i]) * tilt
        C0[3 * i + 1] = -g * np.sin(psi0[i]) * tilt
        C0[3 * i + 2, n:] = tilt_rows[i]
    C = C0 + Ca @ Aq
    D = Ca @ Bq
    static_force = g * np.column_stack([np.sin(psi0), np.cos(psi0)])
    for a in (C, D, Ca, C0, J, positions, static_force, psi0):
        a.setflags(write=False)
    return PointOutputs(C, D, Ca, C0, J, positions, static_force, psi0)
