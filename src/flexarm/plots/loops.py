"""The sampled loop at the plant input: Bode diagram (margins and crossovers marked) and Nyquist plot
(the encirclements of -1 counted, for the open-loop-unstable loops of a torque-driven arm).

Frequencies in rad/s, as flexarm prints them.  The phase is drawn wrapped into [-360, 0) deg, so that
-180 deg is in the middle and the phase margin reads off directly; the lightly damped resonances'
turns would otherwise pile up into thousands of degrees.  The Nyquist curve's radius is compressed
beyond ``|L| = 1`` (``1 + log10 |L|``), which keeps -1 where it is and the angles as they are.
"""

from __future__ import annotations

import math

import numpy as np

from .common import arm_label, given_axes, new_figure, wrapped

__all__ = ["bode_plot", "nyquist_plot", "wrapped_phase_deg", "compressed"]


def wrapped_phase_deg(loop: np.ndarray) -> np.ndarray:
    """The phase of ``loop`` [deg] in [-360, 0)."""
    return np.remainder(np.angle(loop, deg=True), 360.0) - 360.0


def _broken(y: np.ndarray, jump: float) -> np.ndarray:
    """``y`` with NaN put where it jumps by more than ``jump`` (no line drawn across a wrap)."""
    y = np.array(y, dtype=float)
    y[1:][np.abs(np.diff(y)) > jump] = np.nan
    return y


def _title(arm, case, text: str) -> str:
    where = arm_label(arm)
    head = ": ".join(p for p in (where, case) if p)
    return wrapped(f"{head}\n{text}" if head else text, 90)


def bode_plot(analysis, ax=None, *, arm=None, case: str | None = None):
    """Bode diagram of the loop at the plant input, ``L = -K G`` of :func:`flexarm.analysis.loop_analysis`.

    The gain and phase crossovers of the margins are dashed vertical lines (in the legend with
    their frequencies), the gain margin an arrow from ``|L|`` to 0 dB at the phase crossover, the
    phase margin an arrow from -180 deg to the phase at the gain crossover.

    Parameters
    ----------
    analysis : flexarm.analysis.LoopAnalysis
    ax : two matplotlib Axes (magnitude, phase), optional
        Default: a new figure.
    arm : ArmSpec or str, optional
        The arm, named in the title.
    case : str, optional
        The case, named in the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if ax is None:
        fig = new_figure(8.5, 7.0)
        ax_m, ax_p = fig.subplots(2, 1, sharex=True)
    else:
        ax_m, ax_p = given_axes(ax, 2, "bode_plot (magnitude, phase)")
        fig = ax_m.figure
    w, L = analysis.omega, analysis.loop
    mag = 20.0 * np.log10(np.maximum(np.abs(L), 1e-300))
    ax_m.semilogx(w, mag, lw=1.0, color="C0")
    ax_m.axhline(0.0, color="k", lw=0.7)
    lo, hi = np.percentile(mag, [0.5, 99.5])
    ax_m.set_ylim(max(lo, -150.0) - 10.0, min(hi, 150.0) + 10.0)
    ax_m.set_ylabel("|L| [dB]")
    phase = wrapped_phase_deg(L)
    ax_p.semilogx(w, _broken(phase, 180.0), lw=1.0, color="C0")
    ax_p.axhline(-180.0, color="k", lw=0.7)
    ax_p.set_ylim(-360.0, 0.0)
    ax_p.set_yticks(np.arange(-360.0, 1.0, 45.0))
    ax_p.set_ylabel("phase of L [deg]\n(wrapped to [-360, 0))")
    ax_p.set_xlabel("frequency [rad/s]")
    if math.isfinite(analysis.gain_crossover):
        wgc = analysis.gain_crossover
        for a in (ax_m, ax_p):
            a.axvline(wgc, color="C1", lw=0.9, ls="--",
                      label=f"gain crossover {wgc:.4g} rad/s" if a is ax_m else None)
        ph = -180.0 + analysis.phase_margin_deg
        ax_p.annotate("", xy=(wgc, ph), xytext=(wgc, -180.0),
                      arrowprops={"arrowstyle": "->", "color": "C1", "lw": 1.6})
        ax_p.plot([wgc], [ph], "o", color="C1", ms=5, label=f"phase margin {analysis.phase_margin_deg:.3g} deg")
    if math.isfinite(analysis.phase_crossover):
        wpc = analysis.phase_crossover
        for a in (ax_m, ax_p):
            a.axvline(wpc, color="C2", lw=0.9, ls="--",
                      label=f"phase crossover {wpc:.4g} rad/s" if a is ax_m else None)
        m_pc = -analysis.gain_margin_db
        ax_m.annotate("", xy=(wpc, 0.0), xytext=(wpc, m_pc),
                      arrowprops={"arrowstyle": "->", "color": "C2", "lw": 1.6})
        ax_m.plot([wpc], [m_pc], "s", color="C2", ms=5, label=f"gain margin {analysis.gain_margin_db:.3g} dB")
    for a in (ax_m, ax_p):
        a.grid(True, which="both", lw=0.3)
        a.set_xlim(float(w[0]), math.pi / analysis.dt)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8, loc="lower left")
    lo_g, hi_g = analysis.gain_window
    verdict = "stable" if analysis.stable else "UNSTABLE"
    fig.suptitle(_title(arm, case, f"loop at the plant input: {verdict}, PM {analysis.phase_margin_deg:.3g} deg, "
                                   f"GM {analysis.gain_margin_db:.3g} dB, actuator-gain window "
                                   f"[{lo_g:.3g}, {hi_g:.3g}], slowest pole {analysis.max_real_pole:.3g} 1/s"),
                 fontsize=10)
    return fig


def compressed(loop: np.ndarray) -> np.ndarray:
    """``loop`` with its radius ``r`` drawn as ``r`` up to 1 and ``1 + log10 r`` beyond."""
    r = np.abs(loop)
    with np.errstate(divide="ignore"):
        rho = np.where(r <= 1.0, r, 1.0 + np.log10(np.maximum(r, 1.0)))
    return rho * np.exp(1j * np.angle(loop))


def nyquist_plot(response, ax=None, *, arm=None, case: str | None = None):
    """Nyquist plot of the loop at the plant input on :func:`flexarm.analysis.nyquist_response`'s contour.

    Solid: the upper half of the contour (positive frequencies), dashed: its mirror image; arrows
    show the direction of increasing frequency.  The crossings of the negative real axis are marked
    with the actuator-gain factor ``1 / |L|`` that would put them on -1 (labelled where it lies in
    [0.01, 100]).  The title states the count:
    ``N`` clockwise encirclements of -1, ``P`` open-loop poles outside the unit circle, ``Z = N + P``
    closed-loop poles outside.

    Parameters
    ----------
    response : flexarm.analysis.NyquistResponse
    ax : matplotlib Axes, optional
        Default: a new figure.
    arm : ArmSpec or str, optional
        The arm, named in the title.
    case : str, optional
        The case, named in the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if ax is None:
        fig = new_figure(7.5, 7.5)
        ax = fig.subplots()
    else:
        (ax,) = given_axes(ax, 1, "nyquist_plot")
        fig = ax.figure
    L = response.loop
    c = compressed(L)
    ax.plot(c.real, c.imag, color="C0", lw=1.0, label="L, frequency 0 to pi/dt")
    ax.plot(c.real[::-1], -c.imag[::-1], color="C0", lw=0.8, ls="--", label="its mirror image (negative frequency)")
    n = len(c)
    for i in np.linspace(0, n - 2, 7).astype(int)[1:-1]:
        ax.annotate("", xy=(c.real[i + 1], c.imag[i + 1]), xytext=(c.real[i], c.imag[i]),
                    arrowprops={"arrowstyle": "-|>", "color": "C0", "lw": 1.0, "mutation_scale": 14})
    phi = np.linspace(0.0, 2.0 * math.pi, 361)
    for rho, text in ((1.0, "|L| = 1"), (2.0, "|L| = 10"), (3.0, "|L| = 100")):
        ax.plot(rho * np.cos(phi), rho * np.sin(phi), color="0.6", lw=0.6, ls=":" if rho > 1 else "-")
        ax.annotate(text, (rho * math.cos(math.radians(60)), rho * math.sin(math.radians(60))), fontsize=7, color="0.4")
    im = L.imag
    cross = np.nonzero((np.sign(im[:-1]) * np.sign(im[1:]) < 0) & (L.real[:-1] < 0))[0]
    # the ends of the half contour (z = 1 and z = -1) lie on the real axis: crossings too
    ends = [L.real[i] for i in (0, -1) if L.real[i] < 0 and abs(im[i]) <= 1e-9 * abs(L[i])]
    points = [L.real[i] + im[i] / (im[i] - im[i + 1]) * (L.real[i + 1] - L.real[i]) for i in cross] + ends
    labelled = []
    for j, x in enumerate(points):
        xc = float(compressed(np.array([x + 0j]))[0].real)
        ax.plot([xc], [0.0], "o", color="C2", ms=5, label="crosses the negative real axis (x: the gain that "
                                                          "puts it on -1)" if j == 0 else None)
        # label the crossings that bound a plausible gain change, not two on top of each other
        if 1e-2 <= 1.0 / abs(x) <= 1e2 and all(abs(xc - other) > 0.25 for other in labelled):
            labelled.append(xc)
            ax.annotate(f"x{1.0 / abs(x):.3g}", (xc, 0.0), textcoords="offset points",
                        xytext=(0, 8 + 10 * (len(labelled) % 2)), fontsize=7, ha="center", color="C2")
    ax.plot([-1.0], [0.0], "+", color="C3", ms=16, mew=2.0, label="-1")
    ax.axhline(0.0, color="k", lw=0.4)
    ax.axvline(0.0, color="k", lw=0.4)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("Re L (radius beyond 1 drawn as 1 + log10 |L|)")
    ax.set_ylabel("Im L")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7.5, loc="lower right")
    N, P, Z = response.encirclements, response.open_loop_unstable, response.closed_loop_unstable
    verdict = "closed loop stable" if Z == 0 else f"closed loop UNSTABLE ({Z} poles outside)"
    text = (f"Nyquist: N = {N} clockwise encirclement{'s' if abs(N) != 1 else ''} of -1, P = {P} open-loop "
            f"pole{'s' if P != 1 else ''} outside the unit circle: Z = N + P = {N + P}, {verdict}")
    if not response.consistent:
        text += f"\n(the count disagrees with the closed-loop poles: Z = {Z})"
    if response.indented:
        text += f"\n{len(response.indented)} pole(s) on the unit circle passed outside (counted stable)"
    fig.suptitle(_title(arm, case, text), fontsize=10)
    return fig
