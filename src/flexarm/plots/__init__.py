"""Figures of flexarm's results, drawn as python-control draws them: ``*_plot(data, ax=None) -> Figure``.

Every function draws on the axes it is given (``ax``) or on a new
:class:`matplotlib.figure.Figure` (constrained layout, no pyplot, no backend chosen) and returns
the figure; none writes a file.  Saving, and choosing a backend, is the caller's (the CLI saves
with ``fig.savefig``).  matplotlib is imported inside the functions, so importing this package
costs nothing.  Angles are drawn in degrees, frequencies in rad/s (as flexarm prints them).

- :func:`run_plot`: one run's three tilt angles and command, zoomed to the action, the full run
  below; settling times marked, the run's verdict in the title.
- :func:`tip_overlay_plot`: several runs' tip angles on one axis.
- :func:`bode_plot`: the loop at the plant input, margins and crossovers marked.
- :func:`nyquist_plot`: the loop on the Nyquist contour, the encirclements of -1 counted.
- :func:`mode_shapes_plot`: the beam's mode shapes and slopes with the sensor places.
- :func:`moves_plot`: luffing moves side by side (planned and actual angles, command, root speed).
"""

from .common import arm_label, outcome
from .loops import bode_plot, nyquist_plot
from .modes import mode_shapes_plot
from .moves import moves_plot
from .runs import action_window, run_plot, tip_overlay_plot

__all__ = ["arm_label", "outcome", "action_window", "run_plot", "tip_overlay_plot", "bode_plot", "nyquist_plot",
           "mode_shapes_plot", "moves_plot"]
