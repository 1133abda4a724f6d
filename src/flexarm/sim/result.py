"""The record of one simulation: time, every signal by name with its unit, and how it ended."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["SimulationResult", "SIGNAL_UNITS", "RAW_SIGNALS", "measured_signals"]

SIGNAL_UNITS = {
    "theta1": "rad",          # absolute elevation of rod 1 (true)
    "theta_A2": "rad",        # absolute elevation at tilt sensor 2 (true)
    "theta_tip": "rad",       # absolute elevation at the tip (true)
    "dtheta1": "rad",         # deviations of the three from the static state (dtheta1: the root angle)
    "dtheta_A2": "rad",
    "dtheta_tip": "rad",
    "tip_deflection": "m",    # tip displacement normal to rod 1, deviation from static
    "meas1": "rad",           # the three sensor readings the controller saw
    "meas2": "rad",
    "meas3": "rad",
    "u_raw": "N m",           # controller output before its limit
    "u": "N m",               # controller command after its limit (torque increment)
    "torque": "N m",          # torque increment acting at O (actuator output, or cylinder when locked)
    "force": "N",             # impact force (mean over each sample)
    # with a cylinder drive or a rocking chassis (flexarm.plant.drive)
    "drive_force": "N",       # deviation of the cylinder's axial force from its static thrust
    "nut_travel": "m",        # deviation of the nut from its static place
    "nut_speed": "m/s",
    "chassis_angle": "rad",   # rotation of the chassis about O
    "cylinder_speed": "m/s",  # rate of the pin-to-pin length
    "duty": "-",              # the motor's PWM duty in [-1, 1]
    "screw_friction": "N",    # the screw's friction (and end-stop) force on the nut
    "current": "A",           # the motor current
    "nut_stuck": "-",         # 1 when the screw sticks (self-locking) or the nut is at an end
    "backlash_gap": "m",      # the screw's play open between the flanks (0: pushing flank, backlash: pulling)
    "opening": "-",           # hydraulic: the valve's command in [-1, 1]
    "flow_factor": "-",       # hydraulic: the flow's fall with the load pressure, sqrt(1 - p_L / p_s)
    "load_pressure": "Pa",    # hydraulic: the axial force over the piston area
    "sensor_status": "-",     # the controller's sensor-fault status word (flexarm.controllers.sensor_faults)
    # [sensors] kind = "raw": the nine readings instead of meas1..3 (per sensor its frame's specific force, its rate)
    **{f"meas_{name}{i}": unit for i in (1, 2, 3) for name, unit in (("fx", "m/s^2"), ("fy", "m/s^2"), ("rate", "rad/s"))},
}

#: The readings' signals of ``[sensors] kind = "raw"``, in the order of the readings.
RAW_SIGNALS = tuple(f"meas_{name}{i}" for i in (1, 2, 3) for name in ("fx", "fy", "rate"))


def measured_signals(MEAS: np.ndarray) -> dict:
    """The readings' signals: ``meas1..3`` [rad] for the tilt kinds, or for ``raw``
    ``meas_fx1, meas_fy1, meas_rate1, ...`` [m/s^2, rad/s] (:data:`RAW_SIGNALS`)."""
    if MEAS.shape[1] == 3:
        return {"meas1": MEAS[:, 0], "meas2": MEAS[:, 1], "meas3": MEAS[:, 2]}
    return {name: MEAS[:, i] for i, name in enumerate(RAW_SIGNALS)}



@dataclass(frozen=True, eq=False)
class SimulationResult:
    """One closed-loop run.

    Attributes
    ----------
    t : numpy.ndarray
        Sample times [s], ``t[k] = k dt``.
    signals : dict of str to numpy.ndarray
        Every signal by name (see :data:`SIGNAL_UNITS`), sampled at ``t``; NaN after a divergence.
    units : dict of str to str
    dt : float
        Sample period [s].
    controller : str
        Name of the controller (``"none"`` when open loop).
    root : str
        Root condition of the plant (``"torque"`` or ``"locked"``).
    holding_torque : float
        Static torque ``tau_s`` [N m].
    static_angles : numpy.ndarray
        Static absolute elevations at the three sensors [rad].
    u_limit : float
        The limit the command saw (the tighter of controller and actuator) [N m]; inf for none.
    diverged : bool
    diverged_time : float
        Time of the first sample beyond the divergence bound [s]; NaN when the run did not diverge.
    diverged_signal : str or None
    method : str
        ``"compiled"`` or ``"reference"``.
    info : dict
        Anything else about the run (impact, sensor and actuator settings).
    """

    t: np.ndarray
    signals: dict
    units: dict
    dt: float
    controller: str
    root: str
    holding_torque: float
    static_angles: np.ndarray
    u_limit: float = np.inf
    diverged: bool = False
    diverged_time: float = float("nan")
    diverged_signal: str | None = None
    method: str = "compiled"
    info: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.signals[name]

    @property
    def duration(self) -> float:
        """Simulated time [s]."""
        return float(self.t[-1])

    def to_csv(self, path: str | Path, every: int = 1, degrees: bool = True) -> None:
        """Write the time series to ``path``; angles in degrees when ``degrees`` (column names say so)."""
        names = list(self.signals)
        header = ["t [s]"]
        columns = [self.t[::every]]
        for name in names:
            unit = self.units.get(name, "")
            values = self.signals[name][::every]
            if degrees and unit == "rad":
                values, unit = np.degrees(values), "deg"
            header.append(f"{name} [{unit}]")
            columns.append(values)
        with open(path, "w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            writer.writerow(header)
            for row in np.column_stack(columns):
                writer.writerow([f"{v:.9g}" for v in row])
