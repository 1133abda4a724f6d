"""LQG: split form against step(), gains against python-control, closed loop on a small model."""

import control as ct
import numpy as np
import pytest

from flexarm.controllers.lqg import LQGWeights, design_lqg
from flexarm.controllers.sensor_faults import SensorFaultPolicy
from flexarm.controllers.design import closed_loop_poles, sample_plant
from flexarm.errors import ConfigError
from flexarm.linear import LinearModel


def _pendulum_beam():
    # an unstable 3-dof chain (inverted-pendulum-like), torque at coordinate 0
    M = np.array([[3.0, 0.5, 0.1], [0.5, 2.0, 0.3], [0.1, 0.3, 1.0]])
    K = np.array([[-4.0, -1.0, 0.0], [-1.0, 60.0, -20.0], [0.0, -20.0, 20.0]])
    return LinearModel(M, np.diag([0.0, 0.05, 0.05]), K, np.array([1.0, 0.0, 0.0]), np.eye(3))


def test_split_form_equals_step():
    model = _pendulum_beam()
    ctl = design_lqg(model, 0.01, LQGWeights(modes=None), u_limit=0.5)
    ctl.set_fault_policy(SensorFaultPolicy(max_rate=1e6))  # white 0.2 rad readings: no arm moves so fast
    m = ctl.discrete_matrices()
    rng = np.random.default_rng(1)
    x = ctl.state
    for _ in range(50):
        y = rng.normal(scale=0.2, size=3)
        u = ctl.step(y)
        u_raw = m.Cc @ x + m.Dy @ y
        assert u == pytest.approx(np.clip(u_raw, -0.5, 0.5), abs=1e-12)
        x = m.Ac @ x + m.By @ y + m.Bu * u
        np.testing.assert_allclose(ctl.state, x, atol=1e-12)


def test_regulator_gain_matches_python_control_dlqr():
    model = _pendulum_beam()
    w = LQGWeights(q_angles=(1.0, 0.5, 2.0), q_rates=(0.1, 0.0, 0.1), r=0.01, modes=None)
    ctl = design_lqg(model, 0.02, w)
    A, B, Cs, _ = model.state_space()
    sysd = ct.c2d(ct.ss(A, B, Cs, np.zeros((3, 1))), 0.02, method="zoh")
    Cq = np.hstack([np.eye(3), np.zeros((3, 3))])
    Cv = np.hstack([np.zeros((3, 3)), np.eye(3)])
    Q = Cq.T @ np.diag(w.q_angles) @ Cq + Cv.T @ np.diag(w.q_rates) @ Cv + 1e-9 * np.eye(6)
    K, _, _ = ct.dlqr(sysd.A, sysd.B, Q, np.array([[w.r]]))
    np.testing.assert_allclose(ctl.K, K[0], rtol=1e-6, atol=1e-9)


def test_closed_loop_stable_on_unstable_plant():
    model = _pendulum_beam()
    assert np.max(model.poles().real) > 0
    ctl = design_lqg(model, 0.01, LQGWeights(modes=None))
    z = closed_loop_poles(sample_plant(model, 0.01), ctl.discrete_matrices())
    assert np.max(np.abs(z)) < 1.0


def test_modal_truncation_keeps_the_slow_poles():
    model = _pendulum_beam()
    ctl = design_lqg(model, 0.01, LQGWeights(modes=2))
    assert ctl.nx == 4
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(model.M, model.K)).real)[:2]
    mu = np.log(np.linalg.eigvals(ctl.Phi).astype(complex)) / 0.01
    # undamped-ish modes: |s|^2 of each retained pair = |lambda| (rough: damping is small)
    got = np.sort(np.unique(np.round(np.abs(mu) ** 2, 3)))
    np.testing.assert_allclose(np.sort(np.abs(lam)), got[:2], rtol=0.05)


def test_bad_weights_raise():
    with pytest.raises(ConfigError, match="weights.r"):
        design_lqg(_pendulum_beam(), 0.01, LQGWeights(r=0.0))


def test_lqg_weights_from_a_gains_table():
    from flexarm.controllers.lqg import DEFAULT_LQG, lqg_weights

    assert lqg_weights({}) == DEFAULT_LQG
    w = lqg_weights({"r": 2e-5, "q_rate": 0.5, "sigma_w": 3.0, "dt": 0.001, "design_fit": "static-w1"})
    assert (w.r, w.q_rates, w.sigma_w) == (2e-5, (0.0, 0.0, 0.5), 3.0)
    assert (w.sigma_y, w.modes, w.q_angles) == (DEFAULT_LQG.sigma_y, DEFAULT_LQG.modes, DEFAULT_LQG.q_angles)
    assert lqg_weights({"modes": 4}).modes == 4
    with pytest.raises(ConfigError, match="weights.r"):  # validated where it is designed
        design_lqg(_pendulum_beam(), 0.01, lqg_weights({"r": -1.0}))


def test_every_weight_of_an_lqg_spec_reaches_the_design():
    """The specs are the one list of an LQG's keys (their group "lqg"): each one set changes the
    weights the design gets, and none of the others is read."""
    from flexarm.controllers.lqg import DEFAULT_LQG
    from flexarm.controllers.specs import LQGSpec, LQRSpec

    values = {"r": 2e-5, "q_rate": 0.5, "sigma_w": 3.0, "sigma_f": 2.0, "sigma_y": 2e-3, "modes": 4, "sigma_d": 1.5,
              "q_int": 7.0}
    keys = {name for name, p in LQGSpec.params().items() if p.group == "lqg"}
    assert keys == set(values)
    assert {name for name, p in LQRSpec.params().items() if p.group == "lqg"} == keys - {"q_int"} | {"q_root"}
    for key in keys:
        assert LQGSpec(**{key: values[key]}).weights() != DEFAULT_LQG, key
    assert LQRSpec(q_root=0.3).weights().q_angles[0] == 0.3
    assert LQGSpec(dt=0.002, design_fit="static-w1").weights() == DEFAULT_LQG


def _hold_against_a_constant_input_disturbance(ctl, d0=0.3, steps=4000):
    """Closed loop on the sampled pendulum model with ``u + d0`` acting: final angles, last state."""
    from flexarm.controllers.design import sample_plant

    plant = sample_plant(_pendulum_beam(), ctl.dt)
    x = np.zeros(plant.Phi.shape[0])
    for _ in range(steps):
        y = plant.Cy @ x
        u = ctl.step(y)
        x = plant.Phi @ x + plant.Gam * (u + d0)
    return plant.Cy @ x, ctl.state


def test_input_disturbance_state_removes_the_offset_of_a_constant_disturbance():
    """Without the extended state a constant input disturbance leaves a steady offset (LQR has no
    integral action); with it the estimate converges to the disturbance and the offset vanishes."""
    y_plain, _ = _hold_against_a_constant_input_disturbance(design_lqg(_pendulum_beam(), 0.01, LQGWeights(modes=None)))
    ext = design_lqg(_pendulum_beam(), 0.01, LQGWeights(modes=None, sigma_d=1.0))
    assert ext.nx == 7
    y_ext, x_ext = _hold_against_a_constant_input_disturbance(ext)
    assert np.max(np.abs(y_plain)) > 1e-3
    assert np.max(np.abs(y_ext)) < 1e-6
    assert x_ext[-1] == pytest.approx(0.3, rel=1e-4)  # the estimated disturbance (a-priori state)
    with pytest.raises(ConfigError, match="sigma_d"):
        design_lqg(_pendulum_beam(), 0.01, LQGWeights(sigma_d=-1.0))


def test_extended_state_kalman_gain_matches_python_control_dlqe():
    """The augmented estimator [x, d] against python-control's dlqe on the same augmented model:
    dlqe returns the predictor gain A P C^T (C P C^T + R)^-1 = Phi_a L (ours is the current gain)."""
    w = LQGWeights(modes=None, sigma_d=0.7, sigma_w=2.0, sigma_f=0.0, sigma_y=1e-2)
    ctl = design_lqg(_pendulum_beam(), 0.01, w)
    Phi_a, Cy_a = ctl.Phi, ctl.Cy
    n = Phi_a.shape[0]
    assert n == 7 and np.all(Phi_a[-1, :-1] == 0) and Phi_a[-1, -1] == 1.0  # d+ = d
    np.testing.assert_allclose(Phi_a[:-1, -1], ctl.Gam[:-1])  # d acts like u
    assert ctl.K[-1] == 1.0  # the law cancels dhat
    W = w.sigma_w**2 * np.outer(ctl.Gam, ctl.Gam) + 1e-12 * np.eye(n)
    W[-1, -1] += w.sigma_d**2 * 0.01
    L_pred, P, _ = ct.dlqe(Phi_a, np.eye(n), Cy_a, W, w.sigma_y**2 * np.eye(3))
    np.testing.assert_allclose(Phi_a @ ctl.L, L_pred, rtol=1e-6, atol=1e-9)


def test_integral_action_split_form_equals_step_and_dlqr_on_the_augmented_model():
    """q_int: the LQR on [x; z] (z+ = z + dt w . y) against python-control's dlqr, and the split form
    (with the integrator state) reproducing step()."""
    model = _pendulum_beam()
    w_int = np.array([0.2, 0.3, 0.5])
    w = LQGWeights(modes=None, q_int=3.0, r=0.01)
    ctl = design_lqg(model, 0.01, w, u_limit=0.5, int_weights=w_int)
    A, B, Cs, _ = model.state_space()
    sysd = ct.c2d(ct.ss(A, B, Cs, np.zeros((3, 1))), 0.01, method="zoh")
    n = sysd.A.shape[0]
    Cq = np.hstack([np.eye(3), np.zeros((3, 3))])
    Pa = np.block([[sysd.A, np.zeros((n, 1))], [0.01 * (w_int @ Cq)[None, :], np.ones((1, 1))]])
    Ga = np.vstack([sysd.B, [[0.0]]])
    Q = np.zeros((n + 1, n + 1))
    Q[:n, :n] = Cq.T @ np.diag(w.q_angles) @ Cq + 1e-9 * np.eye(n)
    Q[n, n] = 3.0
    Ka, _, _ = ct.dlqr(Pa, Ga, Q, np.array([[0.01]]))
    np.testing.assert_allclose(np.append(ctl.K, ctl.Kz), Ka[0], rtol=1e-6, atol=1e-9)
    m = ctl.discrete_matrices()
    assert m.states[-1] == "z" and m.Ac.shape == (n + 1, n + 1)
    ctl.set_fault_policy(SensorFaultPolicy(max_rate=1e6))  # white 0.2 rad readings: no arm moves so fast
    rng = np.random.default_rng(3)
    x = ctl.state
    for _ in range(60):
        y = rng.normal(scale=0.2, size=3)
        u = ctl.step(y)
        assert u == pytest.approx(np.clip(m.Cc @ x + m.Dy @ y, -0.5, 0.5), abs=1e-12)
        x = m.Ac @ x + m.By @ y + m.Bu * u
        np.testing.assert_allclose(ctl.state, x, atol=1e-12)
    with pytest.raises(ConfigError, match="int_weights"):
        design_lqg(model, 0.01, w)


def test_integral_action_holds_the_integrated_combination_under_any_constant_load():
    """A constant force on coordinate 2 (not at the input): the integral holds w . y = 0 at rest;
    without it there is an offset."""
    from flexarm.analysis.load_offset import load_offset

    model = _pendulum_beam()
    w_int = np.array([0.2, 0.3, 0.5])
    force = np.array([0.0, 0.0, 1.0])
    with_int = design_lqg(model, 0.01, LQGWeights(modes=None, q_int=3.0), int_weights=w_int)
    plain = design_lqg(model, 0.01, LQGWeights(modes=None))
    assert abs(w_int @ load_offset(model, with_int, force)) < 1e-9
    assert abs(w_int @ load_offset(model, plain, force)) > 1e-3
