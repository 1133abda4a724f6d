"""The static tilt error of a sampled closed loop under a constant load it is not told of."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..controllers.design import closed_loop_matrix, sample_plant
from ..linear import LinearModel

__all__ = ["load_offset"]


def load_offset(model: LinearModel, controller, generalised_force=None) -> np.ndarray:
    """Static tilt deviations [rad] (3,) per unit of a constant *unmodelled* load.

    The sampled closed loop (unlimited command, actuator gain 1) with a constant load added to the
    plant only (the controller is not told): ``x = (I - A_cl)^-1 B_d``.  The load is a torque at the
    root [N m] (default: the model's input column), or a force [N] whose generalised-force vector in
    the model's coordinates is ``generalised_force`` (e.g. :attr:`flexarm.plant.LinearisedArm.B_force` of
    a test arm built with ``force_position`` at the tip).  Zero (to rounding) at the root for a
    design with integral action or an input extended state (ADRC, PID with ``ki > 0``, LQG with
    ``sigma_d > 0``); a load elsewhere bends the beam, so the angles move even when the controller
    holds its own target (the flat ADRC holds ``F``).  NaN when the loop is unstable.

    Parameters
    ----------
    model : LinearModel
        The plant (``C_out`` rows 0..2 the tilt angles, input the root torque [N m]).
    controller
        A flexarm controller (``dt``, ``discrete_matrices()``).
    generalised_force : array_like, optional
        ``(n,)`` generalised force of a unit load [N -> model coordinates]; default: the input.
    """
    plant = sample_plant(model, controller.dt)
    Acl = closed_loop_matrix(plant, controller.discrete_matrices())
    if np.max(np.abs(np.linalg.eigvals(Acl))) >= 1.0:
        return np.full(3, np.nan)
    if generalised_force is None:
        gam_d = plant.Gam
    else:
        b = np.asarray(generalised_force, dtype=float).reshape(model.n)
        gam_d = sample_plant(dataclasses.replace(model, B=b), controller.dt).Gam
    n = plant.Phi.shape[0]
    Bd = np.concatenate([gam_d, np.zeros(Acl.shape[0] - n)])
    x = np.linalg.solve(np.eye(Acl.shape[0]) - Acl, Bd)
    return plant.Cy[:3] @ x[:n]
