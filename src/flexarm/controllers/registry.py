"""The controller registry: every case of the impact experiment, by name, and the one design call.

:data:`CASES` is the one table ``case name -> Case``: what the case is, the spec it runs when no
gains file provides one (the paper's gains, the motor-locked run, the LQG reference's default
weights), the spec types a gains-file table of that name may hold, and the tuner's search that
writes it.  The command line's choices, the gains-file loader, the tuner and the experiments all
read it; adding a controller is one spec (:mod:`flexarm.controllers.specs`) and one entry here.

:func:`design` turns a spec into a controller, given a :class:`DesignContext` (the design models,
the target angles, the command limit; the experiments' workspace builds it).  This module imports
no numerical code at import time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from ..errors import ConfigError
from .specs import ControllerSpec, FlatADRCSpec, FreeSpec, LQGSpec, LQRSpec, ModelADRCSpec, PIDSpec

__all__ = ["Case", "CASES", "SHORT_NAMES", "SEARCHES", "DesignModel", "DesignContext", "design", "case_names",
           "resolve_case", "builtin_spec", "table_spec", "search_case", "takes_raw_readings"]


def _paper_pid() -> PIDSpec:
    from .pid import PAPER_PID

    return PIDSpec(kp=PAPER_PID.kp, ki=PAPER_PID.ki, kd=PAPER_PID.kd, tf=PAPER_PID.tf)


def _paper_adrc() -> FlatADRCSpec:
    from .adrc import PAPER_ADRC

    return FlatADRCSpec(omega_o=PAPER_ADRC.omega_o, omega_c=PAPER_ADRC.omega_c)


def _sensed_lqr() -> LQRSpec:
    # the observer's measurement noise raised from the reference's 1e-3 rad: robust to the output
    # rate's hold and the truncated modes with the static and dynamic presets (docs/sensors.md)
    return LQRSpec(sigma_y=0.03)


@dataclass(frozen=True)
class Case:
    """One case of the impact experiment.

    Attributes
    ----------
    name : str
    summary : str
        One line (the command line's help, the documentation).
    builtin : callable or None
        The spec the case runs when the gains file has no table of its name (None: it needs one).
    tables : tuple of type
        Spec types a gains-file table of this name may hold (``structure`` picks one; empty: none).
    search : str or None
        The tuner's search that writes this table (``flexarm tune --controller``).
    """

    name: str
    summary: str
    builtin: Callable[[], ControllerSpec] | None = None
    tables: tuple[type, ...] = ()
    search: str | None = None


_ADRC_TABLES = (FlatADRCSpec, ModelADRCSpec)

#: Every case, in the order of the experiment's table.
CASES: dict[str, Case] = {c.name: c for c in (
    Case("free", "motor locked (the cylinder as a spring and damper), no control", builtin=FreeSpec),
    Case("pid_paper", "PID on the flat output with the paper's gains", builtin=_paper_pid),
    Case("adrc_paper", "the paper's ADRC (order 2 on the flat output) with its gains", builtin=_paper_adrc),
    Case("pid_tuned", "PID on the flat output, gains from the gains file", tables=(PIDSpec,), search="pid"),
    Case("adrc2_tuned", "the paper's ADRC structure (order 2), tuned", tables=_ADRC_TABLES, search="adrc"),
    Case("adrc4_tuned", "flat-output ADRC of order 4 with the mode-2 damper, tuned", tables=_ADRC_TABLES,
         search="adrc"),
    Case("adrc_tuned", "our best ADRC (packaged: the model-based ADRC), tuned", tables=_ADRC_TABLES, search="adrc"),
    Case("lqg_tuned", "LQG from the three angles on the equivalent model, tuned", tables=(LQGSpec,), search="lqg"),
    Case("lqi_tuned", "the same LQG with integral action on F, tuned", tables=(LQGSpec,), search="lqi"),
    Case("lqr", "the reference: LQG on the test arm's own model (full knowledge)", builtin=LQRSpec,
         tables=(LQRSpec,)),
    Case("lqr_sensed", "the reference for real inclinometers: the sensors' filters and latency in its "
         "observer, a slower observer (sigma_y 0.03 rad)", builtin=_sensed_lqr, tables=(LQRSpec,)),
    Case("lqr_tuned", "the sensor-aware LQG (as lqr_sensed) tuned over the operating points with the arm's "
         "sensors (flexarm tune --controller lqr --sensors dynamic)", tables=(LQRSpec,), search="lqr"),
)}

#: Short names the command line also accepts.
SHORT_NAMES = {"none": "free", "pid": "pid_paper", "adrc": "adrc_paper"}

#: The tuner's searches (``flexarm tune --controller``) and the spec types each one writes.
SEARCHES: dict[str, tuple[type, ...]] = {"adrc": _ADRC_TABLES, "pid": (PIDSpec,), "lqg": (LQGSpec,),
                                         "lqi": (LQGSpec,), "lqr": (LQRSpec,)}


def case_names(controlled: bool = False) -> tuple[str, ...]:
    """Every case name (``controlled``: only those with a controller, i.e. without ``free``)."""
    return tuple(n for n, c in CASES.items() if not (controlled and c.builtin is FreeSpec))


def resolve_case(name: str, field: str = "case") -> Case:
    """The :class:`Case` of ``name`` (or of a :data:`SHORT_NAMES` alias)."""
    name = SHORT_NAMES.get(name, name)
    if name not in CASES:
        import difflib

        close = difflib.get_close_matches(str(name), list(CASES), n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise ConfigError(field, name, f"one of {', '.join(CASES)}{hint}")
    return CASES[name]


def builtin_spec(name: str) -> ControllerSpec | None:
    """The spec case ``name`` runs without a gains-file table (None: it needs one)."""
    case = resolve_case(name)
    return None if case.builtin is None else case.builtin()


def table_spec(name: str, table: Any, where: Callable[[str], str] | None = None) -> ControllerSpec:
    """The spec a gains-file table of case ``name`` describes (its ``structure`` picks the type).

    ``where(key)`` names a key in the errors (default ``[name].key``).
    """
    if where is None:
        def where(key: str) -> str:
            return f"[{name}]" + (f".{key}" if key else "")
    case = resolve_case(name, where(""))
    if not case.tables:
        raise ConfigError(where(""), table, f"no table: case {name} takes no parameters")
    if not isinstance(table, dict):
        raise ConfigError(where(""), table, "a table of parameters")
    structures = {t.STRUCTURE or "flat": t for t in case.tables}
    structure = table.get("structure", "flat") if len(case.tables) > 1 else (case.tables[0].STRUCTURE or "flat")
    if not isinstance(structure, str) or structure not in structures:
        raise ConfigError(where("structure"), structure, "one of " + ", ".join(f'"{s}"' for s in structures))
    return structures[structure].from_table(table, where)


def search_case(search: str, case: str | None = None) -> str:
    """The case a search writes: ``case`` checked against the registry, default ``<search>_tuned``."""
    name = f"{search}_tuned" if case is None else case
    entry = resolve_case(name, "--case")
    if entry.search != search:
        fits = [n for n, c in CASES.items() if c.search == search]
        raise ConfigError("--case", name, f"a case the {search} search writes: {', '.join(fits)}")
    return entry.name


@dataclass(frozen=True, eq=False)
class DesignModel:
    """A design model: the arm it is fitted to, the equivalent fit, its linear model and flat output."""

    arm: Any
    fit: Any
    linear: Any
    flat: Any


@dataclass(frozen=True, eq=False)
class DesignContext:
    """What a design reads besides its spec.

    Attributes
    ----------
    arm : ArmSpec
        The arm the controller is for (its sensor period is the default ``dt``).
    theta_ref : numpy.ndarray
        Target absolute tilt angles [rad] (3,), or with ``[sensors] kind = "raw"`` the nine raw
        readings at rest (:func:`takes_raw_readings`).
    u_limit : float or None
        Command limit +- [N m].
    design_model : callable
        ``design_model(fit, tip_mass) -> DesignModel``: the equivalent model of a grey-box spec
        (``fit`` None: the default fit; ``tip_mass`` None: the arm's).
    test_model : callable, optional
        ``test_model(tip_mass=None) -> LinearModel``: the torque-driven test arm's model (the ``lqr``
        reference; with ``tip_mass`` [kg], of the arm carrying it).
    sensor_model : callable, optional
        ``sensor_model(dt, tip_mass=None) -> MeasurementModel or None``: the arm's sensors as linear
        dynamics of ``test_model(tip_mass)`` at controller period ``dt``
        (:class:`flexarm.controllers.lqg_model.MeasurementModel`; None when they read the true angles).
        The ``lqr`` reference, which knows everything, uses it.
    tip_mass_at_rest : callable, optional
        ``tip_mass_at_rest(kind) -> float``: the tip mass [kg] the machine estimates for the arm it
        runs on, at rest before it works (``kind`` ``"holding"``: from its holding command,
        ``"sag"``: from its readings; :func:`flexarm.experiments.load_estimate.tip_mass_at_rest`).
        A design scheduled on the load (:class:`~flexarm.controllers.specs.LQRSpec`'s
        ``load_estimate``) is made for it.
    """

    arm: Any
    theta_ref: Any
    u_limit: float | None
    design_model: Callable[[str | None, float | None], DesignModel]
    test_model: Callable[[], Any] | None = None
    sensor_model: Callable[[float], Any] | None = None
    tip_mass_at_rest: Callable[[str], float] | None = None


def takes_raw_readings(spec: ControllerSpec) -> bool:
    """Whether the design of ``spec`` takes the nine raw readings of ``[sensors] kind = "raw"``
    (specific forces and rates): the sensor-aware LQG on the test arm (:class:`LQRSpec`, its observer
    models them) and no controller; the designs on the flat output or on the equivalent model need
    the three tilts."""
    return isinstance(spec, (FreeSpec, LQRSpec))


def design(spec: ControllerSpec, context: DesignContext):
    """The controller of ``spec`` (None for :class:`~flexarm.controllers.specs.FreeSpec`), with the
    sensor-fault policy of ``context.arm`` (:meth:`~flexarm.controllers.sensor_faults.SensorFaultPolicy.for_arm`)."""
    if not isinstance(spec, ControllerSpec):
        raise ConfigError("spec", type(spec).__name__, "a controller spec (flexarm.controllers.specs)")
    kind = getattr(getattr(context.arm, "sensors", None), "kind", None)
    if kind == "raw" and not takes_raw_readings(spec):
        raise ConfigError("sensors.kind", "raw", f"a tilt kind (ideal, static, dynamic) for {type(spec).__name__}: "
                                                  "only the sensor-aware LQG on the test arm (lqr, lqr_sensed, lqr_tuned) "
                                                  "takes the raw accelerometer and gyro readings")
    controller = spec.design(context)
    if controller is not None and hasattr(controller, "set_fault_policy") and context.arm is not None:
        from .sensor_faults import SensorFaultPolicy

        controller.set_fault_policy(SensorFaultPolicy.for_arm(context.arm))
    return controller
