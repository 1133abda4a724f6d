"""The sensor faults an arm file's ``[sensors]`` asks a simulation to inject: :class:`SensorFaultSpec`.

The spec only (the fields, their defaults and their check, :data:`FAULT_RULES`, which the arm file's
schema uses too; in SI); the plan drawn from it and its injection into the readings are
:mod:`flexarm.plant.sensor_faults`'s.  The arm file's keys are the fields' names, in ``[sensors]``
(``dropout_rate = 2.0``, ...); inside, ``ArmSpec.sensors.faults``.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields
from typing import Any, Callable

from ..errors import ConfigError

__all__ = ["SensorFaultSpec", "FAULT_KEYS", "FAULT_RULES"]


def _at_most(high: float) -> Callable[[str, Any], float]:
    """The check of a rate or a time in [0, high]."""

    def check(name: str, value: Any) -> float:
        v = math.nan
        if not isinstance(value, bool) and isinstance(value, numbers.Real):
            try:
                v = float(value)
            except OverflowError:  # an integer beyond the float range
                v = math.inf
        if not (math.isfinite(v) and 0.0 <= v <= high):
            raise ConfigError(name, value, f"a number in [0, {high:g}]")
        return v

    return check


def _stuck_sensor(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not 0 <= value <= 3:
        raise ConfigError(name, value, "0 (none) or the stuck sensor 1, 2, 3 (rod 1, A2, tip)")
    return int(value)


#: The check of each field, ``check(name, value)`` (the arm file's ``[sensors]`` schema uses these):
#: rates [1/s] and times [s] >= 0 up to a bound, the stuck sensor 0..3.
FAULT_RULES: dict[str, Callable[[str, Any], Any]] = {
    "dropout_rate": _at_most(1.0e4),
    "dropout_burst": _at_most(10.0),
    "nan_frame_rate": _at_most(1.0e4),
    "stuck_sensor": _stuck_sensor,
    "stuck_at": _at_most(1.0e6),
    "stuck_for": _at_most(1.0e6),
    "faults_from": _at_most(1.0e6),
    "faults_until": _at_most(1.0e6),
}


@dataclass(frozen=True)
class SensorFaultSpec:
    """The faults to inject into the three tilt readings (:mod:`flexarm.plant.sensor_faults`); checked here only.

    Attributes
    ----------
    dropout_rate : float
        Dropouts (NaN readings) started per second, per sensor [1/s].
    dropout_burst : float
        Length of each dropout [s] (at least one sample).
    nan_frame_rate : float
        Whole NaN frames (all three sensors) per second [1/s].
    stuck_sensor : int
        The sensor that sticks: 1, 2, 3 (rod 1, A2, tip) or 0 for none.
    stuck_at : float
        When it sticks [s].
    stuck_for : float
        For how long [s] (0: to the end of the run).
    faults_from, faults_until : float
        Window of the random faults [s] (``faults_until = 0``: to the end of the run; otherwise
        after ``faults_from``).

    Raises
    ------
    ConfigError
        A field out of its :data:`FAULT_RULES` range, or ``faults_until`` set but not after ``faults_from``.
    """

    dropout_rate: float = 0.0
    dropout_burst: float = 0.0
    nan_frame_rate: float = 0.0
    stuck_sensor: int = 0
    stuck_at: float = 0.0
    stuck_for: float = 0.0
    faults_from: float = 0.0
    faults_until: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            FAULT_RULES[f.name](f"sensors.{f.name}", getattr(self, f.name))
        if self.faults_until > 0.0 and self.faults_until <= self.faults_from:
            raise ConfigError("sensors.faults_until", self.faults_until,
                              f"a time after sensors.faults_from = {self.faults_from:g} s, or 0 (to the end of the run)")

    @property
    def none(self) -> bool:
        """No fault at all."""
        return self.dropout_rate == 0.0 and self.nan_frame_rate == 0.0 and self.stuck_sensor == 0


#: The ``[sensors]`` keys of the faults (the fields of :class:`SensorFaultSpec`, in order).
FAULT_KEYS = tuple(f.name for f in fields(SensorFaultSpec))
