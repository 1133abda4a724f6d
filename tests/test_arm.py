"""The arm file: defaults, SI conversion, and one clear error per kind of bad input."""

import dataclasses
import math
import re

import pytest

from flexarm.arm import default_arm, default_arm_text, load_arm, parse_arm
from flexarm.errors import ConfigError


def _edit(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def test_default_is_the_paper_arm(paper_arm):
    assert paper_arm.root.length + paper_arm.beam.length == pytest.approx(4.9)
    assert paper_arm.beam.youngs_modulus == 27e9
    assert paper_arm.elevation == pytest.approx(math.radians(30.0))
    assert paper_arm.root.centroid == pytest.approx(0.35)
    assert paper_arm.root.inertia == pytest.approx(5.0 * 0.7**2 / 12)
    assert paper_arm.sensors.rate == 1000.0


def test_every_assumption_is_marked():
    text = default_arm_text()
    for key in ("elevation_deg", "mass = 5.0", "density"):
        line = next(l for l in text.splitlines() if l.strip().startswith(key))
        assert "ASSUMED" in line, line


def test_file_roundtrip(tmp_path):
    path = tmp_path / "arm.toml"
    path.write_text(_edit(default_arm_text(), "elevation_deg = 30.0", "elevation_deg = 45.0"))
    arm = load_arm(path)
    assert arm.elevation_deg == pytest.approx(45.0)
    assert arm.source == str(path)


def test_custom_section():
    text = _edit(default_arm_text(), 'shape = "rect_tube"', 'shape = "custom"')
    text = re.sub(r"width = .*\n|height = .*\n|wall = .*\n", "", text)
    text = _edit(text, 'shape = "custom"', 'shape = "custom"\narea = 1.84e-4\nsecond_moment = 1.1125e-8')
    arm = parse_arm(text)
    assert arm.beam.section.area == 1.84e-4
    assert arm.beam.EI == pytest.approx(27e9 * 1.1125e-8)


BAD = [
    ("length = 4.2 ", "lenght = 4.2 ", r"beam\.lenght = 4\.2: expected one of the keys .*unknown key"),
    ("length = 4.2 ", "", r"beam\.length = None: expected a value \(the key is missing\)"),
    ("length = 4.2 ", "length = -4.2 ", r"beam\.length = -4\.2: expected a number > 0"),
    ("length = 0.7 ", "length = 0.0 ", r"root\.length = 0\.0: expected a number > 0"),
    ("wall = 0.002", "wall = 0.010", r"beam\.section\.wall = 0\.01: expected a wall < 0\.01 m"),
    ("density = 2700.0", 'density = "heavy"', r"beam\.density = 'heavy': expected a finite number"),
    ("elevation_deg = 30.0", "elevation_deg = 95.0", r"arm\.elevation_deg = 95\.0: expected a number in \[-90, 90\]"),
    ("elevation_deg = 30.0", "elevation_deg = -91", r"arm\.elevation_deg = -91: expected a number in \[-90, 90\]"),
    ('shape = "rect_tube"', 'shape = "round"', r"beam\.section\.shape = 'round': expected one of"),
    ("[tip]", "[tipp]", r"\[tipp\] = .*unknown table"),
    ("mass = 0.0 ", "mass = -1.0 ", r"tip\.mass = -1\.0: expected a number >= 0"),
    ("modal_ratio = 0.0033", "modal_ratio = 1.5", r"damping\.modal_ratio = 1\.5: expected a damping ratio"),
    ("elements = 20", "elements = 2.5", r"beam\.elements = 2\.5: expected a whole number"),
    ("youngs_modulus = 27e9", "youngs_modulus = true", r"beam\.youngs_modulus = True: expected a finite number"),
    ("rate = 1000.0", "rate = 0", r"sensors\.rate = 0: expected a number in \[10, 100000\]"),
    ("delay = 0.0", "delay = 1000.0", r"sensors\.delay = 1000\.0: expected a number in \[0, 1\]"),
    ("noise_deg = 0.0", "noise_deg = 1e9", r"sensors\.noise_deg = 1000000000\.0: expected a number in \[0, 10\]"),
    ("elevation_deg = 30.0", "elevation_deg = 30.0 = 1", r"valid TOML"),
]


@pytest.mark.parametrize("old,new,message", BAD)
def test_bad_input_names_field_value_and_expectation(old, new, message):
    text = _edit(default_arm_text(), old, new)
    with pytest.raises(ConfigError, match=message):
        parse_arm(text)


def test_missing_table():
    text = default_arm_text().replace("[root]", "[rooot]")
    with pytest.raises(ConfigError, match=r"\[rooot\]"):
        parse_arm(text)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match=r"arm file = .*nope\.toml.*expected an existing file"):
        load_arm(tmp_path / "nope.toml")


def test_variants_are_validated(paper_arm):
    assert paper_arm.with_tip_mass(0.5).tip_mass == 0.5
    with pytest.raises(ConfigError, match="tip.mass"):
        paper_arm.with_tip_mass(-1)
    with pytest.raises(ConfigError, match="elevation_deg"):
        paper_arm.with_elevation_deg(120)


def test_frozen(paper_arm):
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper_arm.elevation = 0.0  # type: ignore[misc]
    assert default_arm() == default_arm()
