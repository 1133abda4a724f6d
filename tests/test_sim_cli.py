"""The simulate and compare subcommands: JSON contract, files, and one-line errors."""

import json
import re

import pytest

from flexarm.cli import main


def test_compare_json_has_the_paper_cases(capsys):
    assert main(["compare", "--json", "--quiet", "--duration", "12", "--no-bound"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["bounds"]["settle_1deg_lower_bound"] is None  # --no-bound; the bound: tests/test_regression.py
    for case in ("free", "pid_paper", "adrc_paper"):
        entry = out["cases"][case]
        for key in ("stable", "peak_tip_deg", "settle_3deg_s", "settle_1deg_s", "peak_command",
                    "saturated_fraction", "rms_command", "root_excursion_deg"):
            assert key in entry, (case, key)
    free = out["cases"]["free"]
    assert free["peak_tip_deg"] == pytest.approx(9.0, rel=0.01)
    assert free["settle_1deg_s"] is None          # inf (not settled within 12 s) becomes null
    assert out["cases"]["free"]["peak_command"] == 0.0


def test_simulate_writes_figure_csv_and_metrics(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "--controller", "none", "--duration", "3", "--out", str(out), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["root"] == "locked" and payload["metrics"]["peak_tip_deg"] == pytest.approx(9.0, rel=0.01)
    assert {p.name for p in out.iterdir()} == {"run.png", "timeseries.csv", "metrics.json"}
    header = (out / "timeseries.csv").read_text().splitlines()[0]
    assert "dtheta_tip [deg]" in header and "u [N m]" in header
    assert json.loads((out / "metrics.json").read_text())["metrics"] == payload["metrics"]


@pytest.mark.parametrize("argv,message", [
    (["simulate", "--duration", "-1"], r"--duration = -1\.0: expected a duration in \(0, 100000\] s"),
    (["simulate", "--controller", "none", "--kp", "3"], r"--controller = 'none': expected a case whose design is a PID"),
    (["simulate", "--controller", "adrc", "--kp", "3"], r"--controller = 'adrc': expected a case whose design is a PID"),
    (["simulate", "--controller", "pid", "--order", "4"], r"--controller = 'pid': expected a case whose design is a "
                                                          r"flat-output ADRC"),
    (["simulate", "--controller", "adrc", "--order", "3"], r"--order = 3: expected one of 2, 4, 6"),
    (["simulate", "--controller", "adrc", "--flex-zeta", "0.3"], r"--flex-zeta = 0\.3: expected no value with order 2"),
    (["simulate", "--controller", "pid", "--tf", "0"], r"--tf = 0\.0: expected a finite time constant > 0 s"),
    (["simulate", "--controller", "lqr", "--gains", "/no/such.toml"], r"--gains = '/no/such\.toml': expected an "
                                                                       r"existing gains file"),
    (["simulate", "--controller", "adrc", "--omega-o", "-1"], r"--omega-o = -1\.0: expected a finite gain"),
    (["compare", "/no/such/arm.toml"], r"arm file = '/no/such/arm\.toml': expected an existing file"),
])
def test_errors_print_one_line_and_exit_2(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert re.search(message, err[0]), err[0]
