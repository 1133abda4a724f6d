"""The command columns of simulate / compare / tune are labelled in the drive's command unit."""

from pathlib import Path

import flexarm
from flexarm.arm.reading import load_arm
from flexarm.cli.simulate import command_unit, metric_headers

EXAMPLES = Path(flexarm.__file__).parent / "data" / "examples"


def test_torque_arm_commands_newton_metres():
    arm = flexarm.default_arm().with_tip_mass(0.3)
    assert command_unit(arm) == "N m"
    assert "peak u [N m]" in metric_headers(command_unit(arm))


def test_cylinders_command_duty_and_opening():
    hyd = load_arm(EXAMPLES / "hydraulic.toml")
    ele = load_arm(EXAMPLES / "cylinder.toml")
    assert command_unit(hyd, ["drive"]) == "opening"
    assert command_unit(ele, ["drive"]) == "duty"
    heads = metric_headers(command_unit(hyd, ["drive"]))
    assert "peak u [opening]" in heads and "RMS u [opening]" in heads
    assert not any("N m" in h for h in heads)
    # a cylinder arm whose runs hold the nut locked (a torque root) commands a torque
    assert command_unit(ele, ["locked"]) == "N m"
