"""The equivalent mechanism: three rigid rods and two torsion springs (paper Sec. 2-3).

Pipeline: ``fit_equivalent(arm)`` -> :class:`EquivalentFit` (``model``, ``static``, ``linear``,
the residual of every condition); or build an :class:`EquivalentModel` by hand and use
:func:`static_state` and :func:`linearize`.
"""

from .fit import (CONDITIONS, DEFAULT_METHOD, HINGED_CONDITIONS, METHODS, BeamTargets, ClampedModes, EquivalentFit,
                  HingedFrequencies, beam_rotary_inertia, beam_targets, clamped_modes, condition_residuals,
                  fit_equivalent, hinged_frequencies, hinged_residuals)
from .linearize import linearize
from .mechanism import (EquivalentModel, accelerations, bias_forces, energy, equations, mass_matrix,
                        potential_gradient, state_derivative)
from .statics import StaticState, static_state

__all__ = [
    "BeamTargets",
    "CONDITIONS",
    "ClampedModes",
    "DEFAULT_METHOD",
    "EquivalentFit",
    "EquivalentModel",
    "HINGED_CONDITIONS",
    "HingedFrequencies",
    "METHODS",
    "StaticState",
    "accelerations",
    "beam_rotary_inertia",
    "beam_targets",
    "bias_forces",
    "clamped_modes",
    "condition_residuals",
    "energy",
    "equations",
    "fit_equivalent",
    "hinged_frequencies",
    "hinged_residuals",
    "linearize",
    "mass_matrix",
    "potential_gradient",
    "state_derivative",
    "static_state",
]
