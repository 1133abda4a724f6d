"""What every figure shares: a new figure or the caller's axes, the arm's name, a run's verdict."""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass
from pathlib import Path

from ..errors import ConfigError

__all__ = ["new_figure", "given_axes", "arm_label", "outcome", "Outcome", "VERDICT_COLOURS", "wrapped"]

#: Colour of each verdict's label (others: black).
VERDICT_COLOURS = {"settled": "C2", "not settled within the run": "C1", "limit cycle": "C1", "diverged": "C3",
                   "not stable": "C3"}


def new_figure(width: float, height: float):
    """A new :class:`matplotlib.figure.Figure` of ``width`` x ``height`` [in] with constrained layout
    (no label clipped), not registered with pyplot."""
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def wrapped(text: str, width: int = 95) -> str:
    """``text`` broken into lines of at most ``width`` characters (a title that fits its figure)."""
    return "\n".join(textwrap.fill(line, width) for line in text.split("\n"))


def given_axes(ax, count: int, what: str) -> list:
    """The caller's ``ax`` as a list of ``count`` axes (one Axes or a sequence of them)."""
    axes = list(ax.flat) if hasattr(ax, "flat") else (list(ax) if isinstance(ax, (list, tuple)) else [ax])
    if len(axes) != count:
        raise ConfigError("ax", f"{len(axes)} axes", f"{count} axes for {what}")
    return axes


def arm_label(arm) -> str:
    """The arm's name for a title: its file's stem (``paper arm`` for the built-in one) with the beam
    length, the tip mass and the elevation; a string is returned as it is."""
    if arm is None:
        return ""
    if isinstance(arm, str):
        return arm
    source = arm.source
    if source == "<built-in paper arm>":
        name = "paper arm"
    elif source.startswith("<"):
        name = source.strip("<>")
    else:
        name = Path(source).stem
    return f"{name} ({arm.beam.length:g} m beam, tip {arm.tip_mass:g} kg, {arm.elevation_deg:.3g} deg)"


@dataclass(frozen=True)
class Outcome:
    """How a run ended, for its label: the verdict and the times that go with it."""

    verdict: str
    settle_3deg_s: float
    settle_1deg_s: float
    diverged_time_s: float
    saturated_fraction: float
    diverged_signal: str | None = None
    reason: str = ""
    tail_saturated_fraction: float = math.nan

    @property
    def colour(self) -> str:
        return VERDICT_COLOURS.get(self.verdict, "k")

    def text(self) -> str:
        """``diverged at 1.83 s``, ``settled: below 1 deg after 2.1 s``, ..."""
        if self.verdict == "diverged" and math.isfinite(self.diverged_time_s):
            beyond = f" ({self.diverged_signal} beyond 45 deg)" if self.diverged_signal else ""
            return f"diverged at {self.diverged_time_s:.3g} s{beyond}"
        if self.verdict == "settled" and math.isfinite(self.settle_1deg_s):
            return f"settled: below 1 deg after {self.settle_1deg_s:.3g} s"
        if self.verdict == "limit cycle":
            if math.isfinite(self.tail_saturated_fraction):
                return f"limit cycle (at the limit {100 * self.tail_saturated_fraction:.0f} % of the last tenth)"
            return f"limit cycle (at the limit {100 * self.saturated_fraction:.0f} % of the run)"
        return self.verdict


def outcome(result, metrics=None, verdict=None) -> Outcome:
    """What to draw of a run's end: its ``verdict`` (a :class:`flexarm.analysis.verdict.Verdict` or its
    outcome string) or, without one, the verdict :func:`flexarm.analysis.verdict.run_verdict` gives
    from the run alone (no linear analysis), and the metrics' settling times."""
    from ..analysis.metrics import run_metrics
    from ..analysis.verdict import run_verdict

    if metrics is None:
        metrics = run_metrics(result)
    if verdict is None:
        verdict = run_verdict(result, None, metrics)
    reason = str(getattr(verdict, "reason", ""))
    tail = float(getattr(verdict, "tail_saturated_fraction", math.nan))
    verdict = str(getattr(verdict, "outcome", verdict))
    return Outcome(verdict, float(metrics.settle_3deg_s), float(metrics.settle_1deg_s),
                   float(metrics.diverged_time_s), float(metrics.saturated_fraction),
                   getattr(result, "diverged_signal", None), reason, tail)
