"""The sweep's figures (matplotlib, Agg): pass rate against each dimension, and the settling time.

- ``pass_rate.png``: one panel per varied dimension; the pass rate of each case in bins of the
  dimension (a grid's or choice's values, at most :data:`MAX_LEVELS` of them; else :data:`BINS` bins
  of equal count) with the bins' Clopper-Pearson 95 % intervals as error bars.
- ``settling.png``: one panel per dimension; every run's time below 1 deg against the dimension's
  value, per case; runs that never settle (or diverge) are drawn as crosses on the top edge.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .dimensions import DIMENSIONS
from .summary import case_columns, pass_rate_ci

__all__ = ["write_figures", "MAX_LEVELS", "BINS"]

MAX_LEVELS = 12
BINS = 8
#: Points per case drawn in a scatter (every k-th row beyond that).
MAX_POINTS = 5000


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def bins(x: np.ndarray, discrete: bool) -> tuple[np.ndarray, np.ndarray]:
    """``(bin index of every value, bin centres)``: the distinct levels of a ``discrete`` dimension
    (at most :data:`MAX_LEVELS`), else equal-count bins."""
    levels = np.unique(x)
    if discrete and len(levels) <= MAX_LEVELS:
        return np.searchsorted(levels, x), levels
    edges = np.unique(np.quantile(x, np.linspace(0.0, 1.0, BINS + 1)))
    index = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2)
    centres = np.array([np.mean(x[index == b]) if np.any(index == b) else np.nan for b in range(len(edges) - 1)])
    return index, centres


def _label(dim: str) -> str:
    unit = DIMENSIONS[dim].unit
    return dim if unit == "-" else f"{dim} [{unit}]"


def _grid(plt, n: int):
    ncol = min(3, n)
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.2 * nrow), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, list(axes.flat[:n])


def write_figures(spec, table, folder: Path) -> list[str]:
    """Write the figures of ``table`` (the sweep's rows) into ``folder``; their file names."""
    dims = spec.dimensions
    if not dims or table.num_rows == 0:
        return []
    plt = _pyplot()
    cols = {c.name: case_columns(table, c.name) for c in spec.cases}
    written = []

    fig, axes = _grid(plt, len(dims))
    kinds = dict(spec.vary)
    for ax, dim in zip(axes, dims):
        for j, case in enumerate(spec.cases):
            c = cols[case.name]
            index, centres = bins(c[dim].astype(float), kinds[dim].kind in ("grid", "choice"))
            rate, lo, hi = [], [], []
            for b in range(len(centres)):
                sel = c["passed"][index == b]
                r = float(np.mean(sel)) if len(sel) else math.nan
                a, z = pass_rate_ci(int(np.sum(sel)), len(sel))
                rate.append(r)
                lo.append(r - a if len(sel) else 0.0)
                hi.append(z - r if len(sel) else 0.0)
            ax.errorbar(centres, rate, yerr=[lo, hi], marker="o", ms=3, lw=1, capsize=2, color=f"C{j}",
                        label=case.name)
        ax.set_xlabel(_label(dim))
        ax.set_ylabel("pass rate")
        ax.set_ylim(-0.03, 1.03)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    bounds = ", ".join(f"{k} <= {v:g}" for k, v in spec.criteria.bounds)
    fig.suptitle(f"pass rate (stable{', ' + bounds if bounds else ''}), 95 % Clopper-Pearson intervals",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(folder / "pass_rate.png", dpi=110)
    plt.close(fig)
    written.append("pass_rate.png")

    fig, axes = _grid(plt, len(dims))
    for ax, dim in zip(axes, dims):
        finite_max = 0.0
        for case in spec.cases:
            s = cols[case.name]["settle_1deg_s"]
            ok = np.isfinite(s)
            finite_max = max(finite_max, float(np.max(s[ok])) if np.any(ok) else 0.0)
        top = max(finite_max, spec.duration) * 1.05
        for j, case in enumerate(spec.cases):
            c = cols[case.name]
            step = max(1, len(c["sample"]) // MAX_POINTS)
            x, s = c[dim][::step].astype(float), c["settle_1deg_s"][::step]
            ok = np.isfinite(s)
            ax.scatter(x[ok], s[ok], s=6, alpha=0.5, color=f"C{j}", label=case.name)
            ax.scatter(x[~ok], np.full(int(np.sum(~ok)), top), s=14, marker="x", color=f"C{j}")
        ax.set_xlabel(_label(dim))
        ax.set_ylabel("below 1 deg after [s]")
        ax.set_ylim(0.0, top * 1.03)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("time below 1 deg per run (x on the top edge: never settled or diverged)", fontsize=9)
    fig.tight_layout()
    fig.savefig(folder / "settling.png", dpi=110)
    plt.close(fig)
    written.append("settling.png")
    return written
