"""A luffing move on the test arm: planned, fed forward and tracked, and what it leaves behind.

:func:`run_move` moves the arm from one elevation to another in a given time with the options of a
:class:`MoveOptions`: one profile (:data:`PROFILES`) and one case of the controller registry holding it:

- ``flat``: the flat output's rest-to-rest transition (:func:`flexarm.planning.plan_flat`) on the
  design model, its reference state and its feedforward input; the transition is the polynomial of
  degree 15, or on a cylinder the speed-limited cruise (:mod:`flexarm.experiments.move_drive`);
- ``trapezoid`` (``ramp``): the operator's constant speed with acceleration ramps of a quarter of
  the move time, the design model's static shape as the reference and the static holding torque as
  the feedforward (:func:`flexarm.planning.plan_quasi_static`);
- ``zv``, ``zvd``, ``ei``: the same trapezoid shaped by the input shaper designed on the design
  model's first mode with the root held, at the middle of the move, and shortened by the shaper's
  length so that every profile ends at the same time.

The move is planned for the flat output ``F`` of the torque-driven design model
(:mod:`flexarm.experiments.move_plans`): its change is the one that, in the model's static shape,
moves rod 1 (whose angle is the elevation) from ``from_deg`` to ``to_deg``.  The plant is the
linearised test arm at the start elevation, or the Exudyn arm, which really travels the move.
On an arm with an electric cylinder the cylinder is the loop's actuator: the plant is the drive's
test arm (its duty the command, its friction, duty limit and stroke ends per sample), the
controller the case designed for the duty, and the feedforward the duty through the cylinder's
model (:mod:`flexarm.experiments.move_drive`); every drive limit is read from the run's logs
(:mod:`flexarm.experiments.move_metrics`).  With ``schedule`` (the default on Exudyn) the plan's
static part follows the design mechanism's exact statics along the move, and the flat plan's
dynamics its linearisations over the move, interpolated (:func:`flexarm.planning.plan_scheduled`);
on a cylinder also its exact stroke geometry; ``docs/moves.md`` has what each needs.  ``tip_mass``
hangs an unknown mass at the tip of the plant only: the plan, the shaper and the controller still
know the nominal arm.

Every profile's reference and feedforward are handed to the loop as a :class:`flexarm.sim.Tracking`
(the controller works on the deviation from the plan).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError
from .move_drive import (SPEED_SHARE, TRANSITIONS, cruise_root, cylinder_feedforward, cylinder_flat_plan,
                         shortest_cylinder_plan)
from .move_metrics import MoveMetrics, move_metrics
from .move_plans import (ALIASES, FEEDFORWARD_SHARE, LOAD_ESTIMATES, PROFILES, elevation_schedule, move_plan, move_setup,
                         profile_name, shortest_torque_time, speed_bound_time)
from .workspace import Workspace

__all__ = ["PROFILES", "ALIASES", "PLANTS", "MoveOptions", "MoveMetrics", "MoveResult", "MoveSet", "run_move",
           "run_moves", "shortest_move_time", "speed_bound_time", "move_plan", "elevation_schedule", "SPEED_SHARE"]

#: The plants a move runs on.
PLANTS = ("linear", "exudyn")


@dataclass(frozen=True)
class MoveOptions:
    """How a move is planned and run (every field has a default).

    Attributes
    ----------
    profile : str
        One of :data:`PROFILES` (or ``ramp``).
    controller : str
        A case of the registry with a driven root (not ``free``); on a cylinder, the case designed
        for the duty (the drive gains file's).
    tip_mass : float
        Unknown mass hung at the plant's tip [kg] (the design does not know it).
    tail : float
        Simulated time after the move [s] (at least 2 s).
    gains : GainsFile, str or Path, optional
        The gains file (default: the workspace's or the packaged one; for a cylinder the drive's).
    check_limits : bool
        Refuse a flat move whose feedforward alone would take more than :data:`FEEDFORWARD_SHARE` of
        the command limit (on a cylinder: or the nut more than :data:`SPEED_SHARE` of its no-load
        speed, or more than the stall force, or beyond the stroke), giving the shortest time that fits.
    plant : {"linear", "exudyn"}
        The linearised test arm at the start elevation, or the geometrically exact Exudyn arm
        (:func:`flexarm.sim.exudyn_loop.simulate_exudyn`; the arm really travels the move; its
        damping the arm file's; the modal and Rayleigh matrices turned with rod 1, so the move's
        large rotation is not damped).
    schedule : bool, optional
        Plan along the design mechanism's exact statics over the move (and, for ``flat``, its
        flat parameterisation interpolated over the elevations; on a cylinder its exact geometry)
        instead of on the start's linear model.  Default: on the Exudyn plant (where the arm
        travels the move), not on the linear one (which does not change along it).
    transition : {"auto", "polynomial", "cruise"}
        The flat profile's transition (:data:`flexarm.experiments.move_drive.TRANSITIONS`; ``auto``:
        the cruise on a cylinder, the polynomial on the ideal torque).
    load_estimate : {"none", "holding", "sag"}
        Plan for the tip mass that the arm at rest before the move shows
        (:func:`flexarm.experiments.move_plans.estimate_tip_mass`): ``holding``, its holding command
        against the nominal arm's holding torque (not on a self-locking cylinder, which holds with no
        command); ``sag``, its tip reading minus its root reading against the nominal's.  The
        controller stays the nominal one.
    exudyn_options : flexarm.plant.exudyn.ExudynOptions, optional
    """

    profile: str = "flat"
    controller: str = "adrc_tuned"
    tip_mass: float = 0.0
    tail: float = 10.0
    gains: object = None
    check_limits: bool = True
    plant: str = "linear"
    schedule: bool | None = None
    transition: str = "auto"
    load_estimate: str = "none"
    exudyn_options: object = None

    def __post_init__(self):
        object.__setattr__(self, "profile", profile_name(self.profile))
        if self.plant not in PLANTS:
            raise ConfigError("plant", self.plant, f"one of {', '.join(PLANTS)}")
        if not (isinstance(self.tail, (int, float)) and math.isfinite(self.tail) and self.tail >= 2.0):
            raise ConfigError("tail", self.tail, "a time after the move >= 2 s")
        if not (isinstance(self.tip_mass, (int, float)) and math.isfinite(self.tip_mass) and self.tip_mass >= 0.0):
            raise ConfigError("tip_mass", self.tip_mass, "an unknown tip mass >= 0 kg")
        if self.load_estimate not in LOAD_ESTIMATES:
            raise ConfigError("load_estimate", self.load_estimate, f"one of {', '.join(LOAD_ESTIMATES)}")
        if self.transition not in TRANSITIONS:
            raise ConfigError("transition", self.transition, f"one of {', '.join(TRANSITIONS)}")

    @property
    def scheduled(self) -> bool:
        """Whether the plan follows the exact statics (the default resolved)."""
        return (self.plant == "exudyn") if self.schedule is None else bool(self.schedule)

    def transition_on(self, cylinder: bool) -> str:
        """The flat transition on an arm with (``cylinder``) or without a cylinder."""
        if self.transition != "auto":
            return self.transition
        return "cruise" if cylinder else "polynomial"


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
        Planned along the exact statics over the move.
    drive : flexarm.planning.DutyFeedforward or None
        On a cylinder: the planned duty, load, nut speed and travel.
    transition : str
        The flat profile's transition (``polynomial`` or ``cruise``; the others: their own shape).
    ramp_s : float or None
        The cruise's ramp time [s].
    estimated_tip_mass : float or None
        With a ``load_estimate``: the tip mass the plan was made for beyond the nominal [kg].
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
    drive: object = None
    transition: str = "polynomial"
    ramp_s: float | None = None
    estimated_tip_mass: float | None = None

    def as_dict(self) -> dict:
        """The JSON of ``flexarm move --json``."""
        return {"profile": self.profile, "from_deg": self.from_deg, "to_deg": self.to_deg, "time_s": self.time_s,
                "plant": self.plant, "controller": self.controller, "tip_mass": self.tip_mass,
                "scheduled": self.scheduled, "actuator": "duty" if self.drive is not None else "torque",
                "transition": self.transition if self.profile == "flat" else self.plan.profile,
                "ramp_s": self.ramp_s, "estimated_tip_mass": self.estimated_tip_mass,
                "shaper": None if self.shaper is None else {
                    "name": self.shaper.name, "frequency_hz": self.shaper.omega / (2 * math.pi),
                    "damping": self.shaper.zeta, "amplitudes": self.shaper.amplitudes.tolist(),
                    "times_s": self.shaper.times.tolist()},
                "metrics": self.metrics.as_dict()}


def _elevations(from_deg: float, to_deg: float, time: float) -> None:
    for field, v in (("from", from_deg), ("to", to_deg)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and -90.0 < v < 90.0):
            raise ConfigError(field, v, "an elevation in (-90, 90) deg")
    if from_deg == to_deg:
        raise ConfigError("to", to_deg, f"an elevation other than the start, {from_deg:g} deg")
    if not (isinstance(time, (int, float)) and math.isfinite(time) and time > 0.0):
        raise ConfigError("time", time, "a move time > 0 s")


def _options(options) -> MoveOptions:
    if options is None:
        return MoveOptions()
    if isinstance(options, str):
        return MoveOptions(options)
    if not isinstance(options, MoveOptions):
        raise ConfigError("options", type(options).__name__, "a MoveOptions (or a profile name)")
    return options


def _schedule(setup, options: MoveOptions, from_deg: float, to_deg: float):
    return elevation_schedule(setup.design, math.radians(from_deg), math.radians(to_deg)) if options.scheduled else None


def _check_plant(setup, options: MoveOptions) -> None:
    if setup.cylinder and options.plant == "exudyn":
        raise ConfigError("plant", "exudyn", '"linear" for an arm with a cylinder (a move on the Exudyn '
                                             'arm\'s cylinder is not built)')


def _shortest(setup, options: MoveOptions, to_deg: float, sched) -> tuple[float, tuple | None]:
    """The shortest flat move time [s] on ``setup`` (planned along ``sched``) and, on a cylinder,
    what :func:`~flexarm.experiments.move_drive.cylinder_flat_plan` found at that time (None on the
    ideal torque)."""
    dt = float(setup.controller.dt)
    if setup.cylinder:
        return shortest_cylinder_plan(setup, to_deg, sched, options.transition_on(True), dt)
    return shortest_torque_time(setup.design, setup.delta, setup.u_limit, dt), None


def shortest_move_time(arm: ArmSpec | Workspace, from_deg: float, to_deg: float,
                       options: MoveOptions | str | None = None) -> float:
    """The shortest time [s] of a flat move ``from_deg -> to_deg`` [deg] with ``options``
    (its controller, gains, schedule and transition): on the ideal torque the polynomial's torque
    within :data:`FEEDFORWARD_SHARE` of the command limit; on a cylinder the duty, speed, force and
    stroke of :func:`flexarm.experiments.move_drive.plan_load` (``inf``: none).  With a
    ``load_estimate`` the plan is the one made for the estimated tip mass."""
    options = _options(options)
    _elevations(from_deg, to_deg, 1.0)
    # the plant's tip mass only where the arm at rest is read for an estimate of it
    tip = float(options.tip_mass) if options.load_estimate != "none" else 0.0
    setup = move_setup(arm, from_deg, to_deg, options.controller, tip, options.gains, options.load_estimate)
    return _shortest(setup, options, to_deg, _schedule(setup, options, from_deg, to_deg))[0]


def _refusal(setup, from_deg, to_deg, time, need):
    if not math.isfinite(need):
        return ConfigError("time", time, "a smaller move: the holding load alone is beyond the drive's limit")
    what = (f"the duty within {FEEDFORWARD_SHARE:.0%} of 1, the nut within {SPEED_SHARE:.0%} of its no-load speed"
            if setup.cylinder else f"the flat feedforward within {FEEDFORWARD_SHARE:.0%} of the "
                                   f"{setup.u_limit:g} N m limit")
    return ConfigError("time", time, f"at least {need:.4g} s for {from_deg:g} -> {to_deg:g} deg ({what})")


@dataclass(frozen=True, eq=False)
class MoveSet:
    """The moves of :func:`run_moves`: one setup, several profiles.

    Attributes
    ----------
    shortest_s : float
        The shortest flat move time within the drive's limits [s] (:func:`shortest_move_time`;
        ``inf``: none).
    moves : tuple of MoveResult
        One per profile, in the order asked.
    """

    shortest_s: float
    moves: tuple


def run_move(arm: ArmSpec | Workspace, from_deg: float, to_deg: float, time: float,
             options: MoveOptions | str | None = None) -> MoveResult:
    """Move ``arm`` from ``from_deg`` to ``to_deg`` [deg] in ``time`` [s] (module text).

    Parameters
    ----------
    arm : ArmSpec or Workspace
        The nominal arm (a workspace's arm; its elevation is replaced by ``from_deg``).
    options : MoveOptions or str, optional
        The profile, controller, plant ... (a string: the profile, the other options' defaults).

    Returns
    -------
    MoveResult
    """
    options = _options(options)
    _elevations(from_deg, to_deg, time)
    setup = move_setup(arm, from_deg, to_deg, options.controller, float(options.tip_mass), options.gains,
                       options.load_estimate)
    _check_plant(setup, options)
    return _run_move(setup, _schedule(setup, options, from_deg, to_deg), from_deg, to_deg, time, options)


def run_moves(arm: ArmSpec | Workspace, from_deg: float, to_deg: float, time: float | str,
              options: MoveOptions | str | None = None, profiles: tuple[str, ...] | None = None) -> MoveSet:
    """The move ``from_deg -> to_deg`` [deg] in ``time`` [s] (or ``"min"``: the shortest flat move
    time) with each of ``profiles`` (default: ``options.profile``), and the shortest flat move time:
    what :func:`run_move` and :func:`shortest_move_time` give, the setup built once and, at ``"min"``
    on a cylinder, the flat plan the search found reused."""
    options = _options(options)
    _elevations(from_deg, to_deg, 1.0 if time == "min" else time)
    profiles = (options.profile,) if profiles is None else tuple(profiles)
    setup = move_setup(arm, from_deg, to_deg, options.controller, float(options.tip_mass), options.gains,
                       options.load_estimate)
    _check_plant(setup, options)
    sched = _schedule(setup, options, from_deg, to_deg)
    shortest = _shortest(setup, options, to_deg, sched)
    if time == "min":
        if not math.isfinite(shortest[0]):
            raise ConfigError("time", "min", "a smaller move: the holding load alone is beyond the drive's limit")
        time = shortest[0]
    moves = tuple(_run_move(setup, sched, from_deg, to_deg, time, replace(options, profile=p), shortest)
                  for p in profiles)
    return MoveSet(float(shortest[0]), moves)


def _run_move(setup, sched, from_deg: float, to_deg: float, time: float, options: MoveOptions,
              shortest: tuple[float, tuple | None] | None = None) -> MoveResult:
    """:func:`run_move` on a built ``setup`` and schedule; ``shortest``: :func:`_shortest`'s of the
    same setup if known (its time the limit; its plan, found at that time, reused)."""
    from ..sim import SimOptions, Tracking, simulate

    dt = float(setup.controller.dt)
    n = int(round(time / dt)) + 1
    if n < 11:
        raise ConfigError("time", time, f"a move of at least 10 sample periods ({10 * dt:g} s)")
    time = (n - 1) * dt  # the plan ends on a sample
    t = np.arange(n) * dt
    mid = math.radians(0.5 * (from_deg + to_deg))
    profile = options.profile
    kind = options.transition_on(setup.cylinder)

    def need():
        return (shortest or _shortest(setup, options, to_deg, sched))[0]

    ff, ramp = None, None
    if profile == "flat" and setup.cylinder:
        reuse = shortest is not None and shortest[1] is not None and time == shortest[0]
        found = shortest[1] if reuse else cylinder_flat_plan(setup, to_deg, time, t, sched, kind)
        if found is None:
            if options.check_limits:
                raise _refusal(setup, from_deg, to_deg, time, need())
            # unchecked: the gentlest ramps (no cruise), or the polynomial
            ramp = None if kind == "polynomial" else 0.5 * time
            root = None if ramp is None else cruise_root(setup, to_deg, time, t, ramp, sched is not None)
            plan, _ = move_plan(setup.design, "flat", setup.delta, time, t, schedule=sched, root=root)
            ff = cylinder_feedforward(setup, plan, sched is not None)
        else:
            plan, ff, ramp = found
        shaper = None
    else:
        if profile == "flat" and kind == "cruise":
            raise ConfigError("transition", "cruise", "a cylinder drive (the ideal torque plans the polynomial)")
        if profile == "flat" and options.check_limits:
            limit = need()
            if time < limit:
                raise _refusal(setup, from_deg, to_deg, time, limit)
        plan, shaper = move_plan(setup.design, profile, setup.delta, time, t, mid_elevation=mid, schedule=sched)
        if setup.cylinder:
            ff = cylinder_feedforward(setup, plan, sched is not None)
    duration = time + options.tail
    tracking = Tracking(plan.angles, plan.u_ff if ff is None else ff.duty)
    pw = setup.plant
    if options.plant == "linear":
        lag = setup.arm.actuator.lag
        test_arm = pw.test_arm("torque")
        res = simulate(pw.discrete("torque", dt, lag), setup.controller, duration, tracking=tracking,
                       options=SimOptions(name=options.controller))
    else:
        from ..sim.exudyn_loop import simulate_exudyn

        # the arm file's damping: "modal" / "rayleigh" on Exudyn turn with rod 1
        # (flexarm.plant.exudyn.damping), so the move's large rotation is not damped
        test_arm = None
        res = simulate_exudyn(pw.arm, setup.controller, duration, root="torque", options=options.exudyn_options,
                              name=options.controller, tracking=tracking)
    target = np.asarray(pw.test_arm("torque").static_angles)[None, :] + plan.angles   # true angles
    metrics = move_metrics(res, target, time, setup.u_limit, test_arm if setup.cylinder else None)
    return MoveResult(profile, float(from_deg), float(to_deg), float(time), options.plant, options.controller,
                      float(options.tip_mass), plan, shaper, res, target, metrics, sched is not None, ff,
                      kind if profile == "flat" else profile, ramp, setup.estimated_tip_mass)
