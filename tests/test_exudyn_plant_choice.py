"""The plant and the damping model as choices: ``[damping] model`` on both plants, ``--plant`` and
``--cross-plant`` on the CLI, and the zero-order hold on the Exudyn arm.

Checked against independent computations: the arm file's Kelvin-Voigt arm against the linear plant
built by hand with the calibrated coefficient, the Exudyn arm's modal and Rayleigh damping against
the linear plant's at small amplitude, and the Exudyn hold against the linear plant's exact
zero-order hold.
"""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from flexarm.arm import default_arm_text, parse_arm
from flexarm.cli import main
from flexarm.errors import ConfigError
from flexarm.experiments import Workspace
from flexarm.plant import build_linearised_arm
from flexarm.plant.build import arm_damping, modal_arm
from flexarm.plant.damping import calibrate_damping, free_decay
from flexarm.plant.damping_models import DampingModel, with_damping
from flexarm.signals import settling_time
from flexarm.sim import SimOptions, simulate

exudyn = pytest.importorskip("exudyn")

from flexarm.plant.exudyn import ExudynOptions  # noqa: E402
from flexarm.sim.exudyn_loop import simulate_exudyn  # noqa: E402


def _with_damping_table(table: str):
    text = default_arm_text().replace("[damping]\n", "[damping]\n" + table)
    return parse_arm(text, "<kv arm>")


def test_arm_file_damping_model_and_its_errors(paper_arm):
    assert paper_arm.damping_model == "modal" and paper_arm.damping_coefficient is None
    kv = _with_damping_table('model = "kelvin_voigt"\ncoefficient = 1.2e-3\n')
    assert (kv.damping_model, kv.damping_coefficient) == ("kelvin_voigt", 1.2e-3)
    assert arm_damping(kv) == DampingModel("kelvin_voigt", 1.2e-3)
    with pytest.raises(ConfigError, match=r"damping\.model.*one of \"modal\", \"kelvin_voigt\", \"rayleigh\""):
        _with_damping_table('model = "hysteretic"\n')
    with pytest.raises(ConfigError, match=r"damping\.coefficient.*modal_ratio"):
        _with_damping_table("coefficient = 0.01\n")
    with pytest.raises(ConfigError, match=r"damping\.coefficient"):
        paper_arm.with_damping_model("rayleigh", -1.0)


@pytest.mark.parametrize("which", ["paper", "tip_mass"])
def test_kelvin_voigt_arm_is_calibrated_to_the_free_decay(paper_arm, which):
    """The file's model without a coefficient: calibrated so that the free decay settles in 90 s,
    and the test arm built from the file is the hand-built one with that coefficient."""
    base = paper_arm if which == "paper" else paper_arm.with_tip_mass(0.3)
    arm = base.with_damping_model("kelvin_voigt")
    dm = arm_damping(arm)
    assert dm == calibrate_damping(base, "kelvin_voigt") and dm.model == "kelvin_voigt"
    ws_kv, ws_modal = Workspace(arm), Workspace(base)
    assert ws_kv.impact.peak_force == pytest.approx(ws_modal.impact.peak_force, rel=1e-12)  # sized on "modal"
    by_hand = with_damping(build_linearised_arm(base, "locked", force_position=ws_kv.impact_position), dm)
    np.testing.assert_allclose(ws_kv.test_arm("locked").linear.C, by_hand.linear.C, rtol=1e-12, atol=1e-12)
    t, dev = free_decay(base, dm, ws_kv.impact, 120.0)
    assert settling_time(t, dev, math.radians(1.0)) == pytest.approx(90.0, abs=0.5)
    # and it is not the modal arm's: the higher modes are more damped
    assert not np.allclose(ws_kv.test_arm("locked").linear.C, ws_modal.test_arm("locked").linear.C)
    assert modal_arm(arm).damping_model == "modal"


def _steel(arm):
    return replace(arm, beam=replace(arm.beam, youngs_modulus=210e9, density=7850.0))


@pytest.mark.parametrize("model", ["modal", "rayleigh"])
def test_exudyn_modal_and_rayleigh_damping_match_the_linear_plant(paper_arm, model):
    """At a small amplitude (1 % of the impact, where the constant damping matrix is exact to first
    order) the Exudyn arm's modal / Rayleigh damping gives the linear plant's free decay."""
    arm = _steel(paper_arm)
    dm = DampingModel(model, 0.01)
    imp = Workspace(arm).impact
    imp = imp.scaled(0.01 * imp.peak_force)
    re = simulate_exudyn(arm, None, 3.0, impact=imp, options=ExudynOptions(damping=dm))
    rl = simulate(with_damping(build_linearised_arm(arm, "locked"), dm), None, 3.0, impact=imp)
    a, b = re["dtheta_tip"], rl["dtheta_tip"]
    assert re.info["damping"] == dm.describe()
    assert np.sqrt(np.mean((a - b) ** 2)) < 0.01 * np.max(np.abs(b))
    # the damping is there: the undamped Exudyn arm is further from the damped linear one
    r0 = simulate_exudyn(arm, None, 3.0, impact=imp, options=ExudynOptions(damping=None))
    assert np.sqrt(np.mean((r0["dtheta_tip"] - b) ** 2)) > 3 * np.sqrt(np.mean((a - b) ** 2))


class _Constant:
    """A controller that asks for a torque step of ``u`` from the first sample on."""

    def __init__(self, u, dt=1e-3):
        self.u, self.dt, self.u_limit, self.theta_ref = u, dt, None, np.zeros(3)

    def reset(self, angles, u):
        pass

    def step(self, angles):
        return self.u


def test_exudyn_hold_is_the_zero_order_hold(paper_arm):
    """A torque step on the torque-driven arm: with the hold compensation Exudyn's root angle follows
    the linear plant's exact zero-order hold; without it, it lags by half a sample."""
    kv = DampingModel("kelvin_voigt", 1.3e-3)
    lin = with_damping(build_linearised_arm(paper_arm, "torque"), kv)
    rl = simulate(lin, _Constant(2.0), 0.03, options=SimOptions(method="reference"))
    errs = {}
    for comp in (True, False):
        re = simulate_exudyn(paper_arm, _Constant(2.0), 0.03, root="torque",
                             options=ExudynOptions(hold_compensation=comp, damping=kv))
        errs[comp] = np.max(np.abs(re["dtheta1"][10:] / rl["dtheta1"][10:] - 1.0))
    assert errs[True] < 0.01 and errs[False] > 0.05      # measured 0.4 % and 9 % from the 10th sample on


def test_cli_plant_is_named_and_cross_plant_table(tmp_path, capsys):
    arm_file = tmp_path / "kv_arm.toml"
    arm_file.write_text(default_arm_text().replace("[damping]\n", '[damping]\nmodel = "kelvin_voigt"\n'))
    assert main(["simulate", str(arm_file), "--controller", "adrc_tuned", "--duration", "0.5", "--plant", "exudyn",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["plant"] == "exudyn" and out["damping"].startswith("kelvin_voigt")
    assert main(["simulate", str(arm_file), "--controller", "adrc_tuned", "--duration", "0.5", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["plant"] == "linear"


@pytest.mark.slow
def test_compare_cross_plant_on_a_non_paper_arm(tmp_path, capsys):
    """compare --cross-plant on a Kelvin-Voigt arm with a tip mass: both plants per case, the fast
    designs within 10 % or 0.3 s."""
    arm_file = tmp_path / "arm.toml"
    text = default_arm_text().replace("[damping]\n", '[damping]\nmodel = "kelvin_voigt"\n')
    arm_file.write_text(text.replace("mass = 0.0                    # kg, end effector", "mass = 0.2 # kg"))
    assert main(["compare", str(arm_file), "--duration", "4", "--no-bound", "--quiet", "--cross-plant",
                 "--workers", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["plant"] == "linear" and set(out["cross_plant"]) == set(out["cases"])
    for case in ("adrc_tuned", "lqr"):
        g = out["cross_plant"][case]
        lin, exu = g["linear"]["settle_time"], g["exudyn"]["settle_time"]
        assert lin is not None and abs(exu - lin) <= max(0.1 * lin, 0.3)
        assert g["exudyn_peak_tip_deg"] == pytest.approx(g["linear_peak_tip_deg"], rel=0.1)


def test_missing_exudyn_is_one_line_on_the_cli(without_exudyn, capsys):
    for argv in (["simulate", "--plant", "exudyn", "--duration", "1"],
                 ["compare", "--cross-plant", "--duration", "1", "--no-bound"]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert "\n" not in err and "exudyn==" in err and "linear plant" in err
