"""Plausibility of an arm beyond each value's type and range.

A value outside its plausible range for a flexible arm (:data:`PLAUSIBLE`, SI) is refused, with
the likely unit slip named (mm for m, GPa for Pa, g for kg, g/cm^3 for kg/m^3, radians for
degrees); then the whole arm (tip and root mass against the beam's, first frequency, sag) and
whether a cylinder drive can hold it (:func:`check_drive`).
"""

from __future__ import annotations

import math

from ..errors import ConfigError
from .derived import _omega1, rigid_holding_torque
from .spec import ArmSpec, BeamSpec, RootSpec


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
    if d.hydraulic and not d.rod_area < d.piston_area:
        raise ConfigError("drive.rod_area", d.rod_area, f"a rod thinner than the piston's {d.piston_area:g} m^2")
    hold = rigid_holding_torque(arm)
    pushes = hold * d.moment_arm(th, arm.root.length) >= 0.0   # the static thrust is a compression
    reach = (d.force_limit if pushes else d.pull_force_limit) * abs(d.moment_arm(th, arm.root.length))
    if reach <= abs(hold):
        need = abs(hold) / abs(d.moment_arm(th, arm.root.length))
        why = f"(holding torque {abs(hold):.4g} N m, moment arm {d.moment_arm(th, arm.root.length):.4g} m)"
        if d.hydraulic:
            raise ConfigError("drive.supply_pressure", d.supply_pressure,
                              f"a pressure that holds the arm: above "
                              f"{(need + d.tank_pressure * (d.annulus_area if pushes else d.piston_area)) / (d.piston_area if pushes else d.annulus_area):.4g} Pa "
                              f"on the {d.piston_area if pushes else d.annulus_area:g} m^2 {'piston' if pushes else 'annulus'} {why}")
        raise ConfigError("drive.stall_force", d.stall_force, f"a thrust that holds the arm: above {need:.4g} N {why}")
    if d.hydraulic and not d.supply_pressure > d.tank_pressure:
        raise ConfigError("drive.tank_pressure", d.tank_pressure, f"a pressure below the supply's {d.supply_pressure:g} Pa")
