"""The luffing drive and the rocking chassis: geometry, motor line, self-locking, limits, chassis mode."""

import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from flexarm.arm import DriveSpec, example_arm, example_arm_text, parse_arm
from flexarm.controllers.gains_file import PACKAGED_DRIVE
from flexarm.errors import ConfigError
from flexarm.experiments.workspace import Workspace
from flexarm.sim import SimOptions, simulate
from models import ConstantDuty, assert_loops_agree


@pytest.fixture(scope="module")
def cyl():
    return Workspace(example_arm("cylinder"))


# ----------------------------------------------------------------------------- geometry


@pytest.mark.parametrize("anchor,attach,angle_deg", [((0.45, -0.30), 0.7, 30.0), ((0.2, -0.4), 0.5, -10.0),
                                                     ((-0.1, -0.3), 0.35, 60.0)])
def test_cylinder_length_and_moment_arm_against_the_pins(anchor, attach, angle_deg):
    d = DriveSpec("electric_cylinder", anchor, attach, (0.1, 2.0))
    th = math.radians(angle_deg)
    pin = attach * np.array([math.cos(th), math.sin(th)])
    L = float(np.linalg.norm(pin - np.array(anchor)))
    assert d.length(th, 0.7) == pytest.approx(L, rel=1e-12)
    # the moment arm is the distance of O from the cylinder's line, signed, and dL/dth
    direction = (pin - np.array(anchor)) / L
    perpendicular = abs(anchor[0] * direction[1] - anchor[1] * direction[0])
    assert abs(d.moment_arm(th, 0.7)) == pytest.approx(perpendicular, rel=1e-12)
    h = 1e-6
    assert d.moment_arm(th, 0.7) == pytest.approx((d.length(th + h, 0.7) - d.length(th - h, 0.7)) / (2 * h), rel=1e-7)
    assert d.moment_arm_slope(th, 0.7) == pytest.approx(
        (d.moment_arm(th + h, 0.7) - d.moment_arm(th - h, 0.7)) / (2 * h), rel=1e-6)


# ----------------------------------------------------------------------------- the arm file


def _cylinder_text(**changes):
    text = example_arm_text("cylinder")
    for key, value in changes.items():
        lines = [ln for ln in text.splitlines() if not ln.startswith(f"{key} =")]
        text = "\n".join(lines)
        text = text.replace("[drive]", f"[drive]\n{key} = {value}", 1)
    return text


def test_paper_arm_keeps_the_torque_and_a_rigid_chassis():
    from flexarm.arm import default_arm

    arm = default_arm()
    assert arm.drive.type == "torque" and arm.chassis.rigid
    assert arm.cylinder.stiffness == 5.0e4


def test_cylinder_example_derives_the_locked_spring():
    arm = example_arm("cylinder")
    r = arm.drive.moment_arm(arm.elevation, arm.root.length)
    assert arm.cylinder.stiffness == pytest.approx(5.0e6 * r * r)
    assert arm.drive.self_locking and arm.drive.friction_ratio == pytest.approx(1 / 0.3 - 1)


@pytest.mark.parametrize("changes,field,words", [
    ({"stroke": "[0.45, 0.60]"}, "drive.stroke", "reaches the static elevation"),
    ({"stall_force": "100.0"}, "drive.stall_force", "holds the arm"),
    ({"axial_stiffness": "-1.0"}, "drive.axial_stiffness", "> 0"),
    ({"anchor": "[0.2598076, 0.15]"}, "drive.anchor", "off the line of rod 1"),
    ({"stroke": "[0.9, 0.5]"}, "drive.stroke", "shortest < longest"),
])
def test_bad_drive_data_is_one_clear_line(changes, field, words):
    with pytest.raises(ConfigError) as err:
        parse_arm(_cylinder_text(**changes))
    msg = str(err.value)
    assert field in msg and words in msg and "\n" not in msg


def test_bad_drive_data_exits_2_before_any_work(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(_cylinder_text(stroke="[0.45, 0.60]"))
    run = subprocess.run([sys.executable, "-m", "flexarm", "compare", str(bad), "--json"], capture_output=True,
                         text=True, timeout=120)
    assert run.returncode == 2
    assert "drive.stroke" in run.stderr and "Traceback" not in run.stderr
    assert run.stdout == ""


def test_cylinder_with_a_cylinder_table_is_refused():
    with pytest.raises(ConfigError, match=r"\[cylinder\]"):
        parse_arm(example_arm_text("cylinder") + "\n[cylinder]\nstiffness = 1e4\n")


# ----------------------------------------------------------------------------- the test arm


def test_locked_drive_is_the_spring_of_its_geometry(cyl):
    base = cyl._built[("test arm", "base")] if ("test arm", "base") in cyl._built else None
    locked = cyl.test_arm("locked")
    base = cyl._built[("test arm", "base")] if base is None else base
    dl = locked.drive
    k = cyl.arm.drive.axial_stiffness * dl.moment_arm ** 2 - dl.static_force * dl.moment_arm_slope
    assert locked.linear.K[0, 0] - base.linear.K[0, 0] == pytest.approx(k, rel=1e-12)
    assert dl.static_force * dl.moment_arm == pytest.approx(base.holding_torque, rel=1e-12)


def test_nut_free_of_its_motor_carries_no_stiffness(cyl):
    """Condensing the nut out of the drive arm's stiffness (no motor force) leaves the bare arm
    plus the geometric term: the axial spring alone does not hold the arm."""
    drive = cyl.test_arm("torque")
    base = cyl._built[("test arm", "base")]
    K = np.array(drive.linear.K)
    i = drive.drive.i_nut
    keep = [j for j in range(drive.n) if j != i]
    Kc = K[np.ix_(keep, keep)] - np.outer(K[keep, i], K[i, keep]) / K[i, i]
    dl = drive.drive
    expected = np.array(base.linear.K)
    expected[0, 0] -= dl.static_force * dl.moment_arm_slope
    assert np.allclose(Kc, expected, rtol=1e-9, atol=1e-6 * np.abs(expected).max())


def _steady(ws, duty, seconds=1.5):
    r = simulate(ws.discrete("torque", 1e-3), ConstantDuty(duty), seconds)
    tail = slice(-200, None)
    F = ws.test_arm("torque").drive.static_force + r["drive_force"][tail]
    return r, float(np.mean(r["nut_speed"][tail])), float(np.mean(F))


def test_motor_steady_state_raising_follows_the_speed_load_line(cyl):
    d = cyl.arm.drive
    for duty in (0.3, 1.0):
        r, v, F = _steady(cyl, duty)
        assert v == pytest.approx(d.no_load_speed * (duty - F / d.stall_force), rel=2e-3)
        assert np.all(np.abs(r["duty"]) <= 1.0)


def test_self_locking_holds_in_the_band_and_lowers_beyond(cyl):
    d = cyl.arm.drive
    F_s = cyl.test_arm("torque").drive.static_force
    up, down = F_s / d.stall_force, F_s * (2 * d.efficiency - 1) / d.stall_force   # the band's edges
    assert down < 0.0 < up
    for duty in (0.0, 0.8 * up, 0.8 * down):
        r, v, _ = _steady(cyl, duty, 0.5)
        assert np.max(np.abs(r["nut_speed"])) < 1e-12 and np.all(r["nut_stuck"] == 1.0)
    r, v, F = _steady(cyl, -0.5)
    assert v == pytest.approx(d.no_load_speed * (-0.5 - F * (2 * d.efficiency - 1) / d.stall_force), rel=2e-3)


def test_a_backdrivable_screw_sinks_at_zero_duty():
    arm = example_arm("cylinder")
    arm = replace(arm, drive=replace(arm.drive, efficiency=0.9))
    ws = Workspace(arm)
    r, v, F = _steady(ws, 0.0)
    d = arm.drive
    assert v < 0.0
    assert v == pytest.approx(d.no_load_speed * (-F * (2 * d.efficiency - 1) / d.stall_force), rel=2e-3)


def test_holding_the_drive_is_the_locked_arm(cyl):
    """The nut held by the drive step (each sample) against the nut removed from the model."""
    held = simulate(cyl.discrete("torque", 1e-3), None, 3.0, impact=cyl.impact, options=SimOptions(hold_drive=True))
    locked = simulate(cyl.test_arm("locked"), None, 3.0, impact=cyl.impact)
    a, b = held["dtheta_tip"], locked["dtheta_tip"]
    assert np.max(np.abs(held["nut_speed"])) < 1e-12
    assert np.max(np.abs(a - b)) < 0.02 * np.max(np.abs(b))


def test_compiled_and_reference_loops_agree_on_the_drive(cyl):
    assert_loops_agree(cyl, "lqr", ("dtheta_tip", "duty", "nut_speed", "screw_friction"))


def test_every_limit_holds_in_the_logs(cyl):
    """Duty, speed, stroke and stall force, read from the time series of a saturating run."""
    from flexarm.experiments.impact import run_case

    d = cyl.arm.drive
    r = run_case(cyl, "lqr", 6.0)
    dl = cyl.test_arm("torque").drive
    duty, v = r["duty"], r["nut_speed"]
    assert np.max(np.abs(duty)) == pytest.approx(1.0)          # the duty limit is reached ...
    assert np.all(np.abs(duty) <= 1.0)                        # ... and holds
    assert np.all(np.abs(r["u"]) <= 1.0)
    assert np.max(np.abs(v)) <= d.no_load_speed * 1.01
    length = dl.static_length + r["nut_travel"]
    lo, hi = d.stroke
    assert np.all(length >= lo - d.no_load_speed * r.dt) and np.all(length <= hi + d.no_load_speed * r.dt)
    # the current never exceeds the stall current by more than the back-EMF of the speed
    assert np.all(np.abs(r["current"]) <= d.stall_current * (1.0 + np.abs(v) / d.no_load_speed) + 1e-9)
    # while the nut moves out steadily (no acceleration), the thrust is within the stall force at that duty
    a = np.gradient(v, r.dt)
    F = dl.static_force + r["drive_force"]
    steady = (v > 1e-4) & (np.abs(a) < 1e-3 * d.stall_force / d.reflected_mass)
    assert np.all(F[steady] <= d.stall_force * duty[steady] * 1.01 + 1.0)


def test_stroke_end_stops_the_nut():
    arm = example_arm("cylinder")
    ws0 = Workspace(arm)
    L_s = ws0.test_arm("torque").drive.static_length
    arm = replace(arm, drive=replace(arm.drive, stroke=(arm.drive.stroke[0], L_s + 0.01)))
    ws = Workspace(arm)
    r = simulate(ws.discrete("torque", 1e-3), ConstantDuty(1.0), 2.0)
    assert np.max(r["nut_travel"]) <= 0.01 + arm.drive.no_load_speed * 1e-3
    assert np.max(r["nut_travel"]) > 0.0099
    assert np.all(np.abs(r["nut_speed"][-500:]) < 1e-12)


# ----------------------------------------------------------------------------- the chassis


def test_chassis_rocking_mode_is_between_2_and_4_hz_and_the_root_sensor_sees_it():
    ws = Workspace(example_arm("chassis"))
    locked = ws.test_arm("locked")
    f = locked.frequencies() / (2 * np.pi)
    # the mode in which the chassis moves most
    from scipy.linalg import eig

    lam, V = eig(locked.linear.K, locked.linear.M)
    i_phi = locked.drive.i_chassis
    share = np.abs(V[i_phi]) / np.linalg.norm(V, axis=0)
    rocking = np.sqrt(np.abs(lam[np.argmax(share)].real)) / (2 * np.pi)
    assert 2.0 <= rocking <= 4.0
    assert np.any(np.isclose(f, rocking, rtol=1e-6))
    r = simulate(locked, None, 3.0, impact=ws.impact)
    assert np.max(np.abs(r["chassis_angle"])) > 0.0
    assert np.corrcoef(r["chassis_angle"], r["dtheta1"])[0, 1] > 0.9     # rod 1 rocks with the chassis


def test_chassis_example_stays_stable_with_the_drive_designs():
    from flexarm.analysis.metrics import run_metrics
    from flexarm.experiments.impact import run_case

    ws = Workspace(example_arm("chassis"))
    for case in ("free", "lqr"):
        assert run_metrics(run_case(ws, case, 8.0)).stable, case


def test_a_non_paper_arm_with_the_cylinder():
    """Elevation 45 deg and 0.5 kg at the tip: the drive still holds and the loop settles."""
    from flexarm.analysis.metrics import run_metrics
    from flexarm.experiments.impact import run_case

    arm = example_arm("cylinder").with_elevation_deg(45.0).with_tip_mass(0.5)
    ws = Workspace(arm)
    assert ws.test_arm("torque").drive.static_force > 0.0
    m = run_metrics(run_case(ws, "lqr", 8.0))
    assert m.stable and m.settle_1deg_s < 8.0


@pytest.mark.slow
def test_packaged_drive_design_meets_the_targets_at_the_nine_points():
    """The drive's gains file (lqg_tuned, designed once on the nominal cylinder example): below
    1 deg within 3 s on the nominal arm and within 4 s at 15/30/45 deg x 0/0.25/0.5 kg."""
    from flexarm.analysis.metrics import run_metrics
    from flexarm.experiments.impact import run_case

    nominal = Workspace(example_arm("cylinder"))
    assert nominal.gains.source == PACKAGED_DRIVE
    spec = nominal.spec("lqg_tuned")
    times = {}
    for elev in (15.0, 30.0, 45.0):
        for tip in (0.0, 0.25, 0.5):
            ws = Workspace(nominal.arm.with_elevation_deg(elev).with_tip_mass(tip), nominal.gains)
            r = run_case(ws, spec, 8.0, design=nominal)
            m = run_metrics(r)
            assert m.stable
            assert np.all(np.abs(r["duty"]) <= 1.0)
            times[(elev, tip)] = m.settle_1deg_s
    assert times[(30.0, 0.0)] <= 3.0
    assert max(times.values()) <= 4.0


def test_drive_step_source_is_pinned_for_the_compiled_cache():
    """numba's cache does not see a change of the drive step: _kernel pins its source (edit both)."""
    import hashlib
    import inspect

    from flexarm.plant.drive_step import drive_step
    from flexarm.sim import _kernel

    got = hashlib.sha256(inspect.getsource(drive_step).encode()).hexdigest()
    assert got == _kernel.DRIVE_SOURCE_SHA256, "drive_step changed: update DRIVE_SOURCE_SHA256 in sim/_kernel.py"


# ----------------------------------------------------------------------------- the hydraulic cylinder


def test_oil_spring_against_the_chamber_pressures():
    """The oil column's stiffness against the two chambers' pressures, p = p0 + beta ln(V0 / V),
    after a small piston displacement."""
    d = example_arm("hydraulic").drive
    L = 0.7
    A, beta, V0 = d.piston_area, d.bulk_modulus, d.dead_volume
    va, vb = V0 + A * (L - d.stroke[0]), V0 + A * (d.stroke[1] - L)
    dx = 1e-7
    pa = beta * math.log(va / (va - A * dx))         # chamber A compressed by the piston's advance
    pb = beta * math.log(vb / (vb + A * dx))         # chamber B expanded
    k = A * (pa - pb) / dx
    assert d.oil_stiffness(L) == pytest.approx(k, rel=1e-5)
    # it stiffens toward the ends of the stroke
    assert d.oil_stiffness(d.stroke[0] + 0.01) > d.oil_stiffness(L)
    arm = example_arm("hydraulic")
    r = d.moment_arm(arm.elevation, arm.root.length)
    ks = 1.0 / (1.0 / d.oil_stiffness(d.length(arm.elevation, arm.root.length)) + 1.0 / d.axial_stiffness)
    assert arm.cylinder.stiffness == pytest.approx(ks * r * r, rel=1e-12)


def test_hydraulic_steady_speed_follows_the_valve_and_the_pressure():
    ws = Workspace(example_arm("hydraulic"))
    d = ws.arm.drive
    for opening in (0.5, -0.7):
        r, v, F = _steady(ws, opening, 1.0)
        x = (abs(opening) - d.deadband) / (1.0 - d.deadband) * np.sign(opening)
        drop = 1.0 - np.sign(opening) * F / d.force_limit
        F_s = ws.test_arm("torque").drive.static_force
        expected = d.speed * x * math.sqrt(drop) - (F - F_s) / d.nut_damping
        assert v == pytest.approx(expected, rel=2e-3)
        assert np.all(np.abs(r["opening"]) <= 1.0)
    # inside the deadband the valve is closed: only the leakage moves the piston
    r, v, F = _steady(ws, 0.8 * d.deadband, 1.0)
    assert abs(v) < 1e-3 * d.speed


def test_hydraulic_bad_pressure_is_one_line():
    text = example_arm_text("hydraulic").replace("supply_pressure = 1.6e7", "supply_pressure = 1.0e5")
    with pytest.raises(ConfigError, match="drive.supply_pressure") as err:
        parse_arm(text)
    assert "\n" not in str(err.value)
    text = example_arm_text("hydraulic") + "\n"
    with pytest.raises(ConfigError, match="drive.stall_force"):
        parse_arm(text.replace("[drive]", "[drive]\nstall_force = 3000.0", 1))


def test_hydraulic_designs_settle_and_hold_their_limits():
    from flexarm.analysis.metrics import run_metrics
    from flexarm.experiments.impact import run_case

    ws = Workspace(example_arm("hydraulic"))
    r = run_case(ws, "lqg_tuned", 6.0)
    m = run_metrics(r)
    assert m.stable and m.settle_1deg_s < 3.0
    d = ws.arm.drive
    assert np.all(np.abs(r["opening"]) <= 1.0)
    assert np.max(np.abs(r["nut_speed"])) <= d.speed * math.sqrt(2.0)
    assert np.max(np.abs(r["load_pressure"])) < d.supply_pressure


def test_the_packaged_drive_gains_record_the_cylinder_example():
    arm = example_arm("cylinder")
    ws = Workspace(arm)
    assert ws.gains.source == PACKAGED_DRIVE
    for case in ("adrc_tuned", "lqg_tuned"):
        assert ws.gains.provenance(case).matches(arm) is True
        assert ws.gains.provenance(case).matches(arm.with_tip_mass(0.3)) is False
