"""ADRC with a model-based extended state observer on the whole equivalent model.

The paper's ADRC (and our order 2/4/6 chains, :mod:`flexarm.controllers.adrc`) observe the fused
flat output ``F`` alone.  This structure goes further (an observer that uses
more of the flat model): its observer carries the *whole* equivalent three-rod model (six
states, the same model the flat output is computed from) plus the ADRC's extended state, and it
reads the three tilt angles separately instead of their fused ``F``.

- Plant model (the nominal arm's equivalent model, ZOH at ``dt``)::

      x+ = Phi x + Gam (u + f),   f+ = f + w_f,   y = Cy x      (y: the three tilt deviations)

  ``f`` [N m] is the *total disturbance* at the input (load, model error, the impact's effect
  lumped at the root), a random walk of intensity ``sigma_d`` [N m/sqrt(s)].
- Observer (the ESO): a Kalman filter in current-estimator form on ``[x, f]`` from the three
  angles (input noise ``sigma_w`` [N m], angle noise ``sigma_y`` [rad]); the gains come from a
  Riccati equation instead of a bandwidth, the one tuning knob of the flat ESO.
- Law: ``u = -K xhat - fhat`` (the estimated disturbance cancelled, as in every ADRC; ``K`` from
  LQR on the equivalent model with the weights of :class:`~flexarm.controllers.lqg.LQGWeights`).

The arithmetic is that of :func:`flexarm.controllers.lqg.design_lqg` with ``sigma_d > 0``; this
module is the ADRC reading of it and insists on the extended state (``sigma_d > 0``): without it
the loop has no integral action and a constant unknown load leaves a static pose error
(:func:`flexarm.analysis.load_offset.load_offset`).  The extended state removes a constant load *at
the input* exactly; a load elsewhere, e.g. hung at the tip, it explains only in part (three angles,
one extended state): on the built-in arm 0.5 kg at the tip leaves the tip 16.8 deg low, where the
flat-output ADRC, which holds ``F``, leaves 3.4 deg of beam bending (docs/tuning.md).
"""

from __future__ import annotations

import math

from ..errors import ConfigError
from ..linear import LinearModel
from .lqg import LQG, design_lqg, lqg_weights

__all__ = ["MODEL_ADRC_KEYS", "design_model_adrc"]

#: Keys of a gains table with ``structure = "model"`` (``sigma_d`` required > 0; the others default
#: to :data:`flexarm.controllers.lqg.DEFAULT_LQG`'s).
MODEL_ADRC_KEYS = ("r", "q_rate", "sigma_w", "sigma_y", "sigma_d")


def design_model_adrc(linear: LinearModel, params: dict, dt: float, u_limit: float | None = None,
                      theta_ref=None, sensors=None) -> LQG:
    """The model-based ADRC (module text) on the design model ``linear``.

    Parameters
    ----------
    linear : LinearModel
        The *design* model: the nominal arm's equivalent three-rod model (never the test arm).
    params : dict
        ``sigma_d`` [N m/sqrt(s)] (> 0), and optionally ``r`` [1/(N m)^2], ``q_rate``
        [1/(rad/s)^2], ``sigma_w`` [N m], ``sigma_y`` [rad] (:data:`MODEL_ADRC_KEYS`).
    dt : float
        Sample period [s].
    u_limit : float, optional
        Command limit +- [N m]; the observer is fed the applied (limited) command.
    theta_ref : array_like, optional
        Target absolute tilt angles [rad] (3,), or with ``sensors`` of nine raw readings their
        values at rest.
    sensors : MeasurementModel, optional
        The raw accelerometer and gyro readings as outputs of ``linear``
        (:func:`flexarm.controllers.lqg_model.on_design_model`); None: the three tilt angles.

    Raises
    ------
    ConfigError
        Without a positive ``sigma_d`` (no extended state: not an ADRC), or on weights without a
        stabilising Riccati solution.
    """
    sd = params.get("sigma_d")
    if sd is None or not (isinstance(sd, (int, float)) and math.isfinite(sd) and sd > 0):
        raise ConfigError("sigma_d", sd, "the extended state's intensity > 0 N m/sqrt(s) (structure = \"model\")")
    weights = lqg_weights({k: params[k] for k in MODEL_ADRC_KEYS if k in params})
    return design_lqg(linear, dt, weights, u_limit=u_limit, theta_ref=theta_ref, sensors=sensors)
