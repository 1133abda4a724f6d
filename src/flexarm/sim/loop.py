"""The fixed-step sampled-data closed loop on the test arm.

The plant ``x' = A x + B_u u_a + B_f f`` (``x = [dq, dq']``, plus the actuator-lag state when
``lag > 0``) is discretised *exactly* for a zero-order-hold command and force
(:func:`flexarm.linear.zoh`); :func:`simulate` takes the discretised plant
(``discrete=``, for example a workspace's, :mod:`flexarm.experiments.workspace`) or discretises it.
For speed, the discrete plant is brought to real modal (block-diagonal) form
``z = V^-1 x`` (:func:`scipy.linalg.cdf2rdf`), so that one sample costs a few flops per state, and
the whole per-sample loop (plant, sensors, controller in its split form, saturation, actuator)
runs compiled (:mod:`flexarm.sim._kernel`, numba).  The reference loop (``method="reference"``)
does the same in Python with the dense matrices and ``controller.step()``; the tests hold the two
together.

Controller protocol: ``dt`` [s], ``u_limit`` [N m] or None, ``reset(angles, u=0.0)``,
``step(angles) -> u`` (limited), ``theta_ref`` (3,) [rad], and for the compiled loop
``discrete_matrices()``: ``x_c[k+1] = Ac x_c + By y + Bu u``, ``u_raw = Cc x_c + Dy y`` with
``y = angles - theta_ref`` and ``u`` the limited command.  The compiled loop needs the state
``x_c`` right after ``reset``; it reads ``controller.state`` (or ``x``/``x_c``).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np
from scipy.linalg import cdf2rdf, eig

from ..arm import ActuatorSpec
from ..errors import ConfigError, DivergenceError
from ..linear import zoh
from ..plant import LinearisedArm, checked_actuator
from ..plant.drive import DRIVE_SIGNALS
from ..plant.drive_step import LOG as DRIVE_LOG
from ..plant.linearised import DRIVE_ROOT
from ..plant.impact import HalfSineImpact
from ..plant.sensor_faults import SensorFaults, faults_from_arm, inject
from ..plant.sensors import (ONBOARD_MODES, OnBoard, SensorChain, SensorDynamics, Sensors, inertial_noise,
                             sensor_dynamics, sensors_from_arm)
from .result import SIGNAL_UNITS, SimulationResult
from .tracking import Tracking

__all__ = ["DiscretePlant", "discretise", "simulate", "controller_split_form", "PLANT_SIGNALS", "plant_signals",
           "drive_parameters"]

# Every signal is logged per sample (about 20 float64 arrays): 5e6 samples is about 1 GB.
MAX_SAMPLES = 5_000_000

log = logging.getLogger(__name__)

# rows of the plant's signal matrix, in kernel order: the test arm's outputs (the first three are
# the sensor angles; dtheta1 is also the root angle), then the torque at O
PLANT_SIGNALS = ("dtheta1", "dtheta_A2", "dtheta_tip", "tip_deflection", "torque")
_TORQUE = PLANT_SIGNALS.index("torque")
#: Rows appended after :data:`PLANT_SIGNALS` when the sensors have dynamics (kind ``static`` or
#: ``dynamic``): per sensor its filtered specific force and rate, deviations from rest [m/s^2, rad/s].
SENSED_SIGNALS = tuple(f"sensed_{name}{i}" for i in (1, 2, 3) for name in ("fx", "fy", "rate"))


@dataclass(frozen=True, eq=False)
class DiscretePlant:
    """The test arm discretised for a zero-order-hold input at sample period ``dt``.

    Attributes
    ----------
    test_arm : LinearisedArm
    dt : float
        [s].
    lag : float
        Actuator time constant folded into the plant [s].
    Ad, Bd : numpy.ndarray
        ``x[k+1] = Ad x[k] + Bd [u_a, f]``; ``Bd`` is ``(nx, 2)``.
    Cs, Ds : numpy.ndarray
        Signals :data:`PLANT_SIGNALS` ``= Cs x + Ds u_a``.
    V, V_inv : numpy.ndarray or None
        Real modal transformation ``x = V z`` (None when the dense form is used).
    d0, dsup, dsub : numpy.ndarray
        Diagonal, super- and sub-diagonal of the block-diagonal modal ``Ad``.
    Bm, Cm : numpy.ndarray
        Input and signal matrices in the coordinates the kernel steps (modal or original).
    sensors : SensorDynamics or None
        The sensors' dynamics appended to the state (after the arm's and the lag's) and their
        readings appended to the signals (:data:`SENSED_SIGNALS`); None: the sensors read the
        true angles (rows 0..2).
    """

    test_arm: LinearisedArm
    dt: float
    lag: float
    Ad: np.ndarray
    Bd: np.ndarray
    Cs: np.ndarray
    Ds: np.ndarray
    V: np.ndarray | None
    V_inv: np.ndarray | None
    d0: np.ndarray
    dsup: np.ndarray
    dsub: np.ndarray
    Bm: np.ndarray
    Cm: np.ndarray
    sensors: SensorDynamics | None = None

    @property
    def sensor_rows(self) -> np.ndarray:
        """The signal rows the three sensors read (the true angles, or the sensed rows)."""
        return np.arange(3) if self.sensors is None else len(plant_signals(self.test_arm)) + np.arange(len(SENSED_SIGNALS))

    @property
    def sensor_static(self) -> np.ndarray:
        """The sensors' readings at rest [rad]."""
        if self.sensors is None:
            return np.asarray(self.test_arm.static_angles, dtype=float)
        return np.asarray(self.sensors.static_reading, dtype=float)

    @property
    def modal(self) -> bool:
        return self.V is not None

    @property
    def nx(self) -> int:
        return self.Ad.shape[0]

    def to_kernel(self, x: np.ndarray) -> np.ndarray:
        """Original state ``x`` to the kernel's coordinates."""
        return self.V_inv @ x if self.modal else np.array(x, dtype=float)


def continuous_plant(test_arm: LinearisedArm, lag: float = 0.0, sensors: SensorDynamics | None = None):
    """Continuous ``x' = A x + B [u, f]``, signals ``Cs x + Ds u_a`` (lag state after the arm's when
    ``lag > 0``; with ``sensors`` their states last and their readings as :data:`SENSED_SIGNALS`).

    The arm's signals are :func:`plant_signals` of the test arm (with a drive or a rocking chassis,
    the drive's :data:`~flexarm.plant.drive.DRIVE_SIGNALS` after the torque)."""
    A, B, Cs, Ds = _arm_plant(test_arm, lag)
    if sensors is None:
        return A, B, Cs, Ds
    # the inertial outputs y = C x_arm + D [u_a, f] drive the sensors: xs' = As xs + Bs y
    n2 = 2 * test_arm.n
    nx, ns = A.shape[0], sensors.ns
    io = sensors.inertial
    Cy = np.zeros((io.C.shape[0], nx))
    Cy[:, :n2] = io.C
    Dy = np.zeros((io.C.shape[0], 2))
    Dy[:, 1] = io.D[:, 1]
    if lag > 0.0:
        Cy[:, n2] = io.D[:, 0]                 # u_a is the lag state
    else:
        Dy[:, 0] = io.D[:, 0]
    Aa = np.block([[A, np.zeros((nx, ns))], [sensors.B @ Cy, sensors.A]])
    Ba = np.vstack([B, sensors.B @ Dy])
    ny = sensors.C.shape[0]
    Ca = np.block([[Cs, np.zeros((Cs.shape[0], ns))], [np.zeros((ny, nx)), sensors.C]])
    return Aa, Ba, Ca, np.concatenate([Ds, np.zeros(ny)])


def _arm_plant(test_arm: LinearisedArm, lag: float):
    n = test_arm.n
    A, B, Cq = test_arm.state_space()
    dl = test_arm.drive
    names = plant_signals(test_arm)
    torque_row = np.zeros(2 * n)
    feed = 1.0
    if dl is not None:
        torque_row, feed = np.array(dl.torque_row), dl.torque_feedthrough
        if lag > 0.0 and test_arm.root == DRIVE_ROOT:
            raise ConfigError("actuator.lag", lag, "0 s with a cylinder drive (its dynamics are the drive's)")
    elif test_arm.root == "locked":
        cyl = test_arm.arm.cylinder
        torque_row[0], torque_row[n] = -cyl.stiffness, -cyl.damping
    extra = np.zeros((0, 2 * n)) if dl is None else np.array(dl.rows)
    Ds = np.zeros(len(names))
    if lag > 0.0:
        nx = 2 * n + 1
        Aa = np.zeros((nx, nx))
        Aa[:2 * n, :2 * n] = A
        Aa[:2 * n, 2 * n] = B[:, 0]
        Aa[2 * n, 2 * n] = -1.0 / lag
        Ba = np.zeros((nx, 2))
        Ba[2 * n, 0] = 1.0 / lag
        Ba[:2 * n, 1] = B[:, 1]
        Cs = np.zeros((len(names), nx))
        Cs[:_TORQUE, :2 * n] = Cq
        Cs[_TORQUE, :2 * n] = torque_row
        Cs[_TORQUE, 2 * n] = feed
        Cs[_TORQUE + 1:, :2 * n] = extra
        return Aa, Ba, Cs, Ds
    Cs = np.vstack([Cq, torque_row, extra])
    Ds[_TORQUE] = feed
    return A, B, Cs, Ds


def plant_signals(test_arm: LinearisedArm) -> tuple[str, ...]:
    """The rows of the loop's signal matrix for ``test_arm``: :data:`PLANT_SIGNALS`, and with a
    drive or a rocking chassis :data:`flexarm.plant.drive.DRIVE_SIGNALS` after them."""
    return PLANT_SIGNALS + (DRIVE_SIGNALS if test_arm.drive is not None else ())


def drive_parameters(plant: "DiscretePlant") -> tuple[np.ndarray, np.ndarray] | None:
    """The drive step's parameters and its row ``g`` (:mod:`flexarm.plant.drive_step`) for a plant
    driven by an electric cylinder; None for the others."""
    arm = plant.test_arm
    if arm.root != DRIVE_ROOT:
        return None
    dl, drive = arm.drive, arm.arm.drive
    names = plant_signals(arm)
    i_v = names.index("nut_speed")
    c_v = plant.Cs[i_v]
    V = plant.V if plant.modal else np.eye(plant.nx)
    g = c_v @ plant.Ad @ V
    b, h = float(c_v @ plant.Bd[:, 0]), float(c_v @ plant.Bd[:, 1])
    lo, hi = drive.stroke
    par = np.array([dl.motor_stall_force, dl.static_force, drive.nut_friction, lo - dl.static_length,
                    hi - dl.static_length, b, h, names.index("drive_force"), names.index("nut_travel"), i_v, 0.0,
                    drive.speed, 1.0 if drive.hydraulic else 0.0, drive.force_limit, drive.deadband])
    return par, np.ascontiguousarray(g)


def discretise(test_arm: LinearisedArm, dt: float, lag: float = 0.0, sensors: Sensors | None = None) -> DiscretePlant:
    """Exact zero-order-hold discretisation of the test arm (with the sensors' dynamics, if any).

    Parameters
    ----------
    test_arm : LinearisedArm
    dt : float
        Sample period [s].
    lag : float
        Actuator first-order time constant [s] (0: none).
    sensors : Sensors, optional
        Sensors whose kind has dynamics (``static``, ``dynamic``): appended to the plant
        (:func:`flexarm.plant.sensors.sensor_dynamics`).  None or ``ideal``: none.
    """
    if not (np.isfinite(dt) and dt > 0.0):
        raise ConfigError("dt", dt, "a sample period > 0 s")
    dynamics = None if sensors is None else sensor_dynamics(test_arm, sensors)
    A, B, Cs, Ds = continuous_plant(test_arm, lag, dynamics)
    nx = A.shape[0]
    Ad, Bd = zoh(A, B, dt)
    V = V_inv = None
    try:
        w, v = eig(Ad)
        lam_r, V_r = cdf2rdf(w, v)
        V_inv_r = np.linalg.inv(V_r)
        err = np.linalg.norm(V_r @ lam_r @ V_inv_r - Ad) / np.linalg.norm(Ad)
        cond = np.linalg.cond(V_r)
        if err < 1e-10 and cond < 1e8:
            V, V_inv = V_r, V_inv_r
            d0 = np.ascontiguousarray(np.diag(lam_r))
            dsup = np.concatenate([np.diag(lam_r, 1), [0.0]])
            dsub = np.concatenate([[0.0], np.diag(lam_r, -1)])
            Bm = V_inv @ Bd
            Cm = Cs @ V
        else:
            log.info("modal form rejected (reconstruction %.2g, condition %.2g): dense loop", err, cond)
    except (np.linalg.LinAlgError, ValueError) as exc:  # pragma: no cover - defensive
        log.info("modal form failed (%s): dense loop", exc)
    if V is None:
        d0 = dsup = dsub = np.zeros(nx)
        Bm, Cm = Bd.copy(), Cs.copy()
    return DiscretePlant(test_arm, float(dt), float(lag), Ad, Bd, Cs, Ds, V, V_inv, d0, dsup, dsub,
                         np.ascontiguousarray(Bm), np.ascontiguousarray(Cm), dynamics)


# ----------------------------------------------------------------------------- controllers


@dataclass(frozen=True)
class SplitForm:
    """A linear controller in the split form the compiled loop runs (see module docstring)."""

    Ac: np.ndarray
    By: np.ndarray
    Bu: np.ndarray
    Cc: np.ndarray
    Dy: np.ndarray
    x0: np.ndarray


def _get(obj, *names):
    for name in names:
        if isinstance(obj, dict) and name in obj:
            return obj[name]
        if hasattr(obj, name):
            return getattr(obj, name)
    return None


def controller_split_form(controller) -> SplitForm:
    """Read ``controller.discrete_matrices()`` and the state after ``reset`` into a :class:`SplitForm`."""
    dm = controller.discrete_matrices()
    if isinstance(dm, (tuple, list)) and not hasattr(dm, "Ac"):
        parts = list(dm)
        if len(parts) < 5:
            raise ConfigError("controller.discrete_matrices()", f"{len(parts)} items", "(Ac, By, Bu, Cc, Dy)")
        Ac, By, Bu, Cc, Dy = parts[:5]
        x0 = parts[5] if len(parts) > 5 else None
    else:
        Ac, By, Bu, Cc, Dy = (_get(dm, n) for n in ("Ac", "By", "Bu", "Cc", "Dy"))
        x0 = _get(dm, "x0", "x_c", "state")
    if x0 is None:
        x0 = _get(controller, "state", "x_c", "x")
    if any(m is None for m in (Ac, By, Bu, Cc, Dy)) or x0 is None:
        raise ConfigError("controller", type(controller).__name__,
                          "a controller with discrete_matrices() (Ac, By, Bu, Cc, Dy) and its state after reset()")
    Ac = np.atleast_2d(np.asarray(Ac, dtype=float))
    nc = Ac.shape[0]
    By = np.asarray(By, dtype=float).reshape(nc, 3)
    Bu = np.asarray(Bu, dtype=float).reshape(nc)
    Cc = np.asarray(Cc, dtype=float).reshape(nc)
    Dy = np.asarray(Dy, dtype=float).reshape(3)
    x0 = np.asarray(x0, dtype=float).reshape(nc)
    return SplitForm(*(np.ascontiguousarray(a) for a in (Ac, By, Bu, Cc, Dy, x0)))


# ----------------------------------------------------------------------------- the sensor-fault guard


def controller_guard(controller, meas0):
    """``(parameters, guard state after the reset, Ry)`` of the controller's sensor-fault guard for the
    compiled loop (:mod:`flexarm.controllers.sensor_faults`), the controller reset from ``meas0``.

    A controller object without a policy of its own gets a transparent guard (never safe)."""
    from ..controllers import sensor_faults as sf
    from ..controllers.base import start_map

    if controller is None:
        return sf.transparent_parameters(), sf.new_guard(), np.zeros((1, 3))
    params = getattr(controller, "fault_parameters", None)
    if params is None:
        controller.reset(meas0, 0.0)
        g = sf.new_guard()
        p = sf.transparent_parameters()
        sf.guard_reset(np.asarray(meas0, dtype=float), np.asarray(controller.theta_ref, dtype=float), p, g,
                       np.empty(3))
        return p, g, np.zeros((controller_split_form(controller).x0.shape[0], 3))
    Ry, _ = start_map(controller)
    controller.reset(meas0, 0.0)
    # the guard in the loop's coordinates (a view that shifts the readings, such as the sweep's aimed
    # controller, keeps its own guard on the shifted ones): the same reset on the loop's first reading
    p = np.asarray(params, dtype=float)
    g = sf.new_guard()
    sf.guard_reset(np.asarray(meas0, dtype=float), np.asarray(controller.theta_ref, dtype=float), p, g, np.empty(3))
    return p, g, Ry


def _status_word(controller) -> int:
    status = getattr(controller, "status", None)
    return int(getattr(status, "word", 0) or 0)


def fault_summary(status: np.ndarray, dt: float) -> dict:
    """What the sensor-fault guard did in a run: ``faulty_samples`` (a reading rejected or a sensor
    stuck), ``safe_samples``, ``safe_time`` [s], ``recoveries``."""
    from ..controllers import sensor_faults as sf

    w = np.asarray(status, dtype=np.int64)
    faulty = (w & (sf.FAULT_1 | sf.FAULT_2 | sf.FAULT_3 | sf.STUCK)) != 0
    safe = (w & sf.SAFE) != 0
    return {"faulty_samples": int(faulty.sum()), "safe_samples": int(safe.sum()), "safe_time": float(safe.sum() * dt),
            "recoveries": int(((w & sf.RECOVERED) != 0).sum()),
            "command_faults": int(((w & sf.COMMAND_FAULT) != 0).sum())}


# ----------------------------------------------------------------------------- the loop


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


def simulate(test_arm: LinearisedArm, controller=None, duration: float = 10.0, *, dt: float | None = None,
             impact: HalfSineImpact | None = None, force: np.ndarray | None = None,
             actuator: ActuatorSpec | None = None, sensors: Sensors | None = None,
             initial_state: np.ndarray | None = None, divergence_angle: float = np.radians(45.0),
             method: str = "compiled", raise_on_divergence: bool = False, name: str | None = None,
             impact_position_check: bool = True, discrete: DiscretePlant | None = None,
             hold_drive: bool = False, tracking: Tracking | None = None,
             sensor_faults: SensorFaults | None = None) -> SimulationResult:
    """Run the sampled closed loop from the static state (or ``initial_state``).

    Parameters
    ----------
    test_arm : LinearisedArm
        The plant (its ``root`` decides torque-driven or motor-locked).
    controller : object or None
        A controller following the protocol of this module; None runs with ``u = 0``.
    duration : float
        Simulated time [s].
    dt : float, optional
        Sample period [s]; defaults to ``controller.dt``, else the arm's sensor rate.
    impact : HalfSineImpact, optional
        The impact force (its ``position`` must be the test arm's ``force_position``).
    force : numpy.ndarray, optional
        Instead of ``impact``: the mean force of each sample [N], ``(n_steps,)``.
    actuator : flexarm.arm.ActuatorSpec, optional
        Default: the arm file's (limit and lag).
    sensors : Sensors, optional
        Default: the arm file's.
    sensor_faults : SensorFaults, optional
        Faults injected into the readings (:mod:`flexarm.plant.sensor_faults`); default: the arm
        file's ``[sensors]`` fault options.  ``info["sensor_faults"]`` reports what the controller's
        guard did (faulty samples, time in safe mode).
    initial_state : numpy.ndarray, optional
        ``x(0) = [dq, dq']`` (``(2n,)``) deviation from the static state.
    divergence_angle : float
        A tilt-angle deviation beyond this [rad] (or a non-finite value) ends the run as diverged.
    method : str
        ``"compiled"`` (numba, default) or ``"reference"`` (Python, calls ``controller.step``).
    raise_on_divergence : bool
        Raise :class:`DivergenceError` instead of flagging the result.
    name : str, optional
        Controller name in the result.
    discrete : DiscretePlant, optional
        ``test_arm`` already discretised at ``dt`` with the actuator's lag (default: :func:`discretise` here).
    hold_drive : bool
        With an electric cylinder (root ``"drive"``): hold its nut still whatever the command and
        the load (the motor locked, as a brake would).
    tracking : Tracking, optional
        A planned move: the target's deviation from ``controller.theta_ref`` and the feedforward per
        sample (:mod:`flexarm.sim.tracking`); default: the constant target, no feedforward.

    Returns
    -------
    SimulationResult
        ``info["final_state"]`` holds the plant state (``[dq, dq']``, plus the lag state) at the
        last sample (or at the divergence).
    """
    if method not in ("compiled", "reference"):
        raise ConfigError("method", method, 'one of "compiled", "reference"')
    if controller is not None:
        cdt = float(controller.dt)
        if dt is not None and abs(dt - cdt) > 1e-12 * cdt:
            raise ConfigError("dt", dt, f"the controller's sample period {cdt:g} s")
        dt = cdt
    elif dt is None:
        dt = test_arm.arm.sensors.dt
    if not (np.isfinite(duration) and duration > 0.0):
        raise ConfigError("duration", duration, "a duration > 0 s")
    if not divergence_angle > 0.0:
        raise ConfigError("divergence_angle", divergence_angle, "an angle > 0 rad")
    if impact is not None and impact_position_check and abs(impact.position - test_arm.force_position) > 1e-9:
        raise ConfigError("impact.position", impact.position,
                          f"the test arm's force position {test_arm.force_position:g} m (build it with that point)")
    actuator = checked_actuator(test_arm.arm.actuator if actuator is None else actuator)
    sensors = sensors_from_arm(test_arm.arm) if sensors is None else sensors
    faults = faults_from_arm(test_arm.arm) if sensor_faults is None else sensor_faults
    if not isinstance(faults, SensorFaults):
        raise ConfigError("sensor_faults", type(faults).__name__, "a SensorFaults (flexarm.plant.sensor_faults)")
    n_steps = int(round(min(duration / dt, 2.0 * MAX_SAMPLES)))  # 1e308 s: beyond the cap, not an overflow
    if n_steps < 10:
        raise ConfigError("duration", duration, f"at least 10 sample periods ({10 * dt:g} s at dt = {dt:g} s)")
    if n_steps > MAX_SAMPLES:
        raise ConfigError("duration / dt", f"{duration:g} s / {dt:g} s",
                          f"at most {MAX_SAMPLES:.0e} samples in one run (shorten the run or lower the rate)")
    if discrete is not None and (discrete.test_arm is not test_arm or abs(discrete.dt - dt) > 1e-12 * dt
                                 or discrete.lag != actuator.lag):
        raise ConfigError("discrete", f"dt {discrete.dt:g} s, lag {discrete.lag:g} s",
                          f"test_arm discretised at dt = {dt:g} s with the actuator lag {actuator.lag:g} s")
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
    u_lim_ctrl = np.inf
    theta_ref = y_static.copy()
    if controller is not None:
        if controller.u_limit is not None:
            u_lim_ctrl = float(controller.u_limit)
        theta_ref = np.asarray(controller.theta_ref, dtype=float).reshape(3)
    u_lim_act = float(actuator.torque_limit)
    if tracking is not None and not isinstance(tracking, Tracking):
        raise ConfigError("tracking", type(tracking).__name__, "a flexarm.sim.Tracking")
    ref_dev, u_ff = (np.zeros((n_steps + 1, 3)), np.zeros(n_steps + 1)) if tracking is None \
        else tracking.padded(n_steps + 1)
    drive = drive_parameters(plant)
    if drive is not None:
        u_lim_act = 1.0                  # the duty
        drive[0][10] = 1.0 if hold_drive else 0.0
    DLOG = np.zeros((n_steps + 1, len(DRIVE_LOG) if drive is not None else 1))

    started = time.perf_counter()
    if method == "compiled":
        S, MEAS, URAW, UC, STATUS, status = _run_compiled(plant, controller, x0, f, n_steps, theta_ref, u_lim_ctrl,
                                                           u_lim_act, sensors, noise, divergence_angle, drive, DLOG,
                                                           ref_dev, u_ff, faults)
    else:
        S, MEAS, URAW, UC, STATUS, status = _run_reference(plant, controller, x0, f, n_steps, theta_ref,
                                                            u_lim_act, sensors, noise, divergence_angle, drive, DLOG,
                                                            ref_dev, u_ff, faults)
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
        "meas1": MEAS[:, 0], "meas2": MEAS[:, 1], "meas3": MEAS[:, 2],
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
    ctrl_name = name if name is not None else ("none" if controller is None else type(controller).__name__)
    div_signal = PLANT_SIGNALS[i_div] if diverged else None
    div_time = float(t[k_div]) if diverged else float("nan")
    log.info("simulated %s on %s arm: %.4g s in %.3g s wall (%s)%s", ctrl_name, test_arm.root, duration,
             elapsed, method, f", diverged at {div_time:.3f} s ({div_signal})" if diverged else "")
    if diverged and raise_on_divergence:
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


def _run_compiled(plant, controller, x0, f, n_steps, theta_ref, u_lim_ctrl, u_lim_act, sensors, noise,
                  divergence_angle, drive, DLOG, ref_dev, u_ff, faults):
    from ._kernel import run_loop

    ns = plant.Cm.shape[0]
    S = np.empty((n_steps + 1, ns))
    MEAS = np.empty((n_steps + 1, 3))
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
        prediction = (False, np.zeros((3, split.x0.shape[0]))) if Cp is None else (
            True, np.asarray(Cp, dtype=float).reshape(3, split.x0.shape[0]))
        ctrl = (True, split.Ac, split.By, split.Bu, split.Cc, split.Dy, split.x0)
    else:
        z1 = np.zeros(1)
        ctrl = (False, np.zeros((1, 1)), np.zeros((1, 3)), z1, z1, np.zeros(3), z1)
        guard = controller_guard(None, None)
        prediction = (False, np.zeros((3, 1)))
    SH = np.zeros((n_steps + 1, 3))
    z0 = plant.to_kernel(x0)
    # fresh, writable, C-ordered float arrays everywhere: one compiled signature only
    arr = lambda a: np.array(a, dtype=np.float64, order="C", copy=True)  # noqa: E731
    status = run_loop(bool(plant.modal), arr(plant.d0), arr(plant.dsup), arr(plant.dsub), arr(plant.Ad),
                      arr(plant.Bm[:, 0]), arr(plant.Bm[:, 1]), arr(plant.Cm), arr(plant.Ds), arr(z0), arr(f),
                      int(n_steps), ctrl[0], *(arr(a) for a in ctrl[1:]), float(u_lim_ctrl), float(u_lim_act),
                      arr(plant.sensor_static), arr(theta_ref), arr(ref_dev), arr(u_ff), arr(noise),
                      float(sensors.quantisation),
                      int(sensors.delay_samples(plant.dt)), int(sensors.hold_samples(plant.dt)),
                      float(divergence_angle), *(arr(a) for a in guard), S, MEAS, URAW, UC, STATUS, ZF,
                      np.ascontiguousarray(plant.sensor_rows, dtype=np.int64), drive is not None,
                      *((arr(drive[0]), arr(drive[1])) if drive is not None else (np.zeros(15), np.zeros(1))), DLOG,
                      not faults.none, arr(plan), int(onboard.mode), arr(onboard.p), arr(onboard.noise), SH,
                      prediction[0], arr(prediction[1]))
    final = plant.V @ ZF if plant.modal else ZF
    return S, MEAS, URAW, UC, STATUS, (status, final)


def _onboard(plant, sensors, n_samples) -> OnBoard:
    """The sensors' on-board computation for a run of ``n_samples``."""
    if plant.sensors is None:
        return OnBoard(0, np.zeros(11), plant.sensor_static, np.zeros((n_samples, 9)))
    return OnBoard(ONBOARD_MODES[sensors.kind], plant.sensors.onboard_parameters(plant.dt), plant.sensor_static,
                   inertial_noise(sensors, plant.dt, n_samples))


def _initial_reading(plant, x0, noise0, sensors, onboard) -> np.ndarray:
    """The sensor reading at ``k = 0`` (noise sample 0 included), for the controller's bumpless reset."""
    v = onboard.step(0, (plant.Cs @ x0)[plant.sensor_rows]) + noise0
    q = sensors.quantisation
    return np.round(v / q) * q if q > 0.0 else v


def _run_reference(plant, controller, x0, f, n_steps, theta_ref, u_lim_act, sensors, noise,
                   divergence_angle, drive, DLOG, ref_dev, u_ff, faults):
    ns = plant.Cs.shape[0]
    if drive is not None:
        from ..plant.drive_step import drive_step

        g_x = drive[1] @ plant.V_inv if plant.modal else drive[1]   # the row in the original coordinates
    S = np.full((n_steps + 1, ns), np.nan)
    MEAS = np.full((n_steps + 1, 3), np.nan)
    URAW = np.full(n_steps + 1, np.nan)
    UC = np.full(n_steps + 1, np.nan)
    STATUS = np.zeros(n_steps + 1)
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
        if controller is None:
            u = float(u_ff[k])
        else:
            if k == 0:
                controller.reset(meas, 0.0)
            u = float(controller.step(meas - ref_dev[k])) + float(u_ff[k])
            STATUS[k] = _status_word(controller)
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
