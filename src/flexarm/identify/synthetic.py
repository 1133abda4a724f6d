"""Synthetic logs from the test arm, to check the identification on a plant whose modes are known.

The motor-locked test arm (:func:`flexarm.plant.build_linearised_arm` with ``"locked"``) is run open
loop by :func:`flexarm.sim.simulate` at the log's rate with seeded white sensor noise: a *free
decay* after the arm file's bump (:func:`flexarm.experiments.run_case`, case ``"free"``), or an *ambient*
record driven by a white random force at the bump's point (each sample's mean force drawn from a
normal distribution).  The result's ``meas1..3`` are what the sensors read.
"""

from __future__ import annotations

import math

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError
from ..plant import Sensors, build_linearised_arm
from ..experiments import run_case
from ..sim import SimOptions, SimulationResult, simulate

__all__ = ["synthetic_log", "KINDS"]

KINDS = ("free decay", "ambient")


def synthetic_log(arm: ArmSpec, duration: float = 60.0, rate: float = 100.0, noise_deg: float = 0.05,
                  kind: str = "free decay", seed: int = 0, force_std: float = 5.0) -> SimulationResult:
    """A log of the motor-locked test arm of ``arm``.

    Parameters
    ----------
    arm : ArmSpec
        The true arm.
    duration : float
        [s].
    rate : float
        Sample rate of the log [Hz].
    noise_deg : float
        Standard deviation of the sensor noise [deg].
    kind : str
        ``"free decay"`` or ``"ambient"``.
    seed : int
        Seed of the sensor noise (and of the ambient force, ``seed + 1``).
    force_std : float
        Ambient only: standard deviation of each sample's mean force [N].
    """
    if kind not in KINDS:
        raise ConfigError("kind", kind, f"one of {', '.join(KINDS)}")
    dt = 1.0 / rate
    sensors = Sensors(None, math.radians(noise_deg), 0.0, 0.0, seed)
    if kind == "free decay":
        return run_case(arm, "free", duration, options=SimOptions(dt=dt, sensors=sensors))
    plant = build_linearised_arm(arm, "locked")
    steps = int(round(duration / dt))
    force = np.random.default_rng(seed + 1).normal(0.0, force_std, steps)
    return simulate(plant, None, duration, force=force, options=SimOptions(dt=dt, sensors=sensors, name="ambient"))
