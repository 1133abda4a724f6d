"""The lower bound that the actuator limit puts on the settling time.

Question: on the linear torque-driven test arm, hit by the known impact at ``t = 0``, how soon can
*any* command sequence ``|u_j| <= u_limit`` (causal or not: it may know the impact in advance)
make the tip-angle deviation stay below ``bound`` (1 deg)?  No controller can beat that time.

Set-up (all relaxations point the right way, so the answer is a true lower bound):

- the plant is the test arm's :class:`~flexarm.linear.LinearModel` with its impact force vector,
  discretised exactly (ZOH) at the *input* period ``input_dt`` (default: the arm's controller
  period, 1 ms): the same held-command family as the sampled loop, no modal truncation;
- the tip deviation is affine in the inputs, ``tip_i = free_i + sum_j H_ij u_j`` (``free`` the
  impact response with ``u = 0``, ``H`` the Toeplitz impulse response), checked only on a coarse
  grid ``t_i = i check_dt`` (default 20 ms) and only up to a horizon ``horizon`` (default 4 s):
  checking fewer instants relaxes the problem;
- for a candidate ``N``, feasibility of ``|tip_i| <= bound`` for every check ``i >= N`` with
  ``|u_j| <= u_limit`` is a linear program (:func:`scipy.optimize.linprog`, HiGHS); feasibility is
  monotone in ``N``, so bisection finds the smallest feasible ``N_min``.

Each feasibility problem is decided exactly, but on a much smaller LP: the inputs held constant over
blocks (first: one block per check period), ``min t`` subject to ``|tip_i| <= bound + t``.  If its
``t <= 0`` the held input is feasible for the full problem too (a held input is an input).  If not,
its duals ``y`` (``y >= 0``, ``sum y = 1``) give the full problem's dual bound
``t_full >= -c^T y - u_limit sum_j |H_j^T w|`` (``w = y+ - y-``, every sample's column): when that
is above the LP's feasibility tolerance, the full problem is infeasible (a Farkas certificate).
Otherwise the blocks are split where the switching function ``H_j^T w`` changes sign (the full
problem's optimal input is ``-u_limit sign(H_j^T w)`` there) and the small LP is solved again; if
that cannot decide, the full LP does.  On the built-in arm every question is decided by one small
LP of 200 blocks instead of an LP of 4000 inputs (the same answers; ``benchmarks/bench_bound.py``
times both).

Every controller's settling time ``t_s`` satisfies ``t_s > (N_min - 1) check_dt``: a controller
settled at ``t_s`` makes the LP feasible at ``N = ceil(t_s / check_dt)``.  That is the bound
reported.  Assumptions: the linear model (no large-angle effects), the actuator limit only
(no rate limit or lag), perfect knowledge of the impact and of the state; so it is optimistic,
and real controllers sit above it.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from ..errors import ConfigError
from ..linear import zoh
from ..signals import settling_time

__all__ = ["BoundOptions", "SettlingBound", "settling_lower_bound"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SettlingBound:
    """Result of :func:`settling_lower_bound`.

    Attributes
    ----------
    lower_bound_s : float
        ``(N_min - 1) check_dt``: every controller settles later than this [s]; ``inf`` when no
        input settles within the horizon.
    feasible_from_s : float
        ``N_min check_dt``: the earliest check instant after which an admissible input keeps the
        tip inside the bound [s].
    bound_deg : float
        The settling band [deg].
    u_limit : float
        Command limit [N m].
    input_dt, check_dt, horizon : float
        Input period, check period and horizon [s].
    free_settle_s : float
        The same measure with ``u = 0`` (torque-driven arm, unstable: usually ``inf``) [s].
    u : numpy.ndarray
        A feasible input sequence at ``N_min`` [N m] (empty when none).
    lp_solves : int
        Feasibility problems decided (one per candidate ``N``).
    reduced_lp_solves : int
        Block-input LPs solved to decide them.
    full_lp_solves : int
        Full LPs solved where the block-input LP could not decide.
    """

    lower_bound_s: float
    feasible_from_s: float
    bound_deg: float
    u_limit: float
    input_dt: float
    check_dt: float
    horizon: float
    free_settle_s: float
    u: np.ndarray
    lp_solves: int
    reduced_lp_solves: int = 0
    full_lp_solves: int = 0

    def summary(self) -> dict:
        return {"lower_bound_s": self.lower_bound_s, "feasible_from_s": self.feasible_from_s,
                "bound_deg": self.bound_deg, "u_limit": self.u_limit, "input_dt": self.input_dt,
                "check_dt": self.check_dt, "horizon": self.horizon, "lp_solves": self.lp_solves,
                "reduced_lp_solves": self.reduced_lp_solves, "full_lp_solves": self.full_lp_solves,
                "peak_u": float(np.max(np.abs(self.u))) if self.u.size else math.nan}


def _responses(test_arm, impact, input_dt: float, n_in: int, output_row: int):
    """``(free, h)``: tip response to the impact with ``u = 0`` and to a unit held input, per input sample."""
    A, B, C = test_arm.state_space()
    nx = A.shape[0]
    Phi, G = zoh(A, B, input_dt)
    gu, gf = G[:, 0], G[:, 1]
    c = C[output_row]
    f = impact.sample_means(input_dt, n_in)
    free = np.empty(n_in + 1)
    h = np.empty(n_in + 1)   # h[m] = tip at sample m after a unit input held over sample 0
    x = np.zeros(nx)
    xu = gu.copy()
    free[0], h[0] = c @ x, 0.0
    for k in range(n_in):
        x = Phi @ x + gf * f[k]
        free[k + 1] = c @ x
        h[k + 1] = c @ xu
        xu = Phi @ xu
    return free, h


#: HiGHS's primal feasibility tolerance: a dual bound must exceed it to certify infeasibility [rad].
_LP_TOL = 1e-7


def _full_lp(H, F, bound: float, u_limit: float):
    """The full feasibility LP (zero cost): a feasible input, or None."""
    n_in = H.shape[1]
    res = linprog(np.zeros(n_in), A_ub=np.vstack([H, -H]), b_ub=np.concatenate([bound - F, bound + F]),
                  bounds=[(-u_limit, u_limit)] * n_in, method="highs")
    return res.x if res.status == 0 else None


def _block_lp(H, F, edges, bound: float, u_limit: float):
    """``min t`` over inputs held on ``[edges[k], edges[k+1])``: ``(t, u, y)`` or None on failure."""
    m = H.shape[0]
    cums = np.hstack([np.zeros((m, 1)), np.cumsum(H, axis=1)])
    Hb = cums[:, edges[1:]] - cums[:, edges[:-1]]
    ones = np.ones((m, 1))
    nb = Hb.shape[1]
    cost = np.zeros(nb + 1)
    cost[-1] = 1.0
    res = linprog(cost, A_ub=np.vstack([np.hstack([Hb, -ones]), np.hstack([-Hb, -ones])]),
                  b_ub=np.concatenate([bound - F, bound + F]), bounds=[(-u_limit, u_limit)] * nb + [(None, None)],
                  method="highs")
    if res.status != 0:
        return None
    return float(res.x[-1]), np.repeat(res.x[:-1], np.diff(edges)), -np.asarray(res.ineqlin.marginals)


def _decide(H, F, step: int, bound: float, u_limit: float, counts: dict, max_rounds: int = 20):
    """A feasible input of ``|F + H u| <= bound``, ``|u| <= u_limit``, or None (module text)."""
    n_in = H.shape[1]
    c = np.concatenate([bound - F, bound + F])
    edges = np.unique(np.append(np.arange(0, n_in, step), n_in))
    for _ in range(max_rounds):
        counts["reduced"] += 1
        out = _block_lp(H, F, edges, bound, u_limit)
        if out is None:
            break
        t, u, y = out
        if t <= 0.0:
            return u
        y = np.clip(y, 0.0, None)
        if not y.sum() > 0.0:
            break
        y = y / y.sum()
        switching = H.T @ (y[:len(F)] - y[len(F):])
        if -(c @ y) - u_limit * np.sum(np.abs(switching)) > _LP_TOL:
            return None  # the dual bound certifies: no input settles from this check on
        scale = np.max(np.abs(switching))
        sign = np.sign(np.where(np.abs(switching) > 1e-12 * scale, switching, 0.0))
        refined = np.union1d(edges, np.nonzero(sign[1:] != sign[:-1])[0] + 1)
        if len(refined) == len(edges):
            break
        edges = refined
    counts["full"] += 1
    return _full_lp(H, F, bound, u_limit)


#: The LPs :func:`settling_lower_bound` decides its questions on.
LPS = ("blocks", "full")


@dataclass(frozen=True)
class BoundOptions:
    """How :func:`settling_lower_bound` poses its question (checked once, here).

    Attributes
    ----------
    bound : float
        Settling band [rad] (default 1 deg).
    input_dt : float, optional
        Input (hold) period [s]; default the arm's controller period.
    check_dt : float
        Check period [s], a whole multiple of ``input_dt``.
    horizon : float
        Last check instant [s], at least two check periods.
    output_row : int
        Row of ``C_out`` to bound (2: the tip angle).
    lp : str
        ``"blocks"`` (default): each question decided on the block-input LP and its dual bound
        (module text); ``"full"``: every question by the full LP (the reference, slower).
    """

    bound: float = math.radians(1.0)
    input_dt: float | None = None
    check_dt: float = 0.02
    horizon: float = 4.0
    output_row: int = 2
    lp: str = "blocks"

    def __post_init__(self):
        if self.lp not in LPS:
            raise ConfigError("lp", self.lp, 'one of "blocks", "full"')
        for name in ("bound", "input_dt", "check_dt", "horizon"):
            v = getattr(self, name)
            if v is None and name == "input_dt":
                continue
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ConfigError(name, v, "a finite value > 0")
        if self.horizon < 2 * self.check_dt:
            raise ConfigError("horizon", self.horizon, f"at least two check periods ({2 * self.check_dt:g} s)")
        if isinstance(self.output_row, bool) or not isinstance(self.output_row, int) or self.output_row < 0:
            raise ConfigError("output_row", self.output_row, "a row index >= 0 of the model's C_out")


def settling_lower_bound(test_arm, impact, u_limit: float, options: BoundOptions | None = None) -> SettlingBound:
    """The actuator limit's lower bound on the settling time (see the module text).

    Parameters
    ----------
    test_arm : flexarm.plant.LinearisedArm
        The torque-driven test arm (its ``linear`` model and ``B_force``).
    impact : flexarm.plant.HalfSineImpact
        The known impact (at ``test_arm.force_position``).
    u_limit : float
        Command limit +- [N m].
    options : BoundOptions, optional
        The band, the input and check periods, the horizon, the output and the LP (default: 1 deg,
        the arm's period, 20 ms, 4 s, the tip angle, ``"blocks"``).
    """
    opts = BoundOptions() if options is None else options
    if not isinstance(opts, BoundOptions):
        raise ConfigError("options", type(opts).__name__, "a BoundOptions")
    bound, check_dt, horizon, output_row, lp = opts.bound, opts.check_dt, opts.horizon, opts.output_row, opts.lp
    input_dt = test_arm.arm.sensors.dt if opts.input_dt is None else float(opts.input_dt)
    if not (np.isfinite(u_limit) and u_limit > 0):
        raise ConfigError("u_limit", u_limit, "a finite value > 0")
    ratio = check_dt / input_dt
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ConfigError("check_dt", check_dt, f"a whole multiple of input_dt = {input_dt:g} s")
    step = int(round(ratio))
    n_chk = int(math.floor(horizon / check_dt + 1e-9))
    n_in = n_chk * step
    free, h = _responses(test_arm, impact, input_dt, n_in, output_row)
    # check i (time i check_dt, sample m = i step) depends on u_0..u_{m-1}: tip_m = free_m + sum_j h[m-j] u_j
    idx = np.arange(n_chk + 1) * step
    j = np.arange(n_in)
    lag = idx[:, None] - j[None, :]
    H = np.where(lag >= 1, h[np.clip(lag, 0, n_in)], 0.0)
    F = free[idx]
    solves = 0
    counts = {"reduced": 0, "full": 0}

    def feasible(N: int):
        nonlocal solves
        solves += 1
        if lp == "full":
            counts["full"] += 1
            u = _full_lp(H[N:], F[N:], bound, u_limit)
        else:
            u = _decide(H[N:], F[N:], step, bound, u_limit, counts)
        log.info("bound: N = %d (%.3f s) %s", N, N * check_dt, "feasible" if u is not None else "infeasible")
        return u

    free_settle = settling_time(np.arange(n_chk + 1) * check_dt, F, bound)
    hi_u = feasible(n_chk)
    if hi_u is None:
        return SettlingBound(math.inf, math.inf, math.degrees(bound), float(u_limit), input_dt, check_dt,
                             horizon, free_settle, np.zeros(0), solves, counts["reduced"], counts["full"])
    lo, hi = 0, n_chk          # invariant: hi feasible; lo infeasible or 0 untested
    u_hi = hi_u
    u0 = feasible(0)
    if u0 is not None:
        return SettlingBound(0.0, 0.0, math.degrees(bound), float(u_limit), input_dt, check_dt, horizon,
                             free_settle, u0, solves, counts["reduced"], counts["full"])
    while hi - lo > 1:
        mid = (lo + hi) // 2
        u_mid = feasible(mid)
        if u_mid is None:
            lo = mid
        else:
            hi, u_hi = mid, u_mid
    return SettlingBound((hi - 1) * check_dt, hi * check_dt, math.degrees(bound), float(u_limit), input_dt,
                         check_dt, horizon, free_settle, u_hi, solves, counts["reduced"], counts["full"])
