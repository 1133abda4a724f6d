"""The arm file checked as a new user's: unit slips named, bounded inputs, derived defaults stated,
paper remarks only for the paper arm."""

import json
import math
import time

import pytest

from flexarm.arm_identity import is_paper_arm
from flexarm.arm import (ACTUATOR_LIMIT_FRACTION, MAX_FILE_BYTES, default_arm, default_arm_text,
                         first_frequency_estimate, holding_torque_estimate, load_arm, parse_arm)
from flexarm.cli import main
from flexarm.errors import ConfigError

#: The new user's arm of the plausibility checks: a 6 m carbon-fibre pruning boom, 1.5 kg cutter, 40 deg.
BOOM = """
[arm]
elevation_deg = 40.0
[root]
length = 0.6
mass = 6.0
[beam]
length = 6.0
youngs_modulus = 70e9
density = 1600.0
[beam.section]
shape = "rect_tube"
width = 0.035
height = 0.050
wall = 0.0025
[tip]
mass = 1.5
"""


def _edit(old, new, text=BOOM):
    assert old in text, old
    return text.replace(old, new, 1)


#: (what the user slipped, the edit, the field and the slip the message must name)
UNIT_SLIPS = [
    ("section in mm", [("width = 0.035", "width = 35.0"), ("height = 0.050", "height = 50.0"),
                       ("wall = 0.0025", "wall = 2.5")], "beam.section.width = 35.0", "mm"),
    ("tip mass in g", [("mass = 1.5", "mass = 1500.0")], "tip.mass = 1500.0", "in g?"),
    ("E in GPa", [("youngs_modulus = 70e9", "youngs_modulus = 70.0")], "beam.youngs_modulus = 70.0", "GPa"),
    ("beam length in mm", [("length = 6.0", "length = 6000.0")], "beam.length = 6000.0", "mm"),
    ("density in g/cm^3", [("density = 1600.0", "density = 1.6")], "beam.density = 1.6", "g/cm^3"),
    # five more
    ("elevation in rad", [("elevation_deg = 40.0", "elevation_deg = 0.6981")], "arm.elevation_deg = 0.6981",
     "radians"),
    ("root length in mm", [("length = 0.6", "length = 600.0")], "root.length = 600.0", "mm"),
    ("root mass in g", [("mass = 6.0", "mass = 6000.0")], "root.mass = 6000.0", "in g?"),
    ("E in MPa", [("youngs_modulus = 70e9", "youngs_modulus = 70000.0")], "beam.youngs_modulus = 70000.0", "MPa"),
    ("wall alone in mm", [("wall = 0.0025", "wall = 2.5")], "beam.section.wall = 2.5", "mm"),
    ("a radian key", [("elevation_deg = 40.0", "elevation_rad = 0.698")], "arm.elevation_rad", "degrees"),
]


@pytest.mark.parametrize("what,edits,field,slip", UNIT_SLIPS, ids=[u[0] for u in UNIT_SLIPS])
def test_a_unit_slip_is_named_in_one_line(what, edits, field, slip, tmp_path, capsys):
    text = BOOM
    for old, new in edits:
        text = _edit(old, new, text)
    started = time.process_time()
    with pytest.raises(ConfigError) as err:
        parse_arm(text)
    cpu = time.process_time() - started
    assert field in str(err.value) and slip in str(err.value), str(err.value)
    assert cpu < 0.5  # the check is the parse, not a solver (CPU time, not wall clock)
    path = tmp_path / "arm.toml"
    path.write_text(text)
    assert main(["modes", str(path)]) == 2
    out, errtext = capsys.readouterr()
    assert out == "" and len(errtext.strip().splitlines()) == 1 and field in errtext


def test_the_boom_itself_is_plausible_and_its_defaults_derived_and_stated():
    arm = parse_arm(BOOM, "boom")
    holding = holding_torque_estimate(arm)
    # rigid arm: g cos 40 (6 * 0.3 + 3.84 * 3.6 + 1.5 * 6.6)
    assert holding == pytest.approx(9.81 * math.cos(math.radians(40)) * (6 * 0.3 + 0.64 * 6 * 3.6 + 1.5 * 6.6))
    assert arm.actuator.torque_limit == pytest.approx(ACTUATOR_LIMIT_FRACTION * holding)
    fields = {f: (v, how) for f, v, how in arm.assumed}
    assert set(fields) == {"actuator.torque_limit", "cylinder.stiffness", "cylinder.damping", "damping.modal_ratio"}
    assert "holding torque" in fields["actuator.torque_limit"][1]
    assert arm.cylinder.stiffness == pytest.approx(fields["cylinder.stiffness"][0])


def test_the_paper_arm_gives_its_values_and_the_rules_reproduce_them(paper_arm):
    assert paper_arm.assumed == ()
    assert (paper_arm.actuator.torque_limit, paper_arm.cylinder.stiffness, paper_arm.cylinder.damping) == (40.0, 5e4, 50.0)
    # the derivation rules, applied to the paper arm without its [actuator] and [cylinder] values
    text = default_arm_text()
    for line in ("stiffness = 5.0e4", "damping = 50.0  ", "torque_limit = 40.0"):
        text = "\n".join(l for l in text.splitlines() if not l.startswith(line))
    derived = parse_arm(text)
    assert derived.actuator.torque_limit == pytest.approx(40.0, rel=0.05)
    assert derived.cylinder.stiffness == pytest.approx(5e4, rel=0.05)
    assert derived.cylinder.damping == pytest.approx(50.0, rel=0.05)
    # the frequency rule against the closed form of the clamped beam (no tip mass: exact)
    beam = paper_arm.beam
    assert first_frequency_estimate(paper_arm) == pytest.approx(
        1.8751041**2 * math.sqrt(beam.EI / (beam.rhoA * beam.length**4)), rel=1e-3)


def test_max_torque_below_the_holding_torque_is_an_error_before_any_run(capsys, tmp_path):
    holding = holding_torque_estimate(parse_arm(BOOM))
    with pytest.raises(ConfigError, match=r"actuator\.max_torque = 150\.0: expected a drive torque above the 191\.8"):
        parse_arm(BOOM + "[actuator]\nmax_torque = 150.0\n")
    arm = parse_arm(BOOM + "[actuator]\nmax_torque = 300.0\n")
    assert arm.actuator.torque_limit == pytest.approx(300.0 - holding)
    with pytest.raises(ConfigError, match=r"actuator\.torque_limit = 200\.0: expected at most"):
        parse_arm(BOOM + "[actuator]\nmax_torque = 300.0\ntorque_limit = 200.0\n")


def test_commands_print_what_they_assumed(tmp_path, capsys):
    path = tmp_path / "boom.toml"
    path.write_text(BOOM)
    assert main(["modes", str(path), "--json"]) == 0
    out, err = capsys.readouterr()
    assumed = json.loads(out)["assumed"]
    assert {a["field"] for a in assumed} >= {"actuator.torque_limit", "cylinder.stiffness"}
    assert all(a["source"] and a["value"] > 0 for a in assumed)
    assert err.count("flexarm: assumed ") == len(assumed)
    assert main(["modes", "--json"]) == 0  # the paper arm assumes nothing
    out, err = capsys.readouterr()
    assert json.loads(out)["assumed"] == [] and "assumed" not in err


BOUNDED = [
    ("x" * (MAX_FILE_BYTES + 10), "at most 1000000 bytes"),
    ("a = " + "[" * 5000 + "]" * 5000, "nested at most"),
    ("[arm]\nelevation_deg = [[[[[[1]]]]]]\n", "nested at most"),
    ('[arm]\nelevation_deg = "' + "y" * 5_000_000 + '"\n', "at most 1000000 bytes"),
    ('[arm]\nelevation_deg = "' + "y" * 10_000 + '"\n', "a string of at most 4096 characters"),
    ("[arm]\nelevation_deg = 1" + "0" * 400 + "\n", "beyond the float range"),
]


@pytest.mark.parametrize("text,message", BOUNDED, ids=["big", "deep", "deep-value", "5MB-string", "long-string", "huge-int"])
def test_inputs_are_bounded(text, message):
    with pytest.raises(ConfigError, match=message) as err:
        parse_arm(text)
    assert len(str(err.value)) < 500


def test_dev_zero_a_folder_and_a_long_name_as_arm_file(tmp_path):
    for path, message in [("/dev/zero", "a regular file"), (tmp_path, "not a folder"),
                          (tmp_path / ("n" * 5000), "a readable file")]:
        with pytest.raises(ConfigError, match=message) as err:
            load_arm(path)
        assert len(str(err.value)) < 500


NUMERIC_EDGES = [  # the fuzzer's findings: each a clean error naming its field
    ("length = 6.0", "length = 1e300", "beam.length"),
    ("length = 0.6", "length = 1e-300", "root.length"),
    ("density = 1600.0", "density = 5e-324", "beam.density"),
    ("wall = 0.0025", "wall = 1e-310", "beam.section.wall"),
    ("width = 0.035", "width = 179769313486231570000000000000000000000000000000000000000000000000000000000", "beam.section.width"),
    ("mass = 1.5", "mass = 1.7976931348623157e308", "tip.mass"),
    ("elevation_deg = 40.0", "elevation_deg = 1e-300", "arm.elevation_deg"),
    ("[tip]", "[cylinder]\nstiffness = 1.7976931348623157e308\n[tip]", "cylinder.stiffness"),
    ("[tip]", "[sensors]\nseed = 99999999999999999999999\n[tip]", "sensors.seed"),
    ("[tip]", "[actuator]\ntorque_limit = 99999999999999999999999999\n[tip]", "actuator.torque_limit"),
    ("[beam]", "[beam]\nelements = 400", "beam.elements"),
]


@pytest.mark.parametrize("old,new,field", NUMERIC_EDGES)
def test_numeric_edges_give_clean_errors(old, new, field):
    with pytest.raises(ConfigError) as err:
        parse_arm(_edit(old, new))
    assert str(err.value).startswith(field), str(err.value)


def _no_paper_remark(text, path=""):
    words = text.replace(str(path), "").replace("adrc_paper", "").replace("pid_paper", "").lower()
    return "paper" not in words


@pytest.mark.parametrize("argv", [["modes"], ["equivalent"], ["design", "--controller", "adrc", "pid"],
                                  ["simulate", "--duration", "1"], ["export", "--controller", "adrc"],
                                  ["export", "--controller", "adrc", "--format", "c"]])
def test_no_paper_remark_on_another_arm_and_the_remarks_on_the_paper_arm(argv, tmp_path, capsys):
    path = tmp_path / "boom.toml"
    path.write_text(BOOM)
    assert main([argv[0], str(path), *argv[1:]]) == 0
    out, err = capsys.readouterr()
    assert _no_paper_remark(out + err, path), out + err
    if argv[0] in ("modes", "equivalent", "design"):
        assert main(argv) == 0
        assert not _no_paper_remark(capsys.readouterr().out)  # the paper's numbers beside ours


def test_fingerprint_is_the_physical_content(paper_arm, tmp_path):
    path = tmp_path / "copy.toml"
    path.write_text(default_arm_text())
    copy = load_arm(path)
    assert copy.source != paper_arm.source and is_paper_arm(copy)
    assert not is_paper_arm(paper_arm.with_tip_mass(0.1))
    assert not is_paper_arm(default_arm().with_elevation_deg(31.0))


def test_init_leaves_the_paper_arms_assumed_drive_values_to_derive(tmp_path):
    """The new user's path: init, edit beam, section and tip, run; no paper limit stays silently."""
    path = tmp_path / "mine.toml"
    assert main(["init", str(path)]) == 0
    text = path.read_text()
    for old, new in [("length = 4.2 ", "length = 6.0 "), ("youngs_modulus = 27e9", "youngs_modulus = 70e9"),
                     ("density = 2700.0", "density = 1600.0"), ("width = 0.030", "width = 0.035"),
                     ("height = 0.020", "height = 0.050"), ("wall = 0.002", "wall = 0.0025"),
                     ("mass = 0.0 ", "mass = 1.5 "), ("elevation_deg = 30.0", "elevation_deg = 40.0")]:
        text = _edit(old, new, text)
    path.write_text(text)
    arm = load_arm(path)
    assert {f for f, _, _ in arm.assumed} >= {"actuator.torque_limit", "cylinder.stiffness", "cylinder.damping"}
    assert arm.actuator.torque_limit == pytest.approx(ACTUATOR_LIMIT_FRACTION * holding_torque_estimate(arm))
    assert arm.actuator.torque_limit > 100.0  # not the paper arm's 40 N m on a 190 N m arm
