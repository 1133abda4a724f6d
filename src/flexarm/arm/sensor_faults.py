"""The sensor faults an arm file's ``[sensors]`` asks a simulation to inject: :class:`SensorFaultSpec`.

The spec only (the fields, their defaults and their check, in SI); the plan drawn from it and its
injection into the readings are :mod:`flexarm.plant.sensor_faults`'s.  The arm file's keys are the
fields' names, in ``[sensors]`` (``dropout_rate = 2.0``, ...); inside, ``ArmSpec.sensors.faults``.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields

from ..errors import ConfigError

__all__ = ["SensorFaultSpec", "FAULT_KEYS"]


@dataclass(frozen=True)
class SensorFaultSpec:
    """The faults to inject into the three tilt readings (:mod:`flexarm.plant.sensor_faults`); checked once.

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
        Window of the random faults [s] (``faults_until = 0``: to the end of the run).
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
        for name in ("dropout_rate", "dropout_burst", "nan_frame_rate", "stuck_at", "stuck_for", "faults_from",
                     "faults_until"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not (math.isfinite(v) and v >= 0.0):
                raise ConfigError(f"sensors.{name}", v, "a finite number >= 0")
        s = self.stuck_sensor
        if isinstance(s, bool) or not isinstance(s, numbers.Integral) or not 0 <= s <= 3:
            raise ConfigError("sensors.stuck_sensor", s, "0 (none) or the stuck sensor 1, 2, 3 (rod 1, A2, tip)")

    @property
    def none(self) -> bool:
        """No fault at all."""
        return self.dropout_rate == 0.0 and self.nan_frame_rate == 0.0 and self.stuck_sensor == 0


#: The ``[sensors]`` keys of the faults (the fields of :class:`SensorFaultSpec`, in order).
FAULT_KEYS = tuple(f.name for f in fields(SensorFaultSpec))
