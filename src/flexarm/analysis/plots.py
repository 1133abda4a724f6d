"""Figures of impact runs in the manner of the paper's Figs. 5, 7 and 8 (matplotlib, Agg).

Plotting is kept here: the simulation never imports matplotlib.  Angles in degrees.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["plot_run", "plot_tip_overlay"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _every(result, points: int = 20000) -> int:
    return max(1, len(result.t) // points)


def plot_run(result, path: str | Path, title: str | None = None) -> Path:
    """The three tilt angles (rod 1, A2, tip; deviation from static) and the command against time.

    Parameters
    ----------
    result : flexarm.sim.SimulationResult
    path : str or Path
        PNG file to write.
    title : str, optional
    """
    plt = _pyplot()
    k = _every(result)
    t = result.t[::k]
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    labels = (("dtheta1", "sensor 1 (rod 1)"), ("dtheta_A2", "sensor 2 (A2)"), ("dtheta_tip", "sensor 3 (tip)"))
    for ax, (name, label) in zip(axes[:3], labels):
        ax.plot(t, np.degrees(result[name][::k]), lw=0.7)
        ax.set_ylabel(f"{label}\n[deg]")
        ax.grid(True, alpha=0.3)
    for bound in (1.0, 3.0):
        axes[2].axhline(bound, color="0.5", lw=0.5, ls="--")
        axes[2].axhline(-bound, color="0.5", lw=0.5, ls="--")
    torque_name = "torque" if result.root == "locked" else "u"
    axes[3].plot(t, result[torque_name][::k], lw=0.7, color="C3")
    if np.isfinite(result.u_limit) and result.root != "locked":
        for s in (1, -1):
            axes[3].axhline(s * result.u_limit, color="0.5", lw=0.5, ls="--")
    axes[3].set_ylabel("cylinder torque [N m]" if result.root == "locked" else "command u [N m]")
    axes[3].set_xlabel("time [s]")
    axes[3].grid(True, alpha=0.3)
    status = f", diverged at {result.diverged_time:.2f} s" if result.diverged else ""
    fig.suptitle(title or f"{result.controller} ({result.root} root){status}")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_tip_overlay(results: dict, path: str | Path, window: float | None = 30.0, zoom: float | None = 6.0) -> Path:
    """Tip-angle deviation of several runs on one axis (first ``window`` [s], None for all), and below
    it the first ``zoom`` [s] of the runs that stay below 1 deg within ``zoom``, at +-5 deg (None: no
    zoom panel)."""
    from .metrics import settling_time


    plt = _pyplot()
    fig, axes = plt.subplots(2 if zoom else 1, 1, figsize=(9, 7.5 if zoom else 4.5), squeeze=False)
    panels = [(axes[0, 0], window, None)] + ([(axes[1, 0], zoom, 5.0)] if zoom else [])
    for ax, span, ylim in panels:
        for i, (name, result) in enumerate(results.items()):
            if ylim is not None and (result.diverged or not
                                     settling_time(result.t, result["dtheta_tip"], math.radians(1.0)) <= span):
                continue
            k = _every(result)
            t = result.t[::k]
            mask = t <= span if span is not None else slice(None)
            label = name + (" (diverged)" if result.diverged else "")
            ax.plot(t[mask], np.degrees(result["dtheta_tip"][::k][mask]), lw=0.8, label=label, color=f"C{i % 10}")
        for bound in (1.0, 3.0):
            ax.axhline(bound, color="0.5", lw=0.5, ls="--")
            ax.axhline(-bound, color="0.5", lw=0.5, ls="--")
        if ylim is not None:
            ax.set_ylim(-ylim, ylim)
            ax.set_title(f"the runs below 1 deg within {span:g} s (dashed: +-1 and +-3 deg)", fontsize=9)
            if any(not line.get_label().startswith("_") for line in ax.lines):
                ax.legend(fontsize=8, loc="lower right")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("tip angle deviation [deg]")
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8, ncol=2)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
