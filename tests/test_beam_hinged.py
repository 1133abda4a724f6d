"""Modes of the arm on a free hinge at O (beam/hinged.py) against closed forms and FEM convergence."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

from flexarm.arm import RootSpec
from flexarm.beam import beam_modes, hinged_modes, sensor_placement
from flexarm.errors import ConfigError


def _roots(f, lo, hi, count, samples=20000):
    """The first ``count`` sign changes of ``f`` on (lo, hi), refined by Brent's method."""
    x = np.linspace(lo, hi, samples)
    v = np.array([f(t) for t in x])
    out = []
    for i in np.nonzero(np.sign(v[:-1]) != np.sign(v[1:]))[0]:
        out.append(brentq(f, x[i], x[i + 1], xtol=1e-14))
        if len(out) == count:
            break
    return np.array(out)


def _hinged_closed_form(arm, count, A2):
    """Exact modes of a uniform Euler-Bernoulli beam clamped to a rigid rod on a free hinge.

    Absolute normal displacement ``u(x) = A ch bx + B sh bx + C cos bx + D sin bx`` from O';
    rod 1 rotation ``th1 = u'(0)`` with ``u(0) = l1 u'(0)``; rod 1's equation (by virtual work)
    ``w^2 Io1 u'(0) + EI u''(0) - l1 EI u'''(0) = 0``; tip: ``u''(L) = 0``,
    ``EI u'''(L) + w^2 m_tip u(L) = 0``; ``w^2 = b^4 EI / rhoA``.
    Returns frequencies, ``(th1, theta(A2), theta(L))`` per mode.
    """
    EI, rhoA, L = arm.beam.EI, arm.beam.rhoA, arm.beam.length
    l1, mt = arm.root.length, arm.tip_mass
    io1 = arm.root.inertia + arm.root.mass * arm.root.centroid**2

    def matrix(b):
        w2 = b**4 * EI / rhoA
        bl = b * L
        ch, sh, c, s = math.cosh(bl), math.sinh(bl), math.cos(bl), math.sin(bl)
        return np.array([
            [1.0, -l1 * b, 1.0, -l1 * b],
            [1.0, w2 * io1 / (EI * b) - l1 * b, -1.0, w2 * io1 / (EI * b) + l1 * b],
            [ch / ch, sh / ch, -c / ch, -s / ch],
            [(sh + w2 * mt / (EI * b**3) * ch) / ch, (ch + w2 * mt / (EI * b**3) * sh) / ch,
             (s + w2 * mt / (EI * b**3) * c) / ch, (-c + w2 * mt / (EI * b**3) * s) / ch],
        ])

    bs = _roots(lambda b: np.linalg.det(matrix(b)), 0.3 / L, 12.0 / L, count)
    omega = bs**2 * math.sqrt(EI / rhoA)
    angles = []
    for b in bs:
        _, _, vt = np.linalg.svd(matrix(b))
        A, B, C, D = vt[-1]

        def slope(x, b=b, A=A, B=B, C=C, D=D):
            return b * (A * math.sinh(b * x) + B * math.cosh(b * x) - C * math.sin(b * x) + D * math.cos(b * x))

        angles.append([slope(0.0), slope(A2), slope(L)])
    return omega, np.array(angles)


def test_massless_root_of_zero_length_is_the_pinned_free_beam(paper_arm):
    """tan(bL) = tanh(bL): b_n L = 3.9266, 7.0686, ...; shape sinh(bL) sin(bx) + sin(bL) sinh(bx)."""
    arm = replace(paper_arm, root=RootSpec(0.0, 0.0, 0.0, 0.0))
    bl = _roots(lambda x: math.sin(x) - math.cos(x) * math.tanh(x), 3.0, 11.0, 3)   # tan = tanh, no poles
    assert bl[:2] == pytest.approx([3.9266, 7.0686], abs=1e-4)
    L = arm.beam.length
    exact = (bl / L) ** 2 * math.sqrt(arm.beam.EI / arm.beam.rhoA)
    A2 = 1.26                              # a node of the 40-element mesh, away from the modes' nodes
    h = hinged_modes(arm, 3, elements=40, A2=A2)
    assert h.omega[:2] == pytest.approx(exact[:2], rel=1e-6)
    assert h.omega[2] == pytest.approx(exact[2], rel=1e-5)
    for n, x in enumerate(bl[:2]):
        b = x / L

        def slope(s, x=x, b=b):
            return math.sinh(x) * math.cos(b * s) + math.sin(x) * math.cosh(b * s)

        exact_angles = np.array([slope(0.0), slope(A2), slope(L)])
        exact_angles *= np.sign(exact_angles[2]) / np.linalg.norm(exact_angles)
        assert h.angles[n] / np.linalg.norm(h.angles[n]) == pytest.approx(exact_angles, abs=1e-5)
        assert h.ratios[n] == pytest.approx(slope(L) / slope(A2), rel=1e-5)
        assert h.rod_ratios[n] == pytest.approx(slope(0.0) / slope(A2), rel=1e-5)
        # the shape functions agree with the angles and the pinned root does not move
        assert h.angle(n + 1, L)[0] == pytest.approx(h.angles[n, 2], rel=1e-12)
        assert abs(h.deflection(n + 1, 0.0)[0]) < 1e-12


@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_rod_on_a_free_hinge_matches_the_closed_form(paper_arm, tip_mass):
    arm = paper_arm.with_tip_mass(tip_mass)
    A2 = sensor_placement(beam_modes(arm, 3)).A2
    omega, angles = _hinged_closed_form(arm, 2, A2)
    h = hinged_modes(arm, 2, elements=40)
    assert h.A2 == pytest.approx(A2, rel=1e-12)
    assert h.omega == pytest.approx(omega, rel=1e-6)
    assert h.ratios == pytest.approx(angles[:, 2] / angles[:, 1], rel=1e-4)
    assert h.rod_ratios == pytest.approx(angles[:, 0] / angles[:, 1], rel=1e-4)
    # the rigid rotation is an exact zero of the formulation
    assert h.rigid_omega < 1e-6 * h.omega[0]


def test_fem_converges_from_above(paper_arm):
    """Consistent-mass Hermite elements: frequencies fall towards the exact ones, error ~ h^4."""
    exact, _ = _hinged_closed_form(paper_arm, 3, 1.0)
    err = np.array([hinged_modes(paper_arm, 3, elements=n).omega - exact for n in (4, 8, 16)])
    assert np.all(err > 0)
    assert np.all(err[0] / err[1] > 10) and np.all(err[1] / err[2] > 10)


def test_a_very_heavy_root_rod_gives_the_clamped_modes(paper_arm):
    arm = replace(paper_arm, root=replace(paper_arm.root, inertia=1e9))
    clamped = beam_modes(arm, 2)
    h = hinged_modes(arm, 2, elements=40)
    assert h.omega == pytest.approx(clamped.omega, rel=1e-6)
    place = sensor_placement(beam_modes(arm, 3))
    assert h.ratios == pytest.approx(place.R[:2], rel=1e-4)


def test_the_free_hinge_stiffens_the_paper_arm(paper_arm):
    """Torque-driven, the modes move up from the clamped ones (the hinge is a node no more)."""
    h = hinged_modes(paper_arm, 2)
    clamped = beam_modes(paper_arm, 2).omega
    assert np.all(h.omega > clamped)
    assert np.all(h.angles[:, 2] > 0)


@pytest.mark.parametrize("kwargs, field", [({"n_modes": 0}, "n_modes"), ({"A2": -1.0}, "A2"),
                                           ({"A2": 10.0}, "A2")])
def test_bad_arguments_name_the_field(paper_arm, kwargs, field):
    with pytest.raises(ConfigError, match=field):
        hinged_modes(paper_arm, **kwargs)
    with pytest.raises(ConfigError, match="mode"):
        hinged_modes(paper_arm, 2).angle(3, 1.0)
