"""Impact runs: one run's signals zoomed to the action, and several runs' tip angles overlaid.

The action window of a run ends a margin after it settles below 1 deg (half the settling time,
at least 1 s), shortly after it diverges, or at the end of a run that never settles; the full run
is drawn in a small panel below with that window shaded.  Angles in degrees.
"""

from __future__ import annotations

import math

import numpy as np

from .common import arm_label, given_axes, new_figure, outcome, wrapped

__all__ = ["action_window", "run_plot", "tip_overlay_plot"]

#: Points drawn per line at most (every k-th sample beyond).
MAX_POINTS = 20000
_LABELS = (("dtheta1", "rod 1 (sensor 1)"), ("dtheta_A2", "A2 (sensor 2)"), ("dtheta_tip", "tip (sensor 3)"))


def action_window(result, metrics=None, verdict=None) -> float:
    """End [s] of the part of ``result`` worth looking at (see the module text); the run's end at most."""
    o = outcome(result, metrics, verdict)
    end = float(result.t[-1])
    impact = (result.info or {}).get("impact") or {}
    floor = float(impact.get("start", 0.0) or 0.0) + float(impact.get("duration", 0.0) or 0.0) + 1.0
    if math.isfinite(o.diverged_time_s):
        w = o.diverged_time_s * 1.15 + 0.2
    elif o.verdict in ("settled",) and math.isfinite(o.settle_1deg_s):
        w = o.settle_1deg_s + max(0.5 * o.settle_1deg_s, 1.0)
    else:
        w = end
    return float(min(end, max(w, floor)))


def _window(result, stop: float | None):
    """Sample slice of ``t <= stop`` decimated to :data:`MAX_POINTS`."""
    n = len(result.t) if stop is None else int(np.searchsorted(result.t, stop, side="right"))
    return slice(0, max(n, 2), max(1, n // MAX_POINTS))


def _mark_times(ax, o, label: bool) -> None:
    if math.isfinite(o.diverged_time_s):
        ax.axvline(o.diverged_time_s, color="C3", lw=1.2, label=f"diverged at {o.diverged_time_s:.3g} s" if label else None)
        return
    for t, bound, colour in ((o.settle_3deg_s, 3, "C1"), (o.settle_1deg_s, 1, "C2")):
        if math.isfinite(t) and t > 0:
            ax.axvline(t, color=colour, lw=1.0, ls="-.", label=f"below {bound} deg after {t:.3g} s" if label else None)


def run_plot(result, ax=None, *, arm=None, case: str | None = None, metrics=None, verdict=None,
             window: float | None = None):
    """One impact run: the three tilt angles' deviations and the command, zoomed to the action.

    Parameters
    ----------
    result : flexarm.sim.SimulationResult
    ax : sequence of matplotlib Axes, optional
        Five axes (rod 1, A2, tip, command, full run) or four (no full-run panel); default: a new figure.
    arm : ArmSpec or str, optional
        The arm, named in the title (:func:`flexarm.plots.arm_label`).
    case : str, optional
        The case's name for the title (default ``result.controller``).
    metrics : flexarm.analysis.metrics.RunMetrics, optional
        The run's metrics (computed when not given).
    verdict : flexarm.analysis.verdict.Verdict, optional
        How the run ended (default: :func:`flexarm.analysis.verdict.run_verdict` of the run alone).
    window : float, optional
        End of the zoomed window [s] (default :func:`action_window`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if metrics is None:
        from ..analysis.metrics import run_metrics

        metrics = run_metrics(result)
    o = outcome(result, metrics, verdict)
    stop = action_window(result, metrics, o.verdict) if window is None else float(window)
    end = float(result.t[-1])
    overview = stop < 0.95 * end
    if ax is None:
        fig = new_figure(8.5, 10.5 if overview else 9.0)
        grid = fig.add_gridspec(5 if overview else 4, 1, height_ratios=[1, 1, 1.3, 1] + ([0.7] if overview else []))
        axes = [fig.add_subplot(grid[0])]
        axes += [fig.add_subplot(grid[i], sharex=axes[0]) for i in range(1, 4)]
        if overview:
            axes.append(fig.add_subplot(grid[4]))
    else:
        given = list(getattr(ax, "flat", ax))
        axes = given_axes(given, 5 if len(given) == 5 else 4, "run_plot (rod 1, A2, tip, command[, full run])")
        fig = axes[0].figure
        overview = overview and len(axes) == 5
    k = _window(result, stop)
    t = result.t[k]
    for i, (a, (name, label)) in enumerate(zip(axes[:3], _LABELS)):
        a.plot(t, np.degrees(result[name][k]), lw=0.8, color="C0")
        a.set_ylabel(f"{label}\n[deg]")
        a.grid(True, alpha=0.3)
        a.tick_params(labelbottom=False)
        _mark_times(a, o, label=(i == 2))
    tip = axes[2]
    for bound, style in ((1.0, "--"), (3.0, ":")):
        for s in (1, -1):
            tip.axhline(s * bound, color="0.45", lw=0.7, ls=style,
                        label=f"+-{bound:g} deg" if s == 1 else None)
    tip.legend(fontsize=8, loc="upper right")
    why = f"\n{wrapped(o.reason, 70)}" if o.reason and o.verdict != "settled" else ""
    tip.text(0.99, 0.04, o.text() + why, transform=tip.transAxes,
             va="bottom", ha="right", fontsize=8.5, color=o.colour, fontweight="bold",
             bbox={"facecolor": "white", "edgecolor": o.colour, "alpha": 0.85})
    locked = result.root == "locked"
    duty = "duty" in result.signals  # an electric cylinder: the command is the motor's duty
    command = axes[3]
    command.plot(t, result["torque" if locked else ("duty" if duty else "u")][k], lw=0.8, color="C3")
    limit = 1.0 if duty else result.u_limit
    unit = "" if duty else " N m"
    if np.isfinite(limit) and not locked:
        for s in (1, -1):
            command.axhline(s * limit, color="0.3", lw=0.7, ls="--",
                            label=f"limit +-{limit:g}{unit} (reached {100 * o.saturated_fraction:.0f} % "
                                  "of the run)" if s == 1 else None)
        command.legend(fontsize=8, loc="upper right")
    command.set_ylabel("cylinder torque\n[N m]" if locked else ("motor duty\n[-]" if duty else "command u\n[N m]"))
    command.set_xlabel("time [s]")
    command.grid(True, alpha=0.3)
    _mark_times(command, o, label=False)
    command.set_xlim(float(result.t[0]), stop)
    if overview:
        full = axes[4]
        kk = _window(result, None)
        full.plot(result.t[kk], np.degrees(result["dtheta_tip"][kk]), lw=0.5, color="C0")
        full.axvspan(float(result.t[0]), stop, color="C1", alpha=0.15, lw=0, label=f"the window above (0-{stop:.3g} s)")
        full.set_xlim(float(result.t[0]), end)
        full.set_xlabel("time [s]")
        full.set_ylabel("tip [deg]\nfull run")
        full.grid(True, alpha=0.3)
        full.legend(fontsize=7, loc="upper right")
    name = case or result.controller
    where = arm_label(arm)
    fig.suptitle(wrapped(f"{where + ': ' if where else ''}{name} ({result.root} root): {o.text()}", 90), fontsize=11)
    return fig


def tip_overlay_plot(results: dict, ax=None, *, arm=None, metrics: dict | None = None, verdicts: dict | None = None,
                     window: float | None = None):
    """The tip angles of several runs on one axis, zoomed to the controlled runs' action, and the full
    runs below; each run's time below 1 deg marked, each run's verdict in its label.

    Parameters
    ----------
    results : dict of str to SimulationResult
        The runs by case name.
    ax : sequence of two matplotlib Axes (zoomed, full) or one Axes, optional
    arm : ArmSpec or str, optional
        The arm, named in the title.
    metrics : dict of str to RunMetrics, optional
    verdicts : dict of str to Verdict, optional
        How each run ended (default: each run's own :func:`flexarm.analysis.verdict.run_verdict`).
    window : float, optional
        End of the zoomed window [s] (default: the latest action window among the controlled runs
        that settle; else among all that settle; else among the controlled runs that diverge; else
        the longest run).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from ..analysis.metrics import run_metrics

    metrics = dict(metrics or {})
    for name, r in results.items():
        metrics.setdefault(name, run_metrics(r))
    verdicts = verdicts or {}
    outcomes = {name: outcome(r, metrics[name], verdicts.get(name)) for name, r in results.items()}
    end = max(float(r.t[-1]) for r in results.values())
    from_divergence = False
    if window is None:
        controlled = [n for n in results if results[n].controller != "none" and results[n].root != "locked"]
        settled = [n for n, o in outcomes.items() if o.verdict == "settled"]
        # the controlled runs that settle; else those that diverge (up to their divergence); else all
        pick = ([n for n in controlled if n in settled] or settled
                or [n for n in controlled if math.isfinite(outcomes[n].diverged_time_s)])
        from_divergence = bool(pick) and not settled
        window = max((action_window(results[n], metrics[n], outcomes[n].verdict) for n in pick), default=end)
    if ax is None:
        fig = new_figure(9.5, 7.5)
        zoom, full = fig.subplots(2, 1, height_ratios=[2.2, 1])
    else:
        axes = list(getattr(ax, "flat", ax)) if not hasattr(ax, "plot") else [ax]
        zoom, full = (axes + [None])[:2]
        fig = zoom.figure
    top = 0.0
    for i, (name, r) in enumerate(results.items()):
        o = outcomes[name]
        colour, style = f"C{i % 10}", ("-", "--", ":")[(i // 10) % 3]  # more than ten runs: dashed
        k = _window(r, window)
        tip = np.degrees(r["dtheta_tip"][k])
        label = f"{name}: {o.text()}"
        zoom.plot(r.t[k], tip, lw=0.9, color=colour, ls=style, label=label)
        if (from_divergence or o.verdict != "diverged") and np.any(np.isfinite(tip)):
            top = max(top, float(np.nanmax(np.abs(tip))))
        if math.isfinite(o.settle_1deg_s) and o.settle_1deg_s <= window and o.verdict != "diverged":
            zoom.plot([o.settle_1deg_s], [0.0], marker="v", ms=7, color=colour, ls="none")
        if full is not None:
            kk = _window(r, None)
            full.plot(r.t[kk], np.degrees(r["dtheta_tip"][kk]), lw=0.5, color=colour, ls=style)
    for a in (zoom, full):
        if a is None:
            continue
        for bound, style in ((1.0, "--"), (3.0, ":")):
            for s in (1, -1):
                a.axhline(s * bound, color="0.45", lw=0.7, ls=style)
        a.grid(True, alpha=0.3)
        a.set_xlabel("time [s]")
    lim = 1.1 * max(top, 3.5)
    zoom.set_ylim(-lim, lim)
    zoom.set_xlim(0.0, window)
    zoom.set_ylabel("tip angle deviation [deg]")
    zoom.set_title("triangles: below 1 deg from then on; dashed / dotted: +-1 / +-3 deg", fontsize=9)
    zoom.legend(fontsize=7.5, loc="best", ncol=1 if len(results) < 6 else 2)
    if full is not None:
        full.set_ylim(-lim, lim)
        full.set_xlim(0.0, end)
        if window < 0.95 * end:
            full.axvspan(0.0, window, color="C1", alpha=0.15, lw=0)
        full.set_ylabel("tip [deg]\nfull runs")
    where = arm_label(arm)
    fig.suptitle(wrapped(f"{where + ': ' if where else ''}tip angle after the impact, {len(results)} cases", 100),
                 fontsize=11)
    return fig
