"""The LP lower bound on settling time: its input really settles; controllers never beat it."""

import math

import numpy as np
import pytest
from scipy.linalg import expm

from flexarm.analysis.bounds import BoundOptions, settling_lower_bound
from flexarm.analysis.metrics import run_metrics
from flexarm.controllers.lqg import LQGWeights, design_lqg
from flexarm.errors import ConfigError
from flexarm.plant import build_linearised_arm
from flexarm.sim.loop import simulate

DT = 0.005


@pytest.fixture(scope="module")
def setup(paper_arm, paper_ws):
    imp = paper_ws.impact
    ta = build_linearised_arm(paper_arm, "torque", elements=8, force_position=imp.position)
    b = settling_lower_bound(ta, imp, 40.0, BoundOptions(input_dt=DT, check_dt=0.02, horizon=3.0))
    return ta, imp, b


def test_returned_input_settles_by_independent_simulation(setup):
    ta, imp, b = setup
    assert math.isfinite(b.lower_bound_s) and b.u.size
    assert np.max(np.abs(b.u)) <= 40.0 + 1e-6
    lin = ta.linear
    A, Bs, Cs, _ = lin.state_space()
    Bf = np.concatenate([np.zeros(lin.n), np.linalg.solve(lin.M, ta.B_force)])
    n = A.shape[0]
    aug = np.zeros((n + 2, n + 2))
    aug[:n, :n], aug[:n, n], aug[:n, n + 1] = A, Bs[:, 0], Bf
    E = expm(aug * DT)
    f = imp.sample_means(DT, b.u.size)
    x = np.zeros(n)
    step = 4
    worst = 0.0
    for k in range(b.u.size):
        x = E[:n, :n] @ x + E[:n, n] * b.u[k] + E[:n, n + 1] * f[k]
        if (k + 1) % step == 0 and (k + 1) // step >= round(b.feasible_from_s / 0.02):
            worst = max(worst, abs(Cs[2] @ x))
    assert worst <= math.radians(1.0) * (1 + 1e-6)


def test_a_stronger_actuator_never_raises_the_bound(setup):
    ta, imp, b = setup
    b2 = settling_lower_bound(ta, imp, 80.0, BoundOptions(input_dt=DT, check_dt=0.02, horizon=3.0))
    assert b2.lower_bound_s <= b.lower_bound_s
    weak = settling_lower_bound(ta, imp, 2.0, BoundOptions(input_dt=DT, check_dt=0.02, horizon=3.0))
    assert weak.lower_bound_s >= b.lower_bound_s


def test_a_controller_at_the_same_hold_period_does_not_beat_it(setup):
    ta, imp, b = setup
    ctl = design_lqg(ta.linear, DT, LQGWeights(r=1e-5, modes=6), u_limit=40.0, theta_ref=ta.static_angles)
    m = run_metrics(simulate(ta, ctl, 3.0, impact=imp))
    assert m.settle_1deg_s > b.lower_bound_s


def test_check_period_must_be_a_multiple(setup):
    ta, imp, _ = setup
    with pytest.raises(ConfigError, match="check_dt"):
        settling_lower_bound(ta, imp, 40.0, BoundOptions(input_dt=0.003, check_dt=0.02))


def test_block_lps_decide_every_question_as_the_full_lp_does(setup):
    """The bisection's questions, each decided twice: by the small LPs of held inputs with their dual
    certificate (what the bound uses) and by the full LP on every input sample; same answers, and
    the held input that the small LP finds does settle (checked on the full response)."""
    from flexarm.analysis import bounds

    ta, imp, b = setup
    step = round(0.02 / DT)
    n_chk = round(3.0 / 0.02)
    free, h = bounds._responses(ta, imp, DT, n_chk * step, 2)
    idx = np.arange(n_chk + 1) * step
    lag = idx[:, None] - np.arange(n_chk * step)[None, :]
    H = np.where(lag >= 1, h[np.clip(lag, 0, n_chk * step)], 0.0)
    F = free[idx]
    n_min = round(b.feasible_from_s / 0.02)
    bound = math.radians(1.0)
    for N in sorted({0, n_min // 2, n_min - 1, n_min, n_min + 1, n_chk}):
        counts = {"reduced": 0, "full": 0}
        u = bounds._decide(H[N:], F[N:], step, bound, 40.0, counts)
        full = bounds._full_lp(H[N:], F[N:], bound, 40.0)
        assert (u is None) == (full is None), N
        assert (u is None) == (N < n_min), N
        if u is not None:
            assert np.max(np.abs(u)) <= 40.0 + 1e-9
            assert np.max(np.abs(F[N:] + H[N:] @ u)) <= bound * (1 + 1e-6)
    assert b.full_lp_solves == 0 and b.reduced_lp_solves >= b.lp_solves
    full = settling_lower_bound(ta, imp, 40.0, BoundOptions(input_dt=DT, check_dt=0.02, horizon=3.0, lp="full"))
    assert full.lower_bound_s == b.lower_bound_s and full.full_lp_solves == full.lp_solves == b.lp_solves
    with pytest.raises(ConfigError, match="lp"):
        settling_lower_bound(ta, imp, 40.0, BoundOptions(lp="simplex"))
