"""`flexarm modes` and `flexarm init`, and the CLI's error contract (one line, exit 2, no traceback)."""

import json
import math
import subprocess
import sys

import pytest

from flexarm.arm import default_arm_text, load_arm, arm_template_text
from flexarm.cli import main


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_modes_json(capsys):
    code, out, _ = run_cli(capsys, "modes", "--json")
    assert code == 0
    data = json.loads(out)
    assert data["omega"][:3] == pytest.approx([4.9012, 30.715, 86.003], rel=5e-5)
    assert [f * 2 * math.pi for f in data["freq_hz"]] == pytest.approx(data["omega"])
    assert data["A1"] == pytest.approx(1.977, abs=5e-4)
    assert data["A2"] == pytest.approx(0.9095, abs=5e-5)
    assert data["R"] == pytest.approx([2.123, -2.046], abs=1.5e-3)
    for key in ("static", "static_exact"):
        s = data[key]
        assert set(s) >= {"elevation_sensor2_deg", "elevation_tip_deg", "tip_deflection", "root_moment"}
    assert data["static"]["elevation_tip_deg"] == pytest.approx(30 - math.degrees(0.1735), abs=3e-3)
    assert data["static_exact"]["tip_deflection"] < data["static"]["tip_deflection"] < 0


def test_modes_table_and_options(capsys):
    code, out, _ = run_cli(capsys, "modes", "-n", "4", "--method", "fem")
    assert code == 0
    assert "A1" in out and "elastica" in out and "fem modes" in out
    assert len([l for l in out.splitlines() if l.strip().startswith(("1 ", "2 ", "3 ", "4 "))]) >= 4


def test_modes_with_arm_file(tmp_path, capsys):
    path = tmp_path / "arm.toml"
    path.write_text(default_arm_text().replace("mass = 0.0 ", "mass = 1.0 "))
    code, out, _ = run_cli(capsys, "modes", str(path), "--json")
    assert code == 0
    assert json.loads(out)["omega"][0] < 4.9


@pytest.mark.parametrize("edit,field", [
    (("length = 4.2 ", "lenght = 4.2 "), "beam.lenght"),
    (("length = 4.2 ", "length = 0 "), "beam.length"),
    (("wall = 0.002", "wall = 0.01"), "beam.section.wall"),
    (("elevation_deg = 30.0", "elevation_deg = 100.0"), "arm.elevation_deg"),
    (("density = 2700.0", "density = 'x'"), "beam.density"),
])
def test_bad_arm_file_one_line_exit_2(tmp_path, capsys, edit, field):
    path = tmp_path / "bad.toml"
    path.write_text(default_arm_text().replace(*edit, 1))
    code, out, err = run_cli(capsys, "modes", str(path))
    assert code == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    assert field in err and "expected" in err
    assert "Traceback" not in err


def test_bad_option(capsys):
    code, _, err = run_cli(capsys, "modes", "-n", "1")
    assert code == 2 and "--modes = 1" in err


def test_init_writes_default_and_refuses_overwrite(tmp_path, capsys):
    path = tmp_path / "my_arm.toml"
    assert run_cli(capsys, "init", str(path))[0] == 0
    assert path.read_text() == arm_template_text()
    written = load_arm(path)
    assert {name for name, _, _ in written.assumed} >= {"actuator.torque_limit", "cylinder.stiffness"}
    assert run_cli(capsys, "init", "--example", "paper", str(tmp_path / "paper.toml"))[0] == 0
    assert (tmp_path / "paper.toml").read_text() == default_arm_text()
    code, _, err = run_cli(capsys, "init", str(path))
    assert code == 2 and "--force" in err
    assert run_cli(capsys, "init", str(path), "--force")[0] == 0


def test_installed_entry_point_no_traceback(tmp_path):
    """The console script as a user runs it: a bad file gives one line on stderr and status 2."""
    bad = tmp_path / "bad.toml"
    bad.write_text(default_arm_text().replace("length = 4.2 ", "length = -1 ", 1))
    proc = subprocess.run([sys.executable, "-m", "flexarm", "modes", str(bad)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "beam.length = -1" in proc.stderr
    assert "Traceback" not in proc.stderr
