"""The arm description: a TOML file validated into frozen objects in SI units.

The public file format (see ``data/paper_arm.toml``)::

    [arm]          elevation_deg, gravity
    [root]         length, mass, centroid, inertia
    [beam]         length, youngs_modulus, density, elements
    [beam.section] shape = "rect_tube" (width, height, wall) | "custom" (area, second_moment)
    [tip]          mass
    [damping]      model = "modal" | "kelvin_voigt" | "rayleigh", modal_ratio, coefficient
    [cylinder]     stiffness, damping
    [actuator]     torque_limit, max_torque, lag
    [sensors]      rate, noise_deg, quantisation_deg, delay, seed, kind, output_rate, filter_hz,
                   fusion_time, accel_noise, gyro_noise_deg, gyro_bias_deg, misalignment_deg,
                   accel_gate; injected faults: dropout_rate, dropout_burst, nan_frame_rate, stuck_sensor,
                   stuck_at, stuck_for, faults_from, faults_until
    [impact]       position_fraction, duration, tip_swing_deg, peak_force
    [drive]        type ("torque" | "electric_cylinder"), anchor, attach, stroke, the cylinder's data
    [chassis]      stiffness, damping, inertia (absent: rigid)

Angles are degrees in the file and radians inside (``ArmSpec.elevation``).

Every value is checked twice: its type and range (the schema), then its plausibility for a flexible
arm (:data:`PLAUSIBLE`, ranges in SI), where a value off by a unit factor (mm for m, GPa for Pa, g for
kg, g/cm^3 for kg/m^3, radians for degrees) is named with the likely slip.  A value that matters and
that the file does not give is derived from the arm by a stated rule (:data:`DERIVED_RULES`) and
recorded in ``ArmSpec.assumed``.  Input files are bounded (:data:`MAX_FILE_BYTES`,
:data:`MAX_DEPTH`, :data:`MAX_STRING`); :func:`read_toml` reads any of flexarm's TOML inputs so.
Variants are made with :func:`dataclasses.replace`, e.g.
``replace(arm, elevation=np.radians(45))`` or :meth:`ArmSpec.with_tip_mass`.
"""

from __future__ import annotations

import math
import os
import stat
import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any, Callable

from ..errors import ConfigError

__all__ = [
    "DAMPING_MODELS",
    "Section",
    "RootSpec",
    "BeamSpec",
    "CylinderSpec",
    "ActuatorSpec",
    "SensorSpec",
    "ImpactSpec",
    "DriveSpec",
    "ChassisSpec",
    "DRIVE_TYPES",
    "DRIVE_KEYS",
    "ArmSpec",
    "load_arm",
    "parse_arm",
    "default_arm",
    "default_arm_text",
    "arm_template_text",
    "EXAMPLES",
    "example_arm",
    "example_arm_text",
    "check_drive",
    "rigid_holding_torque",
    "read_toml",
    "parse_toml",
    "holding_torque_estimate",
    "first_frequency_estimate",
    "MAX_FILE_BYTES",
    "MAX_DEPTH",
    "MAX_STRING",
    "MAX_ELEMENTS",
    "ACTUATOR_LIMIT_FRACTION",
]


# ----------------------------------------------------------------------------- parts

#: The beam damping models of ``[damping] model`` (:mod:`flexarm.plant.damping_models`).
DAMPING_MODELS = ("modal", "kelvin_voigt", "rayleigh")


@dataclass(frozen=True)
class Section:
    """Cross-section of the beam.

    Attributes
    ----------
    area : float
        Material area [m^2].
    second_moment : float
        Second moment of area about the bending axis [m^4].
    shape : str
        ``"rect_tube"`` or ``"custom"``.
    width, height, wall : float or None
        Tube dimensions [m] (``rect_tube`` only); ``height`` lies in the bending plane.
    """

    area: float
    second_moment: float
    shape: str = "custom"
    width: float | None = None
    height: float | None = None
    wall: float | None = None

    @classmethod
    def rect_tube(cls, width: float, height: float, wall: float) -> "Section":
        """Hollow rectangular tube; ``height`` [m] lies in the bending plane."""
        wi, hi = width - 2 * wall, height - 2 * wall
        area = width * height - wi * hi
        second_moment = (width * height**3 - wi * hi**3) / 12.0
        return cls(area, second_moment, "rect_tube", width, height, wall)


@dataclass(frozen=True)
class RootSpec:
    """Rigid root segment O-O' (rod 1 of the equivalent model).

    Attributes
    ----------
    length : float
        O to O' [m].
    mass : float
        [kg].
    centroid : float
        Distance of the centre of mass from O [m].
    inertia : float
        Moment of inertia about the centre of mass [kg m^2].
    """

    length: float
    mass: float
    centroid: float
    inertia: float


@dataclass(frozen=True)
class BeamSpec:
    """The cantilever above O'.

    Attributes
    ----------
    length : float
        [m].
    youngs_modulus : float
        [Pa].
    density : float
        [kg/m^3].
    section : Section
    elements : int
        Number of Hermite finite elements.
    """

    length: float
    youngs_modulus: float
    density: float
    section: Section
    elements: int = 20

    @property
    def EI(self) -> float:
        """Bending stiffness [N m^2]."""
        return self.youngs_modulus * self.section.second_moment

    @property
    def rhoA(self) -> float:
        """Mass per unit length [kg/m]."""
        return self.density * self.section.area

    @property
    def mass(self) -> float:
        """Beam mass [kg]."""
        return self.rhoA * self.length


@dataclass(frozen=True)
class CylinderSpec:
    """The luffing drive with its motor locked, modelled as a torsional spring at O.

    Attributes
    ----------
    stiffness : float
        [N m/rad].
    damping : float
        [N m s/rad].
    """

    stiffness: float
    damping: float


@dataclass(frozen=True)
class ActuatorSpec:
    """Torque actuator at O.

    Attributes
    ----------
    torque_limit : float
        Limit of the torque increment about the static holding torque, +- [N m].
    lag : float
        First-order time constant of the torque response [s]; 0 is ideal.
    """

    torque_limit: float
    lag: float = 0.0


@dataclass(frozen=True)
class SensorSpec:
    """The three tilt sensors (rod 1, point A2, tip) and the controller's sampling.

    Attributes
    ----------
    rate : float
        Sample rate of sensors and controller [Hz].
    noise : float
        Standard deviation of white measurement noise [rad].
    quantisation : float
        Resolution [rad]; 0 is none.
    delay : float
        Transport delay [s].
    seed : int
        Seed of the noise generator.
    kind : str
        What the sensors measure: ``"ideal"`` (the true angle), ``"static"`` (accelerometer-only
        tilt) or ``"dynamic"`` (accelerometer and gyro fused on board); see
        :mod:`flexarm.plant.sensors`.  The values below left None take the kind's preset.
    output_rate : float or None
        The sensors' own output rate [Hz] (None: ``rate``).
    filter_hz : float or None
        Internal low-pass cutoff of the accelerometer and gyro [Hz].
    fusion_time : float or None
        Complementary-filter crossover time constant [s] (``dynamic``).
    accel_noise : float or None
        Accelerometer noise density [(m/s^2)/sqrt(Hz)].
    gyro_noise : float or None
        Gyro noise density [(rad/s)/sqrt(Hz)].
    gyro_bias : float or None
        Standard deviation of each gyro's constant bias [rad/s].
    misalignment : float
        Mounting misalignment of the sensor frames [rad].
    accel_gate : float or None
        Acceleration rejection of the fusion, a fraction of g (0: off).
    dropout_rate, dropout_burst, nan_frame_rate, stuck_sensor, stuck_at, stuck_for, faults_from, faults_until
        Sensor faults injected in simulations (:mod:`flexarm.plant.sensor_faults`): dropouts per
        second per sensor [1/s] and their length [s], whole NaN frames per second [1/s], a stuck
        sensor (1 rod 1, 2 A2, 3 tip; 0 none) from ``stuck_at`` [s] for ``stuck_for`` [s] (0: to
        the end), the window of the random faults [s] (``faults_until = 0``: to the end).
    """

    rate: float = 1000.0
    noise: float = 0.0
    quantisation: float = 0.0
    delay: float = 0.0
    seed: int = 0
    kind: str = "ideal"
    output_rate: float | None = None
    filter_hz: float | None = None
    fusion_time: float | None = None
    accel_noise: float | None = None
    gyro_noise: float | None = None
    gyro_bias: float | None = None
    misalignment: float = 0.0
    accel_gate: float | None = None
    dropout_rate: float = 0.0
    dropout_burst: float = 0.0
    nan_frame_rate: float = 0.0
    stuck_sensor: int = 0
    stuck_at: float = 0.0
    stuck_for: float = 0.0
    faults_from: float = 0.0
    faults_until: float = 0.0

    @property
    def dt(self) -> float:
        """Sample period [s]."""
        return 1.0 / self.rate


@dataclass(frozen=True)
class ImpactSpec:
    """The impact: a half-sine force normal to the beam.

    Attributes
    ----------
    position_fraction : float
        Point of application as a fraction of the beam length from O'.
    duration : float
        Length of the half sine [s].
    tip_swing : float
        Tip swing [rad] the force is sized for, with the motor locked (used when
        ``peak_force`` is None; ``tip_swing_deg`` in the file).
    peak_force : float or None
        Peak force [N]; None sizes it from ``tip_swing``.
    """

    position_fraction: float = 0.5
    duration: float = 0.02
    tip_swing: float = math.radians(9.0)
    peak_force: float | None = None


#: The drives of ``[drive] type``: today's ideal torque at O, a lead-screw electric cylinder, or a
#: hydraulic cylinder on a proportional valve.
DRIVE_TYPES = ("torque", "electric_cylinder", "hydraulic_cylinder")
#: The keys of each cylinder type besides the geometry (``anchor``, ``attach``, ``stroke``) and the
#: mounts (``axial_stiffness``, ``axial_damping``).
DRIVE_KEYS = {
    "electric_cylinder": ("no_load_speed", "stall_force", "efficiency", "lead", "rotor_inertia", "voltage",
                          "stall_current", "rated_force", "duty_rating"),
    "hydraulic_cylinder": ("piston_area", "supply_pressure", "tank_pressure", "flow_gain", "valve_time_constant",
                           "deadband", "bulk_modulus", "dead_volume", "leakage"),
}


@dataclass(frozen=True)
class DriveSpec:
    """The luffing drive: an ideal torque at O (``type = "torque"``) or an electric cylinder.

    The cylinder is a pin-to-pin strut from the chassis ``anchor`` to a point on rod 1 at
    ``attach`` from O.  Its length and moment arm follow from the elevation of rod 1 relative to
    the chassis (:meth:`length`, :meth:`moment_arm`; law of cosines).  The electric cylinder is a
    DC motor driving a lead screw: at duty ``d`` in [-1, 1] it extends at
    ``no_load_speed * (d - F / stall_force)`` against a load ``F`` (its torque-speed line), the
    screw's friction is a Coulomb force ``(1/efficiency - 1) |F|`` (so that the load cannot drive
    it back when ``efficiency < 0.5``: self-locking), the rotor and screw inertia reflect to the
    nut as ``rotor_inertia (2 pi / lead)^2`` and the screw, mounts and chassis points are one
    axial spring and damper.

    Attributes
    ----------
    type : str
        One of :data:`DRIVE_TYPES`.
    anchor : tuple of float
        Chassis pin ``(x, y)`` relative to O [m] (x toward the boom, y up).
    attach : float or None
        Distance of the rod pin from O along rod 1 [m] (None: at O', the root's length).
    stroke : tuple of float
        Pin-to-pin length limits ``(shortest, longest)`` [m].
    no_load_speed : float
        Extension speed at full duty without load [m/s].
    stall_force : float
        Thrust at full duty and zero speed, raising (screw losses included) [N].
    efficiency : float
        Forward efficiency of screw and gear [-]; below 0.5 the screw is self-locking.
    lead : float
        Nut travel per motor revolution (gear and spindle) [m].
    rotor_inertia : float
        Rotor, gear and screw inertia referred to the motor shaft [kg m^2].
    axial_stiffness : float
        Screw, mounts and chassis points in series [N/m].
    axial_damping : float
        [N s/m].
    voltage : float
        Supply voltage [V] (the current is reported against ``stall_current``).
    stall_current : float
        Motor current at full duty and zero speed [A].
    rated_force : float or None
        The catalogue's rated thrust [N] for the thermal duty (None: half the stall force).
    duty_rating : float
        The catalogue's thermal duty cycle at rated thrust [-].
    piston_area : float
        Hydraulic: the piston's effective area, the same both ways (a symmetric cylinder) [m^2].
    supply_pressure, tank_pressure : float
        Hydraulic: [Pa].
    flow_gain : float
        Hydraulic: the valve's flow at full opening without load [m^3/s].
    valve_time_constant : float
        Hydraulic: the valve's first-order lag [s] (the flow's, in the model).
    deadband : float
        Hydraulic: the valve's overlap, a fraction of the opening [-].
    bulk_modulus : float
        Hydraulic: the oil's effective bulk modulus (hoses included) [Pa].
    dead_volume : float
        Hydraulic: the oil of each chamber and its line at its end of the stroke [m^3].
    leakage : float
        Hydraulic: the valve's and the piston's flow-pressure coefficient [m^3/(s Pa)].

    The hydraulic cylinder uses the same nut model (:meth:`nut_mass` ...): the nut is the oil's
    displaced volume over the piston area, driven at ``flow_gain / piston_area`` per unit opening
    with the leakage as its damping (``piston_area^2 / leakage``) and the valve's lag as its
    inertia; the oil column (:meth:`oil_stiffness`) is a spring in series with the mounts; the
    flow falls with the load pressure as ``sqrt(1 - sign(x) p_L / (p_s - p_t))`` (the loop's step).
    """

    type: str = "torque"
    anchor: tuple[float, float] = (0.0, 0.0)
    attach: float | None = None
    stroke: tuple[float, float] = (0.0, 0.0)
    no_load_speed: float = 0.05
    stall_force: float = 3000.0
    efficiency: float = 0.3
    lead: float = 0.001
    rotor_inertia: float = 1.0e-5
    axial_stiffness: float = 5.0e6
    axial_damping: float = 2000.0
    voltage: float = 24.0
    stall_current: float = 40.0
    rated_force: float | None = None
    duty_rating: float = 0.2
    piston_area: float = 1.26e-3
    supply_pressure: float = 1.6e7
    tank_pressure: float = 0.0
    flow_gain: float = 1.0e-4
    valve_time_constant: float = 0.01
    deadband: float = 0.02
    bulk_modulus: float = 7.0e8
    dead_volume: float = 1.0e-4
    leakage: float = 2.0e-12

    @property
    def is_cylinder(self) -> bool:
        """True for a cylinder (not the ideal torque)."""
        return self.type != "torque"

    @property
    def self_locking(self) -> bool:
        """True when the load cannot drive the screw back (``efficiency < 0.5``)."""
        return self.efficiency < 0.5

    @property
    def friction_ratio(self) -> float:
        """The screw's Coulomb friction per newton of axial load, ``1/efficiency - 1`` [-]."""
        return 1.0 / self.efficiency - 1.0

    @property
    def motor_stall_force(self) -> float:
        """The motor's stall force at the nut without screw friction, ``stall_force / efficiency`` [N]."""
        return self.stall_force / self.efficiency

    @property
    def reflected_mass(self) -> float:
        """Rotor, gear and screw inertia reflected to the nut, ``J (2 pi / lead)^2`` [kg]."""
        return self.rotor_inertia * (2.0 * math.pi / self.lead) ** 2

    @property
    def hydraulic(self) -> bool:
        return self.type == "hydraulic_cylinder"

    # -- the nut model common to both cylinders (see the class text)

    @property
    def speed(self) -> float:
        """The nut's speed at full command without load [m/s]."""
        return self.flow_gain / self.piston_area if self.hydraulic else self.no_load_speed

    @property
    def nut_damping(self) -> float:
        """The nut's damping: the motor line's ``F_i0 / v0``, or ``A^2 / leakage`` [N s/m]."""
        return self.piston_area ** 2 / self.leakage if self.hydraulic else self.motor_stall_force / self.no_load_speed

    @property
    def command_force(self) -> float:
        """The force on the nut per unit of command [N]: ``F_i0``, or ``nut_damping * speed``."""
        return self.nut_damping * self.speed if self.hydraulic else self.motor_stall_force

    @property
    def nut_mass(self) -> float:
        """The nut's inertia: the reflected rotor, or ``nut_damping * valve_time_constant`` [kg]."""
        return self.nut_damping * self.valve_time_constant if self.hydraulic else self.reflected_mass

    @property
    def nut_friction(self) -> float:
        """The Coulomb friction per newton of load [-] (0 for the hydraulic cylinder)."""
        return 0.0 if self.hydraulic else self.friction_ratio

    @property
    def force_limit(self) -> float:
        """The thrust at full command and zero speed [N]: the stall force, or ``(p_s - p_t) A``."""
        if self.hydraulic:
            return (self.supply_pressure - self.tank_pressure) * self.piston_area
        return self.stall_force

    def oil_stiffness(self, length: float) -> float:
        """The oil column's stiffness at pin-to-pin ``length`` [N/m]:
        ``beta A^2 (1/V_A + 1/V_B)``, ``V_A = V_0 + A (L - L_min)``, ``V_B = V_0 + A (L_max - L)``."""
        A, lo, hi = self.piston_area, self.stroke[0], self.stroke[1]
        va = self.dead_volume + A * (length - lo)
        vb = self.dead_volume + A * (hi - length)
        return self.bulk_modulus * A * A * (1.0 / va + 1.0 / vb)

    def series_stiffness(self, length: float) -> float:
        """The nut-to-pin stiffness [N/m]: the mounts, and for hydraulics the oil column in series."""
        if not self.hydraulic:
            return self.axial_stiffness
        return 1.0 / (1.0 / self.oil_stiffness(length) + 1.0 / self.axial_stiffness)

    @property
    def rated(self) -> float:
        """The rated thrust [N] of the thermal duty."""
        return 0.5 * self.stall_force if self.rated_force is None else self.rated_force

    def attach_distance(self, root_length: float) -> float:
        """The rod pin's distance from O [m] (``attach``, default O' at ``root_length``)."""
        return root_length if self.attach is None else self.attach

    def length(self, angle: float, root_length: float) -> float:
        """Pin-to-pin length [m] at rod-1 angle ``angle`` [rad] relative to the chassis:
        ``L^2 = a^2 + |A|^2 - 2 a (x_A cos(angle) + y_A sin(angle))``."""
        a = self.attach_distance(root_length)
        xa, ya = self.anchor
        return math.sqrt(a * a + xa * xa + ya * ya - 2.0 * a * (xa * math.cos(angle) + ya * math.sin(angle)))

    def moment_arm(self, angle: float, root_length: float) -> float:
        """``dL/dangle`` [m]: the torque at O per newton of thrust (> 0 when extending raises rod 1)."""
        a = self.attach_distance(root_length)
        xa, ya = self.anchor
        return a * (xa * math.sin(angle) - ya * math.cos(angle)) / self.length(angle, root_length)

    def moment_arm_slope(self, angle: float, root_length: float) -> float:
        """``d^2L/dangle^2`` [m/rad]."""
        a = self.attach_distance(root_length)
        xa, ya = self.anchor
        r = self.moment_arm(angle, root_length)
        return (a * (xa * math.cos(angle) + ya * math.sin(angle)) - r * r) / self.length(angle, root_length)


@dataclass(frozen=True)
class ChassisSpec:
    """The chassis under O: a rotation about O with a spring, a damper and an inertia.

    Attributes
    ----------
    stiffness : float
        [N m/rad]; ``inf`` is a rigid chassis (the default).
    damping : float
        [N m s/rad].
    inertia : float
        About O [kg m^2].
    """

    stiffness: float = math.inf
    damping: float = 0.0
    inertia: float = 0.0

    @property
    def rigid(self) -> bool:
        return not math.isfinite(self.stiffness)

    def frequency(self) -> float:
        """The chassis' own rocking frequency (arm removed) ``sqrt(k/J) / 2 pi`` [Hz]."""
        return math.sqrt(self.stiffness / self.inertia) / (2.0 * math.pi) if not self.rigid else math.inf


@dataclass(frozen=True)
class ArmSpec:
    """A complete, validated arm in SI units.

    Attributes
    ----------
    elevation : float
        Static elevation of the root segment [rad].
    root : RootSpec
    beam : BeamSpec
    tip_mass : float
        Point mass at the tip [kg].
    modal_damping : float
        Damping ratio of every beam mode [-] (the ``"modal"`` damping model's coefficient).
    damping_model : str
        How the beam dissipates (:data:`DAMPING_MODELS`, :mod:`flexarm.plant.damping_models`):
        ``"modal"`` (``modal_damping`` on every mode), ``"kelvin_voigt"`` (a bending moment
        proportional to the curvature rate) or ``"rayleigh"`` (mass- and stiffness-proportional,
        equal ratios on modes 1 and 2).
    damping_coefficient : float or None
        The coefficient of ``"kelvin_voigt"`` (``beta`` [s]) or ``"rayleigh"`` (the ratio of modes 1
        and 2 [-]); None: calibrated to the paper's free decay (9 deg at the tip to below 1 deg in
        90 s, motor locked).  Not used by ``"modal"``.
    cylinder : CylinderSpec
    actuator : ActuatorSpec
    sensors : SensorSpec
    impact : ImpactSpec
    drive : DriveSpec
        The luffing drive (default: the ideal torque at O).
    chassis : ChassisSpec
        The chassis under O (default: rigid).
    gravity : float
        [m/s^2].
    source : str
        Where the description came from (file path or ``"<built-in paper arm>"``).
    assumed : tuple of (str, float, str)
        The values the file did not give and that were derived or assumed:
        ``(field, value in SI, how)``; empty for a file that gives them all.
    """

    elevation: float
    root: RootSpec
    beam: BeamSpec
    tip_mass: float = 0.0
    modal_damping: float = 0.0033
    damping_model: str = "modal"
    damping_coefficient: float | None = None
    cylinder: CylinderSpec = field(default_factory=lambda: CylinderSpec(5.0e4, 50.0))
    actuator: ActuatorSpec = field(default_factory=lambda: ActuatorSpec(40.0))
    sensors: SensorSpec = field(default_factory=SensorSpec)
    impact: ImpactSpec = field(default_factory=ImpactSpec)
    drive: DriveSpec = field(default_factory=DriveSpec)
    chassis: ChassisSpec = field(default_factory=ChassisSpec)
    gravity: float = 9.81
    source: str = "<built-in paper arm>"
    assumed: tuple = ()

    @property
    def elevation_deg(self) -> float:
        """Static elevation of the root segment [deg]."""
        return math.degrees(self.elevation)

    def with_elevation_deg(self, elevation_deg: float) -> "ArmSpec":
        """Same arm at another root elevation [deg]."""
        _check_range("arm.elevation_deg", elevation_deg, -90.0, 90.0)
        return replace(self, elevation=math.radians(elevation_deg))

    def with_damping_model(self, model: str, coefficient: float | None = None) -> "ArmSpec":
        """Same arm with another beam damping model (``coefficient`` None: calibrated, see
        :attr:`damping_coefficient`; ``"modal"`` takes its ratio from ``modal_damping``)."""
        _one_of("damping.model", model, DAMPING_MODELS)
        if coefficient is not None:
            if model == "modal":
                raise ConfigError("damping.coefficient", coefficient,
                                  'no value with model = "modal" (its ratio is damping.modal_ratio)')
            _nonnegative("damping.coefficient", coefficient)
        return replace(self, damping_model=model, damping_coefficient=None if coefficient is None else float(coefficient))

    def with_tip_mass(self, tip_mass: float) -> "ArmSpec":
        """Same arm with another tip mass [kg]."""
        _number("tip.mass", tip_mass)
        if not tip_mass >= 0.0:
            raise ConfigError("tip.mass", tip_mass, "a mass >= 0 kg")
        return replace(self, tip_mass=float(tip_mass))


# ----------------------------------------------------------------------------- schema

# A key's rule: (required, default, check).  ``check(field, value)`` returns the SI value.
Rule = tuple[bool, Any, Callable[[str, Any], Any]]


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(name, value, "a finite number")
    try:
        v = float(value)
    except OverflowError:  # an integer beyond the float range
        raise ConfigError(name, value, "a finite number (this integer is beyond the float range)") from None
    if not math.isfinite(v):
        raise ConfigError(name, value, "a finite number")
    return v


def _positive(name: str, value: Any) -> float:
    v = _number(name, value)
    if v <= 0.0:
        raise ConfigError(name, value, "a number > 0")
    return v


def _nonnegative(name: str, value: Any) -> float:
    v = _number(name, value)
    if v < 0.0:
        raise ConfigError(name, value, "a number >= 0")
    return v


def _check_range(name: str, value: Any, low: float, high: float) -> float:
    v = _number(name, value)
    if not low <= v <= high:
        raise ConfigError(name, value, f"a number in [{low:g}, {high:g}]")
    return v


def _between(low: float, high: float) -> Callable[[str, Any], float]:
    """A rule for a number in the closed range [low, high]."""
    return lambda name, value: _check_range(name, value, low, high)


def _elevation(name: str, value: Any) -> float:
    return _check_range(name, value, -90.0, 90.0)


def _fraction_open(name: str, value: Any) -> float:
    v = _number(name, value)
    if not 0.0 < v <= 1.0:
        raise ConfigError(name, value, "a fraction in (0, 1]")
    return v


def _damping_ratio(name: str, value: Any) -> float:
    v = _number(name, value)
    if not 0.0 <= v < 1.0:
        raise ConfigError(name, value, "a damping ratio in [0, 1)")
    return v


#: The most Hermite elements a beam may have: the test arm's cost grows steeply with them (measured,
#: ``flexarm simulate --duration 100`` CPU on the paper arm: 1.8 s at 20 elements, 1.9 s at 60, 26 s at 120).
MAX_ELEMENTS = 60


def _elements(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 2 <= value <= MAX_ELEMENTS:
        raise ConfigError(name, value, f"a whole number of elements in [2, {MAX_ELEMENTS}]")
    return value


def _seed(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2**63:
        raise ConfigError(name, value, "a whole number in [0, 2^63)")
    return value


def _sensor_kind(name: str, value: Any) -> str:
    if value not in ("ideal", "static", "dynamic"):
        raise ConfigError(name, value, 'one of "ideal", "static", "dynamic"')
    return value


def _one_of(name: str, value: Any, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ConfigError(name, value, "one of " + ", ".join(f'"{c}"' for c in choices))
    return value


def _shape(name: str, value: Any) -> str:
    if value not in ("rect_tube", "custom"):
        raise ConfigError(name, value, 'one of "rect_tube", "custom"')
    return value


SCHEMA: dict[str, dict[str, Rule]] = {
    "arm": {
        "elevation_deg": (True, None, _elevation),
        "gravity": (False, 9.81, _positive),
    },
    "root": {
        "length": (True, None, _positive),
        "mass": (True, None, _positive),
        "centroid": (False, None, _positive),
        "inertia": (False, None, _nonnegative),
    },
    "beam": {
        "length": (True, None, _positive),
        "youngs_modulus": (True, None, _positive),
        "density": (True, None, _positive),
        "elements": (False, 20, _elements),
    },
    "beam.section": {
        "shape": (True, None, _shape),
        "width": (False, None, _positive),
        "height": (False, None, _positive),
        "wall": (False, None, _positive),
        "area": (False, None, _positive),
        "second_moment": (False, None, _positive),
    },
    "tip": {"mass": (False, 0.0, _nonnegative)},
    "damping": {
        "model": (False, "modal", lambda name, value: _one_of(name, value, DAMPING_MODELS)),
        "modal_ratio": (False, None, _damping_ratio),
        "coefficient": (False, None, _nonnegative),
    },
    "cylinder": {
        "stiffness": (False, None, _positive),
        "damping": (False, None, _nonnegative),
    },
    "actuator": {
        "torque_limit": (False, None, _positive),
        "max_torque": (False, None, _positive),
        "lag": (False, 0.0, _between(0.0, 10.0)),
    },
    "sensors": {
        "rate": (False, 1000.0, _between(10.0, 1.0e5)),
        "noise_deg": (False, 0.0, _between(0.0, 10.0)),
        "quantisation_deg": (False, 0.0, _between(0.0, 10.0)),
        "delay": (False, 0.0, _between(0.0, 1.0)),
        "seed": (False, 0, _seed),
        "kind": (False, "ideal", _sensor_kind),
        "output_rate": (False, None, _between(0.1, 1.0e5)),
        "filter_hz": (False, None, _between(0.01, 1.0e4)),
        "fusion_time": (False, None, _between(1e-3, 100.0)),
        "accel_noise": (False, None, _between(0.0, 1.0)),
        "gyro_noise_deg": (False, None, _between(0.0, 10.0)),
        "gyro_bias_deg": (False, None, _between(0.0, 100.0)),
        "misalignment_deg": (False, 0.0, _between(-45.0, 45.0)),
        # injected sensor faults (flexarm.plant.sensor_faults)
        "dropout_rate": (False, 0.0, _between(0.0, 1.0e4)),
        "dropout_burst": (False, 0.0, _between(0.0, 10.0)),
        "nan_frame_rate": (False, 0.0, _between(0.0, 1.0e4)),
        "stuck_sensor": (False, 0, lambda name, value: int(_check_range(name, _seed(name, value), 0, 3))),
        "stuck_at": (False, 0.0, _between(0.0, 1.0e6)),
        "stuck_for": (False, 0.0, _between(0.0, 1.0e6)),
        "faults_from": (False, 0.0, _between(0.0, 1.0e6)),
        "faults_until": (False, 0.0, _between(0.0, 1.0e6)),
        "accel_gate": (False, None, _between(0.0, 10.0)),
    },
    "impact": {
        "position_fraction": (False, 0.5, _fraction_open),
        "duration": (False, 0.02, _between(1e-4, 1.0)),
        "tip_swing_deg": (False, 9.0, _between(0.01, 45.0)),
        "peak_force": (False, None, _positive),
    },
}
REQUIRED_TABLES = ("arm", "root", "beam", "beam.section")

# ----------------------------------------------------------------------------- plausibility

#: Plausible ranges of a flexible arm, SI: ``{field: (low, high, unit, [(factor, slip), ...])}``.  A
#: value outside is refused; when ``value * factor`` falls inside, the message names the slip.
PLAUSIBLE: dict[str, tuple[float, float, str, list[tuple[float, str]]]] = {
    "arm.gravity": (0.1, 30.0, "m/s^2", [(0.01, "cm/s^2"), (9.81, "g (multiples of 9.81 m/s^2)")]),
    "root.length": (1e-3, 50.0, "m", [(1e-3, "mm"), (1e-2, "cm")]),
    "root.mass": (1e-3, 1e5, "kg", [(1e-3, "g")]),
    "root.centroid": (1e-4, 50.0, "m", [(1e-3, "mm"), (1e-2, "cm")]),
    "root.inertia": (0.0, 1e6, "kg m^2", [(1e-6, "kg mm^2"), (1e-9, "g mm^2")]),
    "beam.length": (0.05, 100.0, "m", [(1e-3, "mm"), (1e-2, "cm")]),
    "beam.youngs_modulus": (1e8, 1.2e12, "Pa", [(1e9, "GPa"), (1e6, "MPa"), (6.894757e3, "psi")]),
    "beam.density": (50.0, 25000.0, "kg/m^3", [(1e3, "g/cm^3 (or t/m^3)")]),
    "beam.section.width": (1e-3, 3.0, "m", [(1e-3, "mm"), (1e-2, "cm")]),
    "beam.section.height": (1e-3, 3.0, "m", [(1e-3, "mm"), (1e-2, "cm")]),
    "beam.section.wall": (5e-5, 0.5, "m", [(1e-3, "mm"), (1e-2, "cm")]),
    "beam.section.area": (1e-8, 1.0, "m^2", [(1e-6, "mm^2"), (1e-4, "cm^2")]),
    "beam.section.second_moment": (1e-16, 1.0, "m^4", [(1e-12, "mm^4"), (1e-8, "cm^4")]),
    "tip.mass": (0.0, 1e5, "kg", [(1e-3, "g")]),
    "cylinder.stiffness": (1.0, 1e11, "N m/rad", [(math.pi / 180.0, "N m/deg")]),
    "cylinder.damping": (0.0, 1e9, "N m s/rad", []),
    "actuator.torque_limit": (1e-3, 1e8, "N m", [(1e-3, "N mm")]),
    "actuator.max_torque": (1e-3, 1e8, "N m", [(1e-3, "N mm")]),
    "impact.peak_force": (1e-3, 1e7, "N", [(1e-3, "mN"), (9.81, "kgf")]),
}

#: Values that are 0 (none) or at least this much, SI: a denormal lag or noise is a slip, not a model.
ZERO_OR_AT_LEAST = {"actuator.lag": 1e-5, "sensors.delay": 1e-6, "sensors.noise_deg": 1e-9,
                    "sensors.quantisation_deg": 1e-9, "tip.mass": 1e-9, "root.inertia": 1e-12,
                    "cylinder.damping": 1e-9}

#: The heaviest tip mass as a multiple of the beam's mass (beyond: grams for kilograms, most likely).
MAX_TIP_TO_BEAM = 50.0
#: The heaviest root segment as a multiple of the beam's and the tip's mass.
MAX_ROOT_TO_BEAM = 500.0
#: The plausible first bending frequency of the arm's beam [Hz] (clamped, with the tip mass).
FIRST_FREQUENCY_HZ = (1e-3, 300.0)
#: The largest tip slope the beam's own weight and tip mass may give (linear theory) [rad].
MAX_SAG_SLOPE = 1.2
#: The rule of the default actuator limit: this fraction of the holding torque (the paper arm's
#: assumed 40 N m is 0.62 of its rigid-arm estimate, 0.60 of its holding torque).
ACTUATOR_LIMIT_FRACTION = 0.6
#: The default locked cylinder: the rigid arm on the spring at this multiple of the beam's first
#: frequency, with this damping ratio (the paper arm's assumed 5e4 N m/rad and 50 N m s/rad follow).
CYLINDER_FREQUENCY_MULTIPLE = 10.0
CYLINDER_DAMPING_RATIO = 0.025
#: The default modal damping ratio: light structural damping (the paper arm's calibrated value, an
#: aluminium tube's free decay).
DEFAULT_MODAL_RATIO = 0.0033

#: How each derived default is found (printed with the value).
DERIVED_RULES = {
    "actuator.torque_limit": f"{ACTUATOR_LIMIT_FRACTION:g} x the holding torque (rigid-arm estimate {{holding:.4g}} N m)",
    "actuator.torque_limit/max": "actuator.max_torque - the holding torque (rigid-arm estimate {holding:.4g} N m)",
    "cylinder.stiffness": f"the rigid arm's inertia about O ({{inertia:.4g}} kg m^2) x ({CYLINDER_FREQUENCY_MULTIPLE:g} x the "
                          "beam's first frequency {omega:.4g} rad/s)^2",
    "cylinder.damping": f"a damping ratio of {CYLINDER_DAMPING_RATIO:g} on the locked rigid mode",
    "damping.modal_ratio": "light structural damping, as calibrated on a bolted aluminium tube; "
                           "measure yours with flexarm identify",
}


def _plausible(name: str, value: float) -> None:
    low, high, unit, slips = PLAUSIBLE[name]
    if value is None or low <= value <= high:
        return
    expected = f"a plausible value in [{low:g}, {high:g}] {unit}"
    for factor, slip in slips:
        if low <= value * factor <= high and value != 0.0:
            raise ConfigError(name, value, f"{expected}; is it in {slip}? ({value:g} {slip.split(' ')[0]} = "
                                           f"{value * factor:.4g} {unit})")
    raise ConfigError(name, value, expected)


def _check_elevation_unit(value: float) -> None:
    """An elevation that reads as radians of a round number of degrees (0.5236 for 30 deg) is a slip."""
    as_deg = math.degrees(value)
    if 0.0 < abs(value) < math.pi / 2 and abs(as_deg - 5.0 * round(as_deg / 5.0)) < 0.05 \
            and abs(value * 4 - round(value * 4)) > 1e-9 and round(as_deg / 5.0) != 0:
        raise ConfigError("arm.elevation_deg", value, f"an angle in degrees; is it in radians? ({value:g} rad = "
                                                      f"{as_deg:.4g} deg)")
    if 0.0 < abs(value) < 1e-6:
        raise ConfigError("arm.elevation_deg", value, "0 or an angle of at least 1e-06 deg in [-90, 90]")


def _rigid_inertia(root: "RootSpec", beam: "BeamSpec", tip_mass: float) -> float:
    """The straight arm's moment of inertia about O [kg m^2]."""
    a, b = root.length, root.length + beam.length
    return (root.inertia + root.mass * root.centroid**2 + beam.rhoA * (b**3 - a**3) / 3.0
            + tip_mass * b**2)


def holding_torque_estimate(arm: "ArmSpec") -> float:
    """The torque at O that holds the straight (rigid) arm at its elevation [N m].

    The beam's sag changes it by a few per cent; the equivalent model's static state gives the
    exact one (``fit.static.holding_torque``).
    """
    return _holding(arm.root, arm.beam, arm.tip_mass, arm.elevation, arm.gravity)


def _holding(root, beam, tip_mass, elevation, gravity) -> float:
    lever = (root.mass * root.centroid + beam.mass * (root.length + beam.length / 2.0)
             + tip_mass * (root.length + beam.length))
    return abs(gravity * math.cos(elevation) * lever)


def first_frequency_estimate(arm: "ArmSpec") -> float:
    """The beam's first clamped bending frequency with the tip mass, Rayleigh's estimate [rad/s]."""
    return _omega1(arm.beam, arm.tip_mass)


def _omega1(beam, tip_mass) -> float:
    # 3 EI / L^3 on 0.2427 m_beam + m_tip: exact (3.516^2) without a tip mass, within 1 % with one
    return math.sqrt(3.0 * beam.EI / beam.length**3 / (0.2427 * beam.mass + tip_mass))


def _check_plausible_arm(root: "RootSpec", beam: "BeamSpec", tip_mass: float, elevation: float,
                         gravity: float) -> None:
    """The whole arm's plausibility: tip mass against beam mass, first frequency, sag."""
    if tip_mass > MAX_TIP_TO_BEAM * beam.mass:
        raise ConfigError("tip.mass", tip_mass, f"a tip mass of at most {MAX_TIP_TO_BEAM:g} x the beam's mass "
                                                f"{beam.mass:.4g} kg; is it in g? ({tip_mass:g} g = {tip_mass / 1e3:g} kg)")
    if root.mass > MAX_ROOT_TO_BEAM * (beam.mass + tip_mass):
        raise ConfigError("root.mass", root.mass, f"a root mass of at most {MAX_ROOT_TO_BEAM:g} x the beam's and tip's "
                                                  f"{beam.mass + tip_mass:.4g} kg; is it in g? ({root.mass:g} g = "
                                                  f"{root.mass / 1e3:g} kg)")
    f1 = _omega1(beam, tip_mass) / (2 * math.pi)
    low, high = FIRST_FREQUENCY_HZ
    if not low <= f1 <= high:
        raise ConfigError("beam", f"first frequency {f1:.4g} Hz",
                          f"a flexible arm's first bending mode in [{low:g}, {high:g}] Hz (check the units of "
                          "beam.youngs_modulus, beam.density, beam.length and the section)")
    slope = (beam.rhoA * gravity * beam.length**3 / 6.0 + tip_mass * gravity * beam.length**2 / 2.0) / beam.EI
    slope *= abs(math.cos(elevation))
    if slope > MAX_SAG_SLOPE:
        raise ConfigError("beam", f"tip slope {slope:.3g} rad under its own weight",
                          f"a beam that sags less than {MAX_SAG_SLOPE:g} rad at the tip (too soft or too heavy: check "
                          "beam.youngs_modulus, the section, beam.density and tip.mass)")
SECTION_KEYS = {"rect_tube": ("width", "height", "wall"), "custom": ("area", "second_moment")}


# ----------------------------------------------------------------------------- the drive and the chassis


def _drive_type(name: str, value: Any) -> str:
    if value not in DRIVE_TYPES:
        raise ConfigError(name, value, "one of " + ", ".join(f'"{t}"' for t in DRIVE_TYPES))
    return value


def _pair(name: str, value: Any) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise ConfigError(name, value, "two numbers [a, b]")
    return (_number(f"{name}[0]", value[0]), _number(f"{name}[1]", value[1]))


def _efficiency(name: str, value: Any) -> float:
    v = _number(name, value)
    if not 0.05 <= v <= 0.98:
        raise ConfigError(name, value, "an efficiency in [0.05, 0.98]")
    return v


_DRIVE_DEFAULTS = DriveSpec()
DRIVE_SCHEMA: dict[str, dict[str, Rule]] = {
    "drive": {
        "type": (False, "torque", _drive_type),
        "anchor": (False, None, _pair),
        "attach": (False, None, _positive),
        "stroke": (False, None, _pair),
        "no_load_speed": (False, _DRIVE_DEFAULTS.no_load_speed, _positive),
        "stall_force": (False, _DRIVE_DEFAULTS.stall_force, _positive),
        "efficiency": (False, _DRIVE_DEFAULTS.efficiency, _efficiency),
        "lead": (False, _DRIVE_DEFAULTS.lead, _positive),
        "rotor_inertia": (False, _DRIVE_DEFAULTS.rotor_inertia, _positive),
        "axial_stiffness": (False, _DRIVE_DEFAULTS.axial_stiffness, _positive),
        "axial_damping": (False, _DRIVE_DEFAULTS.axial_damping, _nonnegative),
        "voltage": (False, _DRIVE_DEFAULTS.voltage, _positive),
        "stall_current": (False, _DRIVE_DEFAULTS.stall_current, _positive),
        "rated_force": (False, None, _positive),
        "duty_rating": (False, _DRIVE_DEFAULTS.duty_rating, _fraction_open),
        "piston_area": (False, _DRIVE_DEFAULTS.piston_area, _positive),
        "supply_pressure": (False, _DRIVE_DEFAULTS.supply_pressure, _positive),
        "tank_pressure": (False, _DRIVE_DEFAULTS.tank_pressure, _nonnegative),
        "flow_gain": (False, _DRIVE_DEFAULTS.flow_gain, _positive),
        "valve_time_constant": (False, _DRIVE_DEFAULTS.valve_time_constant, _between(1e-4, 1.0)),
        "deadband": (False, _DRIVE_DEFAULTS.deadband, _between(0.0, 0.5)),
        "bulk_modulus": (False, _DRIVE_DEFAULTS.bulk_modulus, _positive),
        "dead_volume": (False, _DRIVE_DEFAULTS.dead_volume, _positive),
        "leakage": (False, _DRIVE_DEFAULTS.leakage, _positive),
    },
    "chassis": {
        "stiffness": (False, None, _positive),
        "damping": (False, 0.0, _nonnegative),
        "inertia": (False, None, _positive),
    },
}


def rigid_holding_torque(arm: "ArmSpec") -> float:
    """The torque at O [N m] that holds the arm straight at its elevation (gravity, no sag): the
    estimate the drive's strength is checked against before any work."""
    r, b = arm.root, arm.beam
    lever = r.mass * r.centroid + b.mass * (r.length + b.length / 2.0) + arm.tip_mass * (r.length + b.length)
    return arm.gravity * math.cos(arm.elevation) * lever


def check_drive(arm: "ArmSpec") -> None:
    """Check that ``arm.drive`` can hold ``arm`` at its elevation (one line naming the key).

    A cylinder's anchor may not lie on the line of rod 1 (no moment arm), its stroke must reach
    the static elevation, its stall force times the moment arm must exceed the torque that holds
    the straight arm, its stroke must be ordered and positive.

    Raises
    ------
    ConfigError
    """
    d = arm.drive
    if not d.is_cylinder:
        return
    a = d.attach_distance(arm.root.length)
    xa, ya = d.anchor
    th = arm.elevation
    off_line = xa * math.sin(th) - ya * math.cos(th)     # distance of the anchor from rod 1's line
    if abs(off_line) < 1e-3:
        raise ConfigError("drive.anchor", list(d.anchor),
                          f"a chassis pin off the line of rod 1 at {math.degrees(th):g} deg (it is {abs(off_line):.2g} m "
                          "from it: no moment arm)")
    lo, hi = d.stroke
    if not 0.0 < lo < hi:
        raise ConfigError("drive.stroke", list(d.stroke), "two pin-to-pin lengths 0 < shortest < longest [m]")
    length = d.length(th, arm.root.length)
    if not lo <= length <= hi:
        raise ConfigError("drive.stroke", list(d.stroke),
                          f"a stroke that reaches the static elevation {math.degrees(th):g} deg (pin-to-pin "
                          f"{length:.4g} m there, with anchor {list(d.anchor)} and attach {a:g} m)")
    hold = rigid_holding_torque(arm)
    reach = d.force_limit * abs(d.moment_arm(th, arm.root.length))
    if reach <= abs(hold):
        need = abs(hold) / abs(d.moment_arm(th, arm.root.length))
        why = f"(holding torque {abs(hold):.4g} N m, moment arm {d.moment_arm(th, arm.root.length):.4g} m)"
        if d.hydraulic:
            raise ConfigError("drive.supply_pressure", d.supply_pressure,
                              f"a pressure that holds the arm: above {need / d.piston_area + d.tank_pressure:.4g} Pa "
                              f"on the {d.piston_area:g} m^2 piston {why}")
        raise ConfigError("drive.stall_force", d.stall_force, f"a thrust that holds the arm: above {need:.4g} N {why}")
    if d.hydraulic and not d.supply_pressure > d.tank_pressure:
        raise ConfigError("drive.tank_pressure", d.tank_pressure, f"a pressure below the supply's {d.supply_pressure:g} Pa")


def _drive_and_chassis(arm: "ArmSpec", doc: dict, t: dict) -> "ArmSpec":
    """``arm`` with the file's ``[drive]`` and ``[chassis]`` (checked; a cylinder's locked spring
    ``[cylinder]`` derived from its axial stiffness and moment arm)."""
    dr = t["drive"]
    if dr["type"] == "torque":
        given = [k for k in dr if k != "type" and k in doc.get("drive", {})]
        if given:
            raise ConfigError(f"drive.{given[0]}", doc["drive"][given[0]], 'no such key for type = "torque"')
        drive = DriveSpec()
    else:
        for key in ("anchor", "stroke"):
            if dr[key] is None:
                raise ConfigError(f"drive.{key}", None, f'a value (required for type = "{dr["type"]}")')
        other = [k for t, keys in DRIVE_KEYS.items() if t != dr["type"] for k in keys]
        given = [k for k in other if k in doc.get("drive", {})]
        if given:
            raise ConfigError(f"drive.{given[0]}", doc["drive"][given[0]], f'no such key for type = "{dr["type"]}"')
        drive = DriveSpec(**dr)
    ch = t["chassis"]
    if "chassis" in doc:
        for key in ("stiffness", "inertia"):
            if ch[key] is None:
                raise ConfigError(f"chassis.{key}", None, "a value (required in a [chassis] table)")
        chassis = ChassisSpec(ch["stiffness"], ch["damping"], ch["inertia"])
    else:
        chassis = ChassisSpec()
    arm = replace(arm, drive=drive, chassis=chassis)
    check_drive(arm)
    if drive.is_cylinder:
        if "cylinder" in doc:
            raise ConfigError("[cylinder]", doc["cylinder"],
                              "no table with a cylinder drive (its locked spring comes from drive.axial_stiffness)")
        r = drive.moment_arm(arm.elevation, arm.root.length)
        k = drive.series_stiffness(drive.length(arm.elevation, arm.root.length))
        arm = replace(arm, cylinder=CylinderSpec(k * r * r, drive.axial_damping * r * r),
                      assumed=tuple(a for a in arm.assumed if not a[0].startswith("cylinder.")))
    return arm


SCHEMA.update(DRIVE_SCHEMA)


def _table(doc: dict, path: str) -> dict:
    node: Any = doc
    for part in path.split("."):
        node = node.get(part) if isinstance(node, dict) else None
        if node is None:
            break
    if node is None:
        if path in REQUIRED_TABLES:
            raise ConfigError(f"[{path}]", None, "a table (it is required)")
        return {}
    if not isinstance(node, dict):
        raise ConfigError(f"[{path}]", node, "a table")
    return node


def _read_table(doc: dict, path: str) -> dict[str, Any]:
    rules = SCHEMA[path]
    table = _table(doc, path)
    subtables = {k for k in SCHEMA if k.startswith(path + ".")}
    for key in table:
        if f"{path}.{key}" in subtables:
            continue
        if key not in rules:
            raise ConfigError(f"{path}.{key}", table[key], f"one of the keys {', '.join(rules)} (unknown key"
                                                            f"{_key_hint(key, rules)})")
    out: dict[str, Any] = {}
    for key, (required, default, check) in rules.items():
        if key in table:
            out[key] = check(f"{path}.{key}", table[key])
        elif required:
            raise ConfigError(f"{path}.{key}", None, "a value (the key is missing)")
        else:
            out[key] = default
    return out


def _key_hint(key: str, rules: dict) -> str:
    import difflib

    if key.endswith("_rad") or key + "_deg" in rules:
        stem = key.removesuffix("_rad")
        if stem + "_deg" in rules:
            return f"; angles are in degrees in the arm file: {stem}_deg"
    close = difflib.get_close_matches(key, list(rules), n=1)
    return f"; did you mean {close[0]}?" if close else ""


def _build(doc: dict, source: str) -> ArmSpec:
    known = {k.split(".")[0] for k in SCHEMA}
    for key in doc:
        if key not in known:
            raise ConfigError(f"[{key}]", doc[key], f"one of the tables {', '.join(sorted(known))} (unknown table)")
    t = {path: _read_table(doc, path) for path in SCHEMA}
    for name in PLAUSIBLE:
        table_path, key = name.rsplit(".", 1)
        if table_path in t:
            _plausible(name, t[table_path].get(key))
    for name, least in ZERO_OR_AT_LEAST.items():
        table_path, key = name.rsplit(".", 1)
        value = t[table_path].get(key)
        if value is not None and 0.0 < value < least:
            raise ConfigError(name, value, f"0 (none) or at least {least:g}")
    _check_elevation_unit(t["arm"]["elevation_deg"])

    sec = t["beam.section"]
    shape = sec["shape"]
    for key in SECTION_KEYS[shape]:
        if sec[key] is None:
            raise ConfigError(f"beam.section.{key}", None, f'a value (required for shape = "{shape}")')
    for other in SECTION_KEYS["custom" if shape == "rect_tube" else "rect_tube"]:
        if sec[other] is not None:
            raise ConfigError(f"beam.section.{other}", sec[other], f'no such key for shape = "{shape}"')
    if shape == "rect_tube":
        thinnest = min(sec["width"], sec["height"])
        if not sec["wall"] < thinnest / 2.0:
            raise ConfigError("beam.section.wall", sec["wall"],
                              f"a wall < {thinnest / 2.0:g} m (half the smaller side), so that the tube has a hole")
        section = Section.rect_tube(sec["width"], sec["height"], sec["wall"])
    else:
        section = Section(sec["area"], sec["second_moment"])

    r = t["root"]
    centroid = r["centroid"] if r["centroid"] is not None else r["length"] / 2.0
    if not centroid <= r["length"]:
        raise ConfigError("root.centroid", centroid, f"a distance from O in (0, {r['length']:g}] m")
    inertia = r["inertia"] if r["inertia"] is not None else r["mass"] * r["length"] ** 2 / 12.0

    b = t["beam"]
    s = t["sensors"]
    imp = t["impact"]
    cyl = t["cylinder"]
    act = t["actuator"]
    dmp = t["damping"]
    if dmp["model"] == "modal" and dmp["coefficient"] is not None:
        raise ConfigError("damping.coefficient", dmp["coefficient"],
                          'no value with model = "modal" (its ratio is damping.modal_ratio)')
    root = RootSpec(r["length"], r["mass"], centroid, inertia)
    beam = BeamSpec(b["length"], b["youngs_modulus"], b["density"], section, b["elements"])
    elevation, gravity, tip_mass = math.radians(t["arm"]["elevation_deg"]), t["arm"]["gravity"], t["tip"]["mass"]
    _check_plausible_arm(root, beam, tip_mass, elevation, gravity)
    assumed, derived = [], _derived_defaults(root, beam, tip_mass, elevation, gravity, act, cyl)
    for name, (value, how) in derived.items():
        table_path, key = name.rsplit(".", 1)
        if t[table_path][key] is None:
            t[table_path][key] = value
            assumed.append((name, value, how))
    if t["damping"]["modal_ratio"] is None:
        t["damping"]["modal_ratio"] = DEFAULT_MODAL_RATIO
        assumed.append(("damping.modal_ratio", DEFAULT_MODAL_RATIO, DERIVED_RULES["damping.modal_ratio"]))
    arm = ArmSpec(
        elevation=elevation,
        gravity=gravity,
        root=root,
        beam=beam,
        tip_mass=tip_mass,
        modal_damping=t["damping"]["modal_ratio"],
        damping_model=dmp["model"],
        damping_coefficient=dmp["coefficient"],
        cylinder=CylinderSpec(cyl["stiffness"], cyl["damping"]),
        actuator=ActuatorSpec(act["torque_limit"], act["lag"]),
        sensors=SensorSpec(
            rate=s["rate"],
            noise=math.radians(s["noise_deg"]),
            quantisation=math.radians(s["quantisation_deg"]),
            delay=s["delay"],
            seed=s["seed"],
            kind=s["kind"],
            output_rate=s["output_rate"],
            filter_hz=s["filter_hz"],
            fusion_time=s["fusion_time"],
            accel_noise=s["accel_noise"],
            gyro_noise=None if s["gyro_noise_deg"] is None else math.radians(s["gyro_noise_deg"]),
            gyro_bias=None if s["gyro_bias_deg"] is None else math.radians(s["gyro_bias_deg"]),
            misalignment=math.radians(s["misalignment_deg"]),
            accel_gate=s["accel_gate"],
            **{k: s[k] for k in ("dropout_rate", "dropout_burst", "nan_frame_rate", "stuck_sensor", "stuck_at",
                                 "stuck_for", "faults_from", "faults_until")},
        ),
        impact=ImpactSpec(imp["position_fraction"], imp["duration"], math.radians(imp["tip_swing_deg"]),
                          imp["peak_force"]),
        source=source,
        assumed=tuple(assumed),
    )
    return _drive_and_chassis(arm, doc, t)


def _derived_defaults(root, beam, tip_mass, elevation, gravity, act: dict, cyl: dict) -> dict:
    """The values of the actuator and the locked cylinder the file may leave out, from the arm:
    ``{field: (value, how)}``; a ``max_torque`` below the holding torque is an error here."""
    holding = _holding(root, beam, tip_mass, elevation, gravity)
    out = {}
    if act["max_torque"] is not None:
        if not act["max_torque"] > holding:
            raise ConfigError("actuator.max_torque", act["max_torque"],
                              f"a drive torque above the {holding:.4g} N m that holding the arm at its elevation needs")
        if act["torque_limit"] is not None and holding + act["torque_limit"] > act["max_torque"] * (1 + 1e-9):
            raise ConfigError("actuator.torque_limit", act["torque_limit"],
                              f"at most actuator.max_torque - the holding torque = {act['max_torque'] - holding:.4g} N m")
        out["actuator.torque_limit"] = (act["max_torque"] - holding,
                                        DERIVED_RULES["actuator.torque_limit/max"].format(holding=holding))
    elif holding > 0.0:
        out["actuator.torque_limit"] = (ACTUATOR_LIMIT_FRACTION * holding,
                                        DERIVED_RULES["actuator.torque_limit"].format(holding=holding))
    else:  # a vertical arm needs no holding torque: the limit must be given
        if act["torque_limit"] is None:
            raise ConfigError("actuator.torque_limit", None, "a value (the arm needs no holding torque at this "
                                                             "elevation to derive it from)")
    inertia = _rigid_inertia(root, beam, tip_mass)
    omega = _omega1(beam, tip_mass)
    stiffness = cyl["stiffness"] if cyl["stiffness"] is not None else inertia * (CYLINDER_FREQUENCY_MULTIPLE * omega) ** 2
    out["cylinder.stiffness"] = (stiffness, DERIVED_RULES["cylinder.stiffness"].format(inertia=inertia, omega=omega))
    out["cylinder.damping"] = (2.0 * CYLINDER_DAMPING_RATIO * math.sqrt(stiffness * inertia),
                               DERIVED_RULES["cylinder.damping"])
    return out


# ----------------------------------------------------------------------------- loading


def default_arm_text() -> str:
    """The text of the built-in arm file (the paper's arm, assumptions marked)."""
    return resources.files("flexarm").joinpath("data/paper_arm.toml").read_text(encoding="utf-8")


#: The lines of the paper arm's file that ``flexarm init`` comments out: values the paper assumed for
#: its arm, which on another arm are derived from it instead (:data:`DERIVED_RULES`).
TEMPLATE_DERIVED = ("modal_ratio = ", "stiffness = ", "damping = ", "torque_limit = ")


def arm_template_text() -> str:
    """The arm file ``flexarm init`` writes: the paper arm's, with the values it assumed for its own
    arm (actuator limit, locked cylinder, modal damping) commented out, so that an edited copy gets
    values derived from the user's arm (and says so) rather than the paper's."""
    out, table, noted = [], "", set()
    for line in default_arm_text().splitlines():
        stripped = line.strip()
        if stripped.startswith("["):
            table = stripped.split("]")[0].strip("[")
        if table in ("damping", "cylinder", "actuator") and stripped.startswith(TEMPLATE_DERIVED):
            if table not in noted:
                out.append("# the paper arm's value(s), commented out: flexarm derives them from this arm and says "
                           "so; give yours here")
                noted.add(table)
            out.append(f"# {line}")
            continue
        out.append(line)
    return "\n".join(out) + "\n"


#: The packaged example arm files (``flexarm init --example NAME``) and what each one is.
EXAMPLES = {
    "paper": "the built-in paper arm, with every value the paper does not give (marked ASSUMED)",
    "cylinder": "the paper arm luffed by an electric cylinder (LINAK LA36 class)",
    "hydraulic": "the paper arm luffed by a hydraulic cylinder on a proportional valve",
    "chassis": "the electric cylinder's arm on a chassis that rocks at 3 Hz",
}


def example_arm_text(name: str) -> str:
    """The text of the packaged example arm file ``name`` (a key of :data:`EXAMPLES`)."""
    if name not in EXAMPLES:
        raise ConfigError("example", name, "one of " + ", ".join(EXAMPLES))
    if name == "paper":
        return default_arm_text()
    return resources.files("flexarm").joinpath(f"data/examples/{name}.toml").read_text(encoding="utf-8")


def example_arm(name: str) -> ArmSpec:
    """The packaged example arm ``name`` (:data:`EXAMPLES`)."""
    return parse_arm(example_arm_text(name), source=f"<example {name}>")


#: The largest input file (arm, gains, sweep spec) flexarm reads [bytes].
MAX_FILE_BYTES = 1_000_000
#: The deepest nesting of tables and arrays an input file may have (the schemas need 3).
MAX_DEPTH = 4
#: The longest string value an input file may hold [characters].
MAX_STRING = 4096


def parse_toml(text: str, field: str, shown: str = "<file>", what: str = "file") -> dict:
    """Parse ``text`` as one of flexarm's TOML inputs, bounded in size, nesting and string length.

    ``field`` names the input in the errors (``"arm file"``, ``"--gains"``, a path), ``shown`` is
    the value they show (the path).

    Raises
    ------
    ConfigError
        On a TOML syntax error, a file above :data:`MAX_FILE_BYTES`, nesting deeper than
        :data:`MAX_DEPTH` or a string longer than :data:`MAX_STRING` (naming the key).
    """
    if len(text) > MAX_FILE_BYTES:
        raise ConfigError(field, shown, f"a {what} of at most {MAX_FILE_BYTES} bytes")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(field, shown, f"a valid TOML {what} ({exc})") from None
    except RecursionError:
        raise ConfigError(field, shown, f"a {what} nested at most {MAX_DEPTH} deep") from None
    _check_tree(doc, field, "", 0)
    return doc


def _check_tree(node: Any, field: str, where: str, depth: int) -> None:
    if isinstance(node, (dict, list)):
        if depth > MAX_DEPTH:
            raise ConfigError(f"{field}:{where}", "<nested value>", f"TOML nested at most {MAX_DEPTH} deep")
        items = node.items() if isinstance(node, dict) else ((f"[{i}]", v) for i, v in enumerate(node))
        for key, value in items:
            key = str(key)
            if len(key) > MAX_STRING:
                raise ConfigError(f"{field}:{where}", key, f"a key of at most {MAX_STRING} characters")
            sub = f"{where}{key}" if key.startswith("[") else (f"{where}.{key}" if where else key)
            _check_tree(value, field, sub, depth + 1)
    elif isinstance(node, str) and len(node) > MAX_STRING:
        raise ConfigError(f"{field}:{where}", f"<a string of {len(node)} characters>",
                          f"a string of at most {MAX_STRING} characters")


def read_toml(path: str | Path, field: str = "arm file", what: str = "file") -> dict:
    """Read and parse a TOML input file, bounded as :func:`parse_toml` says.

    Only a regular file is read (not a folder, a device such as ``/dev/zero`` or a FIFO), and never
    more than :data:`MAX_FILE_BYTES` of it.  ``field`` names it in the errors, ``what`` says what it
    should be (``"gains file"``).
    """
    p = Path(path)
    try:
        with open(p, "rb") as handle:
            if not stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
                raise ConfigError(field, str(p), f"a {what} that is a regular file (not a device, a pipe or a folder)")
            data = handle.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise ConfigError(field, str(p), f"an existing {what}") from None
    except IsADirectoryError:
        raise ConfigError(field, str(p), f"a {what} (TOML), not a folder") from None
    except OSError as exc:
        raise ConfigError(field, str(p), f"a readable {what} ({exc.strerror or exc.__class__.__name__})") from None
    if len(data) > MAX_FILE_BYTES:
        raise ConfigError(field, str(p), f"a {what} of at most {MAX_FILE_BYTES} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(field, str(p), f"a readable UTF-8 {what}") from None
    return parse_toml(text, field, str(p), what)


def parse_arm(text: str, source: str = "<string>") -> ArmSpec:
    """Validate the text of an arm file into an :class:`ArmSpec`.

    Raises
    ------
    ConfigError
        On a TOML syntax error, an unknown or missing key, a wrong type, a value out of range or
        implausible (naming the likely unit slip), or an input beyond the bounds of :func:`parse_toml`.
    """
    return _build(parse_toml(text, source, "<file>", "arm file"), source)


def load_arm(path: str | Path | None = None) -> ArmSpec:
    """Load an arm file; ``None`` gives the built-in paper arm.

    Parameters
    ----------
    path : str or Path or None
        TOML arm description.

    Returns
    -------
    ArmSpec
    """
    if path is None:
        return default_arm()
    return _build(read_toml(path, "arm file"), str(path))


def default_arm() -> ArmSpec:
    """The built-in paper arm."""
    return parse_arm(default_arm_text(), source="<built-in paper arm>")


