"""What a run asks of the drive: speed, force, duty, time at a limit, heat and wear.

For a run on an arm with a cylinder drive (:mod:`flexarm.plant.drive`), from its time series:

- ``peak_speed_mm_s``: ``max |nut speed|`` (the cylinder's extension rate at the motor) [mm/s];
- ``peak_force_n``: ``max |F_s + dF|``, the axial force including the static thrust [N];
- ``peak_duty``: ``max |duty|`` (the valve's opening for a hydraulic cylinder) [-] (0 with the
  drive held);
- ``peak_pressure_pa``: hydraulic: ``max |F| / A``, the load pressure [Pa] (nan for the electric);
- ``limit_fraction``: share of samples at the duty limit or at a stroke end [-];
- ``stuck_fraction``: share of samples with the screw stuck (self-locking) [-];
- ``thermal_duty``: ``mean(i^2) / i_rated^2``, the share of time at the rated thrust that heats the
  motor as much (``i_rated`` the current that holds the rated thrust) [-], beside the catalogue's
  ``duty_rating`` (nan for the hydraulic cylinder);
- ``reversals_per_s``: direction changes of the nut per second (wear), counted with a hysteresis
  of 1 % of the no-load speed [1/s];
- ``root_excursion_deg`` is in :class:`~flexarm.analysis.metrics.RunMetrics`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["DriveMetrics", "drive_metrics", "reversals"]


@dataclass(frozen=True)
class DriveMetrics:
    """See the module text."""

    peak_speed_mm_s: float
    peak_force_n: float
    peak_duty: float
    limit_fraction: float
    stuck_fraction: float
    thermal_duty: float
    duty_rating: float
    reversals_per_s: float
    peak_pressure_pa: float = math.nan

    def as_dict(self) -> dict:
        return asdict(self)


def reversals(v: np.ndarray, hysteresis: float) -> int:
    """Sign changes of ``v`` beyond ``+-hysteresis`` (a change counts when ``v`` crosses to the
    other side of the band)."""
    side = 0
    count = 0
    for x in v:
        if not math.isfinite(x):
            break
        s = 1 if x > hysteresis else (-1 if x < -hysteresis else 0)
        if s != 0:
            if side != 0 and s != side:
                count += 1
            side = s
    return count


def drive_metrics(result, test_arm) -> DriveMetrics | None:
    """The :class:`DriveMetrics` of ``result`` (a :class:`~flexarm.sim.SimulationResult` on
    ``test_arm``); None when the arm's drive is the ideal torque."""
    arm = test_arm.arm
    drive = arm.drive
    if not drive.is_cylinder or test_arm.drive is None:
        return None
    ok = np.isfinite(result["dtheta_tip"])
    F = test_arm.drive.static_force + result["drive_force"][ok]
    command = "opening" if drive.hydraulic else "duty"
    driven = command in result.signals
    v = result["nut_speed"][ok] if driven else np.zeros(int(np.sum(ok)))
    duration = float(result.t[ok][-1]) if np.any(ok) else math.nan
    thermal = math.nan
    if driven:
        duty = result[command][ok]
        lo, hi = drive.stroke
        length = test_arm.drive.static_length + result["nut_travel"][ok]
        at_end = (length >= hi) | (length <= lo)
        limit = float(np.mean((np.abs(duty) >= 1.0 - 1e-12) | at_end))
        stuck = float(np.mean(result["nut_stuck"][ok] > 0.5))
        if not drive.hydraulic:
            i_rated = drive.stall_current * drive.rated / drive.stall_force
            thermal = float(np.mean(np.square(result["current"][ok]))) / i_rated ** 2
        peak_duty = float(np.max(np.abs(duty)))
    else:                                            # the drive held still
        limit, stuck, peak_duty = 0.0, 1.0, 0.0
        thermal = math.nan if drive.hydraulic else 0.0
    rev = reversals(v, 0.01 * drive.speed)
    pressure = float(np.max(np.abs(F))) / drive.piston_area if drive.hydraulic else math.nan
    return DriveMetrics(peak_speed_mm_s=float(np.max(np.abs(v))) * 1e3, peak_force_n=float(np.max(np.abs(F))),
                        peak_duty=peak_duty, limit_fraction=limit, stuck_fraction=stuck, thermal_duty=thermal,
                        duty_rating=math.nan if drive.hydraulic else drive.duty_rating,
                        reversals_per_s=rev / duration if duration > 0 else math.nan, peak_pressure_pa=pressure)
