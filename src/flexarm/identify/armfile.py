"""An arm as the text of an arm file: every public key, so that :func:`flexarm.load_arm` reads back the same arm.

The arm module reads files but does not write them; the calibrated arm of ``flexarm identify
--write`` is written here.  Numbers are written with ``repr`` (they read back bit for bit), angles
in degrees as the file format has them.
"""

from __future__ import annotations

import math

from ..arm import ArmSpec

__all__ = ["arm_file_text", "sensors_table_lines"]


def _num(value: float) -> str:
    v = float(value)
    return repr(v) if v != int(v) or abs(v) >= 1e16 else f"{v:.1f}"


def _deg(angle: float) -> str:
    """An angle [rad] in degrees, as short as reads back to the same radians."""
    deg = math.degrees(angle)
    short = round(deg, 9)
    return _num(short if math.radians(short) == angle else deg)


def arm_file_text(arm: ArmSpec, comments: tuple[str, ...] = ()) -> str:
    """The TOML text of ``arm`` with ``comments`` (one line each) at the top.

    Parameters
    ----------
    arm : ArmSpec
    comments : tuple of str
        Lines written as ``# ...`` before the tables.
    """
    sec = arm.beam.section
    lines = [f"# {c}" for c in comments]
    lines += ["", "[arm]", f"elevation_deg = {_deg(arm.elevation)}", f"gravity = {_num(arm.gravity)}",
              "", "[root]", f"length = {_num(arm.root.length)}", f"mass = {_num(arm.root.mass)}",
              f"centroid = {_num(arm.root.centroid)}", f"inertia = {_num(arm.root.inertia)}",
              "", "[beam]", f"length = {_num(arm.beam.length)}", f"youngs_modulus = {_num(arm.beam.youngs_modulus)}",
              f"density = {_num(arm.beam.density)}", f"elements = {arm.beam.elements}",
              "", "[beam.section]", f'shape = "{sec.shape}"']
    if sec.shape == "rect_tube":
        lines += [f"width = {_num(sec.width)}", f"height = {_num(sec.height)}", f"wall = {_num(sec.wall)}"]
    else:
        lines += [f"area = {_num(sec.area)}", f"second_moment = {_num(sec.second_moment)}"]
    s = arm.sensors
    imp = arm.impact
    lines += ["", "[tip]", f"mass = {_num(arm.tip_mass)}",
              "", "[damping]", f'model = "{arm.damping_model}"', f"modal_ratio = {_num(arm.modal_damping)}"]
    if arm.damping_coefficient is not None:
        lines.append(f"coefficient = {_num(arm.damping_coefficient)}")
    if not arm.drive.is_cylinder:       # a cylinder's locked spring is derived from its drive
        lines += ["", "[cylinder]", f"stiffness = {_num(arm.cylinder.stiffness)}",
                  f"damping = {_num(arm.cylinder.damping)}"]
    lines += ["", "[actuator]", f"torque_limit = {_num(arm.actuator.torque_limit)}", f"lag = {_num(arm.actuator.lag)}",
              "", "[sensors]", *sensors_table_lines(s), *_fault_lines(s.faults), *_drive_lines(arm),
              "", "[impact]", f"position_fraction = {_num(imp.position_fraction)}", f"duration = {_num(imp.duration)}",
              f"tip_swing_deg = {_deg(imp.tip_swing)}"]
    if imp.peak_force is not None:
        lines.append(f"peak_force = {_num(imp.peak_force)}")
    return "\n".join(lines) + "\n"


def _value(v) -> str:
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_num(x) for x in v) + "]"
    return _num(v)


def _fault_lines(faults) -> list[str]:
    """The injected sensor faults off their defaults (``[sensors]`` keys)."""
    from dataclasses import fields

    return [f"{f.name} = {_value(getattr(faults, f.name))}" for f in fields(faults)
            if getattr(faults, f.name) != f.default]


def _drive_lines(arm: ArmSpec) -> list[str]:
    """The ``[drive]`` and ``[chassis]`` tables (none for a torque drive on a rigid chassis)."""
    from ..arm.drive import DRIVE_KEYS

    d, out = arm.drive, []
    if d.is_cylinder:
        out += ["", "[drive]", f'type = "{d.type}"', f"anchor = {_value(d.anchor)}", f"attach = {_num(d.attach)}",
                f"stroke = {_value(d.stroke)}", f"axial_stiffness = {_num(d.axial_stiffness)}",
                f"axial_damping = {_num(d.axial_damping)}"]
        out += [f"{k} = {_value(getattr(d, k))}" for k in DRIVE_KEYS[d.type] if getattr(d, k) is not None]
    c = arm.chassis
    if not c.rigid:
        out += ["", "[chassis]", f"stiffness = {_num(c.stiffness)}", f"damping = {_num(c.damping)}",
                f"inertia = {_num(c.inertia)}"]
    return out


def sensors_table_lines(s) -> list[str]:
    """The ``key = value`` lines of the ``[sensors]`` table of ``s`` (a SensorSpec), faults aside."""
    return [f"rate = {_num(s.rate)}", f"noise_deg = {_deg(s.noise)}", f"quantisation_deg = {_deg(s.quantisation)}",
            f"delay = {_num(s.delay)}", f"seed = {s.seed}", *(["polled = true"] if s.polled else []),
            *_sensor_kind_lines(s)]


def _sensor_kind_lines(s) -> list[str]:
    """The ``[sensors]`` keys of a non-ideal kind (nothing for the default ``ideal``)."""
    if getattr(s, "kind", "ideal") == "ideal":
        return []
    out = [f'kind = "{s.kind}"']
    for key, value, conv in (("output_rate", s.output_rate, _num), ("filter_hz", s.filter_hz, _num),
                             ("fusion_time", s.fusion_time, _num), ("accel_noise", s.accel_noise, _num),
                             ("gyro_noise_deg", s.gyro_noise, _deg), ("gyro_bias_deg", s.gyro_bias, _deg),
                             ("accel_gate", s.accel_gate, _num), ("accel_bias", s.accel_bias, _num),
                             ("accel_walk", s.accel_walk, _num), ("gyro_walk_deg", s.gyro_walk, _deg),
                             ("scale_error", s.scale_error, _num), ("cross_axis", s.cross_axis, _num),
                             ("accel_resolution", s.accel_resolution, _num),
                             ("gyro_resolution_deg", s.gyro_resolution, _deg),
                             ("accel_range", s.accel_range, _num)):
        if value is not None:
            out.append(f"{key} = {conv(value)}")

    if s.misalignment:
        out.append(f"misalignment_deg = {_deg(s.misalignment)}")
    return out
