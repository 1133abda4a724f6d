"""Design helpers: the sampled loop's matrices, a damped design model, and a tuned PID.

The loop is the plant ``model`` (ZOH-discretised by :func:`flexarm.linear.sample_plant`, input
``u`` [N m], outputs the first three rows of ``C_out``: the tilt angles [rad]) closed with a
controller's unlimited split form.  An actuator-gain multiplier ``gain`` scales the plant input
only (the controller's observer still sees the command it issued).
"""

from __future__ import annotations

import logging
from dataclasses import replace

import numpy as np
from scipy.optimize import minimize

from ..errors import ConfigError
from ..flatness import FlatOutput
from ..linear import LinearModel, SampledPlant, sample_plant
from .base import DiscreteMatrices
from .pid import PID, PIDGains, design_pid

__all__ = ["SampledPlant", "sample_plant", "closed_loop_matrix", "closed_loop_poles",
           "with_modal_damping", "tune_pid", "design_pid_tuned", "TUNED_PID_ZETA", "TUNING_GAIN_BAND"]

log = logging.getLogger(__name__)

#: Damping ratio of the flexible modes assumed when tuning the PID (the paper arm's 0.4 %).
TUNED_PID_ZETA = 0.004


def closed_loop_matrix(plant: SampledPlant, ctrl: DiscreteMatrices, gain: float = 1.0) -> np.ndarray:
    """State matrix of plant + unlimited controller, state ``[x, x_c]``, actuator gain ``gain``."""
    Ak = ctrl.Ac + np.outer(ctrl.Bu, ctrl.Cc)
    Bk = ctrl.By + np.outer(ctrl.Bu, ctrl.Dy)
    G = gain * plant.Gam
    top = np.hstack([plant.Phi + np.outer(G, ctrl.Dy @ plant.Cy), np.outer(G, ctrl.Cc)])
    bottom = np.hstack([Bk @ plant.Cy, Ak])
    return np.vstack([top, bottom])


def closed_loop_poles(plant: SampledPlant, ctrl: DiscreteMatrices, gain: float = 1.0) -> np.ndarray:
    """Discrete closed-loop poles ``z`` (eigenvalues of :func:`closed_loop_matrix`)."""
    return np.linalg.eigvals(closed_loop_matrix(plant, ctrl, gain))


def with_modal_damping(model: LinearModel, zeta: float) -> LinearModel:
    """``model`` with damping ratio ``zeta`` on every oscillatory mode of ``(M, K)``.

    ``C = M V diag(2 zeta omega_i) V^T M`` with ``V`` the mass-normalised modes; modes with
    ``K``-eigenvalue <= 0 (the torque-driven arm's pendulum mode) get none.  Replaces ``C``.
    """
    if not (np.isfinite(zeta) and 0 <= zeta < 1):
        raise ConfigError("zeta", zeta, "a damping ratio in [0, 1)")
    from scipy.linalg import eigh

    M = 0.5 * (model.M + model.M.T)
    K = 0.5 * (model.K + model.K.T)
    lam, V = eigh(K, M)  # V^T M V = I
    omega = np.sqrt(np.clip(lam, 0.0, None))
    MV = M @ V
    C = MV @ np.diag(2.0 * zeta * omega) @ MV.T
    return replace(model, C=C)


#: Actuator-gain multipliers over which the tuned PID's slowest pole is minimised (robustness).
TUNING_GAIN_BAND = (0.7, 1.0, 1.4)


def _max_log_pole(plant: SampledPlant, ctrl: DiscreteMatrices, gain: float = 1.0) -> float:
    z = closed_loop_poles(plant, ctrl, gain)
    return float(np.max(np.log(np.maximum(np.abs(z), 1e-300))) / plant.dt)


def _design_model(model: LinearModel, zeta: float | None) -> LinearModel:
    """The model as given when it has damping and ``zeta`` is None; else with modal damping."""
    if zeta is None:
        if np.any(np.asarray(model.C) != 0.0):
            return model
        zeta = TUNED_PID_ZETA
    return with_modal_damping(model, zeta)


def tune_pid(model: LinearModel, flat: FlatOutput, dt: float, zeta: float | None = None,
             start: PIDGains | None = None, starts: int = 4, seed: int = 0) -> PIDGains:
    """PID gains that maximise the decay rate of the sampled loop on the damped design model.

    Criterion: minimise the slowest closed-loop pole ``max log|z| / dt`` (continuous
    equivalent [1/s]) of the design model closed by a first-order-filtered PID, taken as the
    worst over the actuator-gain multipliers :data:`TUNING_GAIN_BAND` (0.7, 1, 1.4): without
    that band the optimum sits on a stability boundary.  The design
    model is ``model`` itself when it has damping and ``zeta`` is None, else ``model`` with
    modal damping ``zeta`` (:func:`with_modal_damping`; default :data:`TUNED_PID_ZETA`): an
    undamped model admits no stable PID at all (see :mod:`flexarm.controllers.pid`). Nelder-Mead on the logarithms of ``kp, ki, kd, tf``
    from ``starts`` seeded starting points (``tf`` kept >= 2 dt).

    Parameters
    ----------
    model : LinearModel
        The design model (e.g. the equivalent model).
    flat : FlatOutput
        Its flat output.
    dt : float
        Sample period [s].
    zeta : float or None
        Modal damping ratio imposed for the design [-]; None = keep the model's own damping.
    start : PIDGains or None
        An extra starting point.
    starts : int
        Number of random starting points.
    seed : int
        Seed of their generator.
    """
    plant = sample_plant(_design_model(model, zeta), dt)
    scale = max(abs(flat.a[0]), 1e-12)  # gains relative to the gravity term |a0|

    def cost(x):
        kp, ki, kd, tf = np.exp(x)
        tf = max(tf, 2 * dt)
        ctrl = design_pid(flat, PIDGains(kp, ki, kd, tf), dt).discrete_matrices()
        return max(_max_log_pole(plant, ctrl, g) for g in TUNING_GAIN_BAND)

    rng = np.random.default_rng(seed)
    x0s = [np.log([2.0 * scale, 0.1 * scale, 0.2 * scale, 0.05])]
    if start is not None:
        x0s.append(np.log([start.kp, max(start.ki, 1e-6), max(start.kd, 1e-6), start.tf]))
    for _ in range(starts):
        x0s.append(np.log([rng.uniform(1.1, 10) * scale, rng.uniform(0.01, 1) * scale,
                           rng.uniform(0.01, 2) * scale, rng.uniform(4 * dt, max(0.5, 8 * dt))]))
    best = None
    for x0 in x0s:
        r = minimize(cost, x0, method="Nelder-Mead", options={"maxiter": 600, "xatol": 1e-4, "fatol": 1e-8})
        if best is None or r.fun < best.fun:
            best = r
    kp, ki, kd, tf = np.exp(best.x)
    log.info("tuned PID: max pole %.4g 1/s at kp=%.4g ki=%.4g kd=%.4g tf=%.4g", best.fun, kp, ki, kd, tf)
    return PIDGains(kp=float(kp), ki=float(ki), kd=float(kd), tf=float(max(tf, 2 * dt)))


def design_pid_tuned(model: LinearModel, flat: FlatOutput, dt: float, u_limit: float | None = None,
                     theta_ref=None, zeta: float | None = None, seed: int = 0) -> tuple[PID, PIDGains]:
    """:func:`tune_pid` then :func:`~flexarm.controllers.design_pid`; returns the PID and its gains."""
    gains = tune_pid(model, flat, dt, zeta=zeta, seed=seed)
    pid = design_pid(flat, gains, dt, u_limit=u_limit, theta_ref=theta_ref)
    return pid, gains
