"""How one run of the sampled loop is made: :class:`SimOptions`, checked when it is built.

:func:`flexarm.sim.simulate` takes what is simulated (the plant, the controller, the duration, the
impact or force, the initial state, a planned move) as its arguments and everything else about the
run here; :func:`flexarm.experiments.run_case` passes the same object through.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..arm import ActuatorSpec
from ..errors import ConfigError
from ..plant import checked_actuator
from ..plant.sensor_faults import SensorFaults
from ..plant.sensors import Sensors

__all__ = ["SimOptions", "METHODS"]

#: The loops :func:`flexarm.sim.simulate` can run: compiled (numba) or the Python reference.
METHODS = ("compiled", "reference")


@dataclass(frozen=True)
class SimOptions:
    """The settings of one run (every field checked here, once).

    Attributes
    ----------
    dt : float or None
        Sample period [s]; None: the controller's, else the arm's sensor period (a discretised
        plant passed to ``simulate``: its own).
    actuator : flexarm.arm.ActuatorSpec or None
        Torque limit and lag; None: the arm file's.
    sensors : flexarm.plant.Sensors or None
        None: the arm file's.
    sensor_faults : flexarm.plant.sensor_faults.SensorFaults or None
        Faults injected into the readings; None: the arm file's ``[sensors]`` fault options.
    divergence_angle : float
        A tilt-angle deviation beyond this [rad] (or a non-finite value) ends the run as diverged.
    method : str
        ``"compiled"`` (numba) or ``"reference"`` (Python, calls ``controller.step``).
    raise_on_divergence : bool
        Raise :class:`flexarm.errors.DivergenceError` instead of flagging the result.
    name : str or None
        The controller's name in the result (None: its class name, or the case's in ``run_case``).
    impact_position_check : bool
        Refuse an impact whose position is not the test arm's force position.
    hold_drive : bool
        With an electric cylinder (root ``"drive"``): hold its nut still whatever the command and
        the load (the motor locked, as a brake would).
    """

    dt: float | None = None
    actuator: ActuatorSpec | None = None
    sensors: Sensors | None = None
    sensor_faults: SensorFaults | None = None
    divergence_angle: float = math.radians(45.0)
    method: str = "compiled"
    raise_on_divergence: bool = False
    name: str | None = None
    impact_position_check: bool = True
    hold_drive: bool = False

    def __post_init__(self):
        if self.dt is not None:
            if isinstance(self.dt, bool) or not isinstance(self.dt, (int, float)) or not (
                    math.isfinite(self.dt) and self.dt > 0.0):
                raise ConfigError("dt", self.dt, "a sample period > 0 s (or None)")
            object.__setattr__(self, "dt", float(self.dt))
        if self.actuator is not None:
            checked_actuator(self.actuator)
        if self.sensors is not None and not isinstance(self.sensors, Sensors):
            raise ConfigError("sensors", type(self.sensors).__name__, "a flexarm.plant.Sensors")
        if self.sensor_faults is not None and not isinstance(self.sensor_faults, SensorFaults):
            raise ConfigError("sensor_faults", type(self.sensor_faults).__name__,
                              "a SensorFaults (flexarm.plant.sensor_faults)")
        if not (isinstance(self.divergence_angle, (int, float)) and self.divergence_angle > 0.0):
            raise ConfigError("divergence_angle", self.divergence_angle, "an angle > 0 rad")
        if self.method not in METHODS:
            raise ConfigError("method", self.method, 'one of "compiled", "reference"')
        if self.name is not None and not isinstance(self.name, str):
            raise ConfigError("name", self.name, "a name (str) or None")
        for flag in ("raise_on_divergence", "impact_position_check", "hold_drive"):
            if not isinstance(getattr(self, flag), bool):
                raise ConfigError(flag, getattr(self, flag), "True or False")
