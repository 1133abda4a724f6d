"""The three tilt sensors (rod 1, A2, tip): sampling, noise, quantisation and delay, seeded.

Every sample ``k`` of the loop, sensor ``i`` reads the absolute elevation at its point,
delayed by ``delay_samples`` samples, plus white Gaussian noise, rounded to the resolution, and
held for ``hold_samples`` loop samples (a sensor slower than the controller).  The order is
delay, noise, quantisation, hold.  Noise is drawn once for the whole run from
``numpy.random.default_rng(seed)``, so a run is reproducible and the compiled loop and the
reference loop see the same numbers.  The sensors are ideal inclinometers: a real MEMS
inclinometer reads the direction of specific force and is corrupted by the arm's own acceleration
(not modelled).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError

__all__ = ["Sensors", "sensors_from_arm", "SensorChain"]


@dataclass(frozen=True)
class Sensors:
    """Tilt-sensor model.

    Attributes
    ----------
    rate : float or None
        Sample rate [Hz]; None samples at the loop rate.
    noise : float
        Standard deviation of the white noise [rad].
    quantisation : float
        Resolution [rad]; 0 is none.
    delay : float
        Transport delay [s], rounded to whole loop samples.
    seed : int
        Seed of the noise.
    """

    rate: float | None = None
    noise: float = 0.0
    quantisation: float = 0.0
    delay: float = 0.0
    seed: int = 0

    def __post_init__(self):
        if self.rate is not None and not self.rate > 0.0:
            raise ConfigError("sensors.rate", self.rate, "a rate > 0 Hz or None")
        for name in ("noise", "quantisation", "delay"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0.0):
                raise ConfigError(f"sensors.{name}", v, "a finite number >= 0")

    @property
    def ideal(self) -> bool:
        """No noise, quantisation or delay."""
        return self.noise == 0.0 and self.quantisation == 0.0 and self.delay == 0.0

    def delay_samples(self, dt: float) -> int:
        """Delay in loop samples of ``dt`` [s]."""
        return int(round(self.delay / dt))

    def hold_samples(self, dt: float) -> int:
        """Loop samples per sensor sample (1 when the sensor is as fast as the loop or faster)."""
        if self.rate is None:
            return 1
        return max(1, int(round(1.0 / (self.rate * dt))))

    def noise_samples(self, n_samples: int) -> np.ndarray:
        """``(n_samples, 3)`` noise [rad], drawn from the seeded generator."""
        if self.noise == 0.0:
            return np.zeros((n_samples, 3))
        return np.random.default_rng(self.seed).normal(0.0, self.noise, (n_samples, 3))


def sensors_from_arm(arm: ArmSpec) -> Sensors:
    """The arm file's ``[sensors]``."""
    s = arm.sensors
    return Sensors(s.rate, s.noise, s.quantisation, s.delay, s.seed)


class SensorChain:
    """Stateful per-sample sensor model for the reference (pure Python) loop.

    Parameters
    ----------
    sensors : Sensors
    dt : float
        Loop sample period [s].
    n_samples : int
        Samples the run will take (for the noise draw).
    """

    def __init__(self, sensors: Sensors, dt: float, n_samples: int):
        self.delay = sensors.delay_samples(dt)
        self.hold = sensors.hold_samples(dt)
        self.q = sensors.quantisation
        self.noise = sensors.noise_samples(n_samples)
        self.history: list[np.ndarray] = []
        self.last = np.zeros(3)

    def read(self, k: int, true_angles: np.ndarray) -> np.ndarray:
        """Readings [rad] at sample ``k`` given the true absolute angles [rad] at that sample."""
        self.history.append(np.array(true_angles, dtype=float))
        if k % self.hold != 0:
            return self.last.copy()
        value = self.history[max(k - self.delay, 0)] + self.noise[k]
        if self.q > 0.0:
            value = np.round(value / self.q) * self.q
        self.last = value
        return value.copy()
