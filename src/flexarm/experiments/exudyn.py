"""The impact experiment's cases on the Exudyn arm (the independent, geometrically exact plant), and
the two plants side by side.

The controllers are the workspace's (designed on the equivalent model, or for ``lqr`` on the
linear test arm), aimed at the linear test arm's static readings as on the linear plant; ``free`` is
the motor-locked arm.  The loop is :func:`flexarm.sim.exudyn_loop.simulate_exudyn`; its damping is the
arm file's ``[damping]`` model (:attr:`Workspace.damping`, the same as the linear plant's) unless
one is given.  :func:`cross_plant` puts each case's below-1-deg time on both plants side by side with
how close each was (:func:`flexarm.analysis.settling_margin.settling_margin`); for one design it is
:func:`flexarm.tuning.plant_check.check_on_plants` (``flexarm tune --check-plant exudyn``: the winner).
"""

from __future__ import annotations

import concurrent.futures
import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError
from ..plant.exudyn.options import ExudynOptions
from .workspace import Workspace, as_workspace, case_spec

__all__ = ["PLANTS", "run_case_exudyn", "impact_experiment_exudyn", "PlantGap", "cross_plant"]

#: The plants a case runs on: the linear test arm and the Exudyn arm.
PLANTS = ("linear", "exudyn")


def run_case_exudyn(arm: ArmSpec | Workspace, case, duration: float = 100.0, *, dt: float | None = None, impact=None,
                    options=None, reference="static", name: str | None = None):
    """One case of the impact experiment (:data:`flexarm.controllers.registry.CASES`) on the Exudyn arm.

    Parameters
    ----------
    arm : ArmSpec or Workspace
        An arm (its gains the packaged file's) or a workspace (its arm and gains file).
    case : str or ControllerSpec
    duration : float
        [s].
    dt : float, optional
        Controller sample period [s] (default: the spec's).
    impact : HalfSineImpact, optional
        Default: the workspace's (sized on the linear motor-locked arm).
    options : ExudynOptions, optional
        The discretisation, the integrator and the beam's damping (default: the arm file's,
        :attr:`Workspace.damping`).
    reference : str or array_like
        The controllers' target (:meth:`Workspace.theta_ref`).
    name : str, optional
        The result's controller name (default: the case's).
    """
    from ..plant.exudyn import require_exudyn
    from ..sim.exudyn_loop import simulate_exudyn
    require_exudyn()
    ws = as_workspace(arm)
    spec, label = case_spec(ws, case, dt)
    controller = ws.controller(spec, reference)
    options = ExudynOptions() if options is None else options
    if options.damping is None:
        options = replace(options, damping=ws.damping)
    return simulate_exudyn(ws.arm, controller, duration, impact=ws.impact if impact is None else impact,
                           root=spec.ROOT, options=options, name=label if name is None else name)


def _run_one(job):
    arm, peak_force, spec, case, duration, kwargs = job
    return case, run_case_exudyn(Workspace(arm, None, peak_force), spec, duration, name=case, **kwargs)


def impact_experiment_exudyn(arm: ArmSpec | Workspace, cases=None, duration: float = 100.0, workers: int = 1,
                             gains=None, progress: Callable | None = None, **kwargs) -> dict:
    """Several cases (default: every case the workspace offers) on the Exudyn arm, with one impact and
    one damping; ``{case: SimulationResult}`` in the order of ``cases``.

    ``workers > 1`` runs the cases in that many processes (each case is one single-threaded Exudyn
    run).  ``progress(case, index, count)`` is called as each case starts (one
    process) or ends (several).  ``**kwargs`` go to :func:`run_case_exudyn`.
    """
    from ..plant.exudyn import require_exudyn

    require_exudyn()
    if not (isinstance(workers, int) and not isinstance(workers, bool) and workers >= 1):
        raise ConfigError("workers", workers, "a whole number of processes >= 1")
    ws = as_workspace(arm, gains)
    cases = list(ws.cases()) if cases is None else list(cases)
    kwargs.setdefault("impact", ws.impact)
    if workers == 1 or len(cases) == 1:
        out = {}
        for i, case in enumerate(cases):
            if progress is not None:
                progress(case, i, len(cases))
            out[case] = run_case_exudyn(ws, case, duration, **kwargs)
        return out
    # the specs go to the workers (a gains file is not picklable), the sample period already in them
    dt = kwargs.pop("dt", None)
    jobs = [(ws.arm, ws.peak_force, case_spec(ws, case, dt)[0], case, duration, kwargs) for case in cases]
    results = {}
    with concurrent.futures.ProcessPoolExecutor(max_workers=min(workers, len(cases))) as pool:
        for i, (case, result) in enumerate(pool.map(_run_one, jobs)):
            results[case] = result
            if progress is not None:
                progress(case, i, len(cases))
    return {case: results[case] for case in cases}


@dataclass(frozen=True)
class PlantGap:
    """One case on both plants: the below-``bound`` times with their margins, and the peak tip angles.

    Attributes
    ----------
    bound_deg : float
        [deg].
    linear, exudyn : SettlingMargin
        Of the tip-angle deviation [deg] on each plant (:func:`flexarm.analysis.settling_margin.settling_margin`).
    linear_peak_tip_deg, exudyn_peak_tip_deg : float
        [deg].
    linear_diverged, exudyn_diverged : bool
    """

    bound_deg: float
    linear: object
    exudyn: object
    linear_peak_tip_deg: float
    exudyn_peak_tip_deg: float
    linear_diverged: bool
    exudyn_diverged: bool

    @property
    def gap_s(self) -> float:
        """Exudyn's below-bound time minus the linear plant's [s] (NaN when either never settles)."""
        a, b = self.exudyn.settle_time, self.linear.settle_time
        return a - b if math.isfinite(a) and math.isfinite(b) else math.nan

    def as_dict(self) -> dict:
        return {"bound_deg": self.bound_deg, "linear": self.linear.as_dict(), "exudyn": self.exudyn.as_dict(),
                "gap_s": self.gap_s, "linear_peak_tip_deg": self.linear_peak_tip_deg,
                "exudyn_peak_tip_deg": self.exudyn_peak_tip_deg, "linear_diverged": self.linear_diverged,
                "exudyn_diverged": self.exudyn_diverged}


def _peak(result) -> float:
    tip = np.abs(np.degrees(np.asarray(result["dtheta_tip"], dtype=float)))
    tip = tip[np.isfinite(tip)]
    return float(np.max(tip)) if len(tip) else math.nan


def cross_plant(linear: dict, exudyn: dict, bound_deg: float = 1.0) -> dict:
    """``{case: PlantGap}`` for the cases run on both plants (``{case: SimulationResult}`` each)."""
    from ..analysis.settling_margin import tip_settling_margins

    if not bound_deg > 0.0:
        raise ConfigError("bound_deg", bound_deg, "a bound > 0 deg")
    out = {}
    for case in linear:
        if case not in exudyn:
            continue
        rl, re = linear[case], exudyn[case]
        out[case] = PlantGap(float(bound_deg), tip_settling_margins(rl, (bound_deg,))[float(bound_deg)],
                             tip_settling_margins(re, (bound_deg,))[float(bound_deg)], _peak(rl), _peak(re),
                             bool(rl.diverged), bool(re.diverged))
    return out
