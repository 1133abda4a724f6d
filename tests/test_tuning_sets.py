"""tune's defaults come from the user's arm: the robustness set around its operating point, the grids
from its design model's scales."""

import json
import math

import numpy as np
import pytest

from flexarm.analysis.verdict import loop_poles
from flexarm.arm import load_arm
from flexarm.cli import main
from flexarm.controllers.gains_file import load_gains
from flexarm.controllers.specs import PIDSpec
from flexarm.experiments import Workspace
from flexarm.tuning.points import default_set, robustness_set, set_around
from flexarm.tuning.grids import GridScales, default_grid

BOOM = "tests/data/pruning_boom.toml"


@pytest.fixture(scope="module")
def boom():
    return load_arm(BOOM)


@pytest.fixture(scope="module")
def boom_ws(boom):
    return Workspace(boom)


def test_default_set_of_the_paper_arm_is_the_one_its_packaged_gains_were_tuned_on(paper_arm):
    labels = [p.label for p in default_set(paper_arm)]
    assert labels == [p.label for p in robustness_set((15, 30, 45), (0, 0.25, 0.5))]
    for case, result in load_gains().results.items():
        if "points" in result:
            assert list(result["points"]) == labels, case


def test_default_set_is_around_the_users_arm(boom, paper_arm):
    els, masses = set_around(boom)
    assert els == (25.0, 40.0, 55.0) and masses == (0.75, 1.5, 2.25)
    assert any(p.elevation_deg == 40.0 and p.tip_mass == 1.5 for p in default_set(boom))
    # clipped near the vertical, and the file's tip mass in the set when the grid misses it
    els, masses = set_around(paper_arm.with_elevation_deg(70.0).with_tip_mass(0.1))
    assert els == (55.0, 70.0, 75.0) and masses == (0.0, 0.1, 0.25, 0.5)


def test_grid_scales_agree_with_the_test_arm(boom_ws, paper_ws):
    """omega_g (design model's flat output) is the torque-driven test arm's real unstable pole and
    omega_1 its first flexible frequency (an independent discretisation: Hermite elements)."""
    for ws in (paper_ws, boom_ws):
        s = GridScales.from_design(ws.design_model())
        freqs = ws.test_arm("torque").frequencies()
        assert s.omega_g == pytest.approx(-freqs[0], rel=0.03)
        assert s.omega_1 == pytest.approx(freqs[1], rel=0.15)
        assert s.gravity == pytest.approx(abs(ws.flat.a[0]))


def _stable_share(ws, grid):
    plant = ws.discrete("torque", 0.001)
    stable = 0
    for spec in grid:
        z = loop_poles(plant, ws.controller(spec))
        stable += bool(np.max(np.abs(z)) < 1.0)
    return stable / len(grid)


def test_pid_grid_scales_with_the_gravity_term(boom_ws):
    """On the boom (gravity term 157 N m/rad) every kp of the grid is above the gravity term, and many
    candidates stabilise the test arm; the fixed 2..60 N m/rad grid stabilised none."""
    s = GridScales.from_design(boom_ws.design_model())
    grid = default_grid("pid", 0.001, scales=s)
    assert min(c.kp for c in grid) > s.gravity > 150.0
    coarse = [c for c in grid if c.tf == max(g.tf for g in grid)]
    assert _stable_share(boom_ws, coarse) > 0.2
    old = [PIDSpec(kp=float(a), ki=0.5, kd=float(b), tf=0.05, dt=0.001)
           for a in np.geomspace(2.0, 60.0, 5) for b in np.geomspace(0.5, 20.0, 5)]
    assert _stable_share(boom_ws, old) == 0.0


@pytest.mark.slow
def test_tune_prints_the_set_before_the_search_and_finds_a_pid_on_the_boom(capsys):
    argv = ["tune", BOOM, "--controller", "pid", "--maxiter", "0", "--duration", "8", "--delay-margin", "0",
            "--workers", "1", "--quiet", "--json"]
    assert main(argv) == 0
    cap = capsys.readouterr()
    assert "robustness set around the arm file's 40 deg / 1.5 kg" in cap.err
    out = json.loads(cap.out)
    assert out["robustness_set"]["tip_masses"] == [0.75, 1.5, 2.25]
    assert {(p["point"]["elevation_deg"], p["point"]["tip_mass"]) for p in out["points"]} >= {(40.0, 1.5)}
    assert out["feasible"] and all(p["verdict"] == "settled" for p in out["points"])
    assert math.isfinite(out["worst_settle_1deg_s"]) and out["params"]["kp"] > 157.0


def test_tune_exits_4_when_nothing_is_feasible(capsys):
    """A 0.5 s run: no candidate can be below 1 deg for long enough."""
    argv = ["tune", "--controller", "pid", "--maxiter", "0", "--duration", "0.5", "--delay-margin", "0",
            "--workers", "1", "--quiet", "--elevations", "30", "--tip-masses", "0"]
    assert main(argv) == 4
    assert "no candidate is feasible" in capsys.readouterr().err
