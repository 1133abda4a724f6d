"""Tuned designs carry their provenance: the arm they were tuned for (hash and name) and the command."""

import dataclasses
import json
import re

import pytest

from flexarm.arm import default_arm, load_arm
from flexarm.arm_identity import arm_name, physical_hash
from flexarm.cli import main
from flexarm.cli.tune import command_line
from flexarm.controllers.gains_file import default_gains_path, load_gains, parse_gains
from flexarm.errors import ConfigError

BOOM = "tests/data/pruning_boom.toml"


def test_physical_hash_is_the_arms_physics_not_its_wording(tmp_path):
    boom = load_arm(BOOM)
    text = open(BOOM).read()
    # the same arm in other words: comments gone, an integer for a float, a section moved, elements changed
    other = re.sub(r"#.*", "", text).replace("elevation_deg = 40.0", "elevation_deg = 40")
    other = other.replace("elements = 20", "elements = 24")
    tip = "[tip]\nmass = 1.5\n"
    other = tip + other.replace(tip, "")
    p = tmp_path / "elsewhere" / "same_boom.toml"
    p.parent.mkdir()
    p.write_text(other)
    same = load_arm(p)
    assert physical_hash(same) == physical_hash(boom) and arm_name(same) == "same_boom.toml"
    # a section of defaults spelt out or left out: one arm
    no_sensors = re.sub(r"\[sensors\][^\[]*", "", text)
    assert "[sensors]" not in no_sensors
    (tmp_path / "short.toml").write_text(no_sensors)
    assert physical_hash(load_arm(tmp_path / "short.toml")) == physical_hash(boom)
    assert physical_hash(default_arm()) == physical_hash(load_arm(default_gains_path().parent / "paper_arm.toml"))
    changed = [boom.with_tip_mass(1.6), boom.with_elevation_deg(40.5),
               dataclasses.replace(boom, actuator=dataclasses.replace(boom.actuator, torque_limit=301.0)),
               dataclasses.replace(boom, beam=dataclasses.replace(boom.beam, youngs_modulus=71e9))]
    hashes = {physical_hash(a) for a in changed} | {physical_hash(boom)}
    assert len(hashes) == 5 and all(re.fullmatch("[0-9a-f]{16}", h) for h in hashes)


def test_packaged_tables_record_the_paper_arm_and_no_machine_path():
    from flexarm.plant.sensors import arm_with_sensors

    g = load_gains()
    h = physical_hash(default_arm())
    sensed = arm_with_sensors(default_arm(), "dynamic")     # lqr_tuned: tuned with the dynamic inclinometers
    for case in g.specs:
        p = g.provenance(case)
        arm = sensed if case == "lqr_tuned" else default_arm()
        assert p.arm == "<built-in paper arm>" and p.arm_hash == physical_hash(arm) and p.matches(arm), case
        assert p.produced_by
    assert physical_hash(sensed) != h and "--sensors dynamic" in g.provenance("lqr_tuned").produced_by
    text = default_gains_path().read_text()
    assert not re.search(r"""(^|[\s"'=])(/|[A-Za-z]:\\)[^\s"]""", text, re.M), "an absolute path in the packaged file"
    assert set(g.tuned_elsewhere(load_arm(BOOM))) == set(g.specs)
    assert set(g.tuned_elsewhere(default_arm())) == {"lqr_tuned"}
    assert g.tuned_elsewhere(sensed) == {n: g.provenance(n) for n in g.specs if n != "lqr_tuned"}


def test_a_bad_arm_hash_is_refused_naming_the_field():
    doc = {"adrc_tuned": {"omega_o": 2.5, "omega_c": 3.0, "result": {"arm_hash": "not-a-hash"}}}
    with pytest.raises(ConfigError, match=r"\[adrc_tuned\]\.result\.arm_hash"):
        parse_gains(doc)


def test_command_line_has_no_machine_paths():
    argv = ["/usr/bin/flexarm", "tune", "/home/me/arms/boom.toml", "--controller", "pid", "--out", "/tmp/x",
            "--gains-in", "C:\\gains\\g.toml", "--maxiter", "3"]
    assert command_line(argv, "pid") == "flexarm tune boom.toml --controller pid --gains-in g.toml --maxiter 3"
    assert command_line(["pytest"], "adrc") == "flexarm tune --controller adrc"


def _tune(out, *extra):
    return main(["tune", BOOM, "--controller", "pid", "--maxiter", "0", "--duration", "8", "--delay-margin", "0",
                 "--workers", "1", "--quiet", "--elevations", "40", "--tip-masses", "1.5", "--out", str(out), *extra])


@pytest.mark.slow
def test_tune_writes_only_what_it_tuned_with_its_arm_then_compare_labels_the_others(tmp_path, capsys):
    boom = load_arm(BOOM)
    assert _tune(tmp_path / "own") == 0
    own = load_gains(tmp_path / "own" / "tuned_gains.toml")
    assert list(own.specs) == ["pid_tuned"]
    p = own.provenance("pid_tuned")
    assert p.arm == "pruning_boom.toml" and p.matches(boom) and p.produced_by.startswith("flexarm tune")
    assert json.loads((tmp_path / "own" / "tune.json").read_text())["provenance"]["arm_hash"] == physical_hash(boom)
    assert _tune(tmp_path / "kept", "--keep-other-tables") == 0
    kept = load_gains(tmp_path / "kept" / "tuned_gains.toml")
    assert set(kept.specs) == set(load_gains().specs)
    assert kept.provenance("adrc_tuned") == load_gains().provenance("adrc_tuned")  # copied with its provenance
    assert kept.provenance("pid_tuned").matches(boom)
    capsys.readouterr()
    assert main(["compare", BOOM, "--gains", str(tmp_path / "kept" / "tuned_gains.toml"), "--duration", "5",
                 "--no-bound", "--quiet", "--json"]) == 0
    cap = capsys.readouterr()
    cases = json.loads(cap.out)["cases"]
    assert cases["pid_tuned"]["tuned_for"]["this_arm"] is True
    assert cases["adrc_tuned"]["tuned_for"] == {**load_gains().provenance("adrc_tuned").as_dict(), "this_arm": False}
    assert cases["lqr"]["tuned_for"] is None
    assert "tuned for <built-in paper arm>, not for this arm (pruning_boom.toml)" in cap.err
    assert "pid_tuned" not in cap.err.split("warning:")[1].split("of the gains file")[0]


def test_compare_labels_rows_tuned_for_another_arm(capsys):
    assert main(["compare", BOOM, "--duration", "3", "--no-bound", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "adrc_tuned (tuned for <built-in paper arm>)" in out and "lqr (tuned for" not in out
    assert main(["simulate", "--controller", "adrc_tuned", "--duration", "3"]) == 0
    cap = capsys.readouterr()
    assert "tuned for" not in cap.out and "warning" not in cap.err  # the paper arm's own tables


@pytest.mark.slow
def test_the_booms_own_tuned_adrc_settles_at_every_point_of_its_set():
    """tests/data/pruning_boom_gains.toml is `flexarm tune tests/data/pruning_boom.toml --controller adrc
    --out DIR` (defaults; data, not re-tuned here): re-evaluated over the boom's default set it settles
    below 1 deg at every point, as its record says, and it is the boom's table."""
    from flexarm.tuning.objective import build_context, evaluate

    boom = load_arm(BOOM)
    gains = load_gains("tests/data/pruning_boom_gains.toml")
    record = gains.results["adrc_tuned"]
    assert gains.provenance("adrc_tuned").matches(boom) and gains.tuned_elsewhere(boom) == {}
    ctx = build_context(boom, duration=20.0)
    assert [p.label for p in ctx.points] == list(record["points"])
    ev = evaluate(ctx, gains.spec("adrc_tuned"), stop_early=False)
    assert ev.feasible and all(p.verdict == "settled" for p in ev.points)
    assert [p.settle_1deg_s for p in ev.points] == pytest.approx(record["settle_1deg_s"], abs=2e-3)
    assert ev.worst_settle_1deg_s < 2.0
    assert gains.tuned_elsewhere(default_arm()) == {"adrc_tuned": gains.provenance("adrc_tuned")}
