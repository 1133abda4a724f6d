"""The lower bound that the actuator limit puts on the settling time.

(Over 400 lines on purpose: the set-up, the block LP, its dual certificate, the bisection and the
drive's speed rows are one algorithm on the same matrices; a third of the module is this account of
why the answer is a true bound.)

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

**Speed and rate constraints** (optional, linear in the inputs like the tip): a signal row of the
state (``speed_row``, e.g. the cylinder's nut speed) is held within ``+-speed_limit`` at every
``speed_check_dt`` over the whole horizon (from ``t = 0``, not only after ``N``), and the command's
change per input sample within ``rate_limit * input_dt`` (``u`` at rest before the impact).  Checking
the speed at instants only relaxes the problem, so the bound stays a lower bound.  With them each
question is decided the same way: the block-input LP carries the extra rows (those of the rate limit
only at the block edges: inside a block the input does not change), its multipliers on every row
give the full problem's dual bound ``-c^T y - g^T z - u_limit sum_j |H_j^T w + G_j^T z|`` (``z >= 0``
on the extra rows ``G u <= g``), and the full LP decides what the blocks cannot.  Without them the LPs
are exactly those above.

Every controller's settling time ``t_s`` satisfies ``t_s > (N_min - 1) check_dt``: a controller
settled at ``t_s`` makes the LP feasible at ``N = ceil(t_s / check_dt)``.  That is the bound
reported.  Assumptions: the linear model (no large-angle effects), the actuator limit (and the speed and rate
limits when given; no lag), perfect knowledge of the impact and of the state; so it is optimistic,
and real controllers sit above it.

:func:`drive_speed_limit` gives a drive's speed row and limit: the nut's no-load speed for a
self-locking electric cylinder (its friction always opposes the motion, so the nut never runs
faster than ``v0 |d|``), ``sqrt(2)`` times the no-load flow's speed for the hydraulic cylinder (the
orifice law with the load assisting as hard as the supply, either direction); none for the torque
source and for a screw that the load can drive back.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.optimize import linprog

from ..errors import ConfigError
from ..linear import zoh
from ..signals import settling_time

__all__ = ["BoundOptions", "SettlingBound", "settling_lower_bound", "drive_speed_limit"]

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
        Command limit [N m] (or the drive's duty).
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
    speed_limit : float or None
        The speed constraint's limit [unit of the speed row] (None: none).
    rate_limit : float or None
        The command's rate limit [command/s] (None: none).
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
    speed_limit: float | None = None
    rate_limit: float | None = None

    def summary(self) -> dict:
        out = {"lower_bound_s": self.lower_bound_s, "feasible_from_s": self.feasible_from_s,
               "bound_deg": self.bound_deg, "u_limit": self.u_limit, "input_dt": self.input_dt,
               "check_dt": self.check_dt, "horizon": self.horizon, "lp_solves": self.lp_solves,
               "reduced_lp_solves": self.reduced_lp_solves, "full_lp_solves": self.full_lp_solves,
               "peak_u": float(np.max(np.abs(self.u))) if self.u.size else math.nan}
        if self.speed_limit is not None:
            out["speed_limit"] = self.speed_limit
        if self.rate_limit is not None:
            out["rate_limit"] = self.rate_limit
        return out


def _responses(test_arm, impact, input_dt: float, n_in: int, output_row, row=None):
    """``(free, h)``: tip response (or that of the state row ``row``) to the impact with ``u = 0`` and
    to a unit held input, per input sample."""
    A, B, C = test_arm.state_space()
    nx = A.shape[0]
    Phi, G = zoh(A, B, input_dt)
    gu, gf = G[:, 0], G[:, 1]
    c = C[output_row] if row is None else np.asarray(row, dtype=float)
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


def _stack(extra):
    """The rows ``G u <= g`` of ``extra`` (a list of ``(G, g)``, G dense or sparse) as one sparse
    matrix and one vector."""
    return (sparse.vstack([sparse.csr_matrix(G) for G, _ in extra], format="csr"), np.concatenate([g for _, g in extra]))


def _full_lp(H, F, bound: float, u_limit: float, extra=None):
    """The full feasibility LP (zero cost): a feasible input, or None.  ``extra``: a list of
    ``(G, g)``, the rows ``G u <= g`` besides the tip's (speed and rate limits; G dense or sparse)."""
    n_in = H.shape[1]
    if not extra:
        A_ub, b_ub = np.vstack([H, -H]), np.concatenate([bound - F, bound + F])
    else:
        G, g = _stack(extra)
        A_ub = sparse.vstack([sparse.csr_matrix(H), sparse.csr_matrix(-H), G], format="csr")
        b_ub = np.concatenate([bound - F, bound + F, g])
    res = linprog(np.zeros(n_in), A_ub=A_ub, b_ub=b_ub, bounds=[(-u_limit, u_limit)] * n_in, method="highs")
    return res.x if res.status == 0 else None


def _held(G, edges):
    """``G`` acting on inputs held on ``[edges[k], edges[k+1])``: the block columns."""
    if sparse.issparse(G):
        n_in, nb = G.shape[1], len(edges) - 1
        E = sparse.csr_matrix((np.ones(n_in), (np.arange(n_in), np.repeat(np.arange(nb), np.diff(edges)))),
                              shape=(n_in, nb))
        return (G @ E).toarray()
    cums = np.hstack([np.zeros((G.shape[0], 1)), np.cumsum(G, axis=1)])
    return cums[:, edges[1:]] - cums[:, edges[:-1]]


def _block_lp(H, F, edges, bound: float, u_limit: float, extra=None):
    """``min t`` over inputs held on ``[edges[k], edges[k+1])``: ``(t, u, y)`` or None on failure
    (``y``: the multipliers of the tip's rows, then of ``extra``'s rows in order, zero where a row
    is void for held inputs)."""
    m = H.shape[0]
    Hb = _held(H, edges)
    ones = np.ones((m, 1))
    nb = Hb.shape[1]
    cost = np.zeros(nb + 1)
    cost[-1] = 1.0
    A_parts = [np.hstack([Hb, -ones]), np.hstack([-Hb, -ones])]
    b_parts = [bound - F, bound + F]
    keeps = []
    for G, g in (extra or ()):
        Gb = _held(G, edges)
        keep = np.flatnonzero(np.abs(Gb).sum(axis=1) > 0.0)   # rows that bind held inputs
        keeps.append((keep, len(g)))
        A_parts.append(np.hstack([Gb[keep], np.zeros((len(keep), 1))]))
        b_parts.append(g[keep])
    res = linprog(cost, A_ub=np.vstack(A_parts), b_ub=np.concatenate(b_parts),
                  bounds=[(-u_limit, u_limit)] * nb + [(None, None)], method="highs")
    if res.status != 0:
        return None
    y = -np.asarray(res.ineqlin.marginals)
    out, at = [y[:2 * m]], 2 * m
    for keep, n in keeps:
        z = np.zeros(n)
        z[keep] = y[at:at + len(keep)]
        at += len(keep)
        out.append(z)
    return float(res.x[-1]), np.repeat(res.x[:-1], np.diff(edges)), np.concatenate(out)


def _decide(H, F, step: int, bound: float, u_limit: float, counts: dict, max_rounds: int = 20, extra=None):
    """A feasible input of ``|F + H u| <= bound``, ``|u| <= u_limit`` (and ``G u <= g``, ``extra``),
    or None (module text)."""
    n_in = H.shape[1]
    m = len(F)
    c = np.concatenate([bound - F, bound + F] + [g for _, g in (extra or ())])
    edges = np.unique(np.append(np.arange(0, n_in, step), n_in))
    for _ in range(max_rounds):
        counts["reduced"] += 1
        out = _block_lp(H, F, edges, bound, u_limit, extra)
        if out is None:
            break
        t, u, y = out
        if t <= 0.0:
            return u
        y = np.clip(y, 0.0, None)
        if not y[:2 * m].sum() > 0.0:
            break
        y = y / y[:2 * m].sum()            # the tip rows' multipliers sum to 1 (t's coefficient)
        switching = H.T @ (y[:m] - y[m:2 * m])
        at = 2 * m
        for G, g in (extra or ()):
            switching = switching + G.T @ y[at:at + len(g)]
            at += len(g)
        if -(c @ y) - u_limit * np.sum(np.abs(switching)) > _LP_TOL:
            return None  # the dual bound certifies: no input settles from this check on
        scale = np.max(np.abs(switching))
        sign = np.sign(np.where(np.abs(switching) > 1e-12 * scale, switching, 0.0))
        refined = np.union1d(edges, np.nonzero(sign[1:] != sign[:-1])[0] + 1)
        if len(refined) == len(edges):
            break
        edges = refined
    counts["full"] += 1
    return _full_lp(H, F, bound, u_limit, extra)


def drive_speed_limit(test_arm) -> tuple[np.ndarray, float] | None:
    """The speed constraint of ``test_arm``'s drive for :func:`settling_lower_bound`: ``(row, limit)``
    with ``row`` the nut speed's row on ``x = [dq, dq']`` [m/s] (module text); None without one."""
    dl = getattr(test_arm, "drive", None)
    if dl is None or dl.i_nut is None:
        return None
    spec = test_arm.arm.drive
    if spec.hydraulic:
        return np.asarray(dl.rows[2], dtype=float), math.sqrt(2.0) * spec.speed
    if not spec.self_locking:
        return None
    return np.asarray(dl.rows[2], dtype=float), float(spec.no_load_speed)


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


def settling_lower_bound(test_arm, impact, u_limit: float, options: BoundOptions | None = None, *, speed_row=None,
                         speed_limit: float | None = None, speed_check_dt: float | None = None,
                         rate_limit: float | None = None) -> SettlingBound:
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
    speed_row : array_like, optional
        A row on the test arm's state ``x = [dq, dq']`` (e.g. :func:`drive_speed_limit`'s) held
        within ``+-speed_limit`` over the horizon; with ``speed_limit``.
    speed_limit : float, optional
        [unit of the row].
    speed_check_dt : float, optional
        Period of the speed's checks [s], a whole multiple of ``input_dt`` (default ``check_dt``).
    rate_limit : float, optional
        The command's rate limit [command/s]: ``|u_j - u_{j-1}| <= rate_limit input_dt``, ``u_{-1} = 0``.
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
    if (speed_row is None) != (speed_limit is None):
        raise ConfigError("speed_limit", speed_limit, "a speed row and its limit together (or neither)")
    for name, v in (("speed_limit", speed_limit), ("rate_limit", rate_limit)):
        if v is not None and not (np.isfinite(v) and v > 0):
            raise ConfigError(name, v, "a finite value > 0")
    step = int(round(ratio))
    n_chk = int(math.floor(horizon / check_dt + 1e-9))
    n_in = n_chk * step
    free, h = _responses(test_arm, impact, input_dt, n_in, output_row)
    extra_rows = []
    if speed_row is not None:
        if speed_check_dt is None:
            speed_check_dt = check_dt
        vr = speed_check_dt / input_dt
        if abs(vr - round(vr)) > 1e-9 or round(vr) < 1:
            raise ConfigError("speed_check_dt", speed_check_dt, f"a whole multiple of input_dt = {input_dt:g} s")
        fv, hv = _responses(test_arm, impact, input_dt, n_in, output_row, row=speed_row)
        vidx = np.arange(0, n_in + 1, int(round(vr)))
        vlag = vidx[:, None] - np.arange(n_in)[None, :]
        Hv = np.where(vlag >= 1, hv[np.clip(vlag, 0, n_in)], 0.0)
        extra_rows.append((np.vstack([Hv, -Hv]), np.concatenate([speed_limit - fv[vidx], speed_limit + fv[vidx]])))
    if rate_limit is not None:
        D = sparse.eye(n_in, format="csr") - sparse.eye(n_in, k=-1, format="csr")
        du = rate_limit * input_dt * np.ones(n_in)
        extra_rows.append((sparse.vstack([D, -D], format="csr"), np.concatenate([du, du])))
    extra = extra_rows or None
    if extra is not None:
        if any(np.any(g < -_LP_TOL) for _, g in extra):   # the impact alone breaks the speed limit: no input helps
            return SettlingBound(math.inf, math.inf, math.degrees(bound), float(u_limit), input_dt, check_dt, horizon,
                                 settling_time(np.arange(n_chk + 1) * check_dt, free[np.arange(n_chk + 1) * step], bound),
                                 np.zeros(0), 0, 0, 0, speed_limit, rate_limit)
    # check i (time i check_dt, sample m = i step) depends on u_0..u_{m-1}: tip_m = free_m + sum_j h[m-j] u_j
    idx = np.arange(n_chk + 1) * step
    j = np.arange(n_in)
    lag = idx[:, None] - j[None, :]
    H = np.where(lag >= 1, h[np.clip(lag, 0, n_in)], 0.0)
    F = free[idx]
    solves = 0
    counts = {"reduced": 0, "full": 0}

    def feasible(N: int, rows=None):
        nonlocal solves
        solves += 1
        if lp == "full":
            counts["full"] += 1
            u = _full_lp(H[N:], F[N:], bound, u_limit, rows)
        else:
            u = _decide(H[N:], F[N:], step, bound, u_limit, counts, extra=rows)
        log.info("bound: N = %d (%.3f s) %s", N, N * check_dt, "feasible" if u is not None else "infeasible")
        return u

    def result(hi, u_hi, lo_feasible=False):
        if u_hi is None:
            return SettlingBound(math.inf, math.inf, math.degrees(bound), float(u_limit), input_dt, check_dt,
                                 horizon, free_settle, np.zeros(0), solves, counts["reduced"], counts["full"],
                                 speed_limit, rate_limit)
        t = 0.0 if lo_feasible else (hi - 1) * check_dt
        return SettlingBound(t, hi * check_dt if not lo_feasible else 0.0, math.degrees(bound), float(u_limit),
                             input_dt, check_dt, horizon, free_settle, u_hi, solves, counts["reduced"], counts["full"],
                             speed_limit, rate_limit)

    def search(lo, hi, u_hi, rows):
        """Bisection on ``(lo, hi]``: ``lo`` infeasible, ``hi`` feasible with ``u_hi``."""
        while hi - lo > 1:
            mid = (lo + hi) // 2
            u_mid = feasible(mid, rows)
            if u_mid is None:
                lo = mid
            else:
                hi, u_hi = mid, u_mid
        return hi, u_hi

    free_settle = settling_time(np.arange(n_chk + 1) * check_dt, F, bound)
    hi_u = feasible(n_chk)
    if hi_u is None:          # no input settles even without the extra limits
        return result(n_chk, None)
    u0 = feasible(0)
    if u0 is not None and extra is None:
        return result(0, u0, lo_feasible=True)
    hi, u_hi = (0, u0) if u0 is not None else search(0, n_chk, hi_u, None)
    if extra is None:
        return result(hi, u_hi)
    # The extra limits only remove inputs: the plain answer's N - 1 stays infeasible.  Its input
    # may already keep them (then the answer is the same); otherwise search upward from there.
    G, g = _stack(extra)
    if np.all(G @ u_hi <= g + _LP_TOL):
        return result(hi, u_hi, lo_feasible=hi == 0)
    lo, step_up = hi - 1, 1
    while True:                  # exponential steps up from the plain answer, then bisection
        u_try = feasible(hi, extra)
        if u_try is not None:
            if hi == 0:
                return result(0, u_try, lo_feasible=True)
            return result(*search(lo, hi, u_try, extra))
        if hi == n_chk:
            return result(n_chk, None)
        lo, hi = hi, min(hi + step_up, n_chk)
        step_up *= 2
