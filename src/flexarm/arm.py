"""The arm description: a TOML file validated into frozen objects in SI units.

The public file format (see ``data/paper_arm.toml``)::

    [arm]          elevation_deg, gravity
    [root]         length, mass, centroid, inertia
    [beam]         length, youngs_modulus, density, elements
    [beam.section] shape = "rect_tube" (width, height, wall) | "custom" (area, second_moment)
    [tip]          mass
    [damping]      modal_ratio
    [cylinder]     stiffness, damping
    [actuator]     torque_limit, lag
    [sensors]      rate, noise_deg, quantisation_deg, delay, seed
    [impact]       position_fraction, duration, tip_swing_deg, peak_force
    [drive]        type ("torque" | "electric_cylinder"), anchor, attach, stroke, the cylinder's data
    [chassis]      stiffness, damping, inertia (absent: rigid)

Angles are degrees in the file and radians inside (``ArmSpec.elevation``).
Variants are made with :func:`dataclasses.replace`, e.g.
``replace(arm, elevation=np.radians(45))`` or :meth:`ArmSpec.with_tip_mass`.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any, Callable

from .errors import ConfigError

__all__ = [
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
    "ArmSpec",
    "load_arm",
    "parse_arm",
    "default_arm",
    "default_arm_text",
    "EXAMPLES",
    "example_arm",
    "example_arm_text",
    "check_drive",
    "rigid_holding_torque",
]


# ----------------------------------------------------------------------------- parts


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
    """

    rate: float = 1000.0
    noise: float = 0.0
    quantisation: float = 0.0
    delay: float = 0.0
    seed: int = 0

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


#: The drives of ``[drive] type``: today's ideal torque at O, or a lead-screw electric cylinder.
DRIVE_TYPES = ("torque", "electric_cylinder")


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
        Damping ratio of every beam mode [-].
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
    """

    elevation: float
    root: RootSpec
    beam: BeamSpec
    tip_mass: float = 0.0
    modal_damping: float = 0.0033
    cylinder: CylinderSpec = field(default_factory=lambda: CylinderSpec(5.0e4, 50.0))
    actuator: ActuatorSpec = field(default_factory=lambda: ActuatorSpec(40.0))
    sensors: SensorSpec = field(default_factory=SensorSpec)
    impact: ImpactSpec = field(default_factory=ImpactSpec)
    drive: DriveSpec = field(default_factory=DriveSpec)
    chassis: ChassisSpec = field(default_factory=ChassisSpec)
    gravity: float = 9.81
    source: str = "<built-in paper arm>"

    @property
    def elevation_deg(self) -> float:
        """Static elevation of the root segment [deg]."""
        return math.degrees(self.elevation)

    def with_elevation_deg(self, elevation_deg: float) -> "ArmSpec":
        """Same arm at another root elevation [deg]."""
        _check_range("arm.elevation_deg", elevation_deg, -90.0, 90.0)
        return replace(self, elevation=math.radians(elevation_deg))

    def with_tip_mass(self, tip_mass: float) -> "ArmSpec":
        """Same arm with another tip mass [kg]."""
        if not tip_mass >= 0.0:
            raise ConfigError("tip.mass", tip_mass, "a mass >= 0 kg")
        return replace(self, tip_mass=float(tip_mass))


# ----------------------------------------------------------------------------- schema

# A key's rule: (required, default, check).  ``check(field, value)`` returns the SI value.
Rule = tuple[bool, Any, Callable[[str, Any], Any]]


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(name, value, "a finite number")
    return float(value)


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


def _elements(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 2 <= value <= 400:
        raise ConfigError(name, value, "a whole number of elements in [2, 400]")
    return value


def _seed(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ConfigError(name, value, "a whole number >= 0")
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
    "damping": {"modal_ratio": (False, 0.0033, _damping_ratio)},
    "cylinder": {
        "stiffness": (False, 5.0e4, _positive),
        "damping": (False, 50.0, _nonnegative),
    },
    "actuator": {
        "torque_limit": (False, 40.0, _positive),
        "lag": (False, 0.0, _between(0.0, 10.0)),
    },
    "sensors": {
        "rate": (False, 1000.0, _between(10.0, 1.0e5)),
        "noise_deg": (False, 0.0, _between(0.0, 10.0)),
        "quantisation_deg": (False, 0.0, _between(0.0, 10.0)),
        "delay": (False, 0.0, _between(0.0, 1.0)),
        "seed": (False, 0, _seed),
    },
    "impact": {
        "position_fraction": (False, 0.5, _fraction_open),
        "duration": (False, 0.02, _between(1e-4, 1.0)),
        "tip_swing_deg": (False, 9.0, _between(0.01, 45.0)),
        "peak_force": (False, None, _positive),
    },
}
REQUIRED_TABLES = ("arm", "root", "beam", "beam.section")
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
    reach = d.stall_force * abs(d.moment_arm(th, arm.root.length))
    if reach <= abs(hold):
        raise ConfigError("drive.stall_force", d.stall_force,
                          f"a thrust that holds the arm: above {abs(hold) / abs(d.moment_arm(th, arm.root.length)):.4g} N "
                          f"(holding torque {abs(hold):.4g} N m, moment arm {d.moment_arm(th, arm.root.length):.4g} m)")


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
        arm = replace(arm, cylinder=CylinderSpec(drive.axial_stiffness * r * r, drive.axial_damping * r * r))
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
            raise ConfigError(f"{path}.{key}", table[key], f"one of the keys {', '.join(rules)} (unknown key)")
    out: dict[str, Any] = {}
    for key, (required, default, check) in rules.items():
        if key in table:
            out[key] = check(f"{path}.{key}", table[key])
        elif required:
            raise ConfigError(f"{path}.{key}", None, "a value (the key is missing)")
        else:
            out[key] = default
    return out


def _build(doc: dict, source: str) -> ArmSpec:
    known = {k.split(".")[0] for k in SCHEMA}
    for key in doc:
        if key not in known:
            raise ConfigError(f"[{key}]", doc[key], f"one of the tables {', '.join(sorted(known))} (unknown table)")
    t = {path: _read_table(doc, path) for path in SCHEMA}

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
    arm = ArmSpec(
        elevation=math.radians(t["arm"]["elevation_deg"]),
        gravity=t["arm"]["gravity"],
        root=RootSpec(r["length"], r["mass"], centroid, inertia),
        beam=BeamSpec(b["length"], b["youngs_modulus"], b["density"], section, b["elements"]),
        tip_mass=t["tip"]["mass"],
        modal_damping=t["damping"]["modal_ratio"],
        cylinder=CylinderSpec(cyl["stiffness"], cyl["damping"]),
        actuator=ActuatorSpec(act["torque_limit"], act["lag"]),
        sensors=SensorSpec(
            rate=s["rate"],
            noise=math.radians(s["noise_deg"]),
            quantisation=math.radians(s["quantisation_deg"]),
            delay=s["delay"],
            seed=s["seed"],
        ),
        impact=ImpactSpec(imp["position_fraction"], imp["duration"], math.radians(imp["tip_swing_deg"]),
                          imp["peak_force"]),
        source=source,
    )
    return _drive_and_chassis(arm, doc, t)


# ----------------------------------------------------------------------------- loading


def default_arm_text() -> str:
    """The text of the built-in arm file (the paper's arm, assumptions marked)."""
    return resources.files("flexarm").joinpath("data/paper_arm.toml").read_text(encoding="utf-8")


#: The packaged example arm files (``flexarm init --example NAME``) and what each one is.
EXAMPLES = {
    "cylinder": "the paper arm luffed by an electric cylinder (LINAK LA36 class)",
    "chassis": "the same on a chassis that rocks at 3 Hz",
}


def example_arm_text(name: str) -> str:
    """The text of the packaged example arm file ``name`` (a key of :data:`EXAMPLES`)."""
    if name not in EXAMPLES:
        raise ConfigError("example", name, "one of " + ", ".join(EXAMPLES))
    return resources.files("flexarm").joinpath(f"data/examples/{name}.toml").read_text(encoding="utf-8")


def example_arm(name: str) -> ArmSpec:
    """The packaged example arm ``name`` (:data:`EXAMPLES`)."""
    return parse_arm(example_arm_text(name), source=f"<example {name}>")


def parse_arm(text: str, source: str = "<string>") -> ArmSpec:
    """Validate the text of an arm file into an :class:`ArmSpec`.

    Raises
    ------
    ConfigError
        On a TOML syntax error, an unknown or missing key, a wrong type or a value out of range.
    """
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(source, "<file>", f"valid TOML ({exc})") from None
    return _build(doc, source)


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
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError("arm file", str(p), "an existing file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError("arm file", str(p), f"a readable UTF-8 text file ({exc.__class__.__name__})") from None
    return parse_arm(text, source=str(p))


def default_arm() -> ArmSpec:
    """The built-in paper arm."""
    return parse_arm(default_arm_text(), source="<built-in paper arm>")
