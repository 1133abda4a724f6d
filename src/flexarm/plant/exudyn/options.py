"""Exudyn as a dependency and how the arm is discretised and integrated in it.

:func:`require_exudyn` imports Exudyn or raises a one-line :class:`~flexarm.errors.ConfigError`
(the linear plant works without it); :class:`ExudynOptions` are the discretisation and the
integrator's settings; :func:`quiet` keeps Exudyn's solver banners off the console.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass

from ...errors import ConfigError
from ..damping_models import DampingModel

__all__ = ["EXUDYN_VERSION", "ExudynOptions", "require_exudyn", "exudyn_available", "quiet", "DAMPED_BAND"]

#: The Exudyn release the cross-checks were made with (pinned in pyproject.toml).
EXUDYN_VERSION = "1.13.6"

#: ``"modal"`` / ``"rayleigh"`` on Exudyn damp the modes below this [rad/s] (500 Hz: far above what a
#: 20 ms impact and a 1 kHz loop excite).  The matrix turns with rod 1, not with the beam's own
#: deflection, so a stiff, heavily damped mode (the cable's axial modes, the highest bending modes)
#: would also damp the bending motion in proportion to the beam's rotation relative to rod 1; the
#: linear plant has no axial modes.
DAMPED_BAND = 2.0 * math.pi * 500.0


def require_exudyn():
    """The ``exudyn`` module, or a one-line :class:`ConfigError` saying it is not installed."""
    try:
        import exudyn
    except ImportError:
        raise ConfigError("plant", "exudyn", f"the exudyn package (pip install exudyn=={EXUDYN_VERSION}; "
                                             "without a wheel for this platform only the linear plant runs)") from None
    return exudyn


def exudyn_available() -> bool:
    """Whether ``exudyn`` can be imported."""
    try:
        require_exudyn()
    except ConfigError:
        return False
    return True


@dataclass(frozen=True)
class ExudynOptions:
    """How the Exudyn arm is discretised and integrated.

    Attributes
    ----------
    elements : int or None
        ANCF cable elements (None: ``arm.beam.elements``).
    substeps : int
        Integrator steps per controller sample (1: the step is the sample period).
    spectral_radius : float
        Generalized-alpha's spectral radius at infinite frequency: 1 (default) is the trapezoidal
        rule without numerical damping, lower values damp the highest frequencies.
    axial_stiffness : float or None
        ``E A`` [N] (None: the beam's).
    newton_tolerance : float
        Relative tolerance of the integrator's Newton iterations.  1e-6 (the default) against 1e-8:
        12-20 % less CPU, the same settling times and envelope times to 3 ms, tip traces 3e-3 deg
        apart over 100 s of ``pid_tuned`` (docs/plants.md, "Cost").
    hold_compensation : bool
        Hand each held input to Exudyn with the lead that makes the trapezoidal rule's load the
        zero-order hold's (:mod:`flexarm.plant.exudyn.run`); False: the plain value (half a step late).
    co_rotated_damping : bool
        Turn the ``"modal"`` / ``"rayleigh"`` damping matrix with rod 1 (:mod:`flexarm.plant.exudyn.damping`);
        False: the matrix of the sag, fixed (it brakes a large luffing move).
    damping : DampingModel or None
        The beam's damping on this plant (None: the arm file's, :func:`flexarm.plant.build.arm_damping`,
        the same as the linear plant's).
    """

    elements: int | None = None
    substeps: int = 1
    spectral_radius: float = 1.0
    axial_stiffness: float | None = None
    newton_tolerance: float = 1e-6
    hold_compensation: bool = True
    co_rotated_damping: bool = True
    damping: DampingModel | None = None

    def __post_init__(self):
        if self.elements is not None and not (isinstance(self.elements, int) and 2 <= self.elements <= 400):
            raise ConfigError("exudyn.elements", self.elements, "a whole number of elements in [2, 400]")
        if not (isinstance(self.substeps, int) and 1 <= self.substeps <= 100):
            raise ConfigError("exudyn.substeps", self.substeps, "a whole number of steps per sample in [1, 100]")
        if not 0.0 <= self.spectral_radius <= 1.0:
            raise ConfigError("exudyn.spectral_radius", self.spectral_radius, "a number in [0, 1]")
        if self.axial_stiffness is not None and not self.axial_stiffness > 0.0:
            raise ConfigError("exudyn.axial_stiffness", self.axial_stiffness, "a stiffness > 0 N")
        if not 0.0 < self.newton_tolerance < 1e-2:
            raise ConfigError("exudyn.newton_tolerance", self.newton_tolerance, "a tolerance in (0, 0.01)")
        if self.damping is not None and not isinstance(self.damping, DampingModel):
            raise ConfigError("exudyn.damping", self.damping, "a DampingModel or None (the arm file's)")


@contextlib.contextmanager
def quiet(exu):
    """Exudyn writes its solver banners to the console; the library logs instead."""
    before = exu.config.printToConsole
    exu.config.printToConsole = False
    try:
        yield
    finally:
        exu.config.printToConsole = before
