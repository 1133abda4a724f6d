"""The high-fidelity test arm against closed forms and second derivations."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import eig

from flexarm.beam import cantilever_modes, static_sag_elastica
from flexarm.errors import ConfigError
from flexarm.plant import (HalfSineImpact, Sensors, build_linearised_arm, calibrate_modal_damping,
                           free_decay_settling_time, impact_response, size_impact)


def weightless(arm):
    return replace(arm, gravity=1e-12)


@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_clamped_frequencies_match_the_analytic_cantilever(paper_arm, tip_mass):
    """The angle-interpolated rod's O(h^2) Ritz convergence.  (The Hermite arm's h^4 convergence is
    tested in test_plant_hermite.py: at 80 elements its error is below the eigensolver's roundoff,
    so "from above" cannot be asserted for it.)"""
    arm = weightless(paper_arm.with_tip_mass(tip_mass))
    exact = cantilever_modes(arm.beam, tip_mass, 3).omega
    coarse = build_linearised_arm(arm, "torque", elements=20, formulation="angle").clamped_frequencies()[:3]
    fine = build_linearised_arm(arm, "torque", elements=80, formulation="angle").clamped_frequencies()[:3]
    assert np.all(np.abs(coarse / exact - 1) < [2e-3, 6e-3, 1.2e-2])
    assert np.all(np.abs(fine / exact - 1) < [2e-4, 6e-4, 1.2e-3])
    # Ritz: the discrete frequencies approach from above (mode 1's 20- and 80-element values differ by
    # less than the eigensolver's roundoff, 2e-8 relative with 0.5 kg, and swap with the BLAS threads)
    assert np.all(fine >= exact * (1 - 1e-9)) and np.all(coarse[1:] >= fine[1:])


@pytest.mark.parametrize("elevation_deg,tip_mass", [(0.0, 0.0), (30.0, 0.0), (30.0, 0.3), (60.0, 0.0)])
def test_static_sag_matches_the_elastica(paper_arm, elevation_deg, tip_mass):
    arm = paper_arm.with_elevation_deg(elevation_deg).with_tip_mass(tip_mass)
    plant = build_linearised_arm(arm, "torque", elements=40)
    ela = static_sag_elastica(arm)
    a2 = plant.sensor_positions[0]
    assert plant.static_angles[2] == pytest.approx(ela.tip_angle, abs=2e-5)
    # sensor 2 sits inside an element, where the section angle is interpolated linearly:
    # allow the interpolation error h^2/8 max|theta''|, EI theta'' = (rhoA g (L - s) + m_tip g) cos(theta)
    h = arm.beam.length / 40
    curvature_rate = (arm.beam.rhoA * arm.gravity * arm.beam.length + tip_mass * arm.gravity) / arm.beam.EI
    assert plant.static_angles[1] == pytest.approx(float(ela.angle_at(a2)), abs=1e-5 + h**2 / 8 * curvature_rate)
    assert plant.static_tip_deflection == pytest.approx(ela.tip_deflection, rel=2e-3)
    # holding torque = gravity moment about O of rod 1, beam (elastica shape) and tip mass
    g, th0, l1 = arm.gravity, arm.elevation, arm.root.length
    x = ela.x + l1 * math.cos(th0)
    beam_moment = arm.beam.rhoA * g * np.trapezoid(x, ela.s) + arm.tip_mass * g * x[-1]
    expected = g * arm.root.mass * arm.root.centroid * math.cos(th0) + beam_moment
    assert plant.holding_torque == pytest.approx(expected, rel=1e-4)


def test_geometric_stiffness_gives_greenhill_buckling_load(paper_arm):
    """Vertical arm: the straight beam buckles under its own weight at q L^3 / EI = 7.837 (Greenhill)."""
    arm = paper_arm.with_elevation_deg(90.0)
    K0 = build_linearised_arm(weightless(arm), "torque", elements=40).linear.K[1:, 1:]
    Kg = build_linearised_arm(arm, "torque", elements=40).linear.K[1:, 1:]
    per_g = (Kg - K0) / arm.gravity
    g_cr = np.min(np.real(eig(K0, -per_g, right=False)))
    greenhill = 7.83734 * arm.beam.EI / (arm.beam.rhoA * arm.beam.length**3)
    assert g_cr == pytest.approx(greenhill, rel=2e-3)


def test_gravity_lowers_the_first_frequency_of_the_elevated_arm(paper_arm):
    with_g = build_linearised_arm(paper_arm, "torque").clamped_frequencies()[0]
    without = build_linearised_arm(weightless(paper_arm), "torque").clamped_frequencies()[0]
    assert 0.9 < with_g / without < 0.995


def test_locked_frequencies_agree_with_the_equivalent_model(paper_arm):
    from flexarm.equivalent import fit_equivalent
    lin = fit_equivalent(paper_arm).linear
    K = np.array(lin.K)
    K[0, 0] += paper_arm.cylinder.stiffness
    w_eq = np.sqrt(np.sort(np.real(eig(K, lin.M, right=False))))
    locked = build_linearised_arm(paper_arm, "locked").frequencies()
    assert locked[0] == pytest.approx(w_eq[0], rel=0.03)
    # torque-driven: the inverted-pendulum pole and the first flexible mode
    poles = np.sort(np.real(eig(lin.K, lin.M, right=False)))
    torque = build_linearised_arm(paper_arm, "torque").frequencies()
    assert torque[0] == pytest.approx(-math.sqrt(-poles[0]), rel=0.03)
    assert torque[1] == pytest.approx(math.sqrt(poles[1]), rel=0.03)


def test_modal_damping_ratio_of_the_clamped_beam(paper_arm):
    plant = build_linearised_arm(paper_arm, "torque")
    lin = plant.linear
    n = lin.n - 1
    M, C, K = lin.M[1:, 1:], lin.C[1:, 1:], lin.K[1:, 1:]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    lam = lam[np.imag(lam) > 0]
    zeta = -np.real(lam) / np.abs(lam)
    assert np.allclose(zeta, paper_arm.modal_damping, rtol=1e-6)


def test_unit_force_lever_arm_about_the_hinge(paper_arm):
    """The rotation of rod 1 rotates the whole arm: B_force[0] is the moment of a unit normal force about O."""
    s_f = paper_arm.impact.position_fraction * paper_arm.beam.length
    straight = build_linearised_arm(weightless(paper_arm), "torque")
    assert straight.B_force[0] == pytest.approx(paper_arm.root.length + s_f, rel=1e-10)
    sagged = build_linearised_arm(paper_arm, "torque", elements=40)
    ela = static_sag_elastica(paper_arm)
    th0, l1 = paper_arm.elevation, paper_arm.root.length
    r = np.array([np.interp(s_f, ela.s, ela.x) + l1 * math.cos(th0), np.interp(s_f, ela.s, ela.y) + l1 * math.sin(th0)])
    a = float(ela.angle_at(s_f))
    normal = np.array([-math.sin(a), math.cos(a)])
    assert sagged.B_force[0] == pytest.approx(r[0] * normal[1] - r[1] * normal[0], rel=1e-4)


def test_half_sine_impulse_and_sample_means():
    imp = HalfSineImpact(100.0, 0.02, 0.0035, 2.1)
    assert imp.impulse == pytest.approx(2 * 100.0 * 0.02 / math.pi)
    means = imp.sample_means(1e-3, 40)
    assert np.sum(means) * 1e-3 == pytest.approx(imp.impulse, rel=1e-12)
    t = np.linspace(0, 0.04, 400001)
    assert np.trapezoid(imp.force(t), t) == pytest.approx(imp.impulse, rel=1e-8)


def test_sized_impact_swings_the_tip_by_the_requested_angle(paper_arm):
    plant = build_linearised_arm(paper_arm, "locked")
    imp = size_impact(plant, HalfSineImpact(1.0, 0.02, 0.0, plant.force_position), math.radians(9.0))
    t = np.arange(0, 3.0, 1e-4)
    assert np.max(np.abs(impact_response(plant, imp, t)[0])) == pytest.approx(math.radians(9.0), rel=1e-3)


def test_free_decay_settles_in_about_ninety_seconds(paper_arm):
    settle, force, swing = free_decay_settling_time(paper_arm)
    assert math.degrees(swing) == pytest.approx(9.0, rel=1e-3)
    assert 80.0 <= settle <= 100.0


@pytest.mark.slow
def test_calibration_agrees_with_the_single_mode_log_decrement(paper_arm):
    cal = calibrate_modal_damping(paper_arm, iterations=14)
    assert abs(cal.settle_time - 90.0) < 2.0
    assert cal.modal_ratio == pytest.approx(cal.log_decrement_estimate, rel=0.1)
    assert 0.003 <= cal.modal_ratio <= 0.005          # 0.3-0.5 %: the range expected for a 90 s decay
    assert paper_arm.modal_damping == pytest.approx(cal.modal_ratio, rel=0.03)   # the file holds it


@pytest.mark.parametrize("kwargs,message", [
    ({"root": "clamped"}, r"root = 'clamped': expected one of torque, locked"),
    ({"force_position": 5.0}, r"force_position = 5\.0: expected an arc length in \(0, 4\.2\]"),
])
def test_build_rejects_bad_input(paper_arm, kwargs, message):
    with pytest.raises(ConfigError, match=message):
        build_linearised_arm(paper_arm, **kwargs)


@pytest.mark.parametrize("make,message", [
    (lambda: HalfSineImpact(1.0, 0.0, 0.0, 2.1), r"impact\.duration = 0\.0: expected a duration > 0"),
    (lambda: Sensors(noise=-1.0), r"sensors\.noise = -1\.0"),
    (lambda: Sensors(rate=0.0), r"sensors\.rate = 0\.0"),
])
def test_parts_reject_bad_input(make, message):
    with pytest.raises(ConfigError, match=message):
        make()


def test_the_container_imports_no_discretisation():
    """LinearisedArm and linearise know the protocol only; the builder picks a discretisation."""
    import ast
    from pathlib import Path

    import flexarm.plant.linearised as container

    tree = ast.parse(Path(container.__file__).read_text(encoding="utf-8"))
    imported = {(node.module or "").split(".")[-1] for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    imported |= {a.name.split(".")[-1] for node in ast.walk(tree) if isinstance(node, ast.Import) for a in node.names}
    assert "discretisation" in imported
    assert not imported & {"hermite", "angle_rod", "build", "plant"}
