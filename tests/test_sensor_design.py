"""The packaged sensor-aware design (case ``lqr_tuned``) with the dynamic-inclinometer preset.

Its gains table was written by ``flexarm tune --controller lqr --sensors dynamic --load-estimate
holding`` (its provenance records the command); these tests re-measure it at the nine operating
points, as the tuner judges it (the nominal arm's design, its observer modelling the preset's
sensors, made at each point for the tip mass the point's holding command shows at rest), and check
the numbers the table records (each point's the worst of the runs designed on the estimated load
and on it -/+ 20 %, ``--load-error 0.2``), that it is stable everywhere, and the robustness target.
"""

import math

import pytest

from flexarm.arm import default_arm
from flexarm.controllers.gains_file import load_gains
from flexarm.controllers.specs import LQRSpec
from flexarm.plant.sensors import arm_with_sensors
from flexarm.tuning.objective import build_context, evaluate
from flexarm.tuning.points import default_set
from flexarm.tuning.grids import GridScales, default_grid

#: The issue's targets with the dynamic preset [s]: nominal point, and the worst of the nine.
NOMINAL_TARGET, WORST_TARGET = 3.5, 5.0


@pytest.fixture(scope="module")
def table():
    gains = load_gains(None)
    spec = gains.spec("lqr_tuned")
    assert isinstance(spec, LQRSpec)
    return spec, gains.results["lqr_tuned"]


def test_the_table_records_where_it_comes_from(table):
    spec, result = table
    assert "--controller lqr" in result["produced_by"] and "--sensors dynamic" in result["produced_by"]
    assert "--load-estimate holding" in result["produced_by"] and spec.load_estimate == "holding"
    assert "--load-error 0.2" in result["produced_by"] and result["load_error"] == 0.2
    assert result["points"] == [p.label for p in default_set(default_arm())]


@pytest.mark.slow
def test_the_packaged_sensor_aware_design_at_the_nine_points(table):
    spec, result = table
    ctx = build_context(arm_with_sensors(default_arm(), "dynamic"), duration=20.0,
                        delay_margin=result["delay_margin_s"], load_error=result["load_error"])
    ev = evaluate(ctx, spec, stop_early=False)
    times = [p.settle_1deg_s for p in ev.points]
    assert times == pytest.approx(result["settle_1deg_s"], abs=1e-9)    # what the table says, re-measured
    assert ev.feasible and all(p.verdict == "settled" for p in ev.points)   # stable at all nine
    assert all(math.isfinite(p.peak_command) and p.peak_command <= 40.0 + 1e-9 for p in ev.points)
    assert max(times) == pytest.approx(result["worst_settle_1deg_s"], abs=1e-9)


def test_the_packaged_sensor_aware_design_meets_the_robustness_target(table):
    _, result = table
    times = dict(zip(result["points"], result["settle_1deg_s"]))   # re-measured by the test above
    assert times["30deg/0kg"] <= NOMINAL_TARGET
    assert max(times.values()) <= WORST_TARGET


def test_the_search_of_the_sensor_aware_lqg_models_the_sensors():
    """The tuner's lqr grid is designed with the arm's sensors in the observer: its controllers carry
    the sensors' states and the latency's delay line, which a design for ideal sensors does not."""
    arm = arm_with_sensors(default_arm().with_tip_mass(0.5), "dynamic")
    ctx = build_context(arm, duration=1.0, delay_margin=0.0)
    from flexarm.experiments import Workspace

    grid = default_grid("lqr", arm.sensors.dt, scales=GridScales.from_design(Workspace(arm).design_model()))
    assert grid and all(isinstance(c, LQRSpec) for c in grid)
    aware = ctx.design(grid[0], ctx.nominal_index)
    ideal_ctx = build_context(default_arm().with_tip_mass(0.5), duration=1.0, delay_margin=0.0)
    blind = ideal_ctx.design(grid[0], ideal_ctx.nominal_index)
    # 12 sensor states (low-pass, fusion) + 3 x (15 ms latency + half the 10 ms hold) of delay line
    assert aware.nx - blind.nx == 12 + 3 * (15 + 4)

