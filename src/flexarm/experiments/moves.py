"""A luffing move on the test arm: planned, fed forward and tracked, and what it leaves behind.

:func:`run_move` moves the arm from one elevation to another in a given time with one profile
(:data:`PROFILES`) and one case of the controller registry holding it:

- ``flat``: the flat output's rest-to-rest polynomial (:func:`flexarm.planning.plan_flat`) on the
  design model, its reference state and its feedforward input;
- ``trapezoid`` (``ramp``): the operator's constant speed with acceleration ramps of a quarter of
  the move time, the design model's static shape as the reference and the static holding torque as
  the feedforward (:func:`flexarm.planning.plan_quasi_static`);
- ``zv``, ``zvd``, ``ei``: the same trapezoid shaped by the input shaper designed on the design
  model's first mode with the root held, at the middle of the move, and shortened by the shaper's
  length so that every profile ends at the same time.

On an arm with an electric cylinder the loop is still the torque-driven one (the cylinder's own
dynamics and its duty command are not in it): the cylinder's no-load speed is checked on the root's
motion (:func:`speed_bound_time` is the bound it sets alone).

The move is planned for the flat output ``F``: its change is the one that, in the design model's
static shape, moves rod 1 (whose angle is the elevation) from ``from_deg`` to ``to_deg``.  The
plant is the linearised test arm at the start elevation (torque-driven root), or the Exudyn arm,
which really travels the move; the design models are the arm file's, at the start elevation.
With ``schedule`` (the default on Exudyn) the plan's static part follows the design mechanism's
exact statics along the move, and the flat plan's dynamics its linearisations over the move,
interpolated (:func:`flexarm.planning.plan_scheduled`); ``docs/moves.md`` has what each needs.  ``tip_mass`` hangs an unknown mass at the tip of the plant only: the plan, the shaper and
the controller still know the nominal arm.

Every profile's reference and feedforward are handed to the loop as a :class:`flexarm.sim.Tracking`
(the controller works on the deviation from the plan).  The metrics (:class:`MoveMetrics`) read
the tip angle about its final static value (the mean of the last second of the run).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError
from ..signals import settling_time
from .workspace import Workspace

__all__ = ["PROFILES", "ALIASES", "MoveMetrics", "MoveResult", "run_move", "move_plan", "shortest_move_time",
           "speed_bound_time"]

PROFILES = ("flat", "trapezoid", "zv", "zvd", "ei")
#: Other names the command line accepts.
ALIASES = {"ramp": "trapezoid"}
#: Acceleration (and braking) ramp of the trapezoid, as a fraction of its duration.
RAMP_FRACTION = 0.25
#: Of the command limit, what the flat feedforward may use at its peak (the rest is the feedback's).
FEEDFORWARD_SHARE = 0.8
#: Elevations of the schedule over a move (``schedule=True``).
SCHEDULE_POINTS = 7
#: The plants a move runs on.
PLANTS = ("linear", "exudyn")
#: Of the cylinder's no-load speed, what the flat plan's root motion may use at its peak.
SPEED_SHARE = 0.95


@dataclass(frozen=True)
class MoveMetrics:
    """What a move leaves (angles [deg], times [s] from the start of the move, torques [N m]).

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
        Peak ``|u|`` (feedforward and feedback) [N m].
    peak_speed_deg_s : float
        Peak root (rod 1) angular speed [deg/s].
    peak_speed_mm_s : float or None
        Peak extension speed of the arm file's electric cylinder for that root motion [mm/s] (None:
        the drive is an ideal torque).
    limits_held : bool
        No sample at the command limit, the cylinder (if any) never faster than its no-load
        speed, and the run did not diverge.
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
    limits_held: bool
    final_tip_deg: float

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True, eq=False)
class MoveResult:
    """One move (module text).

    Attributes
    ----------
    profile : str
    from_deg, to_deg : float
        Start and target elevation [deg].
    time_s : float
        The move time [s].
    plant : str
        ``"linear"`` or ``"exudyn"``.
    controller : str
        The case.
    tip_mass : float
        The unknown mass at the plant's tip [kg].
    plan : flexarm.planning.MovePlan
    shaper : flexarm.planning.Shaper or None
    result : flexarm.sim.SimulationResult
    target : numpy.ndarray
        ``(m, 3)`` the planned tilt readings per sample [rad] (absolute).
    metrics : MoveMetrics
    scheduled : bool
        Planned along the exact statics over the move (``schedule=True``).
    """

    profile: str
    from_deg: float
    to_deg: float
    time_s: float
    plant: str
    controller: str
    tip_mass: float
    plan: object
    shaper: object
    result: object
    target: np.ndarray
    metrics: MoveMetrics
    scheduled: bool = False

    def as_dict(self) -> dict:
        """The JSON of ``flexarm move --json``."""
        return {"profile": self.profile, "from_deg": self.from_deg, "to_deg": self.to_deg, "time_s": self.time_s,
                "plant": self.plant, "controller": self.controller, "tip_mass": self.tip_mass,
                "scheduled": self.scheduled,
                "shaper": None if self.shaper is None else {
                    "name": self.shaper.name, "frequency_hz": self.shaper.omega / (2 * math.pi),
                    "damping": self.shaper.zeta, "amplitudes": self.shaper.amplitudes.tolist(),
                    "times_s": self.shaper.times.tolist()},
                "metrics": self.metrics.as_dict()}


def _profile(profile: str) -> str:
    name = ALIASES.get(profile, profile)
    if name not in PROFILES:
        raise ConfigError("profile", profile, f"one of {', '.join(PROFILES + tuple(ALIASES))}")
    return name


def _elevations(from_deg: float, to_deg: float, time: float) -> None:
    for field, v in (("from", from_deg), ("to", to_deg)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and -90.0 < v < 90.0):
            raise ConfigError(field, v, "an elevation in (-90, 90) deg")
    if from_deg == to_deg:
        raise ConfigError("to", to_deg, f"an elevation other than the start, {from_deg:g} deg")
    if not (isinstance(time, (int, float)) and math.isfinite(time) and time > 0.0):
        raise ConfigError("time", time, "a move time > 0 s")


def elevation_schedule(design: Workspace, theta_a: float, theta_b: float, grid: int = SCHEDULE_POINTS):
    """The design's equivalent mechanism at rest and linearised on ``grid`` rod-1 angles between
    ``theta_a`` and ``theta_b`` [rad] (:class:`flexarm.planning.ElevationSchedule`)."""
    from ..equivalent.linearize import linearize
    from ..equivalent.statics import static_state
    from ..flatness import flat_output
    from ..planning import ElevationSchedule

    model = design.fit.model
    e = np.linspace(min(theta_a, theta_b), max(theta_a, theta_b), grid)
    statics = [static_state(model, float(x)) for x in e]
    flats = tuple(flat_output(linearize(model, st)) for st in statics)
    return ElevationSchedule(e, np.array([st.angles for st in statics]), np.array([st.holding_torque for st in statics]),
                             flats)


def _scheduled(plan, flat, schedule, theta0: float, dtheta: float, transition, time: float):
    """``plan`` with its static part along the schedule's exact statics (deviations from ``theta0``)."""
    from ..planning import MovePlan, plan_scheduled, static_path

    q0, _, tau0 = static_path(schedule, np.array([theta0]))
    if transition is None:  # the flat plan: statics and dynamics scheduled
        sp = plan_scheduled(schedule, theta0, theta0 + dtheta, time, plan.t)
        return MovePlan(plan.t, plan.F, sp.angles - q0, sp.rates, sp.torque - tau0[0], plan.duration, plan.delta,
                        plan.profile)
    x = transition.derivatives
    qs, dqs, tau = static_path(schedule, theta0 + dtheta * x[0])
    u = tau - tau0[0] + flat.a[1] * plan.delta * x[2]
    return MovePlan(plan.t, plan.F, qs - q0, dqs * (dtheta * x[1])[:, None], u, plan.duration, plan.delta,
                    plan.profile)


def move_plan(design: Workspace, profile: str, delta: float, time: float, t, mid_elevation: float | None = None,
              schedule=None, dtheta: float | None = None):
    """The plan of ``profile`` on ``design``'s model (module text) and its shaper (or None).

    ``mid_elevation`` [rad]: where the shaper's mode is taken (default: the design's own elevation).
    ``schedule`` (:func:`elevation_schedule`, with the root's change ``dtheta`` [rad]): the static
    part along the mechanism's exact statics, and for ``flat`` the dynamics scheduled too.
    """
    from ..planning import design_mode, design_shaper, plan_flat, plan_quasi_static, shaped, trapezoid_transition

    profile = _profile(profile)
    flat = design.flat
    shaper = None
    if profile == "flat":
        plan, transition = plan_flat(flat, delta, time, t), None
    else:
        if profile == "trapezoid":
            transition = trapezoid_transition(t, time, RAMP_FRACTION)
        else:
            at = design if mid_elevation is None else Workspace(
                design.arm.with_elevation_deg(math.degrees(mid_elevation)), design.gains)
            omega, zeta = design_mode(at.design_model().linear, "clamped")
            shaper = design_shaper(profile, omega, zeta)
            transition = shaped(shaper, t, time, RAMP_FRACTION)
        plan = plan_quasi_static(flat, delta, transition, profile)
    if schedule is not None:
        plan = _scheduled(plan, flat, schedule, design.arm.elevation, dtheta, transition, time)
    return plan, shaper


def _shortest_flat_time(design: Workspace, delta: float, u_limit: float, share: float = FEEDFORWARD_SHARE,
                        dt: float = 1e-3, arm: ArmSpec | None = None) -> float:
    """The shortest flat move of ``delta`` [rad] whose feedforward peaks at ``share * u_limit`` [s]
    and whose root motion keeps the arm file's cylinder (if any) within :data:`SPEED_SHARE` of its
    no-load speed
    (bisection; ``inf`` when the static holding torque alone exceeds it).  ``arm``: the arm with its
    drive at the start elevation (default the design's)."""
    from ..planning import plan_flat

    cap = share * u_limit
    flat = design.flat
    if abs(flat.a[0] * delta) >= cap:
        return math.inf
    arm = design.arm if arm is None else arm
    v_max = SPEED_SHARE * arm.drive.no_load_speed if arm.drive.is_cylinder else math.inf

    def peak(T):
        p = plan_flat(flat, delta, T, np.linspace(0.0, T, 2001))
        over = float(np.max(np.abs(p.u_ff))) / cap
        cyl = _cylinder_speed(arm, arm.elevation + p.angles[:, 0], p.rates[:, 0])
        if cyl is not None:
            over = max(over, float(np.max(np.abs(cyl))) / v_max)
        return over * cap

    lo, hi = 1e-2, 1.0
    while peak(hi) > cap:
        lo, hi = hi, 2.0 * hi
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if peak(mid) > cap else (lo, mid)
    return math.ceil(hi / dt) * dt


def _setup(arm, from_deg: float, to_deg: float, controller: str, tip_mass: float, gains):
    """The design and plant workspaces, the spec, the controller, the F change [rad] and the command limit."""
    base = arm.arm if isinstance(arm, Workspace) else arm
    if not isinstance(base, ArmSpec):
        raise ConfigError("arm", type(arm).__name__, "an ArmSpec or a Workspace")
    gains = (arm.gains if isinstance(arm, Workspace) else None) if gains is None else gains
    if base.drive.is_cylinder:  # the loop is the torque-driven one; the cylinder's speed is checked on the motion
        from dataclasses import replace

        from ..arm import DriveSpec

        nominal = replace(base, drive=DriveSpec()).with_elevation_deg(from_deg)
        gains = None if isinstance(arm, Workspace) and gains is arm.gains else gains
    else:
        nominal = base.with_elevation_deg(from_deg)
    design = Workspace(nominal, gains)
    plant = design if tip_mass == 0.0 else Workspace(nominal.with_tip_mass(nominal.tip_mass + tip_mass), design.gains)
    spec = design.spec(controller)
    if spec.ROOT != "torque":
        raise ConfigError("controller", controller, "a case that drives the root (not the motor-locked 'free')")
    ctrl = design.controller(spec, plant.theta_ref("static"))
    if ctrl is None:
        raise ConfigError("controller", controller, "a case with a controller")
    # the elevation is rod 1's: F changes by what moves rod 1 by to - from in the model's static shape
    delta = math.radians(to_deg - from_deg) / float(design.flat.angles(np.eye(design.flat.n)[0])[0])
    u_limit = min(float(base.actuator.torque_limit), float(ctrl.u_limit or math.inf))
    return base, design, plant, ctrl, delta, u_limit


def _drive_arm(base: ArmSpec, from_deg: float) -> ArmSpec:
    return base.with_elevation_deg(from_deg)


def shortest_move_time(arm: ArmSpec | Workspace, from_deg: float, to_deg: float, controller: str = "adrc_tuned",
                       gains=None) -> float:
    """The shortest time [s] of a flat move ``from_deg -> to_deg`` [deg] whose feedforward stays
    within :data:`FEEDFORWARD_SHARE` of the command limit (``inf``: none does)."""
    _elevations(from_deg, to_deg, 1.0)
    _, design, _, ctrl, delta, u_limit = _setup(arm, from_deg, to_deg, controller, 0.0, gains)
    base = arm.arm if isinstance(arm, Workspace) else arm
    return _shortest_flat_time(design, delta, u_limit, dt=float(ctrl.dt), arm=_drive_arm(base, from_deg))


def _cylinder_speed(arm: ArmSpec, angle: np.ndarray, rate: np.ndarray) -> np.ndarray | None:
    """The cylinder's extension speed ``dL/dt = r(angle) angle'`` [m/s] (None: no cylinder)."""
    drive = arm.drive
    if not drive.is_cylinder:
        return None
    r = np.array([drive.moment_arm(float(a), arm.root.length) for a in angle])
    return r * rate


def speed_bound_time(arm: ArmSpec | Workspace, from_deg: float, to_deg: float) -> float | None:
    """The shortest time of any move ``from_deg -> to_deg`` [deg] with the cylinder at its no-load
    speed all the way, ``int |r(theta)| / v dtheta`` [s] (None: the drive is an ideal torque)."""
    arm = arm.arm if isinstance(arm, Workspace) else arm
    drive = arm.drive
    if not drive.is_cylinder:
        return None
    th = np.radians(np.linspace(from_deg, to_deg, 2001))
    r = np.abs([drive.moment_arm(float(a), arm.root.length) for a in th])
    return float(abs(np.trapezoid(r, th)) / drive.no_load_speed)


def _metrics(res, target: np.ndarray, time: float, u_limit: float, arm: ArmSpec) -> MoveMetrics:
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
    cyl = _cylinder_speed(arm, res.signals["theta1"], speed)
    cyl_peak = None if cyl is None else float(np.max(np.abs(cyl)))
    speed_ok = cyl is None or cyl_peak <= arm.drive.no_load_speed
    m = min(len(t), target.shape[0])
    return MoveMetrics(
        residual_peak_deg=float(np.degrees(np.max(np.abs(dev[after])))),
        residual_rms_deg=float(np.degrees(np.sqrt(np.mean(dev[after] ** 2)))),
        within_1deg_s=within(1.0), within_half_deg_s=within(0.5), within_tenth_deg_s=within(0.1),
        tracking_error_deg=float(np.degrees(np.max(np.abs(tip[:m][during[:m]] - target[:m, 2][during[:m]])))),
        peak_command=float(np.max(np.abs(u))),
        peak_speed_deg_s=float(np.degrees(np.max(np.abs(speed)))),
        peak_speed_mm_s=None if cyl_peak is None else 1e3 * cyl_peak,
        limits_held=bool(not res.diverged and np.max(np.abs(u)) < u_limit * (1.0 - 1e-9) and speed_ok),
        final_tip_deg=math.degrees(final))


def run_move(arm: ArmSpec | Workspace, from_deg: float, to_deg: float, time: float, profile: str = "flat",
             controller: str = "adrc_tuned", *, tip_mass: float = 0.0, tail: float = 10.0, gains=None,
             check_limits: bool = True, plant: str = "linear", schedule: bool | None = None,
             exudyn_options=None) -> MoveResult:
    """Move ``arm`` from ``from_deg`` to ``to_deg`` [deg] in ``time`` [s] (module text).

    Parameters
    ----------
    arm : ArmSpec or Workspace
        The nominal arm (a workspace's arm; its elevation is replaced by ``from_deg``).
    profile : str
        One of :data:`PROFILES` (or ``ramp``).
    controller : str
        A case of the registry with a torque-driven root (not ``free``).
    tip_mass : float
        Unknown mass hung at the plant's tip [kg] (the design does not know it).
    tail : float
        Simulated time after the move [s] (at least 2 s).
    gains : GainsFile, str or Path, optional
        The gains file (default: the workspace's or the packaged one).
    check_limits : bool
        Refuse a flat move whose feedforward alone would take more than :data:`FEEDFORWARD_SHARE` of
        the command limit, giving the shortest time that fits.
    plant : {"linear", "exudyn"}
        The linearised test arm at the start elevation, or the geometrically exact Exudyn arm
        (:func:`flexarm.sim.exudyn_loop.simulate_exudyn`; the arm really travels the move; its
        damping the arm file's, the modal and Rayleigh matrices turned with rod 1).
    schedule : bool, optional
        Plan along the design mechanism's exact statics over the move (and, for ``flat``, its
        flat parameterisation interpolated over :data:`SCHEDULE_POINTS` elevations) instead of on
        the start's linear model.  Default: on the Exudyn plant (where the arm travels the move),
        not on the linear one (which does not change along it).
    exudyn_options : flexarm.plant.exudyn.ExudynOptions, optional

    Returns
    -------
    MoveResult
    """
    from ..sim import Tracking, simulate

    _elevations(from_deg, to_deg, time)
    profile = _profile(profile)
    if plant not in PLANTS:
        raise ConfigError("plant", plant, f"one of {', '.join(PLANTS)}")
    schedule = (plant == "exudyn") if schedule is None else bool(schedule)
    if not (math.isfinite(tail) and tail >= 2.0):
        raise ConfigError("tail", tail, "a time after the move >= 2 s")
    if not (math.isfinite(tip_mass) and tip_mass >= 0.0):
        raise ConfigError("tip_mass", tip_mass, "an unknown tip mass >= 0 kg")
    base, design, plant_ws, ctrl, delta, u_limit = _setup(arm, from_deg, to_deg, controller, tip_mass, gains)
    dt = float(ctrl.dt)
    if profile == "flat" and check_limits:
        need = _shortest_flat_time(design, delta, u_limit, dt=dt, arm=_drive_arm(base, from_deg))
        if time < need:
            speed = " and the cylinder within its no-load speed" if base.drive.is_cylinder else ""
            raise ConfigError("time", time, f"at least {need:.3g} s for {from_deg:g} -> {to_deg:g} deg (the flat "
                                            f"feedforward within {FEEDFORWARD_SHARE:.0%} of the {u_limit:g} N m "
                                            f"limit{speed})"
                              if math.isfinite(need) else "a smaller move: the holding torque alone is beyond the limit")
    n = int(round(time / dt)) + 1
    if n < 11:
        raise ConfigError("time", time, f"a move of at least 10 sample periods ({10 * dt:g} s)")
    time = (n - 1) * dt  # the plan ends on a sample
    t = np.arange(n) * dt
    mid = math.radians(0.5 * (from_deg + to_deg))
    dtheta = math.radians(to_deg - from_deg)
    sched = elevation_schedule(design, math.radians(from_deg), math.radians(to_deg)) if schedule else None
    plan, shaper = move_plan(design, profile, delta, time, t, mid_elevation=mid, schedule=sched, dtheta=dtheta)
    duration = (n - 1) * dt + tail
    tracking = Tracking(plan.angles, plan.u_ff)
    if plant == "linear":
        lag = base.actuator.lag
        res = simulate(plant_ws.test_arm("torque"), ctrl, duration, discrete=plant_ws.discrete("torque", dt, lag),
                       tracking=tracking, name=controller)
    else:
        from ..sim.exudyn_loop import simulate_exudyn

        # the arm file's damping: "modal" / "rayleigh" on Exudyn turn with rod 1
        # (flexarm.plant.exudyn.damping), so the move's large rotation is not damped
        damping = None
        res = simulate_exudyn(plant_ws.arm, ctrl, duration, root="torque", options=exudyn_options, name=controller,
                              tracking=tracking, damping=damping)
    target = np.asarray(plant_ws.theta_ref("static"))[None, :] + plan.angles
    metrics = _metrics(res, target, time, u_limit, _drive_arm(base, from_deg))
    return MoveResult(profile, float(from_deg), float(to_deg), float(time), plant, controller, float(tip_mass), plan,
                      shaper, res, target, metrics, bool(schedule))
