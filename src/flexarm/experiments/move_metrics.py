"""What a luffing move leaves behind, and whether the drive's limits held (read from the run's logs).

:func:`move_metrics` reads a move's run: the tip angle about its final static value (the mean of the
last second of the run) after the planned end, the time until it stays within 1 / 0.5 / 0.1 deg,
the tip's tracking error during the move, the peak command and root speed; and the drive's limits:

- the ideal torque: no sample at the command limit;
- an electric cylinder (the loop's actuator, its duty the command): from the logged signals, the
  duty never at its limit 1, the nut never faster than the no-load speed, the axial force
  ``F_s + dF`` never beyond the stall force, the pin-to-pin length ``L_s + s`` never at a stroke end
  (:func:`flexarm.analysis.drive_metrics.drive_metrics` reads the same logs).

A run that diverged holds no limit.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..signals import settling_time

__all__ = ["MoveMetrics", "move_metrics"]


@dataclass(frozen=True)
class MoveMetrics:
    """What a move leaves (angles [deg], times [s] from the start of the move).

    Attributes
    ----------
    residual_peak_deg, residual_rms_deg : float
        Peak and RMS of the tip angle about its final static value after the move time.
    within_1deg_s, within_half_deg_s, within_tenth_deg_s : float or None
        From the start until the tip angle stays within 1 / 0.5 / 0.1 deg of its final value
        (None: not by the end of the run).
    tracking_error_deg : float
        Peak of the tip angle minus the planned tip angle during the move.
    peak_command : float
        Peak ``|u|`` (feedforward and feedback): [N m] for the torque, the duty [-] for a cylinder.
    peak_speed_deg_s : float
        Peak root (rod 1) angular speed [deg/s].
    peak_speed_mm_s : float or None
        Peak nut speed of the electric cylinder, from the log [mm/s] (None: the ideal torque).
    peak_force_n : float or None
        Peak axial force of the cylinder, static thrust included [N] (None: the ideal torque).
    stroke_mm : tuple or None
        The shortest and longest pin-to-pin length during the run [mm] (None: the ideal torque).
    limits_held : bool
        No limit in ``limits_exceeded`` and the run did not diverge.
    limits_exceeded : tuple of str
        The limits reached: ``"command"`` (torque limit), ``"duty"``, ``"speed"``, ``"force"``,
        ``"stroke"``, ``"diverged"``.
    final_tip_deg : float
        The tip angle's final static value [deg].
    """

    residual_peak_deg: float
    residual_rms_deg: float
    within_1deg_s: float | None
    within_half_deg_s: float | None
    within_tenth_deg_s: float | None
    tracking_error_deg: float
    peak_command: float
    peak_speed_deg_s: float
    peak_speed_mm_s: float | None
    peak_force_n: float | None
    stroke_mm: tuple | None
    limits_held: bool
    limits_exceeded: tuple
    final_tip_deg: float

    def as_dict(self) -> dict:
        d = asdict(self)
        d["limits_exceeded"] = list(self.limits_exceeded)
        d["stroke_mm"] = None if self.stroke_mm is None else list(self.stroke_mm)
        return d


def _drive_limits(res, test_arm) -> tuple[dict, list]:
    """The cylinder's peaks from the logs and the limits reached."""
    drive, dl = test_arm.arm.drive, test_arm.drive
    ok = np.isfinite(res.signals["dtheta_tip"])
    v = res.signals["nut_speed"][ok]
    F = dl.static_force + res.signals["drive_force"][ok]
    length = dl.static_length + res.signals["nut_travel"][ok]
    duty = res.signals["duty"][ok]
    lo, hi = drive.stroke
    out = {"peak_speed_mm_s": 1e3 * float(np.max(np.abs(v))), "peak_force_n": float(np.max(np.abs(F))),
           "stroke_mm": (1e3 * float(np.min(length)), 1e3 * float(np.max(length)))}
    hit = []
    if np.max(np.abs(res.signals["u"][ok])) >= 1.0 - 1e-9 or np.max(np.abs(duty)) >= 1.0 - 1e-9:
        hit.append("duty")
    if out["peak_speed_mm_s"] > 1e3 * drive.speed * (1.0 + 1e-9):
        hit.append("speed")
    if out["peak_force_n"] > drive.force_limit:
        hit.append("force")
    if np.min(length) <= lo or np.max(length) >= hi:
        hit.append("stroke")
    return out, hit


def move_metrics(res, target: np.ndarray, time: float, u_limit: float, test_arm=None) -> MoveMetrics:
    """The :class:`MoveMetrics` of the run ``res`` of a move planned to end at ``time`` [s].

    Parameters
    ----------
    res : flexarm.sim.SimulationResult
    target : numpy.ndarray
        ``(m, 3)`` the planned tilt readings per sample [rad].
    u_limit : float
        The command limit (the torque's, for the ideal torque).
    test_arm : LinearisedArm, optional
        The plant when it is driven by an electric cylinder (root ``"drive"``): its limits are read
        from the logs.
    """
    t = res.t
    tip = res.signals["theta_tip"]
    last = t >= t[-1] - 1.0
    final = float(np.mean(tip[last]))
    dev = tip - final
    after = t >= time - 1e-12
    during = ~after
    u = res.signals["u"]

    def within(bound_deg):
        s = settling_time(t, np.degrees(dev), bound_deg)
        return None if not math.isfinite(s) else s

    speed = np.gradient(res.signals["theta1"], t)
    m = min(len(t), target.shape[0])
    drive = test_arm is not None and test_arm.drive is not None and "duty" in res.signals
    if drive:
        peaks, hit = _drive_limits(res, test_arm)
    else:
        peaks = {"peak_speed_mm_s": None, "peak_force_n": None, "stroke_mm": None}
        hit = ["command"] if np.max(np.abs(u)) >= u_limit * (1.0 - 1e-9) else []
    if res.diverged:
        hit.append("diverged")
    return MoveMetrics(
        residual_peak_deg=float(np.degrees(np.max(np.abs(dev[after])))),
        residual_rms_deg=float(np.degrees(np.sqrt(np.mean(dev[after] ** 2)))),
        within_1deg_s=within(1.0), within_half_deg_s=within(0.5), within_tenth_deg_s=within(0.1),
        tracking_error_deg=float(np.degrees(np.max(np.abs(tip[:m][during[:m]] - target[:m, 2][during[:m]])))),
        peak_command=float(np.max(np.abs(u))),
        peak_speed_deg_s=float(np.degrees(np.max(np.abs(speed)))),
        limits_held=not hit, limits_exceeded=tuple(hit), final_tip_deg=math.degrees(final), **peaks)
