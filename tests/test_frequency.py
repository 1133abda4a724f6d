"""Loop analysis: closed-loop poles, margins vs python-control, gain window, Bode PNG, the CLI."""

import json
import math

import control as ct
import numpy as np
import pytest

from flexarm.analysis import loop_analysis, loop_response
from flexarm.cli import main
from flexarm.controllers import (PAPER_ADRC, PAPER_PID, PIDGains, closed_loop_poles, design_adrc, design_pid,
                                 sample_plant)
from flexarm.errors import ConfigError
from flexarm.flatness import flat_output
from flexarm.linear import LinearModel
from models import three_rod_model


@pytest.fixture(scope="module")
def damped():
    """A stable (hanging-like, K > 0) damped 3-dof model: margins are well defined."""
    model, _ = three_rod_model(theta1=math.radians(-60.0), dampers=(2.0, 1.0))
    return model, flat_output(model)


@pytest.fixture(scope="module")
def paper(paper_ws):
    return paper_ws.fit, paper_ws.flat


def _ct_loop(model, ctrl):
    p = sample_plant(model, ctrl.dt)
    G = ct.ss(p.Phi, p.Gam[:, None], p.Cy, np.zeros((3, 1)), ctrl.dt)
    return G, -(ctrl.linear_system() * G)


@pytest.mark.parametrize("kind", ["pid", "adrc"])
def test_poles_and_response_agree_with_python_control(damped, kind):
    model, flat = damped
    ctrl = (design_pid(flat, PIDGains(5.0, 1.0, 2.0, 0.05), 0.01) if kind == "pid"
            else design_adrc(flat, 4.0, 2.0, 0.01))
    an = loop_analysis(model, ctrl, points=2000)
    G, L = _ct_loop(model, ctrl)
    cl = ct.feedback(G, ctrl.linear_system(), sign=+1)
    np.testing.assert_allclose(np.sort_complex(an.poles_z), np.sort_complex(cl.poles()), atol=1e-9)
    assert an.stable == bool(np.max(np.abs(cl.poles())) < 1)
    w = an.omega[::97]
    ref = L(np.exp(1j * w * ctrl.dt))
    np.testing.assert_allclose(an.loop[::97], np.ravel(ref), rtol=1e-8, atol=1e-12)


@pytest.mark.slow
def test_margins_agree_with_a_brute_force_grid_and_python_control_frd(damped):
    """python-control's polynomial method returns spurious crossings on this sampled loop (its
    PM 60.9 deg is not a crossing of |L| = 1); its 'frd' method and a 200 000-point grid agree."""
    model, flat = damped
    ctrl = design_pid(flat, PIDGains(5.0, 1.0, 2.0, 0.05), 0.01)
    an = loop_analysis(model, ctrl, cross_check=True)
    _, L = _ct_loop(model, ctrl)
    w = np.logspace(-3, math.log10(math.pi / ctrl.dt * 0.999), 200_000)
    Lw = np.ravel(L(np.exp(1j * w * ctrl.dt)))
    i = np.nonzero(np.diff(np.sign(np.abs(Lw) - 1)))[0]
    pms = np.remainder(np.angle(Lw[i], deg=True), 360) - 180
    assert len(pms) == len(an.all_phase_margins_deg)
    np.testing.assert_allclose(np.sort(an.all_phase_margins_deg), np.sort(pms), atol=0.01)
    gm, pm, *_ = ct.stability_margins(L, method="frd")
    assert an.phase_margin_deg == pytest.approx(pm, abs=0.5)  # frd interpolates on its own grid
    assert an.gain_margin_db == pytest.approx(20 * math.log10(gm), abs=0.05)
    assert an.python_control["phase_margin_deg_frd"] == pytest.approx(pm)


@pytest.mark.parametrize("kind", ["adrc_paper", "pid_tuned_like"])
def test_gain_window_edges_are_where_a_pole_reaches_the_unit_circle(paper, kind):
    eq, flat = paper
    ref = eq.static.angles
    ctrl = (design_adrc(flat, PAPER_ADRC.omega_o, PAPER_ADRC.omega_c, 1e-3, theta_ref=ref) if kind == "adrc_paper"
            else design_pid(flat, PIDGains(60.0, 1.0, 20.0, 2.0), 1e-3, theta_ref=ref))
    an = loop_analysis(eq.linear, ctrl, points=4000)
    assert an.stable
    plant = sample_plant(eq.linear, ctrl.dt)
    m = ctrl.discrete_matrices()
    for edge in an.gain_window:
        if 0 < edge < math.inf:
            rad = [np.max(np.abs(closed_loop_poles(plant, m, g))) for g in (edge * 0.999, edge * 1.001)]
            assert min(rad) < 1.0 < max(rad)
    # the gain margin is one of the window edges (a second route: frequency response vs poles)
    edges_db = [20 * math.log10(e) for e in an.gain_window if 0 < e < math.inf]
    assert min(abs(an.gain_margin_db - e) for e in edges_db) < 1e-3


def test_paper_adrc_margins_agree_with_python_control_on_the_same_grid(paper):
    """MATH.md warns that python-control's own margin search fails on these loops (it does: on
    adrc_paper its default method gives PM ~ 0); its margin search on our frequency data
    (control.frd) must find the same crossings as ours, and our GM must be a gain-window edge."""
    eq, flat = paper
    ctrl = design_adrc(flat, PAPER_ADRC.omega_o, PAPER_ADRC.omega_c, 1e-3, theta_ref=eq.static.angles)
    an = loop_analysis(eq.linear, ctrl, cross_check=True)
    assert an.phase_margin_deg == pytest.approx(an.python_control["phase_margin_deg_grid"], abs=0.05)
    assert an.gain_margin_db == pytest.approx(an.python_control["gain_margin_db_grid"], abs=0.01)
    assert 5.0 < an.phase_margin_deg < 30.0  # a crossing really exists, with a modest margin
    assert abs(an.python_control["phase_margin_deg"] - an.phase_margin_deg) > 5.0  # the documented failure


def test_paper_pid_is_unstable_because_kp_does_not_beat_gravity(paper):
    eq, flat = paper
    assert PAPER_PID.kp < -flat.a[0]  # DC: a0 + kp < 0, so a real pole lies in the right half plane
    ctrl = design_pid(flat, PAPER_PID, 1e-3)
    an = loop_analysis(eq.linear, ctrl, points=1000)
    assert not an.stable
    real_unstable = [p for p in an.poles if p.real > 0 and abs(p.imag) < 1e-9]
    assert real_unstable
    assert all(math.isnan(x) for x in an.gain_window)


@pytest.mark.parametrize("gains", [(40.0, 1.0, 10.0, 0.02), (80.0, 5.0, 30.0, 0.1), (50.0, 0.5, 3.0, 1.0)])
def test_no_first_order_filtered_pid_stabilises_an_undamped_model(gains):
    """Hurwitz determinant Delta_2 = 0 for every gain (controllers.pid module text)."""
    model, _ = three_rod_model(k=(80.0, 40.0))
    flat = flat_output(model)
    kp, ki, kd, tf = gains
    s = ct.tf("s")
    loop = ct.feedback(flat.transfer_function(), kp + ki / s + kd * s / (tf * s + 1))
    assert np.max(np.real(loop.poles())) > -1e-6


def test_loop_response_and_analysis_validate_input(damped):
    model, flat = damped
    ctrl = design_adrc(flat, 4.0, 2.0, 0.01)
    w, L = loop_response(model, ctrl, omega=[1.0, 2.0])
    assert L.shape == (2,)
    with pytest.raises(ConfigError, match="points"):
        loop_analysis(model, ctrl, points=10)
    two = LinearModel(np.eye(2), np.zeros((2, 2)), np.eye(2), np.array([1.0, 0.0]), np.eye(2))
    with pytest.raises(ConfigError, match="C_out"):
        loop_analysis(two, ctrl)


def test_cli_design_json_and_figures(paper_ws, tmp_path, capsys):
    """Every case of the registry the packaged gains file provides is analysed (by default), each
    case named with --controller gets its Bode and Nyquist PNGs."""
    assert main(["design", "--json"]) == 0
    every = json.loads(capsys.readouterr().out)
    cases = [c for c in paper_ws.cases() if c != "free"]
    assert sorted(every["closed_loop"]) == sorted(cases) and len(cases) == 11  # with lqr_sensed, lqr_tuned
    assert every["closed_loop"]["adrc_tuned"]["stable"] and every["specs"]["adrc_tuned"]["type"] == "ModelADRCSpec"
    out = tmp_path / "figs"
    assert main(["design", "--json", "--out", str(out), "--controller", "adrc_paper", "pid_paper", "pid_tuned"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert sorted(p.name for p in out.iterdir()) == sorted(f"{kind}_{c}.png" for c in data["closed_loop"]
                                                           for kind in ("bode", "nyquist"))
    assert data["closed_loop"]["adrc_paper"] == every["closed_loop"]["adrc_paper"]
    assert set(data["flat_output"]) >= {"c", "a", "normalisation"}
    assert sum(data["flat_output"]["c"]) == pytest.approx(1.0)
    assert set(data["adrc"]) >= {"omega_o", "omega_c", "b0", "model_term", "dt"}
    assert data["adrc"]["b0"] == pytest.approx(1 / data["flat_output"]["a"][1])
    assert set(data["pid"]) >= {"kp", "ki", "kd", "tf", "dt"}
    for name in ("adrc_paper", "pid_paper", "pid_tuned"):
        entry = data["closed_loop"][name]
        assert set(entry) >= {"stable", "poles", "max_real_pole", "phase_margin_deg", "gain_margin_db", "gain_window"}
        assert entry["stable"] == (entry["max_real_pole"] < 0)
        assert (out / f"bode_{name}.png").exists()
    assert data["closed_loop"]["pid_paper"]["stable"] is False
    assert data["closed_loop"]["pid_tuned"]["stable"] is True


def test_cli_design_bad_dt_exits_2(capsys):
    assert main(["design", "--dt", "-1"]) == 2
    assert "--dt" in capsys.readouterr().err


class _StaticFeedback:
    """``u = -k y[0]`` (one dummy state): a controller whose static loop has a closed form."""

    def __init__(self, k: float, dt: float):
        self.k, self.dt = k, dt

    def discrete_matrices(self):
        from flexarm.controllers.base import DiscreteMatrices

        return DiscreteMatrices(Ac=np.zeros((1, 1)), By=np.zeros((1, 3)), Bu=np.zeros(1), Cc=np.zeros(1),
                                Dy=np.array([-self.k, 0.0, 0.0]), dt=self.dt, states=("dummy",))


def test_load_offset_matches_the_stiffness_closed_form():
    """Static output feedback u = -k q0 on M q'' + C q' + K q = B (u + d): (K + k B e0^T) q = B d."""
    from flexarm.analysis.load_offset import load_offset

    M = np.array([[3.0, 0.5, 0.1], [0.5, 2.0, 0.3], [0.1, 0.3, 1.0]])
    K = np.array([[-4.0, -1.0, 0.0], [-1.0, 60.0, -20.0], [0.0, -20.0, 20.0]])
    B = np.array([1.0, 0.0, 0.0])
    model = LinearModel(M, np.diag([0.5, 0.05, 0.05]), K, B, np.eye(3))
    k = 10.0
    expect = np.linalg.solve(K + k * np.outer(B, [1.0, 0.0, 0.0]), B)
    np.testing.assert_allclose(load_offset(model, _StaticFeedback(k, 0.01)), expect, rtol=1e-9)
    assert np.all(np.isnan(load_offset(model, _StaticFeedback(2.0, 0.01))))  # K00 - 4 + 2 < 0: unstable


def test_extended_state_and_integral_action_hold_the_pose_under_a_load(paper_ws):
    """On the test arm: the ADRC (extended state) and the LQG with sigma_d have no static offset;
    the plain LQG has one (the number the README quotes per 10 N m)."""
    from flexarm.analysis.load_offset import load_offset
    from flexarm.controllers.specs import LQGSpec

    model = paper_ws.test_arm("torque").linear
    adrc = paper_ws.controller("adrc_paper")
    g = {"r": 1e-5, "q_rate": 1e-5, "sigma_w": 0.5, "dt": 0.001}
    plain = paper_ws.controller(LQGSpec(**g))
    ext = paper_ws.controller(LQGSpec(**g, sigma_d=0.01))
    assert np.max(np.abs(load_offset(model, adrc))) < 1e-9
    assert np.max(np.abs(load_offset(model, ext))) < 1e-9
    assert np.min(np.abs(load_offset(model, plain))) > math.radians(0.05)  # > 0.05 deg per N m


def test_tip_load_offset_matches_the_simulation_and_the_static_closed_form(paper_ws):
    """An unknown 0.5 kg at the tip, three ways: the loop's DC gain (load_offset), the compiled
    simulation's steady state under the constant tip force, and (for a flat ADRC, which holds F = 0
    by its extended state) the static solve K q = B tau + f_tip with c . angles = 0."""
    from flexarm.analysis.load_offset import load_offset
    from flexarm.sim.loop import simulate

    load = paper_ws.tip_load(0.5)
    ta = load.test_arm
    assert load.force == pytest.approx(-0.5 * 9.81 * math.cos(ta.static_angles[2]))
    # a flat-output ADRC without the damper (the damper's filter leaks at DC; the paper's gains
    # diverge on this step: the slow loop lets the arm swing past 45 deg)
    adrc = paper_ws.controller("adrc2_tuned")
    dc = load_offset(ta.linear, adrc, load.generalised_force)
    n = int(round(80.0 / adrc.dt))
    run = simulate(ta, adrc, 80.0, force=np.full(n, load.force))
    final = np.array([run[s][-1] for s in ("dtheta1", "dtheta_A2", "dtheta_tip")])
    np.testing.assert_allclose(final, dc, atol=2e-5)
    # static closed form: [K  -B; c C  0] [q; tau] = [f; 0]
    m = ta.linear
    c = paper_ws.flat.c
    A = np.block([[m.K, -m.B[:, None]], [(c @ m.C_out[:3])[None, :], np.zeros((1, 1))]])
    q = np.linalg.solve(A, np.concatenate([load.generalised_force, [0.0]]))[:-1]
    np.testing.assert_allclose(dc, m.C_out[:3] @ q, rtol=1e-6, atol=1e-9)
    assert abs(c @ dc) < 1e-9 and math.degrees(dc[2]) < -1.0  # F held; the tip still sags


def test_under_a_tip_load_the_flat_adrc_holds_F_and_the_model_based_one_does_not(paper_ws):
    """The documented trade: 0.5 kg unknown at the tip. The flat-output ADRC holds F (its one
    extended state integrates the F error); the model-based ADRC's input extended state does not,
    and its tip ends far lower (docs/tuning.md quotes -3.4 and -16.8 deg)."""
    from flexarm.analysis.load_offset import load_offset

    load = paper_ws.tip_load(0.5)
    c = paper_ws.flat.c
    flat2 = load_offset(load.test_arm.linear, paper_ws.controller("adrc2_tuned"), load.generalised_force)
    model = load_offset(load.test_arm.linear, paper_ws.controller("adrc_tuned"), load.generalised_force)
    assert abs(c @ flat2) < 1e-9
    assert math.degrees(abs(c @ model)) > 5.0
    assert math.degrees(model[2]) < 3 * math.degrees(flat2[2]) < 0.0


@pytest.mark.slow
def test_every_registry_design_has_the_margins_python_control_finds_on_the_same_grid(paper_ws):
    """The python-control cross-check of our margins, on every case the design command analyses:
    python-control's margin search on our frequency data (``control.frd``) finds the crossings we
    report (its own state-space methods are the ones that fail on these loops, see above)."""
    import warnings

    # one loop of every structure the recorded design fixture does not cross-check (it holds
    # python-control's margins of adrc_paper, pid_paper and pid_tuned): the order-4 ADRC with the
    # mode-2 damper, the model-based ADRC, the LQG with integral action, the reference on the test arm
    for case in ("adrc4_tuned", "adrc_tuned", "lqi_tuned", "lqr"):
        an = loop_analysis(paper_ws.fit.linear, paper_ws.controller(case))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            gm, pm, *_ = ct.stability_margins(ct.frd(an.loop, an.omega))
        gm_db = 20 * math.log10(gm) if 0 < gm < math.inf else math.inf
        for ours, theirs, tol in ((an.phase_margin_deg, pm, 0.05), (an.gain_margin_db, gm_db, 0.01)):
            if math.isfinite(ours):
                assert ours == pytest.approx(theirs, abs=tol), case
            else:
                assert not math.isfinite(theirs), case


def test_design_cli_analyses_a_user_gains_file_and_checks_it(tmp_path, capsys):
    g = tmp_path / "g.toml"
    g.write_text("[pid_tuned]\nkp = 60.0\nki = 1.0\nkd = 20.0\ntf = 2.0\n")
    assert main(["design", "--json", "--gains", str(g), "--controller", "pid_tuned", "lqr", "--dt", "0.002"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert sorted(data["closed_loop"]) == ["lqr", "pid_tuned"]
    assert data["pid_tuned"]["kp"] == 60.0 and data["specs"]["pid_tuned"]["dt"] == 0.002
    g.write_text("[pid_tuned]\nkp = 60.0\nki = 1.0\nkdd = 20.0\ntf = 2.0\n")
    assert main(["design", "--gains", str(g)]) == 2
    err = capsys.readouterr().err
    assert "[pid_tuned].kdd" in err and "did you mean kd?" in err and len(err.strip().splitlines()) == 1


def test_design_cli_on_the_test_arm_is_the_loop_analysis_there(paper_ws, capsys):
    assert main(["design", "--json", "--plant", "test", "--controller", "adrc_tuned"]) == 0
    data = json.loads(capsys.readouterr().out)
    an = loop_analysis(paper_ws.test_arm("torque").linear, paper_ws.controller("adrc_tuned"))
    assert data["plant"] == "test" and list(data["closed_loop"]) == ["adrc_tuned"]
    assert data["closed_loop"]["adrc_tuned"]["gain_window"] == pytest.approx(list(an.gain_window), rel=1e-9)
    assert data["closed_loop"]["adrc_tuned"]["phase_margin_deg"] == pytest.approx(an.phase_margin_deg, rel=1e-9)
