"""Experiments on one arm: its workspace (everything built for it, once) and the impact experiment.

- :mod:`.workspace`: :class:`Workspace` (design models, test arms, impact, discretised plants and
  designs of one arm, each built once);
- :mod:`.impact`: :func:`run_case` (one case of the paper's impact experiment) and :func:`compare`
  (every case, the load offsets and the lower bound);
- :mod:`.moves`: :func:`run_move` (a planned luffing move, tracked, and what it leaves) with its
  :class:`MoveOptions`; its plans on the design model (:mod:`.move_plans`), on a cylinder the duty
  and the speed-limited transition (:mod:`.move_drive`), its metrics (:mod:`.move_metrics`);
- :mod:`.move_schedule`: :func:`elevation_study` (one design or a schedule over the elevation, on
  the nonlinear three-rod mechanism).
"""

from .impact import (LOAD_STEP, TIP_LOAD, CompareOptions, CompareResult, LoadOffsets, case_verdict, compare,
                     impact_experiment, load_offsets, run_case)
from .move_schedule import ScheduleStudy, elevation_study
from .moves import PROFILES, MoveMetrics, MoveOptions, MoveResult, run_move
from .workspace import REFERENCES, Workspace, experiment_impact

__all__ = ["Workspace", "REFERENCES", "experiment_impact", "run_case", "compare", "CompareOptions", "impact_experiment",
           "load_offsets", "case_verdict", "CompareResult", "LoadOffsets", "LOAD_STEP", "TIP_LOAD", "run_move", "MoveOptions",
           "MoveResult", "MoveMetrics", "PROFILES", "elevation_study", "ScheduleStudy"]
