"""The raw 6-axis IMU (``[sensors] kind = "raw"``): the controller receives the specific force and
rates themselves, and the sensor-aware LQG takes them as linear outputs of its model."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from flexarm.arm import default_arm
from flexarm.errors import ConfigError
from flexarm.experiments import Workspace, run_case
from flexarm.plant import HalfSineImpact, build_linearised_arm
from flexarm.plant.sensors import PRESETS, Sensors, arm_with_sensors, gyro_biases, sensor_dynamics
from flexarm.sim import SimOptions, simulate
from flexarm.sim.result import RAW_SIGNALS

DT = 1e-3


def _bare(kind, **values):
    """A sensor of ``kind`` without noise, bias or resolution."""
    base = dict(filter_hz=10.0, fusion_time=1.0, accel_noise=0.0, gyro_noise=0.0, gyro_bias=0.0, accel_gate=0.0,
                accel_resolution=0.0, gyro_resolution=0.0, accel_bias=0.0, accel_walk=0.0, gyro_walk=0.0,
                scale_error=0.0, cross_axis=0.0)
    return Sensors(kind=kind, **{**base, **values})


@pytest.fixture(scope="module")
def locked():
    """Not the paper's arm: elevated, a tip mass, motor locked."""
    return build_linearised_arm(default_arm().with_elevation_deg(20.0).with_tip_mass(2.0), "locked", elements=10)


def test_the_preset_and_its_nine_readings():
    s = PRESETS["raw"]
    assert s.kind == "raw" and s.n_readings == 9 and s.rate == 100.0
    q = s.resolutions()
    assert q.shape == (9,) and np.all(q > 0.0)
    assert q[0] == pytest.approx(12 * 9.80665 / 2**16) and q[2] == pytest.approx(math.radians(500.0) / 2**16)
    assert PRESETS["dynamic"].n_readings == 3 and np.all(PRESETS["dynamic"].resolutions() == PRESETS["dynamic"].quantisation)
    assert len(RAW_SIGNALS) == 9 and RAW_SIGNALS[:3] == ("meas_fx1", "meas_fy1", "meas_rate1")


@pytest.mark.parametrize("elevation", [20.0, 45.0])
def test_a_static_tilt_reads_g_sin_and_cos_of_the_angle(elevation):
    """At rest the accelerometer reads gravity in its frame, ``g (sin psi, cos psi)`` with ``psi``
    the section's angle plus the misalignment (closed form), and each gyro its bias alone."""
    ta = build_linearised_arm(default_arm().with_elevation_deg(elevation).with_tip_mass(1.0), "locked", elements=8)
    mu = math.radians(0.4)
    s = _bare("raw", misalignment=mu, gyro_bias=math.radians(0.5), seed=4)
    r = simulate(ta, None, 0.2, options=SimOptions(dt=DT, sensors=s))
    g, psi, b = ta.arm.gravity, np.asarray(ta.static_angles) + mu, gyro_biases(s)
    for i in range(3):
        np.testing.assert_allclose(r[f"meas_fx{i + 1}"], g * math.sin(psi[i]), rtol=0, atol=1e-12)
        np.testing.assert_allclose(r[f"meas_fy{i + 1}"], g * math.cos(psi[i]), rtol=0, atol=1e-12)
        np.testing.assert_allclose(r[f"meas_rate{i + 1}"], b[i], rtol=0, atol=1e-15)
        assert math.atan2(r[f"meas_fx{i + 1}"][-1], r[f"meas_fy{i + 1}"][-1]) == pytest.approx(psi[i], abs=1e-12)
    assert "meas1" not in r.signals
    assert np.all(np.abs(b) > 0.0)
    dyn = sensor_dynamics(ta, s)
    np.testing.assert_allclose(dyn.reading_at_rest()[2::3], b, rtol=0, atol=0)     # what a controller tares on


def test_a_rigid_rotation_at_constant_rate_reads_its_rate_on_every_gyro():
    """The arm turned rigidly about O at ``w``: every gyro reads ``w`` once its low-pass has settled
    (a fast filter: a few samples), within the little the arm decelerates meanwhile."""
    ta = build_linearised_arm(default_arm().with_tip_mass(0.5), "torque", elements=8)
    w = 0.37
    x0 = np.concatenate([np.zeros(ta.n), np.eye(ta.n)[0] * w])
    dt = 1e-5
    r = simulate(ta, None, 3e-4, initial_state=x0, options=SimOptions(dt=dt, sensors=_bare("raw", filter_hz=2e4)))
    for i in range(3):
        rate = r[f"meas_rate{i + 1}"]
        assert abs(rate[0]) < 1e-12                                     # the filter starts at rest
        np.testing.assert_allclose(rate[5:], w, rtol=2e-3)
    np.testing.assert_allclose(r["dtheta_tip"][10], w * 10 * dt, rtol=1e-2)   # the arm does turn at w


def test_the_raw_readings_tilt_is_the_static_inclinometers(locked):
    """``atan2`` of the raw readings (no noise) is what the accelerometer-only inclinometer reads, an
    independent path (its on-board ``atan2``) whose modal acceleration error tests/test_sensor_kinds.py
    checks against a closed form; the plant is not touched by the kind."""
    from scipy.linalg import eigh

    lam, Phi = eigh(locked.linear.K, locked.linear.M)
    mode = Phi[:, 0] / (locked.linear.C_out[2] @ Phi[:, 0]) * 1e-3
    x0 = np.concatenate([mode, np.zeros(locked.n)])
    raw = simulate(locked, None, 1.0, initial_state=x0, options=SimOptions(dt=DT, sensors=_bare("raw", filter_hz=200.0)))
    st = simulate(locked, None, 1.0, initial_state=x0, options=SimOptions(dt=DT, sensors=_bare("static", filter_hz=200.0)))
    for i in range(3):
        tilt = np.arctan2(raw[f"meas_fx{i + 1}"], raw[f"meas_fy{i + 1}"])
        np.testing.assert_allclose(tilt, st[f"meas{i + 1}"], rtol=0, atol=1e-13)
    np.testing.assert_array_equal(raw["theta_tip"], st["theta_tip"])
    assert np.max(np.abs(raw["meas_fx3"] - raw["meas_fx3"][0])) > 1e-3      # the mode is seen


@pytest.fixture(scope="module")
def raw_ws():
    return Workspace(arm_with_sensors(default_arm(), "raw"))


def _impact(ta):
    return HalfSineImpact(peak_force=100.0, duration=0.02, start=0.05, position=ta.force_position)


def test_compiled_equals_reference_and_is_deterministic(raw_ws):
    ctl = raw_ws.controller("lqr_sensed")
    assert ctl.theta_ref.shape == (9,) and ctl.Cy.shape[0] == 9
    ta = raw_ws.test_arm("torque")
    sensors = replace(PRESETS["raw"], seed=3, accel_resolution=0.0, gyro_resolution=0.0)   # no rounding flips
    opt = SimOptions(sensors=sensors)
    a = simulate(ta, ctl, 1.0, impact=_impact(ta), options=opt)
    b = simulate(ta, ctl, 1.0, impact=_impact(ta), options=opt)
    ref = simulate(ta, ctl, 1.0, impact=_impact(ta), options=replace(opt, method="reference"))
    for key in ("meas_fx3", "meas_rate2", "u", "theta_tip"):
        assert np.array_equal(a[key], b[key])
        np.testing.assert_allclose(a[key], ref[key], rtol=1e-6, atol=1e-8)
    assert np.max(np.abs(a["u"])) > 1.0                  # the controller really acts
    c = simulate(ta, ctl, 1.0, impact=_impact(ta), options=SimOptions(sensors=replace(sensors, seed=4)))
    assert not np.array_equal(a["meas_rate1"], c["meas_rate1"])
    # the packaged preset (with its resolutions) on both loops: the same to the rounding of a few samples
    p = simulate(ta, ctl, 1.0, impact=_impact(ta))
    pr = simulate(ta, ctl, 1.0, impact=_impact(ta), options=SimOptions(method="reference"))
    assert np.max(np.abs(p["theta_tip"] - pr["theta_tip"])) < 1e-6


def test_the_refusals(raw_ws):
    for case in ("adrc_paper", "pid_paper", "adrc4_tuned", "pid_tuned"):    # the flat-output designs
        with pytest.raises(ConfigError, match="sensors.kind.*raw.*tilt kind"):
            raw_ws.controller(case)
    for case in ("adrc_tuned", "lqg_tuned", "lqi_tuned"):     # the equivalent model's observers take them
        assert raw_ws.controller(case).n_y == 9
    with pytest.raises(ConfigError, match="sensors.noise"):
        Sensors(kind="raw", noise=1e-3)
    with pytest.raises(ConfigError, match="sensors.quantisation"):
        Sensors(kind="raw", quantisation=1e-4)
    with pytest.raises(ConfigError, match="reference"):
        raw_ws.theta_ref("uniform")
    from flexarm.arm.sensor_faults import SensorFaultSpec
    from flexarm.plant.sensor_faults import faults_from_arm

    arm = raw_ws.arm
    faulty = replace(arm, sensors=replace(arm.sensors, faults=SensorFaultSpec(dropout_rate=0.01)))
    ta = raw_ws.test_arm("torque")
    with pytest.raises(ConfigError, match="sensors.faults"):
        simulate(ta, raw_ws.controller("lqr_sensed"), 0.5,
                 options=SimOptions(sensors=PRESETS["raw"], sensor_faults=faults_from_arm(faulty)))
    from flexarm.controllers.export import export_controller

    with pytest.raises(ConfigError, match="theta_ref.*three tilt"):
        export_controller(raw_ws.controller("lqr_sensed"))


def test_cli_raw_preset(capsys):
    from flexarm.cli import main

    assert main(["simulate", "--sensors", "raw", "--controller", "lqr_sensed", "--duration", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["sensors"]["kind"] == "raw"
    assert out["metrics"]["sensor_error_deg"] is None          # no tilt read: nothing to compare
    assert out["metrics"]["verdict"] == "settled"
    assert main(["simulate", "--sensors", "raw", "--controller", "adrc4_tuned", "--duration", "1"]) == 2
    err = capsys.readouterr().err
    assert "sensors.kind" in err and "raw" in err and "Traceback" not in err
    for controller in (["adrc"], ["pid"]):   # refused before any search (the flat-output designs read tilts)
        assert main(["tune", "--sensors", "raw", "--controller", *controller]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("flexarm tune: error: --sensors = 'raw': expected --controller lqr, "
                                                   "lqg, lqi or adrc --structure model")


@pytest.mark.slow
@pytest.mark.parametrize("arm", [default_arm(), default_arm().with_tip_mass(0.5).with_elevation_deg(40.0)],
                         ids=["paper", "0.5kg-40deg"])
def test_the_sensor_aware_lqg_on_raw_readings_settles(arm):
    """Designed on the arm with the raw preset (its observer on the nine readings), it settles below
    1 deg after the paper's impact, on the paper's arm and on another."""
    from flexarm.analysis.metrics import run_metrics

    m = run_metrics(run_case(Workspace(arm_with_sensors(arm, "raw")), "lqr_sensed", 10.0))
    assert m.stable and m.settle_1deg_s < 4.0


@pytest.mark.slow
@pytest.mark.parametrize("case", ["lqr_sensed", "lqr_tuned"])
def test_on_the_nominal_arm_raw_readings_settle_at_least_as_fast_as_the_dynamic_inclinometer(case):
    """The same design (``lqr_tuned``: the packaged table, tuned with the dynamic preset) on the
    paper's impact: below 1 deg at least as early with the raw IMU as with the gyro-fused inclinometer."""
    from flexarm.analysis.metrics import run_metrics

    times = {k: run_metrics(run_case(Workspace(arm_with_sensors(default_arm(), k)), case, 10.0)).settle_1deg_s
             for k in ("dynamic", "raw")}
    assert math.isfinite(times["dynamic"]) and times["raw"] <= times["dynamic"]


def test_the_raw_observer_keeps_the_modes_its_accelerometers_see(raw_ws):
    """The packaged ``lqr_tuned`` acts on 5 modes; its observer of raw readings keeps every mode below
    4 x the low-pass cutoff (10 on the paper arm: 0.2 ... 159 Hz), its law zero on the extra ones."""
    from scipy.linalg import eigh

    from flexarm.controllers.lqg_model import SEEN_BAND, modes_seen

    lin = raw_ws.test_arm("torque").linear
    f = np.sqrt(np.abs(eigh(lin.K, lin.M, eigvals_only=True))) / (2 * np.pi)
    m = modes_seen(lin, PRESETS["raw"].filter_hz)
    assert m == int(np.sum(f < SEEN_BAND * PRESETS["raw"].filter_hz)) and 5 < m < lin.n
    assert raw_ws.measurement_model(1e-3).observer_modes == m
    ctl = raw_ws.controller("lqr_tuned")
    assert ctl.weights.modes == 5
    K = ctl.K
    assert np.all(K[5:m] == 0.0) and np.all(K[m + 5:2 * m] == 0.0) and np.any(K[:5] != 0.0)


def test_init_writes_the_raw_preset_with_its_sources():
    from flexarm.arm import example_arm_text, parse_arm
    from flexarm.cli.init import with_sensor_preset
    from flexarm.plant.sensors import PRESET_SOURCES, sensors_from_arm

    text = with_sensor_preset(example_arm_text("paper"), "raw")
    got, want = sensors_from_arm(parse_arm(text)), PRESETS["raw"]
    assert got.kind == "raw"
    for name in ("rate", "delay", "filter_hz", "accel_noise", "gyro_noise", "gyro_bias", "accel_resolution",
                 "gyro_resolution"):
        assert getattr(got, name) == pytest.approx(getattr(want, name), rel=1e-12), name
        assert name in PRESET_SOURCES["raw"]
    assert "BMI088" in text


@pytest.mark.slow
def test_on_the_exudyn_arm_the_raw_readings_agree_with_the_linear_arms():
    """A tenth of the impact on the motor-locked paper arm with 0.3 kg at the tip, the frames
    misaligned by 0.01 rad: at rest both plants read the static specific force ``g (sin, cos)`` of
    the section angle plus the misalignment (Exudyn's own sag: within 1e-6 of the closed form), the
    gyros 0; every reading's deviation agrees within 25 % RMS, the static inclinometer's rule (the
    higher modes ring at frequencies the two beam models place differently; measured 8-24 %)."""
    pytest.importorskip("exudyn")
    from flexarm.plant.exudyn import ExudynOptions
    from flexarm.sim.exudyn_loop import simulate_exudyn

    arm = arm_with_sensors(default_arm().with_tip_mass(0.3), replace(_bare("raw", filter_hz=40.0, misalignment=0.01),
                                                                     rate=None))
    ws = Workspace(arm)
    impact = replace(ws.impact, peak_force=0.1 * ws.impact.peak_force)
    rl = run_case(ws, "free", 2.0, impact=impact)
    re = simulate_exudyn(arm, None, 2.0, impact=impact, root="locked", options=ExudynOptions(damping=ws.damping))
    assert re.info["sensors"]["kind"] == "raw" and "meas1" not in re.signals
    g = arm.gravity
    for i, true in zip((1, 2, 3), ("theta1", "theta_A2", "theta_tip")):
        psi = re[true][0] + 0.01
        assert re[f"meas_fx{i}"][0] == pytest.approx(g * math.sin(psi), abs=1e-6)
        assert re[f"meas_fy{i}"][0] == pytest.approx(g * math.cos(psi), abs=1e-6)
        assert abs(re[f"meas_rate{i}"][0]) < 1e-9
        for name, tol in (("fx", 0.25), ("fy", 0.25), ("rate", 0.25)):
            ml, me = rl[f"meas_{name}{i}"], re[f"meas_{name}{i}"]
            dl, de = ml - ml[0], me - me[0]
            assert np.sqrt(np.mean((de - dl) ** 2)) < tol * np.sqrt(np.mean(dl ** 2)), (name, i)


def test_raw_readings_at_the_loop_rate_are_judged_on_their_own_loop(tmp_path, capsys):
    """An IMU read every loop sample (the verdict then takes the loop's poles): the raw readings are
    linear in the state, so the loop is closed through their rows; the run settles, exit 0 (it was an
    internal error: three angle rows against nine readings)."""
    from flexarm.arm import example_arm_text
    from flexarm.cli import main
    from flexarm.cli.init import with_sensor_preset

    text = with_sensor_preset(example_arm_text("paper"), "raw").replace("output_rate = 100.0", "output_rate = 1000.0", 1)
    path = tmp_path / "raw1k.toml"
    path.write_text(text)
    assert main(["simulate", str(path), "--controller", "lqr_sensed", "--duration", "5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["metrics"]["verdict"] == "settled"
