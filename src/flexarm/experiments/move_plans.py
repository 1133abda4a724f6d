"""A move's setting and its plan on the design model: what :func:`flexarm.experiments.run_move` plans.

- :func:`move_setup`: the workspaces of a move (:class:`MoveSetup`): the design (the nominal arm at
  the start elevation, torque-driven: the arm's equivalent model and its flat output, on which every
  profile is planned), the loop's (the nominal arm with its own drive: the controller is designed
  there, for a cylinder on its duty) and the plant's (with the unknown tip mass), the controller,
  the flat output's change and the command limit; optionally the plan made for the tip mass the
  holding command before the move shows (:func:`~flexarm.experiments.load_estimate.estimate_tip_mass`);
- :func:`move_plan`: the plan of one profile (module text of :mod:`flexarm.experiments.moves`) and
  its shaper, on the start's linear model or along the exact statics over the move
  (:func:`elevation_schedule`), with an optional root transition (a cylinder's speed-limited path);
- :func:`shortest_torque_time`: the shortest flat move whose torque feedforward stays within
  :data:`FEEDFORWARD_SHARE` of the command limit (the ideal torque drive);
- :func:`speed_bound_time`: the time of any move with the cylinder at its no-load speed all the way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError
from .load_estimate import LOAD_ESTIMATES, estimate_tip_mass, reading_at_rest
from .workspace import Workspace

__all__ = ["PROFILES", "ALIASES", "FEEDFORWARD_SHARE", "MoveSetup", "move_setup", "estimate_tip_mass", "LOAD_ESTIMATES", "move_plan", "elevation_schedule",
           "shortest_torque_time", "speed_bound_time", "profile_name"]

PROFILES = ("flat", "trapezoid", "zv", "zvd", "ei")
#: Other names the command line accepts.
ALIASES = {"ramp": "trapezoid"}
#: Acceleration (and braking) ramp of the trapezoid, as a fraction of its duration.
RAMP_FRACTION = 0.25
#: Of the command limit (torque or duty), what the flat feedforward may use at its peak (the rest is the feedback's).
FEEDFORWARD_SHARE = 0.8
#: Elevations of the schedule over a move (``schedule=True``).
SCHEDULE_POINTS = 7


def profile_name(profile: str) -> str:
    name = ALIASES.get(profile, profile)
    if name not in PROFILES:
        raise ConfigError("profile", profile, f"one of {', '.join(PROFILES + tuple(ALIASES))}")
    return name


@dataclass(frozen=True, eq=False)
class MoveSetup:
    """The workspaces and the controller of one move (module text).

    Attributes
    ----------
    arm : ArmSpec
        The nominal arm at the start elevation, with its drive.
    design : Workspace
        Where the plan is made: the nominal arm, torque-driven.
    loop : Workspace
        Where the controller is designed: the nominal arm with its drive.
    plant : Workspace
        The plant: the loop's arm with the unknown tip mass.
    controller : object
        The designed controller (its command: the torque [N m], or a cylinder's duty [-]).
    delta : float
        The flat output's change [rad].
    u_limit : float
        The command limit [N m] or [-].
    cylinder : bool
        The loop's actuator is an electric cylinder driven by its duty.
    estimated_tip_mass : float or None
        The tip mass the plan was made for beyond the nominal arm's [kg], estimated from the holding
        command before the move (None: the nominal arm).
    """

    arm: ArmSpec
    design: Workspace
    loop: Workspace
    plant: Workspace
    controller: object
    delta: float
    u_limit: float
    cylinder: bool
    estimated_tip_mass: float | None = None


def move_setup(arm, from_deg: float, to_deg: float, controller: str, tip_mass: float, gains,
               load_estimate: str = "none") -> MoveSetup:
    """The :class:`MoveSetup` of a move of ``arm`` (an ArmSpec or a Workspace) from ``from_deg`` to
    ``to_deg`` [deg] held by the case ``controller`` with ``tip_mass`` [kg] unknown at the tip.

    ``load_estimate`` (:data:`LOAD_ESTIMATES`): plan for the tip mass that the arm at rest before
    the move shows (:func:`estimate_tip_mass`): ``"holding"``, the command that holds the plant (its
    test arm's holding torque) against the nominal arm's (not on a self-locking cylinder, whose screw
    holds with no command); ``"sag"``, the readings at rest (the plant's static tilt angles) against
    the nominal's.  The controller stays the nominal one (a design scheduled on the load,
    ``LQRSpec.load_estimate``, is made for the plant's load at rest whatever ``load_estimate``)."""
    from ..arm import DriveSpec

    base = arm.arm if isinstance(arm, Workspace) else arm
    if not isinstance(base, ArmSpec):
        raise ConfigError("arm", type(arm).__name__, "an ArmSpec or a Workspace")
    if base.drive.hydraulic:
        raise ConfigError("drive.type", base.drive.type, '"torque" or "electric_cylinder" for a move')
    gains = (arm.gains if isinstance(arm, Workspace) else None) if gains is None else gains
    nominal = base.with_elevation_deg(from_deg)
    loop = Workspace(nominal, gains)
    design = Workspace(replace(nominal, drive=DriveSpec())) if base.drive.is_cylinder else loop
    plant = loop if tip_mass == 0.0 else Workspace(nominal.with_tip_mass(nominal.tip_mass + tip_mass), loop.gains)
    estimated = None
    if load_estimate not in LOAD_ESTIMATES:
        raise ConfigError("load_estimate", load_estimate, f"one of {', '.join(LOAD_ESTIMATES)}")
    if load_estimate != "none":
        if load_estimate == "holding" and base.drive.is_cylinder and base.drive.self_locking:
            raise ConfigError("load_estimate", load_estimate, '"sag" on a self-locking cylinder (it holds with no '
                                                              'command: the holding command shows no load)')
        change = reading_at_rest(plant, load_estimate) - reading_at_rest(loop, load_estimate)
        estimated = estimate_tip_mass(design, float(change), load_estimate)
        if estimated != 0.0:
            design = Workspace(design.arm.with_tip_mass(max(0.0, design.arm.tip_mass + estimated)), design.gains)
    spec = loop.spec(controller)
    if spec.ROOT != "torque":
        raise ConfigError("controller", controller, "a case that drives the root (not the motor-locked 'free')")
    ctrl = loop.controller(spec, plant.theta_ref("static"), plant=plant)   # a load-scheduled design: the plant's load
    if ctrl is None:
        raise ConfigError("controller", controller, "a case with a controller")
    # the elevation is rod 1's: F changes by what moves rod 1 by to - from in the model's static shape
    delta = math.radians(to_deg - from_deg) / float(design.flat.angles(np.eye(design.flat.n)[0])[0])
    limit = loop.command_limit
    u_limit = min(float(limit), float(ctrl.u_limit or math.inf))
    return MoveSetup(nominal, design, loop, plant, ctrl, delta, u_limit, base.drive.is_cylinder, estimated)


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


def _scheduled(plan, flat, schedule, theta0: float, dtheta: float, transition, time: float, root):
    """``plan`` with its static part along the schedule's exact statics (deviations from ``theta0``)."""
    from ..planning import MovePlan, plan_scheduled, static_path

    q0, _, tau0 = static_path(schedule, np.array([theta0]))
    if transition is None:  # the flat plan: statics and dynamics scheduled
        sp = plan_scheduled(schedule, theta0, theta0 + dtheta, time, plan.t, transition=root)
        return MovePlan(plan.t, plan.F, sp.angles - q0, sp.rates, sp.torque - tau0[0], plan.duration, plan.delta,
                        plan.profile)
    x = transition.derivatives
    qs, dqs, tau = static_path(schedule, theta0 + dtheta * x[0])
    u = tau - tau0[0] + flat.a[1] * plan.delta * x[2]
    return MovePlan(plan.t, plan.F, qs - q0, dqs * (dtheta * x[1])[:, None], u, plan.duration, plan.delta,
                    plan.profile)


def move_plan(design: Workspace, profile: str, delta: float, time: float, t, mid_elevation: float | None = None,
              schedule=None, root=None):
    """The plan of ``profile`` on ``design``'s model and its shaper (or None).

    ``mid_elevation`` [rad]: where the shaper's mode is taken (default: the design's own elevation).
    ``schedule`` (:func:`elevation_schedule`): the static part along the mechanism's exact statics
    (rod 1 moving by what ``delta`` moves it in the model's static shape), and for ``flat`` the
    dynamics scheduled too.
    ``root`` (:class:`flexarm.planning.Transition`): for ``flat``, the shape of the move instead of
    the polynomial (of ``F`` on the linear model, of rod 1 along the schedule).
    """
    from ..planning import design_mode, design_shaper, plan_flat, plan_quasi_static, shaped, trapezoid_transition

    profile = profile_name(profile)
    flat = design.flat
    shaper = None
    if profile == "flat":
        plan, transition = plan_flat(flat, delta, time, t, transition=root), None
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
        dtheta = delta * float(flat.angles(np.eye(flat.n)[0])[0])   # rod 1's change
        plan = _scheduled(plan, flat, schedule, design.arm.elevation, dtheta, transition, time, root)
    return plan, shaper


def shortest_torque_time(design: Workspace, delta: float, u_limit: float, dt: float = 1e-3) -> float:
    """The shortest flat move of ``delta`` [rad] (the polynomial) whose torque feedforward peaks at
    :data:`FEEDFORWARD_SHARE` of ``u_limit`` [s] (bisection; ``inf`` when the static holding
    torque's change alone exceeds it)."""
    from ..planning import plan_flat

    cap = FEEDFORWARD_SHARE * u_limit
    flat = design.flat
    if abs(flat.a[0] * delta) >= cap:
        return math.inf

    def peak(T):
        return float(np.max(np.abs(plan_flat(flat, delta, T, np.linspace(0.0, T, 2001)).u_ff)))

    lo, hi = 1e-2, 1.0
    while peak(hi) > cap:
        lo, hi = hi, 2.0 * hi
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if peak(mid) > cap else (lo, mid)
    return math.ceil(hi / dt) * dt


def speed_bound_time(arm: ArmSpec | Workspace, from_deg: float, to_deg: float) -> float | None:
    """The shortest time of any move ``from_deg -> to_deg`` [deg] with the cylinder at its no-load
    speed all the way, ``int |r(theta)| / v dtheta`` [s] (None: the drive is an ideal torque)."""
    arm = arm.arm if isinstance(arm, Workspace) else arm
    drive = arm.drive
    if not drive.is_cylinder:
        return None
    th = np.radians(np.linspace(from_deg, to_deg, 2001))
    r = np.abs([drive.moment_arm(float(a), arm.root.length) for a in th])
    return float(abs(np.trapezoid(r, th)) / drive.speed)
