"""Luffing moves on the test arm: the flat plan arrives still, the operator's trapezoid does not,
the limit check refuses what cannot be done, and the final state is the plant's own static state."""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexarm
from flexarm.errors import ConfigError
from flexarm.experiments import MoveOptions, Workspace, run_move
from flexarm.experiments.moves import shortest_move_time


@pytest.fixture(scope="module")
def paper():
    return Workspace(flexarm.load_arm(None))


@pytest.fixture(scope="module")
def paper_moves(paper):
    return {p: run_move(paper, 20.0, 45.0, 3.0, p) for p in ("flat", "trapezoid", "zvd", "ei")}


def test_flat_move_arrives_still_and_the_trapezoid_does_not(paper_moves):
    flat, trap = paper_moves["flat"].metrics, paper_moves["trapezoid"].metrics
    assert flat.limits_held and trap.limits_held
    assert flat.residual_peak_deg < 0.3 < trap.residual_peak_deg
    assert flat.residual_peak_deg < trap.residual_peak_deg / 5
    assert flat.within_half_deg_s is not None and flat.within_half_deg_s <= 3.3
    assert flat.tracking_error_deg < 0.5
    # the shapers end at the same time and leave less than the plain trapezoid with the same feedback
    for name in ("zvd", "ei"):
        m = paper_moves[name].metrics
        assert m.residual_peak_deg < trap.residual_peak_deg
        assert paper_moves[name].shaper.duration < 3.0


def test_the_move_reaches_the_target_elevation(paper_moves):
    for r in paper_moves.values():
        t = r.result.t
        root = r.result.signals["theta1"]
        assert abs(math.degrees(root[-1]) - 45.0) < 0.05  # the root at 45 deg: F reached, the sag as planned
        assert math.degrees(root[0]) == pytest.approx(20.0, abs=1e-9)
        assert r.plan.angles[-1, 0] == pytest.approx(math.radians(25.0))
        assert np.all(np.isfinite(r.result.signals["u"])) and t[-1] > r.time_s + 2


def test_final_tip_is_the_plants_static_state():
    """On a non-paper arm (0.3 kg at the tip, moving down): the tip ends where the linear test arm is at
    rest under the final command (K q = B u, independent of the plan and the controller)."""
    arm = flexarm.load_arm(None).with_tip_mass(0.3)
    r = run_move(arm, 40.0, 20.0, 3.0, MoveOptions("flat", "lqg_tuned"))
    res = r.result
    u_end = float(np.mean(res.signals["u"][-500:]))
    lin = Workspace(arm.with_elevation_deg(40.0)).test_arm("torque").linear
    q = np.linalg.solve(lin.K, lin.B * u_end)
    tip_static = res.static_angles[2] + (lin.C_out @ q)[2]
    assert r.metrics.final_tip_deg == pytest.approx(math.degrees(tip_static), abs=0.01)
    assert r.metrics.residual_peak_deg < 0.5
    assert r.metrics.limits_held


def test_unknown_tip_mass_flat_against_shapers(paper):
    """0.5 kg the planner does not know: the flat plan still leaves less than ZVD and EI (same feedback)."""
    res = {p: run_move(paper, 20.0, 45.0, 3.0, MoveOptions(p, "lqg_tuned", tip_mass=0.5)).metrics for p in ("flat", "zvd", "ei")}
    assert res["flat"].residual_peak_deg < min(res["zvd"].residual_peak_deg, res["ei"].residual_peak_deg)


def test_too_short_a_move_is_refused_with_the_shortest_time(paper):
    need = shortest_move_time(paper, 20.0, 45.0)
    assert 0.5 < need < 3.0
    with pytest.raises(ConfigError, match=r"at least 2\.\d+ s"):
        run_move(paper, 20.0, 45.0, 0.5 * need, "flat")
    ok = run_move(paper, 20.0, 45.0, need, "flat")
    assert ok.metrics.limits_held
    assert ok.metrics.peak_command < 40.0


def test_bad_arguments(paper):
    with pytest.raises(ConfigError, match="profile"):
        run_move(paper, 20.0, 45.0, 3.0, "bang-bang")
    with pytest.raises(ConfigError, match="to"):
        run_move(paper, 20.0, 20.0, 3.0)
    with pytest.raises(ConfigError, match="controller"):
        run_move(paper, 20.0, 45.0, 3.0, MoveOptions(controller="free"))
    assert run_move(paper, 20.0, 25.0, 2.0, "ramp").profile == "trapezoid"


def test_the_schedule_on_the_linear_plant_is_a_choice_not_the_default(paper):
    """The linear test arm does not change along the move: the start's linear plan fits it, the plan
    along the exact statics does not (the default there is unscheduled)."""
    lin = run_move(paper, 20.0, 45.0, 3.0, MoveOptions("flat", tail=3.0))
    sch = run_move(paper, 20.0, 45.0, 3.0, MoveOptions("flat", tail=3.0, schedule=True))
    assert not lin.scheduled and sch.scheduled
    assert lin.metrics.residual_peak_deg < sch.metrics.residual_peak_deg
    # the scheduled plan's static part is the mechanism's: the holding torque's change at the end
    from flexarm.equivalent.statics import static_state

    model = Workspace(paper.arm.with_elevation_deg(20.0)).fit.model
    change = static_state(model, math.radians(45.0)).holding_torque - static_state(model, math.radians(20.0)).holding_torque
    assert sch.plan.u_ff[-1] == pytest.approx(change, rel=1e-6)


@pytest.mark.slow
def test_on_exudyn_the_scheduled_flat_move_arrives_still():
    """The geometrically exact arm travels the move (not the paper's arm: 0.3 kg at the tip): the plan along
    the exact statics arrives within 0.5 deg by 0.3 s after the move's end, the start's linear plan does not."""
    arm = flexarm.load_arm(None).with_tip_mass(0.3)
    ws = Workspace(arm)
    sch = run_move(ws, 20.0, 45.0, 3.0, MoveOptions("flat", plant="exudyn", tail=3.0))
    lin = run_move(ws, 20.0, 45.0, 3.0, MoveOptions("flat", plant="exudyn", schedule=False, tail=3.0))
    assert sch.plant == "exudyn" and sch.scheduled and not lin.scheduled
    assert sch.metrics.limits_held
    assert sch.metrics.within_half_deg_s is not None and sch.metrics.within_half_deg_s <= 3.3
    assert sch.metrics.residual_peak_deg < 0.25 * lin.metrics.residual_peak_deg
    # it really moved: rod 1 at 45 deg at the end
    assert math.degrees(sch.result.signals["theta1"][-1]) == pytest.approx(45.0, abs=0.3)


def test_the_load_estimate_from_the_holding_command_brings_the_flat_plan_back():
    """Not the paper's arm (a 3.6 m beam): 0.5 kg unknown at the tip.  The holding command before the
    move gives the mass back (it is the one hung), and the flat plan made for it arrives still again,
    below the shapers' with the same estimate and feedback."""
    from flexarm.arm import default_arm_text, parse_arm

    arm = parse_arm(default_arm_text().replace("length = 4.2 ", "length = 3.6 "), "<3.6 m beam>")
    ws = Workspace(arm)
    blind = run_move(ws, 20.0, 45.0, 3.0, MoveOptions("flat", "lqg_tuned", tip_mass=0.5)).metrics
    moves = {p: run_move(ws, 20.0, 45.0, 3.0, MoveOptions(p, "lqg_tuned", tip_mass=0.5, load_estimate="holding"))
             for p in ("flat", "zvd", "ei")}
    assert moves["flat"].estimated_tip_mass == pytest.approx(0.5, rel=0.05)
    flat = moves["flat"].metrics
    assert flat.limits_held and flat.residual_peak_deg < 0.2 * blind.residual_peak_deg
    assert flat.residual_peak_deg < 0.5 * min(moves[p].metrics.residual_peak_deg for p in ("zvd", "ei"))
    assert flat.within_half_deg_s is not None and flat.within_half_deg_s <= 3.3
    nominal = run_move(ws, 20.0, 45.0, 3.0, MoveOptions("flat", "lqg_tuned", load_estimate="holding"))
    assert nominal.estimated_tip_mass == pytest.approx(0.0, abs=1e-9)
