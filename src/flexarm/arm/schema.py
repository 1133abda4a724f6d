"""The arm file's schema: each table's keys, required or defaulted, and the check of each value.

A key's rule is ``(required, default, check)`` (:data:`Rule`); ``check(field, value)`` returns the
checked value or raises :class:`~flexarm.errors.ConfigError` naming the field.  :data:`SCHEMA` holds
the arm's tables and, from :data:`DRIVE_SCHEMA`, the drive's and the chassis'.
"""

from __future__ import annotations

from dataclasses import fields
from math import degrees
from typing import Any, Callable

from ..errors import ConfigError
from .checks import DAMPING_MODELS, between, check_range, nonnegative, number, one_of, positive
from .drive import DRIVE_TYPES, DriveSpec
from .sensor_faults import FAULT_KEYS, FAULT_RULES, SensorFaultSpec
from .spec import ActuatorSpec, ArmSpec, BeamSpec, ImpactSpec, SensorSpec

# The defaults of the keys are the specs' (the one place defaults live), in the file's units.
_FAULTS = SensorFaultSpec()
_SENSORS = SensorSpec()
_IMPACT = ImpactSpec()
_ARM = {f.name: f.default for f in fields(ArmSpec)}
_BEAM = {f.name: f.default for f in fields(BeamSpec)}
_ACTUATOR = {f.name: f.default for f in fields(ActuatorSpec)}

# A key's rule: (required, default, check).  ``check(field, value)`` returns the SI value.
Rule = tuple[bool, Any, Callable[[str, Any], Any]]


def _elevation(name: str, value: Any) -> float:
    return check_range(name, value, -90.0, 90.0)


def _fraction_open(name: str, value: Any) -> float:
    v = number(name, value)
    if not 0.0 < v <= 1.0:
        raise ConfigError(name, value, "a fraction in (0, 1]")
    return v


def _damping_ratio(name: str, value: Any) -> float:
    v = number(name, value)
    if not 0.0 <= v < 1.0:
        raise ConfigError(name, value, "a damping ratio in [0, 1)")
    return v


#: The most Hermite elements a beam may have: the test arm's cost grows steeply with them (measured,
#: ``flexarm simulate --duration 100`` CPU on the paper arm: 1.8 s at 20 elements, 1.9 s at 60, 26 s at 120).
MAX_ELEMENTS = 60


def _elements(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 2 <= value <= MAX_ELEMENTS:
        raise ConfigError(name, value, f"a whole number of elements in [2, {MAX_ELEMENTS}]")
    return value


def _seed(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2**63:
        raise ConfigError(name, value, "a whole number in [0, 2^63)")
    return value


def _sensor_kind(name: str, value: Any) -> str:
    if value not in ("ideal", "static", "dynamic", "raw"):
        raise ConfigError(name, value, 'one of "ideal", "static", "dynamic", "raw"')
    return value


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ConfigError(name, value, "true or false")
    return value


def _shape(name: str, value: Any) -> str:
    if value not in ("rect_tube", "custom"):
        raise ConfigError(name, value, 'one of "rect_tube", "custom"')
    return value


SCHEMA: dict[str, dict[str, Rule]] = {
    "arm": {
        "elevation_deg": (True, None, _elevation),
        "gravity": (False, _ARM["gravity"], positive),
    },
    "root": {
        "length": (True, None, positive),
        "mass": (True, None, positive),
        "centroid": (False, None, positive),
        "inertia": (False, None, nonnegative),
    },
    "beam": {
        "length": (True, None, positive),
        "youngs_modulus": (True, None, positive),
        "density": (True, None, positive),
        "elements": (False, _BEAM["elements"], _elements),
    },
    "beam.section": {
        "shape": (True, None, _shape),
        "width": (False, None, positive),
        "height": (False, None, positive),
        "wall": (False, None, positive),
        "area": (False, None, positive),
        "second_moment": (False, None, positive),
    },
    "tip": {"mass": (False, _ARM["tip_mass"], nonnegative)},
    "damping": {
        "model": (False, _ARM["damping_model"], lambda name, value: one_of(name, value, DAMPING_MODELS)),
        "modal_ratio": (False, None, _damping_ratio),
        "coefficient": (False, None, nonnegative),
    },
    "cylinder": {
        "stiffness": (False, None, positive),
        "damping": (False, None, nonnegative),
    },
    "actuator": {
        "torque_limit": (False, None, positive),
        "max_torque": (False, None, positive),
        "lag": (False, _ACTUATOR["lag"], between(0.0, 10.0)),
    },
    "sensors": {
        "rate": (False, _SENSORS.rate, between(10.0, 1.0e5)),
        "noise_deg": (False, degrees(_SENSORS.noise), between(0.0, 10.0)),
        "quantisation_deg": (False, degrees(_SENSORS.quantisation), between(0.0, 10.0)),
        "delay": (False, _SENSORS.delay, between(0.0, 1.0)),
        "seed": (False, _SENSORS.seed, _seed),
        "kind": (False, "ideal", _sensor_kind),
        "output_rate": (False, None, between(0.1, 1.0e5)),
        "filter_hz": (False, None, between(0.01, 1.0e4)),
        "fusion_time": (False, None, between(1e-3, 100.0)),
        "accel_noise": (False, None, between(0.0, 1.0)),
        "gyro_noise_deg": (False, None, between(0.0, 10.0)),
        "gyro_bias_deg": (False, None, between(0.0, 100.0)),
        "misalignment_deg": (False, 0.0, between(-45.0, 45.0)),
        # injected sensor faults: the spec's defaults and checks (flexarm.arm.sensor_faults)
        **{key: (False, getattr(_FAULTS, key), FAULT_RULES[key]) for key in FAULT_KEYS},
        "accel_gate": (False, None, between(0.0, 10.0)),
        "accel_resolution": (False, None, between(0.0, 10.0)),
        "gyro_resolution_deg": (False, None, between(0.0, 100.0)),
        "accel_range": (False, None, between(0.0, 2000.0)),
        "polled": (False, False, _flag),
        "accel_bias": (False, None, between(0.0, 10.0)),
        "accel_walk": (False, None, between(0.0, 1.0)),
        "gyro_walk_deg": (False, None, between(0.0, 10.0)),
        "scale_error": (False, None, between(0.0, 0.5)),
        "cross_axis": (False, None, between(0.0, 0.5)),
    },
    "impact": {
        "position_fraction": (False, _IMPACT.position_fraction, _fraction_open),
        "duration": (False, _IMPACT.duration, between(1e-4, 1.0)),
        "tip_swing_deg": (False, degrees(_IMPACT.tip_swing), between(0.01, 45.0)),
        "peak_force": (False, None, positive),
    },
}
REQUIRED_TABLES = ("arm", "root", "beam", "beam.section")

SECTION_KEYS = {"rect_tube": ("width", "height", "wall"), "custom": ("area", "second_moment")}


def _drive_type(name: str, value: Any) -> str:
    if value not in DRIVE_TYPES:
        raise ConfigError(name, value, "one of " + ", ".join(f'"{t}"' for t in DRIVE_TYPES))
    return value


def _pair(name: str, value: Any) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise ConfigError(name, value, "two numbers [a, b]")
    return (number(f"{name}[0]", value[0]), number(f"{name}[1]", value[1]))


def _efficiency(name: str, value: Any) -> float:
    v = number(name, value)
    if not 0.05 <= v <= 0.98:
        raise ConfigError(name, value, "an efficiency in [0.05, 0.98]")
    return v


_DRIVE_DEFAULTS = DriveSpec()
DRIVE_SCHEMA: dict[str, dict[str, Rule]] = {
    "drive": {
        "type": (False, "torque", _drive_type),
        "anchor": (False, None, _pair),
        "attach": (False, None, positive),
        "stroke": (False, None, _pair),
        "no_load_speed": (False, _DRIVE_DEFAULTS.no_load_speed, positive),
        "stall_force": (False, _DRIVE_DEFAULTS.stall_force, positive),
        "efficiency": (False, _DRIVE_DEFAULTS.efficiency, _efficiency),
        "lead": (False, _DRIVE_DEFAULTS.lead, positive),
        "rotor_inertia": (False, _DRIVE_DEFAULTS.rotor_inertia, positive),
        "axial_stiffness": (False, _DRIVE_DEFAULTS.axial_stiffness, positive),
        "axial_damping": (False, _DRIVE_DEFAULTS.axial_damping, nonnegative),
        "voltage": (False, _DRIVE_DEFAULTS.voltage, positive),
        "stall_current": (False, _DRIVE_DEFAULTS.stall_current, positive),
        "rated_force": (False, None, positive),
        "duty_rating": (False, _DRIVE_DEFAULTS.duty_rating, _fraction_open),
        "backlash": (False, _DRIVE_DEFAULTS.backlash, between(0.0, 0.01)),
        "piston_area": (False, _DRIVE_DEFAULTS.piston_area, positive),
        "supply_pressure": (False, _DRIVE_DEFAULTS.supply_pressure, positive),
        "tank_pressure": (False, _DRIVE_DEFAULTS.tank_pressure, nonnegative),
        "flow_gain": (False, _DRIVE_DEFAULTS.flow_gain, positive),
        "valve_time_constant": (False, _DRIVE_DEFAULTS.valve_time_constant, between(1e-4, 1.0)),
        "deadband": (False, _DRIVE_DEFAULTS.deadband, between(0.0, 0.5)),
        "bulk_modulus": (False, _DRIVE_DEFAULTS.bulk_modulus, positive),
        "dead_volume": (False, _DRIVE_DEFAULTS.dead_volume, positive),
        "leakage": (False, _DRIVE_DEFAULTS.leakage, positive),
        "rod_area": (False, _DRIVE_DEFAULTS.rod_area, nonnegative),
    },
    "chassis": {
        "stiffness": (False, None, positive),
        "damping": (False, 0.0, nonnegative),
        "inertia": (False, None, positive),
    },
}

SCHEMA.update(DRIVE_SCHEMA)
