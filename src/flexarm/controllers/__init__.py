"""Discrete controllers: grey-box ADRC (on the flat output, or model-based), PID, LQG, design helpers.

Every controller has ``dt`` [s], ``u_limit`` [N m], ``theta_ref`` [rad], ``reset(angles, u)``,
``step(angles) -> u``, ``F(angles)``, ``signals``, ``discrete_matrices()`` and
``linear_system()`` (see :mod:`flexarm.controllers.base`).  What a design is, by name, is the
registry's (:mod:`.registry`, :mod:`.specs`; the gains file: :mod:`.gains_file`).

The names below are imported lazily, so that the registry (which the command line reads to list
its choices) loads without the numerical stack.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    **dict.fromkeys(("ADRC", "ADRCGains", "ADRCOptions", "PAPER_ADRC", "design_adrc",
                     "flexible_pole_set", "reduced_model_terms"), ".adrc"),
    **dict.fromkeys(("DiscreteController", "DiscreteMatrices", "uniform_reference"), ".base"),
    **dict.fromkeys(("ModeDamper", "design_mode_damper"), ".damper"),
    **dict.fromkeys(("MODEL_ADRC_KEYS", "design_model_adrc"), ".model_adrc"),
    **dict.fromkeys(("TUNED_PID_ZETA", "SampledPlant", "closed_loop_matrix", "closed_loop_poles", "design_pid_tuned",
                     "sample_plant", "tune_pid", "with_modal_damping"), ".design"),
    **dict.fromkeys(("ESO_ORDERS", "ExtendedStateObserver", "continuous_eso", "design_eso"), ".eso"),
    **dict.fromkeys(("PAPER_PID", "PID", "PIDGains", "design_pid"), ".pid"),
    **dict.fromkeys(("CASES", "Case", "DesignContext", "DesignModel"), ".registry"),
    **dict.fromkeys(("ControllerSpec", "FreeSpec", "FlatADRCSpec", "ModelADRCSpec", "PIDSpec", "LQGSpec",
                     "LQRSpec"), ".specs"),
    **dict.fromkeys(("GainsFile", "load_gains"), ".gains_file"),
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flexarm.controllers' has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return __all__
