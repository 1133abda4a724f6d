"""How the tilt sensors' values reach the controller: bus latency, output noise, resolution, output rate.

Every sample ``k`` of the loop, sensor ``i``'s value (the true angle, or what it computed on board,
:mod:`flexarm.plant.sensor_onboard`) is delayed by ``delay_samples`` samples (the bus latency),
plus white Gaussian noise ``noise``, rounded to the resolution (``quantisation``; ``raw``: its
readings' ``accel_resolution``, ``gyro_resolution``), and held for ``hold_samples`` loop
samples (an output rate slower than the controller's; sensors ``polled`` in turn on one bus each
take their value at their own instant of the output period, :meth:`Sensors.poll_phases`).  The order
is delay, noise, quantisation, hold.  :class:`SensorChain` is the reference (pure Python) loop's; the compiled loop runs the same
steps.
"""

from __future__ import annotations

import numpy as np


__all__ = ["SensorChain", "quantised"]


def quantised(v: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``v`` rounded to the resolution ``q`` of each reading (0: not rounded)."""
    out = np.array(v, dtype=float)
    on = q > 0.0
    out[on] = np.round(out[on] / q[on]) * q[on]
    return out


class SensorChain:
    """Stateful per-sample sensor model for the reference (pure Python) loop.

    Parameters
    ----------
    sensors : Sensors
    dt : float
        Loop sample period [s].
    n_samples : int
        Samples the run will take (for the noise draw).
    noise : numpy.ndarray, optional
        ``(n_samples, n_readings)`` noise on the readings [rad] (default: ``sensors.noise_samples``; the
        loop passes the same draw as the compiled loop).
    onboard : OnBoard, optional
        The sensors' own computation: :meth:`read` is then given what they sense (the rows of
        the plant's sensor signals) and steps it.
    """

    def __init__(self, sensors, dt: float, n_samples: int, noise: np.ndarray | None = None, onboard=None):
        self.onboard = onboard
        self.delay = sensors.delay_samples(dt)
        self.hold = sensors.hold_samples(dt)
        self.phase = sensors.poll_phases(dt)
        self.q = np.asarray(sensors.resolutions(), dtype=float)
        self.rounded = self.q > 0.0
        self.noise = sensors.noise_samples(n_samples) if noise is None else np.asarray(noise, dtype=float)
        self.history: list[np.ndarray] = []
        self.last = np.zeros(sensors.n_readings)

    def read(self, k: int, true_angles: np.ndarray) -> np.ndarray:
        """Readings [rad] at sample ``k`` given what the sensors see at that sample [rad] (the true
        absolute angles for ``ideal``, the static reading plus the sensor dynamics' output else)."""
        seen = np.array(true_angles, dtype=float)
        self.history.append(self.onboard.step(k, seen) if self.onboard is not None else seen)
        # each reading at its own instant of the output period (all at one with no polling), all at k = 0
        take = (k == 0) | ((k >= self.phase) & ((k - self.phase) % self.hold == 0))
        if not take.any():
            return self.last.copy()
        value = self.history[max(k - self.delay, 0)] + self.noise[k]
        if self.rounded.any():
            value = quantised(value, self.q)
        self.last = np.where(take, value, self.last)
        return self.last.copy()
