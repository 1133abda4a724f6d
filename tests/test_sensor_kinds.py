"""The sensor kinds in the loop: static (accelerometer tilt) and dynamic (gyro-fused) inclinometers."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import eigh

from flexarm.arm import default_arm, default_arm_text, parse_arm
from flexarm.controllers.lqg import design_lqg
from flexarm.errors import ConfigError
from flexarm.plant import build_linearised_arm
from flexarm.plant.build import FORMULATIONS
from flexarm.plant.sensors import PRESETS, Sensors, gyro_biases, sensor_dynamics, sensors_from_arm
from flexarm.sim import SimOptions, simulate

DT = 1e-3


def _bare(kind, **values):
    """A sensor of ``kind`` without noise, bias or gating (the physical values a test does not set
    are otherwise the kind's preset values, :data:`flexarm.plant.sensors.PRESETS`)."""
    base = dict(filter_hz=10.0, fusion_time=1.0, accel_noise=0.0, gyro_noise=0.0, gyro_bias=0.0, accel_gate=0.0,
                accel_bias=0.0, accel_walk=0.0, gyro_walk=0.0, scale_error=0.0, cross_axis=0.0)
    return Sensors(kind=kind, **{**base, **values})


@pytest.fixture(scope="module")
def locked():
    """Not the paper's arm: elevated, a tip mass, motor locked."""
    return build_linearised_arm(default_arm().with_elevation_deg(20.0).with_tip_mass(2.0), "locked", elements=10)


def _first_mode(ta, amplitude):
    lam, Phi = eigh(ta.linear.K, ta.linear.M)
    mode = Phi[:, 0] / (ta.linear.C_out[2] @ Phi[:, 0]) * amplitude      # tip tilt = amplitude
    return np.concatenate([mode, np.zeros(ta.n)]), float(np.sqrt(lam[0])), mode


def test_at_rest_every_kind_reads_the_angle_plus_its_misalignment(locked):
    mu = math.radians(0.3)
    for kind in ("static", "dynamic"):
        r = simulate(locked, None, 0.2, options=SimOptions(dt=DT, sensors=_bare(kind, misalignment=mu)))
        np.testing.assert_allclose(r["meas1"], locked.static_angles[0] + mu, atol=1e-14)
        np.testing.assert_allclose(r["meas3"], locked.static_angles[2] + mu, atol=1e-14)


def test_accelerometer_bias_turns_the_reading_at_rest_through_atan2(locked):
    """A bias ``b`` on ``fx, fy`` reads ``atan2(f0x + bx, f0y + by)`` at rest, the angle the specific
    force ``g (sin theta, cos theta)`` plus the bias points to (closed form), and the reading at rest
    the controllers are tared on is exactly what the loop reads."""
    from flexarm.plant.sensors import accel_biases

    for kind in ("static", "dynamic"):
        s = _bare(kind, accel_bias=0.02, seed=9)          # 2 mg-class: a visible 0.1 deg offset
        b = accel_biases(s)
        r = simulate(locked, None, 0.2, options=SimOptions(dt=DT, sensors=s))
        g = np.hypot(*sensor_dynamics(locked, s).inertial.static_force[0])
        th = np.asarray(locked.static_angles)
        expect = np.arctan2(g * np.sin(th) + b[:, 0], g * np.cos(th) + b[:, 1])
        for i in range(3):
            np.testing.assert_allclose(r[f"meas{i + 1}"], expect[i], atol=1e-12)
        np.testing.assert_allclose(sensor_dynamics(locked, s).reading_at_rest(), expect, atol=1e-12)
        assert np.max(np.abs(expect - th)) > math.radians(0.05)


def test_scale_and_cross_axis_errors_read_the_sensed_force(locked):
    """Axes ``M = [[1 + sx, cxy], [cyx, 1 + sy]]`` read ``atan2`` of ``M g (sin theta, cos theta)`` at
    rest (closed form), and a deviation of the specific force through ``M`` (the sensed rows of the
    linear plant are ``M`` times the true ones)."""
    from flexarm.plant.sensors import sensing_matrix

    for kind in ("static", "dynamic"):
        s = _bare(kind, scale_error=0.02, cross_axis=0.03, seed=11)
        M = sensing_matrix(s)
        assert not np.allclose(M, np.eye(9)) and np.all(M[2::3, :2] == 0)   # the gyro row has no cross-axis term
        r = simulate(locked, None, 0.2, options=SimOptions(dt=DT, sensors=s))
        th = np.asarray(locked.static_angles)
        g = np.hypot(*sensor_dynamics(locked, s).inertial.static_force[0])
        for i in range(3):
            m = M[3 * i:3 * i + 2, 3 * i:3 * i + 2]
            fx, fy = m @ (g * np.array([np.sin(th[i]), np.cos(th[i])]))
            np.testing.assert_allclose(r[f"meas{i + 1}"], np.arctan2(fx, fy), atol=1e-12)
    dyn = sensor_dynamics(locked, _bare("static", scale_error=0.02, cross_axis=0.03, seed=11))
    np.testing.assert_array_equal(dyn.C, sensing_matrix(dyn.sensors))
    assert sensor_dynamics(locked, _bare("static")).C.tolist() == np.eye(9).tolist()


def test_bias_random_walk_grows_as_the_square_root_of_time():
    """The walk's increments have the standard deviation ``walk sqrt(dt)`` (accelerometer and gyro
    alike, none for the gyro of a static inclinometer); it starts at the constant bias."""
    from flexarm.plant.sensors import inertial_noise

    s = _bare("dynamic", accel_walk=3e-4, gyro_walk=2e-5, gyro_bias=1e-3, seed=2)
    n, dt = 200_000, 1e-3
    out = inertial_noise(s, dt, n)
    np.testing.assert_allclose(out[0, 2::3], gyro_biases(s), atol=1e-15)
    inc = np.diff(out, axis=0)
    assert np.std(inc[:, 0::3]) == pytest.approx(3e-4 * math.sqrt(dt), rel=0.01)
    assert np.std(inc[:, 2::3]) == pytest.approx(2e-5 * math.sqrt(dt), rel=0.01)
    static = inertial_noise(_bare("static", accel_walk=3e-4, gyro_walk=2e-5), dt, 1000)
    assert np.all(static[:, 2::3] == 0.0) and np.std(np.diff(static[:, 1::3], axis=0)) > 0


def test_static_inclinometer_reads_the_modal_acceleration(locked):
    """In the first mode the tip's horizontal acceleration is -omega1^2 u_x: an accelerometer-only
    tilt reads theta + d a_x / g = theta (1 - omega1^2 u_x / (g theta)) (closed form, u_x from the
    exact positions), behind its low-pass."""
    x0, w1, mode = _first_mode(locked, 1e-3)
    disc = FORMULATIONS[locked.formulation](locked.arm, locked.mesh)
    q0 = np.asarray(locked.static_q)
    eps = 1e-3
    ux = (disc.position(q0 + eps * mode, [locked.mesh.length])[0, 0]
          - disc.position(q0 - eps * mode, [locked.mesh.length])[0, 0]) / (2 * eps)   # per unit tip tilt
    gain = 1.0 - w1**2 * ux / (locked.arm.gravity * 1e-3)
    assert abs(gain - 1.0) > 0.3                                   # the acceleration error is large
    fc = 1000.0                                                     # a filter far above the mode
    r = simulate(locked, None, 1.0, initial_state=x0, options=SimOptions(dt=1e-4, sensors=_bare("static", filter_hz=fc)))
    true = r["dtheta_tip"]
    meas = r["meas3"] - locked.static_angles[2]
    lag = 1.0 / (2 * np.pi * fc)                                    # the filter's delay at low frequency
    k = int(round(lag / 1e-4))
    sl = slice(2000, 9000)
    m, tr = meas[sl], true[sl.start - k:sl.stop - k]
    m, tr = m - m.mean(), tr - tr.mean()      # atan2's second-order terms (at 0 and 2 omega1) out
    fit = np.dot(m, tr) / np.dot(tr, tr)
    assert fit == pytest.approx(gain, rel=3e-3)
    ideal = simulate(locked, None, 1.0, initial_state=x0, options=SimOptions(dt=1e-4))
    np.testing.assert_allclose(ideal["theta_tip"], r["theta_tip"], rtol=0, atol=1e-10)   # the plant is not touched


def test_dynamic_inclinometer_gyro_bias_offset_and_vibration(locked):
    """A gyro bias b offsets the complementary filter by b T; in vibration well above the
    crossover the fused angle follows the gyro (the acceleration leaks by 1 / |1 + j w1 T|)."""
    s = _bare("dynamic", fusion_time=2.0, gyro_bias=math.radians(0.2), seed=5)
    r = simulate(locked, None, 0.5, options=SimOptions(dt=DT, sensors=s))
    b = gyro_biases(s)
    assert np.all(np.abs(b) > 0)
    np.testing.assert_allclose(r["meas2"] - locked.static_angles[1], b[1] * 2.0, rtol=1e-9)
    x0, w1, _ = _first_mode(locked, 1e-3)
    T = 0.5        # the fused angle starts at the static reading: its transient exp(-t / T) is gone at t > 4 s
    st = simulate(locked, None, 8.0, initial_state=x0, options=SimOptions(dt=DT, sensors=_bare("static", filter_hz=200.0)))
    dy = simulate(locked, None, 8.0, initial_state=x0, options=SimOptions(dt=DT, sensors=_bare("dynamic", filter_hz=200.0, fusion_time=T)))
    late = slice(4000, 8000)
    err_static = np.std(st["meas3"][late] - st["theta_tip"][late])
    err_dynamic = np.std(dy["meas3"][late] - dy["theta_tip"][late])
    assert err_dynamic == pytest.approx(err_static / abs(1 + 1j * w1 * T), rel=0.05)


@pytest.mark.parametrize("kind", ["static", "dynamic"])
def test_compiled_equals_reference_and_is_deterministic(locked, kind):
    ta = build_linearised_arm(default_arm().with_tip_mass(1.0), "torque", elements=8)
    ctl = design_lqg(ta.linear, DT, u_limit=40.0, theta_ref=ta.static_angles, B_dist=ta.B_force)
    sensors = replace(PRESETS[kind], seed=3, quantisation=0.0)      # no rounding flips between the two loops
    from flexarm.plant import HalfSineImpact

    imp = HalfSineImpact(peak_force=100.0, duration=0.02, start=0.05, position=ta.force_position)
    a = simulate(ta, ctl, 1.0, impact=imp, options=SimOptions(sensors=sensors))
    b = simulate(ta, ctl, 1.0, impact=imp, options=SimOptions(sensors=sensors))
    ref = simulate(ta, ctl, 1.0, impact=imp, options=SimOptions(sensors=sensors, method="reference"))
    for key in ("meas1", "meas3", "u", "theta_tip"):
        assert np.array_equal(a[key], b[key])
        np.testing.assert_allclose(a[key], ref[key], rtol=1e-6, atol=1e-8)   # modal vs dense round-off
    assert np.max(np.abs(a["meas3"] - a["theta_tip"])) > math.radians(0.05)   # the sensor really differs
    c = simulate(ta, ctl, 1.0, impact=imp, options=SimOptions(sensors=replace(sensors, seed=4)))
    assert not np.array_equal(a["meas1"], c["meas1"])


def test_a_shorter_run_sees_the_same_sensor_noise_as_the_start_of_a_longer_one(locked):
    """The noise is drawn sample by sample: a run of 0.5 s and the first 0.5 s of a 1 s run read the
    same bytes (a run's result does not depend on how long it goes on afterwards)."""
    from flexarm.plant.sensors import inertial_noise

    s = replace(PRESETS["dynamic"], seed=7)
    long, short = inertial_noise(s, DT, 2000), inertial_noise(s, DT, 700)
    assert np.array_equal(long[:700], short) and np.std(long[:, 2]) > 0
    a = simulate(locked, None, 1.0, options=SimOptions(dt=DT, sensors=s))
    b = simulate(locked, None, 0.5, options=SimOptions(dt=DT, sensors=s))
    n = len(b["meas3"])
    for key in ("meas1", "meas2", "meas3"):
        assert np.array_equal(a[key][:n], b[key])


def test_arm_file_kind_and_presets():
    text = default_arm_text().replace('kind = "ideal"', 'kind = "dynamic"\nfusion_time = 3.0\ngyro_bias_deg = 0.2')
    text = text.replace("length = 5.0", "length = 4.0", 1) if "length = 5.0" in text else text
    arm = parse_arm(text)
    s = sensors_from_arm(arm)
    assert s.kind == "dynamic" and s.fusion_time == 3.0 and s.gyro_bias == pytest.approx(math.radians(0.2))
    assert s.filter_hz == PRESETS["dynamic"].filter_hz                # unset: the kind's preset
    assert s.delay == 0.0                                              # the file's own value
    with pytest.raises(ConfigError, match=r'sensors\.kind = .*"ideal", "static", "dynamic"'):
        parse_arm(default_arm_text().replace('kind = "ideal"', 'kind = "gyro"'))
    with pytest.raises(ConfigError, match=r"sensors\.fusion_time"):
        _bare("dynamic", fusion_time=0.0)
    assert sensors_from_arm(default_arm()) == Sensors(rate=1000.0)
    assert sensor_dynamics(build_linearised_arm(default_arm(), "torque", elements=6), Sensors()) is None


def _closed_loop_growth(ws, sensors, controller) -> float:
    """Largest growth rate [1/s] of the linear closed loop: the plant with the sensors' chain
    linearised about rest (:meth:`SensorDynamics.linear_reading`) and the controller's split form
    (no hold: time-invariant)."""
    from flexarm.linear import zoh
    from flexarm.sim.loop import continuous_plant, controller_split_form

    ta = ws.test_arm("torque")
    dyn = sensor_dynamics(ta, sensors)
    A_s, B_s, C_s = dyn.linear_reading()
    A, B, Cs, _ = continuous_plant(ta, 0.0, replace(dyn, A=A_s, B=B_s, C=C_s))
    Ad, Bd = zoh(A, B, controller.dt)
    d = sensors.delay_samples(controller.dt)
    Cy = Cs[-3:]
    n = A.shape[0]
    N = n + 3 * d                          # the latency as a delay line of the readings
    P = np.zeros((N, N))
    P[:n, :n] = Ad
    if d:
        P[n:n + 3, :n] = Cy
        for j in range(1, d):
            P[n + 3 * j:n + 3 * j + 3, n + 3 * (j - 1):n + 3 * j] = np.eye(3)
    Cm = np.zeros((3, N))
    if d:
        Cm[:, N - 3:] = np.eye(3)
    else:
        Cm[:, :n] = Cy
    Bu = np.concatenate([Bd[:, 0], np.zeros(3 * d)])
    sp = controller_split_form(controller)
    top = np.hstack([P + np.outer(Bu, sp.Dy @ Cm), np.outer(Bu, sp.Cc)])
    bot = np.hstack([sp.By @ Cm + np.outer(sp.Bu, sp.Dy @ Cm), sp.Ac + np.outer(sp.Bu, sp.Cc)])
    return float(np.max(np.log(np.abs(np.linalg.eigvals(np.vstack([top, bot])))))) / controller.dt


@pytest.mark.slow
@pytest.mark.parametrize("arm", [default_arm(), default_arm().with_elevation_deg(30.0).with_tip_mass(2.0)],
                         ids=["paper", "30deg-2kg"])
def test_an_observer_that_models_the_static_inclinometer_is_stable_where_one_that_does_not_is_not(arm):
    """The LQG with the accelerometer tilt's physics, filter and latency in its observer model
    (lqr_sensed's built-in weights) stabilises the arm with accelerometer-only inclinometers; the same weights without
    that model (designed on the arm with ideal sensors) do not."""
    from flexarm.experiments import Workspace
    from flexarm.plant.sensors import arm_with_sensors

    sensors = replace(PRESETS["static"], rate=None)
    ws = Workspace(arm_with_sensors(arm, sensors))
    blind_ws = Workspace(arm)
    from flexarm.controllers.registry import builtin_spec

    spec = builtin_spec("lqr_sensed")               # the case's own weights, not a tuned table's
    aware = ws.controller(spec)
    blind = blind_ws.controller(spec)
    assert aware.nx > blind.nx + 12                 # the sensors' states and the 10 ms delay line
    assert _closed_loop_growth(ws, sensors, aware) < 0.0
    assert _closed_loop_growth(ws, sensors, blind) > 1.0
    assert blind_ws.measurement_model(1e-3) is None


def test_cli_sensors_preset_and_sensor_error(capsys):
    import json

    from flexarm.cli import main
    from flexarm.cli._common import SENSOR_PRESETS

    assert SENSOR_PRESETS == tuple(PRESETS)
    # 2 s: the run ends in the impact's swing (exit 3, "grows over the last tenth"), the JSON is printed
    main(["simulate", "--sensors", "dynamic", "--controller", "lqr_sensed", "--duration", "2", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["sensors"]["kind"] == "dynamic" and out["sensors"]["delay"] == PRESETS["dynamic"].delay
    err = out["metrics"]["sensor_error_deg"]
    assert len(err["max"]) == len(err["rms"]) == 3
    assert all(m >= r > 0.0 for m, r in zip(err["max"], err["rms"]))
    assert main(["simulate", "--controller", "lqr_sensed", "--duration", "2", "--json"]) == 0
    ideal = json.loads(capsys.readouterr().out)["metrics"]["sensor_error_deg"]
    assert ideal["max"] == [0.0, 0.0, 0.0]
    assert err["max"][2] > 1.0                     # latency and hold while the tip swings


def test_impact_accelerations_and_the_fusions_acceleration_rejection(locked):
    """The impact shakes the beam by several g: an accelerometer tilt is meaningless then (atan2 of
    a specific force far from g, bounded by 180 deg), and a fusion that rejects the accelerometer
    while | |f| - g | > 0.1 g follows the gyro instead."""
    from flexarm.plant import HalfSineImpact

    imp = HalfSineImpact(peak_force=150.0, duration=0.02, start=0.05, position=locked.force_position)
    static = simulate(locked, None, 2.0, impact=imp, options=SimOptions(sensors=_bare("static")))
    err_static = np.abs(static["meas3"] - static["theta_tip"])
    assert np.max(err_static) > math.radians(20.0) and np.all(np.abs(static["meas3"]) <= np.pi)
    plain = simulate(locked, None, 2.0, impact=imp, options=SimOptions(sensors=_bare("dynamic", fusion_time=1.0)))
    gated = simulate(locked, None, 2.0, impact=imp, options=SimOptions(sensors=_bare("dynamic", fusion_time=1.0, accel_gate=0.1)))
    e_plain = np.max(np.abs(plain["meas3"] - plain["theta_tip"]))
    e_gated = np.max(np.abs(gated["meas3"] - gated["theta_tip"]))
    assert e_gated < 0.5 * e_plain


def test_an_arm_file_written_back_keeps_its_sensors():
    from flexarm.identify.armfile import arm_file_text
    from flexarm.plant.sensors import arm_with_sensors

    arm = arm_with_sensors(default_arm().with_tip_mass(0.7), replace(PRESETS["dynamic"], misalignment=math.radians(0.4)))
    again = parse_arm(arm_file_text(arm))
    a, b = sensors_from_arm(arm), sensors_from_arm(again)
    for key in ("kind", "rate", "filter_hz", "fusion_time", "accel_noise", "gyro_noise", "gyro_bias", "accel_gate",
                "misalignment", "delay", "quantisation", "accel_bias", "accel_walk", "gyro_walk", "scale_error",
                "cross_axis"):
        assert getattr(b, key) == pytest.approx(getattr(a, key), rel=1e-9), key
    assert "kind" not in arm_file_text(default_arm())


def test_the_runtime_sensors_take_their_defaults_from_the_arm_file_and_the_kind():
    """Each default is written once: an unset arm-file value and an unset runtime value are the same."""
    from dataclasses import fields

    from flexarm.arm.spec import SensorSpec

    spec = SensorSpec()
    for f in fields(Sensors):
        if f.name != "rate" and getattr(spec, f.name) is not None:
            assert getattr(Sensors(), f.name) == getattr(spec, f.name), f.name
    arm = default_arm().with_elevation_deg(20.0)
    for kind in ("ideal", "static", "dynamic"):
        from_file = sensors_from_arm(replace(arm, sensors=replace(arm.sensors, kind=kind)))
        assert from_file == replace(Sensors(kind=kind), rate=arm.sensors.rate)
    assert Sensors(kind="dynamic").gyro_bias == PRESETS["dynamic"].gyro_bias > 0
    assert Sensors(kind="dynamic", gyro_bias=0.0).gyro_bias == 0.0


def test_the_full_scale_range_clips_the_specific_force(locked):
    """An accelerometer range below g cos(theta): at rest the static inclinometer reads
    ``atan2(g sin theta, r)`` (closed form), the reading at rest the controllers are tared on is
    that one, and a run through an impact is the same in the compiled and the reference loop."""
    from flexarm.plant import HalfSineImpact

    th = np.asarray(locked.static_angles)
    s0 = _bare("static")
    g = np.hypot(*sensor_dynamics(locked, s0).inertial.static_force[0])       # the arm's own gravity
    r = 0.8 * g                                       # the arm at 20-odd deg: g cos(theta) > 0.9 g
    s = _bare("static", accel_range=r)
    rest = simulate(locked, None, 0.1, options=SimOptions(dt=DT, sensors=s))
    expect = np.arctan2(np.minimum(g * np.sin(th), r), np.minimum(g * np.cos(th), r))
    for i in range(3):
        np.testing.assert_allclose(rest[f"meas{i + 1}"], expect[i], atol=1e-9)
    np.testing.assert_allclose(sensor_dynamics(locked, s).reading_at_rest(), expect, atol=1e-9)
    assert np.all(np.abs(expect - th) > 1e-3)          # the clipping is visible
    imp = HalfSineImpact(peak_force=200.0, duration=0.02, start=0.05, position=locked.force_position)
    dyn = replace(PRESETS["static"], accel_range=1.5 * g, seed=2, quantisation=0.0)     # no gate: every value read
    a = simulate(locked, None, 1.0, impact=imp, options=SimOptions(sensors=dyn))
    b = simulate(locked, None, 1.0, impact=imp, options=SimOptions(sensors=dyn, method="reference"))
    free = simulate(locked, None, 1.0, impact=imp, options=SimOptions(sensors=replace(dyn, accel_range=0.0)))
    np.testing.assert_allclose(a["meas3"], b["meas3"], rtol=1e-6, atol=1e-8)
    assert np.max(np.abs(a["meas3"] - free["meas3"])) > 1e-4          # the impact's few g were clipped


def test_sensors_polled_in_turn_each_read_at_their_own_instant(locked):
    """Three sensors at 100 Hz on a 1 kHz loop, polled in turn: sensor i's reading changes only at
    samples ``k = 3 i (mod 10)`` (and all at k = 0); read at one instant, all at ``k = 0 (mod 10)``.
    The compiled and the reference loop agree; a vibrating arm so that every reading moves."""
    x0, _, _ = _first_mode(locked, 1e-2)
    for kind in ("ideal", "dynamic"):
        base = _bare(kind) if kind == "dynamic" else Sensors()
        s = replace(base, rate=100.0, polled=True)
        assert s.poll_phases(DT).tolist() == [0, 3, 6]
        a = simulate(locked, None, 0.3, initial_state=x0, options=SimOptions(dt=DT, sensors=s))
        b = simulate(locked, None, 0.3, initial_state=x0, options=SimOptions(dt=DT, sensors=s, method="reference"))
        sync = simulate(locked, None, 0.3, initial_state=x0, options=SimOptions(dt=DT, sensors=replace(s, polled=False)))
        for i, phase in enumerate((0, 3, 6)):
            m = a[f"meas{i + 1}"]
            changed = np.nonzero(np.diff(m))[0] + 1
            assert len(changed) > 20 and np.all(changed % 10 == phase)
            assert np.all((np.nonzero(np.diff(sync[f"meas{i + 1}"]))[0] + 1) % 10 == 0)
            np.testing.assert_allclose(m, b[f"meas{i + 1}"], rtol=1e-9, atol=1e-12)


def test_the_range_and_the_polled_bus_are_kept_by_the_arm_file():
    from flexarm.identify.armfile import arm_file_text
    from flexarm.plant.sensors import arm_with_sensors

    arm = arm_with_sensors(default_arm().with_elevation_deg(35.0),
                           replace(PRESETS["dynamic"], polled=True, accel_range=2.0 * 9.80665))
    again = parse_arm(arm_file_text(arm))
    assert again.sensors == arm.sensors and again.sensors.polled and again.sensors.accel_range == 2.0 * 9.80665
    with pytest.raises(ConfigError, match=r"^sensors\.polled = 'yes': expected true or false"):
        parse_arm(default_arm_text().replace('kind = "ideal"', 'kind = "ideal"\npolled = "yes"'))


def test_a_workspace_run_with_another_fusion_time_reads_its_own_fusion():
    """The discretised plant is shared by sensor sets with the same low-pass, misalignment and axes;
    the on-board computation is the run's own: a second run in one workspace with a 5 s fusion and
    no gate reads what a fresh workspace reads, not the first run's 1 s fusion."""
    from flexarm.experiments import Workspace, run_case

    d1 = PRESETS["dynamic"]
    d5 = replace(d1, fusion_time=5.0, accel_gate=0.0)
    arm = default_arm().with_tip_mass(0.3)
    ws = Workspace(arm)
    first = run_case(ws, "free", 1.0, options=SimOptions(sensors=d1))
    shared = run_case(ws, "free", 1.0, options=SimOptions(sensors=d5))
    fresh = run_case(Workspace(arm), "free", 1.0, options=SimOptions(sensors=d5))
    assert np.array_equal(shared["meas3"], fresh["meas3"])
    assert not np.array_equal(shared["meas3"], first["meas3"])
