"""What an accelerometer and a gyro at each sensor point of the Exudyn arm read: exact, from its coordinates.

The same quantities as the linear plant's (:mod:`flexarm.plant.inertial`), without linearising:
the specific force ``s = a - g_vec`` (``g_vec = (0, -g)``) at each sensor point, resolved in the
sensor's frame ``psi = phi + mu`` (``phi`` the section's absolute angle, ``mu`` the mounting
misalignment), ``f_x = s . (cos psi, sin psi)``, ``f_y = s . (-sin psi, cos psi)``, and the
section's angular rate ``phi'``.  The points: sensor 1 on rod 1 at O' (the beam's first node,
clamped to the rod; its section angle is rod 1's), sensors 2 and 3 at A2 and the tip of the beam.

The ANCF cable interpolates the position with cubic Hermite functions of its nodes' positions and
slopes, ``r(x) = S(x) q``, so the point's acceleration is exactly ``S(x) q''`` and its slope
``r' = S'(x) q``; ``phi = atan2(r'_y, r'_x)`` and ``phi' = (r'_x r'_y' - r'_y r'_x') / |r'|^2``.
Exudyn's accelerations at the start of a step are those at the end of the previous one (the
loads of the sample before), which is what a filter integrated up to that instant has seen.

:class:`InertialReader` reads the nine values (:data:`~flexarm.plant.inertial.INERTIAL_OUTPUTS`
order) once per sample; :meth:`InertialReader.static_outputs` gives the
:class:`~flexarm.plant.inertial.InertialOutputs` of the sag (the static specific force and the
frames) that :mod:`flexarm.plant.sensors`' on-board computation reads.
"""

from __future__ import annotations

import math

import numpy as np

from ..inertial import InertialOutputs

__all__ = ["InertialReader"]


def _hermite(xi: float, le: float) -> tuple[np.ndarray, np.ndarray]:
    """The cable's shape functions ``S`` and their ``d/dx`` at ``xi = x / le`` on ``(r_i, r'_i, r_j, r'_j)``."""
    S = np.array([1.0 - 3.0 * xi ** 2 + 2.0 * xi ** 3, le * (xi - 2.0 * xi ** 2 + xi ** 3),
                  3.0 * xi ** 2 - 2.0 * xi ** 3, le * (-xi ** 2 + xi ** 3)])
    dS = np.array([(-6.0 * xi + 6.0 * xi * xi) / le, 1.0 - 4.0 * xi + 3.0 * xi * xi,
                   (6.0 * xi - 6.0 * xi * xi) / le, -2.0 * xi + 3.0 * xi * xi])
    return S, dS


class InertialReader:
    """The nine inertial values of one solved :class:`~flexarm.plant.exudyn.model.ArmSystem` (module text).

    Parameters
    ----------
    system : ArmSystem
    misalignment : float or array_like
        Each sensor's frame from its section's tangent [rad] (one value or three).
    """

    def __init__(self, system, misalignment=0.0):
        mbs = system.mbs
        self.system = system
        self.g = float(system.arm.gravity)
        self.mu = np.broadcast_to(np.asarray(misalignment, dtype=float), (3,)).copy()
        self.ref = np.asarray(mbs.systemData.GetODE2Coordinates(system.exu.ConfigurationType.Reference))
        self.i_rod = mbs.GetNodeODE2Index(system.n_rod) + 2
        i_node0 = mbs.GetNodeODE2Index(system.nodes[0])
        self.i_o = np.array([i_node0, i_node0 + 1])
        self.points = []
        for s_point in (system.a2, system.arm.beam.length):
            e, x = system.locate(s_point)
            S, dS = _hermite(x / system.le, system.le)
            i0 = mbs.GetNodeODE2Index(system.nodes[e])
            i1 = mbs.GetNodeODE2Index(system.nodes[e + 1])
            ix = np.array([i0, i0 + 2, i1, i1 + 2])
            self.points.append((ix, ix + 1, S, dS))

    def _sections(self):
        """Per sensor: acceleration ``(2,)`` [m/s^2], section angle [rad] and rate [rad/s], current state."""
        sd = self.system.mbs.systemData
        q = np.asarray(sd.GetODE2Coordinates()) + self.ref
        v = np.asarray(sd.GetODE2Coordinates_t())
        acc = np.asarray(sd.GetODE2Coordinates_tt())
        out = [(acc[self.i_o], float(q[self.i_rod]), float(v[self.i_rod]))]
        for ix, iy, S, dS in self.points:
            a = np.array([S @ acc[ix], S @ acc[iy]])
            tx, ty = dS @ q[ix], dS @ q[iy]
            tx_t, ty_t = dS @ v[ix], dS @ v[iy]
            out.append((a, math.atan2(ty, tx), (tx * ty_t - ty * tx_t) / (tx * tx + ty * ty)))
        return out

    def read(self) -> np.ndarray:
        """``(9,)`` ``f_x, f_y`` [m/s^2] and the rate [rad/s] of sensors 1, 2, 3, current state."""
        out = np.empty(9)
        for i, (a, phi, rate) in enumerate(self._sections()):
            psi = phi + self.mu[i]
            sx, sy = a[0], a[1] + self.g
            c, s = math.cos(psi), math.sin(psi)
            out[3 * i], out[3 * i + 1], out[3 * i + 2] = sx * c + sy * s, -sx * s + sy * c, rate
        return out

    def static_outputs(self) -> InertialOutputs:
        """The sag's static specific force, frame angles and sensor positions (``C``, ``D`` empty: the
        Exudyn arm has no linear outputs), for :meth:`flexarm.plant.sensors.SensorDynamics.onboard_parameters`."""
        sections = self._sections()
        psi0 = np.array([phi for _, phi, _ in sections]) + self.mu
        static_force = self.g * np.column_stack([np.sin(psi0), np.cos(psi0)])
        s = self.system
        xy = [s.mbs.GetNodeOutput(s.nodes[0], s.exu.OutputVariableType.Position)[:2]]
        for s_point in (s.a2, s.arm.beam.length):
            e, x = s.locate(s_point)
            xy.append(s.mbs.GetObjectOutputBody(s.elements[e], s.exu.OutputVariableType.Position,
                                                localPosition=[x, 0.0, 0.0])[:2])
        positions = np.asarray(xy, dtype=float)
        C, D = np.zeros((9, 0)), np.zeros((9, 2))
        for a in (C, D, static_force, psi0, positions, self.mu):
            a.setflags(write=False)
        return InertialOutputs(C, D, static_force, psi0, positions, self.mu)
