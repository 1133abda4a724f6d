"""Calibration of the beam's modal damping ratio to the paper's free decay.

The paper (Sec. 6.2.2): after an impact at mid-span that swings the tip by about 9 deg, with the
drive motor locked, the arm needs about 90 s until the tip's vibration stays below 1 deg.
:func:`calibrate_modal_damping` finds the modal damping ratio ``zeta`` (the same for every beam
mode) for which the motor-locked test arm, hit by the arm file's impact sized to
``tip_swing_deg``, has its tip-angle deviation stay below ``bound`` from ``target`` seconds on.
The response is computed by modal superposition in closed form
(:func:`flexarm.plant.impact.impact_response`), and the settling time is a non-increasing step
function of ``zeta``, so bisection finds the crossing.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError, FitError
from ..signals import settling_time
from .build import build_linearised_arm, calibrated_damping, free_decay_impact, modal_arm
from .damping_models import DampingModel, with_damping
from .impact import HalfSineImpact, impact_from_arm, impact_response, size_impact

__all__ = ["DampingCalibration", "free_decay_settling_time", "calibrate_modal_damping", "calibrate_damping",
           "experiment_free_decay_impact", "free_decay"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class DampingCalibration:
    """Result of :func:`calibrate_modal_damping`.

    Attributes
    ----------
    modal_ratio : float
        Calibrated damping ratio of every beam mode [-].
    settle_time : float
        Free-decay settling time below ``bound`` with that ratio [s].
    target : float
        Target settling time [s].
    bound : float
        [rad].
    tip_swing : float
        Peak tip-angle deviation of the sized impact [rad].
    peak_force : float
        Peak force of the sized impact [N].
    log_decrement_estimate : float
        ``ln(A1 / bound) / (omega1 target)`` with ``A1`` the first-mode amplitude: the
        single-mode estimate of the same ratio, for comparison [-].
    """

    modal_ratio: float
    settle_time: float
    target: float
    bound: float
    tip_swing: float
    peak_force: float
    log_decrement_estimate: float


def free_decay_settling_time(arm: ArmSpec, modal_ratio: float | None = None, bound: float = math.radians(1.0),
                             horizon: float = 200.0, dt: float = 2e-3) -> tuple[float, float, float]:
    """Settling time [s] of the motor-locked free decay after the arm file's sized impact.

    Returns
    -------
    settle_time, peak_force, tip_swing : float
        [s], [N], [rad]; ``settle_time`` is inf when the tip is still beyond ``bound`` at ``horizon``.
    """
    arm = modal_arm(arm)
    if modal_ratio is not None:
        arm = replace(arm, modal_damping=float(modal_ratio))
    plant = build_linearised_arm(arm, "locked")
    impact = impact_from_arm(arm)
    if arm.impact.peak_force is None:
        impact = size_impact(plant, impact, arm.impact.tip_swing)
    t = np.arange(0.0, horizon, dt)
    dev = impact_response(plant, impact, t)[0]
    return settling_time(t, dev, bound), impact.peak_force, float(np.max(np.abs(dev)))


def calibrate_modal_damping(arm: ArmSpec, target: float = 90.0, bound: float = math.radians(1.0),
                            low: float = 1e-4, high: float = 0.05, iterations: int = 40) -> DampingCalibration:
    """Modal damping ratio for which the free decay settles below ``bound`` [rad] in ``target`` [s].

    Raises
    ------
    FitError
        When no ratio in ``[low, high]`` brackets the target.
    """
    if not target > 0.0:
        raise ConfigError("target", target, "a settling time > 0 s")
    horizon = 2.5 * target

    def settle(z: float) -> float:
        return free_decay_settling_time(arm, z, bound, horizon)[0]

    if not (settle(low) > target >= settle(high)):
        raise FitError(f"no modal damping ratio in [{low:g}, {high:g}] gives a {target:g} s free decay")
    a, b = math.log(low), math.log(high)
    for _ in range(iterations):
        mid = (a + b) / 2.0
        if settle(math.exp(mid)) > target:
            a = mid
        else:
            b = mid
    zeta = math.exp(b)
    settle_time, peak_force, swing = free_decay_settling_time(arm, zeta, bound, horizon)
    # single-mode estimate: first-mode amplitude at the tip decays as exp(-zeta w1 t)
    plant = build_linearised_arm(replace(modal_arm(arm), modal_damping=zeta), "locked")
    w1 = float(plant.frequencies()[0])
    impact = impact_from_arm(arm, peak_force)
    t = np.arange(0.0, 2 * math.pi / w1 * 3, 1e-3) + 30.0
    late = np.max(np.abs(impact_response(plant, impact, t)[0])) * math.exp(zeta * w1 * 30.0)
    estimate = math.log(late / bound) / (w1 * target)
    log.info("calibrated modal damping %.5f (settles in %.2f s; single-mode estimate %.5f)", zeta, settle_time,
             estimate)
    return DampingCalibration(zeta, settle_time, target, bound, swing, peak_force, estimate)


def experiment_free_decay_impact(arm: ArmSpec) -> HalfSineImpact:
    """The arm file's impact as the experiment sizes it (:func:`flexarm.plant.build.free_decay_impact`)."""
    return free_decay_impact(arm)


def calibrate_damping(arm: ArmSpec, model: str, target: float = 90.0, bound: float = math.radians(1.0)) -> DampingModel:
    """The coefficient of the damping ``model`` for which the motor-locked free decay after the
    experiment's impact settles below ``bound`` [rad] in ``target`` [s] (the impact kept fixed, so
    that the models differ in their damping only; :func:`flexarm.plant.build.calibrated_damping`).

    Raises
    ------
    FitError
        When no coefficient in the search range brackets the target.
    """
    result = calibrated_damping(arm, model, target, bound)
    if log.isEnabledFor(logging.INFO):
        t, dev = free_decay(arm, result, free_decay_impact(arm), 2.0 * target)
        log.info("calibrated %s: free decay below %.3g deg after %.2f s", result.describe(), math.degrees(bound),
                 settling_time(t, dev, bound))
    return result


def free_decay(arm: ArmSpec, damping: DampingModel, impact: HalfSineImpact, horizon: float,
               dt: float = 2e-3) -> tuple[np.ndarray, np.ndarray]:
    """Times [s] and tip-angle deviation [rad] of the motor-locked arm with ``damping`` hit by
    ``impact``, in closed form."""
    plant = with_damping(build_linearised_arm(modal_arm(arm), "locked", force_position=impact.position), damping)
    t = np.arange(0.0, horizon, dt)
    return t, impact_response(plant, impact, t)[0]
