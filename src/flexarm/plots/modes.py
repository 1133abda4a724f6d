"""The clamped beam's mode shapes and slopes, with the hinge A1 and the tilt sensors' places.

The tilt sensors read slopes: sensor 1 on rod 1 (the root, O-O'), sensor 2 at A2 (mode 2's
curvature zero), sensor 3 at the tip; the equivalent model's hinge A1 is at mode 2's slope zero.
"""

from __future__ import annotations

import numpy as np

from .common import arm_label, given_axes, new_figure, wrapped

__all__ = ["mode_shapes_plot"]


def mode_shapes_plot(modes, placement, ax=None, *, arm=None, count: int = 3):
    """The first ``count`` mode shapes (``phi_n(L) = 1``) and, below, their slopes ``phi_n' L`` (what
    the tilt sensors read), with A1, A2 and the tip marked and the sensors' readings as markers.

    Parameters
    ----------
    modes : flexarm.beam.BeamModes
    placement : flexarm.beam.SensorPlacement
    ax : matplotlib Axes or two of them (shapes, slopes), optional
        One Axes: the shapes alone.  Default: a new figure with both.
    arm : ArmSpec or str, optional
        The arm, named in the title.
    count : int
        Modes drawn (at most those held).

    Returns
    -------
    matplotlib.figure.Figure
    """
    given = ax is not None
    if ax is None:
        fig = new_figure(8.5, 7.0)
        axes = list(fig.subplots(2, 1, sharex=True))
    else:
        given = list(getattr(ax, "flat", ax)) if not hasattr(ax, "plot") else [ax]
        axes = given_axes(given, len(given) if len(given) in (1, 2) else 2, "mode_shapes_plot (shapes[, slopes])")
        fig = axes[0].figure
    length = modes.length
    x = np.linspace(0.0, length, 400)
    places = (("A1 (hinge)", placement.A1, ":"), ("A2 (sensor 2)", placement.A2, "--"),
              ("tip (sensor 3)", placement.tip, "--"))
    shown = min(count, modes.count)
    for n in range(1, shown + 1):
        colour = f"C{n - 1}"
        label = f"mode {n}: {modes.omega[n - 1]:.4g} rad/s ({modes.freq_hz[n - 1]:.3g} Hz)"
        axes[0].plot(x, modes.shape(n, x), color=colour, lw=1.2, label=label)
        if len(axes) > 1:
            axes[1].plot(x, modes.slope(n, x) * length, color=colour, lw=1.2, label=label)
            s = modes.slope(n, np.array([placement.A2, placement.tip])) * length
            axes[1].plot([placement.A2, placement.tip], s, "o", color=colour, ms=5)
    for a in axes:
        for _, pos, style in places:
            a.axvline(pos, color="0.35", ls=style, lw=0.9)
        a.axhline(0.0, color="k", lw=0.5)
        a.grid(True, alpha=0.3)
    top = axes[0]
    for name, pos, _ in places:
        top.annotate(name, (pos, 1.0), xycoords=("data", "axes fraction"), xytext=(0, 3),
                     textcoords="offset points", ha="center", va="bottom", fontsize=8)
    top.set_ylabel("deflection phi_n [-]\n(phi_n(tip) = 1)")
    top.legend(fontsize=8, loc="lower left")
    if len(axes) > 1:
        axes[1].set_ylabel("slope phi_n' L [-]\n(markers: sensors 2, 3)")
        axes[1].set_xlabel("arc length from O' [m] (sensor 1 on rod 1, before O')")
    else:
        top.set_xlabel("arc length from O' [m]")
    where = arm_label(arm)
    title = f"{where + ': ' if where else ''}beam modes ({modes.solver}) and the sensor places"
    if given:  # the caller's figure may hold other panels
        top.set_title(wrapped(title, 60), fontsize=9, pad=14)
    else:
        fig.suptitle(wrapped(title, 90), fontsize=11)
    return fig
