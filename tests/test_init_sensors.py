"""``flexarm init --sensors PRESET``: the arm file with a sensor preset's values, each with its source."""

import dataclasses

import pytest

from flexarm.arm import example_arm_text, parse_arm
from flexarm.cli import main
from flexarm.cli.init import with_sensor_preset
from flexarm.plant.sensors import PRESET_SOURCES, PRESETS, sensors_from_arm


@pytest.mark.parametrize("example", ["paper", "cylinder"])
@pytest.mark.parametrize("name", ["static", "dynamic"])
def test_the_written_file_reads_back_as_the_preset_with_a_source_for_each_value(example, name):
    text = with_sensor_preset(example_arm_text(example), name)
    arm = parse_arm(text)
    got, want = sensors_from_arm(arm), PRESETS[name]
    for f in dataclasses.fields(want):
        if f.name != "rate" or want.rate is not None:
            assert getattr(got, f.name) == pytest.approx(getattr(want, f.name), rel=1e-12), f.name
    assert arm.sensors.rate == parse_arm(example_arm_text(example)).sensors.rate      # the loop's rate kept
    table = text.split("[sensors]", 1)[1].split("\n[", 1)[0]
    for field in PRESET_SOURCES[name]:
        key = {"rate": "output_rate", "quantisation": "quantisation_deg", "gyro_noise": "gyro_noise_deg",
               "gyro_bias": "gyro_bias_deg", "gyro_walk": "gyro_walk_deg"}.get(field, field)
        (line,) = [ln for ln in table.splitlines() if ln.startswith(key + " =")]
        assert line.split("#", 1)[1].strip() == PRESET_SOURCES[name][field]
    assert ("dropout_rate" in table) == ("dropout_rate" in example_arm_text(example))  # comments kept


def test_every_value_a_preset_sets_has_its_source():
    """A preset value off the ideal sensor's (what the preset is made of) without a recorded source fails."""
    ideal = PRESETS["ideal"]
    for name, s in PRESETS.items():
        if name == "ideal":
            continue
        for f in dataclasses.fields(s):
            if f.name not in ("kind", "seed", "misalignment") and getattr(s, f.name) != getattr(ideal, f.name) \
                    and getattr(s, f.name) != 0.0:
                assert f.name in PRESET_SOURCES[name], (name, f.name)


def test_an_unknown_preset_is_one_line_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "arm.toml"
    assert main(["init", str(out), "--sensors", "imu9"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["flexarm init: error: --sensors = 'imu9': expected one of " + ", ".join(PRESETS)]
    assert not out.exists()
    assert main(["init", str(out), "--sensors", "dynamic", "--example", "chassis"]) == 0
    assert sensors_from_arm(parse_arm(out.read_text())).kind == "dynamic"
