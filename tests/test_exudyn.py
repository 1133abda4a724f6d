"""Cross-checks of the two plants: the linear Hermite test arm against the Exudyn ANCF arm.

Exudyn is an independent multibody engine (its own beam element, static solver, eigenvalue solver
and time integrator); the only thing the plants share is the arm file.  Checked, on the paper arm
and on arms that are not the paper's (steel, a tip mass, a low and a high elevation): the static
holding torque and tip deflection, the locked arm's first two frequencies (within 0.5 %), the
free-decay trace and envelope, and per packaged design the below-1-deg time and peak tip angle
with the same (Kelvin-Voigt) damping on both (within 10 % or 0.3 s).
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from flexarm.analysis.metrics import run_metrics
from flexarm.errors import ConfigError
from flexarm.plant import build_linearised_arm
from flexarm.plant.damping import calibrate_damping
from flexarm.plant.damping_models import DampingModel, with_damping
from flexarm.sim import SimOptions, simulate
from flexarm.experiments import Workspace

exudyn = pytest.importorskip("exudyn")

from flexarm.plant.exudyn import ArmSystem, ExudynOptions, require_exudyn  # noqa: E402
from flexarm.experiments.exudyn import run_case_exudyn  # noqa: E402
from flexarm.sim.exudyn_loop import simulate_exudyn  # noqa: E402

#: A Kelvin-Voigt coefficient near the paper arm's calibrated one, for the arms that are not calibrated.
BETA = 1.3e-3


def _steel(arm):
    return replace(arm, beam=replace(arm.beam, youngs_modulus=210e9, density=7850.0))


ARMS = {
    "paper": lambda a: a,
    "steel": _steel,
    "tip_mass": lambda a: a.with_tip_mass(0.5),
    "low": lambda a: a.with_elevation_deg(10.0),
    "high": lambda a: a.with_elevation_deg(60.0),
}


@pytest.fixture(scope="module", params=sorted(ARMS))
def arm_pair(request, paper_arm):
    arm = ARMS[request.param](paper_arm)
    system = ArmSystem(arm, "locked", DampingModel("kelvin_voigt", BETA), None, ExudynOptions())
    return request.param, arm, system, system.solve_static(), build_linearised_arm(arm, "locked")


def test_statics_agree(arm_pair):
    name, arm, _, st, lin = arm_pair
    assert st.holding_torque == pytest.approx(lin.holding_torque, rel=5e-3)
    assert st.static_tip_deflection == pytest.approx(lin.static_tip_deflection, rel=5e-3)
    sag = lin.static_angles - arm.elevation
    np.testing.assert_allclose(st.static_angles[1:] - arm.elevation, sag[1:], rtol=5e-3)


def test_locked_frequencies_agree(arm_pair):
    _, _, system, _, lin = arm_pair
    w_exu = system.frequencies()
    w_lin = lin.frequencies()
    np.testing.assert_allclose(w_exu[:2], w_lin[:2], rtol=5e-3)


def test_free_decay_trace_on_a_steel_arm(paper_arm):
    """Motor locked, the experiment's impact: the two plants' tip traces over the first 4 s."""
    arm = _steel(paper_arm)
    kv = DampingModel("kelvin_voigt", BETA)
    impact = Workspace(arm).impact
    re = simulate_exudyn(arm, None, 4.0, impact=impact, options=ExudynOptions(damping=kv))
    rl = simulate(with_damping(build_linearised_arm(arm, "locked"), kv), None, 4.0, impact=impact)
    assert re.info["plant"] == "exudyn" and re.root == "locked" and not re.diverged
    peak = np.max(np.abs(rl["dtheta_tip"]))
    assert np.max(np.abs(re["dtheta_tip"])) == pytest.approx(peak, rel=0.02)
    assert np.sqrt(np.mean((re["dtheta_tip"] - rl["dtheta_tip"]) ** 2)) < 0.02 * peak
    assert np.max(np.abs(re["dtheta1"])) == pytest.approx(np.max(np.abs(rl["dtheta1"])), rel=0.05)


def _envelope(t, x, period):
    """Peak of ``|x|`` in each window of one period [s]."""
    n = int(round(period / (t[1] - t[0])))
    m = len(x) // n
    return np.abs(x[: m * n]).reshape(m, n).max(axis=1)


@pytest.mark.slow
def test_free_decay_envelope_and_settling_on_the_paper_arm(paper_arm):
    """The calibrated damping on both plants: the envelope over 95 s and the below-1-deg time."""
    kv = calibrate_damping(paper_arm, "kelvin_voigt")
    impact = Workspace(paper_arm).impact
    re = simulate_exudyn(paper_arm, None, 95.0, impact=impact, options=ExudynOptions(damping=kv))
    rl = simulate(with_damping(build_linearised_arm(paper_arm, "locked"), kv), None, 95.0, impact=impact)
    period = 2 * math.pi / build_linearised_arm(paper_arm, "locked").frequencies()[0]
    env_e, env_l = (_envelope(r.t, r["dtheta_tip"], period) for r in (re, rl))
    np.testing.assert_allclose(env_e[1:], env_l[1:], rtol=0.02)
    me, ml = run_metrics(re), run_metrics(rl)
    assert ml.settle_1deg_s == pytest.approx(90.0, abs=1.5)        # the calibration target
    assert me.settle_1deg_s == pytest.approx(ml.settle_1deg_s, abs=1.5)
    assert me.peak_tip_deg == pytest.approx(ml.peak_tip_deg, rel=0.01)


def _linear_case(arm, case, duration, impact, damping):
    ws = Workspace(arm)
    root = ws.spec(case).ROOT
    plant = with_damping(build_linearised_arm(arm, root, force_position=impact.position), damping)
    return simulate(plant, ws.controller(case), duration, impact=impact, options=SimOptions(name=case))


#: the fast designs, with a run long enough to settle on either plant [s]
FAST_DESIGNS = {"adrc_tuned": 6.0, "lqg_tuned": 6.0, "lqi_tuned": 7.0, "lqr": 5.0, "adrc4_tuned": 8.0}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(FAST_DESIGNS))
def test_packaged_fast_design_agrees_on_both_plants(paper_arm, case):
    if case not in Workspace(paper_arm).cases():
        pytest.skip(f"{case} is not in the packaged gains file")
    kv = calibrate_damping(paper_arm, "kelvin_voigt")
    impact = Workspace(paper_arm).impact
    duration = FAST_DESIGNS[case]
    ml = run_metrics(_linear_case(paper_arm, case, duration, impact, kv))
    re = run_case_exudyn(paper_arm, case, duration, impact=impact, options=ExudynOptions(damping=kv))
    me = run_metrics(re)
    assert re.method == "exudyn" and me.stable and ml.stable
    assert abs(me.settle_1deg_s - ml.settle_1deg_s) <= max(0.1 * ml.settle_1deg_s, 0.3)
    assert me.peak_tip_deg == pytest.approx(ml.peak_tip_deg, rel=0.1)


@pytest.mark.slow
def test_tuned_pid_agrees_on_both_plants(paper_arm):
    """The tuned PID's tail is a closed-loop mode at 6.1 rad/s damped by 0.6 %: it moves with half a
    sample of input delay (87 s below 1 deg before the Exudyn hold was made the zero-order hold's)."""
    kv = calibrate_damping(paper_arm, "kelvin_voigt")
    impact = Workspace(paper_arm).impact
    ml = run_metrics(_linear_case(paper_arm, "pid_tuned", 100.0, impact, kv))
    me = run_metrics(run_case_exudyn(paper_arm, "pid_tuned", 100.0, impact=impact, options=ExudynOptions(damping=kv)))
    assert ml.settle_1deg_s == pytest.approx(53.0, abs=0.5)
    assert abs(me.settle_1deg_s - ml.settle_1deg_s) <= max(0.1 * ml.settle_1deg_s, 0.3)
    assert me.peak_tip_deg == pytest.approx(ml.peak_tip_deg, rel=0.1)


@pytest.mark.slow
def test_adrc_paper_gap_is_geometric_nonlinearity(paper_arm):
    """The paper's slow ADRC swings the root by ~11 deg: the plants part by much more than the
    10 % tolerance at the full impact, and the gap shrinks with the impact (it scales with amplitude)."""
    kv = calibrate_damping(paper_arm, "kelvin_voigt")
    impact = Workspace(paper_arm).impact
    gaps = []
    for scale in (1.0, 0.1):
        imp = impact.scaled(impact.peak_force * scale)
        rl = _linear_case(paper_arm, "adrc_paper", 12.0, imp, kv)
        re = simulate_exudyn(paper_arm, Workspace(paper_arm).controller("adrc_paper"), 12.0, impact=imp,
                             options=ExudynOptions(damping=kv))
        gaps.append(np.sqrt(np.mean((re["dtheta_tip"] - rl["dtheta_tip"]) ** 2))
                    / np.sqrt(np.mean(rl["dtheta_tip"] ** 2)))
    assert gaps[0] > 0.2                  # the full impact: a 20 % or larger RMS gap
    assert gaps[1] < gaps[0] / 4          # a tenth of the force: much less than a quarter of it


def test_sensor_model_is_the_linear_plants(paper_arm):
    """Delay, quantisation and noise of [sensors] act on what the controller reads, not on the arm."""
    arm = replace(paper_arm, sensors=replace(paper_arm.sensors, delay=0.005, quantisation=math.radians(0.01),
                                             noise=math.radians(0.005), seed=3))
    impact = Workspace(arm).impact
    kv = DampingModel("kelvin_voigt", BETA)
    r = simulate_exudyn(arm, None, 1.0, impact=impact, options=ExudynOptions(damping=kv))
    q = math.radians(0.01)
    meas = np.column_stack([r["meas1"], r["meas2"], r["meas3"]])
    np.testing.assert_allclose(meas / q, np.round(meas / q), atol=1e-6)
    true = np.column_stack([r["theta1"], r["theta_A2"], r["theta_tip"]])
    lagged = meas[5:] - true[:-5]
    assert np.max(np.abs(lagged)) < q + 6 * math.radians(0.005)
    assert np.max(np.abs(meas[5:] - true[5:])) > 5 * np.max(np.abs(lagged))


def test_result_has_the_linear_signals(paper_arm):
    impact = Workspace(paper_arm).impact
    kv = DampingModel("kelvin_voigt", BETA)
    r = run_case_exudyn(paper_arm, "adrc_tuned", 0.5, impact=impact, options=ExudynOptions(damping=kv))
    rl = _linear_case(paper_arm, "adrc_tuned", 0.5, impact, DampingModel("kelvin_voigt", BETA))
    assert set(r.signals) == set(rl.signals) and r.units == rl.units
    assert r.info["plant"] == "exudyn" and r.root == "torque" and r.dt == rl.dt
    assert np.max(np.abs(r["u"])) <= paper_arm.actuator.torque_limit
    run_metrics(r)   # the analysis takes it unchanged


def test_bad_input_is_one_line(paper_arm):
    with pytest.raises(ConfigError, match="root"):
        ArmSystem(paper_arm, "clamped", None, None, ExudynOptions())
    with pytest.raises(ConfigError, match="damping"):
        ArmSystem(paper_arm, "locked", "modal", None, ExudynOptions())
    with pytest.raises(ConfigError, match="force_position"):
        ArmSystem(paper_arm, "locked", None, 9.0, ExudynOptions())
    with pytest.raises(ConfigError, match="substeps"):
        ExudynOptions(substeps=0)
    with pytest.raises(ConfigError, match="damping.model"):
        DampingModel("hysteretic", 0.01)


def test_missing_exudyn_says_so_in_one_line(without_exudyn):
    with pytest.raises(ConfigError) as err:
        require_exudyn()
    message = str(err.value)
    assert "\n" not in message and "exudyn==" in message and "linear plant" in message
