"""Luffing moves side by side: the planned and the actual root and tip angles, the command with
the feedforward (the torque, or a cylinder's duty), and the drive's speed (the root's, or the
cylinder's nut speed against the plan's and the no-load speed), one column per move (profile).
Angles in degrees."""

from __future__ import annotations

import numpy as np

from .common import arm_label, given_axes, new_figure, wrapped

__all__ = ["moves_plot"]

#: Points drawn per line at most.
MAX_POINTS = 20000


def moves_plot(moves, ax=None, *, arm=None, title: str | None = None):
    """Moves (:class:`flexarm.experiments.MoveResult`) in columns: angles, command, root speed.

    Parameters
    ----------
    moves : sequence of MoveResult
    ax : array of matplotlib Axes, optional
        ``3 x len(moves)`` axes (row-major); default: a new figure.
    arm : ArmSpec or str, optional
        Named in the title.
    title : str, optional
        The move's description (default: from the first move).

    Returns
    -------
    matplotlib.figure.Figure
    """
    moves = list(moves)
    m = len(moves)
    if ax is None:
        fig = new_figure(4.2 * m, 8.0)
        axes = np.array(fig.subplots(3, m, sharex=True, squeeze=False))
    else:
        flat = given_axes(ax, 3 * m, f"{m} moves (3 rows)")
        axes = np.array(flat, dtype=object).reshape(3, m)
        fig = flat[0].figure
    for j, mv in enumerate(moves):
        r = mv.result
        k = max(1, len(r.t) // MAX_POINTS)
        t = r.t[::k]
        tp = mv.plan.t
        a0 = axes[0, j]
        a0.plot(t, np.degrees(r.signals["theta1"][::k]), label="root")
        a0.plot(t, np.degrees(r.signals["theta_tip"][::k]), label="tip")
        a0.plot(tp, np.degrees(mv.target[:, 0]), "k--", lw=0.8, label="planned")
        a0.plot(tp, np.degrees(mv.target[:, 2]), "k--", lw=0.8)
        a0.axvline(mv.time_s, color="grey", lw=0.6)
        a0.set_title(f"{mv.profile}: residual {mv.metrics.residual_peak_deg:.3g} deg")
        a0.set_ylabel("angle [deg]")
        a0.legend(fontsize=7)
        duty = mv.drive is not None
        axes[1, j].plot(t, r.signals["u"][::k], lw=0.8, label="command")
        axes[1, j].plot(tp, mv.plan.u_ff if not duty else mv.drive.duty, "k--", lw=0.8, label="feedforward")
        axes[1, j].set_ylabel("duty [-]" if duty else "u [N m]")
        axes[1, j].legend(fontsize=7)
        if duty:   # the drive's speed: the nut's, logged, against the plan's and the no-load speed
            axes[2, j].plot(t, 1e3 * r.signals["nut_speed"][::k], lw=0.8, label="nut")
            axes[2, j].plot(tp, 1e3 * mv.drive.speed, "k--", lw=0.8, label="planned")
            drive_spec = getattr(arm, "drive", None)
            if drive_spec is not None and drive_spec.is_cylinder:
                for sign in (1.0, -1.0):
                    axes[2, j].axhline(sign * 1e3 * drive_spec.speed, color="red", lw=0.6,
                                       label="no-load speed" if sign > 0 else None)
            axes[2, j].set_ylabel("cylinder speed [mm/s]")
            axes[2, j].legend(fontsize=7)
        else:
            speed = np.gradient(r.signals["theta1"], r.t)
            axes[2, j].plot(t, np.degrees(speed[::k]), lw=0.8)
            axes[2, j].set_ylabel("root speed [deg/s]")
        axes[2, j].set_xlabel("t [s]")
    if moves:
        first = moves[0]
        head = title or (f"{first.from_deg:g} -> {first.to_deg:g} deg in {first.time_s:g} s, {first.controller}"
                         + (f", {first.tip_mass:g} kg unknown at the tip" if first.tip_mass else ""))
        label = arm_label(arm)
        fig.suptitle(wrapped(head + (f"\n{label}" if label else "")))
    return fig
