"""The sampled closed loop: against scipy.signal.lsim, closed forms, and its own reference path."""

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
from scipy import signal

from flexarm.arm import ActuatorSpec
from flexarm.errors import ConfigError, DivergenceError
from flexarm.plant import HalfSineImpact, Sensors, build_linearised_arm, impact_response
from flexarm.sim import SimOptions
from flexarm.sim.loop import PLANT_SIGNALS, continuous_plant, discretise, simulate


class RootPD:
    """A test controller following the protocol: PD on the root angle, filtered derivative."""

    def __init__(self, theta_ref, kp=3000.0, kd=400.0, tf=0.01, dt=1e-3, u_limit=40.0):
        self.dt, self.u_limit = dt, u_limit
        self.theta_ref = np.asarray(theta_ref, dtype=float)
        a = math.exp(-dt / tf)
        self.Ac, self.By, self.Bu = np.array([[a]]), np.array([[1 - a, 0.0, 0.0]]), np.zeros(1)
        self.Cc, self.Dy = np.array([kd / tf]), np.array([-(kp + kd / tf), 0.0, 0.0])
        self.state, self.signals = np.zeros(1), {}

    def reset(self, angles, u=0.0):
        self.state = np.array([np.asarray(angles)[0] - self.theta_ref[0]])

    def step(self, angles):
        y = np.asarray(angles) - self.theta_ref
        raw = float(self.Cc @ self.state + self.Dy @ y)
        u = raw if self.u_limit is None else min(max(raw, -self.u_limit), self.u_limit)
        self.state = self.Ac @ self.state + self.By @ y + self.Bu * u
        self.signals = {"u_raw": raw}
        return u

    def discrete_matrices(self):
        return self.Ac, self.By, self.Bu, self.Cc, self.Dy


class ConstantCommand(RootPD):
    """Commands a constant ``u0`` (an integrator state that never moves)."""

    def __init__(self, u0, dt=1e-3):
        super().__init__(np.zeros(3), dt=dt, u_limit=None)
        self.u0 = u0
        self.Ac, self.By, self.Cc, self.Dy = np.eye(1), np.zeros((1, 3)), np.ones(1), np.zeros(3)

    def reset(self, angles, u=0.0):
        self.state = np.array([self.u0])


@pytest.fixture(scope="module")
def locked(paper_ws):
    return paper_ws.test_arm("locked")


@pytest.fixture(scope="module")
def torque(paper_ws):
    return paper_ws.test_arm("torque")


@pytest.fixture(scope="module")
def impact(locked):
    return HalfSineImpact(120.0, 0.02, 0.0, locked.force_position)


def test_linear_run_agrees_with_lsim(locked):
    dt, n = 1e-3, 3000
    rng = np.random.default_rng(3)
    force = np.repeat(rng.normal(0.0, 2.0, n // 50), 50)           # piecewise constant [N]
    result = simulate(locked, None, n * dt, force=force)
    assert not result.diverged
    A, B, Cs, Ds = continuous_plant(locked)
    t = np.arange(n + 1) * dt
    sys = signal.StateSpace(A, B[:, 1:2], Cs, np.zeros((Cs.shape[0], 1)))
    _, y, _ = signal.lsim(sys, np.concatenate([force, [0.0]]), t, interp=False)
    for i, name in enumerate(PLANT_SIGNALS):
        scale = np.max(np.abs(y[:, i]))
        assert np.max(np.abs(result[name] - y[:, i])) <= 1e-7 * scale, name


def test_impact_run_agrees_with_the_closed_form_modal_response(locked, impact):
    result = simulate(locked, None, 5.0, impact=impact)
    exact = impact_response(locked, impact, result.t)[0]
    # the loop holds the mean force of each sample; the closed form has the smooth half sine
    assert np.max(np.abs(result["dtheta_tip"] - exact)) < 2e-3 * np.max(np.abs(exact))


def test_impact_momentum_matches_the_force_integral(paper_arm):
    """Weightless, torque-free arm: the angular momentum about O after the blow equals the impulse
    of the force's moment, (l1 + s_F) * 2 F T / pi."""
    arm = replace(paper_arm, gravity=1e-12)
    plant = build_linearised_arm(arm, "torque")
    imp = HalfSineImpact(50.0, 0.02, 0.003, plant.force_position)
    result = simulate(plant, None, 0.05, impact=imp, options=SimOptions(actuator=ActuatorSpec(math.inf)))
    x = result.info["final_state"]
    n = plant.n
    momentum = (plant.linear.M @ x[n:2 * n])[0]
    assert momentum == pytest.approx((arm.root.length + plant.force_position) * imp.impulse, rel=1e-9)


@pytest.mark.parametrize("sensors,actuator", [
    (Sensors(), ActuatorSpec(40.0)),
    (Sensors(rate=250.0, noise=math.radians(0.05), quantisation=math.radians(0.01), delay=0.004, seed=7),
     ActuatorSpec(25.0, lag=0.02)),
])
def test_compiled_loop_matches_the_reference_loop(torque, impact, sensors, actuator):
    """The compiled loop steps the modal form ``z = V^-1 x``, the reference loop the dense ``Ad``:
    equal in exact arithmetic.  Their roundoff floor is set by the modal transformation and the
    open-loop unstable pole ``lam`` (a deviation below a sensor quantum is not fed back):
    ``eps cond(V) e^(lam T) sqrt(N)`` over ``N`` samples, 3.7e-7 here.  Measured: on arms that differ
    only by 1..7 ulps of M the difference spreads over 8e-10 .. 3e-8 (so 1e-8 would test roundoff)."""
    duration = 3.0
    ctl = RootPD(torque.static_angles)
    fast = simulate(torque, ctl, duration, impact=impact, options=SimOptions(sensors=sensors, actuator=actuator))
    slow = simulate(torque, RootPD(torque.static_angles), duration, impact=impact, options=SimOptions(sensors=sensors, actuator=actuator, method="reference"))
    assert not fast.diverged and np.max(np.abs(fast["u"])) > 1.0
    plant = discretise(torque, ctl.dt, actuator.lag)
    assert plant.modal
    growth = math.exp(float(np.max(np.real(torque.linear.poles()))) * duration)
    floor = np.finfo(float).eps * np.linalg.cond(plant.V) * growth * math.sqrt(duration / ctl.dt)
    assert floor < 1e-6
    for name in ("dtheta_tip", "dtheta1", "tip_deflection", "u", "torque", "meas3"):
        scale = max(np.max(np.abs(slow[name])), 1e-12)
        assert np.max(np.abs(fast[name] - slow[name])) <= floor * scale, name


def test_paper_controllers_compiled_match_reference(paper_ws, torque, impact):
    for kind in ("adrc_paper", "pid_paper"):
        fast = simulate(torque, paper_ws.controller(kind), 1.5, impact=impact)
        slow = simulate(torque, paper_ws.controller(kind), 1.5, impact=impact, options=SimOptions(method="reference"))
        assert np.max(np.abs(fast["u"] - slow["u"])) <= 1e-8 * max(np.max(np.abs(slow["u"])), 1.0), kind
        assert np.max(np.abs(fast["dtheta_tip"] - slow["dtheta_tip"])) <= 1e-9, kind


@pytest.mark.parametrize("arm_ws", ["paper_ws", "other_ws"])
def test_the_loop_specialised_on_a_run_computes_what_the_general_one_does(arm_ws, request):
    """The compiled loop leaves out the code of what a run does not use (a move, injected faults);
    the same run with a move of zeros and with faults planned after its end goes through that code
    and gives every signal equal, bit for bit."""
    from flexarm.arm import SensorFaultSpec
    from flexarm.plant.sensor_faults import SensorFaults
    from flexarm.sim import Tracking

    ws = request.getfixturevalue(arm_ws)
    plant, duration = ws.test_arm("torque"), 2.0
    late = SensorFaults(SensorFaultSpec(dropout_rate=5.0, faults_from=10.0 * duration, stuck_sensor=2,
                                        stuck_at=10.0 * duration), 0)
    still = Tracking(np.zeros((1, 3)), np.zeros(1))
    sensors = Sensors(noise=math.radians(0.02), seed=3)
    plain = simulate(plant, ws.controller("adrc_paper"), duration, impact=ws.impact, options=SimOptions(sensors=sensors))
    general = simulate(plant, ws.controller("adrc_paper"), duration, impact=ws.impact, tracking=still, options=SimOptions(sensors=sensors, sensor_faults=late))
    assert np.max(np.abs(plain["u"])) > 1.0 and general.info["sensor_faults"]["injected"] != "none"
    assert plain.signals.keys() == general.signals.keys()
    for name, values in plain.signals.items():
        assert values.tobytes() == general[name].tobytes(), name
    assert plain.info["final_state"].tobytes() == general.info["final_state"].tobytes()


def test_saturation_holds_the_limit(torque, impact):
    ctl = RootPD(torque.static_angles, kp=3000.0, kd=400.0, u_limit=None)
    result = simulate(torque, ctl, 2.0, impact=impact, options=SimOptions(actuator=ActuatorSpec(5.0)))
    assert np.max(np.abs(result["torque"])) <= 5.0 + 1e-12
    assert np.max(np.abs(result["u"])) > 5.0          # the command asked for more
    assert np.any(np.abs(result["torque"]) == 5.0)


def test_actuator_lag_is_first_order(torque):
    lag, u0 = 0.05, 2.0
    result = simulate(torque, ConstantCommand(u0), 0.3, options=SimOptions(actuator=ActuatorSpec(40.0, lag=lag)))
    assert np.allclose(result["torque"], u0 * (1.0 - np.exp(-result.t / lag)), atol=1e-12)


def test_sensor_delay_quantisation_and_noise(locked, impact):
    dt = 1e-3
    ideal = simulate(locked, None, 1.0, impact=impact, options=SimOptions(sensors=Sensors()))
    delayed = simulate(locked, None, 1.0, impact=impact, options=SimOptions(sensors=Sensors(delay=0.005)))
    assert np.array_equal(delayed["meas3"][5:], ideal["theta_tip"][:-5])
    q = math.radians(0.1)
    quant = simulate(locked, None, 1.0, impact=impact, options=SimOptions(sensors=Sensors(quantisation=q)))
    assert np.allclose(np.round(quant["meas2"] / q) * q, quant["meas2"], atol=1e-15, rtol=0)
    assert np.max(np.abs(quant["meas2"] - ideal["theta_A2"])) <= q / 2 + 1e-12
    sigma = math.radians(0.2)
    a = simulate(locked, None, 2.0, options=SimOptions(sensors=Sensors(noise=sigma, seed=11)))
    b = simulate(locked, None, 2.0, options=SimOptions(sensors=Sensors(noise=sigma, seed=11)))
    c = simulate(locked, None, 2.0, options=SimOptions(sensors=Sensors(noise=sigma, seed=12)))
    err = a["meas1"] - a["theta1"]
    assert np.std(err) == pytest.approx(sigma, rel=0.05)
    assert np.array_equal(a["meas1"], b["meas1"]) and not np.array_equal(a["meas1"], c["meas1"])
    held = simulate(locked, None, 0.1, impact=impact, options=SimOptions(sensors=Sensors(rate=100.0)))
    assert np.all(held["meas3"][1:10] == held["meas3"][0]) and held["meas3"][10] == held["theta_tip"][10]
    assert dt == ideal.dt


def test_divergence_is_reported_not_overflowed(torque, impact):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = simulate(torque, None, 30.0, impact=impact)
    assert result.diverged and result.diverged_signal in PLANT_SIGNALS[:3]
    # the inverted pendulum pole sqrt(-K/M) sets the time scale: well inside 30 s
    assert 0.1 < result.diverged_time < 30.0
    k = int(round(result.diverged_time / result.dt))
    assert np.isnan(result["dtheta_tip"][k]) and np.isfinite(result["dtheta_tip"][k - 1])
    with pytest.raises(DivergenceError, match=r"diverged at t = \d+\.\d+ s: dtheta"):
        simulate(torque, None, 30.0, impact=impact, options=SimOptions(raise_on_divergence=True))


def test_discretisation_is_exact_and_the_workspace_keeps_it(paper_ws, locked):
    p1 = discretise(locked, 1e-3)
    assert paper_ws.discrete("locked", 1e-3) is paper_ws.discrete("locked", 1e-3)
    assert paper_ws.discrete("locked", 2e-3) is not paper_ws.discrete("locked", 1e-3)
    np.testing.assert_array_equal(paper_ws.discrete("locked", 1e-3).Ad, p1.Ad)
    import control as ct
    A, B, Cs, Ds = continuous_plant(locked)
    sysd = ct.c2d(ct.ss(A, B, Cs, np.zeros((Cs.shape[0], 2))), 1e-3, method="zoh")
    assert np.allclose(p1.Ad, sysd.A, atol=1e-12) and np.allclose(p1.Bd, sysd.B, atol=1e-14)
    assert p1.modal
    assert np.allclose(p1.V @ np.diag(p1.d0) @ p1.V_inv + p1.V @ np.diag(p1.dsup[:-1], 1) @ p1.V_inv
                       + p1.V @ np.diag(p1.dsub[1:], -1) @ p1.V_inv, p1.Ad, atol=1e-10)


@pytest.mark.parametrize("kwargs,message", [
    ({"duration": -1.0}, r"duration = -1\.0: expected a duration > 0"),
    ({"force": np.zeros(3)}, r"force = \(3,\): expected 1000 finite samples"),
    ({"initial_state": np.zeros(2)}, r"initial_state = \(2,\): expected shape"),
    ({"impact": HalfSineImpact(1.0, 0.02, 0.0, 1.0)}, r"impact\.position = 1\.0: expected the test arm's force"),
    ({"options": {"method": "euler"}}, r"options = 'dict': expected a flexarm\.sim\.SimOptions"),
])
def test_simulate_rejects_bad_input(locked, kwargs, message):
    args = {"duration": 1.0, **kwargs}
    with pytest.raises(ConfigError, match=message):
        simulate(locked, None, **args)


@pytest.mark.parametrize("fields,message", [
    ({"method": "euler"}, r"method = 'euler': expected one of"),
    ({"dt": -1e-3}, r"dt = -0\.001: expected a sample period > 0 s"),
    ({"divergence_angle": 0.0}, r"divergence_angle = 0\.0: expected an angle > 0 rad"),
    ({"sensors": "ideal"}, r"sensors = 'str': expected a flexarm\.plant\.Sensors"),
    ({"hold_drive": 1}, r"hold_drive = 1: expected True or False"),
    ({"actuator": ActuatorSpec(-1.0)}, r"actuator\.torque_limit = -1\.0: expected a limit > 0"),
    ({"actuator": ActuatorSpec(40.0, lag=-0.1)}, r"actuator\.lag = -0\.1: expected a time constant >= 0"),
    ({"actuator": ActuatorSpec(40.0, lag=math.nan)}, r"actuator\.lag = nan"),
    ({"actuator": (40.0, 0.0)}, r"actuator = 'tuple': expected an ActuatorSpec"),
])
def test_sim_options_are_checked_when_built(fields, message):
    with pytest.raises(ConfigError, match=message):
        SimOptions(**fields)


def test_controller_sample_period_must_match(torque):
    with pytest.raises(ConfigError, match=r"dt = 0\.002: expected the controller's sample period 0\.001"):
        simulate(torque, RootPD(torque.static_angles), 1.0, options=SimOptions(dt=2e-3))


def test_free_decay_through_the_loop_takes_about_ninety_seconds(paper_ws):
    """The paper: about 9 deg at the tip, below 1 deg after about 90 s, motor locked."""
    from flexarm.analysis.metrics import run_metrics
    from flexarm.experiments import run_case

    m = run_metrics(run_case(paper_ws, "free", 110.0))
    assert m.peak_tip_deg == pytest.approx(9.0, rel=0.01)
    assert 80.0 <= m.settle_1deg_s <= 100.0
    assert m.settle_3deg_s < m.settle_1deg_s


def test_simulate_refuses_a_plant_discretised_otherwise(paper_ws, torque):
    with pytest.raises(ConfigError, match="discrete"):
        simulate(paper_ws.discrete("torque", 2e-3), RootPD(torque.static_angles), 1.0)
    with pytest.raises(ConfigError, match=r"discrete plant = 'dt 0\.001 s, lag 0 s': expected .* lag 0\.02 s"):
        simulate(paper_ws.discrete("torque", 1e-3, 0.0), RootPD(torque.static_angles), 1.0,
                 options=SimOptions(actuator=ActuatorSpec(40.0, lag=0.02)))
