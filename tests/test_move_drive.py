"""Moves on an arm luffed by an electric cylinder: the cylinder's duty is the command, the plan keeps the
cylinder at a constant speed, and every drive limit is read from the logs."""

from __future__ import annotations

import math
from importlib import resources

import numpy as np
import pytest

import flexarm
from flexarm.arm import parse_arm
from flexarm.errors import ConfigError
from flexarm.experiments import MoveOptions, run_move
from flexarm.experiments.move_drive import cylinder_flat_plan
from flexarm.experiments.move_plans import move_setup
from flexarm.experiments.moves import shortest_move_time, speed_bound_time
from flexarm.planning import StrokeGeometry, cruise_transition, root_path

CYLINDER = resources.files("flexarm").joinpath("data/examples/cylinder.toml")


@pytest.fixture(scope="module")
def cylinder():
    return flexarm.load_arm(CYLINDER)


def other_cylinder():
    """Not the packaged geometry: another chassis pin, a shorter beam."""
    text = CYLINDER.read_text().replace("anchor = [0.45, -0.30]", "anchor = [0.40, -0.36]")
    text = text.replace("length = 4.2 ", "length = 3.8 ")
    assert "0.40, -0.36" in text and "length = 3.8" in text
    return parse_arm(text, "<other cylinder>")


def test_cruise_transition_is_rest_to_rest_with_its_peak_speed():
    T, ramp = 5.0, 1.2
    t = np.linspace(0.0, T, 50001)
    d = cruise_transition(t, T, ramp, 7).derivatives
    assert d[0][0] == 0.0 and d[0][-1] == pytest.approx(1.0, abs=1e-12)
    assert np.max(d[1]) == pytest.approx(1.0 / (T - ramp), rel=1e-9)
    assert np.allclose(d[1:, [0, -1]], 0.0, atol=1e-12)
    # each derivative is the slope of the one before (independent: finite differences)
    for j in range(4):
        assert np.max(np.abs(np.gradient(d[j], t) - d[j + 1])) < 1e-5 * np.max(np.abs(d[j + 1]))
    assert np.trapezoid(d[1], t) == pytest.approx(1.0, abs=1e-8)
    with pytest.raises(ConfigError, match="ramp"):
        cruise_transition(t, T, 3.0, 7)


@pytest.mark.parametrize("arm", [pytest.param("packaged", id="packaged"), pytest.param("other", id="other")])
def test_root_path_keeps_the_cylinder_on_its_planned_length(arm, cylinder):
    arm = cylinder if arm == "packaged" else other_cylinder()
    g = StrokeGeometry.of(arm.drive, arm.root.length)
    for deg in (15.0, 30.0, 55.0):   # the geometry is the drive spec's own
        th = math.radians(deg)
        assert float(g.length(th)) == pytest.approx(arm.drive.length(th, arm.root.length), rel=1e-12)
        assert float(g.moment_arm(th)) == pytest.approx(arm.drive.moment_arm(th, arm.root.length), rel=1e-12)
    th0, th1 = math.radians(45.0), math.radians(20.0)   # lowering
    T = 6.0
    t = np.linspace(0.0, T, 60001)
    tr = cruise_transition(t, T, 1.5, 7)
    D = root_path(g, th0, th1, tr)
    th = th0 + D[0]
    L0, L1 = float(g.length(th0)), float(g.length(th1))
    assert np.max(np.abs(g.length(th) - (L0 + (L1 - L0) * tr.derivatives[0]))) < 1e-12
    assert th[-1] == pytest.approx(th1, abs=1e-12)
    # the cylinder's speed is the planned one: r(theta) theta' = L'
    assert np.max(np.abs(g.moment_arm(th) * D[1] - (L1 - L0) * tr.derivatives[1])) < 1e-10
    for j in range(6):   # the series' derivatives against finite differences of the one before
        assert np.max(np.abs(np.gradient(D[j], t) - D[j + 1])) < 1e-5 * np.max(np.abs(D[j + 1]))
    assert np.allclose(D[1:, [0, -1]], 0.0, atol=1e-12)


def test_the_duty_feedforward_alone_moves_the_drive_test_arm(cylinder):
    """Open loop (no controller): the planned duty through the drive's compiled step (friction, duty
    limit, stroke) and its linear test arm follows the plan, which its own model of the cylinder made."""
    from flexarm.sim import SimOptions, Tracking, simulate

    s = move_setup(cylinder, 20.0, 45.0, "adrc_tuned", 0.0, None)
    T = 8.0
    t = np.arange(8001) * 1e-3
    plan, ff, ramp = cylinder_flat_plan(s, 45.0, T, t, None, "cruise")
    assert 0.0 < ramp <= 0.5 * T
    res = simulate(s.plant.test_arm("torque"), None, T + 2.0, tracking=Tracking(plan.angles, ff.duty), options=SimOptions(dt=1e-3))
    m = len(t)
    assert np.max(np.abs(res.signals["dtheta1"][:m] - plan.angles[:, 0])) < math.radians(0.05)
    assert math.degrees(res.signals["dtheta1"][-1]) == pytest.approx(25.0, abs=0.05)
    assert np.max(np.abs(res.signals["nut_speed"][:m] - ff.speed)) < 0.01 * np.max(ff.speed)
    # at rest the self-locking screw holds with no duty; moving up it takes the load and its friction
    assert ff.duty[0] == 0.0 and ff.duty[-1] == 0.0
    cruise = (t > ramp + 0.1) & (t < T - ramp - 0.1)
    d = cylinder.drive
    expect = ff.speed[cruise] / d.speed + ff.force[cruise] / d.stall_force   # v / v0 + F (1 + kappa) / F_i0
    assert np.max(np.abs(ff.duty[cruise] - expect)) < 0.01


def test_cylinder_move_drives_the_duty_and_holds_every_limit(cylinder):
    bound = speed_bound_time(cylinder, 20.0, 45.0)
    need = shortest_move_time(cylinder, 20.0, 45.0)
    poly = shortest_move_time(cylinder, 20.0, 45.0, MoveOptions(transition="polynomial"))
    # the cruise comes within 60 % of the bound of the speed alone; the polynomial is 3 times slower
    assert bound < need < 1.6 * bound < 2.5 * bound < poly
    r = run_move(cylinder, 20.0, 45.0, need, MoveOptions(tail=4.0))
    m = r.metrics
    assert r.drive is not None and r.as_dict()["actuator"] == "duty" and r.ramp_s is not None
    assert m.limits_held and not m.limits_exceeded
    # the limits, read again from the logs here
    sig = r.result.signals
    assert np.max(np.abs(sig["duty"])) < 1.0 and m.peak_command < 1.0
    assert m.peak_speed_mm_s == pytest.approx(1e3 * np.max(np.abs(sig["nut_speed"])))
    assert m.peak_speed_mm_s <= 1e3 * cylinder.drive.no_load_speed
    lo, hi = cylinder.drive.stroke
    assert lo * 1e3 < m.stroke_mm[0] < m.stroke_mm[1] < hi * 1e3
    assert m.peak_force_n < cylinder.drive.stall_force
    assert m.within_half_deg_s is not None and m.within_half_deg_s <= need + 0.3
    assert abs(math.degrees(sig["theta1"][-1]) - 45.0) < 0.05
    with pytest.raises(ConfigError, match=r"at least 6\.\d+ s .*no-load speed"):
        run_move(cylinder, 20.0, 45.0, 0.9 * need)


def test_cylinder_move_down_with_an_unknown_tip_mass_on_another_arm():
    """Another geometry and beam, lowering, 0.2 kg unknown: the profiles on the cylinder's duty, the
    flat one still arriving the stillest."""
    arm = other_cylinder()
    flat = run_move(arm, 40.0, 20.0, 8.0, MoveOptions("flat", tip_mass=0.2, tail=4.0))
    trap = run_move(arm, 40.0, 20.0, 8.0, MoveOptions("trapezoid", tip_mass=0.2, tail=4.0))
    assert flat.metrics.limits_held and trap.drive is not None
    assert flat.metrics.residual_peak_deg < trap.metrics.residual_peak_deg
    # the unknown load sags the arm; the feedback's duty to correct the last 0.7 deg is inside the
    # self-locking screw's stick band (-0.017 .. 0.044): the root stays below 20 deg, as every profile's
    for r in (flat, trap):
        assert 18.5 < math.degrees(r.result.signals["theta1"][-1]) < 20.0
    with pytest.raises(ConfigError, match="plant"):
        run_move(arm, 40.0, 20.0, 8.0, MoveOptions(plant="exudyn"))


def test_no_load_estimate_on_a_self_locking_cylinder(cylinder):
    with pytest.raises(ConfigError, match="load_estimate"):
        run_move(cylinder, 20.0, 45.0, 8.0, MoveOptions(tip_mass=0.5, load_estimate="holding"))


def test_the_sag_estimate_of_an_unknown_tip_mass_on_the_cylinder(cylinder):
    """0.5 kg unknown: the readings at rest give the mass back (the screw holds with no duty, so the
    holding command cannot); the flat plan made for it arrives still, far below ZVD's and EI's."""
    opts = {p: MoveOptions(p, tip_mass=0.5, load_estimate="sag", check_limits=False, tail=4.0)
            for p in ("flat", "zvd", "ei")}
    moves = {p: run_move(cylinder, 20.0, 45.0, 10.0, o) for p, o in opts.items()}
    assert moves["flat"].estimated_tip_mass == pytest.approx(0.5, rel=0.05)
    assert all(m.metrics.limits_held for m in moves.values())
    flat = moves["flat"].metrics.residual_peak_deg
    assert flat < 0.5 * min(moves[p].metrics.residual_peak_deg for p in ("zvd", "ei"))
