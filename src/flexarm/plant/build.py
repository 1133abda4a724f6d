"""The builder of the test arm: picks a beam discretisation by name and linearises it.

:data:`FORMULATIONS` maps a name to a class implementing
:class:`~flexarm.plant.discretisation.BeamDiscretisation` (built from ``(arm, mesh)``); a new
discretisation is one module and one entry here.  :func:`build_linearised_arm` checks its input
once, places sensor 2, and hands the discretisation to :func:`flexarm.plant.linearised.linearise`;
when the arm file's ``[damping] model`` is not ``"modal"`` it replaces the damping matrix by that
model's (:func:`arm_damping`, :mod:`flexarm.plant.damping_models`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import replace
from types import MappingProxyType
from typing import Callable

import numpy as np

from ..arm import ArmSpec
from ..beam import BeamMesh, beam_modes, sensor_placement, uniform_mesh
from ..errors import ConfigError
from .angle_rod import AngleRod
from .damping_models import DampingModel, calibrate_coefficient, with_damping
from .discretisation import BeamDiscretisation
from .hermite import HermiteBeam
from .impact import HalfSineImpact, impact_from_arm, size_impact
from .linearised import ROOT_CONDITIONS, LinearisedArm, linearise

__all__ = ["FORMULATIONS", "build_linearised_arm", "beam_jacobian", "arm_damping", "calibrated_damping",
           "modal_arm", "free_decay_impact"]

#: The beam discretisations by name: Hermite elements (the default, converged to 1e-5 in the first
#: modes with 20 elements) and the angle-interpolated rod (O(h^2), the independent check).
FORMULATIONS: MappingProxyType[str, Callable[[ArmSpec, BeamMesh], BeamDiscretisation]] = MappingProxyType(
    {"hermite": HermiteBeam, "angle": AngleRod})


def build_linearised_arm(arm: ArmSpec, root: str = "torque", elements: int | None = None,
                         force_position: float | None = None, formulation: str = "hermite") -> LinearisedArm:
    """Build the linearised high-fidelity arm about its exact static sag.

    Parameters
    ----------
    arm : ArmSpec
    root : str
        ``"torque"``: driven by ``tau = tau_s + u`` at O; ``"locked"``: the cylinder at O as a
        torsional spring and damper (``arm.cylinder``), ``u`` is then an extra torque at O.
    elements : int, optional
        Beam elements (default ``arm.beam.elements``).
    force_position : float, optional
        Impact point, arc length from O' [m] (default ``arm.impact.position_fraction * L``).
    formulation : str
        A key of :data:`FORMULATIONS`: ``"hermite"`` (default, :mod:`flexarm.plant.hermite`) or
        ``"angle"`` (:mod:`flexarm.plant.angle_rod`: section angle linear between nodes, a second,
        independent discretisation of the same continuous model; 0.05 / 0.34 % high in f1 / f2
        with 20 elements).

    Returns
    -------
    LinearisedArm
        Its arrays are read-only; nothing is cached here (build it once and pass it on, as the
        experiments' workspace does).

    Raises
    ------
    ConfigError
        On an unknown root condition or formulation, or an impact point off the beam.
    DivergenceError
        When the static sag has no stable solution.
    """
    if root not in ROOT_CONDITIONS:
        raise ConfigError("root", root, f"one of {', '.join(ROOT_CONDITIONS)}")
    L = arm.beam.length
    s_force = arm.impact.position_fraction * L if force_position is None else float(force_position)
    if not 0.0 < s_force <= L:
        raise ConfigError("force_position", force_position, f"an arc length in (0, {L:g}] m")
    if formulation not in FORMULATIONS:
        raise ConfigError("formulation", formulation, f"one of {', '.join(sorted(FORMULATIONS))}")
    disc = FORMULATIONS[formulation](arm, uniform_mesh(arm.beam, elements))
    a2 = sensor_placement(beam_modes(arm, 2, "analytic")).A2
    test_arm = linearise(disc, root, s_force, a2)
    if arm.damping_model != "modal":
        test_arm = with_damping(test_arm, arm_damping(arm))
    return test_arm


def modal_arm(arm: ArmSpec) -> ArmSpec:
    """``arm`` with the ``"modal"`` damping model (its ``modal_damping`` ratio on every mode)."""
    return arm if arm.damping_model == "modal" else replace(arm, damping_model="modal", damping_coefficient=None)


def free_decay_impact(arm: ArmSpec) -> HalfSineImpact:
    """The arm file's impact as the experiment sizes it: its ``peak_force``, else sized to its tip
    swing on the motor-locked arm with the ``"modal"`` damping (whatever the file's model, so that
    the damping models differ in their damping only)."""
    impact = impact_from_arm(arm)
    if arm.impact.peak_force is None:
        impact = size_impact(build_linearised_arm(modal_arm(arm), "locked"), impact, arm.impact.tip_swing)
    return impact


@functools.lru_cache(maxsize=32)
def _calibrated(arm: ArmSpec, model: str, target: float, bound: float) -> DampingModel:
    impact = free_decay_impact(arm)
    locked = build_linearised_arm(arm, "locked", force_position=impact.position)
    return calibrate_coefficient(locked, impact, model, target, bound)


def calibrated_damping(arm: ArmSpec, model: str, target: float = 90.0,
                       bound: float = math.radians(1.0)) -> DampingModel:
    """The coefficient of ``model`` for which the motor-locked arm hit by :func:`free_decay_impact`
    settles below ``bound`` [rad] in ``target`` [s] (:func:`flexarm.plant.damping_models.calibrate_coefficient`;
    remembered per arm)."""
    return _calibrated(modal_arm(arm), model, float(target), float(bound))


def arm_damping(arm: ArmSpec) -> DampingModel:
    """The beam damping of the arm file: its ``[damping] model`` with its coefficient
    (``modal_ratio`` for ``"modal"``; ``coefficient``, else :func:`calibrated_damping`)."""
    if arm.damping_model == "modal":
        return DampingModel("modal", arm.modal_damping)
    if arm.damping_coefficient is not None:
        return DampingModel(arm.damping_model, arm.damping_coefficient)
    return calibrated_damping(arm, arm.damping_model)


def beam_jacobian(test_arm: LinearisedArm, s) -> np.ndarray:
    """``dr/dq`` [m/rad, ...] at the static state of beam points at arc lengths ``s`` from O' [m], ``(P, 2, n)``.

    World frame, positions relative to O; the columns are the coordinates of ``test_arm``'s
    formulation.
    """
    disc = FORMULATIONS[test_arm.formulation](test_arm.arm, test_arm.mesh)
    return disc.jacobian(np.asarray(test_arm.static_q), s)
