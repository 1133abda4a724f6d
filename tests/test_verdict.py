"""Run verdicts: the rule on constructed runs, the linear analysis against simulated growth, the CLI."""

import dataclasses
import json
import math

import numpy as np
import pytest

from flexarm.analysis.metrics import run_metrics
from flexarm.analysis.verdict import HOLD_FRACTION, LIMIT_FRACTION, loop_poles, run_verdict
from flexarm.arm import load_arm
from flexarm.cli import main
from flexarm.controllers.specs import FlatADRCSpec
from flexarm.experiments import Workspace, case_verdict, run_case
from flexarm.sim import SimOptions
from flexarm.plant import sensors_from_arm
from flexarm.sim.result import SimulationResult

BOOM = "tests/data/pruning_boom.toml"


def _result(tip_deg, u=None, u_limit=10.0, dt=0.01, diverged=False):
    """A SimulationResult with the tip deviation ``tip_deg`` [deg] and the command ``u`` [N m]."""
    tip = np.radians(np.asarray(tip_deg, dtype=float))
    n = len(tip)
    u = np.zeros(n) if u is None else np.asarray(u, dtype=float)
    z = np.zeros(n)
    signals = {"dtheta_tip": tip, "dtheta1": z, "torque": u, "u": u}
    return SimulationResult(t=np.arange(n) * dt, signals=signals, units={}, dt=dt, controller="test", root="torque",
                            holding_torque=0.0, static_angles=np.zeros(3), u_limit=u_limit, diverged=diverged,
                            diverged_time=math.nan)


def test_rule_on_constructed_runs():
    t = np.arange(1000) * 0.01  # 10 s
    decay = 5.0 * np.exp(-t) * np.cos(6 * t)
    assert run_verdict(_result(decay), np.array([0.5])).outcome == "settled"
    # below 1 deg only for the last 2 % of the run: not long enough
    late = np.where(t < 9.8, 2.0, 0.1)
    v = run_verdict(_result(late), np.array([0.5]))
    assert v.outcome == "not settled within the run" and 0.02 < HOLD_FRACTION
    # bounded oscillation with the command at the limit in 40 % of the tail: a limit cycle
    u = np.where(np.sin(3 * t) > 0.3, 10.0, -3.0)
    frac = np.mean(np.abs(u[-100:]) >= 10.0)
    assert frac >= LIMIT_FRACTION
    assert run_verdict(_result(3 * np.sin(3 * t), u), np.array([0.5])).outcome == "limit cycle"
    # a stable-looking run of an unstable unlimited loop: diverged, and so it says
    grow = np.exp(0.001 * t)  # slow: looks like a constant offset
    v = run_verdict(_result(grow * 0.1), np.array([np.exp(0.01 * 0.01)]))
    assert v.outcome == "diverged" and v.growth_rate == pytest.approx(0.01)
    # without a linear analysis the run's own growth test decides
    growing = 2.0 * np.exp(0.3 * t) * np.sin(6 * t)
    assert run_verdict(_result(growing), None).outcome == "diverged"
    assert run_verdict(_result(growing), np.array([0.5])).outcome == "not settled within the run"


def test_a_saturating_limit_cycle_the_stable_flag_calls_stable(paper_ws):
    """A fast ADRC on the paper arm: bounded at the +-40 N m limit for the whole run. The old flag said
    stable; the verdict says limit cycle, and the run shows why: the tip never settles, the command sits
    at the limit, and the unlimited loop (poles) is unstable."""
    spec = FlatADRCSpec(omega_o=8.0, omega_c=6.0)
    r = run_case(paper_ws, spec, 30.0)
    m = run_metrics(r)
    v = case_verdict(paper_ws, paper_ws.controller(spec), r, metrics=m)
    assert m.stable and not r.diverged  # what the table used to print as "stable: yes"
    assert v.outcome == "limit cycle" and v.failed and v.growth_rate > 0
    tail = np.abs(r["u"][-len(r.t) // 10:])
    assert np.mean(tail >= 40.0 * (1 - 1e-9)) > 0.5 and math.isinf(m.settle_1deg_s)


def _growth_of_run(result, t0, t1, signal="dtheta1"):
    """Least-squares slope of log|signal| over peaks in [t0, t1] [1/s]."""
    t, x = result.t, np.abs(result[signal])
    sel = (t >= t0) & (t <= t1) & (x > 0)
    return float(np.polyfit(t[sel], np.log(x[sel]), 1)[0])


def test_loop_poles_predict_the_growth_of_an_unlimited_run(paper_arm):
    """The paper's PID on the torque-driven arm: the slowest pole's growth rate equals the growth of
    the simulated run with the limit lifted (a real unstable pole dominates)."""
    arm = dataclasses.replace(paper_arm, actuator=dataclasses.replace(paper_arm.actuator, torque_limit=1e9))
    ws = Workspace(arm)
    ctrl = ws.controller("pid_paper")
    tiny = dataclasses.replace(ws.impact, peak_force=ws.impact.peak_force * 1e-6)  # long before 45 deg
    r = run_case(ws, "pid_paper", 14.0, impact=tiny)
    assert not r.diverged
    poles = loop_poles(ws.discrete("torque", ctrl.dt), ctrl)
    rate = float(np.max(np.log(np.abs(poles)))) / ctrl.dt
    assert rate > 0.5
    assert _growth_of_run(r, 8.0, 14.0) == pytest.approx(rate, rel=0.01)


def test_loop_poles_with_a_sensor_delay_agree_with_the_delayed_run(paper_arm):
    """The packaged adrc_tuned with a 40 ms tilt-sensor delay: the delay line in the loop's matrix gives an
    unstable pole, whose growth the delayed run (no limit) shows; without the delay the loop is stable."""
    arm = dataclasses.replace(paper_arm, actuator=dataclasses.replace(paper_arm.actuator, torque_limit=1e9),
                              sensors=dataclasses.replace(paper_arm.sensors, delay=0.04))
    ws = Workspace(arm)
    ctrl = ws.controller("adrc_tuned")
    s = sensors_from_arm(arm)
    d = s.delay_samples(ctrl.dt)
    assert d == 20
    plant = ws.discrete("torque", ctrl.dt)
    rate0 = float(np.max(np.log(np.abs(loop_poles(plant, ctrl))))) / ctrl.dt
    rate = float(np.max(np.log(np.abs(loop_poles(plant, ctrl, d))))) / ctrl.dt
    assert rate0 < 0 < rate
    r = run_case(ws, "adrc_tuned", 20.0, options=SimOptions(sensors=s))
    end = r.diverged_time - 0.5 if r.diverged else 20.0
    assert _growth_of_run(r, end - 6.0, end, "dtheta_tip") == pytest.approx(rate, rel=0.15)
    assert case_verdict(ws, ctrl, r, sensors=s).outcome == "diverged"


def test_verdicts_on_an_arm_that_is_not_the_papers():
    """The 6 m pruning boom: the paper-tuned order-4 ADRC fails (its unlimited loop is unstable: it
    diverges or sits at the limit), the tuned PID never settles in 100 s (its loop is stable, only
    slow), and compare says so in its verdicts."""
    from flexarm.experiments import CompareOptions, compare

    ws = Workspace(load_arm(BOOM))
    res = compare(ws, ("adrc4_tuned", "pid_tuned", "lqr"), CompareOptions(100.0, bound=False, offsets=False))
    v = res.verdicts
    assert v["adrc4_tuned"].failed and v["adrc4_tuned"].growth_rate > 1.0
    assert v["pid_tuned"].outcome == "not settled within the run" and v["pid_tuned"].growth_rate < 0
    assert v["lqr"].outcome == "settled"
    assert res.metrics["pid_tuned"].stable  # the flag keeps its meaning; the verdict tells the rest


def test_simulate_exits_3_for_a_diverged_run_and_says_it(capsys):
    assert main(["simulate", "--controller", "pid_paper", "--duration", "4", "--json"]) == 3
    out = json.loads(capsys.readouterr().out)
    assert out["verdict"] == "diverged" and out["metrics"]["verdict"] == "diverged"
    assert out["metrics"]["stable"] is False


def test_simulate_exits_3_for_a_limit_cycle(capsys):
    argv = ["simulate", "--controller", "adrc", "--omega-o", "8", "--omega-c", "6", "--order", "2",
            "--duration", "20"]
    assert main(argv) == 3
    cap = capsys.readouterr()
    assert "verdict: limit cycle" in cap.out and "limit cycle" in cap.err


def test_simulate_exits_0_for_a_settled_run(capsys):
    assert main(["simulate", "--controller", "lqr", "--duration", "10", "--json"]) == 0
    m = json.loads(capsys.readouterr().out)["metrics"]
    assert m["verdict"] == "settled" and m["closed_loop_growth_rate"] < 0
