"""The tip mass a machine estimates at rest (experiments/load_estimate.py), and the sensor-aware LQG
scheduled on it (``LQRSpec.load_estimate``): the estimate against a closed form and the true mass, on
the paper arm and on another arm, and the scheduled design made on the estimate by every path."""

import math

import numpy as np
import pytest

from flexarm.arm import default_arm
from flexarm.controllers.registry import DesignContext, design
from flexarm.controllers.specs import LQRSpec
from flexarm.errors import ConfigError
from flexarm.experiments import Workspace
from flexarm.experiments.load_estimate import reading_at_rest, tip_mass_at_rest
from flexarm.plant.sensors import arm_with_sensors
from flexarm.tuning.objective import build_context
from flexarm.tuning.points import OperatingPoint

SPEC = LQRSpec(r=5e-6, q_rate=1.2e-5, sigma_w=5.0, sigma_y=0.037, modes=5, sigma_d=0.1, q_root=1.0, dt=0.001)


@pytest.fixture(scope="module")
def other():
    """Not the paper's arm: 20 deg, 1 kg at the tip (the machine's), and the same carrying 0.6 kg more."""
    arm = default_arm().with_elevation_deg(20.0).with_tip_mass(1.0)
    return Workspace(arm), Workspace(arm.with_tip_mass(1.6))


def test_an_arm_estimates_its_own_tip_mass_exactly(other):
    known, _ = other
    for kind in ("holding", "sag"):
        assert tip_mass_at_rest(known, known, kind) == 1.0
        assert known.context().tip_mass_at_rest(kind) == 1.0


def test_the_holding_torque_change_is_the_added_weight_times_its_lever(other):
    """Closed form: 0.6 kg more at the tip needs 0.6 g x (the tip's horizontal distance from O) more
    holding torque, the root rod and the beam taken straight at the elevation; the beam's sag turns
    the tip towards the horizontal and lengthens the lever a little (1 % at 20 deg; within 2 %)."""
    known, heavy = other
    arm = known.arm
    lever = arm.root.length * math.cos(arm.elevation) + arm.beam.length * math.cos(arm.elevation)
    change = reading_at_rest(heavy, "holding") - reading_at_rest(known, "holding")
    assert change == pytest.approx(0.6 * arm.gravity * lever, rel=0.02)


@pytest.mark.parametrize("kind", ["holding", "sag"])
def test_the_estimate_is_near_the_true_mass_not_exact(other, kind):
    """The readings are the test arm's, the slope the equivalent model's: a few per cent of the change off."""
    known, heavy = other
    estimate = tip_mass_at_rest(known, heavy, kind)
    assert estimate == pytest.approx(1.6, abs=0.1 * 0.6)
    assert estimate != 1.6


def test_the_estimate_is_made_at_the_plants_elevation(other):
    """The machine reads its elevation: at 35 deg the nominal 20 deg arm with 1 kg is compared at 35 deg."""
    known, _ = other
    plant = Workspace(known.arm.with_elevation_deg(35.0))
    assert tip_mass_at_rest(known, plant) == pytest.approx(1.0, abs=1e-9)
    heavy = Workspace(known.arm.with_elevation_deg(35.0).with_tip_mass(1.6))
    assert tip_mass_at_rest(known, heavy) == pytest.approx(1.6, abs=0.06)


def test_the_spec_refuses_a_tip_mass_and_an_estimate_and_a_context_without_one():
    with pytest.raises(ConfigError, match="load_estimate"):
        SPEC.replace(load_estimate="holding", design_tip_mass=0.2)
    with pytest.raises(ConfigError, match="load_estimate"):
        SPEC.replace(load_estimate="weighing")
    ws = Workspace(default_arm())
    ctx = ws.context()
    bare = DesignContext(ctx.arm, ctx.theta_ref, ctx.u_limit, ctx.design_model, ctx.test_model, ctx.sensor_model)
    with pytest.raises(ConfigError, match="tip_mass_at_rest"):
        design(SPEC.replace(load_estimate="holding"), bare)
    assert LQRSpec.from_table(SPEC.replace(load_estimate="sag").to_table()).load_estimate == "sag"


@pytest.mark.slow
def test_a_design_scheduled_on_the_load_is_the_design_on_the_estimate(other):
    """Designed on the file's arm, run on a heavier machine (run_case's ``design=``): the scheduled
    design is the one made on the estimated tip mass, not on the file's nor on the true one."""
    known, heavy = other
    ref = heavy.theta_ref("static")
    scheduled = known.controller(SPEC.replace(load_estimate="holding"), ref, plant=heavy)
    estimate = tip_mass_at_rest(known, heavy)
    on_estimate = known.controller(SPEC.replace(design_tip_mass=estimate), ref)
    on_file = known.controller(SPEC, ref)
    a, b, c = (x.discrete_matrices() for x in (scheduled, on_estimate, on_file))
    for name in ("Ac", "By", "Bu", "Cc", "Dy"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.Ac.shape == c.Ac.shape and not np.allclose(a.Cc, c.Cc)

@pytest.mark.slow
def test_the_tuners_context_designs_each_point_on_its_estimate():
    arm = arm_with_sensors(default_arm(), "dynamic")
    points = (OperatingPoint(30.0, 0.0), OperatingPoint(45.0, 0.0), OperatingPoint(45.0, 0.5))
    ctx = build_context(arm, points, duration=1.0, delay_margin=0.0)
    assert ctx.tip_mass_at_rest(0) == 0.0 and ctx.tip_mass_at_rest(1) == 0.0
    estimate = ctx.tip_mass_at_rest(2)
    assert estimate == tip_mass_at_rest(Workspace(arm.with_elevation_deg(45.0)), ctx.workspaces[2])
    assert 0.45 < estimate < 0.5


def test_the_load_error_option_is_checked():
    from flexarm.tuning.objective import ObjectiveOptions

    for bad in (-0.1, 1.0, math.nan, True):
        with pytest.raises(ConfigError, match="load_error"):
            ObjectiveOptions(load_error=bad)


def test_tune_refuses_a_load_estimate_off_the_lqr_search_and_an_error_without_one(capsys):
    from flexarm.cli import main

    assert main(["tune", "--controller", "adrc", "--load-estimate", "holding", "--quiet"]) == 2
    assert "--load-estimate" in capsys.readouterr().err
    assert main(["tune", "--controller", "lqr", "--load-error", "0.2", "--quiet"]) == 2
    assert "--load-error" in capsys.readouterr().err


@pytest.mark.slow
def test_a_point_judged_with_the_load_error_is_the_worst_of_the_three_designs():
    """With ``load_error`` a point's time is the worst of the runs designed on the estimated load and
    on it -/+ 20 % (each made here by hand with design_tip_mass); the nominal point (its own load,
    exact) is run once."""
    from flexarm.controllers.gains_file import load_gains
    from flexarm.tuning.objective import _simulate, evaluate
    from flexarm.analysis.metrics import run_metrics

    arm = arm_with_sensors(default_arm(), "dynamic")
    points = (OperatingPoint(30.0, 0.0), OperatingPoint(45.0, 0.5))
    spec = load_gains(None).spec("lqr_tuned")
    ctx = build_context(arm, points, duration=20.0, delay_margin=0.0, load_error=0.2)
    assert ctx.load_errors(spec, 0) == (0.0,) and ctx.load_errors(spec, 1) == (0.0, -0.2, 0.2)
    ev = evaluate(ctx, spec, stop_early=False)
    est = ctx.tip_mass_at_rest(1)
    by_hand = [run_metrics(_simulate(ctx.workspaces[1], ctx.design(spec.replace(load_estimate=None, design_tip_mass=m), 1),
                                     20.0)).settle_1deg_s for m in (est, 0.8 * est, 1.2 * est)]
    assert ev.points[1].settle_1deg_s == max(by_hand)
    assert len(set(by_hand)) == 3


@pytest.mark.slow
def test_a_move_with_an_unknown_load_runs_the_scheduled_design_made_for_it():
    """``move_setup``: the plant carries 0.5 kg the file does not; ``lqr_tuned`` (scheduled on the load)
    is designed for what the plant's holding command shows, ``lqg_tuned`` stays the nominal one."""
    from flexarm.experiments.move_plans import move_setup

    setup = move_setup(default_arm(), 30.0, 35.0, "lqr_tuned", 0.5, None)
    spec = setup.loop.spec("lqr_tuned")
    estimate = tip_mass_at_rest(setup.loop, setup.plant)
    assert 0.45 < estimate < 0.5
    by_hand = setup.loop.controller(spec.replace(load_estimate=None, design_tip_mass=estimate),
                                    setup.plant.theta_ref("static"))
    np.testing.assert_array_equal(setup.controller.discrete_matrices().Cc, by_hand.discrete_matrices().Cc)
    grey = move_setup(default_arm(), 30.0, 35.0, "lqg_tuned", 0.5, None)
    nominal = grey.loop.controller("lqg_tuned", grey.plant.theta_ref("static"))
    np.testing.assert_array_equal(grey.controller.discrete_matrices().Cc, nominal.discrete_matrices().Cc)
