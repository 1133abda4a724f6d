"""The sweep's figures: pass rate against each dimension, and the settling time.

- ``pass_rate.png``: one panel per varied dimension; the pass rate of each case in bins of the
  dimension (a grid's or choice's values, at most :data:`MAX_LEVELS` of them; else :data:`BINS` bins
  of equal count) with the bins' Clopper-Pearson 95 % intervals as error bars.
- ``settling.png``: one panel per dimension; every run's time below 1 deg against the dimension's
  value, per case; runs that never settle (or diverge) are drawn as crosses on the top edge.

Drawn as every flexarm figure is (:mod:`flexarm.plots`): ``*_plot(spec, table, ax=None) -> Figure``,
nothing saved by the drawing: ``flexarm sweep`` (:mod:`flexarm.cli.sweep`) saves them in the sweep's folder.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..plots.common import arm_label, given_axes, new_figure, wrapped
from .dimensions import DIMENSIONS
from .summary import case_columns, pass_rate_ci

__all__ = ["pass_rate_plot", "settling_plot", "sweep_figures", "MAX_LEVELS", "BINS"]

MAX_LEVELS = 12
BINS = 8
#: Points per case drawn in a scatter (every k-th row beyond that).
MAX_POINTS = 5000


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


def _grid(ax, n: int):
    """``(figure, n axes)``: the caller's ``ax`` (n of them) or a new figure of up to three columns."""
    if ax is not None:
        axes = given_axes(list(getattr(ax, "flat", ax)) if not hasattr(ax, "plot") else [ax], n,
                          f"one panel per varied dimension ({n})")
        return axes[0].figure, axes
    ncol = min(3, n)
    nrow = math.ceil(n / ncol)
    fig = new_figure(4.2 * ncol, 3.2 * nrow + 0.4)
    axes = fig.subplots(nrow, ncol, squeeze=False)
    for a in axes.flat[n:]:
        a.set_visible(False)
    return fig, list(axes.flat[:n])


def _title(spec, text: str) -> str:
    return wrapped(f"{Path(spec.source).stem}, {arm_label(spec.arm)}, {spec.samples} samples: {text}",
                   40 * min(3, len(spec.dimensions)))


def pass_rate_plot(spec, table, ax=None):
    """Each case's pass rate in bins of each varied dimension, with the bins' 95 % intervals.

    Parameters
    ----------
    spec : flexarm.sweep.SweepSpec
    table : pyarrow.Table
        The sweep's rows.
    ax : matplotlib Axes, one per dimension of ``spec``, optional
        Default: a new figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    dims = spec.dimensions
    cols = {c.name: case_columns(table, c.name) for c in spec.cases}
    fig, axes = _grid(ax, len(dims))
    kinds = dict(spec.vary)
    for a, dim in zip(axes, dims):
        for j, case in enumerate(spec.cases):
            c = cols[case.name]
            index, centres = bins(c[dim].astype(float), kinds[dim].kind in ("grid", "choice"))
            rate, lo, hi = [], [], []
            for b in range(len(centres)):
                sel = c["passed"][index == b]
                r = float(np.mean(sel)) if len(sel) else math.nan
                low, high = pass_rate_ci(int(np.sum(sel)), len(sel))
                rate.append(r)
                lo.append(r - low if len(sel) else 0.0)
                hi.append(high - r if len(sel) else 0.0)
            a.errorbar(centres, rate, yerr=[lo, hi], marker="o", ms=3, lw=1, capsize=2, color=f"C{j}",
                       label=case.name)
        a.set_xlabel(_label(dim))
        a.set_ylabel("pass rate")
        a.set_ylim(-0.03, 1.03)
        a.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    bounds = ", ".join(f"{k} <= {v:g}" for k, v in spec.criteria.bounds)
    fig.suptitle(_title(spec, f"pass rate (stable{', ' + bounds if bounds else ''}), 95 % Clopper-Pearson "
                              "intervals"), fontsize=9)
    return fig


def settling_plot(spec, table, ax=None):
    """Every run's time below 1 deg against each varied dimension, per case; crosses on the top edge
    for the runs that never settle or diverge.  Parameters as :func:`pass_rate_plot`."""
    dims = spec.dimensions
    cols = {c.name: case_columns(table, c.name) for c in spec.cases}
    fig, axes = _grid(ax, len(dims))
    for a, dim in zip(axes, dims):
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
            a.scatter(x[ok], s[ok], s=6, alpha=0.5, color=f"C{j}", label=case.name)
            a.scatter(x[~ok], np.full(int(np.sum(~ok)), top), s=14, marker="x", color=f"C{j}")
        a.set_xlabel(_label(dim))
        a.set_ylabel("below 1 deg after [s]")
        a.set_ylim(0.0, top * 1.03)
        a.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(_title(spec, "time below 1 deg per run (x on the top edge: never settled or diverged)"), fontsize=9)
    return fig


def sweep_figures(spec, table) -> dict:
    """``{file name: Figure}`` of the sweep's figures (none when nothing varies or no row ran)."""
    if not spec.dimensions or table.num_rows == 0:
        return {}
    return {"pass_rate.png": pass_rate_plot(spec, table), "settling.png": settling_plot(spec, table)}
