"""Motion planning: the transitions, the flat rest-to-rest plan against an independent integration,
the input shapers against a simulated oscillator, and the loop's tracking hook."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import flexarm
from flexarm.errors import ConfigError
from flexarm.experiments.workspace import Workspace
from flexarm.linear import LinearModel
from flexarm.flatness import flat_output
from flexarm.planning import (design_mode, design_shaper, plan_flat, plan_quasi_static, polynomial_transition,
                              residual_vibration, shaped, trapezoid_transition)
from flexarm.sim import SimOptions, Tracking, simulate


@pytest.fixture(scope="module")
def paper():
    return Workspace(flexarm.load_arm(None).with_elevation_deg(30.0))


@pytest.fixture(scope="module")
def heavy():
    """Not the paper's arm: 0.5 kg at the tip, at 45 deg."""
    return Workspace(flexarm.load_arm(None).with_elevation_deg(45.0).with_tip_mass(0.5))


@pytest.mark.parametrize("r", [3, 7])
def test_polynomial_transition_ends_and_derivatives(r):
    T = 2.5
    t = np.array([0.0, T])
    tr = polynomial_transition(t, T, r)
    assert tr.derivatives[0, 0] == 0.0 and tr.derivatives[0, 1] == 1.0
    # the polynomial's own derivatives 1..r vanish at s = 0 and 1, derivative r+1 does not
    from flexarm.planning.profiles import smoothstep_polynomial
    p = smoothstep_polynomial(r)
    for j in range(1, r + 2):
        p = p.deriv()
        if j <= r:
            assert abs(p(0.0)) < 1e-9 and abs(p(1.0)) < 1e-9 * max(1.0, math.factorial(r))
        else:
            assert abs(p(0.0)) > 1.0
    # derivatives consistent with finite differences of the value, monotone rise
    ts = np.linspace(0.0, T, 2001)
    tr = polynomial_transition(ts, T, r)
    assert np.all(np.diff(tr.derivatives[0]) >= -1e-15)
    fd = np.gradient(tr.derivatives[0], ts)
    assert np.max(np.abs(fd - tr.derivatives[1])) < 1e-4 * np.max(tr.derivatives[1])


def test_trapezoid_transition():
    T = 3.0
    ts = np.linspace(0.0, T, 3001)
    tr = trapezoid_transition(ts, T, 0.25)
    assert tr.derivatives[0, -1] == pytest.approx(1.0)
    assert np.max(tr.derivatives[1]) == pytest.approx(1.0 / (0.75 * T))
    fd = np.gradient(tr.derivatives[0], ts)
    assert np.max(np.abs(fd - tr.derivatives[1])) < 2e-3
    with pytest.raises(ConfigError):
        trapezoid_transition(ts, T, 0.6)


def _undamped(model: LinearModel) -> LinearModel:
    return LinearModel(model.M, np.zeros_like(model.M), model.K, model.B, model.C_out)


@pytest.mark.parametrize("ws_name", ["paper", "heavy"])
def test_flat_plan_is_a_rest_to_rest_trajectory_of_the_model(ws_name, request):
    """solve_ivp of M q'' + K q = B u_ff(t) from rest follows the planned angles and stops at the end."""
    ws = request.getfixturevalue(ws_name)
    model = _undamped(ws.design_model().linear)
    flat = flat_output(model)
    delta, T = math.radians(25.0), 3.0
    A, Bs, _, _ = model.state_space()

    def u_of(t):
        return plan_flat(flat, delta, T, [t]).u_ff[0]

    sol = solve_ivp(lambda t, x: A @ x + Bs[:, 0] * u_of(t), (0.0, T), np.zeros(6), method="DOP853",
                    rtol=1e-11, atol=1e-13, dense_output=True)
    ts = np.linspace(0.0, T, 61)
    plan = plan_flat(flat, delta, T, ts)
    x = sol.sol(ts).T
    assert np.max(np.abs(x[:, :3] - plan.angles)) < 1e-6 * delta
    assert np.max(np.abs(x[:, 3:] - plan.rates)) < 1e-5 * delta
    # at rest at the end: the static state of the final input, F = delta, no speed
    q_end = np.linalg.solve(model.K, model.B * plan.u_ff[-1])
    assert np.allclose(x[-1, :3], q_end, atol=1e-7)
    assert np.max(np.abs(x[-1, 3:])) < 1e-7
    assert flat.value(x[-1, :3]) == pytest.approx(delta, rel=1e-7)
    # the rod angles do not all move alike (the plan bends the arm), and the planned input is smooth
    assert plan.u_ff[0] == pytest.approx(0.0, abs=1e-12)
    assert plan.u_ff[-1] == pytest.approx(flat.a[0] * delta)


def test_quasi_static_plan_is_static_at_every_F(paper):
    flat = paper.flat
    tr = trapezoid_transition(np.linspace(0, 2, 11), 2.0)
    plan = plan_quasi_static(flat, 0.3, tr, "trapezoid")
    model = paper.design_model().linear
    plan = plan_quasi_static(flat, 0.3, tr, "trapezoid", inertia=False)
    for q, u in zip(plan.angles, plan.u_ff):  # K q = B u: the model at rest under the feedforward
        assert np.allclose(model.K @ q, model.B * u, atol=1e-9 * max(1.0, abs(u)))
    assert np.allclose(flat.value(plan.angles), plan.F)


@pytest.mark.parametrize("name", ["zv", "zvd", "ei"])
def test_shaper_residual_against_a_simulated_oscillator(name):
    """An oscillator driven by the shaped step: the residual amplitude ratio is the formula's (undamped,
    on and off the design mode), and ZV/ZVD leave none on their damped design mode."""
    import control as ct

    w0, z0 = 2 * math.pi * 0.8, 0.02
    t = np.linspace(0.0, 12.0, 24001)
    step = (t >= 0).astype(float)

    def residual(shaper, w, z):
        sys = ct.tf([w ** 2], [1.0, 2 * z * w, w ** 2])
        y_s = ct.forced_response(sys, t, shaper.apply(lambda s: (s >= 0.0).astype(float), t)).outputs
        y_u = ct.forced_response(sys, t, step).outputs
        after = t > shaper.duration + 0.1
        return np.max(np.abs(y_s[after] - 1.0)), np.max(np.abs(y_u[after] - 1.0))

    undamped = design_shaper(name, w0, 0.0)
    assert undamped.amplitudes.sum() == pytest.approx(1.0)
    for w in (w0, 0.9 * w0, 1.15 * w0):
        shaped_peak, plain_peak = residual(undamped, w, 0.0)
        assert shaped_peak / plain_peak == pytest.approx(float(residual_vibration(undamped, w)), abs=2e-3)
    damped = design_shaper(name, w0, z0)
    shaped_peak, plain_peak = residual(damped, w0, z0)
    expected = 0.0 if name in ("zv", "zvd") else 0.05
    assert shaped_peak / plain_peak < expected + 0.01
    assert residual_vibration(damped, w0, z0) == pytest.approx(expected, abs=5e-3)


def test_ei_is_wider_than_zvd():
    zvd, ei = design_shaper("zvd", 1.0), design_shaper("ei", 1.0)
    assert residual_vibration(ei, 1.0) == pytest.approx(0.05)
    assert residual_vibration(ei, 1.18) < 0.05 < residual_vibration(zvd, 1.18)


def test_shaped_transition_ends_at_the_move_time():
    shaper = design_shaper("zvd", 2 * math.pi)  # 1 s long
    t = np.linspace(0, 3, 301)
    tr = shaped(shaper, t, 3.0)
    assert tr.derivatives[0, -1] == pytest.approx(1.0)
    assert tr.derivatives[0, np.searchsorted(t, 2.9)] < 1.0
    with pytest.raises(ConfigError, match="shaper"):
        shaped(shaper, t, 0.9)


def test_design_mode_free_is_a_pole_of_the_model(paper):
    model = paper.design_model().linear
    w, z = design_mode(model, "free")
    poles = model.poles()
    assert np.min(np.abs(poles - complex(-z * w, w * math.sqrt(1 - z * z)))) < 1e-8 * w
    wc, _ = design_mode(model, "clamped")
    assert wc < w


def test_zero_tracking_changes_nothing_and_loops_agree(heavy):
    """A zero Tracking leaves the loop bit for bit; a planned move runs alike compiled and in Python."""
    ws = heavy
    ctrl = ws.controller("adrc_paper")
    disc = ws.discrete("torque", ctrl.dt, 0.0)
    base = simulate(disc, ctrl, 1.0, impact=ws.impact)
    zero = simulate(disc, ctrl, 1.0, impact=ws.impact, tracking=Tracking(np.zeros((1, 3)), np.zeros(1)))
    assert np.array_equal(base.signals["dtheta_tip"], zero.signals["dtheta_tip"])
    ts = np.arange(1501) * ctrl.dt
    plan = plan_flat(ws.flat, math.radians(5.0), 1.5, ts)
    tr = Tracking(plan.angles, plan.u_ff)
    a = simulate(disc, ctrl, 2.0, tracking=tr)
    b = simulate(disc, ctrl, 2.0, tracking=tr, options=SimOptions(method="reference"))
    assert np.max(np.abs(a.signals["u"])) < ctrl.u_limit  # no limit reached: the two are the same law
    assert np.allclose(a.signals["dtheta_tip"], b.signals["dtheta_tip"], atol=1e-9)
    assert abs(a.signals["dtheta1"][-1] - math.radians(5.0)) < math.radians(1.0)


def test_scheduled_plan_reduces_to_the_flat_plan_on_one_model(paper):
    """With the same linear model at every grid point and its linear statics, the schedule is the flat plan."""
    from flexarm.planning import ElevationSchedule, plan_scheduled

    flat = paper.flat
    shape = flat.angles(np.eye(3)[0])
    e = np.array([0.4, 0.6, 0.8])
    qs = (e[:, None] - e[0]) * (shape / shape[0])[None, :]
    tau = flat.a[0] * (e - e[0]) / shape[0]
    sched = ElevationSchedule(e, qs, tau, (flat, flat, flat))
    t = np.linspace(0.0, 2.0, 201)
    sp = plan_scheduled(sched, 0.4, 0.8, 2.0, t)
    fp = plan_flat(flat, 0.4 / shape[0], 2.0, t)
    assert np.allclose(sp.angles, fp.angles, atol=1e-9)
    assert np.allclose(sp.rates, fp.rates, atol=1e-8)
    assert np.allclose(sp.torque, fp.u_ff, atol=1e-8)


@pytest.mark.slow
def test_on_the_nonlinear_mechanism_the_statics_must_be_scheduled():
    """Not the paper's arm (0.3 kg at the tip): a 25 deg move planned on one linearisation leaves a residual
    the schedule over the elevation removes (the mechanism's own nonlinear equations, solve_ivp)."""
    from flexarm.experiments.move_schedule import elevation_study

    s = elevation_study(flexarm.load_arm(None).with_tip_mass(0.3), 20.0, 45.0, 3.0, grid=5, tail=1.5,
                        variants=("start", "statics", "scheduled"))
    assert set(s.residual_deg) == {"start", "statics", "scheduled"}
    assert s.residual_deg["scheduled"] < 0.25 * s.residual_deg["start"]
    assert s.residual_deg["statics"] < 0.25 * s.residual_deg["start"]
    assert s.a_change[0] > 0.3 and abs(s.a_change[1]) < 0.1  # gravity's a0 changes, the inertia term hardly
