"""Tuning: the robustness set, the objective's constraints, the gains file round trip, the search."""

import math

import numpy as np
import pytest

from flexarm.analysis.frequency import gain_window
from flexarm.analysis.metrics import run_metrics
from flexarm.controllers.design import sample_plant
from flexarm.controllers.gains_file import gains_text, load_gains, parse_gains, write_gains
from flexarm.controllers.specs import FlatADRCSpec, LQGSpec, LQRSpec, ModelADRCSpec, PIDSpec
from flexarm.errors import ConfigError
from flexarm.sim import SimOptions
from flexarm.sim.loop import simulate
from flexarm.tuning.objective import build_context, evaluate
from flexarm.tuning.points import OperatingPoint, robustness_set
from flexarm.tuning.search import SearchOptions, tune

PACKAGED = load_gains()


def _tune(arm, kind, points, duration, grid=None, **search):
    """The search in this process (one worker) with ``duration`` s runs."""
    from flexarm.tuning.objective import ObjectiveOptions

    return tune(arm, kind, points, grid=grid, objective=ObjectiveOptions(duration=duration),
                search=SearchOptions(workers=1, **search))


def test_robustness_set_is_the_grid(paper_arm):
    pts = robustness_set((15, 45), (0, 0.5))
    assert [(p.elevation_deg, p.tip_mass) for p in pts] == [(15, 0), (15, 0.5), (45, 0), (45, 0.5)]
    a = pts[3].apply(paper_arm)
    assert a.elevation == pytest.approx(math.radians(45)) and a.tip_mass == 0.5
    with pytest.raises(ConfigError, match="tip_masses"):
        robustness_set((30,), (-1,))


@pytest.fixture(scope="module")
def ctx(paper_arm):
    return build_context(paper_arm, robustness_set((30.0, 45.0), (0.0,)), duration=12.0)


def test_objective_is_the_worst_point_of_independent_runs(ctx):
    cand = FlatADRCSpec(omega_o=3.0, omega_c=1.32)
    ev = evaluate(ctx, cand, stop_early=False)
    times = []
    for i, ws in enumerate(ctx.workspaces):
        ctl = ctx.design(cand, i)
        times.append(run_metrics(simulate(ws.test_arm("torque"), ctl, 12.0, impact=ws.impact)).settle_1deg_s)
    assert [p.settle_1deg_s for p in ev.points] == times
    if ev.feasible:
        assert ev.cost == max(times)


def test_gain_window_flag_agrees_with_analysis_gain_window(ctx):
    for cand in (FlatADRCSpec(omega_o=1.1, omega_c=1.32), FlatADRCSpec(omega_o=3.0, omega_c=1.32)):
        ev = evaluate(ctx, cand, stop_early=False)
        i = ctx.nominal_index
        ctl = ctx.design(cand, i)
        lo, hi = gain_window(sample_plant(ctx.workspaces[i].test_arm("torque").linear, ctl.dt), ctl)
        assert ev.points[i].gain_window_ok == (lo <= 0.7 and hi >= 1.5)


def test_unstable_candidate_is_infeasible(ctx):
    ev = evaluate(ctx, FlatADRCSpec(omega_o=20.0, omega_c=5.0))
    assert not ev.feasible and ev.cost >= 1000.0


def test_gains_file_round_trip(tmp_path):
    doc = {"adrc_tuned": {"omega_o": 2.5, "omega_c": 3.0, "dt": 0.005,
                          "result": {"worst_settle_1deg_s": math.inf, "points": ["a", "b"]}},
           "lqi_tuned": {"r": 1e-6, "q_int": 5, "design_tip_mass": 0.2}}
    p = write_gains(tmp_path / "g.toml", parse_gains(doc), "made by a test\nsecond line")
    assert p.read_text().startswith("# made by a test\n# second line")
    back = load_gains(p)
    assert back.spec("adrc_tuned") == FlatADRCSpec(omega_o=2.5, omega_c=3.0, dt=0.005)
    assert back.results["adrc_tuned"]["worst_settle_1deg_s"] == math.inf
    assert back.spec("lqi_tuned") == LQGSpec(r=1e-6, q_int=5.0, design_tip_mass=0.2)
    assert gains_text(back, "made by a test\nsecond line") == p.read_text()
    (tmp_path / "bad.toml").write_text("[adrc_tuned]\nomega_o = 1\n")
    with pytest.raises(ConfigError, match="omega_c"):
        load_gains(tmp_path / "bad.toml")


def test_the_packaged_gains_file_round_trips_to_the_same_specs(tmp_path):
    p = write_gains(tmp_path / "g.toml", PACKAGED, "copy")
    back = load_gains(p)
    assert dict(back.specs) == dict(PACKAGED.specs) and set(back.results) == set(PACKAGED.results)


def test_packaged_gains_file_has_the_adrcs_and_the_pid():
    """adrc_tuned is the model-based ADRC (with its extended state), adrc4_tuned the flat-output one;
    pid_tuned is packaged too (nothing is searched at run time)."""
    t = PACKAGED.spec("adrc_tuned")
    assert isinstance(t, ModelADRCSpec) and t.sigma_d > 0 and t.to_table()["structure"] == "model"
    assert PACKAGED.spec("adrc4_tuned").damper_gain is not None
    assert isinstance(PACKAGED.spec("pid_tuned"), PIDSpec)


def test_search_never_returns_worse_than_its_grid(paper_arm):
    pts = (OperatingPoint(30.0, 0.0),)
    grid = [FlatADRCSpec(omega_o=wo, omega_c=wc, dt=0.001) for wo in (1.1, 3.0) for wc in (1.32, 2.0)]
    res = _tune(paper_arm, "adrc", pts, 12.0, grid=grid, maxiter=8)
    assert res.best.cost <= res.grid_best.cost
    ctx1 = build_context(paper_arm, pts, duration=12.0)
    brute = min(evaluate(ctx1, c).cost for c in grid)
    assert res.grid_best.cost == pytest.approx(brute)



@pytest.mark.slow
def test_multi_start_never_returns_worse_than_its_best_start(paper_arm):
    from flexarm.tuning.search import _starts

    pts = (OperatingPoint(30.0, 0.0),)
    grid = [FlatADRCSpec(omega_o=wo, omega_c=wc, dt=0.001) for wo in (1.1, 3.0) for wc in (1.32, 2.0)]
    grid.append(FlatADRCSpec(omega_o=3.0, omega_c=2.0, dt=0.001))  # a duplicate: one start only
    one = _tune(paper_arm, "adrc", pts, 12.0, grid=grid, maxiter=4)
    multi = _tune(paper_arm, "adrc", pts, 12.0, grid=grid, maxiter=4, starts=3)
    ctx1 = build_context(paper_arm, pts, duration=12.0)
    evs = [evaluate(ctx1, c) for c in grid]
    picks = _starts(evs, 3)
    assert len({e.spec for e in picks}) == len(picks) >= 2
    assert all(e.cost < 1e3 for e in picks) and picks[0].cost == min(e.cost for e in evs)
    assert multi.best.cost <= min(e.cost for e in picks) + 1e-12
    assert multi.best.cost <= one.best.cost + 1e-12  # the first start is the single refinement
    assert multi.evaluations > one.evaluations
    with pytest.raises(ConfigError, match="starts"):
        _tune(paper_arm, "adrc", pts, 12.0, grid=grid, starts=0)

# ----------------------------------------------------------------------------- higher-order ADRC (issue 6)

from flexarm.analysis.frequency import loop_analysis  # noqa: E402
from flexarm.experiments import run_case  # noqa: E402
from flexarm.tuning.grids import default_grid  # noqa: E402
from flexarm.tuning.search import refined_keys  # noqa: E402


def _scales(arm=None):
    from flexarm.arm import default_arm
    from flexarm.experiments import Workspace
    from flexarm.tuning.grids import GridScales

    return GridScales.from_design(Workspace(arm or default_arm()).design_model())


def test_default_grid_searches_the_order_and_keeps_the_paper_structure():
    grid = default_grid("adrc", 1e-3, scales=_scales())
    orders = {c.order for c in grid}
    assert orders == {2, 4}
    assert {c.dt for c in grid} == {1e-3, 2e-3, 5e-3}
    assert {c.order for c in default_grid("adrc", 1e-3, orders=(6,), scales=_scales())} == {6}
    four = next(c for c in grid if c.order == 4 and c.observer_flex_zeta is not None)
    assert refined_keys(four) == ("omega_o", "omega_c", "flex_zeta", "observer_flex_zeta")
    assert refined_keys(FlatADRCSpec(omega_o=1, omega_c=1, order=2)) == ("omega_o", "omega_c")
    with pytest.raises(ConfigError, match="orders"):
        default_grid("adrc", 1e-3, orders=(3,), scales=_scales())


def test_candidate_carries_the_order_into_the_controller(ctx):
    c = ctx.design(FlatADRCSpec(omega_o=8.0, omega_c=1.5, order=4, flex_zeta=0.5), ctx.nominal_index)
    assert c.order == 4 and c.eso.L.shape == (5,) and c.poles is not None


def test_packaged_gains_keep_the_paper_structure_beside_the_winner(paper_ws):
    assert PACKAGED.spec("adrc2_tuned").order == 2 and PACKAGED.spec("adrc4_tuned").order == 4
    assert {"adrc2_tuned", "adrc4_tuned", "adrc_tuned", "pid_tuned"} <= set(paper_ws.cases())


@pytest.fixture(scope="module")
def tuned_nominal(paper_ws):
    """The packaged flat-output order-4 ADRC with the mode-2 damper."""
    return paper_ws.controller("adrc4_tuned")


@pytest.mark.parametrize("case", ["adrc_tuned", "adrc4_tuned"])
def test_packaged_adrcs_are_stable_on_the_nominal_test_arm_with_the_gain_window(paper_ws, case):
    an = loop_analysis(paper_ws.test_arm("torque").linear, paper_ws.controller(case), points=2000)
    assert an.stable and an.max_real_pole < 0
    lo, hi = an.gain_window
    assert lo <= 0.7 and hi >= 1.5


@pytest.mark.parametrize("case", ["adrc_tuned", "adrc4_tuned"])
def test_packaged_adrc_settles_as_its_result_table_says(paper_arm, paper_ws, case):
    res = PACKAGED.results[case]
    nominal = res["points"].index(f"{paper_arm.elevation_deg:g}deg/{paper_arm.tip_mass:g}kg")
    m = run_metrics(run_case(paper_ws, case, 20.0))  # recomputed: the real simulation
    assert m.stable
    assert m.settle_1deg_s == pytest.approx(res["settle_1deg_s"][nominal], abs=1.5e-3)
    assert max(res["settle_1deg_s"]) == pytest.approx(res["worst_settle_1deg_s"])
    # both beat the paper's structure tuned the same way by a wide margin at nominal
    m2 = run_metrics(run_case(paper_ws, "adrc2_tuned", 20.0))
    assert m.settle_1deg_s < 0.5 * m2.settle_1deg_s


@pytest.mark.slow
def test_packaged_model_adrc_meets_the_issue_targets_over_the_whole_set(paper_arm, paper_ws):
    """Issue 6's acceptance, re-measured with the tuner's own objective (nine real simulations of
    the compiled loop, designed once on the nominal arm's equivalent model): adrc_tuned below 1 deg
    within 3 s at the nominal point and within 4 s at every point, feasible (gain window, 10 ms
    delay margin), and holding the pose under an unknown load (no static offset)."""
    from flexarm.analysis.load_offset import load_offset

    spec, res = PACKAGED.spec("adrc_tuned"), PACKAGED.results["adrc_tuned"]
    ctx9 = build_context(paper_arm, duration=20.0, delay_margin=res["delay_margin_s"], design_fit=spec.design_fit)
    ev = evaluate(ctx9, spec, stop_early=False)
    assert ev.feasible
    np.testing.assert_allclose([p.settle_1deg_s for p in ev.points], res["settle_1deg_s"], atol=1.5e-3)
    assert ev.points[ctx9.nominal_index].settle_1deg_s < 3.0 and ev.worst_settle_1deg_s < 4.0
    ctrl = paper_ws.controller("adrc_tuned")
    assert np.max(np.abs(load_offset(paper_ws.test_arm("torque").linear, ctrl))) < 1e-9


def test_design_fit_selects_the_design_model(paper_arm, tmp_path):
    """``design_fit`` in the context and in a gains table both change the design model (its flat
    output) to that fit's, computed independently here; the default stays the default fit."""
    from flexarm.equivalent import fit_equivalent
    from flexarm.experiments import Workspace
    from flexarm.flatness import flat_output

    pts = robustness_set((30.0,), (0.0,))
    modal = flat_output(fit_equivalent(paper_arm, "static-modal").linear)
    default = flat_output(fit_equivalent(paper_arm).linear)
    assert not np.allclose(modal.c, default.c)
    c = build_context(paper_arm, pts, duration=1.0, design_fit="static-modal")
    assert np.allclose(c.design_model().flat.c, modal.c)
    assert np.allclose(build_context(paper_arm, pts, duration=1.0).design_model().flat.c, default.c)
    with pytest.raises(ConfigError, match="design_fit"):
        build_context(paper_arm, pts, duration=1.0, design_fit="nope")
    path = write_gains(tmp_path / "g.toml", parse_gains({"adrc_tuned": {"omega_o": 3.0, "omega_c": 1.3, "dt": 0.001,
                                                                        "design_fit": "static-modal"}}), "test")
    ws = Workspace(paper_arm, path)
    a = ws.controller("adrc_tuned")
    b = ws.controller(FlatADRCSpec(omega_o=3.0, omega_c=1.3, dt=0.001))
    assert np.allclose(a.c, modal.c) and np.allclose(b.c, default.c)


def test_tune_cli_rejects_an_unknown_design_fit(capsys):
    from flexarm.cli import main

    assert main(["tune", "--design-fit", "nope", "--quiet"]) == 2
    assert "--design-fit" in capsys.readouterr().err


# ----------------------------------------------------------------------------- delay margin (issue 6)

from flexarm.plant.sensors import Sensors  # noqa: E402
from flexarm.tuning.objective import DEFAULT_DELAY_MARGIN, checked_delay  # noqa: E402

#: The order-4 gains packaged before the delay margin (tuned on the angle-element arm): a 5 ms sensor
#: delay destabilises them (benchmarks/bench_sensors.py).
OLD_ORDER4 = {"omega_o": 13.015229685925872, "omega_c": 1.1903265744576093, "dt": 0.001, "order": 4,
              "flex_zeta": 0.7268361412777569, "observer_flex_zeta": 0.16784352470173908}
PAPER = {"omega_o": 1.1, "omega_c": 1.32, "dt": 0.001}


@pytest.fixture(scope="module")
def nominal_ctx(paper_arm):
    return build_context(paper_arm, robustness_set((30.0,), (0.0,)), duration=20.0)


def test_delay_margin_agrees_with_a_brute_force_delayed_simulation(nominal_ctx):
    """The old order-4 gains are rejected and the paper's ADRC accepted, exactly as an independent
    20 s run with ``Sensors(delay=5 ms)`` shows them unstable / settling.  (The gain window is left
    out here: the paper's ADRC fails it on its own, which would hide what the delay decides.)"""
    c = nominal_ctx
    assert c.options.delay_margin == DEFAULT_DELAY_MARGIN == 0.005
    ta, imp = c.workspaces[0].test_arm("torque"), c.workspaces[0].impact
    verdicts = {}
    for name, params in (("old", OLD_ORDER4), ("paper", PAPER)):
        cand = FlatADRCSpec(**params)
        ev = evaluate(c, cand, check_gain=False, stop_early=False)
        ctl = c.design(cand, 0)
        brute = run_metrics(simulate(ta, ctl, 20.0, impact=imp, options=SimOptions(sensors=Sensors(delay=0.005))))
        ok = bool(brute.stable) and math.isfinite(brute.settle_1deg_s)
        assert ev.points[0].delay_ok == ok
        if ok:
            assert ev.points[0].delay_settle_1deg_s == pytest.approx(brute.settle_1deg_s)
        # without the delay both are feasible at nominal: the margin is what decides
        assert evaluate(c, cand, check_gain=False, check_delay=False).feasible
        verdicts[name] = (ev.feasible, ok)
    assert verdicts == {"old": (False, False), "paper": (True, True)}


def test_delay_margin_is_rounded_up_and_validated(paper_arm):
    assert checked_delay(0.005, 0.001) == pytest.approx(0.005)
    assert checked_delay(0.005, 0.002) == pytest.approx(0.006)  # Sensors alone would round to 4 ms
    assert checked_delay(0.005, 0.005) == pytest.approx(0.005)
    assert checked_delay(0.0, 0.001) == 0.0
    pts = robustness_set((30.0,), (0.0,))
    with pytest.raises(ConfigError, match="delay_margin"):
        build_context(paper_arm, pts, duration=1.0, delay_margin=-0.001)
    with pytest.raises(ConfigError, match="delay_margin_at"):
        build_context(paper_arm, pts, duration=1.0, delay_margin_at="some")


def test_tune_cli_rejects_a_negative_delay_margin(capsys):
    from flexarm.cli import main

    assert main(["tune", "--delay-margin", "-0.01", "--quiet"]) == 2
    assert "--delay-margin" in capsys.readouterr().err


def test_packaged_adrc_tuned_survives_a_5ms_sensor_delay(paper_arm, paper_ws):
    """Real simulation of the packaged winner at the nominal point: stable and settling with the
    sensors delayed by 5 ms, and with its recorded margin as its result table (the tuner's) says."""
    res = PACKAGED.results["adrc_tuned"]
    assert res["delay_margin_s"] >= 0.005
    nominal = res["points"].index(f"{paper_arm.elevation_deg:g}deg/{paper_arm.tip_mass:g}kg")
    m5 = run_metrics(run_case(paper_ws, "adrc_tuned", 20.0, options=SimOptions(sensors=Sensors(delay=0.005))))
    assert m5.stable and math.isfinite(m5.settle_1deg_s)
    m = run_metrics(run_case(paper_ws, "adrc_tuned", 20.0, options=SimOptions(sensors=Sensors(delay=res["delay_margin_s"]))))
    assert m.stable and math.isfinite(m.settle_1deg_s)
    assert m.settle_1deg_s == pytest.approx(res["delay_settle_1deg_s"][nominal], abs=1.5e-3)
    m2 = run_metrics(run_case(paper_ws, "adrc2_tuned", 20.0, options=SimOptions(sensors=Sensors(delay=0.005))))
    assert m2.stable and math.isfinite(m2.settle_1deg_s)


def test_damper_grid_and_refined_keys():
    from flexarm.tuning.grids import damper_grid

    base = FlatADRCSpec(omega_o=12.0, omega_c=1.1, dt=0.001, order=4, flex_zeta=0.7, observer_flex_zeta=0.19,
                        design_fit="static-w1")
    g = damper_grid(base)
    assert g[0].damper_gain is None and g[0].design_fit is None and len(g) == 1 + 4 * 6 * 2
    assert refined_keys(g[1])[-3:] == ("damper_gain", "damper_phase", "damper_zeta")
    with pytest.raises(ConfigError):
        damper_grid(FlatADRCSpec(omega_o=12.0, omega_c=1.1, order=2))


def test_packaged_adrc4_tuned_damper_adds_mode2_damping(paper_arm, tuned_nominal):
    """The packaged winner carries the mode-2 damper; without it the second torque-driven mode
    (~43 rad/s in closed loop) is less damped."""
    from flexarm.controllers import ModeDamper
    from flexarm.controllers.design import closed_loop_poles, sample_plant
    from flexarm.plant import build_linearised_arm

    assert isinstance(tuned_nominal, ModeDamper)
    sp = sample_plant(build_linearised_arm(paper_arm, "torque").linear, tuned_nominal.dt)

    def zeta2(ctrl):
        s = np.log(closed_loop_poles(sp, ctrl.discrete_matrices()).astype(complex)) / ctrl.dt
        return min(-p.real / abs(p) for p in s if 35 < abs(p) < 50 and p.imag > 0)

    assert zeta2(tuned_nominal) > zeta2(tuned_nominal.adrc) * 1.2


def test_lqg_tuned_is_designed_on_the_equivalent_model_not_the_test_arm(paper_arm, paper_ws, tmp_path):
    """The grey-box LQG knows only the three-rod model (6 states), the reference the test arm (20)."""
    from flexarm.experiments import Workspace

    g = {"r": 1e-5, "q_rate": 1e-4, "sigma_w": 1.0, "dt": 0.001}
    grey = paper_ws.controller(LQGSpec(**g))
    ref = paper_ws.controller(LQRSpec(**g))
    assert grey.nx == 2 * paper_ws.fit.linear.n == 6
    assert ref.nx == 20
    # its model is the equivalent model's, exactly: the same discrete poles
    from flexarm.controllers.lqg_model import first_order_model
    from flexarm.linear import zoh

    A, Bu, *_ = first_order_model(paper_ws.fit.linear, None, None)
    Phi, _ = zoh(A, Bu, 0.001)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(grey.Phi)), np.sort_complex(np.linalg.eigvals(Phi)),
                               rtol=1e-10)
    with pytest.raises(ConfigError, match="lqg_tuned"):
        Workspace(paper_arm, _empty_gains_file(tmp_path)).controller("lqg_tuned")


def _empty_gains_file(folder):
    p = folder / "g.toml"
    p.write_text("")
    return p


def test_lqg_grid_and_refined_keys():
    from flexarm.tuning.grids import default_grid

    grid = default_grid("lqg", 0.001, scales=_scales())
    assert {type(c) for c in grid} == {LQGSpec}
    assert {c.dt for c in grid} == {0.001, 0.002}
    assert all(set(c.to_table()) == {"r", "q_rate", "sigma_w", "dt"} for c in grid)
    assert refined_keys(grid[0]) == ("r", "q_rate", "sigma_w")


def test_lqg_search_on_one_point_never_worse_than_its_grid(paper_arm):
    pts = (OperatingPoint(30.0, 0.0),)
    grid = [LQGSpec(r=r, q_rate=1e-3, sigma_w=1.0, dt=0.001) for r in (3e-5, 1e-4)]
    res = _tune(paper_arm, "lqg", pts, 12.0, grid=grid, maxiter=6)
    assert res.best.cost <= res.grid_best.cost < 12.0
    assert isinstance(res.best.spec, LQGSpec)


@pytest.mark.slow
def test_packaged_lqg_tuned_settles_as_its_result_table_says(paper_arm):
    """The packaged grey-box LQG, re-measured over the whole robustness set with the tuner's own
    objective (nine real simulations), gives the numbers its result table records."""
    spec, res = PACKAGED.spec("lqg_tuned"), PACKAGED.results["lqg_tuned"]
    ctx9 = build_context(paper_arm, duration=20.0, delay_margin=res["delay_margin_s"], design_fit=spec.design_fit)
    ev = evaluate(ctx9, spec, stop_early=False)
    assert ev.feasible
    assert [p.point.label for p in ev.points] == res["points"]
    np.testing.assert_allclose([p.settle_1deg_s for p in ev.points], res["settle_1deg_s"], atol=1.5e-3)
    assert ev.worst_settle_1deg_s == pytest.approx(res["worst_settle_1deg_s"], abs=1.5e-3)
    # issue 6's targets, met by this grey-box design: < 3 s at the nominal point, < 4 s at every point
    assert ev.points[ctx9.nominal_index].settle_1deg_s < 3.0 and ev.worst_settle_1deg_s < 4.0


@pytest.mark.slow
def test_tune_cli_lqg_writes_a_table_simulate_reads(tmp_path, capsys):
    """End to end on one point: flexarm tune --controller lqg writes [lqg_tuned], and
    flexarm simulate --controller lqg_tuned --gains FILE runs it and reproduces its time."""
    import json

    from flexarm.cli import main

    out = tmp_path / "t"
    assert main(["tune", "--controller", "lqg", "--elevations", "30", "--tip-masses", "0", "--maxiter", "0",
                 "--workers", "1", "--duration", "8", "--quiet", "--json", "--out", str(out)]) == 0
    payload = json.loads(capsys.readouterr().out)
    written = load_gains(out / "tuned_gains.toml")
    table = written.spec("lqg_tuned").to_table()
    assert table["design_fit"] == payload["params"]["design_fit"] == "static-w1"
    assert set(table) >= {"r", "q_rate", "sigma_w", "dt"}
    assert written.results["lqg_tuned"]["settle_1deg_s"][0] == pytest.approx(payload["worst_settle_1deg_s"])
    assert list(written.specs) == ["lqg_tuned"]  # only what it tuned (--keep-other-tables copies the others)
    assert main(["simulate", "--controller", "lqg_tuned", "--gains", str(out / "tuned_gains.toml"),
                 "--duration", "8", "--json"]) == 0
    sim = json.loads(capsys.readouterr().out)
    assert sim["metrics"]["settle_1deg_s"] == pytest.approx(payload["worst_settle_1deg_s"], abs=1.5e-3)


def test_model_adrc_grid_refines_its_extended_state_and_refuses_none(paper_ws):
    from flexarm.controllers.registry import table_spec

    grid = default_grid("adrc", 0.001, structure="model", scales=_scales())
    assert {type(c) for c in grid} == {ModelADRCSpec} and all(c.sigma_d > 0 for c in grid)
    assert refined_keys(grid[0]) == ("r", "q_rate", "sigma_w", "sigma_d")
    with pytest.raises(ConfigError, match="structure"):
        default_grid("adrc", 0.001, structure="chain", scales=_scales())
    table = {"structure": "model", "r": 1e-5, "q_rate": 1e-5, "sigma_w": 0.5, "dt": 0.001}
    with pytest.raises(ConfigError, match=r"\[adrc_tuned\]\.sigma_d = None: expected a value"):  # not an ADRC
        table_spec("adrc_tuned", table, lambda k: "[adrc_tuned]" + (f".{k}" if k else ""))
    with pytest.raises(ConfigError, match="sigma_d"):
        ModelADRCSpec(r=1e-5, sigma_d=0.0)
    c = paper_ws.controller(table_spec("adrc_tuned", {**table, "sigma_d": 0.01}))
    assert c.nx == 7 and c.K[-1] == 1.0


def test_tune_cli_rejects_a_structure_for_pid(capsys):
    from flexarm.cli import main

    assert main(["tune", "--controller", "pid", "--structure", "model", "--quiet"]) == 2
    assert "--structure" in capsys.readouterr().err


def test_lqi_grid_and_a_design_model_inside_the_set(paper_arm, paper_ws):
    """kind lqi: integral weight in the grid and the refinement; design_tip_mass designs every
    candidate (and the scenarios' controller) on the arm with that tip mass."""
    from flexarm.controllers.lqg import design_lqg, lqg_weights
    from flexarm.equivalent import fit_equivalent

    grid = default_grid("lqi", 0.001, scales=_scales())
    assert {type(c) for c in grid} == {LQGSpec} and all(c.q_int > 0 for c in grid)
    assert refined_keys(grid[0]) == ("r", "q_rate", "sigma_w", "q_int")
    ctx1 = build_context(paper_arm, (OperatingPoint(30.0, 0.0),), duration=8.0)
    assert ctx1.design_model(None, paper_arm.tip_mass) is ctx1.design_model()
    dm = ctx1.design_model(None, 0.2)
    assert dm.arm.tip_mass == 0.2
    np.testing.assert_allclose(dm.linear.K, fit_equivalent(paper_arm.with_tip_mass(0.2)).linear.K)
    assert not np.allclose(dm.linear.M, ctx1.design_model().linear.M)
    g = {"r": 1e-6, "q_rate": 1e-5, "sigma_w": 0.3, "q_int": 5.0, "dt": 0.001, "design_tip_mass": 0.2}
    c = paper_ws.controller(LQGSpec(**g))
    ref = design_lqg(dm.linear, 0.001, lqg_weights(g), int_weights=dm.flat.c)
    np.testing.assert_allclose(c.K, ref.K)
    assert c.Kz == pytest.approx(ref.Kz)
    assert not np.allclose(c.K, paper_ws.controller(LQGSpec(**{**g, "design_tip_mass": 0.0})).K)
    with pytest.raises(ConfigError, match="design_tip_mass"):
        _tune(paper_arm, "lqi", (OperatingPoint(30.0, 0.0),), 8.0, grid=grid[:1], maxiter=0, design_tip_mass=-1.0)


def test_nominal_weight_is_the_larger_of_the_worst_and_the_weighted_nominal_time(paper_arm, capsys):
    from flexarm.cli import main

    pts = (OperatingPoint(30.0, 0.0), OperatingPoint(45.0, 0.0))
    cand = PACKAGED.spec("adrc4_tuned")
    ev1 = evaluate(build_context(paper_arm, pts, duration=12.0, delay_margin=0.0), cand, stop_early=False)
    ev2 = evaluate(build_context(paper_arm, pts, duration=12.0, delay_margin=0.0, nominal_weight=2.0), cand,
                   stop_early=False)
    assert ev1.feasible
    nominal = ev1.points[0].settle_1deg_s
    assert ev1.cost == pytest.approx(ev1.worst_settle_1deg_s)
    assert ev2.cost == pytest.approx(max(ev1.worst_settle_1deg_s, 2.0 * nominal)) and ev2.cost > ev1.cost
    with pytest.raises(ConfigError, match="nominal_weight"):
        build_context(paper_arm, pts, duration=12.0, nominal_weight=0.5)
    assert main(["tune", "--nominal-weight", "0.5", "--quiet"]) == 2
    assert "--nominal-weight" in capsys.readouterr().err


@pytest.mark.slow
def test_packaged_lqi_tuned_meets_the_targets_and_holds_F_under_a_tip_load(paper_arm, paper_ws):
    """The grey-box LQG with integral action on F: its result table re-measured over the set (the
    tuner's objective), the settling targets, F held at rest under an unknown 0.5 kg at the tip; and
    the 10 ms delay margin its record claims, which the verdict does not grant."""
    from flexarm.analysis.load_offset import load_offset

    from flexarm.analysis.verdict import loop_poles

    spec, res = PACKAGED.spec("lqi_tuned"), PACKAGED.results["lqi_tuned"]
    ctx9 = build_context(paper_arm, duration=20.0, delay_margin=res["delay_margin_s"], design_fit=spec.design_fit,
                         nominal_weight=res["nominal_weight"])
    ev = evaluate(ctx9, spec, stop_early=False)
    # Its record says feasible with a 10 ms delay margin: the delayed run was below 1 deg only from
    # 19.99 s of 20 s, and its delayed loop is in fact unstable (a pole grows at ~0.02 1/s), which
    # the verdict's linear analysis sees. Every other constraint holds at every point.
    i = ctx9.nominal_index
    assert not ev.feasible and not ev.points[i].delay_ok
    assert all(p.feasible for j, p in enumerate(ev.points) if j != i) and ev.points[i].verdict == "settled"
    ctrl = paper_ws.controller("lqi_tuned")
    z = loop_poles(paper_ws.discrete("torque", ctrl.dt), ctrl, int(round(0.010 / ctrl.dt)))
    assert 0.0 < np.max(np.log(np.abs(z))) / ctrl.dt < 0.1
    ev5 = evaluate(build_context(paper_arm, duration=20.0, delay_margin=0.005, design_fit=spec.design_fit,
                                 nominal_weight=res["nominal_weight"]), spec, stop_early=False)
    assert ev5.feasible  # a 5 ms delay it survives
    np.testing.assert_allclose([p.settle_1deg_s for p in ev.points], res["settle_1deg_s"], atol=1.5e-3)
    assert ev.points[ctx9.nominal_index].settle_1deg_s < 3.0 and ev.worst_settle_1deg_s < 4.0
    load = paper_ws.tip_load(0.5)
    off = load_offset(load.test_arm.linear, paper_ws.controller("lqi_tuned"), load.generalised_force)
    c = paper_ws.design_model(spec.design_fit, spec.design_tip_mass).flat.c
    assert abs(c @ off) < 1e-9


def test_delay_max_settle_turns_the_delayed_run_into_a_performance_bound(paper_arm):
    """The delayed run's own time decides: a bound below it makes the candidate infeasible."""
    pts = (OperatingPoint(30.0, 0.0),)
    cand = PACKAGED.spec("adrc_tuned")
    ctx = build_context(paper_arm, pts, duration=20.0, delay_margin=0.010)
    loose = evaluate(ctx, cand)
    t_delayed = loose.points[0].delay_settle_1deg_s
    assert loose.feasible and 1.0 < t_delayed < 19.0
    tight = evaluate(build_context(paper_arm, pts, ctx.options, delay_max_settle=t_delayed - 0.1), cand)
    ok = evaluate(build_context(paper_arm, pts, ctx.options, delay_max_settle=t_delayed + 0.1), cand)
    assert not tight.feasible and not tight.points[0].delay_ok and ok.feasible
    with pytest.raises(ConfigError, match="delay_max_settle"):
        build_context(paper_arm, pts, duration=20.0, delay_max_settle=0.0)


@pytest.mark.slow
def test_the_grid_on_the_dask_executor_is_the_grid_in_process(other_arm):
    """tune --scheduler local: the same candidates, the same evaluations, the same winner as the
    in-process search (a 3-point grid, no refinement, on a non-paper arm)."""
    grid = [FlatADRCSpec(omega_o=w, omega_c=1.32) for w in (1.1, 2.0, 3.0)]
    points = robustness_set((other_arm.elevation_deg,), (other_arm.tip_mass,))
    here = _tune(other_arm, "adrc", points, 8.0, grid=grid, maxiter=0)
    on_dask = _tune(other_arm, "adrc", points, 8.0, grid=grid, maxiter=0, scheduler="local")
    assert on_dask.best.spec == here.best.spec and on_dask.grid_best.cost == here.grid_best.cost
    assert [p.settle_1deg_s for p in on_dask.best.points] == [p.settle_1deg_s for p in here.best.points]
    with pytest.raises(ConfigError, match="scheduler"):
        SearchOptions(scheduler="")
