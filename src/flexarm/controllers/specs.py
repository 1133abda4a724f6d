"""Controller specs: one frozen dataclass per design, its parameters typed and checked once.

(Over 400 lines on purpose: every design's spec and their common base sit together, so that adding a
controller is one class here and one registry entry; most of the lines are the typed fields.)

A spec is everything a design needs besides the arm: its gains or weights (SI), its sample period
``dt`` [s] (None: the arm's sensor period) and, for the grey-box designs, which equivalent model it
is designed on (``design_fit``, ``design_tip_mass``).  Every field carries a :class:`Param` (type,
range, unit), so that a gains-file table, a command-line option and a spec built in Python are
checked by the same rule; a spec that exists is valid.

- :class:`FreeSpec`: no controller, the motor locked (the cylinder as a spring and damper);
- :class:`FlatADRCSpec`: the ADRC on the flat output, chain order 2 (the paper's), 4 or 6, with the
  optional mode-2 damper (:mod:`flexarm.controllers.damper`);
- :class:`ModelADRCSpec`: the model-based ADRC (:mod:`flexarm.controllers.model_adrc`);
- :class:`PIDSpec`: PID on the flat output;
- :class:`LQGSpec`: LQG from the three angles on the equivalent model, with integral action on the
  flat output when ``q_int > 0``;
- :class:`LQRSpec`: the reference, LQG on the test arm's own model (full knowledge).

``spec.design(context)`` designs the controller (:class:`~flexarm.controllers.registry.DesignContext`
gives the design model, the target angles and the command limit); ``Spec.from_table(table)`` and
``spec.to_table()`` read and write its gains-file table.  This module imports no numerical code
at import time (the command line lists the cases without loading numpy).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass, field
from typing import Any, Callable, ClassVar

from ..errors import ConfigError

__all__ = ["Param", "ControllerSpec", "GreyBoxSpec", "FreeSpec", "FlatADRCSpec", "ModelADRCSpec", "PIDSpec", "LQGSpec",
           "LQRSpec", "SPEC_TYPES"]


@dataclass(frozen=True)
class Param:
    """The rule of one spec field: its type, its admissible values and its unit.

    Attributes
    ----------
    kind : type
        ``float``, ``int`` or ``str``.
    unit : str
        SI unit as printed (``""``: dimensionless).
    low, high : float or None
        Bounds (None: unbounded).
    low_open : bool
        ``low`` itself excluded.
    choices : tuple or callable, optional
        The admissible values (a callable returns them, imported only when a value is checked).
    noun : str
        What a value is, in the message (``"number"``, ``"gain"``, ``"sample period"``, ...).
    doc : str
        One line for the documentation and ``--help``.
    group : str
        The design keywords the field is one of (``"adrc"``, ``"damper"``, ``"lqg"``; ``""``: none):
        :meth:`ControllerSpec.group` gives a design those that are set, so the spec is the one list
        of which keys a design takes.
    """

    kind: type = float
    unit: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple | Callable[[], tuple] | None = None
    noun: str = "number"
    doc: str = ""
    group: str = ""

    def allowed(self) -> tuple | None:
        return self.choices() if callable(self.choices) else self.choices

    def expected(self) -> str:
        """What a valid value is, as the error message says it."""
        choices = self.allowed()
        if choices is not None:
            return "one of " + ", ".join(f'"{c}"' if isinstance(c, str) else str(c) for c in choices)
        if self.kind is str:
            return "a string"
        what = "a whole number" if self.kind is int else f"a finite {self.noun}"
        unit = f" {self.unit}" if self.unit else ""
        if self.low is not None and self.high is not None:
            return f"{what} in {'(' if self.low_open else '['}{self.low:g}, {self.high:g}]{unit}"
        if self.low is not None:
            return f"{what} {'>' if self.low_open else '>='} {self.low:g}{unit}"
        return what + unit

    def check(self, name: str, value: Any) -> Any:
        """``value`` typed (a whole float is an int, an int is a float), or :class:`ConfigError`."""
        if self.kind is str:
            ok = isinstance(value, str)
        elif isinstance(value, bool) or not isinstance(value, (int, float)):
            ok = False
        elif self.kind is int:
            ok = math.isfinite(value) and float(value).is_integer()
            value = int(value) if ok else value
        else:
            value = float(value)
            ok = math.isfinite(value)
        choices = self.allowed()
        if ok and choices is not None:
            ok = value in choices
        if ok and self.low is not None:
            ok = value > self.low if self.low_open else value >= self.low
        if ok and self.high is not None:
            ok = value <= self.high
        if not ok:
            raise ConfigError(name, value, self.expected())
        return value


def _param(default: Any = dataclasses.MISSING, **rule) -> Any:
    """A dataclass field with its :class:`Param` (no default: the field is required)."""
    return field(default=default, metadata={"param": Param(**rule)})


def _fits() -> tuple:
    from ..equivalent import METHODS

    return tuple(METHODS)


def _orders() -> tuple:
    from .eso import ESO_ORDERS

    return tuple(ESO_ORDERS)


def _known_terms() -> tuple:
    from .adrc import KNOWN_TERMS

    return tuple(KNOWN_TERMS)


def _closest(key: str, known) -> str:
    close = difflib.get_close_matches(key, list(known), n=1, cutoff=0.5)
    return f"; did you mean {close[0]}?" if close else ""


@dataclass(frozen=True, kw_only=True)
class ControllerSpec:
    """What every spec has: a sample period, a check of every field, a table, a design.

    Subclasses set :attr:`ROOT` (``"torque"``, or ``"locked"`` for the motor-locked run) and
    implement :meth:`design`.
    """

    ROOT: ClassVar[str] = "torque"
    #: The value of the table's ``structure`` key that selects this spec within its family (None: no key).
    STRUCTURE: ClassVar[str | None] = None

    dt: float | None = _param(None, unit="s", low=1e-5, high=0.1, noun="sample period",
                              doc="controller sample period (default: the arm's sensor period)")

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is not None:
                object.__setattr__(self, f.name, f.metadata["param"].check(f.name, value))
        self._check()

    def _check(self) -> None:
        """Rules between fields (subclasses)."""

    @classmethod
    def params(cls) -> dict[str, Param]:
        """``{field: Param}`` in field order."""
        return {f.name: f.metadata["param"] for f in dataclasses.fields(cls)}

    @classmethod
    def required(cls) -> tuple[str, ...]:
        """The fields without a default."""
        return tuple(f.name for f in dataclasses.fields(cls)
                     if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING)

    @classmethod
    def from_table(cls, table: dict, where: Callable[[str], str] = lambda key: key or "table") -> "ControllerSpec":
        """The spec of a gains-file table (``structure`` and a ``result`` sub-table are skipped).

        ``where(key)`` names a key in the error messages (for example ``"file.toml:[pid_tuned].kp"``).
        Unknown keys are refused and the closest known key is named.
        """
        if not isinstance(table, dict):
            raise ConfigError(where(""), table, "a table of parameters")
        known = cls.params()
        values = {}
        for key, value in table.items():
            if key in ("result", "structure"):
                continue
            if key not in known:
                raise ConfigError(where(key), value, f"one of the keys {', '.join(known)} (unknown key"
                                                     f"{_closest(key, known)})")
            values[key] = value
        for key in cls.required():
            if key not in values:
                raise ConfigError(where(key), None, f"a value ({known[key].doc}; the key is missing)")
        try:
            return cls(**values)
        except ConfigError as exc:
            raise ConfigError(where(exc.field), exc.value, exc.expected) from None

    def to_table(self) -> dict:
        """The gains-file table: ``structure`` (where it selects the spec) and every field that is set."""
        out: dict[str, Any] = {} if self.STRUCTURE is None else {"structure": self.STRUCTURE}
        out.update({f.name: getattr(self, f.name) for f in dataclasses.fields(self) if getattr(self, f.name) is not None})
        return out

    def group(self, name: str) -> dict[str, Any]:
        """``{field: value}`` of the fields of group ``name`` (:attr:`Param.group`) that are set."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.metadata["param"].group == name and getattr(self, f.name) is not None}

    def replace(self, **changes) -> "ControllerSpec":
        """A copy with ``changes`` (checked like any spec)."""
        return dataclasses.replace(self, **changes)

    def sample_period(self, context) -> float:
        """``dt``, else the arm's sensor period [s]."""
        return context.arm.sensors.dt if self.dt is None else self.dt

    def design(self, context):
        """The controller of this spec (see :func:`flexarm.controllers.registry.design`)."""
        raise NotImplementedError


@dataclass(frozen=True, kw_only=True)
class FreeSpec(ControllerSpec):
    """No controller: the motor locked, the cylinder a spring and damper (the paper's free decay)."""

    ROOT: ClassVar[str] = "locked"

    def design(self, context):
        return None


@dataclass(frozen=True, kw_only=True)
class GreyBoxSpec(ControllerSpec):
    """A design on the arm's equivalent three-rod model (never on the test arm)."""

    design_fit: str | None = _param(None, kind=str, choices=_fits,
                                    doc="equivalent fit of the design model (default: the default fit)")
    design_tip_mass: float | None = _param(None, unit="kg", low=0.0,
                                           doc="tip mass of the arm the design model is fitted to (default: the arm's)")

    def model(self, context):
        """The design model (:class:`~flexarm.controllers.registry.DesignModel`) of this spec."""
        return context.design_model(self.design_fit, self.design_tip_mass)


_ZETA = dict(low=0.0, high=1.0, low_open=True, noun="damping ratio")


@dataclass(frozen=True, kw_only=True)
class FlatADRCSpec(GreyBoxSpec):
    """The grey-box ADRC on the flat output (:func:`flexarm.controllers.design_adrc`), with the
    mode-2 damper (:func:`flexarm.controllers.design_mode_damper`) when ``damper_gain`` is set.
    On an arm luffed by a cylinder, order 2 carries the design model's damping as a known term
    (:func:`flexarm.controllers.adrc.reduced_damping`: the drive's speed-load line at O)."""

    STRUCTURE: ClassVar[str | None] = None

    omega_o: float = _param(unit="rad/s", low=0.0, low_open=True, noun="gain", doc="observer bandwidth")
    omega_c: float = _param(unit="rad/s", low=0.0, low_open=True, noun="gain", doc="controller bandwidth")
    order: int | None = _param(None, kind=int, choices=_orders, group="adrc",
                               doc="chain order (2 = the paper's; default 2)")
    known: str | None = _param(None, kind=str, choices=_known_terms, group="adrc",
                               doc="the observer's known term on F from the measured F or its estimate")
    flex_zeta: float | None = _param(None, **_ZETA, group="adrc", doc="order 4/6: flexible-mode damping of the law")
    observer_flex_zeta: float | None = _param(None, **_ZETA, group="adrc",
                                              doc="order 4/6: flexible-mode damping of the observer")
    damper_gain: float | None = _param(None, unit="N m/rad", noun="gain", group="damper",
                                       doc="mode-2 damper gain (0 or unset: none)")
    damper_phase: float | None = _param(None, unit="rad", group="damper",
                                        doc="mode-2 damper phase at its frequency (default 0)")
    damper_zeta: float | None = _param(None, **_ZETA, group="damper", doc="mode-2 damper filter damping (default 0.2)")

    def _check(self) -> None:
        for key in ("flex_zeta", "observer_flex_zeta"):
            if getattr(self, key) is not None and (self.order or 2) == 2:
                raise ConfigError(key, getattr(self, key), "no value with order 2 (order 2 has no flexible mode)")

    def damper(self) -> dict[str, float] | None:
        """The mode-2 damper's keywords of :func:`flexarm.controllers.design_mode_damper` (``gain``, and
        ``phase``, ``zeta`` when set); None without a gain (or with gain 0)."""
        if not self.damper_gain:
            return None
        return {name.removeprefix("damper_"): value for name, value in self.group("damper").items()}

    def design(self, context):
        from dataclasses import replace as _replace

        from .adrc import ADRCOptions, design_adrc, reduced_damping
        from .damper import design_mode_damper

        dm = self.model(context)
        options = ADRCOptions(**self.group("adrc"))
        if getattr(dm.arm.drive, "is_cylinder", False) and options.order == 2:
            # a cylinder's design model is mostly damping (its speed-load line at O): a known term
            options = _replace(options, damping=reduced_damping(dm.linear, dm.flat))
        adrc = design_adrc(dm.flat, self.omega_o, self.omega_c, self.sample_period(context), u_limit=context.u_limit,
                           theta_ref=context.theta_ref, options=options)
        damper = self.damper()
        return adrc if damper is None else design_mode_damper(adrc, dm.arm, **damper)


_R = dict(low=0.0, low_open=True, unit="1/(N m)^2", group="lqg", doc="LQR weight on the command")
_Q_RATE = dict(low=0.0, unit="1/(rad/s)^2", group="lqg", doc="LQR weight on the tip-angle rate")
_SIGMA_W = dict(low=0.0, low_open=True, unit="N m", group="lqg", doc="Kalman: input noise")
_SIGMA_Y = dict(low=0.0, low_open=True, unit="rad", group="lqg", doc="Kalman: angle noise")


@dataclass(frozen=True, kw_only=True)
class ModelADRCSpec(GreyBoxSpec):
    """The model-based ADRC (:func:`flexarm.controllers.design_model_adrc`): an extended state
    observer on the whole equivalent model, fed the three angles; a table says ``structure = "model"``."""

    STRUCTURE: ClassVar[str | None] = "model"

    sigma_d: float = _param(low=0.0, low_open=True, unit="N m/sqrt(s)", group="lqg",
                            doc="intensity of the extended state (the total disturbance at the input)")
    r: float | None = _param(None, **_R)
    q_rate: float | None = _param(None, **_Q_RATE)
    sigma_w: float | None = _param(None, **_SIGMA_W)
    sigma_y: float | None = _param(None, **_SIGMA_Y)

    def design(self, context):
        from .model_adrc import design_model_adrc

        dm, dt = self.model(context), self.sample_period(context)
        return design_model_adrc(dm.linear, self.to_table(), dt, u_limit=context.u_limit,
                                 theta_ref=context.theta_ref, sensors=raw_sensors_on_design_model(context, dm, dt))


@dataclass(frozen=True, kw_only=True)
class PIDSpec(GreyBoxSpec):
    """PID on the flat output (:func:`flexarm.controllers.design_pid`)."""


    kp: float = _param(low=0.0, unit="N m/rad", noun="gain", doc="proportional gain on F")
    ki: float = _param(low=0.0, unit="N m/(rad s)", noun="gain", doc="integral gain on F")
    kd: float = _param(low=0.0, unit="N m s/rad", noun="gain", doc="derivative gain on F")
    tf: float = _param(low=0.0, low_open=True, unit="s", noun="time constant", doc="derivative filter time constant")

    def design(self, context):
        from .pid import PIDGains, design_pid

        return design_pid(self.model(context).flat, PIDGains(self.kp, self.ki, self.kd, self.tf),
                          self.sample_period(context), u_limit=context.u_limit, theta_ref=context.theta_ref)


@dataclass(frozen=True, kw_only=True)
class _LQGWeightFields:
    """The weights of :class:`flexarm.controllers.lqg.LQGWeights` a table may set (unset: its default)."""

    r: float | None = _param(None, **_R)
    q_rate: float | None = _param(None, **_Q_RATE)
    sigma_w: float | None = _param(None, **_SIGMA_W)
    sigma_f: float | None = _param(None, low=0.0, unit="N", group="lqg", doc="Kalman: disturbance-force noise")
    sigma_y: float | None = _param(None, **_SIGMA_Y)
    modes: int | None = _param(None, kind=int, low=0, group="lqg",
                               doc="modes kept by the controller (0 or unset: the default)")
    sigma_d: float | None = _param(None, low=0.0, unit="N m/sqrt(s)", group="lqg",
                                   doc="input-disturbance state (0: none)")

    def weights(self):
        """:class:`flexarm.controllers.lqg.LQGWeights` of the weights set (:func:`~flexarm.controllers.lqg.lqg_weights`)."""
        from .lqg import lqg_weights

        return lqg_weights(self.group("lqg"))


@dataclass(frozen=True, kw_only=True)
class LQGSpec(_LQGWeightFields, GreyBoxSpec):
    """LQG from the three tilt angles on the equivalent model (:func:`flexarm.controllers.lqg.design_lqg`);
    with ``q_int > 0`` the law also feeds back the integral of the flat output F (LQI)."""


    q_int: float | None = _param(None, low=0.0, unit="1/(rad s)^2", group="lqg",
                                 doc="weight on the integral of F (0: none)")

    def design(self, context):
        from .lqg import design_lqg

        dm = self.model(context)
        dt = self.sample_period(context)
        return design_lqg(dm.linear, dt, self.weights(), u_limit=context.u_limit,
                          theta_ref=context.theta_ref, int_weights=dm.flat.c if self.q_int else None,
                          sensors=raw_sensors_on_design_model(context, dm, dt))


def raw_sensors_on_design_model(context, dm, dt: float):
    """With ``[sensors] kind = "raw"``: the arm's sensors (their filter, latency and noise scale,
    ``context.sensor_model``) driven by the equivalent model's sensor-point outputs
    (:func:`flexarm.equivalent.sensing.point_outputs`, no misalignment: a grey-box design knows
    the datasheet, not the mounting), a :class:`~flexarm.controllers.lqg_model.MeasurementModel`
    of ``dm.linear``; None for the tilt kinds (the designs on the equivalent model take the three
    tilts as angles)."""
    if getattr(getattr(context.arm, "sensors", None), "kind", None) != "raw":
        return None
    if context.sensor_model is None:
        raise ConfigError("sensors.kind", "raw", "a design context with the sensors' model (sensor_model)")
    if dm.linear is not dm.fit.linear:
        raise ConfigError("sensors.kind", "raw", "a tilt kind (ideal, static, dynamic) for a design on the "
                                                  "equivalent model of an arm with a drive (its sensor-point "
                                                  "outputs are of the torque-driven model)")
    import numpy as np

    from ..equivalent.sensing import point_outputs
    from .lqg_model import on_design_model

    fit = dm.fit
    sensors = on_design_model(context.sensor_model(dt), point_outputs(fit.model, fit.static, fit.linear, fit.targets.A2))
    scale = np.array(sensors.scale, dtype=float)
    scale[0::3] *= RAW_ACCEL_DISTRUST
    scale[1::3] *= RAW_ACCEL_DISTRUST
    return dataclasses.replace(sensors, scale=scale)


#: How much noisier than the gyros' the observer on the equivalent model takes the specific forces
#: (their noise scale times this): the three rods explain the accelerations of two flexible modes,
#: the beam's higher modes, which the accelerometers' low-pass still passes, are model error there.
#: Measured on the paper arm with ``lqg_tuned`` at ``sigma_y`` 0.01-0.03 rad: 1 loses the modes at
#: 28-67 Hz (spectral radius 1.002-1.005 on the test arm), 10 keeps them (0.9995).
RAW_ACCEL_DISTRUST = 10.0


@dataclass(frozen=True, kw_only=True)
class LQRSpec(_LQGWeightFields, ControllerSpec):
    """The reference: LQG on the test arm's own model, with the same sensors and limit (full knowledge:
    also of the sensors' dynamics, when they are not ideal, :class:`~flexarm.controllers.lqg_model.MeasurementModel`).
    With ``design_tip_mass`` the model (and its sensors) is the test arm's with that tip mass: one
    controller designed inside the robustness set, for the arm at whatever it carries.  With
    ``load_estimate`` (``"holding"`` or ``"sag"``) the design is scheduled on the load: made for the
    tip mass the machine estimates at rest before it works, from its holding command or its readings
    (``context.tip_mass_at_rest``, :mod:`flexarm.experiments.load_estimate`), at the arm's elevation."""

    design_tip_mass: float | None = _param(None, unit="kg", low=0.0,
                                           doc="tip mass of the test arm the design is made on (default: the arm's)")
    q_root: float | None = _param(None, low=0.0, unit="1/rad^2", group="lqg",
                                  doc="LQR weight on the root angle (the tip angle's is 1; default 0)")
    load_estimate: str | None = _param(None, kind=str, choices=("holding", "sag"),
                                       doc="design on the tip mass estimated at rest from the holding command "
                                           "or the sensors' sag (default: none)")

    def _check(self) -> None:
        if self.load_estimate is not None and self.design_tip_mass is not None:
            raise ConfigError("load_estimate", self.load_estimate,
                              "no value with design_tip_mass (the design is made on one tip mass or on the estimate)")

    def design_mass(self, context) -> float | None:
        """The tip mass [kg] the design is made on: ``design_tip_mass``, the estimate at rest
        (``load_estimate``), or None (the arm's own)."""
        if self.load_estimate is None:
            return self.design_tip_mass
        if context.tip_mass_at_rest is None:
            raise ConfigError("load_estimate", self.load_estimate,
                              "a design context that estimates the load at rest (tip_mass_at_rest)")
        return float(context.tip_mass_at_rest(self.load_estimate))

    def design(self, context):
        from .lqg import design_lqg

        if context.test_model is None:
            raise ConfigError("lqr", "no test arm", "a design context with the test arm's model (test_model)")
        dt = self.sample_period(context)
        m = self.design_mass(context)
        model = context.test_model() if m is None else context.test_model(m)
        sensors = None if context.sensor_model is None else (context.sensor_model(dt) if m is None
                                                             else context.sensor_model(dt, m))
        return design_lqg(model, dt, self.weights(), u_limit=context.u_limit, theta_ref=context.theta_ref,
                          sensors=sensors)


#: Every spec type.
SPEC_TYPES = (FreeSpec, FlatADRCSpec, ModelADRCSpec, PIDSpec, LQGSpec, LQRSpec)
