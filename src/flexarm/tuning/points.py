"""The robustness set: operating points of the arm (root elevation x tip mass).

A deployed controller meets the arm at whatever elevation it is working and with whatever it
carries; the objective of :mod:`flexarm.tuning.objective` is the worst case over this set.

The default set is built around the arm file's own operating point (:func:`default_set`), by this
rule:

- elevations: the file's, and :data:`ELEVATION_SPAN_DEG` (15 deg) below and above it, clipped to
  :data:`ELEVATION_RANGE_DEG` (-75 .. 75 deg; duplicates dropped);
- tip masses: a step ``dm = max(TIP_MASS_FRACTION * m_tip, nice(BEAM_MASS_FRACTION * m_beam))``
  (half the file's tip mass, or an eighth of the beam's mass rounded to 1, 2, 2.5 or 5 times a
  power of ten, whichever is larger), the masses ``lo, lo + dm, lo + 2 dm`` from
  ``lo = max(0, m_tip - dm)``, and the file's tip mass itself when that grid misses it.

For the built-in paper arm (30 deg, no tip mass, a 2.09 kg beam) this is 15 / 30 / 45 deg x
0 / 0.25 / 0.5 kg; for a 1.5 kg cutter at 40 deg on a 3.84 kg beam, 25 / 40 / 55 deg x
0.75 / 1.5 / 2.25 kg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError

__all__ = ["OperatingPoint", "robustness_set", "default_set", "set_around", "set_rule_text", "ELEVATION_SPAN_DEG",
           "ELEVATION_RANGE_DEG", "TIP_MASS_FRACTION", "BEAM_MASS_FRACTION"]

#: Half-width of the default set's elevations about the arm file's [deg].
ELEVATION_SPAN_DEG = 15.0
#: The range the default set's elevations are clipped to [deg].
ELEVATION_RANGE_DEG = (-75.0, 75.0)
#: The tip-mass step as a fraction of the file's tip mass [-].
TIP_MASS_FRACTION = 0.5
#: The smallest tip-mass step as a fraction of the beam's mass (then rounded) [-].
BEAM_MASS_FRACTION = 0.125


@dataclass(frozen=True)
class OperatingPoint:
    """One operating point.

    Attributes
    ----------
    elevation_deg : float
        Root elevation [deg] (degrees at the edge: this is a label).
    tip_mass : float
        Tip mass [kg].
    """

    elevation_deg: float
    tip_mass: float

    @property
    def label(self) -> str:
        return f"{self.elevation_deg:g}deg/{self.tip_mass:g}kg"

    def apply(self, arm: ArmSpec) -> ArmSpec:
        """``arm`` at this elevation and tip mass."""
        return arm.with_elevation_deg(self.elevation_deg).with_tip_mass(self.tip_mass)


def robustness_set(elevations_deg, tip_masses) -> tuple[OperatingPoint, ...]:
    """The grid ``elevations_deg x tip_masses`` as operating points (elevation-major order)."""
    el = np.atleast_1d(np.asarray(elevations_deg, dtype=float))
    tm = np.atleast_1d(np.asarray(tip_masses, dtype=float))
    if el.size == 0 or not np.all(np.isfinite(el)) or np.any(np.abs(el) >= 90):
        raise ConfigError("elevations_deg", elevations_deg, "one or more elevations in (-90, 90) deg")
    if tm.size == 0 or not np.all(np.isfinite(tm)) or np.any(tm < 0):
        raise ConfigError("tip_masses", tip_masses, "one or more tip masses >= 0 kg")
    return tuple(OperatingPoint(float(e), float(m)) for e in el for m in tm)


def _nice(x: float) -> float:
    """The number of the form {1, 2, 2.5, 5} x 10^k nearest to ``x > 0`` in ratio."""
    k = math.floor(math.log10(x))
    cands = [f * 10.0 ** j for j in (k - 1, k, k + 1) for f in (1.0, 2.0, 2.5, 5.0)]
    return min(cands, key=lambda c: abs(math.log(c / x)))


def _tip_step(arm: ArmSpec) -> float:
    return max(TIP_MASS_FRACTION * arm.tip_mass, _nice(BEAM_MASS_FRACTION * arm.beam.mass))


def set_around(arm: ArmSpec) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The default set's elevations [deg] and tip masses [kg] around ``arm``'s (module text)."""
    e0 = round(arm.elevation_deg, 9)
    lo_e, hi_e = ELEVATION_RANGE_DEG
    els = sorted({round(min(max(e, lo_e), hi_e), 9) for e in (e0 - ELEVATION_SPAN_DEG, e0, e0 + ELEVATION_SPAN_DEG)})
    m0 = float(arm.tip_mass)
    dm = _tip_step(arm)
    lo = max(0.0, m0 - dm)
    masses = {round(lo + i * dm, 9) for i in range(3)} | {round(m0, 9)}
    return tuple(float(e) for e in els), tuple(float(m) for m in sorted(masses))


def default_set(arm: ArmSpec) -> tuple[OperatingPoint, ...]:
    """The default robustness set of ``arm``: :func:`set_around` as operating points."""
    return robustness_set(*set_around(arm))


def set_rule_text(arm: ArmSpec) -> str:
    """One line stating the default set of ``arm`` and the rule that gave it."""
    els, masses = set_around(arm)
    return (f"robustness set around the arm file's {arm.elevation_deg:g} deg / {arm.tip_mass:g} kg: elevations "
            f"{' '.join(f'{e:g}' for e in els)} deg (+-{ELEVATION_SPAN_DEG:g} deg, within "
            f"{ELEVATION_RANGE_DEG[0]:g}..{ELEVATION_RANGE_DEG[1]:g}) x tip masses {' '.join(f'{m:g}' for m in masses)} kg "
            f"(steps of {_tip_step(arm):g} kg: the larger of half the tip mass and an eighth of the beam's "
            f"{arm.beam.mass:.3g} kg, rounded)")
