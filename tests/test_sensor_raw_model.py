"""Sensor-point outputs of the equivalent three-rod model, and the designs on it that take raw readings."""

import numpy as np
import pytest
import scipy.linalg as sl

from flexarm.arm import default_arm
from flexarm.equivalent import accelerations, fit_equivalent
from flexarm.equivalent.sensing import point_outputs, sensor_points
from flexarm.errors import ConfigError
from flexarm.plant import build_linearised_arm
from flexarm.plant.inertial import inertial_outputs

ARMS = {"paper": default_arm(), "tip 0.4 kg, 35 deg": default_arm().with_tip_mass(0.4).with_elevation_deg(35.0)}


def _nonlinear_readings(model, points, x, tau):
    """Specific force in each sensor's frame and the rate from the *nonlinear* equations (the
    generated Euler-Lagrange accelerations, the centripetal terms kept)."""
    q, qd = x[:3], x[3:]
    qdd = accelerations(model, q, qd, tau)
    out = []
    for i, (rod, s) in enumerate(points):
        a = np.zeros(2)
        for j in range(rod + 1):
            length = model.lengths[j] if j < rod else s
            e, n = np.array([np.cos(q[j]), np.sin(q[j])]), np.array([-np.sin(q[j]), np.cos(q[j])])
            a += length * (n * qdd[j] - e * qd[j] ** 2)
        f = a + np.array([0.0, model.gravity])
        out += [f @ [np.cos(q[i]), np.sin(q[i])], f @ [-np.sin(q[i]), np.cos(q[i])], qd[i]]
    return np.array(out)


@pytest.fixture(scope="module", params=list(ARMS))
def fitted(request):
    arm = ARMS[request.param]
    fit = fit_equivalent(arm, "static-w1")
    return arm, fit, point_outputs(fit.model, fit.static, fit.linear, fit.targets.A2)


def test_outputs_match_the_nonlinear_equations_differenced(fitted):
    _, fit, po = fitted
    pts = sensor_points(fit.model, fit.targets.A2)
    x0 = np.concatenate([fit.static.angles, np.zeros(3)])
    tau0, h = fit.static.holding_torque, 1e-6

    def f(x, tau):
        return _nonlinear_readings(fit.model, pts, x, tau)

    Cfd = np.column_stack([(f(x0 + h * e, tau0) - f(x0 - h * e, tau0)) / (2 * h) for e in np.eye(6)])
    Dfd = (f(x0, tau0 + h) - f(x0, tau0 - h)) / (2 * h)
    assert np.max(np.abs(Cfd - po.C)) < 1e-7 * np.max(np.abs(po.C))
    assert np.max(np.abs(Dfd - po.D)) < 1e-6 * np.max(np.abs(po.D))
    # at rest: g (sin, cos) of each rod angle, and the nonlinear readings the same
    th = np.asarray(fit.static.angles)
    g = fit.model.gravity
    assert po.static_force == pytest.approx(g * np.column_stack([np.sin(th), np.cos(th)]), rel=1e-12)
    assert f(x0, tau0).reshape(3, 3)[:, :2] == pytest.approx(po.static_force, abs=1e-9)


def test_outputs_agree_with_the_test_arm_at_low_frequency_and_in_the_first_mode(fitted):
    arm, fit, po = fitted
    ta = build_linearised_arm(arm, "torque")
    io = inertial_outputs(ta)
    # the static specific force and the points' places: the same arm at rest
    assert po.static_force == pytest.approx(np.asarray(io.static_force), abs=1e-3)
    # O' and the tip in place; A2 within 10 cm (rod 2 lies along the section at A2, not the chord)
    assert po.positions[[0, 2]] == pytest.approx(np.asarray(io.positions)[[0, 2]], abs=0.03)
    assert po.positions[1] == pytest.approx(np.asarray(io.positions)[1], abs=0.1)
    # low frequency: the readings' static gain under a torque increment (both models)
    def dc(C, D, lin):
        xq = np.linalg.solve(lin.K, lin.B)
        return C[:, :lin.n] @ xq + D
    dc_eq, dc_test = dc(po.C, po.D, fit.linear), dc(io.C, io.D[:, 0], ta.linear)
    big = np.abs(dc_test) > 0.05 * np.max(np.abs(dc_test))
    assert np.max(np.abs(dc_eq[big] / dc_test[big] - 1.0)) < 0.02
    # the first flexible mode: the tip's acceleration is omega1^2 times its displacement
    lam, V = sl.eigh(fit.linear.K, fit.linear.M)
    k = int(np.argmin(np.abs(lam - np.min(lam[lam > 0]))))
    w1, v = np.sqrt(lam[k]), V[:, k]
    n = np.array([-np.sin(po.frame_angles[2]), np.cos(po.frame_angles[2])])
    disp = n @ po.jacobian[2] @ v                       # tip displacement along its frame's normal
    acc = po.acceleration_rows[7] @ (-(w1**2) * v)      # d a along the normal, from the mode's q''
    assert acc == pytest.approx(-(w1**2) * disp, rel=1e-9)
    # the row itself (C on the mode, gravity's turn removed) gives the same
    grav = po.kinematic_rows[7, :3] @ v
    assert po.C[7, :3] @ v - grav == pytest.approx(-(w1**2) * disp, rel=1e-9)
    lam_t = sl.eigh(ta.linear.K, ta.linear.M, eigvals_only=True)
    w1_test = np.sqrt(np.min(lam_t[lam_t > 0.5 * lam[k]]))
    assert w1 == pytest.approx(w1_test, rel=0.05)      # (measured 1.8 % paper arm, 4.1 % the other)


def test_sensor_2_beyond_A1_is_on_rod_3_and_bad_places_are_refused():
    fit = fit_equivalent(default_arm(), "static-w1")
    l1, l2, l3 = fit.model.lengths
    assert sensor_points(fit.model, 0.5 * l2) == ((0, l1), (1, 0.5 * l2), (2, l3))
    assert sensor_points(fit.model, l2 + 0.1)[1] == (2, pytest.approx(0.1))
    with pytest.raises(ConfigError, match="A2"):
        sensor_points(fit.model, -0.1)


# -- the designs on the equivalent model with the raw readings --------------------------------------------

from flexarm.analysis.metrics import run_metrics  # noqa: E402
from flexarm.experiments import Workspace, run_case  # noqa: E402
from flexarm.plant.sensors import arm_with_sensors  # noqa: E402


@pytest.mark.slow
@pytest.mark.parametrize("arm_name", ["paper", "tip 0.25 kg"])
def test_lqg_tuned_settles_on_raw_readings_where_the_dynamic_preset_does_not(arm_name):
    arm = default_arm() if arm_name == "paper" else default_arm().with_tip_mass(0.25)
    raw = run_metrics(run_case(Workspace(arm_with_sensors(arm, "raw")), "lqg_tuned", 10.0))
    dyn = run_metrics(run_case(Workspace(arm_with_sensors(arm, "dynamic")), "lqg_tuned", 10.0))
    assert raw.stable and raw.settle_1deg_s < 1.5            # measured 1.19 s (paper), 1.31 s (0.25 kg)
    assert not (dyn.stable and dyn.settle_1deg_s < 10.0)     # the fused tilts: unstable or not settled


def test_the_integral_on_the_estimate_runs_as_its_split_form():
    ws = Workspace(arm_with_sensors(default_arm(), "raw"))
    c = ws.controller("lqi_tuned")
    assert c.n_y == 9 and c.int_row is not None
    d = c.discrete_matrices()
    rng = np.random.default_rng(3)
    ref = np.asarray(c.theta_ref)
    c.reset(ref)
    xc = c.state
    for _ in range(5):
        y = ref + rng.normal(scale=[0.05, 0.05, 0.01] * 3)
        u_split = float(d.Cc @ xc + d.Dy @ (y - ref))
        u = c.step(y)
        assert u == pytest.approx(np.clip(u_split, -c.u_limit, c.u_limit), rel=1e-9, abs=1e-9)
        xc = d.Ac @ xc + d.By @ (y - ref) + d.Bu * u
        assert c.state == pytest.approx(xc, rel=1e-9, abs=1e-12)


def _closed_loop_radius(ctrl, linear, sensors, dt):
    """Spectral radius of ``ctrl`` (unlimited) on ``linear`` read through ``sensors`` (a
    MeasurementModel), each sampled at ``dt``."""
    from flexarm.controllers.lqg_model import first_order_model, with_sensors

    A, Bu, Bd, _, _, T = first_order_model(linear, None, None)
    Phi, G, Cm = with_sensors(T, sensors, dt, A, Bu, Bd)
    d, Gu = ctrl.discrete_matrices(), G[:, 0]
    Acl = np.block([[Phi + np.outer(Gu, d.Dy @ Cm), np.outer(Gu, d.Cc)],
                    [d.By @ Cm + np.outer(d.Bu, d.Dy @ Cm), d.Ac + np.outer(d.Bu, d.Cc)]])
    return float(np.max(np.abs(np.linalg.eigvals(Acl))))


@pytest.mark.parametrize("case", ["lqg_tuned", "lqi_tuned", "adrc_tuned"])
def test_the_raw_designs_are_stable_on_their_own_model_and_read_its_outputs(case):
    """Each design on its own design model read through the same sensors: stable (the outputs and
    the design agree); the rows it was built on are the equivalent model's, not the test arm's."""
    from flexarm.controllers.specs import raw_sensors_on_design_model

    ws = Workspace(arm_with_sensors(default_arm(), "raw"))
    spec, ctx = ws.spec(case), ws.context()
    dm, dt = spec.model(ctx), spec.sample_period(ctx)
    mm = raw_sensors_on_design_model(ctx, dm, dt)
    fit = dm.fit
    po = point_outputs(fit.model, fit.static, fit.linear, fit.targets.A2)
    assert mm.Ca == pytest.approx(po.acceleration_rows) and mm.C0 == pytest.approx(po.kinematic_rows)
    assert mm.Ca.shape == (9, 3) and not np.any(mm.Df)
    ctrl = ws.controller(case)
    assert ctrl.n_y == 9 and ctrl.theta_ref == pytest.approx(ws.readings_at_rest())
    assert _closed_loop_radius(ctrl, dm.linear, mm, dt) < 1.0


def test_an_arm_with_a_drive_still_refuses_raw_for_the_equivalent_model_designs():
    from flexarm.arm.reading import example_arm

    arm = arm_with_sensors(example_arm("cylinder"), "raw")
    ws = Workspace(arm)
    with pytest.raises(ConfigError, match="sensors.kind.*raw.*tilt kind"):
        ws.controller("lqg_tuned")
    assert "lqg_tuned" not in ws.cases() and "adrc_tuned" not in ws.cases()
    assert "lqg_tuned" in Workspace(arm_with_sensors(default_arm(), "raw")).cases()


def test_the_tuners_gain_window_reads_the_raw_readings():
    """The gain check runs the loop on the test arm read through the sensors: the packaged
    lqg_tuned (weights tuned on ideal angles) fails it on raw readings (its 45 Hz mode), the winner
    of ``flexarm tune --sensors raw --controller lqg --maxiter 1 --duration 3`` passes it."""
    from dataclasses import replace

    from flexarm.tuning.runs import _gain_ok, _sampled_raw

    ws = Workspace(arm_with_sensors(default_arm(), "raw"))
    spec = ws.spec("lqg_tuned")
    plant = _sampled_raw(ws, 0.001)
    assert plant.Cy.shape[0] == 9 and plant.Phi.shape[0] == plant.Cy.shape[1]
    assert not _gain_ok(ws, ws.controller(spec))
    assert _gain_ok(ws, ws.controller(replace(spec, r=2.9093e-05, q_rate=1.012e-05, sigma_w=3.2112)))
