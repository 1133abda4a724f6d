"""A move's setup is built once: :func:`run_moves` (what ``flexarm move`` runs) gives what
:func:`run_move` and :func:`shortest_move_time` give separately, with one setup and, at ``"min"`` on a
cylinder, the flat plan its search found reused; a refusal does not build the setup again."""

import numpy as np
import pytest

from flexarm.arm import example_arm
from flexarm.errors import ConfigError
from flexarm.experiments import MoveOptions, run_move
from flexarm.experiments import moves as moves_module
from flexarm.experiments.moves import run_moves, shortest_move_time


@pytest.fixture
def counted(monkeypatch):
    """Counts of the setups built and of the cylinder's flat-plan searches run by flexarm.experiments.moves."""
    calls = {"move_setup": 0, "cylinder_flat_plan": 0, "shortest_cylinder_plan": 0}
    for name in calls:
        real = getattr(moves_module, name)

        def counting(*args, _real=real, _name=name, **kwargs):
            calls[_name] += 1
            return _real(*args, **kwargs)

        monkeypatch.setattr(moves_module, name, counting)
    return calls


def test_min_time_on_a_cylinder_builds_one_setup_and_reuses_the_found_plan(counted):
    cylinder = example_arm("cylinder")   # not the paper's arm: luffed by an electric cylinder
    options = MoveOptions(tail=2.0)
    both = run_moves(cylinder, 20.0, 45.0, "min", options, ("flat", "trapezoid"))
    assert counted == {"move_setup": 1, "cylinder_flat_plan": 0, "shortest_cylinder_plan": 1}
    flat, trapezoid = both.moves
    assert (flat.profile, trapezoid.profile) == ("flat", "trapezoid")
    assert flat.time_s == trapezoid.time_s == both.shortest_s
    # against the separate calls, each building its own setup and searching again
    assert both.shortest_s == shortest_move_time(cylinder, 20.0, 45.0, options)
    alone = run_move(cylinder, 20.0, 45.0, both.shortest_s, options)
    assert alone.ramp_s == flat.ramp_s and np.array_equal(alone.plan.angles, flat.plan.angles)
    assert np.array_equal(alone.drive.duty, flat.drive.duty)
    assert alone.metrics.as_dict() == flat.metrics.as_dict()


def test_a_too_short_cylinder_move_is_refused_without_a_second_setup(counted):
    with pytest.raises(ConfigError, match=r"^time = 1\.0: expected at least 6\.\d+ s for 20 -> 45 deg"):
        run_move(example_arm("cylinder"), 20.0, 45.0, 1.0, MoveOptions(tail=2.0))
    assert counted["move_setup"] == 1 and counted["shortest_cylinder_plan"] == 1


def test_the_library_refuses_a_cylinder_move_on_exudyn_before_any_search(counted):
    with pytest.raises(ConfigError) as info:
        run_moves(example_arm("cylinder"), 20.0, 45.0, "min", MoveOptions(plant="exudyn"))
    assert info.value.field == "plant" and "cylinder" in info.value.expected
    assert counted["shortest_cylinder_plan"] == 0


def test_a_torque_arm_gives_the_separate_calls_numbers():
    """Another arm than the paper's (0.4 kg more at the tip), every profile from one setup."""
    arm = example_arm("paper").with_tip_mass(example_arm("paper").tip_mass + 0.4)
    options = MoveOptions(tail=2.0)
    both = run_moves(arm, 30.0, 10.0, 3.0, options, ("flat", "zv"))
    assert both.shortest_s == shortest_move_time(arm, 30.0, 10.0, options)
    for m in both.moves:
        alone = run_move(arm, 30.0, 10.0, 3.0, MoveOptions(m.profile, tail=2.0))
        assert alone.metrics.as_dict() == m.metrics.as_dict() and np.array_equal(alone.plan.u_ff, m.plan.u_ff)
