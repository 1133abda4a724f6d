"""The impact experiment's cases on the Exudyn arm (the independent, geometrically exact plant).

The controllers are the workspace's (designed on the equivalent model, or for ``lqr`` on the
linear test arm), aimed at the linear test arm's static readings as on the linear plant; ``free`` is
the motor-locked arm.  The loop is :func:`flexarm.sim.exudyn_loop.simulate_exudyn`; its damping is the
calibrated ``"kelvin_voigt"`` model unless one is given.
"""

from __future__ import annotations

import concurrent.futures

from ..arm import ArmSpec
from ..errors import ConfigError
from .workspace import Workspace

__all__ = ["run_case_exudyn", "impact_experiment_exudyn"]


def _workspace(arm, gains) -> Workspace:
    return arm if isinstance(arm, Workspace) else Workspace(arm, gains)


def run_case_exudyn(arm: ArmSpec | Workspace, case: str, duration: float = 100.0, *, impact=None, damping=None,
                    options=None, reference="static", gains=None):
    """One case of the impact experiment (:data:`flexarm.controllers.registry.CASES`) on the Exudyn arm.

    Parameters
    ----------
    arm : ArmSpec or Workspace
    case : str
    duration : float
        [s].
    impact : HalfSineImpact, optional
        Default: the workspace's (sized on the linear motor-locked arm).
    damping : DampingModel, optional
        Default: ``"kelvin_voigt"`` calibrated to the arm's free decay.
    options : ExudynOptions, optional
    reference : str or array_like
        The controllers' target (:meth:`Workspace.theta_ref`).
    gains : optional
        The gains file (only with an ``ArmSpec``).
    """
    from ..sim.exudyn_loop import simulate_exudyn

    ws = _workspace(arm, gains)
    controller = ws.controller(ws.spec(case), reference)
    return simulate_exudyn(ws.arm, controller, duration, impact=ws.impact if impact is None else impact,
                           damping=damping, root="locked" if controller is None else "torque", options=options,
                           name=case)


def _run_one(job):
    arm, case, duration, gains, kwargs = job
    return case, run_case_exudyn(arm, case, duration, gains=gains, **kwargs)


def impact_experiment_exudyn(arm: ArmSpec, cases=None, duration: float = 100.0, workers: int = 1, gains=None,
                             **kwargs) -> dict:
    """Several cases (default: every case the workspace offers) on the Exudyn arm, with one impact and
    one damping; ``{case: SimulationResult}`` in the order of ``cases``.

    ``workers > 1`` runs the cases in that many processes (each case is one single-threaded Exudyn run).
    """
    from ..plant.damping_models import calibrate_damping

    if not (isinstance(workers, int) and workers >= 1):
        raise ConfigError("workers", workers, "a whole number of processes >= 1")
    ws = Workspace(arm, gains)
    cases = list(ws.cases()) if cases is None else list(cases)
    kwargs.setdefault("impact", ws.impact)
    kwargs.setdefault("damping", calibrate_damping(arm, "kelvin_voigt"))
    if workers == 1:
        return {case: run_case_exudyn(ws, case, duration, **kwargs) for case in cases}
    jobs = [(arm, case, duration, gains, kwargs) for case in cases]
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
        results = dict(pool.map(_run_one, jobs))
    return {case: results[case] for case in cases}
