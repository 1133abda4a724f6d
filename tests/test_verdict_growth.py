"""Rule 3 without a linear analysis: growth in the tail is divergence only beyond the band and past
the run's earlier peak (a beat of decaying modes, a short run ending in the impact's swing are not)."""

import json
import math

import numpy as np

from flexarm.analysis.metrics import run_metrics
from flexarm.analysis.verdict import run_verdict
from flexarm.cli import main
from flexarm.sim.result import SimulationResult


def _result(tip_deg, dt=0.01):
    tip = np.radians(np.asarray(tip_deg, dtype=float))
    n = len(tip)
    z = np.zeros(n)
    return SimulationResult(t=np.arange(n) * dt, signals={"dtheta_tip": tip, "dtheta1": z, "torque": z, "u": z},
                            units={}, dt=dt, controller="test", root="torque", holding_torque=0.0,
                            static_angles=np.zeros(3), u_limit=10.0, diverged=False, diverged_time=math.nan)


def _beat(t, amp, rate=0.15):
    """Two decaying modes 0.2976 Hz apart: their beat's envelope ``2 |cos(pi df t)|`` is zero at
    8.4 s and peaks again at 10.08 s, so the tail's RMS rises while every mode decays."""
    df = 2.5 / 8.4
    return amp * np.exp(-rate * t) * (np.cos(2 * np.pi * 3.0 * t) + np.cos(2 * np.pi * (3.0 + df) * t))


def test_a_beat_inside_the_band_is_settled():
    t = np.arange(1000) * 0.01                      # 10 s; the beat's 2 s period peaks again in the tail
    r = _result(_beat(t, 1.0))
    m = run_metrics(r)
    assert not m.stable                             # the RMS test alone calls it growing
    tail = np.abs(np.degrees(r["dtheta_tip"][-100:]))
    assert tail.max() < 1.0
    assert run_verdict(r, None, m).outcome == "settled"


def test_a_beat_beyond_the_band_below_its_earlier_peak_is_not_settled():
    t = np.arange(1000) * 0.01
    r = _result(_beat(t, 10.0))
    m = run_metrics(r)
    assert not m.stable
    tip = np.abs(np.degrees(r["dtheta_tip"]))
    assert 1.0 < tip[-100:].max() < tip[:-100].max()
    assert run_verdict(r, None, m).outcome == "not settled within the run"


def test_growth_past_the_earlier_peak_is_still_diverged():
    t = np.arange(1000) * 0.01
    r = _result(0.5 * np.exp(0.3 * t) * np.sin(6 * t) + 3.0 * np.exp(-3 * t) * np.cos(20 * t))
    v = run_verdict(r, None)
    assert v.outcome == "diverged" and "past its earlier peak" in v.reason


def test_cli_a_settled_boom_with_inertial_sensors_is_settled(capsys):
    """The 6 m boom of the guide (not the paper's arm), inertial sensors (no linear analysis): below
    1 deg from 2.3 s of a 10 s run, the same verdict as the 30 s run."""
    argv = ["simulate", "docs/my_boom.toml", "--controller", "adrc_tuned", "--gains", "docs/my_boom_gains.toml",
            "--sensors", "dynamic", "--json", "--duration"]
    assert main(argv + ["10"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["metrics"]["verdict"] == "settled"
    assert out["metrics"]["settle_1deg_s"] < 3.0
