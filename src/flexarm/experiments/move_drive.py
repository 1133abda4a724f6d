"""A move on an arm luffed by an electric cylinder: the cylinder is the loop's actuator, its duty the command.

The plan is made on the torque-driven design model as for the ideal torque
(:mod:`flexarm.experiments.move_plans`): the root's motion, the three tilt angles to track and the
torque at O the arm needs.  :func:`cylinder_feedforward` turns it into the duty through the
cylinder's model (:func:`flexarm.planning.duty_feedforward`): the axial load that gives that torque,
the nut's travel, speed and acceleration that give that root motion, with

- ``exact=True`` (the plan along the exact statics): the real stroke geometry along the path,
  ``F = tau / r(theta)``, ``s = L(theta) - L_0 + (F - F_s)/k_a``;
- ``exact=False`` (the start's linear model, as the linear drive test arm is): the drive linearised
  at the start, ``dF = (dtau - F_s r' dtheta) / r``, ``s = r dtheta + dF / k_a``.

The speed decides on a cylinder, and the degree-15 polynomial's peak speed is 3.1 times its mean.
So the flat profile's transition there (``transition="cruise"``, the default on a cylinder) keeps the
cylinder at a constant speed between two smooth ramps (:func:`flexarm.planning.cruise_transition`
of the pin-to-pin length, mapped to rod 1 through the stroke geometry,
:func:`flexarm.planning.root_path`, exact geometry; the start's moment arm on the linear model,
where the cylinder's length is linear in the angle).  For a move time ``T`` the ramps are the
gentlest (longest, at most ``T/2``) with which the plan's duty stays within
:data:`~flexarm.experiments.move_plans.FEEDFORWARD_SHARE` of 1, its nut speed within
:data:`SPEED_SHARE` of the no-load speed, its force within the stall force and its length within
the stroke (:func:`cylinder_flat_plan`); :func:`shortest_cylinder_time` is the shortest ``T`` that
has such ramps.
"""

from __future__ import annotations

import math

import numpy as np

from .move_plans import FEEDFORWARD_SHARE, MoveSetup, move_plan

__all__ = ["SPEED_SHARE", "TRANSITIONS", "cylinder_feedforward", "cylinder_flat_plan", "shortest_cylinder_time",
           "shortest_cylinder_plan", "plan_load", "cruise_root"]

#: Of the cylinder's no-load speed, what a plan may use at its peak.
SPEED_SHARE = 0.95
#: The flat profile's transitions: the polynomial of degree 15, the speed-limited cruise, or the
#: cruise on a cylinder and the polynomial on the ideal torque (``auto``).
TRANSITIONS = ("auto", "polynomial", "cruise")
#: Iterations of the ramp's golden-section search and of its bisection.
RAMP_ITERATIONS = 14


def _geometry(setup: MoveSetup):
    from ..planning import StrokeGeometry

    return StrokeGeometry.of(setup.arm.drive, setup.arm.root.length)


def cylinder_feedforward(setup: MoveSetup, plan, exact: bool):
    """The duty along ``plan`` (a :class:`flexarm.planning.MovePlan` of ``setup.design``) through
    the cylinder's model (module text; :class:`flexarm.planning.DutyFeedforward`)."""
    from ..planning import duty_feedforward

    drive = setup.arm.drive
    g = _geometry(setup)
    th0 = setup.arm.elevation
    t = plan.t
    tau0 = float(setup.design.fit.static.holding_torque)
    r0, r0s = float(g.moment_arm(th0)), float(g.moment_arm_slope(th0))
    F_s = tau0 / r0
    k_a = drive.series_stiffness(float(g.length(th0)))
    dth, w = plan.angles[:, 0], plan.rates[:, 0]
    acc = np.gradient(w, t)
    if exact:
        th = th0 + dth
        r, rs = g.moment_arm(th), g.moment_arm_slope(th)
        F = (tau0 + plan.u_ff) / r
        dF = np.gradient(F, t)
        s = g.length(th) - g.length(th0) + (F - F_s) / k_a
        v = r * w + dF / k_a
        a = r * acc + rs * w * w + np.gradient(dF, t) / k_a
    else:
        dF_ = (plan.u_ff - F_s * r0s * dth) / r0
        F = F_s + dF_
        dF = np.gradient(dF_, t)
        s = r0 * dth + dF_ / k_a
        v = r0 * w + dF / k_a
        a = r0 * acc + np.gradient(dF, t) / k_a
    return duty_feedforward(drive, s, v, a, F)


def plan_load(setup: MoveSetup, ff) -> float:
    """How much of the cylinder's limits the plan's feedforward ``ff`` takes: the largest of its duty
    over :data:`FEEDFORWARD_SHARE`, its nut speed over :data:`SPEED_SHARE` of the no-load speed, its
    force over the stall force (``inf`` outside the stroke); at most 1 is feasible."""
    drive = setup.arm.drive
    L0 = drive.length(setup.arm.elevation, setup.arm.root.length)
    lo, hi = drive.stroke
    if np.min(L0 + ff.travel) <= lo or np.max(L0 + ff.travel) >= hi:
        return math.inf
    return max(float(np.max(np.abs(ff.duty))) / FEEDFORWARD_SHARE,
               float(np.max(np.abs(ff.speed))) / (SPEED_SHARE * drive.speed),
               float(np.max(np.abs(ff.force))) / drive.force_limit)


def cruise_root(setup: MoveSetup, to_deg: float, time: float, t, ramp: float, exact: bool):
    """The normalised shape of the rod-1 motion with the cylinder cruising between smooth ramps."""
    from ..planning import Transition, cruise_transition, root_path

    n = setup.design.flat.n
    base = cruise_transition(t, time, ramp, 2 * n + 1)
    if not exact:   # the linear model: the length is linear in the angle, the shape is the cylinder's
        return Transition(base.t, base.derivatives, base.duration, "cylinder at constant speed (start's moment arm)")
    th0, th1 = setup.arm.elevation, math.radians(to_deg)
    D = root_path(_geometry(setup), th0, th1, base) / (th1 - th0)
    return Transition(base.t, D, base.duration, "cylinder at constant speed")


def cylinder_flat_plan(setup: MoveSetup, to_deg: float, time: float, t, schedule, kind: str):
    """The flat plan of the move in ``time`` [s] on the cylinder, its duty feedforward and the ramp
    time [s] (module text), or None when no ramp fits the cylinder's limits.  ``kind``: one of
    :data:`TRANSITIONS` (``polynomial``: ramp None).

    The ramp: ``T/2`` if it fits; else the plan's load (:func:`plan_load`) is least at some ramp
    (short ramps accelerate hard, long ones cruise fast), found by a golden-section search on
    ``[T/48, T/2]``, and the longest ramp that fits lies between it and ``T/2`` (bisection).
    """
    exact = schedule is not None

    def plan_with(ramp):
        root = None if ramp is None else cruise_root(setup, to_deg, time, t, ramp, exact)
        plan, _ = move_plan(setup.design, "flat", setup.delta, time, t, schedule=schedule, root=root)
        ff = cylinder_feedforward(setup, plan, exact)
        return plan, ff, plan_load(setup, ff)

    if kind == "polynomial":
        plan, ff, load = plan_with(None)
        return (plan, ff, None) if load <= 1.0 else None
    hi = 0.5 * time
    best = plan_with(hi)
    if best[2] <= 1.0:
        return best[0], best[1], hi
    # golden section for the least load
    g = 0.5 * (math.sqrt(5.0) - 1.0)
    a, b = time / 48.0, hi
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = plan_with(c)[2], plan_with(d)[2]
    for _ in range(RAMP_ITERATIONS):
        if min(fc, fd) <= 1.0:
            break
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = plan_with(c)[2]
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = plan_with(d)[2]
    if min(fc, fd) > 1.0:
        return None
    lo = c if fc <= fd else d          # fits; hi does not
    for _ in range(RAMP_ITERATIONS):
        if hi - lo < 1e-3 * time:
            break
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if plan_with(mid)[2] <= 1.0 else (lo, mid)
    plan, ff, _ = plan_with(lo)
    return plan, ff, lo


def shortest_cylinder_time(setup: MoveSetup, to_deg: float, schedule, kind: str, dt: float = 1e-3) -> float:
    """The shortest move time [s], a whole number of sample periods ``dt``, for which
    :func:`cylinder_flat_plan` finds a plan on the loop's samples (``inf``: none below an hour).

    Bisection on plans sampled every ``k dt`` (``k`` for about 1500 samples), then the first
    time from there that fits on the loop's own samples."""
    return shortest_cylinder_plan(setup, to_deg, schedule, kind, dt)[0]


def shortest_cylinder_plan(setup: MoveSetup, to_deg: float, schedule, kind: str, dt: float = 1e-3):
    """:func:`shortest_cylinder_time` and what :func:`cylinder_flat_plan` found at that time on the
    loop's samples ``arange(n) dt`` (``(plan, feedforward, ramp)``; ``(inf, None)``: none)."""
    def plan_at(n, k=1):
        T = (n - 1) * dt
        return cylinder_flat_plan(setup, to_deg, T, np.arange(0, n, k) * dt, schedule, kind)

    def ok(n, k=1):
        return plan_at(n, k) is not None

    lo, hi = 10, max(11, int(round(1.0 / dt)) + 1)
    k = max(1, hi // 1500)
    while not ok(hi, k):
        lo, hi = hi, 2 * hi
        k = max(1, hi // 1500)
        if hi * dt > 3600.0:
            return math.inf, None
    while hi - lo > k:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if ok(mid, k) else (mid, hi)
    for _ in range(200):
        found = plan_at(hi)
        if found is not None:
            return (hi - 1) * dt, found
        hi += max(1, k // 4)
    return math.inf, None
