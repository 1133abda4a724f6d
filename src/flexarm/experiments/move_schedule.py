"""Does a move of tens of degrees need a design scheduled over the elevation?  Measured on the
nonlinear three-rod mechanism.

The linear test arm of :func:`flexarm.experiments.run_move` does not change along a move, so it
cannot answer this.  :func:`elevation_study` takes the arm's equivalent mechanism (fitted at the
middle of the move) as the plant, with its exact nonlinear equations
(:func:`flexarm.equivalent.mechanism.state_derivative`, integrated by
:func:`scipy.integrate.solve_ivp`), and drives it through the same rest-to-rest move of rod 1 with
the torque of each plan, plus the same stiff PD on rod 1 about the planned root angle (which keeps
the inverted-pendulum mode of the torque-driven arm from running away and leaves the vibration
to show).  The plans (:data:`VARIANTS`):

- ``start``, ``middle``, ``end``: the flat plan of the mechanism linearised at one elevation
  (:func:`flexarm.planning.plan_flat`), the holding torque at the start added;
- ``statics``: the static part scheduled (exact holding torque and sag along the move), the
  dynamic coefficients of the middle's linearisation;
- ``scheduled``: statics and dynamics scheduled over a grid of elevations
  (:func:`flexarm.planning.plan_scheduled`).

What is compared is the tip (rod 3) angle about its final static value after the move time, and the
root's tracking error during it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError

__all__ = ["VARIANTS", "ScheduleStudy", "elevation_study"]

VARIANTS = ("start", "middle", "end", "statics", "scheduled")


@dataclass(frozen=True)
class ScheduleStudy:
    """Per variant: ``residual_deg`` (peak tip deviation from its final static value after the move),
    ``root_error_deg`` (peak root tracking error during the move), ``peak_torque`` [N m] (of the
    plan), and the model's change over the move (``frequency_change`` of the first clamped and the
    first free mode, ``a_change`` of the flat coefficients ``a0 .. a6``, end over start minus 1)."""

    from_deg: float
    to_deg: float
    time_s: float
    grid_deg: tuple
    residual_deg: dict
    root_error_deg: dict
    peak_torque: dict
    frequency_change: dict
    a_change: tuple


def _pd(model_lin):
    """A stiff PD on rod 1: the root loop at 3 Hz, damping 0.7, on the rod-1 inertia and stiffness."""
    J = float(model_lin.M[0, 0])
    w = 2 * math.pi * 3.0
    return J * w * w - float(model_lin.K[0, 0]), 2 * 0.7 * J * w


def elevation_study(arm: ArmSpec, from_deg: float, to_deg: float, time: float, grid: int = 7,
                    tail: float = 4.0, variants=VARIANTS) -> ScheduleStudy:
    """The study of the module text for the move ``from_deg -> to_deg`` [deg] in ``time`` [s]
    (``variants``: those of :data:`VARIANTS` to run)."""
    from scipy.integrate import solve_ivp

    from ..equivalent import fit_equivalent
    from ..equivalent.linearize import linearize
    from ..equivalent.mechanism import state_derivative
    from ..equivalent.statics import static_state
    from ..flatness import flat_output
    from ..planning import ElevationSchedule, design_mode, plan_flat, plan_scheduled

    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        raise ConfigError("variants", unknown, f"some of {', '.join(VARIANTS)}")
    if not (isinstance(grid, int) and grid >= 2):
        raise ConfigError("grid", grid, "at least 2 elevations")
    if from_deg == to_deg or not all(math.isfinite(v) and -85 < v < 85 for v in (from_deg, to_deg)):
        raise ConfigError("to", to_deg, "another elevation than the start, both in (-85, 85) deg")
    th0, th1 = math.radians(from_deg), math.radians(to_deg)
    mid = 0.5 * (th0 + th1)
    model = fit_equivalent(arm.with_elevation_deg(math.degrees(mid))).model
    grid_e = np.linspace(min(th0, th1), max(th0, th1), grid)
    statics = [static_state(model, float(e)) for e in grid_e]
    lins = [linearize(model, s) for s in statics]
    flats = tuple(flat_output(lin) for lin in lins)
    schedule = ElevationSchedule(grid_e, np.array([s.angles for s in statics]),
                                 np.array([s.holding_torque for s in statics]), flats)
    i_start = 0 if th0 < th1 else grid - 1
    i_end = grid - 1 - i_start
    i_mid = grid // 2 if grid % 2 else None
    s0, s_end = static_state(model, th0), static_state(model, th1)
    lin_mid = linearize(model, static_state(model, mid))
    flat_at = {"start": flats[i_start], "end": flats[i_end],
               "middle": flats[i_mid] if i_mid is not None else flat_output(lin_mid)}
    kp, kd = _pd(lin_mid)
    dt = 1e-3
    t = np.arange(int(round(time / dt)) + 1) * dt

    plans = {}
    for name in ("start", "middle", "end"):
        f = flat_at[name]
        delta_F = (th1 - th0) / float(f.angles(np.eye(3)[0])[0])
        p = plan_flat(f, delta_F, time, t)
        plans[name] = (s0.angles + p.angles, p.rates, s0.holding_torque + p.u_ff)
    frozen = i_mid if i_mid is not None else i_start
    for name, fz in (("statics", frozen), ("scheduled", None)):
        p = plan_scheduled(schedule, th0, th1, time, t, frozen_dynamics=fz)
        plans[name] = (p.angles, p.rates, p.torque)

    residual, root_err, peak = {}, {}, {}
    t_end = time + tail
    for name, (q_ref, qd_ref, tau_ref) in plans.items():
        if name not in variants:
            continue
        def tau(tt, x, q_ref=q_ref, qd_ref=qd_ref, tau_ref=tau_ref):
            # the plan between its samples (held after the move)
            return (np.interp(tt, t, tau_ref) + kp * (np.interp(tt, t, q_ref[:, 0]) - x[0])
                    + kd * (np.interp(tt, t, qd_ref[:, 0]) - x[3]))

        f = state_derivative(model, tau)
        ts = np.arange(0.0, t_end + 0.5 * dt, 2 * dt)
        sol = solve_ivp(f, (0.0, t_end), np.concatenate([s0.angles, np.zeros(3)]), t_eval=ts, method="DOP853",
                        rtol=1e-9, atol=1e-11, max_step=0.05)
        x = sol.y.T
        after = ts >= time
        residual[name] = float(np.degrees(np.max(np.abs(x[after, 2] - s_end.angles[2]))))
        k = np.minimum(np.round(ts / dt).astype(int), len(t) - 1)
        during = ~after
        root_err[name] = float(np.degrees(np.max(np.abs(x[during, 0] - q_ref[k[during], 0]))))
        peak[name] = float(np.max(np.abs(tau_ref - s0.holding_torque)))
    lin0, lin1 = lins[i_start], lins[i_end]
    freq = {mode: design_mode(lin1, mode)[0] / design_mode(lin0, mode)[0] - 1.0 for mode in ("clamped", "free")}
    a_change = tuple(float(v) for v in flats[i_end].a / flats[i_start].a - 1.0)
    return ScheduleStudy(float(from_deg), float(to_deg), float(time), tuple(float(v) for v in np.degrees(grid_e)),
                         residual, root_err, peak, freq, a_change)
