"""Metrics of one impact run, as the paper reports them (Sec. 6.2).

All on the tip-angle deviation ``dtheta_tip`` from the static state, in degrees at the edge:

- ``peak_tip_deg``: ``max |dtheta_tip|``;
- ``settle_3deg_s`` / ``settle_1deg_s``: the time after which ``|dtheta_tip|`` stays below 3 / 1 deg
  (:func:`flexarm.signals.settling_time`; ``inf`` when it is still beyond at the end, when it has
  been inside the band at the end for less than :data:`HOLD_FRACTION` (5 %) of the run or for less
  than an earlier stay inside that ended in a new excursion, or the run diverged);
- ``peak_command`` / ``rms_command``: of the controller's limited command ``u`` [N m];
- ``saturated_fraction``: share of samples with ``|u|`` at the limit;
- ``root_excursion_deg``: ``max |dtheta1|``, the excursion of the root angle (rod 1);
- ``peak_torque``: ``max |torque|`` at O (the cylinder's reaction when the motor is locked) [N m];
- ``sensor_faults`` / ``safe_mode_s``: samples in which the controller's sensor-fault guard rejected a
  reading (or found a sensor stuck), and the time it spent in safe mode (the safe command)
  (:mod:`flexarm.controllers.sensor_faults`; 0 without faults);
- ``stable``: the run did not diverge and its tip vibration is not growing: the RMS tip deviation
  over the last tenth of the run is below 0.05 deg or at most 1.05 times the RMS over the tenth
  before (RMS rather than peak, so that sensor noise alone does not read as growth).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..signals import settling_time

__all__ = ["RunMetrics", "settling_time", "run_metrics", "sensor_error_deg", "HOLD_FRACTION"]

#: Share of the run the tip must stay inside a band at the end for the run to have settled into it [-]
#: (a run that re-enters the band just before its end is "not settled", on every plant).
HOLD_FRACTION = 0.05


@dataclass(frozen=True)
class RunMetrics:
    """See the module text; angles [deg], times [s], torques [N m]."""

    stable: bool
    diverged: bool
    diverged_time_s: float
    peak_tip_deg: float
    settle_3deg_s: float
    settle_1deg_s: float
    peak_command: float
    rms_command: float
    saturated_fraction: float
    root_excursion_deg: float
    peak_torque: float
    final_tip_offset_deg: float
    sensor_faults: int = 0
    safe_mode_s: float = 0.0

    def as_dict(self) -> dict:
        return asdict(self)


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def run_metrics(result) -> RunMetrics:
    """The metrics of a :class:`flexarm.sim.SimulationResult`."""
    t = result.t
    tip = result["dtheta_tip"]
    u = result["u"]
    ok = np.isfinite(tip)
    tip_deg = np.degrees(tip)
    limit = result.u_limit
    finite_u = u[np.isfinite(u)]
    if np.isfinite(limit) and len(finite_u):
        saturated = float(np.mean(np.abs(finite_u) >= limit * (1.0 - 1e-9)))
    else:
        saturated = 0.0
    n = len(t)
    tenth = max(n // 10, 1)
    last = _rms(tip_deg[-tenth:]) if np.all(ok[-tenth:]) else math.inf
    before = _rms(tip_deg[-2 * tenth:-tenth]) if n >= 2 * tenth and np.all(ok[-2 * tenth:-tenth]) else last
    growing = not (last < 0.05 or last <= 1.05 * before)
    stable = (not result.diverged) and not growing
    tail = tip_deg[-max(int(round(5.0 / result.dt)), 1):]
    faults = (result.info or {}).get("sensor_faults") or {}
    return RunMetrics(
        stable=bool(stable),
        diverged=bool(result.diverged),
        diverged_time_s=float(result.diverged_time),
        peak_tip_deg=float(np.nanmax(np.abs(tip_deg))) if np.any(ok) else math.nan,
        settle_3deg_s=settling_time(t, tip_deg, 3.0, HOLD_FRACTION),
        settle_1deg_s=settling_time(t, tip_deg, 1.0, HOLD_FRACTION),
        peak_command=float(np.max(np.abs(finite_u))) if len(finite_u) else math.nan,
        rms_command=float(np.sqrt(np.mean(finite_u**2))) if len(finite_u) else math.nan,
        saturated_fraction=saturated,
        root_excursion_deg=float(np.nanmax(np.abs(np.degrees(result["dtheta1"])))) if np.any(ok) else math.nan,
        peak_torque=float(np.nanmax(np.abs(result["torque"]))) if np.any(ok) else math.nan,
        final_tip_offset_deg=float(np.mean(tail)) if np.all(np.isfinite(tail)) else math.nan,
        sensor_faults=int(faults.get("faulty_samples", 0)),
        safe_mode_s=float(faults.get("safe_time", 0.0)),
    )


def sensor_error_deg(result) -> dict:
    """The sensors' error against the true tilt angles over a run: per sensor (rod 1, A2, tip) the
    maximum and RMS of measured minus true [deg], ``{"max": [..3], "rms": [..3]}`` (up to a
    divergence; NaN when no sample is finite).  None for a run of raw readings (``[sensors] kind =
    "raw"``: specific forces and rates, no tilt to compare)."""
    if "meas1" not in result.signals:
        return None
    out = {"max": [], "rms": []}
    for meas, true in (("meas1", "theta1"), ("meas2", "theta_A2"), ("meas3", "theta_tip")):
        err = np.degrees(np.asarray(result[meas]) - np.asarray(result[true]))
        err = err[np.isfinite(err)]
        out["max"].append(float(np.max(np.abs(err))) if len(err) else math.nan)
        out["rms"].append(_rms(err) if len(err) else math.nan)
    return out
