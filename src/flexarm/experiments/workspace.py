"""One workspace per arm: everything built for it, each piece built once, and passed explicitly.

A :class:`Workspace` holds an arm and a gains file and builds, the first time they are asked for:

- the design models (the equivalent fit and its flat output; per ``design_fit`` and
  ``design_tip_mass``, the default ones first);
- the test arms (the linearised Hermite arm, torque-driven and motor-locked), built with the
  impact's force position, and the tip-load arm of :func:`flexarm.plant.tip_load`;
- the impact of the experiment, sized for the arm file's tip swing on the motor-locked arm (or with
  its ``peak_force``);
- the plants discretised for the loop (per root, sample period and actuator lag) and for the loop
  analysis (per sample period);
- the designs of the registry's cases (:mod:`flexarm.controllers.registry`), per spec and target.

Every piece is immutable once built (the controllers are reset by each run), and nothing is cached
outside a workspace: two workspaces share nothing.  What is built is owned here; what uses it takes
the workspace (or the piece) as an argument.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np

from ..arm import ArmSpec
from ..controllers.gains_file import GainsFile, load_gains
from ..controllers.registry import CASES, DesignContext, DesignModel, builtin_spec, design, resolve_case
from ..controllers.specs import ControllerSpec
from ..errors import ConfigError

__all__ = ["Workspace", "REFERENCES", "experiment_impact", "as_workspace", "case_spec"]

log = logging.getLogger(__name__)

#: The controllers' targets: the test arm's readings at rest, or the paper's one elevation.
REFERENCES = ("static", "uniform")


def experiment_impact(arm: ArmSpec, locked, peak_force: float | None = None):
    """The arm file's impact at ``t = 0``: ``peak_force`` [N] if given (or in the file), else sized
    for the file's ``tip_swing_deg`` on the motor-locked test arm ``locked``."""
    from ..plant import impact_from_arm, size_impact

    impact = impact_from_arm(arm, peak_force)
    if peak_force is None and arm.impact.peak_force is None:
        impact = size_impact(locked, impact, arm.impact.tip_swing)
    return impact


@dataclass(frozen=True, eq=False)
class Workspace:
    """What is built for one arm (module text).

    Parameters
    ----------
    arm : ArmSpec
    gains : GainsFile, str, Path or None
        The gains file of the tuned cases (None: the packaged one, for an arm driven by an electric
        or hydraulic cylinder the one packaged for its type, :func:`flexarm.controllers.gains_file.drive_gains_path`;
        a path is loaded here).
    peak_force : float, optional
        The impact's peak force [N] (default: the file's, else sized for its tip swing).
    """

    arm: ArmSpec
    gains: GainsFile | str | Path | None = None
    peak_force: float | None = None
    _built: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self):
        if not isinstance(self.arm, ArmSpec):
            raise ConfigError("arm", type(self.arm).__name__, "an ArmSpec (flexarm.load_arm)")
        if self.gains is None and self.arm.drive.is_cylinder:   # the designs tuned for the drive's duty
            from ..controllers.gains_file import drive_gains_path

            object.__setattr__(self, "gains", load_gains(drive_gains_path(self.arm.drive.type)))
        if not isinstance(self.gains, GainsFile):
            object.__setattr__(self, "gains", load_gains(self.gains))
        if self.peak_force is not None and not (math.isfinite(self.peak_force) and self.peak_force > 0):
            raise ConfigError("peak_force", self.peak_force, "a finite force > 0 N")

    def _once(self, key, build: Callable):
        if key not in self._built:
            self._built[key] = build()
        return self._built[key]

    # ------------------------------------------------------------------------- design side

    def design_model(self, fit: str | None = None, tip_mass: float | None = None) -> DesignModel:
        """The equivalent model of the arm (with ``tip_mass`` [kg] at the tip, default the arm's) by
        the fit ``fit`` (default :data:`flexarm.equivalent.DEFAULT_METHOD`), and its flat output."""
        from ..equivalent import DEFAULT_METHOD, fit_equivalent
        from ..flatness import flat_output

        fit = DEFAULT_METHOD if fit is None else fit
        tip = None if tip_mass is None or float(tip_mass) == self.arm.tip_mass else float(tip_mass)

        def build():
            from ..plant.drive import drive_design_model

            arm = self.arm if tip is None else self.arm.with_tip_mass(tip)
            eq = fit_equivalent(arm, fit)
            linear = drive_design_model(eq.linear, arm, eq.static.holding_torque)   # eq.linear for a torque
            return DesignModel(arm, eq, linear, flat_output(linear))

        return self._once(("design model", fit, tip), build)

    @property
    def fit(self):
        """The default equivalent fit (:class:`flexarm.equivalent.EquivalentFit`)."""
        return self.design_model().fit

    @property
    def flat(self):
        """The default design model's flat output."""
        return self.design_model().flat

    # ------------------------------------------------------------------------- test side

    @property
    def impact_position(self) -> float:
        """Where the impact hits the beam: arc length from O' [m]."""
        return self.arm.impact.position_fraction * self.arm.beam.length

    def test_arm(self, root: str = "torque"):
        """The linearised test arm (``"torque"`` or ``"locked"``) with the impact's force position.

        With a cylinder drive or a rocking chassis (:func:`flexarm.plant.drive.drive_test_arm`),
        ``"torque"`` is the arm driven by its drive (root ``"drive"`` for an electric cylinder) and
        ``"locked"`` the arm with the drive held still."""
        from ..plant import build_linearised_arm
        from ..plant.drive import drive_test_arm, needs_drive_plant

        def build():
            if not needs_drive_plant(self.arm):
                return build_linearised_arm(self.arm, root, force_position=self.impact_position)
            base = self._once(("test arm", "base"), lambda: build_linearised_arm(
                self.arm, "torque", force_position=self.impact_position))
            return drive_test_arm(base, nut_locked=root == "locked")

        return self._once(("test arm", root), build)

    @property
    def command_limit(self) -> float:
        """The controllers' command limit: the actuator's torque limit [N m], or 1 (the duty) for
        an electric cylinder."""
        return 1.0 if self.arm.drive.is_cylinder else float(self.arm.actuator.torque_limit)

    @property
    def impact(self):
        """The experiment's impact (:func:`experiment_impact`), sized on the motor-locked test arm with
        the ``"modal"`` damping whatever the file's ``[damping] model`` (so that the damping models
        differ in their damping only, :func:`flexarm.plant.build.free_decay_impact`)."""
        def build():
            from ..plant.build import modal_arm

            locked = (self.test_arm("locked") if self.arm.damping_model == "modal" else
                      type(self)(modal_arm(self.arm), self.gains).test_arm("locked"))
            return experiment_impact(self.arm, locked, self.peak_force)

        return self._once("impact", build)

    @property
    def damping(self):
        """The beam damping of the arm file, on both plants (:func:`flexarm.plant.build.arm_damping`)."""
        from ..plant.build import arm_damping

        return self._once("damping", lambda: arm_damping(self.arm))

    def tip_load(self, mass: float):
        """The static tip load of an unknown ``mass`` [kg] (:func:`flexarm.plant.tip_load`)."""
        from ..plant import tip_load

        return self._once(("tip load", float(mass)), lambda: tip_load(self.arm, float(mass)))

    def discrete(self, root: str, dt: float, lag: float = 0.0, sensors=None):
        """The test arm discretised for the loop (:func:`flexarm.sim.discretise`), with the
        dynamics of ``sensors`` (default: the arm file's; one plant per sensor dynamics)."""
        from ..plant import sensors_from_arm
        from ..sim import discretise

        sensors = sensors_from_arm(self.arm) if sensors is None else sensors
        return self._once(("discrete", root, float(dt), float(lag), sensors.dynamics),
                          lambda: discretise(self.test_arm(root), float(dt), float(lag), sensors))

    def sampled(self, dt: float, root: str = "torque"):
        """The test arm's linear model sampled for loop analysis (:func:`flexarm.controllers.sample_plant`)."""
        from ..controllers import sample_plant

        return self._once(("sampled", root, float(dt)), lambda: sample_plant(self.test_arm(root).linear, float(dt)))

    # ------------------------------------------------------------------------- designs

    def readings_at_rest(self) -> np.ndarray:
        """What the arm file's sensors read with the arm hanging at rest [rad] (3,): the test arm's
        static angles for ideal sensors; with inertial ones also their misalignment and each gyro
        fusion's bias offset (:meth:`flexarm.plant.sensors.SensorDynamics.reading_at_rest`), which a
        machine's controller, tared at rest, takes as its target; with ``kind = "raw"`` the nine raw
        readings at rest (specific forces [m/s^2] and rates [rad/s])."""
        from ..plant import sensors_from_arm
        from ..plant.sensors import sensor_dynamics

        def build():
            dyn = sensor_dynamics(self.test_arm("torque"), sensors_from_arm(self.arm))
            out = np.array(self.test_arm("torque").static_angles) if dyn is None else dyn.reading_at_rest()
            out.setflags(write=False)
            return out

        return np.array(self._once("readings at rest", build))

    def theta_ref(self, reference="static") -> np.ndarray:
        """Target readings [rad] (3,): ``"static"`` = the sensors' readings at rest (the arm is held
        where it hangs, :meth:`readings_at_rest`), ``"uniform"`` = the paper's one elevation for all
        three, or the angles."""
        if isinstance(reference, str):
            if reference == "static":
                return self.readings_at_rest()
            if reference == "uniform":
                if self.arm.sensors.kind == "raw":
                    raise ConfigError("reference", reference,
                                      '"static" with [sensors] kind = "raw" (its readings are specific forces and rates)')
                return np.full(3, self.arm.elevation)
            raise ConfigError("reference", reference, 'one of "static", "uniform" (or three angles)')
        ref = np.asarray(reference, dtype=float).reshape(-1)
        if self.arm.sensors.kind == "raw":     # the nine raw readings' targets [m/s^2, rad/s]
            if ref.shape != (9,) or not np.all(np.isfinite(ref)):
                raise ConfigError("reference", reference, 'nine finite target readings ([sensors] kind = "raw")')
            return ref
        if ref.shape != (3,) or not np.all(np.isfinite(ref)):
            raise ConfigError("reference", reference, "three finite target angles [rad]")
        return ref

    def context(self, reference="static", plant: "Workspace | None" = None) -> DesignContext:
        """The :class:`~flexarm.controllers.registry.DesignContext` of this arm aimed at ``reference``;
        its load estimate at rest (``tip_mass_at_rest``) is of ``plant``'s arm (default: this one's,
        whose own tip mass it is), :func:`flexarm.experiments.load_estimate.tip_mass_at_rest`."""
        from .load_estimate import tip_mass_at_rest

        plant = self if plant is None else plant
        return DesignContext(self.arm, self.theta_ref(reference), self.command_limit,
                             self.design_model, self.test_model, self.measurement_model,
                             lambda kind: tip_mass_at_rest(self, plant, kind))

    def carrying(self, tip_mass: float | None) -> "Workspace":
        """The workspace of this arm with ``tip_mass`` [kg] at its tip (None or the arm's own: this one)."""
        if tip_mass is None or float(tip_mass) == self.arm.tip_mass:
            return self
        return self._once(("carrying", float(tip_mass)),
                          lambda: Workspace(self.arm.with_tip_mass(float(tip_mass)), self.gains))

    def at_elevation(self, elevation: float) -> "Workspace":
        """The workspace of this arm at ``elevation`` [rad] (its own: this one)."""
        if float(elevation) == self.arm.elevation:
            return self
        return self._once(("at elevation", float(elevation)),
                          lambda: Workspace(replace(self.arm, elevation=float(elevation)), self.gains))

    def test_model(self, tip_mass: float | None = None):
        """The torque-driven test arm's linear model (with ``tip_mass`` [kg]: of the arm carrying it)."""
        return self.carrying(tip_mass).test_arm("torque").linear

    def measurement_model(self, dt: float, tip_mass: float | None = None):
        """The arm file's sensors as linear dynamics of the torque-driven test arm's model, for a
        controller of period ``dt`` [s] (:class:`~flexarm.controllers.lqg_model.MeasurementModel`; None
        when they read the true angles); with ``tip_mass`` [kg], of the arm carrying it."""
        from ..plant import sensors_from_arm
        from ..plant.sensors import sensor_dynamics

        if tip_mass is not None and float(tip_mass) != self.arm.tip_mass:
            return self.carrying(tip_mass).measurement_model(dt)

        def build():
            sensors = sensors_from_arm(self.arm)
            dyn = sensor_dynamics(self.test_arm("torque"), sensors)
            if dyn is None:
                return None
            from ..controllers.lqg_model import MeasurementModel

            io = dyn.inertial
            delay = sensors.delay_samples(dt) + (sensors.hold_samples(dt) - 1) // 2
            A, B, C = dyn.linear_reading()
            if sensors.kind != "raw":
                return MeasurementModel(A, B, C, io.C, io.D[:, 0], io.D[:, 1], delay)
            from ..controllers.lqg_model import modes_seen

            # raw readings: each one's noise in proportion (a tilt error sigma_y is g sigma_y of specific
            # force, the gyro's in the densities' ratio); the observer drives them with its own
            # accelerations (io's split rows) and keeps every mode the accelerometers see
            g = float(self.arm.gravity)
            ratio = sensors.gyro_noise / sensors.accel_noise if sensors.accel_noise > 0.0 else 1.0
            scale = np.tile([g, g, g * ratio], 3)
            return MeasurementModel(A, B, C, io.C, io.D[:, 0], io.D[:, 1], delay, scale, io.acceleration_rows,
                                    io.kinematic_rows, modes_seen(self.test_arm("torque").linear, sensors.filter_hz))

        return self._once(("measurement model", float(dt)), build)

    def cases(self, any_sensors: bool = False) -> tuple[str, ...]:
        """The cases that can run here: those with a built-in spec, and those the gains file has (with
        ``[sensors] kind = "raw"`` only those whose design takes its readings,
        :func:`~flexarm.controllers.registry.takes_raw_readings`, unless ``any_sensors``)."""
        names = tuple(n for n, c in CASES.items() if c.builtin is not None or n in self.gains.specs)
        if self.arm.sensors.kind == "raw" and not any_sensors:
            from ..controllers.registry import takes_raw_readings

            names = tuple(n for n in names if takes_raw_readings(self.spec(n), self.arm))
        return names

    def spec(self, case: str) -> ControllerSpec:
        """The spec of ``case``: the gains file's table, else the registry's built-in spec."""
        name = resolve_case(case).name
        spec = self.gains.spec(name)
        if spec is None:
            spec = builtin_spec(name)
        if spec is None:
            search = CASES[name].search
            raise ConfigError("case", name, f"a gains file with an [{name}] table (flexarm tune --controller {search} "
                                            f"--out DIR writes one; this file is {self.gains.source})")
        return spec

    def controller(self, spec: ControllerSpec | str, reference="static", plant: "Workspace | None" = None):
        """The designed controller of ``spec`` (or of a case name), aimed at ``reference``; a design
        scheduled on the load is made for the tip mass ``plant``'s arm shows at rest (default: this one)."""
        spec = self.spec(spec) if isinstance(spec, str) else spec
        key = reference if isinstance(reference, str) else tuple(float(a) for a in np.reshape(reference, -1))
        plant = None if plant is self else plant
        return self._once(("controller", spec, key, plant), lambda: design(spec, self.context(reference, plant)))


def as_workspace(arm, gains=None) -> Workspace:
    """``arm`` itself when it is a :class:`Workspace` (then ``gains`` must be None: it has its own),
    else a new workspace of the :class:`~flexarm.arm.ArmSpec` ``arm`` with ``gains``."""
    if isinstance(arm, Workspace):
        if gains is not None:
            raise ConfigError("gains", gains, "None with a Workspace (the workspace has its gains file)")
        return arm
    return Workspace(arm, gains)


def case_spec(ws: Workspace, case, dt: float | None = None) -> tuple[ControllerSpec, str]:
    """The spec of ``case`` (a case name of ``ws``, or a spec) with the sample period ``dt`` [s] if
    given, and the run's label (the name, or the spec's type)."""
    if isinstance(case, ControllerSpec):
        spec, name = case, type(case).__name__
    elif isinstance(case, str):
        spec, name = ws.spec(case), case
    else:
        raise ConfigError("case", case, "a case name or a controller spec")
    return (spec if dt is None else spec.replace(dt=dt)), name
