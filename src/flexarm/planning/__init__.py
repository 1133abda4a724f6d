"""Motion planning: rest-to-rest moves of the flat output, input shapers, and the tracked reference.

- :mod:`.profiles`: the transitions ``0 -> 1`` (the polynomial of order ``r``, the trapezoid);
- :mod:`.shapers`: ZV, ZVD and EI input shapers and their residual vibration;
- :mod:`.plan`: a move of a design model's flat output: the reference coordinates, rates and the
  feedforward input (:class:`MovePlan`);
- :mod:`.schedule`: the same over the elevation, from the design models of several elevations;
- :mod:`.stroke`: a move planned in a cylinder's stroke (constant cylinder speed) and the duty
  feedforward that drives it.

Imports the flat output, the linear model and the arm's drive spec only (layer of ``controllers`` and ``plant``).
"""

from .plan import MODES, MovePlan, design_mode, plan_flat, plan_quasi_static, shaped
from .schedule import ElevationSchedule, ScheduledPlan, plan_scheduled, static_path
from .profiles import Transition, cruise_transition, polynomial_transition, trapezoid_transition
from .stroke import DutyFeedforward, StrokeGeometry, duty_feedforward, root_path
from .shapers import SHAPERS, Shaper, design_shaper, residual_vibration

__all__ = ["MovePlan", "plan_flat", "plan_quasi_static", "shaped", "design_mode", "MODES", "Transition",
           "polynomial_transition", "trapezoid_transition", "SHAPERS", "Shaper", "design_shaper",
           "residual_vibration", "ElevationSchedule", "ScheduledPlan", "plan_scheduled", "static_path",
           "cruise_transition", "StrokeGeometry", "root_path", "duty_feedforward", "DutyFeedforward"]
