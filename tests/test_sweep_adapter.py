"""The adapter: designed once on the nominal arm, run on a sample's arm; it reproduces the experiment."""

import math

import numpy as np
import pytest

import flexarm
from flexarm.arm import parse_arm
from flexarm.sweep import aimed, apply_values, design_cases, parse_spec, run_sample, varied_run
from flexarm.sweep.adapter import sample_metrics
from flexarm.sweep.executor import WorkerSetup, run_batch
from flexarm.sweep.job import build_worker, sample_rows
from models import OTHER_ARM



@pytest.fixture(scope="module")
def other_arm():
    """A 3.2 m aluminium (69 GPa) arm at 25 deg with 0.2 kg at the tip, 12 elements."""
    return parse_arm(OTHER_ARM, "<other arm>")


@pytest.mark.parametrize("which,case", [("paper", "adrc_paper"), ("paper", "adrc_tuned"), ("other", "lqr"),
                                        ("other", "free"), ("other", "adrc_paper")])
def test_on_the_nominal_arm_a_sample_is_the_experiment_itself(which, case, paper_arm, other_arm):
    arm = paper_arm if which == "paper" else other_arm
    designs = design_cases(arm, {case: (case, None if case != "adrc_tuned" else
                                        flexarm.sweep.adapter.case_table("c", case, None), None)})
    ours = sample_metrics(run_sample(designs, arm, 4.0)[case])
    theirs = flexarm.run_metrics(flexarm.run_case(arm, case, 4.0)).as_dict()
    for key, value in theirs.items():
        same = (math.isnan(value) and math.isnan(ours[key])) or value == ours[key]
        assert same, (key, value, ours[key])


def test_an_aimed_controller_is_the_one_designed_for_that_target(paper_arm):
    from flexarm.controllers import PAPER_ADRC, design_adrc
    from flexarm.plant import build_linearised_arm
    from flexarm.experiments import Workspace

    sample = apply_values(paper_arm, {"tip_mass": 0.3, "elevation_deg": 40.0})
    impact = Workspace(sample).impact
    plant = build_linearised_arm(sample, "torque", force_position=impact.position)
    ref = np.array(plant.static_angles)
    nominal_design = Workspace(paper_arm).controller("adrc_paper")
    assert not np.allclose(nominal_design.theta_ref, ref)          # the sample hangs elsewhere
    flat = Workspace(paper_arm).flat
    direct = design_adrc(flat, PAPER_ADRC.omega_o, PAPER_ADRC.omega_c, paper_arm.sensors.dt,
                         u_limit=paper_arm.actuator.torque_limit, theta_ref=ref)
    a = flexarm.simulate(plant, aimed(nominal_design, ref), 4.0, impact=impact)
    b = flexarm.simulate(plant, direct, 4.0, impact=impact)
    assert np.max(np.abs(a["dtheta_tip"] - b["dtheta_tip"])) < 1e-12
    assert np.max(np.abs(a["u"] - b["u"])) < 1e-9
    # the same through the python reference loop (step, not the split form)
    c = flexarm.simulate(plant, aimed(nominal_design, ref), 1.0, impact=impact, options=flexarm.SimOptions(method="reference"))
    d = flexarm.simulate(plant, direct, 1.0, impact=impact, options=flexarm.SimOptions(method="reference"))
    assert np.max(np.abs(c["dtheta_tip"] - d["dtheta_tip"])) < 1e-12


def test_the_controllers_are_designed_on_the_nominal_arm_not_on_the_sample(other_arm):
    designs = design_cases(other_arm, {"lqr": ("lqr", None, None)})
    heavy = apply_values(other_arm, {"tip_mass": 0.6})
    ours = sample_metrics(run_sample(designs, heavy, 4.0)["lqr"])
    redesigned = flexarm.run_metrics(flexarm.run_case(heavy, "lqr", 4.0)).as_dict()   # designed on the heavy arm
    assert ours["settle_1deg_s"] != redesigned["settle_1deg_s"]
    assert ours["stable"] and ours["impact_peak_force"] > 0


_BUILDS = []


def _counting_build(tag):
    _BUILDS.append(tag)
    return {"tag": tag}


def _work(context, item):
    return (context["tag"], item * 2)


def test_a_worker_builds_its_context_once_per_setup():
    _BUILDS.clear()
    a = WorkerSetup("key-a", _counting_build, ("a",))
    assert run_batch(a, _work, [1, 2]) == [("a", 2), ("a", 4)]
    assert run_batch(a, _work, [3]) == [("a", 6)]
    assert _BUILDS == ["a"]
    b = WorkerSetup("key-b", _counting_build, ("b",))
    assert run_batch(b, _work, [5]) == [("b", 10)]
    assert _BUILDS == ["a", "b"]


def test_a_row_re_runs_as_simulate_does_it(tmp_path, other_arm):
    (tmp_path / "arm.toml").write_text(OTHER_ARM)
    spec = parse_spec('arm = "arm.toml"\ncases = ["lqr"]\nsamples = 3\nduration = 3.0\n[vary]\n'
                      'tip_mass = { uniform = [0.0, 0.4] }\n"sensors.noise_deg" = { choice = [0.0, 0.05] }\n',
                      base=tmp_path)
    state = build_worker(spec)
    for i in range(3):
        row = sample_rows(state, i)[0]
        values = {k: row[k] for k in ("tip_mass", "sensors.noise_deg", "sensors.seed")}
        result, arm = varied_run(spec.arm, "lqr", [f"{k}={v!r}" for k, v in values.items()], 3.0)
        assert arm.tip_mass == row["tip_mass"] and arm.sensors.seed == row["sensors.seed"]
        again = sample_metrics(result)
        assert all(again[k] == row[k] or (math.isnan(again[k]) and math.isnan(row[k])) for k in again), i


def test_a_sample_that_cannot_be_built_is_a_failed_row_that_says_why(tmp_path):
    spec = parse_spec('cases = ["adrc_paper", "free"]\nsamples = 1\nduration = 1.0\n[vary]\n'
                      'youngs_modulus_pct = { grid = [-99.99] }\n', base=tmp_path)
    rows = sample_rows(build_worker(spec), 0)
    assert [r["case"] for r in rows] == ["adrc_paper", "free"]
    for r in rows:   # E at 0.01 % of the file's: the static sag turns a section by 90 deg
        assert r["passed"] is False and r["stable"] is False
        assert r["error"].startswith("DivergenceError: ") and math.isnan(r["settle_1deg_s"])
