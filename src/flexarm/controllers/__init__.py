"""Discrete controllers: grey-box ADRC (on the flat output, or model-based), PID, LQG, design helpers.

Every controller has ``dt`` [s], ``u_limit`` [N m], ``theta_ref`` [rad], ``reset(angles, u)``,
``step(angles) -> u``, ``F(angles)``, ``signals``, ``discrete_matrices()`` and
``linear_system()`` (see :mod:`flexarm.controllers.base`).
"""

from .adrc import (ADRC, ADRC_OPTIONS, ADRCGains, PAPER_ADRC, adrc_options, design_adrc, flexible_pole_set,
                   reduced_model_terms)
from .base import DiscreteController, DiscreteMatrices, uniform_reference
from .damper import DAMPER_OPTIONS, ModeDamper, damper_options, design_mode_damper  # noqa: F401 - the mode-2 add-on
from .model_adrc import MODEL_ADRC_KEYS, design_model_adrc  # noqa: F401 - the model-based ADRC
from .tables import ADRC_STRUCTURES, adrc_structure, design_adrc_from_table  # noqa: F401 - gains table -> ADRC
from .design import (TUNED_PID_ZETA, SampledPlant, closed_loop_matrix, closed_loop_poles, design_pid_tuned,
                     sample_plant, tune_pid, with_modal_damping)
from .eso import ESO_ORDERS, ExtendedStateObserver, continuous_eso, design_eso
from .pid import PAPER_PID, PID, PIDGains, design_pid

__all__ = [
    "ADRC", "ADRCGains", "PAPER_ADRC", "design_adrc", "ADRC_OPTIONS", "adrc_options", "flexible_pole_set",
    "reduced_model_terms",
    "PID", "PIDGains", "PAPER_PID", "design_pid", "design_pid_tuned", "tune_pid", "TUNED_PID_ZETA",
    "DiscreteController", "DiscreteMatrices", "uniform_reference",
    "ExtendedStateObserver", "design_eso", "continuous_eso", "ESO_ORDERS",
    "SampledPlant", "sample_plant", "closed_loop_matrix", "closed_loop_poles", "with_modal_damping",
]
