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

from ..arm import SensorFaultSpec
from ..errors import ConfigError

__all__ = ["SensorFaults", "faults_from_arm", "inject", "PASS", "DROP", "STUCK", "NO_FAULTS"]

#: Plan codes.
PASS, DROP, STUCK = 0.0, 1.0, 2.0


@dataclass(frozen=True)
class SensorFaults:
    """The faults of one run: the arm file's :class:`~flexarm.arm.SensorFaultSpec` and the plan's seed.

    Attributes
    ----------
    spec : SensorFaultSpec
        What to inject (module text; rates [1/s], times [s]), checked when it was built.
    seed : int
        Seed of the plan (the sensors' noise seed; the plan uses its own stream).
    """

    spec: SensorFaultSpec
    seed: int

    def __post_init__(self):
        if not isinstance(self.spec, SensorFaultSpec):
            raise ConfigError("sensors.faults", type(self.spec).__name__, "a SensorFaultSpec (flexarm.arm)")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ConfigError("sensors.seed", self.seed, "a whole number >= 0")

    @classmethod
    def of(cls, sensors) -> "SensorFaults":
        """The faults of a :class:`~flexarm.arm.SensorSpec` (its ``faults`` and its ``seed``)."""
        return cls(sensors.faults, int(sensors.seed))

    @property
    def none(self) -> bool:
        """No fault at all."""
        return self.spec.none

    def plan(self, n_samples: int, dt: float) -> np.ndarray:
        """``(n_samples, 3)`` codes (:data:`PASS`, :data:`DROP`, :data:`STUCK`) for a loop of period ``dt`` [s]."""
        f = self.spec
        code = np.zeros((n_samples, 3))
        if self.none:
            return code
        rng = np.random.default_rng([int(self.seed), 0xFA17])
        lo = int(round(f.faults_from / dt))
        hi = n_samples if f.faults_until == 0.0 else min(n_samples, int(round(f.faults_until / dt)))
        window = max(hi - lo, 0)
        starts = rng.random((window, 3)) < min(f.dropout_rate * dt, 1.0)
        frames = rng.random(window) < min(f.nan_frame_rate * dt, 1.0)
        burst = max(1, int(round(f.dropout_burst / dt)))
        for k, i in zip(*np.nonzero(starts)):
            code[lo + k:min(lo + k + burst, hi), i] = DROP
        code[lo + np.nonzero(frames)[0], :] = DROP
        if f.stuck_sensor:
            k0 = int(round(f.stuck_at / dt))
            k1 = n_samples if f.stuck_for == 0.0 else int(round((f.stuck_at + f.stuck_for) / dt))
            code[k0:k1, f.stuck_sensor - 1] = STUCK
        return code

    def describe(self) -> str:
        """One line (for logs and reports)."""
        if self.none:
            return "none"
        f = self.spec
        parts = []
        if f.dropout_rate:
            parts.append(f"dropouts {f.dropout_rate:g}/s of {f.dropout_burst:g} s")
        if f.nan_frame_rate:
            parts.append(f"NaN frames {f.nan_frame_rate:g}/s")
        if f.dropout_rate or f.nan_frame_rate:
            parts.append(f"from {f.faults_from:g} s" + (f" to {f.faults_until:g} s" if f.faults_until else ""))
        if f.stuck_sensor:
            parts.append(f"sensor {f.stuck_sensor} stuck at {f.stuck_at:g} s"
                         + (f" for {f.stuck_for:g} s" if f.stuck_for else ""))
        return ", ".join(parts)


#: No faults.
NO_FAULTS = SensorFaults(SensorFaultSpec(), 0)


def faults_from_arm(arm) -> SensorFaults:
    """The faults the arm file's ``[sensors]`` asks for (none when it asks for none)."""
    return SensorFaults.of(arm.sensors)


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
