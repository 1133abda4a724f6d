"""The dimensions a sweep can vary: one entry each, naming its unit, its admissible range and how it
changes the arm.

A dimension's value is applied to the *test arm* of a sample (what the machine really is); the
controllers stay designed on the nominal arm.  Names follow the arm file where a key of it is set
directly (``sensors.delay``, ``impact.position_fraction``); relative changes say so in their name
(``youngs_modulus_pct``: percent change of E, ``damping_factor``: factor on the modal damping ratio).

Adding a dimension (a new sensor, drive or chassis parameter of the arm file) is one entry of
:data:`DIMENSIONS`: a :class:`Dimension` with its range and an ``apply(arm, value) -> arm``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

from ..arm import ArmSpec
from ..errors import ConfigError

__all__ = ["Dimension", "DIMENSIONS", "EXCLUSIVE", "dimension", "apply_values", "NOISE_SEED"]

#: The dimension that seeds a sample's sensor noise: drawn per sample unless the spec varies it.
NOISE_SEED = "sensors.seed"


@dataclass(frozen=True)
class Dimension:
    """One varied input.

    Attributes
    ----------
    name : str
        The spec's key (``[vary]``) and the results' column.
    unit : str
        For labels and the docs (``"kg"``, ``"deg"``, ``"%"``, ``"-"``).
    low, high : float
        The admissible closed range of a value (``-inf``/``inf`` for none).
    apply : callable
        ``apply(arm, value) -> ArmSpec``: the arm with this value.
    description : str
    low_open : bool
        ``low`` itself is not admissible (for example a percent change of -100 %).
    integer : bool
        The value is a whole number (a seed).
    """

    name: str
    unit: str
    low: float
    high: float
    apply: Callable[[ArmSpec, float], ArmSpec]
    description: str
    low_open: bool = False
    integer: bool = False

    def admits(self, value: float) -> bool:
        """``value`` lies in the admissible range."""
        if not math.isfinite(value):
            return False
        above = value > self.low if self.low_open else value >= self.low
        return above and value <= self.high

    @property
    def range_text(self) -> str:
        """The range as ``[low, high] unit`` (``(`` for an open low end)."""
        show = (lambda v: str(int(v))) if self.integer else (lambda v: f"{v:g}")
        lo = "(" if self.low_open else "["
        unit = "" if self.unit == "-" else f" {self.unit}"
        return f"{lo}{show(self.low)}, {show(self.high)}]{unit}"

    def check(self, field: str, value) -> float:
        """``value`` as a float (an int for an integer dimension), or :class:`ConfigError`."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(field, value, f"a number in {self.range_text}")
        if self.integer and not float(value).is_integer():
            raise ConfigError(field, value, f"a whole number in {self.range_text}")
        if not self.admits(float(value)):
            raise ConfigError(field, value, f"a value in {self.range_text} ({self.description})")
        return int(value) if self.integer else float(value)


def _percent(value: float) -> float:
    return 1.0 + value / 100.0


def _beam(arm: ArmSpec, **changes) -> ArmSpec:
    return replace(arm, beam=replace(arm.beam, **changes))


def _sensors(key: str, scale: float = 1.0, kind=float):
    return lambda arm, v: replace(arm, sensors=replace(arm.sensors, **{key: kind(v * scale)}))


def _sensor_faults(key: str, kind=float):
    return lambda arm, v: replace(arm, sensors=replace(arm.sensors, faults=replace(arm.sensors.faults,
                                                                                   **{key: kind(v)})))


def _impact(key: str, scale: float = 1.0):
    return lambda arm, v: replace(arm, impact=replace(arm.impact, **{key: v * scale}))


def _tip_swing(arm: ArmSpec, value: float) -> ArmSpec:
    # the swing sizes the force only when the file gives no peak force: varying it clears the file's
    return replace(arm, impact=replace(arm.impact, tip_swing=math.radians(value), peak_force=None))


def _damping(arm: ArmSpec, factor: float) -> ArmSpec:
    ratio = arm.modal_damping * factor
    if not ratio < 1.0:
        raise ConfigError("damping_factor", factor, f"a factor below {1.0 / arm.modal_damping:g} "
                                                    f"(the modal ratio {arm.modal_damping:g} times it < 1)")
    return replace(arm, modal_damping=ratio)


_INF = math.inf
_DEG = math.radians(1.0)

#: Every dimension a spec may vary, by name.
DIMENSIONS: dict[str, Dimension] = {d.name: d for d in (
    Dimension("tip_mass", "kg", 0.0, _INF, lambda a, v: a.with_tip_mass(v), "point mass at the tip"),
    Dimension("elevation_deg", "deg", -89.0, 89.0, lambda a, v: a.with_elevation_deg(v),
              "static elevation of the root segment"),
    Dimension("youngs_modulus_pct", "%", -100.0, 1000.0,
              lambda a, v: _beam(a, youngs_modulus=a.beam.youngs_modulus * _percent(v)),
              "change of the beam's Young's modulus", low_open=True),
    Dimension("density_pct", "%", -100.0, 1000.0, lambda a, v: _beam(a, density=a.beam.density * _percent(v)),
              "change of the beam's density", low_open=True),
    Dimension("damping_factor", "-", 0.0, 100.0, _damping, "factor on the modal damping ratio"),
    Dimension("sensors.delay", "s", 0.0, 1.0, _sensors("delay"), "tilt sensors' transport delay"),
    Dimension("sensors.rate", "Hz", 10.0, 1.0e5, _sensors("rate"),
              "tilt sensors' sample rate (the controller keeps its own; a slower sensor is held)"),
    Dimension("sensors.noise_deg", "deg", 0.0, 10.0, _sensors("noise", _DEG), "tilt sensors' white noise (sd)"),
    Dimension("sensors.quantisation_deg", "deg", 0.0, 10.0, _sensors("quantisation", _DEG),
              "tilt sensors' resolution"),
    Dimension(NOISE_SEED, "-", 0, 2**32 - 1, _sensors("seed", 1, int), "seed of the sensor noise", integer=True),
    Dimension("sensors.dropout_rate", "1/s", 0.0, 1.0e4, _sensor_faults("dropout_rate"),
              "sensor dropouts (NaN readings) started per second, per sensor"),
    Dimension("sensors.dropout_burst", "s", 0.0, 10.0, _sensor_faults("dropout_burst"), "length of each dropout"),
    Dimension("sensors.nan_frame_rate", "1/s", 0.0, 1.0e4, _sensor_faults("nan_frame_rate"),
              "whole NaN frames (all three sensors) per second"),
    Dimension("sensors.stuck_sensor", "-", 0, 3, _sensor_faults("stuck_sensor", int),
              "the sensor that sticks (1 rod 1, 2 A2, 3 tip; 0 none)", integer=True),
    Dimension("sensors.stuck_at", "s", 0.0, 1.0e6, _sensor_faults("stuck_at"), "when it sticks"),
    Dimension("sensors.stuck_for", "s", 0.0, 1.0e6, _sensor_faults("stuck_for"), "for how long (0: to the end)"),
    Dimension("sensors.faults_until", "s", 0.0, 1.0e6, _sensor_faults("faults_until"),
              "dropouts and NaN frames start before this time (0: to the end)"),
    Dimension("actuator.torque_limit", "N m", 0.0, _INF, lambda a, v: replace(a, actuator=replace(a.actuator,
              torque_limit=v)), "the drive's torque limit about the holding torque", low_open=True),
    Dimension("actuator.lag", "s", 0.0, 10.0, lambda a, v: replace(a, actuator=replace(a.actuator, lag=v)),
              "the drive's first-order torque lag"),
    Dimension("impact.position_fraction", "-", 0.0, 1.0, _impact("position_fraction"),
              "impact point as a fraction of the beam length from O'", low_open=True),
    Dimension("impact.tip_swing_deg", "deg", 0.01, 45.0, _tip_swing,
              "impact size: the tip swing it causes with the motor locked"),
    Dimension("impact.peak_force", "N", 0.0, _INF, _impact("peak_force"), "impact size: its peak force",
              low_open=True),
    Dimension("impact.duration", "s", 1e-4, 1.0, _impact("duration"), "length of the half-sine impact"),
)}

#: Pairs of dimensions that set the same thing and cannot be varied together.
EXCLUSIVE = (("impact.tip_swing_deg", "impact.peak_force"),)


def dimension(field: str, name: str) -> Dimension:
    """The dimension ``name``, or a :class:`ConfigError` naming ``field`` and the known names."""
    try:
        return DIMENSIONS[name]
    except KeyError:
        raise ConfigError(field, name, f"one of the dimensions {', '.join(DIMENSIONS)}") from None


def apply_values(arm: ArmSpec, values: dict) -> ArmSpec:
    """``arm`` with every ``{name: value}`` applied, in the order of :data:`DIMENSIONS` (so that the
    result does not depend on the order the spec lists them in)."""
    for name, dim in DIMENSIONS.items():
        if name in values:
            arm = dim.apply(arm, values[name])
    return arm
