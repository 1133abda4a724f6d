"""One candidate controller evaluated over the robustness set: the objective of the search.

Design once, test everywhere (what a deployed controller does): a candidate is a controller spec
of the registry (:mod:`flexarm.controllers.specs`); the grey-box designs (ADRC, PID, LQG) are
designed on the *nominal* arm's equivalent model (fit ``design_fit``, default the package's default
fit; with the spec's ``design_tip_mass``, on the nominal arm with that tip mass), the reference
(:class:`~flexarm.controllers.specs.LQRSpec`) on the nominal high-fidelity arm's model; the same
gains then run at every operating point.  What is taken from the operating point is what a
machine holding its pose reads off it: the target, the tilt readings at rest just before the
impact (``theta_ref = static angles``), and, for a reference scheduled on the load
(``LQRSpec.load_estimate``), the tip mass its holding command or sag shows at rest
(:meth:`Context.tip_mass_at_rest`; with ``load_error``, also that estimate's load off by -/+ a
fraction, the point's result the worst of the runs).

At each point, on the torque-driven test arm with that point's impact (sized, as in the
experiment, for the arm file's tip swing with the motor locked):

- the impact run (compiled loop, ``duration`` s) gives ``settle_1deg_s`` and the other metrics;
- *constraints*: the run's verdict is ``settled`` (:mod:`flexarm.analysis.verdict`: below 1 deg
  for good within the run, not diverged, no limit cycle, the unlimited loop's poles inside the unit
  circle; its ``stable`` flag, :func:`~flexarm.analysis.metrics.run_metrics`, is reported too), the
  unlimited sampled loop on the test arm's linear model is stable for every actuator-gain
  multiplier of :data:`GAIN_CHECKS` (0.7 .. 1.5; the definition of
  :func:`flexarm.analysis.frequency.gain_window`, sampled) at the *nominal* point (the design
  margin; ``gain_window_at="all"`` asks it at every point), and the command is limited to the
  actuator's ``+-u_limit`` (the loop clips it; saturation is allowed, as on the machine);
- *delay margin* (``delay_margin`` s, default :data:`DEFAULT_DELAY_MARGIN`, 0 disables): the same
  impact run with the tilt sensors delayed by ``delay_margin`` more than the arm file's sensors
  (``Sensors.delay`` plus ``delay_margin`` rounded *up* to whole sample periods, so a 2 ms loop
  with ideal sensors is checked at 6 ms, never at 4 ms; a dynamic inclinometer's 15 ms latency at 20 ms) must have the verdict ``settled`` (with the delay in the loop's poles: a
  delayed loop that grows too slowly to show within the run fails) and settle below 1 deg within
  the run (with ``delay_max_settle``: within that time), at the nominal point (``delay_margin_at="all"``: at
  every point).  A real simulation, not a linear margin: a
  deployed loop sees at least its sensors' transport delay and the sample it spends computing.

Objective: the worst ``settle_1deg_s`` over the points (with ``nominal_weight > 1``: the larger of
that and ``nominal_weight`` times the nominal point's); an infeasible candidate costs
``INFEASIBLE + (number of failed points)`` so that a local search is pushed back.

Everything an evaluation needs is built once per process (:func:`build_context`): one
:class:`~flexarm.experiments.Workspace` per operating point (its test arm, impact and
discretised plants) and the nominal arm's (the design models).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass

import numpy as np

from ..arm import ArmSpec
from ..controllers.registry import DesignContext, design
from ..controllers.specs import ControllerSpec
from ..errors import ConfigError
from ..experiments import Workspace
from .points import OperatingPoint, default_set
from .runs import GAIN_CHECKS, _delayed_run, _gain_ok, _simulate, checked_delay, delay_check

__all__ = ["ObjectiveOptions", "PointResult", "Evaluation", "Context", "build_context", "evaluate", "delay_check",
           "checked_delay", "GAIN_CHECKS", "INFEASIBLE", "DEFAULT_DELAY_MARGIN"]

log = logging.getLogger(__name__)

#: Cost of an infeasible candidate (plus one per failed point) [s].
INFEASIBLE = 1000.0
#: Sensor delay [s] a candidate must survive at the nominal point (MEMS inclinometer class).
DEFAULT_DELAY_MARGIN = 0.005


@dataclass(frozen=True)
class ObjectiveOptions:
    """How a candidate is judged (checked once).

    Attributes
    ----------
    duration : float
        Simulated time after the impact per run [s].
    gain_window_at : str
        ``"nominal"`` (the point nearest the nominal arm) or ``"all"``.
    design_fit : str, optional
        The equivalent fit of the design model of a spec without one (:data:`flexarm.equivalent.METHODS`;
        default :data:`flexarm.equivalent.DEFAULT_METHOD`).  The design model is always the nominal
        arm's equivalent three-rod model, never the test arm.
    delay_margin : float
        Tilt-sensor delay [s] the candidate must survive (stable, settles within ``duration``);
        0 disables the check.
    delay_margin_at : str
        ``"nominal"`` or ``"all"``: where the delayed run is asked.
    nominal_weight : float
        ``>= 1``: the cost is ``max(worst, nominal_weight * nominal)`` (e.g. 4/3 for targets of 3 s
        nominal and 4 s worst); 1 (default) is the worst case alone.
    delay_max_settle : float, optional
        A performance bound on the delayed run [s]: it must stay below 1 deg after at most this
        time (default None: "within the run", a stability test only).
    load_error : float
        In ``[0, 1)``: a design scheduled on the load (``load_estimate``) is also run at each point
        designed for the estimated load beyond the nominal arm's off by ``-load_error`` and
        ``+load_error`` of itself; the point's result is the worst of the three runs (0, default:
        the estimate as made).
    """

    duration: float = 15.0
    gain_window_at: str = "nominal"
    design_fit: str | None = None
    delay_margin: float = DEFAULT_DELAY_MARGIN
    delay_margin_at: str = "nominal"
    nominal_weight: float = 1.0
    delay_max_settle: float | None = None
    load_error: float = 0.0

    def __post_init__(self):
        from ..equivalent import DEFAULT_METHOD, METHODS

        if not (isinstance(self.duration, (int, float)) and math.isfinite(self.duration) and 0 < self.duration <= 3600):
            raise ConfigError("duration", self.duration, "a duration > 0 s, at most 3600 s per run")
        if self.gain_window_at not in ("nominal", "all"):
            raise ConfigError("gain_window_at", self.gain_window_at, 'one of "nominal", "all"')
        if self.delay_margin_at not in ("nominal", "all"):
            raise ConfigError("delay_margin_at", self.delay_margin_at, 'one of "nominal", "all"')
        m = self.delay_max_settle
        if m is not None and not (isinstance(m, (int, float)) and math.isfinite(m) and m > 0):
            raise ConfigError("delay_max_settle", m, "a time > 0 s (or None)")
        w = self.nominal_weight
        if not (isinstance(w, (int, float)) and math.isfinite(w) and w >= 1.0):
            raise ConfigError("nominal_weight", w, "a weight >= 1 on the nominal point's time")
        d = self.delay_margin
        if not (isinstance(d, (int, float)) and math.isfinite(d) and 0.0 <= d <= 1.0):
            raise ConfigError("delay_margin", d, "a sensor delay in [0, 1] s (0 disables)")
        e = self.load_error
        if isinstance(e, bool) or not (isinstance(e, (int, float)) and math.isfinite(e) and 0.0 <= e < 1.0):
            raise ConfigError("load_error", e, "a fraction in [0, 1) of the estimated load")
        fit = DEFAULT_METHOD if self.design_fit is None else self.design_fit
        if fit not in METHODS:
            raise ConfigError("design_fit", fit, f"one of {', '.join(METHODS)}")
        object.__setattr__(self, "design_fit", fit)


@dataclass(frozen=True)
class PointResult:
    """Metrics of one candidate at one operating point (times [s], angles [deg], torque [N m])."""

    point: OperatingPoint
    stable: bool
    gain_window_ok: bool
    settle_1deg_s: float
    settle_3deg_s: float
    peak_tip_deg: float
    peak_command: float
    saturated_fraction: float
    #: The delayed-sensor run passed (True where it was not asked).
    delay_ok: bool = True
    #: ``settle_1deg_s`` of the delayed-sensor run [s] (nan where it was not run).
    delay_settle_1deg_s: float = math.nan
    #: The impact run's verdict (:data:`flexarm.analysis.verdict.OUTCOMES`; ``"not run"``).
    verdict: str = "not run"

    @property
    def feasible(self) -> bool:
        return (self.stable and self.verdict == "settled" and self.gain_window_ok and self.delay_ok
                and math.isfinite(self.settle_1deg_s))

    def as_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["point"] = {"elevation_deg": self.point.elevation_deg, "tip_mass": self.point.tip_mass}
        return d


def _failed(point: OperatingPoint) -> PointResult:
    return PointResult(point, False, False, math.inf, math.inf, math.nan, math.nan, math.nan)


@dataclass(frozen=True)
class Evaluation:
    """A candidate over the whole set."""

    spec: ControllerSpec
    points: tuple[PointResult, ...]
    cost: float

    @property
    def feasible(self) -> bool:
        return all(p.feasible for p in self.points)

    @property
    def worst_settle_1deg_s(self) -> float:
        return max(p.settle_1deg_s for p in self.points)


@dataclass(frozen=True, eq=False)
class Context:
    """Everything an evaluation needs, built once (per process) by :func:`build_context`.

    Attributes
    ----------
    nominal : Workspace
        The nominal arm's: the design models and the reference's test arm.
    points : tuple of OperatingPoint
    workspaces : tuple of Workspace
        One per point: its torque-driven test arm, impact and discretised plants.
    options : ObjectiveOptions
    nominal_index : int
        The point nearest the nominal arm.
    """

    nominal: Workspace
    points: tuple[OperatingPoint, ...]
    workspaces: tuple[Workspace, ...]
    options: ObjectiveOptions
    nominal_index: int

    @property
    def arm(self) -> ArmSpec:
        return self.nominal.arm

    def design_model(self, fit: str | None = None, tip_mass: float | None = None):
        """The nominal arm's design model (``fit`` None: the options' ``design_fit``)."""
        return self.nominal.design_model(self.options.design_fit if fit is None else fit, tip_mass)

    def design(self, spec: ControllerSpec, i: int, load_error: float = 0.0):
        """``spec`` designed once on the nominal arm, aimed at point ``i``'s readings at rest (a design
        that models its sensors, :class:`~flexarm.controllers.specs.LQRSpec`, models the nominal arm's);
        a design scheduled on the load is made on the nominal arm carrying the tip mass point ``i``'s
        arm shows at rest (:meth:`tip_mass_at_rest`), its load beyond the nominal arm's times
        ``1 + load_error``."""
        m0 = self.arm.tip_mass

        def estimate(kind):
            return max(0.0, m0 + (1.0 + load_error) * (self.tip_mass_at_rest(i, kind) - m0))

        ctx = DesignContext(self.arm, self.workspaces[i].readings_at_rest(),
                            self.nominal.command_limit, self.design_model, self.nominal.test_model,
                            self.nominal.measurement_model, estimate)
        return design(spec, ctx)

    def load_errors(self, spec: ControllerSpec, i: int) -> tuple[float, ...]:
        """The estimate errors point ``i`` is run with (:attr:`ObjectiveOptions.load_error`): ``(0,)``,
        and ``-e, +e`` for a design scheduled on the load where the estimate differs from the nominal load."""
        e, kind = self.options.load_error, getattr(spec, "load_estimate", None)
        if e == 0.0 or kind is None or self.tip_mass_at_rest(i, kind) == self.arm.tip_mass:
            return (0.0,)
        return (0.0, -e, e)

    def tip_mass_at_rest(self, i: int, kind: str = "holding") -> float:
        """The tip mass [kg] the nominal arm's machine estimates at rest at point ``i``
        (:func:`flexarm.experiments.load_estimate.tip_mass_at_rest`: against the nominal arm at the
        point's elevation, the point's workspace at that elevation if there is one)."""
        from ..experiments.load_estimate import tip_mass_at_rest

        plant = self.workspaces[i]
        empty = dataclasses.replace(self.arm, elevation=plant.arm.elevation)
        known = next((ws for ws in self.workspaces if ws.arm == empty), None)
        return tip_mass_at_rest(self.nominal if known is None else known, plant, kind)


def build_context(arm: ArmSpec, points=None, options: ObjectiveOptions | None = None, **kwargs) -> Context:
    """The nominal workspace and one workspace per operating point.

    Parameters
    ----------
    arm : ArmSpec
        The nominal arm (the design point).
    points : sequence of OperatingPoint, optional
        Default :func:`~flexarm.tuning.points.default_set` (around the arm's elevation and tip mass).
    options : ObjectiveOptions, optional
        Or its fields as keywords (``duration=12.0``, ``delay_margin=0.01``, ...).
    """
    if options is None:
        options = ObjectiveOptions(**kwargs)
    elif kwargs:
        options = dataclasses.replace(options, **kwargs)
    points = default_set(arm) if points is None else tuple(points)
    nominal = Workspace(arm)
    nominal.design_model(options.design_fit)  # a design model that cannot be fitted fails here
    dist = [abs(p.elevation_deg - arm.elevation_deg) + 10.0 * abs(p.tip_mass - arm.tip_mass) for p in points]
    workspaces = tuple(nominal if p.apply(arm) == arm else Workspace(p.apply(arm), nominal.gains) for p in points)
    for ws in workspaces:
        ws.impact  # noqa: B018 - built now, once per process
    return Context(nominal, points, workspaces, options, int(np.argmin(dist)))


def _worse(a, b):
    """The worse of two runs' metrics, field by field (stable only if both are)."""
    return dataclasses.replace(a, stable=bool(a.stable and b.stable),
                               **{k: max(getattr(a, k), getattr(b, k)) for k in
                                  ("settle_1deg_s", "settle_3deg_s", "peak_tip_deg", "peak_command", "saturated_fraction")})


def evaluate(ctx: Context, spec: ControllerSpec, check_gain: bool = True, stop_early: bool = True,
             check_delay: bool = True) -> Evaluation:
    """Run ``spec`` at every operating point of ``ctx`` (see the module text).

    The nominal point (where the gain window and the delay margin are checked) runs first.
    ``stop_early``: after the first failed point the remaining points are reported as failed
    without running them (the search only needs the cost).  ``check_gain`` / ``check_delay``:
    ask the gain window / the delay margin (``ctx.options.delay_margin``) at all.
    """
    from ..analysis.metrics import run_metrics
    from ..experiments import case_verdict

    opt = ctx.options
    n = len(ctx.points)
    order = [ctx.nominal_index] + [j for j in range(n) if j != ctx.nominal_index]
    slots: list = [None] * n
    failed = 0
    for i in order:
        point, ws = ctx.points[i], ctx.workspaces[i]
        if stop_early and failed:
            slots[i] = _failed(point)
            failed += 1
            continue
        try:
            ctrl = ctx.design(spec, i)
        except (ConfigError, np.linalg.LinAlgError, ValueError) as exc:
            log.debug("candidate %s not designable: %s", spec, exc)
            return Evaluation(spec, tuple(_failed(p) for p in ctx.points), INFEASIBLE + len(ctx.points))
        need = check_gain and (opt.gain_window_at == "all" or i == ctx.nominal_index)
        gain_ok = _gain_ok(ws, ctrl) if need else True
        if not gain_ok and stop_early:
            slots[i] = _failed(point)
            failed += 1
            continue
        run = _simulate(ws, ctrl, opt.duration)
        m = run_metrics(run)
        verdict = case_verdict(ws, ctrl, run, metrics=m).outcome
        for err in ctx.load_errors(spec, i)[1:]:   # the same design with the load estimate off
            if stop_early and not (m.stable and verdict == "settled"):
                break
            try:
                off = ctx.design(spec, i, err)
            except (ConfigError, np.linalg.LinAlgError, ValueError) as exc:
                log.debug("candidate %s not designable with the load estimate off by %g: %s", spec, err, exc)
                m, verdict = dataclasses.replace(m, stable=False, settle_1deg_s=math.inf), "not run"
                break
            run_off = _simulate(ws, off, opt.duration)
            m_off = run_metrics(run_off)
            verdict_off = case_verdict(ws, off, run_off, metrics=m_off).outcome
            m = _worse(m, m_off)
            verdict = verdict if verdict != "settled" else verdict_off
        delay_ok, delay_settle = True, math.nan
        ideal_ok = bool(m.stable) and verdict == "settled" and gain_ok and math.isfinite(m.settle_1deg_s)
        if (check_delay and opt.delay_margin > 0.0 and (opt.delay_margin_at == "all" or i == ctx.nominal_index)
                and (ideal_ok or not stop_early)):
            delayed, sensors = _delayed_run(ws, ctrl, opt.duration, opt.delay_margin)
            md = run_metrics(delayed)
            settled = case_verdict(ws, ctrl, delayed, sensors=sensors, metrics=md).settled  # poles with the delay
            delay_settle = md.settle_1deg_s if md.stable else math.inf
            limit = math.inf if opt.delay_max_settle is None else opt.delay_max_settle
            delay_ok = (bool(md.stable) and settled and math.isfinite(md.settle_1deg_s)
                        and md.settle_1deg_s <= limit)
        pr = PointResult(point, bool(m.stable), gain_ok, m.settle_1deg_s, m.settle_3deg_s, m.peak_tip_deg,
                         m.peak_command, m.saturated_fraction, delay_ok, float(delay_settle), verdict)
        slots[i] = pr
        failed += 0 if pr.feasible else 1
    results = tuple(slots)
    cost = (max(max(r.settle_1deg_s for r in results), opt.nominal_weight * results[ctx.nominal_index].settle_1deg_s)
            if failed == 0 else INFEASIBLE + failed)
    return Evaluation(spec, results, float(cost))
