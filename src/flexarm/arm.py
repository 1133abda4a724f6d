"""The arm description: a TOML file validated into frozen objects in SI units.

The public file format (see ``data/paper_arm.toml``)::

    [arm]          elevation_deg, gravity
    [root]         length, mass, centroid, inertia
    [beam]         length, youngs_modulus, density, elements
    [beam.section] shape = "rect_tube" (width, height, wall) | "custom" (area, second_moment)
    [tip]          mass
    [damping]      model = "modal" | "kelvin_voigt" | "rayleigh", modal_ratio, coefficient
    [cylinder]     stiffness, damping
    [actuator]     torque_limit, lag
    [sensors]      rate, noise_deg, quantisation_deg, delay, seed
    [impact]       position_fraction, duration, tip_swing_deg, peak_force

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
    "DAMPING_MODELS",
    "Section",
    "RootSpec",
    "BeamSpec",
    "CylinderSpec",
    "ActuatorSpec",
    "SensorSpec",
    "ImpactSpec",
    "ArmSpec",
    "load_arm",
    "parse_arm",
    "default_arm",
    "default_arm_text",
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
    damping_model: str = "modal"
    damping_coefficient: float | None = None
    cylinder: CylinderSpec = field(default_factory=lambda: CylinderSpec(5.0e4, 50.0))
    actuator: ActuatorSpec = field(default_factory=lambda: ActuatorSpec(40.0))
    sensors: SensorSpec = field(default_factory=SensorSpec)
    impact: ImpactSpec = field(default_factory=ImpactSpec)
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
        "modal_ratio": (False, 0.0033, _damping_ratio),
        "coefficient": (False, None, _nonnegative),
    },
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
    dmp = t["damping"]
    if dmp["model"] == "modal" and dmp["coefficient"] is not None:
        raise ConfigError("damping.coefficient", dmp["coefficient"],
                          'no value with model = "modal" (its ratio is damping.modal_ratio)')
    return ArmSpec(
        elevation=math.radians(t["arm"]["elevation_deg"]),
        gravity=t["arm"]["gravity"],
        root=RootSpec(r["length"], r["mass"], centroid, inertia),
        beam=BeamSpec(b["length"], b["youngs_modulus"], b["density"], section, b["elements"]),
        tip_mass=t["tip"]["mass"],
        modal_damping=dmp["modal_ratio"],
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
        ),
        impact=ImpactSpec(imp["position_fraction"], imp["duration"], math.radians(imp["tip_swing_deg"]),
                          imp["peak_force"]),
        source=source,
    )


# ----------------------------------------------------------------------------- loading


def default_arm_text() -> str:
    """The text of the built-in arm file (the paper's arm, assumptions marked)."""
    return resources.files("flexarm").joinpath("data/paper_arm.toml").read_text(encoding="utf-8")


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
