"""The arm's frozen specs in SI units: :class:`ArmSpec` and its parts.

The beam's section, the root segment, the beam, the locked cylinder, the torque actuator, the
sensors and the impact; the luffing drive and the chassis are :mod:`flexarm.arm.drive`'s.  The
``with_*`` variants of :class:`ArmSpec` check their value as the arm file's schema does
(:mod:`flexarm.arm.schema`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from ..errors import ConfigError
from .drive import ChassisSpec, DriveSpec
from .sensor_faults import SensorFaultSpec
from .checks import DAMPING_MODELS, check_range, nonnegative, number, one_of


#: The default modal damping ratio: light structural damping (the paper arm's calibrated value, an
#: aluminium tube's free decay); an arm file without ``[damping] modal_ratio`` is given it.
DEFAULT_MODAL_RATIO = 0.0033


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
        tilt), ``"dynamic"`` (accelerometer and gyro fused on board) or ``"raw"`` (the
        accelerometers' specific force and the gyros' rates themselves); see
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
    accel_resolution, gyro_resolution : float or None
        Resolution of the raw readings [m/s^2], [rad/s] (``raw``).
    accel_range : float or None
        Full-scale range of each accelerometer axis [m/s^2] (0: not clipped).
    polled : bool
        The three sensors polled in turn on one bus (False: sampled at one instant).
    accel_bias : float or None
        Standard deviation of each accelerometer axis's constant bias [m/s^2].
    accel_walk : float or None
        Random walk of the accelerometer biases [(m/s^2)/sqrt(s)].
    gyro_walk : float or None
        Random walk of the gyro biases [(rad/s)/sqrt(s)].
    scale_error : float or None
        Standard deviation of each axis's scale-factor error [-].
    cross_axis : float or None
        Standard deviation of the accelerometers' cross-axis sensitivity [-].
    faults : SensorFaultSpec
        Sensor faults injected in simulations (:mod:`flexarm.arm.sensor_faults`; the file's keys
        ``dropout_rate``, ``dropout_burst``, ``nan_frame_rate``, ``stuck_sensor``, ``stuck_at``,
        ``stuck_for``, ``faults_from``, ``faults_until`` in ``[sensors]``); default none.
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
    accel_resolution: float | None = None
    gyro_resolution: float | None = None
    accel_range: float | None = None
    polled: bool = False
    accel_bias: float | None = None
    accel_walk: float | None = None
    gyro_walk: float | None = None
    scale_error: float | None = None
    cross_axis: float | None = None
    faults: SensorFaultSpec = field(default_factory=SensorFaultSpec)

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
    modal_damping: float = DEFAULT_MODAL_RATIO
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
        check_range("arm.elevation_deg", elevation_deg, -90.0, 90.0)
        return replace(self, elevation=math.radians(elevation_deg))

    def with_damping_model(self, model: str, coefficient: float | None = None) -> "ArmSpec":
        """Same arm with another beam damping model (``coefficient`` None: calibrated, see
        :attr:`damping_coefficient`; ``"modal"`` takes its ratio from ``modal_damping``)."""
        one_of("damping.model", model, DAMPING_MODELS)
        if coefficient is not None:
            if model == "modal":
                raise ConfigError("damping.coefficient", coefficient,
                                  'no value with model = "modal" (its ratio is damping.modal_ratio)')
            nonnegative("damping.coefficient", coefficient)
        return replace(self, damping_model=model, damping_coefficient=None if coefficient is None else float(coefficient))

    def with_tip_mass(self, tip_mass: float) -> "ArmSpec":
        """Same arm with another tip mass [kg]."""
        number("tip.mass", tip_mass)
        if not tip_mass >= 0.0:
            raise ConfigError("tip.mass", tip_mass, "a mass >= 0 kg")
        return replace(self, tip_mass=float(tip_mass))
