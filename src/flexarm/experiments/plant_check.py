"""One design on both plants: the linear test arm and the geometrically exact Exudyn arm.

:func:`check_on_plants` runs the same design, impact and damping on each and returns the
:class:`~flexarm.experiments.exudyn.PlantGap` (below-N-deg times, peaks, divergence), which
``flexarm tune --check-plant exudyn`` reports for its winner.
"""

from __future__ import annotations

from ..arm import ArmSpec
from .exudyn import PlantGap, cross_plant, run_case_exudyn
from .impact import run_case
from .workspace import Workspace, as_workspace

__all__ = ["check_on_plants"]


def check_on_plants(arm: ArmSpec | Workspace, spec, duration: float = 20.0, *, bound_deg: float = 1.0, gains=None,
                    options=None) -> PlantGap:
    """One design (a :class:`~flexarm.controllers.specs.ControllerSpec`, designed on the nominal arm)
    on both plants: the same impact, the same damping, ``duration`` [s] each; its :class:`PlantGap`."""
    ws = as_workspace(arm, gains)
    linear = run_case(ws, spec, duration)
    exudyn = run_case_exudyn(ws, spec, duration, options=options)
    return cross_plant({"design": linear}, {"design": exudyn}, bound_deg)["design"]
