"""The exported controller is the simulated one: its numbers reproduce step(), and so does its C code."""

import json
import shutil
import subprocess

import numpy as np
import pytest

from flexarm.cli import main
from flexarm.controllers.export import export_controller, to_c
from flexarm.experiments import run_case

CASES = ["adrc_paper", "pid_paper", "adrc_tuned", "adrc4_tuned", "lqr"]


@pytest.fixture(scope="module")
def readings(paper_ws):
    """Measured absolute angles [rad] of a real closed-loop impact run (2 s), one row per sample."""
    r = run_case(paper_ws, "adrc_paper", 2.0)
    return np.column_stack([r["meas1"], r["meas2"], r["meas3"]])


def _python_commands(controller, readings):
    controller.reset(readings[0], 0.0)
    return np.array([controller.step(a) for a in readings])


def _exported_commands(ex, readings):
    m = ex.matrices
    x = ex.reset_y @ (readings[0] - ex.theta_ref)
    out = []
    for a in readings:
        y = a - ex.theta_ref
        u = float(np.clip(m.Cc @ x + m.Dy @ y, -ex.u_limit, ex.u_limit))
        x = m.Ac @ x + m.By @ y + m.Bu * u
        out.append(u)
    return np.array(out)


@pytest.mark.parametrize("kind", CASES)
def test_exported_numbers_reproduce_step(paper_ws, readings, kind):
    ctrl = paper_ws.controller(kind)
    ex = export_controller(ctrl, kind)
    expected = _python_commands(ctrl, readings)
    np.testing.assert_allclose(_exported_commands(ex, readings), expected, rtol=1e-9, atol=1e-9)
    assert np.max(np.abs(expected)) > 1.0  # the run really drives the controller


def test_bumpless_start_is_linear_and_reproduced(paper_ws):
    ctrl = paper_ws.controller("adrc_paper")
    ex = export_controller(ctrl, "adrc")
    y0, u0 = np.array([0.01, -0.02, 0.03]), 3.0
    ctrl.reset(ex.theta_ref + y0, u0)
    np.testing.assert_allclose(ctrl.state, ex.reset_y @ y0 + ex.reset_u * u0, atol=1e-12)
    assert ctrl.step(ex.theta_ref + y0) == pytest.approx(u0, abs=1e-9)  # bumpless: the first command is u0


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs a C compiler")
@pytest.mark.parametrize("kind", ["adrc_paper", "adrc_tuned", "lqr"])
def test_c_header_compiles_and_matches_step(paper_ws, readings, kind, tmp_path):
    ctrl = paper_ws.controller(kind)
    header = tmp_path / "ctrl.h"
    header.write_text(to_c(export_controller(ctrl, kind), "ctl"))
    (tmp_path / "main.c").write_text("""
#include <stdio.h>
#include "ctrl.h"
int main(void) {
    double a[3]; ctl_state s; int first = 1; unsigned w;
    while (scanf("%lf %lf %lf", &a[0], &a[1], &a[2]) == 3) {
        if (first) { ctl_reset(&s, a, NULL, 0.0, &w); first = 0; }
        printf("%.17g\\n", ctl_step(&s, a, NULL, 0.0, &w));
    }
    return 0;
}
""")
    exe = tmp_path / "ctl"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Werror", "-o", str(exe), str(tmp_path / "main.c"), "-lm"],
                   check=True, capture_output=True)
    feed = "\n".join(f"{a:.17g} {b:.17g} {c:.17g}" for a, b, c in readings)
    out = subprocess.run([str(exe)], input=feed, capture_output=True, text=True, check=True).stdout
    np.testing.assert_allclose(np.array(out.split(), dtype=float), _python_commands(ctrl, readings),
                               rtol=1e-9, atol=1e-9)


def test_cli_export_json_and_c(tmp_path, capsys):
    assert main(["export", "--controller", "adrc_paper"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["dt"] == 1e-3 and len(data["Ac"]) == 3 and data["u_limit"] == 40.0
    path = tmp_path / "adrc.h"
    assert main(["export", "--controller", "pid_paper", "--format", "c", "--out", str(path)]) == 0
    assert "flexarm_step" in path.read_text()
    assert "margins on the test arm (torque-driven, linear): NOT stable" in path.read_text()  # it diverges there
    assert main(["export", "--format", "c", "--prefix", "1bad"]) == 2
    assert "prefix = '1bad'" in capsys.readouterr().err
