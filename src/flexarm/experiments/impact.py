"""The paper's impact experiment (Sec. 6.2): one case, or every case with the load offsets and the bound.

Every case starts at the static state; at ``t = 0`` the workspace's half-sine impact hits the beam
(default: mid-span, 20 ms), sized so that the tip swings by ``tip_swing_deg`` with the motor
locked (or with the file's ``peak_force``).  The cases are the registry's
(:data:`flexarm.controllers.registry.CASES`): ``free`` (motor locked, no control), the paper's
PID and ADRC gains, the tuned designs of the gains file, and the ``lqr`` reference.

:func:`run_case` runs one case; :func:`compare` runs them all and adds what the settling times do
not show: the static tip error an unknown load leaves (a torque at the root, a mass hung at the
tip; :func:`flexarm.analysis.load_offset.load_offset`) and the actuator limit's lower bound on the
settling time (:func:`flexarm.analysis.bounds.settling_lower_bound`).
"""

from __future__ import annotations

import dataclasses
import math
import numpy as np
from dataclasses import dataclass, field
from typing import Callable, Mapping

from ..arm import ArmSpec
from ..controllers.specs import ControllerSpec
from ..errors import ConfigError
from .workspace import Workspace, as_workspace, case_spec

__all__ = ["run_case", "compare", "CompareOptions", "impact_experiment", "load_offsets", "case_verdict", "CompareResult", "LoadOffsets",
           "LOAD_STEP", "TIP_LOAD"]

#: The unmodelled root torque [N m] whose static effect on the tip :func:`compare` reports.
LOAD_STEP = 10.0
#: The unknown mass [kg] hung at the tip whose static effect on the tip :func:`compare` reports.
TIP_LOAD = 0.5


def run_case(arm: ArmSpec | Workspace, case: str | ControllerSpec, duration: float = 100.0, *, impact=None,
             reference="static", gains=None, design: ArmSpec | Workspace | None = None, options=None):
    """Run one case of the impact experiment on the test arm.

    Parameters
    ----------
    arm : ArmSpec or Workspace
        The arm, or its workspace (pass one to run several cases without building anything twice).
    case : str or ControllerSpec
        A case of :data:`flexarm.controllers.registry.CASES`, or a spec.
    duration : float
        [s].
    impact : HalfSineImpact, optional
        Default: the workspace's.
    reference : str or array_like
        The controllers' target (:meth:`Workspace.theta_ref`).
    gains : GainsFile, str or Path, optional
        The gains file of the tuned cases (default: the packaged one; only with an ``ArmSpec``).
    design : ArmSpec or Workspace, optional
        The arm the controller is designed on, when it is not the plant's: "designed on the file we
        believe, run on the machine we have" (an ``ArmSpec`` gets a workspace with the plant's gains
        file).  Its case table, design model and actuator limit are used; the target is still the
        plant's ``reference`` (the readings a machine takes at rest).
    options : flexarm.sim.SimOptions, optional
        How the run is made, as for :func:`flexarm.sim.simulate`; its ``dt`` is the controller's
        sample period (default: the spec's, else the arm's sensor period), its ``name`` the
        result's controller name (default: the case's).

    Returns
    -------
    SimulationResult
    """
    from dataclasses import replace

    from ..sim import SimOptions, simulate

    opt = SimOptions() if options is None else options
    if not isinstance(opt, SimOptions):
        raise ConfigError("options", type(opt).__name__, "a flexarm.sim.SimOptions")
    ws = as_workspace(arm, gains)
    dws = ws if design is None else (design if isinstance(design, Workspace) else Workspace(design, ws.gains))
    spec, label = case_spec(dws, case, opt.dt)
    impact = ws.impact if impact is None else impact
    controller = (dws.controller(spec, reference) if dws is ws else
                  dws.controller(spec, ws.theta_ref(reference), plant=ws))
    period = spec.sample_period(ws) if controller is None else controller.dt
    lag = (opt.actuator or ws.arm.actuator).lag  # the loop's plant is discretised with it
    run = replace(opt, dt=period, name=label if opt.name is None else opt.name)
    return simulate(ws.discrete(spec.ROOT, period, lag, opt.sensors), controller, duration, impact=impact, options=run)


@dataclass(frozen=True)
class LoadOffsets:
    """The static tip-angle error [deg] an unknown load leaves under a controller (nan: unstable or
    no controller): ``root`` per :data:`LOAD_STEP` N m at the root, ``tip`` for :data:`TIP_LOAD` kg
    hung at the tip."""

    root_deg: float
    tip_deg: float


@dataclass(frozen=True, eq=False)
class CompareResult:
    """Every case of the experiment on one arm.

    Attributes
    ----------
    workspace : Workspace
    duration : float
        Simulated time per case [s].
    reference : str
    results : Mapping[str, SimulationResult]
    metrics : Mapping[str, RunMetrics]
    offsets : Mapping[str, LoadOffsets]
        Empty when not asked.
    bound : SettlingBound or None
        The actuator limit's lower bound on the settling time (None when not asked).
    load_step : float
        [N m].
    tip_load : float
        [kg].
    verdicts : Mapping[str, Verdict]
        How each run ended (:mod:`flexarm.analysis.verdict`, with the loop's linear analysis).
    plant : str
        The plant of ``results`` and ``metrics`` (``"linear"`` or ``"exudyn"``); the load offsets
        and the bound are the linear test arm's analyses either way.
    other : Mapping[str, SimulationResult]
        The same cases on the other plant (empty unless both were run).
    cross : Mapping[str, PlantGap]
        Per case, both plants' below-1-deg times with their margins
        (:func:`flexarm.experiments.exudyn.cross_plant`; empty unless both were run).
    """

    workspace: Workspace
    duration: float
    reference: object
    results: Mapping
    metrics: Mapping
    offsets: Mapping
    bound: object
    load_step: float = LOAD_STEP
    tip_load: float = TIP_LOAD
    verdicts: Mapping = field(default_factory=dict)
    plant: str = "linear"
    other: Mapping = field(default_factory=dict)
    cross: Mapping = field(default_factory=dict)

    @property
    def cases(self) -> tuple[str, ...]:
        return tuple(self.results)


def case_verdict(ws: Workspace, controller, result, *, sensors=None, actuator=None, metrics=None):
    """The :class:`~flexarm.analysis.verdict.Verdict` of ``result``, a run of ``controller`` (None: no
    control) on ``ws``'s test arm, with the poles of the unlimited loop (the plant discretised at the
    run's period with the actuator lag, the sensors' delay; ``sensors``/``actuator``: the run's, default
    the arm file's)."""
    from ..analysis.verdict import loop_poles, run_verdict
    from ..plant import sensors_from_arm

    sensors = sensors_from_arm(ws.arm) if sensors is None else sensors
    lag = (actuator or ws.arm.actuator).lag
    plant = ws.discrete(result.root, result.dt, lag, sensors)
    poles = loop_poles(plant, controller, sensors.delay_samples(result.dt), sensors.hold_samples(result.dt))
    return run_verdict(result, poles, metrics)


def load_offsets(ws: Workspace, controller, load_step: float = LOAD_STEP, tip_mass: float = TIP_LOAD) -> LoadOffsets:
    """:class:`LoadOffsets` of ``controller`` on the workspace's torque-driven test arm (NaN without a
    controller, and for one of the nine raw readings of ``[sensors] kind = "raw"``: not analysed yet)."""
    from ..analysis.load_offset import load_offset

    if controller is None or np.asarray(controller.theta_ref).size != 3:
        return LoadOffsets(math.nan, math.nan)    # (raw readings: the offset analysis reads three angles; not yet)

    load = ws.tip_load(tip_mass)
    test = ws.test_arm("torque")
    if test.drive is None:
        root = math.degrees(float(load_offset(test.linear, controller)[2])) * load_step
        tip = math.degrees(float(load_offset(load.test_arm.linear, controller, load.generalised_force)[2]))
        return LoadOffsets(root, tip)
    # with a drive or a chassis: the root load is a torque on rod 1 (reacting on the chassis), the
    # tip load acts on the same arm with its drive
    from ..plant.drive import drive_test_arm

    torque = np.zeros(test.n)
    torque[0] = 1.0
    if test.drive.i_chassis is not None:
        torque[test.drive.i_chassis] = -1.0
    root = math.degrees(float(load_offset(test.linear, controller, torque)[2])) * load_step
    tip_arm = drive_test_arm(load.test_arm)
    gf = np.zeros(tip_arm.n)
    gf[:load.test_arm.n] = load.generalised_force
    tip = math.degrees(float(load_offset(tip_arm.linear, controller, gf)[2]))
    return LoadOffsets(root, tip)


@dataclass(frozen=True, eq=False)
class CompareOptions:
    """How :func:`compare` runs the experiment (checked once, here).

    Attributes
    ----------
    duration : float
        Simulated time per case [s].
    dt : float, optional
        Controller sample period [s] (default: each spec's, else the arm's sensor period).
    reference : str or array_like
        The controllers' target (:meth:`Workspace.theta_ref`).
    bound : bool
        Compute the actuator limit's lower bound on the settling time (a few seconds).
    offsets : bool
        Compute the load offsets.
    load_step, tip_load : float
        The root torque [N m] and the tip mass [kg] of the load offsets.
    plant : str
        ``"linear"`` (the test arm) or ``"exudyn"`` (:func:`flexarm.experiments.exudyn.impact_experiment_exudyn`,
        with the arm file's damping on both).
    cross_plant : bool
        Run the cases on both plants and fill :attr:`CompareResult.cross` (implied by ``"exudyn"``).
    workers : int
        Processes for the Exudyn runs.
    exudyn_options : ExudynOptions, optional
    """

    duration: float = 100.0
    dt: float | None = None
    reference: object = "static"
    bound: bool = True
    offsets: bool = True
    load_step: float = LOAD_STEP
    tip_load: float = TIP_LOAD
    plant: str = "linear"
    cross_plant: bool = False
    workers: int = 1
    exudyn_options: object = None

    def __post_init__(self):
        from .exudyn import PLANTS

        if self.plant not in PLANTS:
            raise ConfigError("plant", self.plant, f"one of {', '.join(PLANTS)}")
        for name in ("duration", "dt"):
            v = getattr(self, name)
            if v is None and name == "dt":
                continue
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(name, v, "a finite time > 0 s")
        if isinstance(self.load_step, bool) or not (isinstance(self.load_step, (int, float))
                                                    and math.isfinite(self.load_step)):
            raise ConfigError("load_step", self.load_step, "a finite root torque [N m]")
        if isinstance(self.tip_load, bool) or not (isinstance(self.tip_load, (int, float))
                                                   and math.isfinite(self.tip_load) and self.tip_load >= 0):
            raise ConfigError("tip_load", self.tip_load, "a tip mass >= 0 kg")
        if isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1:
            raise ConfigError("workers", self.workers, "a whole number of processes >= 1")
        for name in ("bound", "offsets", "cross_plant"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(name, getattr(self, name), "true or false")


def _checked_sim(sim, exudyn: bool):
    """``sim`` (None: the defaults) as the linear runs' :class:`flexarm.sim.SimOptions`, refused when its
    ``dt`` is set (the period is :attr:`CompareOptions.dt`) or, with Exudyn runs, when it is not the
    defaults (those runs read the arm's own ``[sensors]`` and ``[actuator]``)."""
    from ..sim import SimOptions

    if sim is None:
        return SimOptions()
    if not isinstance(sim, SimOptions):
        raise ConfigError("sim", type(sim).__name__, "a flexarm.sim.SimOptions (or None)")
    if sim.dt is not None:
        raise ConfigError("sim.dt", sim.dt, "None: the period of compare is CompareOptions.dt")
    if exudyn:
        defaults = SimOptions()
        for f in dataclasses.fields(SimOptions):
            value = getattr(sim, f.name)
            if value != getattr(defaults, f.name):
                raise ConfigError(f"sim.{f.name}", value, "its default on the Exudyn plant: its runs read the arm's "
                                                          "own [sensors] and [actuator] (give an arm with them, e.g. "
                                                          "flexarm.plant.sensors.arm_with_sensors), or plant='linear'")
    return sim


def compare(arm: ArmSpec | Workspace, cases=None, options: CompareOptions | None = None, *, gains=None,
            progress: Callable | None = None, sim=None) -> CompareResult:
    """Run the experiment's cases with one impact, their load offsets and the lower bound.

    Parameters
    ----------
    arm : ArmSpec or Workspace
    cases : sequence of str, optional
        Default: every case the workspace can run (:meth:`Workspace.cases`).
    options : CompareOptions, optional
        The duration, period, target, plant and what to add to the runs (default: 100 s, the
        linear plant, the bound and the offsets).
    gains : GainsFile, str or Path, optional
        As for :func:`run_case`.
    progress : callable, optional
        ``progress(stage, index, count)`` before each case (``stage`` its name) and before the bound
        (``stage = "bound"``).
    sim : flexarm.sim.SimOptions, optional
        How the linear runs are made (``sensors``, ``actuator``, ...; its ``dt`` left None: the
        period is :attr:`CompareOptions.dt`).  The Exudyn runs (``plant="exudyn"`` or
        ``cross_plant``) read the arm's own ``[sensors]`` and ``[actuator]``: ``sim`` off its defaults
        is refused there (give an arm with those sensors, :func:`flexarm.plant.sensors.arm_with_sensors`),
        so that both plants run and are judged with the same sensors.
    """
    from ..analysis.metrics import run_metrics
    from .exudyn import cross_plant as plant_gaps
    from .exudyn import impact_experiment_exudyn

    opts = CompareOptions() if options is None else options
    if not isinstance(opts, CompareOptions):
        raise ConfigError("options", type(opts).__name__, "a CompareOptions")
    duration, dt, reference, plant = opts.duration, opts.dt, opts.reference, opts.plant
    both = opts.cross_plant or plant == "exudyn"
    sim = _checked_sim(sim, both)
    ws = as_workspace(arm, gains)
    names = ws.cases() if cases is None else tuple(cases)
    ws.design_model()  # a design model that cannot be fitted fails here, before any run
    linear, exudyn = {}, {}
    for i, case in enumerate(names):
        if progress is not None and plant == "linear":
            progress(case, i, len(names))
        linear[case] = run_case(ws, case, duration, reference=reference, options=dataclasses.replace(sim, dt=dt))
    if both:
        exudyn = impact_experiment_exudyn(ws, names, duration, workers=opts.workers, progress=progress, dt=dt,
                                          reference=reference, options=opts.exudyn_options)
    results, other = (linear, exudyn) if plant == "linear" else (exudyn, linear)
    metrics, offs, verdicts = {}, {}, {}
    for case in names:
        metrics[case] = run_metrics(results[case])
        spec, _ = case_spec(ws, case, dt)
        controller = ws.controller(spec, reference)
        verdicts[case] = case_verdict(ws, controller, results[case], sensors=sim.sensors,
                                      actuator=sim.actuator, metrics=metrics[case])
        if opts.offsets:
            offs[case] = load_offsets(ws, controller, opts.load_step, opts.tip_load)
    lower = None
    if opts.bound:
        from ..analysis.bounds import drive_speed_limit, settling_lower_bound

        if progress is not None:
            progress("bound", len(names), len(names))
        driven = ws.test_arm("torque")
        speed = drive_speed_limit(driven)      # a cylinder's nut speed limit (None: the torque source)
        lower = settling_lower_bound(driven, ws.impact, ws.command_limit,
                                     **({} if speed is None else {"speed_row": speed[0], "speed_limit": speed[1]}))
    return CompareResult(ws, float(duration), reference, results, metrics, offs, lower, opts.load_step,
                         opts.tip_load, verdicts,
                         plant, other if both else {}, plant_gaps(linear, exudyn) if both else {})


def impact_experiment(arm: ArmSpec | Workspace, cases=None, options: CompareOptions | None = None, *, gains=None,
                      progress=None, sim=None) -> dict:
    """The runs of :func:`compare` alone: ``{case: SimulationResult}`` (no offsets, no bound)."""
    opts = dataclasses.replace(CompareOptions() if options is None else options, bound=False, offsets=False)
    return dict(compare(arm, cases, opts, gains=gains, progress=progress, sim=sim).results)
