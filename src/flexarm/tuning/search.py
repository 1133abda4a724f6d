"""The search: a coarse grid on both cores, then Nelder-Mead on the worst case.

The grids themselves (what is searched, scaled by the design model) are :mod:`flexarm.tuning.grids`.

Candidates are the registry's specs (:mod:`flexarm.controllers.specs`), searched in logarithms.
ADRC (:class:`~flexarm.controllers.specs.FlatADRCSpec`): the chain order (2 = the paper's
structure, 4, 6), ``omega_o``, ``omega_c`` (and for order 4/6 the flexible-mode dampings of the law
and observer) on a grid (or, with :func:`damper_grid`, the mode-2 damper's gain, phase and damping
on top of given gains), for each sample period of ``dts`` (the sample rate's effect), then
Nelder-Mead on the logarithms of the continuous ones at the grid winner's order and period (with
``starts > 1``: from each of the best distinct feasible grid points, in parallel).  PID: ``kp, ki,
kd, tf`` on a grid (``dt`` fixed), then Nelder-Mead on all four.  Grey-box LQG (``lqg``, on the
equivalent model): ``r, q_rate, sigma_w`` on a grid at ``dt, 2 dt``, then Nelder-Mead on them
(``lqi``: the same with integral action on the flat output, ``q_int``); the model-based ADRC
(``adrc`` with ``structure="model"``) the same plus its extended state's intensity ``sigma_d``.
The sensor-aware LQG (``lqr``, on the nominal test arm's model, its observer modelling the arm's
``[sensors]``: run it with ``--sensors dynamic``) ``r, q_rate, sigma_w, sigma_y`` on a grid at ``dt``,
then Nelder-Mead on them.
The objective is :func:`flexarm.tuning.objective.evaluate`'s cost (worst ``settle_1deg_s`` over the
robustness set, infeasible candidates pushed back).  Every process builds its own
:class:`~flexarm.tuning.objective.Context` once (``multiprocessing`` initializer).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from ..arm import ArmSpec
from ..controllers.registry import SEARCHES
from ..controllers.specs import ControllerSpec, FlatADRCSpec, LQGSpec, LQRSpec, ModelADRCSpec, PIDSpec
from ..errors import ConfigError
from .grids import DEFAULT_ADRC_ORDERS, STRUCTURES, GridScales, default_grid, in_command_units
from .objective import Evaluation, ObjectiveOptions, build_context, evaluate

__all__ = ["SearchOptions", "SearchResult", "tune", "refined_keys"]

log = logging.getLogger(__name__)

#: This process's context, set by :func:`_init` (the pool's initializer: a worker process keeps state only in
#: its modules), built once per process from one checked :class:`_Job`.
_CTX = None



@dataclass(frozen=True, eq=False)
class _Job:
    """What every process of one search builds its context from (checked options, no tuple)."""

    arm: ArmSpec
    points: tuple | None
    objective: ObjectiveOptions


def _job_context(job: _Job):
    """The search's context for ``job``: a pool process's (:func:`_init`) or a Dask worker's (built once
    per worker through :class:`flexarm.sweep.WorkerSetup`)."""
    return build_context(job.arm, job.points, job.objective)


def _init(job: _Job):
    """The process's context (the pool's initializer): one per process, built once from ``job``."""
    global _CTX
    _CTX = _job_context(job)


def _eval(spec: ControllerSpec) -> Evaluation:
    return evaluate(_CTX, spec)


def _evaluate_on(ctx, spec: ControllerSpec) -> Evaluation:
    return evaluate(ctx, spec)


def _grid_on_dask(job: _Job, grid: list, search: "SearchOptions", progress) -> list:
    """The grid's evaluations on the sweep's executor (a local Dask cluster or a scheduler's address),
    in the grid's order."""
    from ..sweep.executor import Executor, WorkerSetup

    out: list = [None] * len(grid)
    done, best = 0, math.inf
    local = search.scheduler == "local"
    with Executor(search.scheduler, search.workers if local else None) as ex:
        for positions, evaluations in ex.map_batched(WorkerSetup.of(_job_context, job), _evaluate_on, grid):
            for position, ev in zip(positions, evaluations):
                out[position] = ev
                best = min(best, ev.cost)
            done += len(positions)
            if progress is not None:
                progress("grid", done, len(grid), best)
    return out


@dataclass(frozen=True)
class SearchOptions:
    """How the search runs (checked once).

    Attributes
    ----------
    workers : int
        Processes for the grid (1: in this process).
    maxiter : int
        Nelder-Mead iterations of the refinement (0: none).
    starts : int
        Multi-start refinement: Nelder-Mead (``maxiter`` each) from each of the ``starts`` best
        distinct feasible grid points, in parallel over ``workers``; the winner is the best of all
        (never worse than the best start).  1: one refinement from the grid winner.
    orders : tuple of int
        ADRC chain orders of the default grid (the refinement stays at the grid winner's order).
    structure : str
        ``adrc``: ``"flat"`` (the flat-output ADRC) or ``"model"`` (the model-based ADRC); the default grid only.
    design_tip_mass : float, optional
        Design every candidate on the nominal arm with this tip mass [kg] (one controller for
        every point all the same; a design model inside the set); written as ``design_tip_mass``.
    load_estimate : str, optional
        ``"holding"`` or ``"sag"``: the ``lqr`` search's candidates are scheduled on the load
        (:class:`~flexarm.controllers.specs.LQRSpec`'s ``load_estimate``: designed at each point on
        the nominal arm carrying the tip mass the point's arm shows at rest); not with ``design_tip_mass``.
    scheduler : str, optional
        Evaluate the grid on the sweeps' executor (:class:`flexarm.sweep.Executor`): ``"local"`` (a
        local Dask cluster of ``workers`` processes) or a running scheduler's address (its workers);
        None: a local process pool of ``workers``.  The refinement runs here either way.
    """

    workers: int = 2
    maxiter: int = 60
    starts: int = 1
    orders: tuple = DEFAULT_ADRC_ORDERS
    structure: str = "flat"
    design_tip_mass: float | None = None
    scheduler: str | None = None
    load_estimate: str | None = None

    def __post_init__(self):
        if self.scheduler is not None and not (isinstance(self.scheduler, str) and self.scheduler):
            raise ConfigError("scheduler", self.scheduler, '"local" or a scheduler address (tcp://host:port)')
        for name, low in (("workers", 1), ("maxiter", 0), ("starts", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ConfigError(name, v, f"a whole number >= {low}")
        if self.structure not in STRUCTURES:
            raise ConfigError("structure", self.structure, 'one of "flat", "model"')
        bad = [o for o in self.orders if o not in (2, 4, 6)]
        if bad or not self.orders:
            raise ConfigError("orders", self.orders, "one or more of 2, 4, 6")
        m = self.design_tip_mass
        if m is not None and not (isinstance(m, (int, float)) and math.isfinite(m) and m >= 0):
            raise ConfigError("design_tip_mass", m, "a tip mass >= 0 kg")
        if self.load_estimate not in (None, "holding", "sag"):
            raise ConfigError("load_estimate", self.load_estimate, 'one of "holding", "sag" (or None)')
        if self.load_estimate is not None and m is not None:
            raise ConfigError("load_estimate", self.load_estimate, "no value with design_tip_mass")
        object.__setattr__(self, "orders", tuple(self.orders))


@dataclass(frozen=True)
class SearchResult:
    """The winner and the search's record.

    Attributes
    ----------
    best : Evaluation
        The winner, re-evaluated at every point (no early stop).
    grid_best : Evaluation
        The best grid point (before the local refinement).
    evaluations : int
        Candidates evaluated.
    wall_time_s : float
    """

    best: Evaluation
    grid_best: Evaluation
    evaluations: int
    wall_time_s: float


#: Parameters refined on a linear (not logarithmic) scale.
_LINEAR_KEYS = ("damper_phase",)


def refined_keys(spec: ControllerSpec) -> tuple[str, ...]:
    """The continuous parameters Nelder-Mead refines (the ADRC's flexible-mode dampings and the
    mode-2 damper's gain, phase and damping when set; an LQG's extended state and integral weight
    when set)."""
    if isinstance(spec, LQRSpec):  # the sensor-aware LQG: the measurement noise sets its observer too
        return ("r", "q_rate", "sigma_w", "sigma_y") + tuple(k for k in ("sigma_d", "q_root") if getattr(spec, k))
    if isinstance(spec, (LQGSpec, ModelADRCSpec)):
        return ("r", "q_rate", "sigma_w") + tuple(k for k in ("sigma_d", "q_int") if getattr(spec, k, None))
    if isinstance(spec, PIDSpec):
        return ("kp", "ki", "kd", "tf")
    if isinstance(spec, FlatADRCSpec):
        extra = tuple(k for k in ("flex_zeta", "observer_flex_zeta", "damper_gain", "damper_phase", "damper_zeta")
                      if getattr(spec, k) is not None)
        return ("omega_o", "omega_c") + extra
    raise ConfigError("spec", type(spec).__name__, "a spec the search refines (ADRC, PID, LQG)")


def _starts(results, n):
    """The ``n`` best feasible grid results (cost < 1e3), distinct in their parameters, best first."""
    out, seen = [], set()
    for ev in sorted(results, key=lambda e: e.cost):
        if ev.cost >= 1e3 or len(out) >= n:
            break
        key = (type(ev.spec).__name__,) + tuple(round(v, 9) if isinstance(v, float) else v
                                                for v in dataclasses.astuple(ev.spec))
        if key not in seen:
            seen.add(key)
            out.append(ev)
    return out


def _refine(start: Evaluation, maxiter: int, progress=None):
    """Nelder-Mead on the logarithms (``_LINEAR_KEYS``: linear) of ``start``'s continuous parameters in
    this process's context; returns the best :class:`Evaluation` seen (never worse than ``start``) and
    the number of candidates evaluated."""
    base = start.spec
    keys = refined_keys(base)
    count = [0]
    best_ev = [start]

    def cost(x):
        changes = {k: float(v if k in _LINEAR_KEYS else np.exp(v)) for k, v in zip(keys, x)}
        if isinstance(base, PIDSpec) and changes["tf"] < 2 * base.sample_period(_CTX):
            return 2e3
        try:
            spec = base.replace(**changes)
        except ConfigError:  # outside the spec's ranges (a damping ratio > 1)
            return 2e3
        ev = _eval(spec)
        count[0] += 1
        if ev.cost < best_ev[0].cost:
            best_ev[0] = ev
        if progress is not None:
            progress(count[0], best_ev[0].cost)
        return ev.cost

    x0 = np.array([getattr(base, k) if k in _LINEAR_KEYS else math.log(max(getattr(base, k), 1e-6)) for k in keys])
    simplex = [x0] + [x0 + (0.5 if k in _LINEAR_KEYS else 0.15) * e for k, e in zip(keys, np.eye(len(keys)))]
    minimize(cost, x0, method="Nelder-Mead",
             options={"maxiter": maxiter, "maxfev": maxiter * 2, "initial_simplex": np.array(simplex),
                      "xatol": 1e-3, "fatol": 1e-3})
    return best_ev[0], count[0]


def tune(arm: ArmSpec, kind: str, points=None, grid=None, progress=None, objective: ObjectiveOptions | None = None,
         search: SearchOptions | None = None) -> SearchResult:
    """Search ``kind``'s parameters for the shortest worst-case time below 1 deg.

    Parameters
    ----------
    arm : ArmSpec
        The nominal arm (design point).
    kind : str
        A search of :data:`flexarm.controllers.registry.SEARCHES` (``"adrc"``, ``"pid"``, ``"lqg"``, ``"lqi"``).
    points : sequence of OperatingPoint, optional
        Robustness set (default :func:`~flexarm.tuning.points.default_set`, around the arm's own).
    grid : list of ControllerSpec, optional
        Default :func:`default_grid` on the scales of the nominal arm's design model
        (:class:`GridScales`: its gravity term, flat-output inertia and first flexible mode).
    progress : callable, optional
        ``progress(stage, done, total, best_cost)``.
    objective : ObjectiveOptions, optional
        How a candidate is judged (:mod:`flexarm.tuning.objective`).
    search : SearchOptions, optional
        How the search runs.
    """
    if kind not in SEARCHES:
        raise ConfigError("controller", kind, f"one of {', '.join(SEARCHES)}")
    objective = ObjectiveOptions() if objective is None else objective
    search = SearchOptions() if search is None else search
    started = time.perf_counter()
    if grid is None:
        from ..experiments import Workspace

        dm = Workspace(arm).design_model(objective.design_fit, search.design_tip_mass)
        grid = in_command_units(default_grid(kind, arm.sensors.dt, search.orders, search.structure,
                                              scales=GridScales.from_design(dm)), arm)
    else:
        grid = list(grid)
    if search.design_tip_mass is not None:
        grid = [c.replace(design_tip_mass=float(search.design_tip_mass)) for c in grid]
    if search.load_estimate is not None:
        if not all(isinstance(c, LQRSpec) for c in grid):
            raise ConfigError("load_estimate", search.load_estimate, "the lqr search (a design scheduled on the load)")
        grid = [c.replace(load_estimate=search.load_estimate) for c in grid]
    if not grid:
        raise ConfigError("grid", grid, "at least one candidate")
    results: list[Evaluation] = []
    best = math.inf
    init_args = (_Job(arm, None if points is None else tuple(points), objective),)
    workers = search.workers
    if search.scheduler is not None:
        it = iter(_grid_on_dask(init_args[0], grid, search, progress))  # it reports the progress
        pool = None
    elif workers == 1:
        _init(*init_args)
        it = map(_eval, grid)
        pool = None
    else:
        pool = ProcessPoolExecutor(workers, initializer=_init, initargs=init_args)
        it = pool.map(_eval, grid, chunksize=max(1, len(grid) // (8 * workers)))
    try:
        for i, ev in enumerate(it):
            results.append(ev)
            best = min(best, ev.cost)
            if progress is not None and search.scheduler is None:
                progress("grid", i + 1, len(grid), best)
    finally:
        if pool is not None:
            pool.shutdown()
    grid_best = min(results, key=lambda e: e.cost)
    log.info("grid: best cost %.4g s at %s", grid_best.cost, grid_best.spec)
    maxiter = search.maxiter
    picks = _starts(results, search.starts) if maxiter > 0 else []
    parallel = workers > 1 and len(picks) > 1
    if not parallel and (workers > 1 or search.scheduler is not None):  # the grid ran in other processes
        _init(*init_args)
    count = len(results)
    best_ev = grid_best
    if len(picks) == 1:
        ev, n = _refine(picks[0], maxiter, lambda done, b: progress and progress("refine", done, maxiter, b))
        count += n
        best_ev = min(best_ev, ev, key=lambda e: e.cost)
    elif not parallel:
        for i, start in enumerate(picks):
            ev, n = _refine(start, maxiter)
            count += n
            best_ev = min(best_ev, ev, key=lambda e: e.cost)
            if progress is not None:
                progress("starts", i + 1, len(picks), best_ev.cost)
    else:
        with ProcessPoolExecutor(workers, initializer=_init, initargs=init_args) as pool:
            futs = [pool.submit(_refine, start, maxiter) for start in picks]
            for i, fut in enumerate(futs):
                ev, n = fut.result()
                count += n
                best_ev = min(best_ev, ev, key=lambda e: e.cost)
                if progress is not None:
                    progress("starts", i + 1, len(picks), best_ev.cost)
        _init(*init_args)
        log.info("multi-start: %d starts, best cost %.4g s", len(picks), best_ev.cost)
    winner = evaluate(_CTX, best_ev.spec, stop_early=False)
    return SearchResult(winner, grid_best, count, time.perf_counter() - started)
