"""The injected sensor faults' values are checked once, in :class:`flexarm.arm.SensorFaultSpec`: the arm
file's ``[sensors]`` gets the same checks and messages, and a fault window that ends before it starts
is refused."""

import pytest

from flexarm.arm import SensorFaultSpec, default_arm_text, parse_arm
from flexarm.cli import main
from flexarm.errors import ConfigError


def _arm_text(extra: str) -> str:
    text = default_arm_text().replace("seed = 0", "seed = 0\n" + extra, 1)
    assert extra in text
    return text


def _message(fn) -> str:
    with pytest.raises(ConfigError) as info:
        fn()
    return str(info.value)


@pytest.mark.parametrize("key,value,spec_value", [
    ("stuck_sensor", "5", 5),
    ("stuck_sensor", "1.5", 1.5),
    ("dropout_rate", "-1.0", -1.0),
    ("dropout_burst", "20.0", 20.0),
    ("faults_until", '"late"', "late"),
    ("stuck_at", "1" + "0" * 400, 10**400),   # an integer beyond the float range
])
def test_the_file_and_the_spec_refuse_a_bad_value_with_the_same_line(key, value, spec_value):
    from_file = _message(lambda: parse_arm(_arm_text(f"{key} = {value}")))
    from_spec = _message(lambda: SensorFaultSpec(**{key: spec_value}))
    assert from_file == from_spec and from_file.startswith(f"sensors.{key} = ")
    if key == "stuck_sensor":
        assert "0 (none) or the stuck sensor 1, 2, 3" in from_file


def test_a_fault_window_ending_before_it_starts_is_refused_naming_both_fields():
    msg = _message(lambda: SensorFaultSpec(dropout_rate=1.0, faults_from=5.0, faults_until=1.0))
    assert msg.startswith("sensors.faults_until = 1") and "sensors.faults_from = 5" in msg and "\n" not in msg
    assert "sensors.faults_from = 2" in _message(lambda: SensorFaultSpec(faults_from=2.0, faults_until=2.0))
    # faults_until = 0 is "to the end of the run", whatever faults_from is; a window after its start is fine
    assert SensorFaultSpec(dropout_rate=1.0, faults_from=5.0).faults_until == 0.0
    assert SensorFaultSpec(dropout_rate=1.0, faults_from=1.0, faults_until=5.0).faults_until == 5.0


def test_simulate_refuses_an_arm_file_with_a_reversed_fault_window(tmp_path, capsys):
    """On an arm that is not the paper's (another elevation, a shorter beam), the CLI prints one line
    naming both fields and exits 2, without simulating."""
    text = _arm_text("dropout_rate = 1.0\nfaults_from = 5.0\nfaults_until = 1.0")
    text = text.replace("elevation_deg = 30.0", "elevation_deg = 45.0", 1).replace("length = 4.2 ", "length = 3.6 ", 1)
    assert "elevation_deg = 45.0" in text and "length = 3.6 " in text
    arm = tmp_path / "arm.toml"
    arm.write_text(text)
    assert main(["simulate", str(arm), "--controller", "lqr", "--duration", "2"]) == 2
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "sensors.faults_until = 1" in lines[0] and "sensors.faults_from = 5" in lines[0]
    assert "Traceback" not in err and out == ""
