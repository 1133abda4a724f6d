"""The drive's backlash (electric cylinder) and the hydraulic cylinder's unequal piston areas."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

from flexarm.arm import example_arm, example_arm_text, parse_arm
from flexarm.errors import ConfigError
from flexarm.experiments.workspace import Workspace
from flexarm.sim import SimOptions, simulate

from models import ConstantDuty, assert_loops_agree


def _with(arm, **drive):
    return replace(arm, drive=replace(arm.drive, **drive))


# ----------------------------------------------------------------------------- backlash


@pytest.fixture(scope="module")
def loose():
    """The cylinder example with a non-paper tip mass and 0.3 mm of backlash, and its lqg_tuned run."""
    ws = Workspace(_with(example_arm("cylinder").with_tip_mass(0.3), backlash=3e-4))
    c = ws.controller("lqg_tuned")
    kw = dict(impact=ws.impact)
    return ws, kw, simulate(ws.discrete("torque", c.dt), c, 2.0, **kw)


def test_backlash_opens_and_obeys_its_dead_zone(loose):
    """The gap stays within the play; while it is open the cylinder carries no force; on the pushing
    flank the force pushes, on the pulling flank it pulls."""
    ws, _, r = loose
    play = ws.arm.drive.backlash
    gap = r["backlash_gap"]
    F = ws.test_arm("torque").drive.static_force + r["drive_force"]
    assert np.all(gap >= 0.0) and np.all(gap <= play)
    inside = (gap > 0.0) & (gap < play)
    assert inside.sum() > 10                         # the impact reverses the load: the play opens
    assert np.any(gap == play)                       # and the pulling flank takes the load
    scale = np.max(np.abs(F))
    assert np.max(np.abs(F[1:][inside[:-1]])) < 1e-9 * scale
    assert np.min(F[gap == 0.0]) > -1e-9 * scale
    assert np.max(F[gap == play]) < 1e-9 * scale


def test_compiled_and_reference_loops_agree_with_backlash(loose):
    ws, kw, r1 = loose
    c = ws.controller("lqg_tuned")
    r2 = simulate(ws.discrete("torque", c.dt), c, 2.0, options=SimOptions(method="reference"), **kw)
    for key in ("dtheta_tip", "duty", "nut_speed", "screw_friction", "backlash_gap", "drive_force", "current"):
        scale = max(np.max(np.abs(r1[key])), 1e-12)
        assert np.max(np.abs(r1[key] - r2[key])) < 1e-7 * scale, key


def test_a_vanishing_backlash_is_no_backlash():
    arm = example_arm("cylinder")
    runs = []
    for play in (0.0, 1e-8):
        ws = Workspace(_with(arm, backlash=play))
        c = ws.controller("lqg_tuned")
        runs.append(simulate(ws.discrete("torque", c.dt), c, 2.0, impact=ws.impact))
    a, b = runs[0]["dtheta_tip"], runs[1]["dtheta_tip"]
    assert np.max(np.abs(a - b)) < 1e-3 * np.max(np.abs(a))


def test_the_motor_runs_free_across_the_play_on_its_own_line(loose):
    """While the play is open the motor is unloaded: from the nut's speed where the flanks parted,
    ``m v' = F_i0 (d - v / v0)`` integrated finely (RK4 and the trapezoid, 50 steps a sample) over the logged duty
    gives the logged current ``stall_current (d - v / v0)`` and the motor's travel
    ``nut_travel - gap`` sample by sample."""
    ws, _, r = loose
    d = ws.arm.drive
    m, F0, v0 = d.reflected_mass, d.motor_stall_force, d.no_load_speed
    gap, duty = r["backlash_gap"], r["duty"]
    inside = (gap > 0.0) & (gap < d.backlash)
    starts = np.nonzero(inside[1:] & ~inside[:-1])[0]          # k_sep: the sample where the flanks part
    checked = 0
    for k_sep in starts:
        k = k_sep
        v = r["nut_speed"][k_sep]
        while k + 1 < len(gap) and inside[k + 1]:
            h = r.dt / 50
            travel = 0.0
            f = lambda v, k=k: F0 * (duty[k] - v / v0) / m  # noqa: E731
            for _ in range(50):
                k1 = f(v); k2 = f(v + h / 2 * k1); k3 = f(v + h / 2 * k2); k4 = f(v + h * k3)  # noqa: E702
                v_new = v + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
                travel += h * (v + v_new) / 2                 # the trapezoid on the fine steps
                v = v_new
            k += 1
            motor = r["nut_travel"] - gap
            assert motor[k] - motor[k - 1] == pytest.approx(travel, abs=1e-3 * v0 * r.dt)
            assert r["current"][k] == pytest.approx(d.stall_current * (duty[k] - v / v0), abs=1e-4 * d.stall_current)
            checked += 1
    assert checked > 10


def test_backlash_of_half_a_millimetre_keeps_the_packaged_design_within_target():
    from flexarm.analysis.metrics import run_metrics
    from flexarm.experiments.impact import run_case

    base = run_metrics(run_case(Workspace(example_arm("cylinder")), "lqg_tuned", 6.0))
    m = run_metrics(run_case(Workspace(_with(example_arm("cylinder"), backlash=5e-4)), "lqg_tuned", 6.0))
    assert m.stable and m.settle_1deg_s < 3.0
    assert m.settle_1deg_s >= base.settle_1deg_s - 0.05


def test_backlash_key_is_checked():
    text = example_arm_text("cylinder").replace("[drive]", "[drive]\nbacklash = -1e-4", 1)
    with pytest.raises(ConfigError, match="drive.backlash"):
        parse_arm(text)
    text = example_arm_text("hydraulic").replace("[drive]", "[drive]\nbacklash = 1e-4", 1)
    with pytest.raises(ConfigError, match="drive.backlash"):
        parse_arm(text)
    arm = parse_arm(example_arm_text("cylinder").replace("[drive]", "[drive]\nbacklash = 2e-4", 1))
    assert arm.drive.backlash == 2e-4


# ----------------------------------------------------------------------------- unequal piston areas


def _orifice_speed(d, opening, F):
    """The steady piston speed [m/s] from the orifice law on each metering edge (one coefficient K
    for all, a symmetric valve) and the piston's force balance, solved numerically: a second
    implementation of :meth:`DriveSpec.flow_factor` for the hydraulic cylinder."""
    A, Ar, ps, pt = d.piston_area, d.annulus_area, d.supply_pressure, d.tank_pressure

    def extend(x, F):   # returns Q_A; unknown dp_A
        def bal(dpa):
            dpb = (Ar / A) ** 2 * dpa               # Q_B = Q_A Ar / A through the same K x
            return (ps - dpa) * A - (pt + dpb) * Ar - F
        return x * math.sqrt(brentq(bal, 0.0, ps))

    def retract(x, F):  # returns Q_B; unknown dp_B
        def bal(dpb):
            dpa = (A / Ar) ** 2 * dpb
            return (pt + dpa) * A - (ps - dpb) * Ar - F
        return x * math.sqrt(brentq(bal, 0.0, ps))

    K = d.flow_gain / extend(1.0, 0.0)             # flow_gain: into the cap side at full opening, no load
    x = abs(opening)
    x = 0.0 if x <= d.deadband else (x - d.deadband) / (1.0 - d.deadband)
    return K * extend(x, F) / A if opening >= 0 else -K * retract(x, F) / Ar


@pytest.fixture(scope="module")
def rod_arm():
    """The hydraulic example with a 25 mm rod in its 40 mm bore and some tank pressure."""
    return _with(example_arm("hydraulic"), rod_area=math.pi * 0.0125 ** 2, tank_pressure=3.0e5)


@pytest.mark.parametrize("opening,F", [(1.0, 0.0), (0.6, 300.0), (0.6, -2000.0), (-1.0, 0.0), (-0.5, 300.0),
                                       (-0.8, 5000.0)])
def test_flow_per_direction_against_the_orifice_law(rod_arm, opening, F):
    d = rod_arm.drive
    assert d.speed * d.flow_factor(opening, F) == pytest.approx(_orifice_speed(d, opening, F), rel=1e-9)


def test_unequal_areas_limits_and_speeds(rod_arm):
    d = rod_arm.drive
    assert d.force_limit == pytest.approx(d.supply_pressure * d.piston_area - d.tank_pressure * d.annulus_area)
    assert d.pull_force_limit < d.force_limit
    # a symmetric valve on a differential cylinder retracts more slowly without load (cap outflow)
    assert d.retract_speed_ratio == pytest.approx(abs(_orifice_speed(d, -1.0, 0.0) / _orifice_speed(d, 1.0, 0.0)))
    assert d.retract_speed_ratio < 1.0
    sym = example_arm("hydraulic").drive
    assert sym.retract_speed_ratio == 1.0 and sym.pull_force_limit == sym.force_limit


def test_oil_spring_of_unequal_areas_against_the_chamber_pressures(rod_arm):
    d = rod_arm.drive
    L = 0.7
    A, Ar, beta, V0 = d.piston_area, d.annulus_area, d.bulk_modulus, d.dead_volume
    va, vb = V0 + A * (L - d.stroke[0]), V0 + Ar * (d.stroke[1] - L)
    dx = 1e-7
    pa = beta * math.log(va / (va - A * dx))
    pb = beta * math.log(vb / (vb + Ar * dx))
    assert d.oil_stiffness(L) == pytest.approx((A * pa - Ar * pb) / dx, rel=1e-5)
    assert d.oil_stiffness(L) < example_arm("hydraulic").drive.oil_stiffness(L)


def test_unequal_areas_in_the_loop(rod_arm):
    """The simulated steady speed per direction follows the valve's law of the unequal areas (and
    the leakage's yield about the static pressure), differently each way."""
    ws = Workspace(rod_arm)
    d = rod_arm.drive
    F_s = ws.test_arm("torque").drive.static_force
    speeds = {}
    for opening in (0.6, -0.6):
        r = simulate(ws.discrete("torque", 1e-3), ConstantDuty(opening), 1.0)
        v = float(np.mean(r["nut_speed"][-200:]))
        F = F_s + float(np.mean(r["drive_force"][-200:]))
        assert v == pytest.approx(d.speed * d.flow_factor(opening, F) - (F - F_s) / d.nut_damping, rel=2e-3)
        speeds[opening] = v
    assert abs(speeds[-0.6]) < 0.9 * speeds[0.6]
    assert_loops_agree(ws, "lqg_tuned", ("dtheta_tip", "opening", "nut_speed", "flow_factor"))


def test_rod_area_is_checked():
    text = example_arm_text("hydraulic").replace("[drive]", "[drive]\nrod_area = 2.0e-3", 1)
    with pytest.raises(ConfigError, match="drive.rod_area") as err:
        parse_arm(text)
    assert "\n" not in str(err.value)
    text = example_arm_text("cylinder").replace("[drive]", "[drive]\nrod_area = 1e-4", 1)
    with pytest.raises(ConfigError, match="drive.rod_area"):
        parse_arm(text)


def test_the_hydraulic_example_has_its_own_packaged_gains():
    from flexarm.analysis.metrics import run_metrics
    from flexarm.controllers.gains_file import PACKAGED_HYDRAULIC
    from flexarm.experiments.impact import run_case

    arm = example_arm("hydraulic")
    ws = Workspace(arm)
    assert ws.gains.source == PACKAGED_HYDRAULIC
    for case in ("adrc_tuned", "lqg_tuned"):
        assert ws.gains.provenance(case).matches(arm) is True
        m = run_metrics(run_case(ws, case, 6.0))
        assert m.stable and m.settle_1deg_s <= 1.6      # tuned for it: 1.50 s (1.59 / 1.82 s before)
    assert Workspace(example_arm("cylinder")).gains.source != PACKAGED_HYDRAULIC


def test_rod_area_is_the_rods_own_section_and_the_annulus_the_rod_sides():
    """A 40 mm bore with a 25 mm rod (docs/drive.md): ``rod_area`` is the rod's circle, the rod side's
    area the annulus between the two circles, and with no tank pressure the no-load retracting speed is
    ``sqrt(A_annulus / A)`` = 0.78 of the extending one."""
    bore, rod = math.pi / 4 * 0.040**2, math.pi / 4 * 0.025**2
    d = replace(example_arm("hydraulic").drive, piston_area=bore, rod_area=rod, tank_pressure=0.0)
    assert d.annulus_area == pytest.approx(math.pi / 4 * (0.040**2 - 0.025**2), rel=1e-12)
    assert d.pull_force_limit == pytest.approx(d.supply_pressure * math.pi / 4 * (0.040**2 - 0.025**2), rel=1e-12)
    assert d.retract_speed_ratio == pytest.approx(math.sqrt(1.0 - (25.0 / 40.0) ** 2), rel=1e-12)
    assert round(d.retract_speed_ratio, 2) == 0.78
