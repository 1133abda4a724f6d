"""The Exudyn plant's cylinder drives, rocking chassis, inertial sensors and co-rotated damping,
each against the linear test arm (an independent model of the same arm file) on arms that are not
the paper's: the packaged cylinder, hydraulic and chassis examples (with a tip mass or another
elevation) and the paper arm with a tip mass.  Runs are a few simulated seconds."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import eigh

from flexarm.arm.reading import example_arm
from flexarm.errors import ConfigError
from flexarm.experiments import Workspace
from flexarm.experiments.impact import run_case
from flexarm.plant.damping_models import DampingModel
from flexarm.plant.sensors import Sensors, arm_with_sensors

pytest.importorskip("exudyn")

from flexarm.analysis.settling_margin import tip_settling_margins
from flexarm.experiments.exudyn import run_case_exudyn
from flexarm.tuning.plant_check import check_on_plants
from flexarm.plant.exudyn import ArmSystem, ExudynOptions
from flexarm.plant.exudyn.damping import CoRotatedDamping
from flexarm.sim.exudyn_loop import simulate_exudyn


def _settle(result) -> float:
    return tip_settling_margins(result, (1.0,))[1.0].settle_time


def _close(a: float, b: float) -> bool:
    """The issue's rule: within 10 % or 0.3 s, whichever is larger."""
    return abs(a - b) <= max(0.1 * abs(b), 0.3)


# ---------------------------------------------------------------- the cylinders and the chassis

def test_locked_cylinder_frequencies_and_static_thrust_agree():
    """The held nut is a spring ``k_a r^2 - F_s r'`` at O on the linear arm, an exact strut on Exudyn:
    the locked arm's first two frequencies within 0.5 %, the static thrust within 0.5 %
    (the cylinder example at 40 deg with a 0.2 kg tip mass)."""
    arm = example_arm("cylinder").with_elevation_deg(40.0).with_tip_mass(0.2)
    ws = Workspace(arm)
    lin = ws.test_arm("locked")
    w_lin = np.sqrt(eigh(lin.linear.K, lin.linear.M, eigvals_only=True)[:2])
    system = ArmSystem(arm, "locked", None, None, ExudynOptions())
    statics = system.solve_static()
    w_exu = system.frequencies()[:2]
    np.testing.assert_allclose(w_exu, w_lin, rtol=5e-3)
    thrust = system.drive.F_s
    assert thrust == pytest.approx(lin.drive.static_force, rel=5e-3)
    assert thrust * system.drive.r_s == pytest.approx(statics.holding_torque, rel=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("example", ["cylinder", "hydraulic"])
def test_packaged_drive_design_agrees_on_both_plants(example):
    """``lqg_tuned`` (duty / opening, the packaged drive gains) on the example with a 0.1 kg tip mass:
    the nut travel within 2 % of its peak, the tip within 0.5 deg, the below-1-deg time by the issue's rule."""
    arm = example_arm(example).with_tip_mass(0.1)
    ws = Workspace(arm)
    rl = run_case(ws, "lqg_tuned", 3.0)
    re = run_case_exudyn(ws, "lqg_tuned", 3.0)
    assert not re.diverged and re.info["plant"] == "exudyn" and re.root == rl.root == "drive"
    travel = np.max(np.abs(rl["nut_travel"]))
    assert travel > 1e-3                                      # the nut does move
    assert np.max(np.abs(re["nut_travel"] - rl["nut_travel"])) < 0.02 * travel
    assert np.max(np.abs(np.degrees(re["dtheta_tip"] - rl["dtheta_tip"]))) < 0.5
    assert np.nanmax(np.abs(re["u"])) <= 1.0 + 1e-12 or np.nanmax(np.abs(re["duty" if example == "cylinder"
                                                                           else "opening"])) <= 1.0
    assert math.isfinite(_settle(rl)) and _close(_settle(re), _settle(rl))
    for key in ("drive_force", "nut_speed", "cylinder_speed", "nut_stuck"):
        assert key in re.signals and re.units[key] == rl.units[key]


def _chassis_arm(drive):
    if drive == "cylinder":
        return example_arm("chassis").with_elevation_deg(35.0)
    return replace(example_arm("paper").with_tip_mass(0.2), chassis=example_arm("chassis").chassis)


@pytest.mark.slow
@pytest.mark.parametrize("drive", ["cylinder", "torque"])
def test_rocking_chassis_agrees_on_both_plants(drive):
    """The chassis example's chassis (its rocking mode near 3 Hz) under the electric cylinder at 35 deg,
    and under the torque source on the paper arm with 0.2 kg, motor locked after the impact: the
    chassis angle's, the root's and the drive torque's peaks within 10 % of the linear arm's."""
    ws = Workspace(_chassis_arm(drive))
    rl = run_case(ws, "free", 1.5)
    re = run_case_exudyn(ws, "free", 1.5)
    for key in ("chassis_angle", "dtheta1", "torque"):
        peak_l, peak_e = np.max(np.abs(rl[key])), np.max(np.abs(re[key]))
        assert peak_l > 1e-5
        assert peak_e == pytest.approx(peak_l, rel=0.1)


# ---------------------------------------------------------------- the inertial sensors

def _sensor_arm(kind):
    arm = example_arm("paper").with_tip_mass(0.3)
    return arm_with_sensors(arm, Sensors(rate=None, noise=0.0, quantisation=0.0, delay=0.0, kind=kind, filter_hz=40.0,
                                         fusion_time=1.0, accel_noise=0.0, gyro_noise=0.0, gyro_bias=0.0,
                                         misalignment=0.01, accel_gate=0.0, accel_bias=0.0,
                                         accel_walk=0.0, gyro_walk=0.0, scale_error=0.0, cross_axis=0.0))


def _assert_readings_agree(rl, re, kind):
    """The linear (``rl``) and Exudyn (``re``) readings of the sensors misaligned by 0.01 rad: at rest
    the section angle plus the misalignment (to 1e-7 rad) and the same on both plants (0.01 deg);
    the deviations from rest within 10 % (``dynamic``) / 25 % (``static``) in RMS.  Returns Exudyn's
    three deviations."""
    tol = 0.1 if kind == "dynamic" else 0.25
    out = []
    for i, true in zip((1, 2, 3), ("theta1", "theta_A2", "theta_tip")):
        ml, me = rl[f"meas{i}"], re[f"meas{i}"]
        assert me[0] == pytest.approx(re[true][0] + 0.01, abs=1e-7)
        assert me[0] == pytest.approx(ml[0], abs=math.radians(0.01))
        dl, de = ml - ml[0], me - me[0]
        assert np.sqrt(np.mean((de - dl) ** 2)) < tol * np.sqrt(np.mean(dl ** 2))
        out.append(de)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["static", "dynamic"])
def test_inertial_sensors_agree_on_a_small_motion(kind):
    """A tenth of the impact on the motor-locked arm with a tip mass, sensors misaligned by 0.01 rad:
    the readings at rest are the section angles plus the misalignment on both plants, and the
    readings' deviations (several degrees of acceleration error for ``static``, far beyond the true
    swing) agree in RMS within 10 % (``dynamic``) / 25 % (``static``; its higher modes ring at
    frequencies the two beam models place differently) on every sensor.  Without the fusion's
    acceleration gate: a switch that small differences flip (the closed loop with the gated preset
    is in docs/plants.md)."""
    arm = _sensor_arm(kind)
    ws = Workspace(arm)
    impact = replace(ws.impact, peak_force=0.1 * ws.impact.peak_force)
    rl = run_case(ws, "free", 2.0, impact=impact)
    re = simulate_exudyn(arm, None, 2.0, impact=impact, root="locked", options=ExudynOptions(damping=ws.damping))
    assert re.info["sensors"]["kind"] == kind
    deviations = _assert_readings_agree(rl, re, kind)
    if kind == "static":                     # the accelerometer error dominates what the tip sensor reads
        assert np.max(np.abs(deviations[2])) > 3.0 * np.max(np.abs(re["dtheta_tip"]))


@pytest.mark.slow
def test_the_axes_scale_and_cross_axis_errors_are_the_same_on_both_plants():
    """Axes with exaggerated scale-factor and cross-axis errors (30 %, so that leaving them out of
    either plant's deviations breaks the 10 % rule): the readings at rest equal on both plants and
    moved from the error-free ones (``atan2`` of the sensed static force), the deviations' RMS within
    10 % between the plants, as for the error-free sensors (rest within 0.01 deg, the rule above)."""
    arm = _sensor_arm("dynamic")
    errs = replace(arm.sensors, scale_error=0.3, cross_axis=0.3, seed=4)
    ws, ws0 = Workspace(replace(arm, sensors=errs)), Workspace(arm)
    impact = replace(ws.impact, peak_force=0.1 * ws.impact.peak_force)
    rl, rl0 = run_case(ws, "free", 2.0, impact=impact), run_case(ws0, "free", 2.0, impact=impact)
    re = simulate_exudyn(ws.arm, None, 2.0, impact=impact, root="locked", options=ExudynOptions(damping=ws.damping))
    for i in (1, 2, 3):
        ml, me, m0 = rl[f"meas{i}"], re[f"meas{i}"], rl0[f"meas{i}"]
        assert me[0] == pytest.approx(ml[0], abs=math.radians(0.01))      # the rule above between the plants
        assert ml[0] == pytest.approx(ws.readings_at_rest()[i - 1], abs=1e-12)
        assert abs(ml[0] - m0[0]) > math.radians(0.5)
        dl, de, d0 = ml - ml[0], me - me[0], m0 - m0[0]
        assert np.sqrt(np.mean((de - dl) ** 2)) < 0.1 * np.sqrt(np.mean(dl ** 2))
        assert np.sqrt(np.mean((dl - d0) ** 2)) > 0.1 * np.sqrt(np.mean(d0 ** 2))    # the errors do show


@pytest.mark.slow
@pytest.mark.parametrize("kind, case", [("static", "free"), ("dynamic", "free"), ("dynamic", "lqg_tuned")])
def test_inertial_sensors_agree_with_a_cylinder_on_a_rocking_chassis(kind, case):
    """The chassis example (electric cylinder, chassis rocking near 3 Hz) at 35 deg with a 0.3 kg tip
    mass, sensors misaligned by 0.01 rad, a tenth of the impact (as above: the full one turns the
    specific force through +-180 deg, where atan2 wraps): on the arm with the nut held (``free``: the
    cylinder a spring to the rocking chassis) and under ``lqg_tuned`` (the nut driven by the duty,
    the packaged drive gains reading the sensors).  The linear plant's outputs of the drive's test
    arm against Exudyn's exact readings, by the rule of the motor-locked check above (rest within
    0.01 deg, deviations' RMS within 10 % ``dynamic`` / 25 % ``static``, the static kind behind a
    5 Hz low-pass instead of 40 Hz)."""
    arm = example_arm("chassis").with_elevation_deg(35.0).with_tip_mass(0.3)
    sensors = _sensor_arm(kind).sensors
    if kind == "static":       # its readings are the accelerations of the higher modes the two beam models
        sensors = replace(sensors, filter_hz=5.0)          # place differently (40 Hz: 27-67 % apart)
    ws = Workspace(arm_with_sensors(arm, sensors))
    impact = replace(ws.impact, peak_force=0.1 * ws.impact.peak_force)
    rl = run_case(ws, case, 2.0, impact=impact)
    re = run_case_exudyn(ws, case, 2.0, impact=impact)
    assert re.info["sensors"]["kind"] == kind and rl.root == re.root == ("locked" if case == "free" else "drive")
    assert np.max(np.abs(rl["chassis_angle"])) > 1e-5          # the chassis does rock
    if case != "free":
        assert np.max(np.abs(rl["nut_travel"])) > 1e-5         # the nut does move
    _assert_readings_agree(rl, re, kind)


# ---------------------------------------------------------------- co-rotated damping

def test_co_rotated_damping_leaves_a_rigid_rotation_undamped_at_any_angle():
    """``C(phi) = R C0 R^T`` times the velocity of a rigid rotation of the arm turned by ``phi``
    is zero (the fixed matrix's is not), on the paper arm with a tip mass at 20 deg."""
    arm = example_arm("paper").with_elevation_deg(20.0).with_tip_mass(0.4)
    system = ArmSystem(arm, "torque", DampingModel("modal", 0.005), None, ExudynOptions())
    system.solve_static()
    damper = system.damper
    assert isinstance(damper, CoRotatedDamping)
    mbs, exu = system.mbs, system.exu
    q = np.asarray(mbs.systemData.GetODE2Coordinates()) + np.asarray(
        mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Reference))
    idx = np.concatenate([mbs.GetNodeODE2Index(n) + np.arange(len(mbs.GetNodeOutput(
        n, exu.OutputVariableType.Coordinates))) for n in system.ode2_nodes])
    x = q[idx]
    phi = math.radians(35.0)
    c, s = math.cos(phi), math.sin(phi)
    G = np.zeros(len(x))
    G[2] = 1.0
    for j in range(3, len(x), 2):                              # d/dphi of every turned planar vector
        X, Y = c * x[j] - s * x[j + 1], s * x[j] + c * x[j + 1]
        G[j], G[j + 1] = -Y, X
    scale = np.max(np.abs(damper.C0)) * np.max(np.abs(G))
    assert np.max(np.abs(damper.matrix(phi) @ G)) < 1e-9 * scale
    assert np.max(np.abs(damper.C0 @ G)) > 1e-3 * scale


@pytest.mark.slow
def test_co_rotated_damping_does_not_brake_a_large_move_and_leaves_the_impact_unchanged():
    """A 30 -> 55 deg luffing move on Exudyn with modal damping: the fixed matrix brakes the move
    (tracking error of degrees), the co-rotated one does not (below half a degree); on the small
    impact the two agree within 0.05 deg (the paper arm with a tip mass)."""
    from flexarm.experiments.moves import MoveOptions, run_move

    arm = example_arm("paper").with_tip_mass(0.1)
    err = {}
    for co in (True, False):
        opts = MoveOptions(plant="exudyn", tail=2.0, exudyn_options=ExudynOptions(co_rotated_damping=co))
        move = run_move(arm, 30.0, 55.0, 4.0, opts)
        err[co] = move.metrics.tracking_error_deg
    assert err[True] < 0.5 < 2.0 < err[False]
    ws = Workspace(arm)
    tips = [run_case_exudyn(ws, "lqg_tuned", 1.5, options=ExudynOptions(co_rotated_damping=co))["dtheta_tip"]
            for co in (True, False)]
    assert np.max(np.abs(np.degrees(tips[0] - tips[1]))) < 0.05


# ---------------------------------------------------------------- tune's check of its winner

@pytest.mark.slow
def test_check_on_plants_reports_one_design_on_both():
    arm = example_arm("paper").with_tip_mass(0.2)
    ws = Workspace(arm)
    spec = ws.gains.spec("lqg_tuned")
    gap = check_on_plants(ws, spec, 3.0)
    assert math.isfinite(gap.linear.settle_time) and math.isfinite(gap.exudyn.settle_time)
    assert _close(gap.exudyn.settle_time, gap.linear.settle_time)
    assert set(gap.as_dict()) >= {"linear", "exudyn", "gap_s", "linear_peak_tip_deg", "exudyn_peak_tip_deg"}


def test_tune_check_plant_is_an_option_checked_before_work(without_exudyn, capsys):
    from flexarm.cli import main

    assert main(["tune", "--controller", "pid", "--check-plant", "exudyn", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--check-plant" in err and "exudyn==" in err and "Traceback" not in err
    with pytest.raises(ConfigError):
        ExudynOptions(substeps=0)


@pytest.mark.slow
def test_tune_check_plant_prints_the_winner_on_both_plants(tmp_path, capsys):
    """``tune --check-plant exudyn`` after a one-point search on a 3.6 m beam: the JSON's two plants,
    and the text line that gives the same numbers."""
    import json
    import math

    from flexarm.cli import main

    arm = tmp_path / "arm.toml"
    assert main(["init", str(arm)]) == 0
    text = arm.read_text().replace("length = 4.2 ", "length = 3.6 ")  # not the paper's arm: a shorter beam
    assert "length = 3.6" in text
    arm.write_text(text)
    capsys.readouterr()
    argv = ["tune", str(arm), "--controller", "lqg", "--elevations", "30", "--tip-masses", "0", "--duration", "3",
            "--maxiter", "0", "--starts", "1", "--check-plant", "exudyn", "--quiet", "--json"]
    assert main(argv) == 0
    check = json.loads(capsys.readouterr().out)["check_plant"]
    assert check["plant"] == "exudyn" and not check["linear_diverged"] and not check["exudyn_diverged"]
    lin, exu = check["linear"]["settle_time"], check["exudyn"]["settle_time"]
    assert lin is not None and exu is not None and 0.0 < lin < 3.0 and 0.0 < exu < 3.0
    assert math.isclose(check["gap_s"], exu - lin, abs_tol=1e-9) and abs(check["gap_s"]) < 0.3
    assert main(argv[:-1]) == 0  # the text: one line with both plants' times
    line = next(s for s in capsys.readouterr().out.splitlines() if s.startswith("the winner on the nominal arm"))
    assert f"linear plant {lin:.3f} s" in line and f"on exudyn {exu:.3f} s" in line
