"""From an arm file's text to a validated :class:`~flexarm.arm.spec.ArmSpec`.

:func:`parse_arm` and :func:`load_arm` read each table against the schema, check plausibility, fill
the derived defaults (recorded in ``ArmSpec.assumed``) and add the drive and the chassis;
:func:`default_arm` and :func:`example_arm` are the packaged arms.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from .derived import DERIVED_RULES, _derived_defaults
from .drive import DRIVE_KEYS, ChassisSpec, DriveSpec
from .files import default_arm_text, example_arm_text
from .sensor_faults import FAULT_KEYS, SensorFaultSpec
from .plausible import PLAUSIBLE, ZERO_OR_AT_LEAST, _check_elevation_unit, _check_plausible_arm, _plausible, check_drive
from .schema import REQUIRED_TABLES, SCHEMA, SECTION_KEYS
from .spec import (DEFAULT_MODAL_RATIO, ActuatorSpec, ArmSpec, BeamSpec, CylinderSpec, ImpactSpec, RootSpec, Section,
                   SensorSpec)
from .toml_input import parse_toml, read_toml


def _drive_and_chassis(arm: "ArmSpec", doc: dict, t: dict) -> "ArmSpec":
    """``arm`` with the file's ``[drive]`` and ``[chassis]`` (checked; a cylinder's locked spring
    ``[cylinder]`` derived from its axial stiffness and moment arm)."""
    dr = t["drive"]
    if dr["type"] == "torque":
        given = [k for k in dr if k != "type" and k in doc.get("drive", {})]
        if given:
            raise ConfigError(f"drive.{given[0]}", doc["drive"][given[0]], 'no such key for type = "torque"')
        drive = DriveSpec()
    else:
        for key in ("anchor", "stroke"):
            if dr[key] is None:
                raise ConfigError(f"drive.{key}", None, f'a value (required for type = "{dr["type"]}")')
        other = [k for t, keys in DRIVE_KEYS.items() if t != dr["type"] for k in keys]
        given = [k for k in other if k in doc.get("drive", {})]
        if given:
            raise ConfigError(f"drive.{given[0]}", doc["drive"][given[0]], f'no such key for type = "{dr["type"]}"')
        drive = DriveSpec(**dr)
    ch = t["chassis"]
    if "chassis" in doc:
        for key in ("stiffness", "inertia"):
            if ch[key] is None:
                raise ConfigError(f"chassis.{key}", None, "a value (required in a [chassis] table)")
        chassis = ChassisSpec(ch["stiffness"], ch["damping"], ch["inertia"])
    else:
        chassis = ChassisSpec()
    arm = replace(arm, drive=drive, chassis=chassis)
    check_drive(arm)
    if drive.is_cylinder:
        if "cylinder" in doc:
            raise ConfigError("[cylinder]", doc["cylinder"],
                              "no table with a cylinder drive (its locked spring comes from drive.axial_stiffness)")
        r = drive.moment_arm(arm.elevation, arm.root.length)
        k = drive.series_stiffness(drive.length(arm.elevation, arm.root.length))
        arm = replace(arm, cylinder=CylinderSpec(k * r * r, drive.axial_damping * r * r),
                      assumed=tuple(a for a in arm.assumed if not a[0].startswith("cylinder.")))
    return arm


def _table(doc: dict, path: str) -> dict:
    node: Any = doc
    for part in path.split("."):
        node = node.get(part) if isinstance(node, dict) else None
        if node is None:
            break
    if node is None:
        if path in REQUIRED_TABLES:
            raise ConfigError(f"[{path}]", None, "a table (it is required)")
        return {}
    if not isinstance(node, dict):
        raise ConfigError(f"[{path}]", node, "a table")
    return node


def _read_table(doc: dict, path: str) -> dict[str, Any]:
    rules = SCHEMA[path]
    table = _table(doc, path)
    subtables = {k for k in SCHEMA if k.startswith(path + ".")}
    for key in table:
        if f"{path}.{key}" in subtables:
            continue
        if key not in rules:
            raise ConfigError(f"{path}.{key}", table[key], f"one of the keys {', '.join(rules)} (unknown key"
                                                            f"{_key_hint(key, rules)})")
    out: dict[str, Any] = {}
    for key, (required, default, check) in rules.items():
        if key in table:
            out[key] = check(f"{path}.{key}", table[key])
        elif required:
            raise ConfigError(f"{path}.{key}", None, "a value (the key is missing)")
        else:
            out[key] = default
    return out


def _key_hint(key: str, rules: dict) -> str:
    import difflib

    if key.endswith("_rad") or key + "_deg" in rules:
        stem = key.removesuffix("_rad")
        if stem + "_deg" in rules:
            return f"; angles are in degrees in the arm file: {stem}_deg"
    close = difflib.get_close_matches(key, list(rules), n=1)
    return f"; did you mean {close[0]}?" if close else ""


def _build(doc: dict, source: str) -> ArmSpec:
    known = {k.split(".")[0] for k in SCHEMA}
    for key in doc:
        if key not in known:
            raise ConfigError(f"[{key}]", doc[key], f"one of the tables {', '.join(sorted(known))} (unknown table)")
    t = {path: _read_table(doc, path) for path in SCHEMA}
    for name in PLAUSIBLE:
        table_path, key = name.rsplit(".", 1)
        if table_path in t:
            _plausible(name, t[table_path].get(key))
    for name, least in ZERO_OR_AT_LEAST.items():
        table_path, key = name.rsplit(".", 1)
        value = t[table_path].get(key)
        if value is not None and 0.0 < value < least:
            raise ConfigError(name, value, f"0 (none) or at least {least:g}")
    _check_elevation_unit(t["arm"]["elevation_deg"])

    sec = t["beam.section"]
    shape = sec["shape"]
    for key in SECTION_KEYS[shape]:
        if sec[key] is None:
            raise ConfigError(f"beam.section.{key}", None, f'a value (required for shape = "{shape}")')
    for other in SECTION_KEYS["custom" if shape == "rect_tube" else "rect_tube"]:
        if sec[other] is not None:
            raise ConfigError(f"beam.section.{other}", sec[other], f'no such key for shape = "{shape}"')
    if shape == "rect_tube":
        thinnest = min(sec["width"], sec["height"])
        if not sec["wall"] < thinnest / 2.0:
            raise ConfigError("beam.section.wall", sec["wall"],
                              f"a wall < {thinnest / 2.0:g} m (half the smaller side), so that the tube has a hole")
        section = Section.rect_tube(sec["width"], sec["height"], sec["wall"])
    else:
        section = Section(sec["area"], sec["second_moment"])

    r = t["root"]
    centroid = r["centroid"] if r["centroid"] is not None else r["length"] / 2.0
    if not centroid <= r["length"]:
        raise ConfigError("root.centroid", centroid, f"a distance from O in (0, {r['length']:g}] m")
    inertia = r["inertia"] if r["inertia"] is not None else r["mass"] * r["length"] ** 2 / 12.0

    b = t["beam"]
    s = t["sensors"]
    imp = t["impact"]
    cyl = t["cylinder"]
    act = t["actuator"]
    dmp = t["damping"]
    if dmp["model"] == "modal" and dmp["coefficient"] is not None:
        raise ConfigError("damping.coefficient", dmp["coefficient"],
                          'no value with model = "modal" (its ratio is damping.modal_ratio)')
    root = RootSpec(r["length"], r["mass"], centroid, inertia)
    beam = BeamSpec(b["length"], b["youngs_modulus"], b["density"], section, b["elements"])
    elevation, gravity, tip_mass = math.radians(t["arm"]["elevation_deg"]), t["arm"]["gravity"], t["tip"]["mass"]
    _check_plausible_arm(root, beam, tip_mass, elevation, gravity)
    assumed, derived = [], _derived_defaults(root, beam, tip_mass, elevation, gravity, act, cyl)
    for name, (value, how) in derived.items():
        table_path, key = name.rsplit(".", 1)
        if t[table_path][key] is None:
            t[table_path][key] = value
            assumed.append((name, value, how))
    if t["damping"]["modal_ratio"] is None:
        t["damping"]["modal_ratio"] = DEFAULT_MODAL_RATIO
        assumed.append(("damping.modal_ratio", DEFAULT_MODAL_RATIO, DERIVED_RULES["damping.modal_ratio"]))
    arm = ArmSpec(
        elevation=elevation,
        gravity=gravity,
        root=root,
        beam=beam,
        tip_mass=tip_mass,
        modal_damping=t["damping"]["modal_ratio"],
        damping_model=dmp["model"],
        damping_coefficient=dmp["coefficient"],
        cylinder=CylinderSpec(cyl["stiffness"], cyl["damping"]),
        actuator=ActuatorSpec(act["torque_limit"], act["lag"]),
        sensors=SensorSpec(
            rate=s["rate"],
            noise=math.radians(s["noise_deg"]),
            quantisation=math.radians(s["quantisation_deg"]),
            delay=s["delay"],
            seed=s["seed"],
            kind=s["kind"],
            output_rate=s["output_rate"],
            filter_hz=s["filter_hz"],
            fusion_time=s["fusion_time"],
            accel_noise=s["accel_noise"],
            gyro_noise=None if s["gyro_noise_deg"] is None else math.radians(s["gyro_noise_deg"]),
            gyro_bias=None if s["gyro_bias_deg"] is None else math.radians(s["gyro_bias_deg"]),
            misalignment=math.radians(s["misalignment_deg"]),
            accel_gate=s["accel_gate"],
            accel_resolution=s["accel_resolution"],
            gyro_resolution=None if s["gyro_resolution_deg"] is None else math.radians(s["gyro_resolution_deg"]),
            accel_range=s["accel_range"],
            polled=s["polled"],
            accel_bias=s["accel_bias"],
            accel_walk=s["accel_walk"],
            gyro_walk=None if s["gyro_walk_deg"] is None else math.radians(s["gyro_walk_deg"]),
            scale_error=s["scale_error"],
            cross_axis=s["cross_axis"],
            faults=SensorFaultSpec(**{k: s[k] for k in FAULT_KEYS}),
        ),
        impact=ImpactSpec(imp["position_fraction"], imp["duration"], math.radians(imp["tip_swing_deg"]),
                          imp["peak_force"]),
        source=source,
        assumed=tuple(assumed),
    )
    return _drive_and_chassis(arm, doc, t)


def example_arm(name: str) -> ArmSpec:
    """The packaged example arm ``name`` (:data:`EXAMPLES`)."""
    return parse_arm(example_arm_text(name), source=f"<example {name}>")


def parse_arm(text: str, source: str = "<string>") -> ArmSpec:
    """Validate the text of an arm file into an :class:`ArmSpec`.

    Raises
    ------
    ConfigError
        On a TOML syntax error, an unknown or missing key, a wrong type, a value out of range or
        implausible (naming the likely unit slip), or an input beyond the bounds of :func:`parse_toml`.
    """
    return _build(parse_toml(text, source, "<file>", "arm file"), source)


def load_arm(path: str | Path | None = None) -> ArmSpec:
    """Load an arm file; ``None`` gives the built-in paper arm.

    Parameters
    ----------
    path : str or Path or None
        TOML arm description.

    Returns
    -------
    ArmSpec
    """
    if path is None:
        return default_arm()
    return _build(read_toml(path, "arm file"), str(path))


def default_arm() -> ArmSpec:
    """The built-in paper arm."""
    return parse_arm(default_arm_text(), source="<built-in paper arm>")
