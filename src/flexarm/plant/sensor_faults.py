"""Sensor faults injected into a simulation: dropouts, NaN frames, a stuck sensor; seeded.

What a serial inclinometer does on a machine, as the arm file's ``[sensors]`` describes it:

- **dropouts**: each sensor, independently, starts a dropout with probability ``dropout_rate dt``
  per sample (a Poisson rate [1/s]); during a dropout of ``dropout_burst`` [s] (at least one
  sample) it reads NaN (the frame did not arrive, the driver has no number);
- **NaN frames**: with probability ``nan_frame_rate dt`` per sample the whole frame (all three
  sensors) is NaN for one sample;
- **a stuck sensor**: sensor ``stuck_sensor`` (1 rod 1, 2 A2, 3 tip; 0 none) repeats the reading
  it had at ``stuck_at`` [s] for ``stuck_for`` [s] (0: to the end of the run).

Dropouts and NaN frames start only within ``[faults_from, faults_until)`` [s] (``faults_until = 0``:
to the end), so a run can show the recovery once they end.  The whole run's plan is drawn at once
from ``numpy.random.default_rng([seed, 0xFA17])`` (``seed`` the sensors' seed), so a run is
reproducible and the compiled and the reference loop inject the same faults: the plan is a
``(samples, 3)`` array of codes, :data:`PASS`, :data:`DROP` (NaN) or :data:`STUCK`, and
:func:`inject` applies one sample of it after the sensor chain (delay, noise, quantisation, hold),
in both loops (the compiled loop runs this very function, numba-compiled).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = ["SensorFaults", "faults_from_arm", "inject", "PASS", "DROP", "STUCK", "NO_FAULTS"]

#: Plan codes.
PASS, DROP, STUCK = 0.0, 1.0, 2.0


@dataclass(frozen=True)
class SensorFaults:
    """The faults to inject (module text); rates [1/s], times [s].

    Attributes
    ----------
    dropout_rate : float
        Dropouts started per second, per sensor.
    dropout_burst : float
        Length of each dropout [s] (at least one sample).
    nan_frame_rate : float
        Whole NaN frames per second.
    stuck_sensor : int
        1, 2, 3 (rod 1, A2, tip) or 0 for none.
    stuck_at : float
        When it sticks [s].
    stuck_for : float
        For how long [s] (0: to the end of the run).
    faults_from, faults_until : float
        Window of the random faults [s] (``faults_until = 0``: to the end of the run).
    seed : int
        Seed of the plan (the sensors' noise seed; the plan uses its own stream).
    """

    dropout_rate: float = 0.0
    dropout_burst: float = 0.0
    nan_frame_rate: float = 0.0
    stuck_sensor: int = 0
    stuck_at: float = 0.0
    stuck_for: float = 0.0
    faults_from: float = 0.0
    faults_until: float = 0.0
    seed: int = 0

    def __post_init__(self):
        for name in ("dropout_rate", "dropout_burst", "nan_frame_rate", "stuck_at", "stuck_for", "faults_from",
                     "faults_until"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v >= 0.0):
                raise ConfigError(f"sensors.{name}", v, "a finite number >= 0")
        s = self.stuck_sensor
        if isinstance(s, bool) or not isinstance(s, (int, np.integer)) or not 0 <= s <= 3:
            raise ConfigError("sensors.stuck_sensor", s, "0 (none) or the stuck sensor 1, 2, 3 (rod 1, A2, tip)")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ConfigError("sensors.seed", self.seed, "a whole number >= 0")

    @property
    def none(self) -> bool:
        """No fault at all."""
        return self.dropout_rate == 0.0 and self.nan_frame_rate == 0.0 and self.stuck_sensor == 0

    def plan(self, n_samples: int, dt: float) -> np.ndarray:
        """``(n_samples, 3)`` codes (:data:`PASS`, :data:`DROP`, :data:`STUCK`) for a loop of period ``dt`` [s]."""
        code = np.zeros((n_samples, 3))
        if self.none:
            return code
        rng = np.random.default_rng([int(self.seed), 0xFA17])
        lo = int(round(self.faults_from / dt))
        hi = n_samples if self.faults_until == 0.0 else min(n_samples, int(round(self.faults_until / dt)))
        window = max(hi - lo, 0)
        starts = rng.random((window, 3)) < min(self.dropout_rate * dt, 1.0)
        frames = rng.random(window) < min(self.nan_frame_rate * dt, 1.0)
        burst = max(1, int(round(self.dropout_burst / dt)))
        for k, i in zip(*np.nonzero(starts)):
            code[lo + k:min(lo + k + burst, hi), i] = DROP
        code[lo + np.nonzero(frames)[0], :] = DROP
        if self.stuck_sensor:
            k0 = int(round(self.stuck_at / dt))
            k1 = n_samples if self.stuck_for == 0.0 else int(round((self.stuck_at + self.stuck_for) / dt))
            code[k0:k1, self.stuck_sensor - 1] = STUCK
        return code

    def describe(self) -> str:
        """One line (for logs and reports)."""
        if self.none:
            return "none"
        parts = []
        if self.dropout_rate:
            parts.append(f"dropouts {self.dropout_rate:g}/s of {self.dropout_burst:g} s")
        if self.nan_frame_rate:
            parts.append(f"NaN frames {self.nan_frame_rate:g}/s")
        if self.dropout_rate or self.nan_frame_rate:
            parts.append(f"from {self.faults_from:g} s" + (f" to {self.faults_until:g} s" if self.faults_until else ""))
        if self.stuck_sensor:
            parts.append(f"sensor {self.stuck_sensor} stuck at {self.stuck_at:g} s"
                         + (f" for {self.stuck_for:g} s" if self.stuck_for else ""))
        return ", ".join(parts)


#: No faults.
NO_FAULTS = SensorFaults()


def faults_from_arm(arm) -> SensorFaults:
    """The arm file's ``[sensors]`` fault options (none when the arm has none)."""
    s = arm.sensors
    return SensorFaults(getattr(s, "dropout_rate", 0.0), getattr(s, "dropout_burst", 0.0),
                        getattr(s, "nan_frame_rate", 0.0), int(getattr(s, "stuck_sensor", 0)),
                        getattr(s, "stuck_at", 0.0), getattr(s, "stuck_for", 0.0), getattr(s, "faults_from", 0.0),
                        getattr(s, "faults_until", 0.0), int(s.seed))


def inject(code, meas, held):
    """One sample: the readings ``meas`` (3,) [rad] after the plan's codes ``code`` (3,) (NaN for a
    dropout, the reading held in ``held`` (3,) for a stuck sensor: ``held`` keeps it from the
    sample the sensor stuck).  ``held[i]`` is NaN while sensor ``i`` is not stuck."""
    for i in range(3):
        c = code[i]
        if c == 2.0:
            if held[i] != held[i]:  # NaN: the first stuck sample
                held[i] = meas[i]
            meas[i] = held[i]
        else:
            held[i] = math.nan
            if c == 1.0:
                meas[i] = math.nan
