"""Models and arm files the tests share (imported by the test modules; not tests themselves)."""

import numpy as np
from scipy.optimize import fsolve

from flexarm.linear import LinearModel
from flexarm.sim import SimOptions, simulate

#: A 3.2 m aluminium (69 GPa) arm at 25 deg with 0.2 kg at the tip, 12 elements: a non-paper arm.
OTHER_ARM = """
[arm]
elevation_deg = 25.0
[root]
length = 0.5
mass = 4.0
[beam]
length = 3.2
youngs_modulus = 69e9
density = 2700.0
elements = 12
[beam.section]
shape = "rect_tube"
width = 0.030
height = 0.020
wall = 0.002
[tip]
mass = 0.2
"""


class ConstantDuty:
    """A 'controller' that commands a constant duty (for open-loop tests of the drive)."""

    theta_ref = np.zeros(3)

    def __init__(self, duty, dt=1e-3):
        self.duty, self.dt, self.u_limit, self.state = float(duty), dt, None, np.ones(1)

    def reset(self, angles, u=0.0):
        self.state = np.ones(1)

    def discrete_matrices(self):
        return np.eye(1), np.zeros((1, 3)), np.zeros(1), np.array([self.duty]), np.zeros(3)


def assert_loops_agree(ws, case, keys, duration=1.0, rel=1e-7):
    """The compiled and the reference loop give the same ``keys`` signals for ``case`` on the
    workspace's drive-driven test arm, hit by its impact (each within ``rel`` of its peak)."""
    first = ws.controller(case)
    plant = ws.discrete("torque", first.dt)
    r1 = simulate(plant, first, duration, impact=ws.impact)
    r2 = simulate(plant, ws.controller(case), duration, impact=ws.impact, options=SimOptions(method="reference"))
    for key in keys:
        scale = max(np.max(np.abs(r1[key])), 1e-12)
        assert np.max(np.abs(r1[key] - r2[key])) < rel * scale, key


def assert_specific_force_rows(y, acc, dphi, frame_angles, g, tol):
    """Each sensor's two specific-force rows ``y[3i], y[3i+1]`` [m/s^2] against the closed form: the
    point's acceleration ``acc[i]`` along the sensor's tangent and normal (frame angle
    ``frame_angles[i]``) minus gravity ``g`` turned by the section's small rotation ``dphi[i]``
    [rad], each within ``tol``."""
    for i in range(3):
        psi = frame_angles[i]
        e, nrm = np.array([np.cos(psi), np.sin(psi)]), np.array([-np.sin(psi), np.cos(psi)])
        assert abs(y[3 * i] - g * np.cos(psi) * dphi[i] - e @ acc[i]) < tol
        assert abs(y[3 * i + 1] + g * np.sin(psi) * dphi[i] - nrm @ acc[i]) < tol


def three_rod_model(l=(0.7, 1.98, 2.22), m=(5.0, 1.0, 1.1), k=(300.0, 100.0), theta1=0.5235987755982988,  # 30 deg
                    g=9.81, dampers=(0.0, 0.0)):
    """The 3-rod / 2-spring model assembled by hand from docs/theory.md Sec. 2 (not flexarm.equivalent)."""
    l1, l2, _ = l
    m1, m2, m3 = m
    k1, k2 = k
    d = np.array(l) / 2
    Ic = np.array(m) * np.array(l) ** 2 / 12
    G = np.array([m1 * d[0] + (m2 + m3) * l1, m2 * d[1] + m3 * l2, m3 * d[2]])
    a = np.zeros((3, 3))
    a[0, 0] = m1 * d[0] ** 2 + Ic[0] + (m2 + m3) * l1 ** 2
    a[0, 1], a[0, 2] = G[1] * l1, G[2] * l1
    a[1, 1], a[1, 2] = m2 * d[1] ** 2 + Ic[1] + m3 * l2 ** 2, G[2] * l2
    a[2, 2] = m3 * d[2] ** 2 + Ic[2]
    a = np.triu(a) + np.triu(a, 1).T

    def statics(x):
        t2, t3 = x
        return [k1 * (theta1 - t2) - g * (G[1] * np.cos(t2) + G[2] * np.cos(t3)),
                k2 * (t2 - t3) - g * G[2] * np.cos(t3)]

    t2, t3 = fsolve(statics, [theta1, theta1], xtol=1e-12)
    th = np.array([theta1, t2, t3])
    M = a * np.cos(th[:, None] - th[None, :])
    K = np.array([[k1, -k1, 0], [-k1, k1 + k2, -k2], [0, -k2, k2]]) + np.diag(-g * G * np.sin(th))
    c1, c2 = dampers
    C = np.array([[c1, -c1, 0], [-c1, c1 + c2, -c2], [0, -c2, c2]])
    return LinearModel(M, C, K, np.array([1.0, 0.0, 0.0]), np.eye(3)), th
