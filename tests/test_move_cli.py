"""``flexarm move``: the JSON contract, the files, the shortest time, one-line errors."""

import json

import pytest

from flexarm.cli import main
from flexarm.cli.move import PROFILE_CHOICES


def test_profile_choices_are_the_librarys():
    from flexarm.experiments.moves import ALIASES, PROFILES

    assert set(PROFILE_CHOICES) == set(PROFILES) | set(ALIASES) | {"all"}


def test_move_json_contract(capsys):
    assert main(["move", "--from", "20", "--to", "45", "--time", "3", "--json", "--tail", "3"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["profile"], out["from_deg"], out["to_deg"], out["time_s"], out["plant"]) == ("flat", 20.0, 45.0, 3.0,
                                                                                             "linear")
    m = out["metrics"]
    for key in ("residual_peak_deg", "residual_rms_deg", "within_1deg_s", "within_half_deg_s", "tracking_error_deg",
                "peak_command", "limits_held"):
        assert key in m
    assert m["limits_held"] is True and m["residual_peak_deg"] < 0.3
    assert 2.0 < out["shortest_flat_time_s"] < 3.0


def test_move_all_profiles_on_another_arm_writes_files(tmp_path, capsys):
    arm = tmp_path / "arm.toml"
    assert main(["init", str(arm)]) == 0
    text = arm.read_text().replace("length = 4.2 ", "length = 3.6 ")  # not the paper's arm: a shorter beam
    assert "length = 3.6" in text
    arm.write_text(text)
    out = tmp_path / "mv"
    assert main(["move", str(arm), "--from", "30", "--to", "15", "--time", "4", "--profile", "all", "--tip-mass", "0.2",
                 "--controller", "lqg_tuned", "--tail", "3", "--out", str(out), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert [m["profile"] for m in payload["moves"]] == ["flat", "trapezoid", "zv", "zvd", "ei"]
    assert all(m["tip_mass"] == 0.2 for m in payload["moves"])
    names = {p.name for p in out.iterdir()}
    assert {"move.png", "metrics.json", "timeseries_flat.csv", "timeseries_ei.csv"} <= names
    assert text == arm.read_text()


def test_time_min_is_the_shortest(capsys):
    assert main(["move", "--from", "20", "--to", "45", "--time", "min", "--json", "--tail", "2"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["time_s"] == pytest.approx(out["shortest_flat_time_s"], abs=1.5e-3)
    assert out["metrics"]["limits_held"] is True


@pytest.mark.parametrize("argv,message", [
    (["--time", "1"], r"--time = 1\.0: expected at least 2\.\d+ s for 20 -> 45 deg"),
    (["--time", "soon"], r"--time = 'soon': expected a move time"),
    (["--time", "3", "--to", "20"], r"--to = 20\.0: expected an elevation other than --from"),
    (["--time", "3", "--controller", "free"], r"--controller = 'free': expected a case that drives the root"),
    (["--time", "3", "--tip-mass", "-1"], r"--tip-mass = -1\.0: expected a mass >= 0 kg"),
])
def test_bad_moves_are_one_line(capsys, argv, message):
    base = {"--from": "20", "--to": "45"}
    args = ["move"]
    for k, v in base.items():
        if k not in argv:
            args += [k, v]
    assert main(args + argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    import re
    assert re.search(message, err), err


@pytest.mark.slow
def test_move_on_exudyn_json(capsys):
    assert main(["move", "--from", "20", "--to", "45", "--time", "3", "--plant", "exudyn", "--tail", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["plant"] == "exudyn" and out["scheduled"] is True
    assert out["metrics"]["within_half_deg_s"] <= 3.3 and out["metrics"]["limits_held"] is True


def test_move_on_the_cylinder_json_and_figure(tmp_path, capsys):
    """The packaged cylinder: the duty is the command, the JSON has the drive's peaks and limits, and
    the figure is written."""
    from importlib import resources

    arm = str(resources.files("flexarm").joinpath("data/examples/cylinder.toml"))
    out = tmp_path / "cyl"
    assert main(["move", arm, "--from", "20", "--to", "45", "--time", "8", "--tail", "2", "--json",
                 "--out", str(out)]) == 0
    payload = json.loads(capsys.readouterr().out)
    m = payload["metrics"]
    assert payload["actuator"] == "duty" and payload["transition"] == "cruise" and payload["ramp_s"] > 0
    assert m["limits_held"] is True and m["limits_exceeded"] == []
    assert 0 < m["peak_speed_mm_s"] <= 50.0 and m["peak_force_n"] > 0 and m["peak_command"] < 1.0
    assert 4.0 < payload["speed_bound_time_s"] < payload["shortest_flat_time_s"] < 8.0
    assert (out / "move.png").stat().st_size > 10000
    assert main(["move", arm, "--from", "20", "--to", "45", "--time", "8", "--load-estimate", "holding"]) == 2
    assert "--load-estimate" in capsys.readouterr().err


def test_a_diverged_move_exits_3_after_printing(capsys):
    # 60 -> 35 deg with 0.5 kg unknown at the tip: outside the set adrc_tuned was tuned on, it diverges
    argv = ["move", "--from", "60", "--to", "35", "--time", "5.2", "--profile", "flat", "--tip-mass", "0.5",
            "--tail", "3", "--json"]
    assert main(argv) == 3
    out, err = capsys.readouterr()
    payload = json.loads(out)
    assert payload["metrics"]["limits_held"] is False
    assert "the run diverged (flat)" in err and "Traceback" not in err
