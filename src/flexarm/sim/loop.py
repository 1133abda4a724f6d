"""The fixed-step sampled-data closed loop on the test arm.

:func:`simulate` takes the test arm discretised (a :class:`DiscretePlant`, for example a
workspace's, :mod:`flexarm.experiments.workspace`) or discretises it
(:func:`~flexarm.sim.discrete.discretise`: exact zero-order hold, real modal form); how the run is
made (sample period, actuator, sensors, faults, ...) is a :class:`~flexarm.sim.options.SimOptions`.  The whole per-sample loop (plant, sensors, controller in
its split form, saturation, actuator) runs compiled (:mod:`flexarm.sim._kernel`, numba).  The
reference loop (``SimOptions(method="reference")``) does the same in Python with the dense matrices and
``controller.step()``; the tests hold the two together.  The controller protocol is
:mod:`flexarm.sim.protocol`'s; the discrete plant's and the protocol's names are importable from
here too.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ConfigError, DivergenceError
from ..plant import LinearisedArm, checked_actuator
from ..plant.drive import DRIVE_SIGNALS
from ..plant.drive_step import LOG as DRIVE_LOG
from ..plant.impact import HalfSineImpact
from ..plant.sensor_faults import faults_from_arm, inject
from ..plant.sensor_bus import quantised
from ..plant.sensors import ONBOARD_MODES, OnBoard, SensorChain, inertial_noise, sensors_from_arm
from .discrete import (_TORQUE, PLANT_SIGNALS, SENSED_SIGNALS as SENSED_SIGNALS, DiscretePlant,
                       continuous_plant as continuous_plant, discretise, drive_parameters, plant_signals)
from .options import SimOptions
from .protocol import SplitForm as SplitForm, controller_guard, controller_split_form, fault_summary, python_command
from .result import SIGNAL_UNITS, SimulationResult, measured_signals
from .tracking import Tracking

__all__ = ["DiscretePlant", "SimOptions", "discretise", "simulate", "controller_split_form", "PLANT_SIGNALS", "plant_signals",
           "drive_parameters"]


# Every signal is logged per sample (about 20 float64 arrays): 5e6 samples is about 1 GB.
MAX_SAMPLES = 5_000_000

log = logging.getLogger(__name__)


def _force_samples(impact, force, dt: float, n_steps: int) -> np.ndarray:
    if impact is not None and force is not None:
        raise ConfigError("force", "both", "either impact or force, not both")
    if impact is not None:
        if not isinstance(impact, HalfSineImpact):
            raise ConfigError("impact", type(impact).__name__, "a HalfSineImpact")
        return impact.sample_means(dt, n_steps)
    if force is None:
        return np.zeros(n_steps)
    f = np.asarray(force, dtype=float)
    if f.shape != (n_steps,) or not np.all(np.isfinite(f)):
        raise ConfigError("force", f.shape, f"{n_steps} finite samples [N] (the mean force of each sample)")
    return f


def simulate(test_arm: LinearisedArm | DiscretePlant, controller=None, duration: float = 10.0, *,
             impact: HalfSineImpact | None = None, force: np.ndarray | None = None,
             initial_state: np.ndarray | None = None, tracking: Tracking | None = None,
             options: SimOptions | None = None) -> SimulationResult:
    """Run the sampled closed loop from the static state (or ``initial_state``).

    Parameters
    ----------
    test_arm : LinearisedArm or DiscretePlant
        The plant (its ``root`` decides torque-driven or motor-locked), or the plant already
        discretised (for example a workspace's, :meth:`flexarm.experiments.Workspace.discrete`): at the
        run's ``dt`` and with the actuator's lag, else refused; discretised here otherwise
        (:func:`discretise`), and again when its sensors' dynamics are not the run's.
    controller : object or None
        A controller following the protocol of :mod:`flexarm.sim.protocol`; None runs with ``u = 0``.
    duration : float
        Simulated time [s].
    impact : HalfSineImpact, optional
        The impact force (its ``position`` must be the test arm's ``force_position``).
    force : numpy.ndarray, optional
        Instead of ``impact``: the mean force of each sample [N], ``(n_steps,)``.
    initial_state : numpy.ndarray, optional
        ``x(0) = [dq, dq']`` (``(2n,)``) deviation from the static state.
    tracking : Tracking, optional
        A planned move: the target's deviation from ``controller.theta_ref`` and the feedforward per
        sample (:mod:`flexarm.sim.tracking`); default: the constant target, no feedforward.
    options : SimOptions, optional
        How the run is made (sample period, actuator, sensors, injected faults, divergence angle,
        compiled or reference loop, name, ...); default: ``SimOptions()``.  ``info["sensor_faults"]``
        reports what the controller's guard did (faulty samples, time in safe mode).

    Returns
    -------
    SimulationResult
        ``info["final_state"]`` holds the plant state (``[dq, dq']``, plus the lag state) at the
        last sample (or at the divergence).
    """
    opt = SimOptions() if options is None else options
    if not isinstance(opt, SimOptions):
        raise ConfigError("options", type(opt).__name__, "a flexarm.sim.SimOptions")
    discrete = test_arm if isinstance(test_arm, DiscretePlant) else None
    if discrete is not None:
        test_arm = discrete.test_arm
    method, divergence_angle = opt.method, opt.divergence_angle
    dt = opt.dt
    if controller is not None:
        cdt = float(controller.dt)
        if dt is not None and abs(dt - cdt) > 1e-12 * cdt:
            raise ConfigError("dt", dt, f"the controller's sample period {cdt:g} s")
        dt = cdt
    elif dt is None:
        dt = test_arm.arm.sensors.dt if discrete is None else discrete.dt
    if not (np.isfinite(duration) and duration > 0.0):
        raise ConfigError("duration", duration, "a duration > 0 s")
    if impact is not None and opt.impact_position_check and abs(impact.position - test_arm.force_position) > 1e-9:
        raise ConfigError("impact.position", impact.position,
                          f"the test arm's force position {test_arm.force_position:g} m (build it with that point)")
    actuator = checked_actuator(test_arm.arm.actuator if opt.actuator is None else opt.actuator)
    sensors = sensors_from_arm(test_arm.arm) if opt.sensors is None else opt.sensors
    faults = faults_from_arm(test_arm.arm) if opt.sensor_faults is None else opt.sensor_faults
    n_steps = int(round(min(duration / dt, 2.0 * MAX_SAMPLES)))  # 1e308 s: beyond the cap, not an overflow
    if n_steps < 10:
        raise ConfigError("duration", duration, f"at least 10 sample periods ({10 * dt:g} s at dt = {dt:g} s)")
    if n_steps > MAX_SAMPLES:
        raise ConfigError("duration / dt", f"{duration:g} s / {dt:g} s",
                          f"at most {MAX_SAMPLES:.0e} samples in one run (shorten the run or lower the rate)")
    if discrete is not None and (abs(discrete.dt - dt) > 1e-12 * dt or discrete.lag != actuator.lag):
        raise ConfigError("discrete plant", f"dt {discrete.dt:g} s, lag {discrete.lag:g} s",
                          f"the test arm discretised at dt = {dt:g} s with the actuator lag {actuator.lag:g} s")
    have = () if discrete is None or discrete.sensors is None else discrete.sensors.sensors.dynamics
    if discrete is None or have != sensors.dynamics:
        # the sensors' dynamics are part of the discrete plant: one without them (or with others) is rebuilt
        plant = discretise(test_arm, dt, actuator.lag, sensors)
    else:
        plant = discrete
    f = _force_samples(impact, force, dt, n_steps)
    n = test_arm.n
    x0 = np.zeros(plant.nx)
    if initial_state is not None:
        init = np.asarray(initial_state, dtype=float)
        if init.shape != (2 * n,):
            raise ConfigError("initial_state", init.shape, f"shape ({2 * n},)")
        x0[:2 * n] = init
    y_static = np.asarray(test_arm.static_angles, dtype=float)
    noise = sensors.noise_samples(n_steps + 1)
    n_meas = sensors.n_readings
    if n_meas != 3:
        _check_raw(faults, tracking)
    u_lim_ctrl = np.inf
    theta_ref = y_static.copy() if n_meas == 3 else np.array(plant.sensor_static, dtype=float)
    if controller is not None:
        if controller.u_limit is not None:
            u_lim_ctrl = float(controller.u_limit)
        theta_ref = np.asarray(controller.theta_ref, dtype=float).reshape(-1)
        if theta_ref.shape != (n_meas,):
            raise ConfigError("controller.theta_ref", theta_ref.shape,
                              f"({n_meas},): one target per reading of the sensors (kind {sensors.kind!r})")
    u_lim_act = float(actuator.torque_limit)
    if tracking is not None and not isinstance(tracking, Tracking):
        raise ConfigError("tracking", type(tracking).__name__, "a flexarm.sim.Tracking")
    ref_dev, u_ff = (None, None) if tracking is None else tracking.padded(n_steps + 1)
    drive = drive_parameters(plant)
    if drive is not None:
        u_lim_act = 1.0                  # the duty
        drive[0][10] = 1.0 if opt.hold_drive else 0.0
    DLOG = np.zeros((n_steps + 1, len(DRIVE_LOG) if drive is not None else 1))

    run = _Run(plant, x0, f, n_steps, theta_ref, u_lim_ctrl, u_lim_act, sensors, noise, divergence_angle, drive,
               DLOG, ref_dev, u_ff, faults)
    started = time.perf_counter()
    loop = _run_compiled if method == "compiled" else _run_reference
    S, MEAS, URAW, UC, STATUS, status = loop(run, controller)
    elapsed = time.perf_counter() - started
    (code, k_div, i_div), final_state = status
    t = np.arange(n_steps + 1) * dt
    diverged = code != 0
    if diverged:
        S[k_div:] = np.nan
        MEAS[k_div:] = np.nan
        URAW[k_div:] = np.nan
        UC[k_div:] = np.nan
        DLOG[k_div:] = np.nan
    signals = {
        "theta1": y_static[0] + S[:, 0], "theta_A2": y_static[1] + S[:, 1], "theta_tip": y_static[2] + S[:, 2],
        "dtheta1": S[:, 0], "dtheta_A2": S[:, 1], "dtheta_tip": S[:, 2],
        "tip_deflection": S[:, 3],
        **measured_signals(MEAS),
        "u_raw": URAW, "u": UC, "torque": S[:, _TORQUE],
        "force": np.concatenate([f, [0.0]]),
        "sensor_status": STATUS,
    }
    if test_arm.drive is not None:
        for i, key in enumerate(DRIVE_SIGNALS):
            signals[key] = S[:, _TORQUE + 1 + i]
    if drive is not None and test_arm.arm.drive.hydraulic:
        spec = test_arm.arm.drive
        signals["opening"] = DLOG[:, 0]
        signals["flow_factor"] = DLOG[:, 2]
        signals["load_pressure"] = (test_arm.drive.static_force + signals["drive_force"]) / spec.piston_area
        signals["nut_stuck"] = DLOG[:, 3]
    elif drive is not None:
        signals["duty"] = DLOG[:, 0]
        signals["screw_friction"] = DLOG[:, 1]
        signals["current"] = DLOG[:, 2] * test_arm.arm.drive.stall_current
        signals["nut_stuck"] = DLOG[:, 3]
        if test_arm.arm.drive.backlash > 0.0:
            signals["backlash_gap"] = DLOG[:, 4]     # [m]: 0 on the pushing flank, the play on the pulling one
    ctrl_name = opt.name if opt.name is not None else ("none" if controller is None else type(controller).__name__)
    div_signal = PLANT_SIGNALS[i_div] if diverged else None
    div_time = float(t[k_div]) if diverged else float("nan")
    log.info("simulated %s on %s arm: %.4g s in %.3g s wall (%s)%s", ctrl_name, test_arm.root, duration,
             elapsed, method, f", diverged at {div_time:.3f} s ({div_signal})" if diverged else "")
    if diverged and opt.raise_on_divergence:
        raise DivergenceError(f"simulation with controller {ctrl_name} diverged at t = {div_time:.3f} s: "
                              f"{div_signal} beyond {np.degrees(divergence_angle):.3g} deg")
    info = {
        "wall_time_s": elapsed,
        "impact": None if impact is None else {"peak_force": impact.peak_force, "duration": impact.duration,
                                               "start": impact.start, "position": impact.position,
                                               "impulse": impact.impulse},
        "actuator": {"torque_limit": actuator.torque_limit, "lag": actuator.lag},
        "sensors": {"kind": sensors.kind, "rate": sensors.rate, "noise": sensors.noise,
                    "quantisation": sensors.quantisation, "delay": sensors.delay, "seed": sensors.seed},
        "theta_ref": theta_ref,
        "modal": plant.modal,
        "final_state": np.asarray(final_state, dtype=float),
        "sensor_faults": {"injected": faults.describe(),
                          **fault_summary(STATUS[:k_div] if diverged else STATUS, dt)},
    }
    return SimulationResult(t=t, signals=signals, units={k: SIGNAL_UNITS[k] for k in signals}, dt=dt,
                            controller=ctrl_name, root=test_arm.root, holding_torque=test_arm.holding_torque,
                            static_angles=y_static, u_limit=min(u_lim_ctrl, u_lim_act), diverged=diverged,
                            diverged_time=div_time, diverged_signal=div_signal, method=method, info=info)


def _check_raw(faults, tracking) -> None:
    """What a run with the nine raw readings cannot do yet: injected faults (the fault guard and the
    injection handle three tilt readings) and a planned move (its target is in angles)."""
    if not faults.none:
        raise ConfigError("sensors.faults", faults.describe(),
                          'none with kind = "raw" (the fault guard and the injection handle three tilt readings)')
    if tracking is not None:
        raise ConfigError("tracking", "a planned move", 'none with kind = "raw" (a move\'s target is in tilt angles)')


def _kernel_array(a) -> np.ndarray:
    """``a`` as the compiled loop takes it: float64, C-ordered, writable (one compiled signature);
    copied only when it is not already so."""
    a = np.asarray(a)
    if a.dtype == np.float64 and a.flags.c_contiguous and a.flags.writeable:
        return a
    return np.array(a, dtype=np.float64, order="C", copy=True)


@dataclass(frozen=True, eq=False)
class _Run:
    """One run as :func:`simulate` prepared it for either loop (the discrete plant, the initial
    kernel-independent state, the force and noise samples, the limits, the drive's parameters and
    log, the move's arrays or None, the faults)."""

    plant: DiscretePlant
    x0: np.ndarray
    f: np.ndarray
    n_steps: int
    theta_ref: np.ndarray
    u_lim_ctrl: float
    u_lim_act: float
    sensors: object
    noise: np.ndarray
    divergence_angle: float
    drive: tuple | None
    DLOG: np.ndarray
    ref_dev: np.ndarray | None
    u_ff: np.ndarray | None
    faults: object


def _run_compiled(run: _Run, controller):
    from ._kernel import Features, run_loop

    plant, x0, f, n_steps, theta_ref = run.plant, run.x0, run.f, run.n_steps, run.theta_ref
    sensors, noise, drive, DLOG, ref_dev, u_ff, faults = (run.sensors, run.noise, run.drive, run.DLOG, run.ref_dev,
                                                          run.u_ff, run.faults)
    u_lim_ctrl, u_lim_act, divergence_angle = run.u_lim_ctrl, run.u_lim_act, run.divergence_angle

    ns = plant.Cm.shape[0]
    nm = theta_ref.shape[0]
    S = np.empty((n_steps + 1, ns))
    MEAS = np.empty((n_steps + 1, nm))
    URAW = np.empty(n_steps + 1)
    UC = np.empty(n_steps + 1)
    STATUS = np.zeros(n_steps + 1)
    ZF = np.empty(plant.nx)
    plan = faults.plan(n_steps + 1, plant.dt) if not faults.none else np.zeros((1, 3))
    onboard = _onboard(plant, sensors, n_steps + 1)
    if controller is not None:
        meas0 = _initial_reading(plant, x0, noise[0], sensors, onboard)
        inject(plan[0], meas0, np.full(3, np.nan))
        guard = controller_guard(controller, meas0)
        split = controller_split_form(controller)
        rows = getattr(controller, "prediction_rows", None)
        Cp = None if rows is None else rows()
        prediction = (False, np.zeros((3, split.x0.shape[0]))) if Cp is None or nm != 3 else (
            True, np.asarray(Cp, dtype=float).reshape(3, split.x0.shape[0]))
        ctrl = (split.Ac, split.By, split.Bu, split.Cc, split.Dy, split.x0)
    else:
        z1 = np.zeros(1)
        ctrl = (np.zeros((1, 1)), np.zeros((1, nm)), z1, z1, np.zeros(nm), z1)
        guard = controller_guard(None, None)
        prediction = (False, np.zeros((3, 1)))
    tracking = ref_dev is not None
    if not tracking:             # not read by a loop without a move
        ref_dev, u_ff = np.zeros((1, nm)), np.zeros(1)
    features = Features(signals=ns, dense=not plant.modal, sensors=int(onboard.mode), faults=not faults.none,
                        tracking=tracking, drive=drive is not None, control=controller is not None,
                        predict=prediction[0])
    SH = np.empty((n_steps + 1, nm))
    z0 = plant.to_kernel(x0)
    a = _kernel_array
    status = run_loop(features, a(plant.d0), a(plant.dsup), a(plant.dsub), a(plant.Ad),
                      a(plant.Bm[:, 0]), a(plant.Bm[:, 1]), a(plant.Cm), a(plant.Ds), a(z0), a(f),
                      int(n_steps), *(a(m) for m in ctrl), float(u_lim_ctrl), float(u_lim_act),
                      a(plant.sensor_static), a(theta_ref), a(ref_dev), a(u_ff), a(noise),
                      a(sensors.resolutions()),
                      int(sensors.delay_samples(plant.dt)), int(sensors.hold_samples(plant.dt)),
                      sensors.poll_phases(plant.dt),
                      float(divergence_angle), *(a(m) for m in guard), S, MEAS, URAW, UC, STATUS, ZF,
                      np.ascontiguousarray(plant.sensor_rows, dtype=np.int64),
                      *((a(drive[0]), a(drive[1])) if drive is not None else (np.zeros(15), np.zeros(1))), DLOG,
                      a(plan), a(onboard.p), a(onboard.noise), SH, a(prediction[1]))
    final = plant.V @ ZF if plant.modal else ZF
    return S, MEAS, URAW, UC, STATUS, (status, final)


def _onboard(plant, sensors, n_samples) -> OnBoard:
    """The sensors' on-board computation for a run of ``n_samples``."""
    if plant.sensors is None:        # ideal: no inertial noise read
        return OnBoard(0, np.zeros(12), plant.sensor_static, np.zeros((1, 9)))
    # the run's own sensors: the plant's dynamics are shared by every sensor set with the same
    # low-pass, misalignment and axes (Sensors.dynamics), not the fusion time, gate or range
    onboard = replace(plant.sensors, sensors=sensors)
    return OnBoard(ONBOARD_MODES[sensors.kind], onboard.onboard_parameters(plant.dt), plant.sensor_static,
                   inertial_noise(sensors, plant.dt, n_samples))


def _initial_reading(plant, x0, noise0, sensors, onboard) -> np.ndarray:
    """The sensor reading at ``k = 0`` (noise sample 0 included), for the controller's bumpless reset."""
    return quantised(onboard.step(0, (plant.Cs @ x0)[plant.sensor_rows]) + noise0, sensors.resolutions())


def _run_reference(run: _Run, controller):
    plant, x0, f, n_steps = run.plant, run.x0, run.f, run.n_steps
    sensors, noise, drive, DLOG, ref_dev, u_ff, faults = (run.sensors, run.noise, run.drive, run.DLOG, run.ref_dev,
                                                          run.u_ff, run.faults)
    u_lim_act, divergence_angle = run.u_lim_act, run.divergence_angle
    ns = plant.Cs.shape[0]
    if drive is not None:
        from ..plant.drive_step import drive_step

        g_x = drive[1]
        if plant.modal:                     # the rows (nut speed, axial force) in the original coordinates
            g_x = (drive[1].reshape(2, -1) @ plant.V_inv).ravel()
    S = np.full((n_steps + 1, ns), np.nan)
    MEAS = np.full((n_steps + 1, run.theta_ref.shape[0]), np.nan)
    URAW = np.full(n_steps + 1, np.nan)
    UC = np.full(n_steps + 1, np.nan)
    STATUS = np.zeros(n_steps + 1)
    if ref_dev is None:
        ref_dev, u_ff = np.zeros((n_steps + 1, run.theta_ref.shape[0])), np.zeros(n_steps + 1)
    chain = SensorChain(sensors, plant.dt, n_steps + 1, noise, _onboard(plant, sensors, n_steps + 1))
    plan = None if faults.none else faults.plan(n_steps + 1, plant.dt)
    held = np.full(3, np.nan)
    rows = plant.sensor_rows
    Ad, Bd, Cs, Ds = plant.Ad, plant.Bd, plant.Cs, plant.Ds
    x = x0.copy()
    for k in range(n_steps + 1):
        s = Cs @ x
        S[k] = s
        bad = ~np.isfinite(s[:3]) | (np.abs(s[:3]) > divergence_angle)
        if np.any(bad):
            return S, MEAS, URAW, UC, STATUS, ((1, k, int(np.argmax(bad))), x)
        meas = chain.read(k, s[rows])
        if plan is not None:
            inject(plan[k], meas, held)
        MEAS[k] = meas
        u, STATUS[k] = python_command(controller, k, meas, ref_dev[k], u_ff[k])
        if drive is not None:
            ua = float(drive_step(u, x, f[k] if k < n_steps else 0.0, s, drive[0], g_x, DLOG[k]))
        else:
            ua = min(max(u, -u_lim_act), u_lim_act)
        URAW[k] = float(controller.signals.get("u_raw", u)) if controller is not None and hasattr(controller, "signals") else u
        UC[k] = u
        S[k] += Ds * ua
        if k == n_steps:
            break
        x = Ad @ x + Bd[:, 0] * ua + Bd[:, 1] * f[k]
    return S, MEAS, URAW, UC, STATUS, ((0, n_steps, -1), x)
