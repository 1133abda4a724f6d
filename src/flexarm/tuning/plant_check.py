"""The tuned winner checked on the second plant: one design on the linear test arm and on the Exudyn arm.

``flexarm tune --check-plant exudyn`` runs the search's winner, designed on the nominal arm, on both
plants with the same impact and damping and reports its below-1-deg times with their margins
(:class:`flexarm.experiments.exudyn.PlantGap`): a design tuned on the linear plant is then shown to
hold (or not) on the geometrically exact one.
"""

from __future__ import annotations

from ..arm import ArmSpec
from ..experiments.exudyn import PlantGap, cross_plant, run_case_exudyn
from ..experiments.impact import run_case
from ..experiments.workspace import Workspace, as_workspace

__all__ = ["check_on_plants"]


def check_on_plants(arm: ArmSpec | Workspace, spec, duration: float = 20.0, *, bound_deg: float = 1.0, gains=None,
                    options=None) -> PlantGap:
    """One design (a :class:`~flexarm.controllers.specs.ControllerSpec`, designed on the nominal arm)
    on both plants: the same impact, the same damping, ``duration`` [s] each; its :class:`PlantGap`.

    Parameters
    ----------
    arm : ArmSpec or Workspace
    spec : ControllerSpec or str
        The design (or a case of the registry).
    duration : float
        Simulated time on each plant [s].
    bound_deg : float
        The settling band [deg].
    gains : optional
        The gains file (only with an ``ArmSpec``).
    options : ExudynOptions, optional
    """
    ws = as_workspace(arm, gains)
    linear = run_case(ws, spec, duration)
    exudyn = run_case_exudyn(ws, spec, duration, options=options)
    return cross_plant({"design": linear}, {"design": exudyn}, bound_deg)["design"]
