"""The search: a coarse grid on both cores, then Nelder-Mead on the worst case.

Parameters are searched in logarithms.  ADRC: the chain order (2 = the paper's structure, 4, 6),
``omega_o``, ``omega_c`` (and for order 4/6 the flexible-mode dampings of the law and observer) on a
grid (or, with :func:`damper_grid`, the mode-2 damper's gain, phase and damping on top of given gains), for each sample period of ``dts`` (the sample rate's effect), then Nelder-Mead on the logarithms
of the continuous ones at the grid winner's order and period (with ``starts > 1``: from each of the best distinct feasible grid
points, in parallel).  PID: ``kp, ki, kd, tf`` on a grid (``dt`` fixed), then Nelder-Mead on all four.
Grey-box LQG (``lqg``, on the equivalent model): ``r, q_rate, sigma_w`` on a grid at ``dt, 2 dt``,
then Nelder-Mead on them (``lqi``: the same with integral action on the flat output, ``q_int``); the model-based ADRC (``adrc`` with ``structure="model"``) the same plus
its extended state's intensity ``sigma_d``.
The objective is :func:`flexarm.tuning.objective.evaluate`'s cost (worst ``settle_1deg_s`` over the
robustness set, infeasible candidates pushed back).  Every process builds its own
:class:`~flexarm.tuning.objective.Context` once (``multiprocessing`` initializer).
"""

from __future__ import annotations

import itertools
import logging
import math
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from ..arm import ArmSpec
from ..errors import ConfigError
from .objective import DEFAULT_DELAY_MARGIN, Candidate, Evaluation, build_context, evaluate

__all__ = ["SearchResult", "default_grid", "damper_grid", "tune", "DEFAULT_ADRC_ORDERS"]

log = logging.getLogger(__name__)

_CTX = None


def _init(arm, points, duration, gain_window_at, design_fit=None, delay_margin=DEFAULT_DELAY_MARGIN,
          delay_margin_at="nominal", nominal_weight=1.0, delay_max_settle=None):
    global _CTX
    _CTX = build_context(arm, points, duration, gain_window_at, design_fit, delay_margin, delay_margin_at,
                         nominal_weight, delay_max_settle)


def _eval(cand: Candidate) -> Evaluation:
    return evaluate(_CTX, cand)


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


#: Chain orders of the ADRC the default search covers (2 = the paper's structure).
DEFAULT_ADRC_ORDERS = (2, 4)


#: The command weights ``r`` [1/(N m)^2] of the lqg and model-based ADRC grids.
_LQG_RS = (1e-5, 3e-5, 1e-4, 3e-4)


def _weights_grid(kind: str, dt: float, rs, extra_key=None, extra_values=(None,), fixed=None,
                  q_rates=(1e-5, 1e-3), sigma_ws=(0.3, 1.0, 3.0, 10.0, 30.0)) -> list[Candidate]:
    """LQR/Kalman weights ``r`` (``rs``) x ``q_rate`` x ``sigma_w`` (x ``extra_key`` over ``extra_values``)
    at ``dt, 2 dt``, plus the ``fixed`` parameters: the grids of ``lqg``, ``lqi`` (``q_int``) and the
    model-based ADRC (``sigma_d``).  The Kalman gain depends on ``sigma_w / sigma_y`` only, so
    ``sigma_y`` stays at its default."""
    out = []
    for d, r, qv, sw, x in itertools.product(sorted({dt, 2 * dt}), rs, q_rates, sigma_ws, extra_values):
        params = {**(fixed or {}), "r": float(r), "q_rate": float(qv), "sigma_w": float(sw), "dt": float(d)}
        if x is not None:
            params[extra_key] = float(x)
        out.append(Candidate(kind, params))
    return out


def default_grid(kind: str, dt: float, orders=DEFAULT_ADRC_ORDERS, structure: str = "flat") -> list[Candidate]:
    """The coarse grid of ``kind`` (``"adrc"``, ``"pid"`` or ``"lqg"``).

    ADRC order 2 (the paper's structure): ``omega_o`` x ``omega_c`` (8 x 7) at ``dt, 2 dt, 5 dt``.
    Order 4 (the first flexible mode in the model): ``omega_o`` x ``omega_c`` x the law's and the
    observer's flexible-mode damping ``flex_zeta`` x ``observer_flex_zeta`` (None = every observer
    pole at ``-omega_o``) at the same periods.  Order 6: a small slice at ``dt``.
    """
    if kind == "adrc" and structure == "model":
        return _weights_grid("adrc", dt, _LQG_RS, "sigma_d", (0.003, 0.01, 0.03), {"structure": "model"})
    if kind == "adrc":
        if structure != "flat":
            raise ConfigError("structure", structure, 'one of "flat", "model"')
        dts = sorted({dt, 2 * dt, 5 * dt})
        bad = [o for o in orders if o not in (2, 4, 6)]
        if bad or not orders:
            raise ConfigError("orders", orders, "one or more of 2, 4, 6")
        out = []
        if 2 in orders:
            wos = np.geomspace(1.0, 20.0, 8)
            wcs = np.geomspace(0.5, 8.0, 7)
            out += [Candidate("adrc", {"omega_o": float(a), "omega_c": float(b), "dt": float(d), "order": 2})
                    for d, a, b in itertools.product(dts, wos, wcs)]
        if 4 in orders:
            out += [Candidate("adrc", {"omega_o": float(a), "omega_c": float(b), "dt": float(d), "order": 4,
                                       "flex_zeta": zc, "observer_flex_zeta": zo})
                    for d, a, b, zc, zo in itertools.product(dts, (2.0, 4.0, 8.0, 12.0, 16.0), (1.0, 1.5, 2.0, 3.0),
                                                             (0.1, 0.2, 0.4, 0.7), (None, 0.2, 0.5))]
        if 6 in orders:
            out += [Candidate("adrc", {"omega_o": float(a), "omega_c": float(b), "dt": float(dt), "order": 6,
                                       "flex_zeta": zc, "observer_flex_zeta": zo})
                    for a, b, zc, zo in itertools.product((4.0, 12.0, 25.0), (1.0, 2.0), (0.1, 0.3), (None, 0.2))]
        return out
    if kind == "lqg":
        return _weights_grid("lqg", dt, _LQG_RS)
    if kind == "lqi":  # the grey-box LQG with integral action on the flat output (weight q_int)
        return _weights_grid("lqi", dt, (1e-6, 3e-6, 1e-5), "q_int", (1.0, 5.0, 20.0), q_rates=(1e-5, 1e-4),
                             sigma_ws=(0.3, 1.0))
    if kind == "pid":
        kps = np.geomspace(2.0, 60.0, 5)
        kds = np.geomspace(0.5, 20.0, 5)
        kis = (0.0, 0.5, 3.0)
        tfs = (0.01, 0.05, 0.2)
        return [Candidate("pid", {"kp": float(a), "ki": float(c), "kd": float(b), "tf": float(f), "dt": float(dt)})
                for a, b, c, f in itertools.product(kps, kds, kis, tfs)]
    raise ConfigError("controller", kind, 'one of "adrc", "pid", "lqg", "lqi"')


def damper_grid(base: dict, gains=(10.0, 30.0, 100.0, 300.0), phases_deg=(-150, -90, -30, 30, 90, 180),
                zetas=(0.15, 0.4)) -> list[Candidate]:
    """The mode-2 damper (:mod:`flexarm.controllers.damper`) on top of the ADRC ``base`` parameters:
    ``damper_gain`` [N m/rad] x ``damper_phase`` [rad] x ``damper_zeta`` [-], plus ``base`` itself."""
    if base.get("order") not in (4, 6):
        raise ConfigError("order", base.get("order"), "4 or 6 for the mode-2 damper's base ADRC")
    core = {k: v for k, v in base.items() if k not in ("damper_gain", "damper_phase", "damper_zeta", "result",
                                                        "design_fit")}
    out = [Candidate("adrc", dict(core))]
    out += [Candidate("adrc", {**core, "damper_gain": float(g), "damper_phase": math.radians(ph),
                               "damper_zeta": float(z)})
            for g, ph, z in itertools.product(gains, phases_deg, zetas)]
    return out


#: Parameters refined on a linear (not logarithmic) scale.
_LINEAR_KEYS = ("damper_phase",)


def _keys(kind, params=None):
    """The continuous parameters Nelder-Mead refines (the ADRC's flexible-mode dampings and the
    mode-2 damper's gain, phase and damping when set)."""
    if kind in ("lqg", "lqi") or (params or {}).get("structure") == "model":
        return ("r", "q_rate", "sigma_w") + tuple(k for k in ("sigma_d", "q_int") if (params or {}).get(k))
    if kind != "adrc":
        return ("kp", "ki", "kd", "tf")
    extra = tuple(k for k in ("flex_zeta", "observer_flex_zeta", "damper_gain", "damper_phase", "damper_zeta")
                  if (params or {}).get(k) is not None)
    return ("omega_o", "omega_c") + extra


def _starts(results, n):
    """The ``n`` best feasible grid results (cost < 1e3), distinct in their parameters, best first."""
    out, seen = [], set()
    for ev in sorted(results, key=lambda e: e.cost):
        if ev.cost >= 1e3 or len(out) >= n:
            break
        key = tuple(sorted((k, round(v, 9) if isinstance(v, float) else v)
                           for k, v in ev.candidate.params.items()))
        if key not in seen:
            seen.add(key)
            out.append(ev)
    return out


def _refine(kind, start: Evaluation, maxiter: int, progress=None):
    """Nelder-Mead on the logarithms (``_LINEAR_KEYS``: linear) of ``start``'s continuous parameters in
    this process's context; returns the best :class:`Evaluation` seen (never worse than ``start``) and
    the number of candidates evaluated."""
    keys = _keys(kind, start.candidate.params)
    fixed = {k: v for k, v in start.candidate.params.items() if k not in keys}
    count = [0]
    best_ev = [start]

    def cost(x):
        params = dict(fixed)
        params.update({k: float(v if k in _LINEAR_KEYS else np.exp(v)) for k, v in zip(keys, x)})
        if kind == "pid" and params["tf"] < 2 * params["dt"]:
            return 2e3
        if any(params.get(k) is not None and params[k] > 1.0
               for k in ("flex_zeta", "observer_flex_zeta", "damper_zeta")):
            return 2e3
        ev = _eval(Candidate(kind, params))
        count[0] += 1
        if ev.cost < best_ev[0].cost:
            best_ev[0] = ev
        if progress is not None:
            progress(count[0], best_ev[0].cost)
        return ev.cost

    p = start.candidate.params
    x0 = np.array([p[k] if k in _LINEAR_KEYS else math.log(max(p[k], 1e-6)) for k in keys])
    simplex = [x0] + [x0 + (0.5 if k in _LINEAR_KEYS else 0.15) * e for k, e in zip(keys, np.eye(len(keys)))]
    minimize(cost, x0, method="Nelder-Mead",
             options={"maxiter": maxiter, "maxfev": maxiter * 2, "initial_simplex": np.array(simplex),
                      "xatol": 1e-3, "fatol": 1e-3})
    return best_ev[0], count[0]


def tune(arm: ArmSpec, kind: str, points=None, duration: float = 15.0, workers: int = 2, grid=None,
         maxiter: int = 60, gain_window_at: str = "nominal", progress=None,
         orders=DEFAULT_ADRC_ORDERS, design_fit: str | None = None,
         delay_margin: float = DEFAULT_DELAY_MARGIN, delay_margin_at: str = "nominal",
         starts: int = 1, structure: str = "flat", design_tip_mass: float | None = None,
         nominal_weight: float = 1.0, delay_max_settle: float | None = None) -> SearchResult:
    """Search ``kind``'s parameters for the shortest worst-case time below 1 deg.

    Parameters
    ----------
    arm : ArmSpec
        The nominal arm (design point).
    kind : {"adrc", "pid", "lqg", "lqi"}
    points : sequence of OperatingPoint, optional
        Robustness set (default :func:`~flexarm.tuning.points.robustness_set`).
    duration : float
        Simulated time per run [s].
    workers : int
        Processes for the grid (1: in this process).
    grid : list of Candidate, optional
        Default :func:`default_grid`.
    maxiter : int
        Nelder-Mead iterations of the refinement (0: none).
    gain_window_at : str
        See :func:`~flexarm.tuning.objective.build_context`.
    progress : callable, optional
        ``progress(stage, done, total, best_cost)``.
    orders : sequence of int
        ADRC chain orders of the default grid (the order is searched over the grid; the refinement
        stays at the grid winner's order and period).
    design_fit : str, optional
        Equivalent fit of the design model (see :func:`~flexarm.tuning.objective.build_context`).
    delay_margin : float
        Tilt-sensor delay [s] a feasible candidate must survive (0 disables); see
        :func:`~flexarm.tuning.objective.build_context`.
    delay_margin_at : str
        ``"nominal"`` (default) or ``"all"``.
    starts : int
        Multi-start refinement: Nelder-Mead (``maxiter`` each) from each of the ``starts`` best
        distinct feasible grid points, in parallel over ``workers``; the winner is the best of all
        (never worse than the best start).  1 (default): one refinement from the grid winner.
    structure : {"flat", "model"}
        ``adrc``: the flat-output ADRC (default) or the model-based ADRC
        (:mod:`flexarm.controllers.model_adrc`: ``r, q_rate, sigma_w`` and the extended state's
        ``sigma_d``); the default grid only.
    design_tip_mass : float, optional
        Design every candidate on the nominal arm with this tip mass [kg] (one controller for
        every point all the same; a design model inside the set); written as ``design_tip_mass``.
    nominal_weight, delay_max_settle : optional
        See :func:`~flexarm.tuning.objective.build_context`.
    """
    if kind not in ("adrc", "pid", "lqg", "lqi"):
        raise ConfigError("controller", kind, 'one of "adrc", "pid", "lqg", "lqi"')
    if workers < 1:
        raise ConfigError("workers", workers, "at least 1 process")
    if starts < 1:
        raise ConfigError("starts", starts, "at least 1 start")
    started = time.perf_counter()
    grid = default_grid(kind, arm.sensors.dt, orders, structure) if grid is None else list(grid)
    if design_tip_mass is not None:
        if not (math.isfinite(design_tip_mass) and design_tip_mass >= 0):
            raise ConfigError("design_tip_mass", design_tip_mass, "a tip mass >= 0 kg")
        grid = [Candidate(c.kind, {**c.params, "design_tip_mass": float(design_tip_mass)}) for c in grid]
    if not grid:
        raise ConfigError("grid", grid, "at least one candidate")
    results: list[Evaluation] = []
    best = math.inf
    init_args = (arm, points, duration, gain_window_at, design_fit, delay_margin, delay_margin_at, nominal_weight,
                 delay_max_settle)
    if workers == 1:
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
            if progress is not None:
                progress("grid", i + 1, len(grid), best)
    finally:
        if pool is not None:
            pool.shutdown()
    grid_best = min(results, key=lambda e: e.cost)
    log.info("grid: best cost %.4g s at %s", grid_best.cost, grid_best.candidate.params)
    picks = _starts(results, starts) if maxiter > 0 else []
    parallel = workers > 1 and len(picks) > 1
    if not parallel and workers > 1:  # the grid ran in other processes; with 1 worker _init ran above
        _init(*init_args)
    count = [len(results)]
    best_ev = [grid_best]
    if len(picks) == 1:
        ev, n = _refine(kind, picks[0], maxiter, lambda done, b: progress and progress("refine", done, maxiter, b))
        count[0] += n
        best_ev[0] = min(best_ev[0], ev, key=lambda e: e.cost)
    elif not parallel:
        for i, start in enumerate(picks):
            ev, n = _refine(kind, start, maxiter)
            count[0] += n
            best_ev[0] = min(best_ev[0], ev, key=lambda e: e.cost)
            if progress is not None:
                progress("starts", i + 1, len(picks), best_ev[0].cost)
    else:
        with ProcessPoolExecutor(workers, initializer=_init, initargs=init_args) as pool:
            futs = [pool.submit(_refine, kind, start, maxiter) for start in picks]
            for i, fut in enumerate(futs):
                ev, n = fut.result()
                count[0] += n
                best_ev[0] = min(best_ev[0], ev, key=lambda e: e.cost)
                if progress is not None:
                    progress("starts", i + 1, len(picks), best_ev[0].cost)
        _init(*init_args)
        log.info("multi-start: %d starts, best cost %.4g s", len(picks), best_ev[0].cost)
    winner = evaluate(_CTX, best_ev[0].candidate, stop_early=False)
    return SearchResult(winner, grid_best, count[0], time.perf_counter() - started)
