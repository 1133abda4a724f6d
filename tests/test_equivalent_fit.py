"""The equivalence fit: the paper arm, the methods, the dampers, a family of arms, the CLI."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import eig

from flexarm.arm import Section
from flexarm.beam import beam_modes, sensor_placement, static_sag_elastica
from flexarm.cli import main
from flexarm.equivalent import CONDITIONS, METHODS, beam_targets, condition_residuals, fit_equivalent
from flexarm.equivalent.methods.paper import paper_equations
from flexarm.errors import ConfigError, FitError


@pytest.fixture(scope="module")
def fits(paper_arm):
    return {m: fit_equivalent(paper_arm, m) for m in METHODS}


def test_default_fit_matches_first_mode_and_statics(paper_arm, fits):
    fit = fits["static-w1"]
    modes = beam_modes(paper_arm, 3)
    place = sensor_placement(modes)
    sag = static_sag_elastica(paper_arm)
    assert fit.clamped.omega[0] == pytest.approx(modes.omega[0], rel=0.01)
    th = fit.static.angles
    assert abs(math.degrees(th[1] - sag.angle_at(place.A2))) < 0.1
    assert abs(math.degrees(th[2] - sag.tip_angle)) < 0.1
    assert fit.static.spring_moments[0] == pytest.approx(sag.root_moment, rel=1e-9)
    assert set(fit.residuals) == set(CONDITIONS)
    for name in ("S2", "S3", "M", "w1"):
        assert abs(fit.residuals[name]) < 1e-9
    # geometry from the beam's mode 2
    assert fit.model.lengths == pytest.approx((paper_arm.root.length, place.A1, paper_arm.beam.length - place.A1))


def test_rod_split_resembles_the_beam(paper_arm, fits):
    """Not imposed: the fitted distributed masses add up to about the beam's mass."""
    m = fits["static-w1"].model.masses
    assert m[1] + m[2] == pytest.approx(paper_arm.beam.mass, rel=0.1)


@pytest.mark.parametrize("method", METHODS)
def test_every_method_reports_every_condition_consistently(paper_arm, fits, method):
    fit = fits[method]
    assert all(np.isfinite(fit.residuals[c]) for c in CONDITIONS)
    again = condition_residuals(fit.model, beam_targets(paper_arm))
    for c in CONDITIONS:
        assert again[c] == pytest.approx(fit.residuals[c], abs=1e-10)
    assert all(v > 0 for v in fit.model.masses + fit.model.stiffness)
    lin = fit.linear
    assert np.all(np.linalg.eigvalsh(lin.M) > 0)
    poles = lin.poles()
    assert np.sum(poles.real > 1e-9) == 1            # the inverted-pendulum pole of the elevated arm


def test_lsq_is_no_worse_than_its_start(fits):
    """lsq minimises the sum of squares of the seven residuals; static-w1 is a feasible point."""
    cost = {m: sum(fits[m].residuals[c] ** 2 for c in CONDITIONS) for m in METHODS}
    assert cost["lsq"] <= cost["static-w1"] + 1e-12
    assert cost["lsq"] <= cost["paper"] + 1e-12


def test_paper_method_is_the_least_squares_point_of_its_equations(paper_arm, fits):
    t = beam_targets(paper_arm)
    m = fits["paper"].model
    x = np.array([m.masses[1], m.masses[2] - paper_arm.tip_mass, *m.stiffness])
    base = np.sum(paper_equations(paper_arm, t, x) ** 2)
    rng = np.random.default_rng(3)
    for _ in range(20):
        trial = x * (1 + 1e-3 * rng.standard_normal(4))
        assert np.sum(paper_equations(paper_arm, t, trial) ** 2) >= base - 1e-14


def test_dampers_give_the_modal_damping(paper_arm, fits):
    fit = fits["static-w1"]
    M = fit.model.inertia_coefficients[1:, 1:]
    c1, c2 = fit.model.damping
    k1, k2 = fit.model.stiffness
    K = np.array([[k1 + k2, -k2], [-k2, k2]])
    C = np.array([[c1 + c2, -c2], [-c2, c2]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = eig(A)[0]
    lam = sorted(lam[lam.imag > 0], key=abs)
    zeta = [-x.real / abs(x) for x in lam]
    assert zeta[0] == pytest.approx(paper_arm.modal_damping, rel=0.05)
    assert paper_arm.modal_damping * 0.95 < zeta[1] < 5 * paper_arm.modal_damping
    assert min(c1, c2) >= 0.0
    undamped = fit_equivalent(paper_arm, damping=False)
    assert undamped.model.damping == (0.0, 0.0)


def test_linear_sag_target_differs_from_elastica(paper_arm):
    lin = fit_equivalent(paper_arm, sag_theory="linear")
    exact = fit_equivalent(paper_arm)
    # elastica sags more (6-7 % at the tip, docs/theory.md Sec. 1.3); the fitted springs are then softer
    assert exact.targets.angle_tip < lin.targets.angle_tip
    assert exact.model.stiffness[1] < lin.model.stiffness[1]


@pytest.mark.parametrize("kwargs, match", [
    ({"method": "nope"}, "method"),
    ({"method": "paper", "weights": {"w1": 1.0}}, "weights"),
    ({"method": "lsq", "weights": {"w9": 1.0}}, "weights"),
    ({"method": "lsq", "weights": {"w1": -1.0}}, "weights"),
])
def test_bad_arguments(paper_arm, kwargs, match):
    with pytest.raises(ConfigError, match=match):
        fit_equivalent(paper_arm, **kwargs)


def test_vertical_arm_has_nothing_to_fit(paper_arm):
    with pytest.raises(FitError, match="sag"):
        fit_equivalent(replace(paper_arm, elevation=math.pi / 2))


MATERIALS = {
    "aluminium": (69e9, 2700.0, Section.rect_tube(0.030, 0.020, 0.002)),
    "steel": (210e9, 7850.0, Section.rect_tube(0.040, 0.030, 0.002)),
    "carbon": (120e9, 1600.0, Section.rect_tube(0.030, 0.020, 0.002)),
}


@pytest.mark.parametrize("length", [2.0, 4.2, 10.0])
@pytest.mark.parametrize("material", sorted(MATERIALS))
@pytest.mark.parametrize("tip_mass", [0.0, 5.0])
@pytest.mark.parametrize("elevation_deg", [0.0, 70.0])
def test_family_fits_or_fails_clearly(paper_arm, length, material, tip_mass, elevation_deg):
    E, rho, section = MATERIALS[material]
    arm = replace(paper_arm, beam=replace(paper_arm.beam, length=length, youngs_modulus=E, density=rho,
                                          section=section),
                  tip_mass=tip_mass, elevation=math.radians(elevation_deg))
    try:
        fit = fit_equivalent(arm)
    except FitError as exc:
        message = str(exc)
        assert "\n" not in message and ("no admissible" in message or "converge" in message)
        assert tip_mass > 0        # without a tip mass the default fit has always been found
        return
    t = fit.targets
    assert all(v > 0 for v in fit.model.masses + fit.model.stiffness)
    assert fit.clamped.omega[0] == pytest.approx(t.omega[0], rel=1e-6)
    assert abs(math.degrees(fit.static.angles[1] - t.angle_sensor2)) < 0.1
    assert abs(math.degrees(fit.static.angles[2] - t.angle_tip)) < 0.1
    assert fit.static.angles[0] > fit.static.angles[1] > fit.static.angles[2]
    assert np.all(np.linalg.eigvalsh(fit.linear.M) > 0)


def test_cli_text(capsys):
    assert main(["equivalent"]) == 0
    out = capsys.readouterr().out
    assert "Table 1" in out and "R2" in out and "1.47" in out


@pytest.mark.parametrize("method", METHODS)
def test_cli_json(capsys, paper_arm, fits, method):
    assert main(["equivalent", "--method", method, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("rods", "springs", "residuals", "static_angles_deg", "holding_torque", "frequencies", "linear"):
        assert key in data
    assert set(data["residuals"]) == set(CONDITIONS)
    assert data["springs"]["stiffness"] == pytest.approx(list(fits[method].model.stiffness))
    assert np.array(data["linear"]["M"]).shape == (3, 3)
    assert data["linear"]["B"] == [1.0, 0.0, 0.0]
    assert np.array(data["linear"]["C_out"]).tolist() == np.eye(3).tolist()
    assert len(data["frequencies"]["equivalent"]) == 2 and len(data["frequencies"]["beam"]) == 2


def test_cli_errors_exit_2(capsys, tmp_path):
    assert main(["equivalent", str(tmp_path / "missing.toml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error" in err


# ----------------------------------------------------------------------------- static-modal


def _rod_moments(model, i):
    """Rod i's own mass, first moment and inertia about its lower hinge (tip mass excluded by the caller)."""
    m, d, ic = model.masses[i], model.centroids[i], model.inertias[i]
    return m, m * d, ic + m * d * d


def _check_static_modal(arm, fit):
    """Every claim of static-modal against independent references (beam modes, elastica, quadrature)."""
    modes = beam_modes(arm, 3)
    sag = static_sag_elastica(arm)
    place = sensor_placement(modes)
    # the five imposed conditions, recomputed from the beam and the model (eigh in condition_residuals)
    assert fit.clamped.omega == pytest.approx(modes.omega[:2], rel=1e-9)
    assert fit.static.angles[1] == pytest.approx(sag.angle_at(place.A2), abs=1e-9)
    assert fit.static.angles[2] == pytest.approx(sag.tip_angle, abs=1e-9)
    assert fit.static.spring_moments[0] == pytest.approx(sag.root_moment, rel=1e-9)
    for name in ("S2", "S3", "M", "w1", "w2"):
        assert abs(fit.residuals[name]) < 1e-9
    assert np.isfinite(fit.residuals["R1"]) and np.isfinite(fit.residuals["R2"])
    # masses: each rod's distributed mass is its beam segment's (tip mass a point at the end of rod 3)
    m = fit.model
    l2, l3 = m.lengths[1], m.lengths[2]
    assert m.masses[1] == pytest.approx(arm.beam.rhoA * place.A1, rel=1e-12)
    assert m.masses[2] == pytest.approx(arm.beam.rhoA * (arm.beam.length - place.A1) + arm.tip_mass, rel=1e-12)
    # rigid-body inertia of rods 2-3 about O' = the beam's, by quadrature of rhoA x^2 (plus the tip)
    x = np.linspace(0.0, arm.beam.length, 20001)
    J_beam = np.trapezoid(arm.beam.rhoA * x**2, x) + arm.tip_mass * arm.beam.length**2
    a = m.inertia_coefficients
    assert a[1, 1] + 2 * a[1, 2] + a[2, 2] == pytest.approx(J_beam, rel=1e-6)
    # admissible mass distributions: 0 < d < l, 0 < Ic <= m d (l - d); rod 3 without the tip point mass
    m2, G2, J2 = _rod_moments(m, 1)
    M3, G3, J3 = _rod_moments(m, 2)
    m3, G3d, J3d = M3 - arm.tip_mass, G3 - arm.tip_mass * l3, J3 - arm.tip_mass * l3**2
    for mass, first, second, length in ((m2, G2, J2, l2), (m3, G3d, J3d, l3)):
        d = first / mass
        ic = second - mass * d * d
        assert 0 < d < length
        assert 0 < ic <= mass * d * (length - d) * (1 + 1e-9)
    assert all(v > 0 for v in m.stiffness)
    assert np.all(np.linalg.eigvalsh(fit.linear.M) > 0)


def test_static_modal_meets_both_modes_on_the_paper_arm(paper_arm, fits):
    fit = fits["static-modal"]
    _check_static_modal(paper_arm, fit)
    assert fit.conditions_used == ("S2", "S3", "M", "w1", "w2")
    # the default gives w2 up; this one does not (and both keep the statics)
    assert abs(fits["static-w1"].residuals["w2"]) > 0.1
    # the full (torque-driven) linear model keeps one real unstable pair
    poles = fit.linear.poles()
    assert np.sum(poles.real > 1e-9) == 1


def test_static_modal_is_not_the_default(paper_arm):
    assert fit_equivalent(paper_arm).method == "static-w1"
    assert "static-modal" in METHODS


def test_static_modal_fails_clearly_without_an_admissible_root(paper_arm):
    """A tip mass makes rod 3's inertia about A1 too small for the beam's J about O': no root."""
    with pytest.raises(FitError, match="no admissible static-modal fit") as info:
        fit_equivalent(paper_arm.with_tip_mass(0.5), "static-modal")
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("length, material, elevation_deg", [
    (2.0, "aluminium", 30.0), (4.2, "steel", 10.0), (4.2, "carbon", 60.0), (10.0, "aluminium", 45.0),
    (10.0, "steel", 70.0),
])
def test_static_modal_across_the_family(paper_arm, length, material, elevation_deg):
    """Fits the short and mid arms (the soft 10 m arms may have no admissible root: a clear error)."""
    E, rho, section = MATERIALS[material]
    arm = replace(paper_arm, beam=replace(paper_arm.beam, length=length, youngs_modulus=E, density=rho,
                                          section=section), elevation=math.radians(elevation_deg))
    try:
        fit = fit_equivalent(arm, "static-modal")
    except FitError as exc:
        assert "\n" not in str(exc) and "no admissible" in str(exc)
        assert length > 4.2
        return
    _check_static_modal(arm, fit)


# ----------------------------------------------------------------------------- static-hinged (torque-driven modes)

from flexarm.beam import hinged_modes  # noqa: E402
from flexarm.equivalent import HINGED_CONDITIONS, hinged_residuals  # noqa: E402


def _torque_driven_undamped(M, K):
    """Flexible frequencies of ``M q'' + K q = 0`` with the rigid (smallest |lam|) mode dropped, by a
    general eigensolver of ``M^-1 K`` (not the fit's ``eigh``)."""
    lam = np.sort(np.real(np.linalg.eigvals(np.linalg.solve(M, K))))
    lam = lam[np.argsort(np.abs(lam))][1:]
    return np.sqrt(np.sort(lam))


def _check_static_hinged(arm, fit):
    sag = static_sag_elastica(arm)
    place = sensor_placement(beam_modes(arm, 3))
    # the beam's hinged modes, independently and on a finer mesh
    beam = hinged_modes(arm, 2, elements=40)
    m = fit.model
    a = m.inertia_coefficients
    k1, k2 = m.stiffness
    K = np.array([[k1, -k1, 0.0], [-k1, k1 + k2, -k2], [0.0, -k2, k2]])
    assert _torque_driven_undamped(a, K) == pytest.approx(beam.omega, rel=1e-5)
    assert all(abs(v) < 1e-9 for v in fit.hinged.residuals.values())
    # statics imposed
    assert fit.static.angles[1] == pytest.approx(sag.angle_at(place.A2), abs=1e-9)
    assert fit.static.angles[2] == pytest.approx(sag.tip_angle, abs=1e-9)
    assert fit.static.spring_moments[0] == pytest.approx(sag.root_moment, rel=1e-9)
    for name in ("S2", "S3", "M"):
        assert abs(fit.residuals[name]) < 1e-9
    assert set(fit.residuals) == set(CONDITIONS) and all(np.isfinite(v) for v in fit.residuals.values())
    assert fit.conditions_used == ("S2", "S3", "M", "wh1", "wh2")
    # mass properties: rods 2-3 carry the beam's mass (split free), and its inertia about O'
    assert m.masses[1] + m.masses[2] == pytest.approx(arm.beam.mass + arm.tip_mass, rel=1e-12)
    x = np.linspace(0.0, arm.beam.length, 20001)
    J_beam = np.trapezoid(arm.beam.rhoA * x**2, x) + arm.tip_mass * arm.beam.length**2
    assert a[1, 1] + 2 * a[1, 2] + a[2, 2] == pytest.approx(J_beam, rel=1e-6)
    # admissible mass distributions on each rod (rod 3 without the tip point mass)
    l2, l3 = m.lengths[1], m.lengths[2]
    m2, G2, J2 = _rod_moments(m, 1)
    M3, G3, J3 = _rod_moments(m, 2)
    for mass, first, second, length in ((m2, G2, J2, l2),
                                        (M3 - arm.tip_mass, G3 - arm.tip_mass * l3, J3 - arm.tip_mass * l3**2, l3)):
        assert mass > 0
        d = first / mass
        ic = second - mass * d * d
        assert 0 < d < length
        assert 0 < ic <= mass * d * (length - d) * (1 + 1e-9)
    assert all(v > 0 for v in m.stiffness)
    # with gravity about the static state: the undamped flexible poles of the linear model
    lin = fit.linear
    assert fit.hinged.omega_loaded == pytest.approx(_torque_driven_undamped(lin.M, lin.K), rel=1e-9)
    assert np.sum(lin.poles().real > 1e-9) == (1 if arm.elevation > 0 else 0)


def test_static_hinged_meets_the_torque_driven_modes_on_the_paper_arm(paper_arm, fits):
    fit = fits["static-hinged"]
    _check_static_hinged(paper_arm, fit)
    # the clamped frequencies are left, and reported
    assert abs(fit.residuals["w1"]) > 1e-3 and abs(fit.residuals["w2"]) > 1e-3
    # the other fits miss the hinged mode 2 by far more than this one
    assert abs(fits["static-w1"].hinged.residuals["wh2"]) > 0.1


def test_static_hinged_is_not_the_default(paper_arm):
    assert fit_equivalent(paper_arm).method == "static-w1"
    assert "static-hinged" in METHODS


@pytest.mark.parametrize("method", METHODS)
def test_every_method_reports_the_hinged_frequencies(paper_arm, fits, method):
    fit = fits[method]
    assert set(fit.hinged.residuals) == set(HINGED_CONDITIONS)
    again = hinged_residuals(fit.model, beam_targets(paper_arm))
    for c in HINGED_CONDITIONS:
        assert again[c] == pytest.approx(fit.hinged.residuals[c], abs=1e-12)
    assert fit.targets.hinged_omega == pytest.approx(hinged_modes(paper_arm, 2).omega, rel=1e-12)
    # gravity (compression of the elevated arm) lowers the torque-driven frequencies
    assert np.all(fit.hinged.omega_loaded < fit.hinged.omega)


@pytest.mark.parametrize("length, material, elevation_deg, tip_mass, fits_expected", [
    (2.0, "aluminium", 30.0, 0.0, False), (4.2, "steel", 10.0, 0.0, True), (4.2, "carbon", 60.0, 0.0, False),
    (4.2, "aluminium", 45.0, 0.5, True), (10.0, "aluminium", 45.0, 0.0, False), (10.0, "steel", 70.0, 0.0, False),
])
def test_static_hinged_across_the_family(paper_arm, length, material, elevation_deg, tip_mass, fits_expected):
    """Fits or fails with a clear message; which arms have an admissible root is pinned down."""
    E, rho, section = MATERIALS[material]
    arm = replace(paper_arm, beam=replace(paper_arm.beam, length=length, youngs_modulus=E, density=rho,
                                          section=section), elevation=math.radians(elevation_deg),
                  tip_mass=tip_mass)
    try:
        fit = fit_equivalent(arm, "static-hinged")
    except FitError as exc:
        assert "\n" not in str(exc) and "no admissible static-hinged fit" in str(exc)
        assert not fits_expected
        return
    assert fits_expected
    _check_static_hinged(arm, fit)


def test_static_hinged_on_the_robustness_set(paper_arm):
    """The paper arm over the tuning's operating points (15-45 deg, tip 0-0.5 kg) all fit."""
    for elevation_deg in (15.0, 45.0):
        for tip_mass in (0.0, 0.25, 0.5):
            arm = paper_arm.with_elevation_deg(elevation_deg).with_tip_mass(tip_mass)
            _check_static_hinged(arm, fit_equivalent(arm, "static-hinged"))


def test_static_hinged_fails_clearly_without_an_admissible_root(paper_arm):
    """A 2 kg tip mass needs more inertia at rod 3 than its mass can spread: a clear FitError."""
    with pytest.raises(FitError, match="no admissible static-hinged fit") as info:
        fit_equivalent(paper_arm.with_tip_mass(2.0), "static-hinged")
    assert "\n" not in str(info.value) and "outside" in str(info.value)


def test_cli_reports_the_hinged_frequencies(capsys, fits):
    assert main(["equivalent", "--method", "static-hinged", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    h = data["hinged"]
    assert h["beam"] == pytest.approx(list(fits["static-hinged"].targets.hinged_omega))
    assert h["equivalent"] == pytest.approx(h["beam"], rel=1e-9)
    assert set(h["residuals"]) == set(HINGED_CONDITIONS)
    assert main(["equivalent", "--method", "static-hinged"]) == 0
    out = capsys.readouterr().out
    assert "hinged" in out and "wh2" in out


# ----------------------------------------------------------------------------- reviewer's fixes


@pytest.mark.parametrize("elevation_deg", [90.0, -90.0])
@pytest.mark.parametrize("method", ["static-w1", "static-hinged"])
def test_vertical_arm_error_names_the_field(paper_arm, elevation_deg, method):
    with pytest.raises(FitError) as info:
        fit_equivalent(replace(paper_arm, elevation=math.radians(elevation_deg)), method)
    assert str(info.value).startswith(
        f"arm.elevation_deg = {elevation_deg!r}: expected strictly between -90 and 90 deg")


@pytest.mark.parametrize("tip_mass", [1.0, 2.0, 5.0])
def test_lsq_at_a_bound_is_a_fit_error(paper_arm, tip_mass):
    """With a heavy tip lsq drives m2 towards zero; a parameter at its bound is no admissible fit."""
    with pytest.raises(FitError, match="bound") as info:
        fit_equivalent(paper_arm.with_tip_mass(tip_mass), "lsq")
    message = str(info.value)
    assert "\n" not in message and "no admissible" in message and "m2 = " in message


def test_lsq_with_a_light_tip_stays_interior(paper_arm):
    from flexarm.equivalent.methods.lsq import LSQ_RANGE
    arm = paper_arm.with_tip_mass(0.25)
    fit = fit_equivalent(arm, "lsq")
    m2 = fit.model.masses[1]
    segment = arm.beam.rhoA * fit.model.lengths[1]
    assert segment / LSQ_RANGE * 1.01 < m2 < segment * LSQ_RANGE / 1.01


# ----------------------------------------------------------------------------- typed rod parameters


@pytest.mark.parametrize("method", METHODS)
def test_the_fitted_rods_rebuild_the_model(paper_arm, fits, method):
    """``fit.rods`` (frozen) is what the model is built from; the tip mass is added by the model."""
    import dataclasses

    from flexarm.equivalent import RodParameters
    fit = fits[method]
    assert isinstance(fit.rods, RodParameters)
    with pytest.raises(dataclasses.FrozenInstanceError):
        fit.rods.k1 = 1.0
    assert fit.rods.model(paper_arm, fit.targets, damping=fit.model.damping) == fit.model
    assert (fit.rods.k1, fit.rods.k2) == fit.model.stiffness
    assert fit.rods.violations(fit.targets) == []
    if method in ("static-w1", "paper", "lsq"):            # uniform rods
        l2, l3 = fit.targets.rod_lengths
        assert (fit.rods.d2, fit.rods.d3) == (l2 / 2, l3 / 2)
        assert fit.rods.Ic2 == pytest.approx(fit.rods.m2 * l2**2 / 12, rel=1e-15)


def test_rod_violations_name_the_bound(paper_arm, fits):
    from dataclasses import replace as copy
    rods, t = fits["static-modal"].rods, fits["static-modal"].targets
    l2 = t.rod_lengths[0]
    assert "d2 = " in copy(rods, d2=1.5 * l2).violations(t)[0]
    assert "Ic3 = " in copy(rods, Ic3=-0.1).violations(t)[0]
    assert "not positive" in copy(rods, k2=-1.0).violations(t)[0]


def test_a_tip_mass_sits_at_the_end_of_rod_3(paper_arm):
    arm = paper_arm.with_tip_mass(0.25)
    fit = fit_equivalent(arm)
    m, rods = fit.model, fit.rods
    l3 = m.lengths[2]
    assert m.masses[2] == pytest.approx(rods.m3 + 0.25, rel=1e-15)
    assert m.masses[2] * m.centroids[2] == pytest.approx(rods.m3 * rods.d3 + 0.25 * l3, rel=1e-14)
    # inertia of rod 3 about A1: the distributed part's plus the point mass's
    J = m.inertias[2] + m.masses[2] * m.centroids[2] ** 2
    assert J == pytest.approx(rods.Ic3 + rods.m3 * rods.d3**2 + 0.25 * l3**2, rel=1e-13)


def test_methods_table_and_conditions(fits):
    assert METHODS == ("static-w1", "paper", "lsq", "static-modal", "static-hinged")
    assert fits["static-w1"].conditions_used == ("S2", "S3", "M", "w1")
    assert fits["paper"].conditions_used == ("S2", "S3", "M", "R1", "R2")
    assert fits["lsq"].conditions_used == CONDITIONS
