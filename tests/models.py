"""Models and arm files the tests share (imported by the test modules; not tests themselves)."""

import numpy as np
from scipy.optimize import fsolve

from flexarm.linear import LinearModel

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
