"""``flexarm init [PATH] [--example NAME] [--sensors PRESET]``: write the built-in arm file (or a packaged
example) for the user to copy and edit, optionally with a sensor preset's values, each with its source."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..arm import EXAMPLES, example_arm_text, arm_template_text
from ..errors import ConfigError
from ._common import path_argument, write_text_atomic


def register(sub) -> None:
    p = sub.add_parser("init", help="write an arm file to edit (the paper arm's, its drive values left to be derived) to PATH "
                                      "(or standard output)")
    p.add_argument("path", nargs="?", default=None, type=path_argument, help="file to write (refuses to overwrite without --force)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.add_argument("--example", choices=EXAMPLES, default=None,
                   help="a packaged example instead of the paper arm: " + ", ".join(EXAMPLES.values()))
    p.add_argument("--sensors", default=None, metavar="PRESET",
                   help="write the [sensors] table of a preset (static, dynamic, raw; docs/sensors.md), each value with "
                        "its source or ASSUMED")
    p.set_defaults(run=run)


def with_sensor_preset(text: str, name: str) -> str:
    """``text`` (an arm file) with its ``[sensors]`` values those of the preset ``name``, each value the
    preset sets followed by its source (:data:`flexarm.plant.sensors.PRESET_SOURCES`); its other
    lines (the loop rate, the comments, the fault keys) as they were."""
    from ..arm import parse_arm
    from ..identify.armfile import sensors_table_lines
    from ..plant.sensors import PRESET_SOURCES, arm_with_sensors, preset

    preset(name)                                              # an unknown name: one line naming the presets
    sources = PRESET_SOURCES.get(name, {})
    spec = arm_with_sensors(parse_arm(text), name).sensors
    new = dict(line.split(" = ", 1) for line in sensors_table_lines(spec))
    del new["rate"]                                            # the loop's rate stays the file's
    field = {"output_rate": "rate", "noise_deg": "noise", "quantisation_deg": "quantisation",
             "gyro_noise_deg": "gyro_noise", "gyro_bias_deg": "gyro_bias", "gyro_walk_deg": "gyro_walk",
             "gyro_resolution_deg": "gyro_resolution",
             "misalignment_deg": "misalignment"}

    def line(key, comment=""):
        note = sources.get(field.get(key, key))
        note = f"# {note}" if note else comment
        text = f"{key} = {new[key]}"
        return f"{text:<29} {note}" if note else text

    out, table, last, done = [], "", None, set()
    for raw in text.splitlines():
        stripped = raw.strip()
        if stripped.startswith("["):
            table = stripped.split("]")[0].strip("[")
            if table == "sensors":
                out += [raw, f"# the {name} preset (flexarm init --sensors {name}): each value with its source"]
                last = len(out)
                continue
        key = stripped.split("=")[0].strip() if "=" in stripped and not stripped.startswith("#") else None
        if table == "sensors" and key in new:
            out.append(line(key, "#" + raw.split("#", 1)[1] if "#" in raw else ""))
            done.add(key)
        else:
            out.append(raw)
        if table == "sensors" and key is not None:
            last = len(out)
    out[last:last] = [line(k) for k in new if k not in done]
    return "\n".join(out) + "\n"


def run(args: argparse.Namespace) -> int:
    text = arm_template_text() if args.example is None else example_arm_text(args.example)
    if args.sensors is not None:
        text = with_sensor_preset(text, args.sensors)
    if args.path is None:
        sys.stdout.write(text)
        return 0
    path = Path(args.path)
    if path.exists() and not args.force:
        raise ConfigError("path", str(path), "a file that does not exist yet (or pass --force)")
    write_text_atomic("path", path, text)
    print(f"wrote {path}", file=sys.stderr)
    return 0
