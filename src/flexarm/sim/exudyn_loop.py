"""The sampled closed loop on the Exudyn arm (the experiment's cases on it: :mod:`flexarm.experiments.exudyn`).

The same loop as :func:`flexarm.sim.simulate` on the linear test arm, around the geometrically
exact Exudyn plant (:mod:`flexarm.plant.exudyn`): at every sample what the sensors see goes
through the same sensor model (:class:`flexarm.plant.SensorChain`: delay, noise, quantisation,
hold, the arm file's ``[sensors]``), the controller's ``reset`` (at ``k = 0``) and ``step`` give
the command, the actuator limits it (and lags it, ``[actuator] lag``: the lag's exact mean over
the sample is held), and the command acts until the next sample.  The result is a
:class:`SimulationResult` with the linear loop's signal names and units, ``method = "exudyn"`` and
``info["plant"] = "exudyn"``, so :func:`flexarm.analysis.run_metrics` and the figures work unchanged.
Two differences: ``dtheta_*`` are deviations from Exudyn's own static sag, and ``u_raw`` is the
controller's limited command (the loop sees only ``step``).

- **What the sensors see.**  ``ideal``: the true tilt angles.  ``static`` / ``dynamic`` / ``raw``: the exact
  specific force and section rates at the three sensor points
  (:class:`flexarm.plant.exudyn.inertial.InertialReader`), through the sensors' internal low-pass
  (first order, stepped exactly for an input linear between samples; the linear plant integrates
  the same filter with the arm), then the linear plant's on-board computation
  (:class:`flexarm.plant.sensors.OnBoard`: ``atan2``, the complementary filter and its gate, the
  inertial noise; ``raw``: the nine filtered values themselves), not a copy of it.
- **The drive.**  The torque source: the torque ``tau_s + u`` at O.  A cylinder
  (:mod:`flexarm.plant.exudyn.drive`): the command is the duty / opening, and once per sample the
  linear loop's own drive step (:func:`flexarm.plant.drive_step.drive_step`: the duty limit, the
  screw's friction, the stroke ends, the valve) turns it into the nut's plant input, given the
  nut's speed one sample ahead from its own equation with the strut's spring held; the drive's
  signals (:data:`flexarm.plant.drive.DRIVE_SIGNALS`, ``duty`` / ``opening``, ``nut_stuck`` ...)
  are logged as on the linear plant, ``torque`` is the strut's torque on rod 1 minus ``tau_s``.

The damping is the arm file's ``[damping]`` model unless ``ExudynOptions.damping`` gives one
(:func:`flexarm.plant.build.arm_damping`, as on the linear plant); its line is in ``info["damping"]``.
"""

from __future__ import annotations

import logging
import math
import time

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError
from ..plant import SensorChain, sensors_from_arm
from ..plant.build import arm_damping
from ..plant.exudyn import ArmSystem, ExudynOptions, run_sampled
from ..plant.impact import HalfSineImpact
from ..plant.linearised import DRIVE_ROOT
from .protocol import fault_summary, python_command
from .result import SIGNAL_UNITS, SimulationResult, measured_signals

__all__ = ["simulate_exudyn", "DIVERGENCE_ANGLE"]

log = logging.getLogger(__name__)

#: A tilt-angle deviation beyond this [rad] ends a run as diverged (as the linear loop's default).
DIVERGENCE_ANGLE = math.radians(45.0)


def simulate_exudyn(arm: ArmSpec, controller=None, duration: float = 10.0, *, impact: HalfSineImpact | None = None,
                    root: str | None = None, options: ExudynOptions | None = None, name: str | None = None,
                    tracking=None) -> SimulationResult:
    """Run the sampled closed loop on the Exudyn arm from its static sag.

    Parameters
    ----------
    arm : ArmSpec
        Its ``[sensors]`` and ``[actuator]`` are the loop's.
    controller : object or None
        ``dt`` [s], ``u_limit`` [N m] or None, ``theta_ref`` [rad], ``reset(angles, u)``,
        ``step(angles) -> u``; None runs with ``u = 0``.
    duration : float
        [s].
    impact : HalfSineImpact, optional
        The impact (its mean over each sample is applied, so the impulse is exact); None: no force.
    root : str, optional
        ``"torque"`` or ``"locked"``; default ``"torque"`` with a controller, ``"locked"`` without.
    options : ExudynOptions, optional
        The discretisation, the integrator and the beam's damping (``options.damping``, default the
        arm file's: :func:`flexarm.plant.build.arm_damping`).
    name : str, optional
        Controller name in the result.
    tracking : flexarm.sim.Tracking, optional
        A planned move: ``step(reading - angles[k])`` plus ``u_ff[k]`` at sample ``k``
        (:mod:`flexarm.sim.tracking`); default: the constant target.

    Returns
    -------
    SimulationResult
        ``info`` also holds ``"plant"``, ``"damping"``, ``"exudyn"`` (elements, step, Newton
        iterations), ``"wall_time_s"`` and ``"cpu_time_s"`` (of the dynamic run).
    """
    options = ExudynOptions() if options is None else options
    root = ("locked" if controller is None else "torque") if root is None else root
    damping = arm_damping(arm) if options.damping is None else options.damping
    if controller is not None:
        dt = float(controller.dt)
    else:
        dt = arm.sensors.dt
    if not (np.isfinite(duration) and duration > 0.0):
        raise ConfigError("duration", duration, "a duration > 0 s")
    n = int(round(duration / dt))
    if n < 10:
        raise ConfigError("duration", duration, f"at least 10 sample periods ({10 * dt:g} s at dt = {dt:g} s)")
    sensors = sensors_from_arm(arm)
    system = ArmSystem(arm, root, damping, None if impact is None else impact.position, options)
    statics = system.solve_static()
    y_static = np.asarray(statics.static_angles)
    inertial = _InertialSensors(system, sensors, dt, n, y_static) if sensors.kind != "ideal" else None
    chain = SensorChain(sensors, dt, n + 1, None, inertial.onboard if inertial is not None else None)
    element = system.drive
    cylinder = element is not None and element.cylinder
    drive = _DriveLoop(element, dt, n, hold=root == "locked") if element is not None else None
    limit = 1.0 if cylinder else float(arm.actuator.torque_limit)     # the duty / opening
    lag = float(arm.actuator.lag)
    decay = math.exp(-dt / lag) if lag > 0.0 else 0.0
    mean_share = lag / dt * (1.0 - decay) if lag > 0.0 else 0.0
    nm = sensors.n_readings
    meas = np.full((n + 1, nm), np.nan)
    u_cmd = np.full(n + 1, np.nan)
    status = np.zeros(n + 1)
    f = impact.sample_means(dt, n) if impact is not None else np.zeros(n)
    loop = {"lag_state": 0.0, "diverged": None}
    if tracking is not None:
        from .tracking import Tracking

        if nm != 3:
            raise ConfigError("tracking", "a planned move", 'none with kind = "raw" (a move\'s target is in tilt angles)')
        if not isinstance(tracking, Tracking):
            raise ConfigError("tracking", type(tracking).__name__, "a flexarm.sim.Tracking")
        ref_dev, u_ff = tracking.padded(n + 1)
    else:
        ref_dev, u_ff = np.zeros((n + 1, nm)), np.zeros(n + 1)

    ys = [float(a) for a in y_static]

    def sample(k: int, angles: np.ndarray) -> float | None:
        for i in range(3):                   # plain floats: this runs once per sample
            if not abs(angles[i] - ys[i]) <= DIVERGENCE_ANGLE:      # a NaN fails too
                loop["diverged"] = (k, ("dtheta1", "dtheta_A2", "dtheta_tip")[i])
                return None
        reading = chain.read(k, angles if inertial is None else inertial.sensed(k))
        meas[k] = reading
        u, status[k] = python_command(controller, k, reading, ref_dev[k], u_ff[k])
        u_cmd[k] = u
        ua = drive.step(k, u) if drive is not None else min(max(u, -limit), limit)
        if lag <= 0.0:
            return ua
        tau_k = loop["lag_state"]
        loop["lag_state"] = ua + (tau_k - ua) * decay
        return ua + (tau_k - ua) * mean_share

    started, cpu_started = time.perf_counter(), time.process_time()
    run = run_sampled(system, n * dt, dt, sample, f)
    elapsed, cpu = time.perf_counter() - started, time.process_time() - cpu_started
    t = run.t
    diverged = run.stopped is not None
    if run.stopped == "callback":
        k_div, signal = loop["diverged"]
    elif run.stopped == "solver":
        k_div, signal = run.stopped_sample, "exudyn Newton"
    else:
        k_div, signal = n + 1, None
    angles = run.angles
    for a in (angles, run.tip_deflection, run.torque, meas, u_cmd):
        a[k_div:] = np.nan
    signals = {
        "theta1": angles[:, 0], "theta_A2": angles[:, 1], "theta_tip": angles[:, 2],
        "dtheta1": angles[:, 0] - y_static[0], "dtheta_A2": angles[:, 1] - y_static[1],
        "dtheta_tip": angles[:, 2] - y_static[2],
        "tip_deflection": run.tip_deflection,
        **measured_signals(meas),
        "u_raw": u_cmd.copy(), "u": u_cmd, "torque": run.torque,
        "force": np.concatenate([f, [0.0]]),
        "sensor_status": status,
    }
    if drive is not None:
        drive.finish(k_div)
        signals.update(drive.signals())
        if cylinder or element.torque_locked:
            signals["torque"] = drive.rows[:, 5].copy()
    ctrl_name = name if name is not None else ("none" if controller is None else type(controller).__name__)
    div_time = float(t[min(k_div, n)]) if diverged else float("nan")
    u_lim_ctrl = np.inf if controller is None or controller.u_limit is None else float(controller.u_limit)
    info = {
        "plant": "exudyn",
        "damping": damping.describe(),
        "wall_time_s": elapsed,
        "cpu_time_s": cpu,
        "impact": None if impact is None else {"peak_force": impact.peak_force, "duration": impact.duration,
                                               "start": impact.start, "position": impact.position,
                                               "impulse": impact.impulse},
        "actuator": {"torque_limit": limit, "lag": lag},
        "sensors": {"kind": sensors.kind, "rate": sensors.rate, "noise": sensors.noise, "quantisation": sensors.quantisation,
                    "delay": sensors.delay, "seed": sensors.seed},
        "sensor_faults": fault_summary(status[:k_div] if diverged else status, dt),
        "theta_ref": None if controller is None else np.asarray(controller.theta_ref, dtype=float),
        "exudyn": {"elements": system.N, "step": dt / options.substeps, "spectral_radius": options.spectral_radius,
                   "newton_iterations": run.newton_iterations, "jacobians": run.jacobians,
                   "solve_wall_time_s": run.wall_time},
    }
    log.info("simulated %s on the Exudyn arm (%s): %.4g s in %.3g s wall%s", ctrl_name, root, duration, elapsed,
             f", diverged at {div_time:.3f} s ({signal})" if diverged else "")
    return SimulationResult(t=t, signals=signals, units={k: SIGNAL_UNITS[k] for k in signals}, dt=dt,
                            controller=ctrl_name, root=DRIVE_ROOT if cylinder and root == "torque" else root,
                            holding_torque=statics.holding_torque,
                            static_angles=y_static, u_limit=min(u_lim_ctrl, limit), diverged=diverged,
                            diverged_time=div_time, diverged_signal=signal, method="exudyn", info=info)


class _DriveLoop:
    """The cylinder's per-sample step on the Exudyn arm: reads the strut and the nut
    (:class:`flexarm.plant.exudyn.drive.DriveElement`), runs the same step as the linear loop
    (:func:`flexarm.plant.drive_step.drive_step`: duty limit, screw friction, stroke ends; the valve
    for a hydraulic cylinder) on the nut's one-sample prediction, and logs the drive's signals
    (:data:`flexarm.plant.drive.DRIVE_SIGNALS`, then the step's)."""

    def __init__(self, element, dt: float, n: int, hold: bool):
        self.e, self.dt = element, float(dt)
        self.rows = np.full((n + 1, 6), np.nan)           # dF, s, s', psi, L', tau - tau_s
        self.log = np.full((n + 1, 5), np.nan)
        spec = element.spec
        if element.cylinder:
            from ..plant.drive_step import PAR

            lo, hi = spec.stroke
            play = 0.0 if spec.hydraulic else float(spec.backlash)
            gap0 = 0.0 if element.F_s >= 0.0 else play     # the flank the static thrust bears on
            self.par = np.array([element.F_i0, element.F_s, spec.nut_friction, lo - element.L_s, hi - element.L_s,
                                 0.0, 0.0, 0.0, 1.0, 2.0, 1.0 if hold else 0.0, spec.speed,
                                 1.0 if spec.hydraulic else 0.0, spec.force_limit, spec.deadband,
                                 spec.pull_force_limit, spec.retract_speed_ratio, play,
                                 spec.nut_mass * spec.speed / element.F_i0, self.dt, 0.0, 0.0,
                                 gap0, 0.0, -gap0, 0.0])
            assert len(self.par) == len(PAR)
        self.z = np.ones(1)
        self.g = np.zeros(2)

    def step(self, k: int, u: float) -> float:
        """The plant input held from sample ``k``: ``u_p`` for a cylinder, the limited torque otherwise."""
        from ..plant.drive_step import drive_step

        e = self.e
        row = e.read()
        self.rows[k] = row
        if not e.cylinder:
            if not e.torque_locked:
                self.rows[k, 5] = u
            return u
        if not e.has_nut:                  # the motor-locked arm: the nut held by construction
            self.log[k] = (0.0, 0.0, 0.0, 1.0, 0.0)
            return 0.0
        dF, s, s_t, L_t = row[0], row[1], row[2], row[4]
        a, b = e.prediction(dF, s_t, self.dt)
        a_F, b_F = e.force_prediction(dF, s_t, L_t, a, b, self.dt)
        self.par[5], self.par[20] = b, b_F
        self.g[0], self.g[1] = a, a_F
        return float(drive_step(u, self.z, 0.0, np.array([dF, s, s_t]), self.par, self.g, self.log[k]))

    def finish(self, k_end: int) -> None:
        self.rows[k_end:] = np.nan
        self.log[k_end:] = np.nan

    def signals(self) -> dict:
        from ..plant.drive import DRIVE_SIGNALS

        out = {key: self.rows[:, i].copy() for i, key in enumerate(DRIVE_SIGNALS)}
        spec = self.e.spec
        if not self.e.cylinder:
            return out
        if spec.hydraulic:
            out.update(opening=self.log[:, 0].copy(), flow_factor=self.log[:, 2].copy(),
                       load_pressure=(self.e.F_s + out["drive_force"]) / spec.piston_area,
                       nut_stuck=self.log[:, 3].copy())
        else:
            out.update(duty=self.log[:, 0].copy(), screw_friction=self.log[:, 1].copy(),
                       current=self.log[:, 2] * spec.stall_current, nut_stuck=self.log[:, 3].copy())
            if spec.backlash > 0.0:
                out["backlash_gap"] = self.log[:, 4].copy()
        return out


class _InertialSensors:
    """The ``static`` / ``dynamic`` sensors on the Exudyn arm: the exact specific force and rates at the
    sensor points (:class:`flexarm.plant.exudyn.inertial.InertialReader`) through the sensors' internal
    first-order low-pass (stepped exactly for an input linear between samples), then the linear
    plant's on-board computation (:class:`flexarm.plant.sensors.OnBoard`: ``atan2``, the fusion, the
    gate, the inertial noise)."""

    def __init__(self, system, sensors, dt: float, n: int, y_static):
        from ..plant.exudyn.inertial import InertialReader
        from ..plant.sensors import ONBOARD_MODES, OnBoard, SensorDynamics, inertial_noise, raw_rest, sensing_matrix

        self.reader = InertialReader(system, sensors.misalignment)
        io = self.reader.static_outputs()
        wc = 2.0 * math.pi * sensors.filter_hz
        eye = np.eye(9)
        self.axes = sensing_matrix(sensors)
        if sensors.kind == "raw":          # the readings at rest: the static specific force as the axes read it
            static = raw_rest(io, self.axes)
        else:
            static = np.asarray(y_static, dtype=float) + io.misalignment
        dyn = SensorDynamics(-wc * eye, wc * eye, self.axes, io, static, sensors)
        self.onboard = OnBoard(ONBOARD_MODES[sensors.kind], dyn.onboard_parameters(dt), dyn.static_reading,
                               inertial_noise(sensors, dt, n + 1))
        self.rest = np.zeros(9)
        self.rest[0::3], self.rest[1::3] = io.static_force[:, 0], io.static_force[:, 1]
        self.a = math.exp(-wc * dt)
        self.beta = 1.0 - (1.0 - self.a) / (wc * dt)
        self.x = np.zeros(9)
        self.y = np.zeros(9)

    def sensed(self, k: int) -> np.ndarray:
        """The nine filtered deviations [m/s^2, rad/s] at sample ``k`` as the axes read them (call once
        per sample, in order)."""
        y = self.reader.read() - self.rest
        if k == 0:
            self.x = y.copy()                   # at rest: the filter's steady state
        else:
            self.x = self.a * self.x + (1.0 - self.a) * self.y + self.beta * (y - self.y)
        self.y = y
        return self.axes @ self.x
