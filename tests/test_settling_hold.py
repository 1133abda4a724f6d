"""A record that re-enters the band only at its very end has not settled (every plant, same rule)."""

import math

import numpy as np
import pytest

from flexarm.analysis.metrics import HOLD_FRACTION, run_metrics
from flexarm.analysis.settling_margin import settling_margin
from flexarm.signals import settling_time


def _decay(duration, dt=1e-3, rate=0.35, w=2 * math.pi * 1.3, amp=6.0):
    t = np.arange(0.0, duration + dt / 2, dt)
    return t, amp * np.exp(-rate * t) * np.cos(w * t)


def test_hold_fraction_rule_against_the_closed_form():
    t, d = _decay(10.0)
    ts = settling_time(t, d, 1.0)                       # the plain rule: last crossing
    assert math.isfinite(ts) and ts < 9.0               # exp(-0.35 t) 6 = 1 at t = 5.1 s
    assert settling_time(t, d, 1.0, HOLD_FRACTION) == ts
    # cut the record just after that crossing: inside for less than 5 % of it
    cut = t <= ts + 0.2 * HOLD_FRACTION * ts
    assert settling_time(t[cut], d[cut], 1.0) == pytest.approx(ts)
    assert settling_time(t[cut], d[cut], 1.0, HOLD_FRACTION) == math.inf
    m = settling_margin(t[cut], d[cut], 1.0)
    assert m.settle_time == math.inf and math.isnan(m.after_ratio) and m.envelope_time == math.inf
    assert m.last_peak_ratio > 1.0                      # the excursion that decided, not the last sample
    with pytest.raises(Exception, match="hold_fraction"):
        settling_time(t, d, 1.0, 1.5)


def test_short_run_reports_not_settled_on_an_other_arm():
    import flexarm
    from flexarm.analysis.verdict import run_verdict
    from flexarm.experiments import run_case

    arm = flexarm.default_arm().with_tip_mass(0.2)      # adrc_paper needs > 8 s here
    res = run_case(arm, "adrc_paper", 3.0)
    tip = np.degrees(res["dtheta_tip"])
    raw = settling_time(res.t, tip, 1.0)
    assert 3.0 - HOLD_FRACTION * 3.0 < raw < 3.0         # a dip into the band just before the end
    m = run_metrics(res)
    assert m.settle_1deg_s == math.inf
    assert settling_margin(res.t, tip, 1.0).settle_time == math.inf
    v = run_verdict(res, metrics=m)
    assert v.outcome == "not settled within the run"
    assert f"only from {raw:.3f} s" in v.reason


def test_a_final_stay_shorter_than_an_earlier_one_is_not_settled():
    t = np.linspace(0.0, 10.0, 1001)
    d = np.zeros_like(t)
    d[(t >= 0.5) & (t < 2.0)] = 2.0                    # the quiet start before this does not count
    d[(t >= 4.0) & (t < 5.0)] = 2.0                    # a stay inside from 2.0 to 4.0 s (2 s)
    assert settling_time(t, d, 1.0, HOLD_FRACTION) == pytest.approx(5.0)      # 5 s inside at the end
    d[(t >= 8.5) & (t < 8.6)] = 2.0                    # 5.0 .. 8.5 inside (3.5 s), then 1.4 s at the end
    assert settling_time(t, d, 1.0) == pytest.approx(8.6)
    assert settling_time(t, d, 1.0, HOLD_FRACTION) == math.inf
    assert settling_margin(t, d, 1.0).settle_time == math.inf
