"""A gains-file table to a designed ADRC: the one place that turns a table into a controller.

Two structures (the table's ``structure``, default ``"flat"``):

- ``"flat"``: the flat-output ADRC of :func:`flexarm.controllers.adrc.design_adrc` (``omega_o``,
  ``omega_c`` [rad/s] and the optional :data:`~flexarm.controllers.adrc.ADRC_OPTIONS`; order 2 is
  the paper's), with the mode-2 damper of :mod:`flexarm.controllers.damper` when the table has
  ``damper_gain``;
- ``"model"``: the model-based ADRC of :mod:`flexarm.controllers.model_adrc` (an extended state
  observer on the whole equivalent model, fed the three angles; ``sigma_d`` > 0 and the
  :data:`~flexarm.controllers.model_adrc.MODEL_ADRC_KEYS`).

The scenarios and the tuner both call :func:`design_adrc_from_table`.
"""

from __future__ import annotations

from ..errors import ConfigError

__all__ = ["ADRC_STRUCTURES", "adrc_structure", "design_adrc_from_table"]

#: The ADRC structures a table may name.
ADRC_STRUCTURES = ("flat", "model")


def adrc_structure(params: dict) -> str:
    """The table's ``structure`` (default ``"flat"``), checked."""
    s = params.get("structure") or "flat"
    if s not in ADRC_STRUCTURES:
        raise ConfigError("structure", s, f"one of {', '.join(ADRC_STRUCTURES)}")
    return s


def design_adrc_from_table(flat, params: dict, dt: float, arm, u_limit=None, theta_ref=None, linear=None):
    """The ADRC a gains table describes (module text).

    Parameters
    ----------
    flat : FlatOutput
        The design model's flat output (structure ``"flat"``).
    params : dict
        The table.
    dt : float
        Sample period [s].
    arm : ArmSpec
        The design arm (the mode-2 damper's hinged modes come from its beam).
    u_limit, theta_ref : optional
        Command limit [N m], target tilt angles [rad].
    linear : LinearModel, optional
        The design model itself (the equivalent model ``flat`` was computed from); required for
        structure ``"model"``.
    """
    if adrc_structure(params) == "model":
        from .model_adrc import design_model_adrc  # noqa: PLC0415 - sibling, imported where used

        if linear is None:
            raise ConfigError("linear", None, 'the design model (structure = "model" observes the whole model)')
        return design_model_adrc(linear, params, dt, u_limit=u_limit, theta_ref=theta_ref)
    from .adrc import adrc_options, design_adrc  # noqa: PLC0415
    from .damper import damper_options, design_mode_damper  # noqa: PLC0415

    adrc = design_adrc(flat, float(params["omega_o"]), float(params["omega_c"]), dt, u_limit=u_limit,
                       theta_ref=theta_ref, **adrc_options(params))
    d = damper_options(params)
    return adrc if d is None else design_mode_damper(adrc, arm, **d)
