"""What a controller does with a sensor reading it cannot trust: the one sensor-fault policy.

Every flexarm controller (in Python, in the compiled loop, and in the exported C) passes each
sample's three tilt readings [rad] (rod 1, A2, tip) through the same guard before anything reaches
its state.  The policy, per sample ``k`` and sensor ``i``:

1. **Rejected readings.**  A reading is *faulty* when it is not finite (NaN, +-inf), when it is
   outside the plausible range ``|a_i| <= angle_limit`` (default 90 deg: no sensor of the arm
   points beyond the vertical), or when it moved from the sensor's last valid reading by more than
   the arm can move in the time since::

       |a_i - last_i| > jump * (age_i + 1) + jump0,
       jump  = max_rate * max(dt, sensor_period)     [rad per sample]
       jump0 = 6 noise + 2 quantisation + 1e-9 rad   (what noise and rounding add to one change)

   ``age_i`` is the number of samples since sensor ``i``'s last valid reading, so a sensor that
   comes back after a dropout may have moved as far as the arm could move meanwhile.
   :meth:`SensorFaultPolicy.for_arm` sets ``max_rate = 10 sqrt(3 g / L)`` [rad/s], ``L`` the arm's
   length (root + beam): ten times the angular rate a rigid rod of the arm's length reaches falling
   about O from the horizontal to the vertical (24.5 rad/s on the paper arm, whose fastest reading
   in the impact experiment changes at 7.4 rad/s).  For sensors that do not read the true angle
   (``[sensors] kind`` static or dynamic: their tilt comes from the specific force and swings with
   the arm's acceleration), the jump test is off and the range is atan2's, +-180 deg.
   A faulty reading is *not fed* to the
   controller: it sees the sensor's last valid reading instead (a hold), or, for a controller with
   an observer of the three readings (the LQG family: ``prediction_rows``, ``Cp``), its observer's
   prediction of that reading for this sample, ``theta_ref_i + Cp_i . x_c`` (:func:`predict_faulty`;
   the estimator then coasts on its model for that sensor); the sample counts as faulty.
2. **A stuck sensor.**  A sensor whose reading stays within ``stuck_band = noise / 4`` of itself
   for ``stuck_time`` while another sensor moves (changes by more than
   ``move_band = max(3 noise + quantisation, move_min)`` within that time) is *stuck*; its
   samples are faulty.  A noise-free quantised sensor may legitimately read a constant, so with
   ``noise = 0`` and ``quantisation > 0`` the test is off; with neither, "no change" means the
   identical number.
3. **Safe mode.**  After ``fault_time`` of consecutive faulty samples (``n_fault`` samples), or
   as soon as a sensor is stuck, the controller outputs the **safe command**
   :data:`SAFE_COMMAND` ``= 0``: no torque increment, the drive holds the static holding torque
   (hold the drive).  Its state is frozen meanwhile.  The same safe command, with the state
   restarted, answers a command that is not finite (a controller state that overflowed).
4. **Recovery without reset().**  After ``recover_time`` of consecutive valid samples
   (``n_recover``) the controller leaves safe mode by itself: its state restarts bumplessly from
   the current (valid) readings with the command in force (the safe command), exactly as
   ``reset(angles, 0.0)`` would, and the status reports :data:`RECOVERED` for that sample.

A controller that was reset with an untrusted reading starts in safe mode (its state from the
target angles).  The status word each step returns (``step_checked``; ``status`` afterwards) is
the OR of the bits :data:`FAULT_1` .. :data:`COMMAND_FAULT`.

The guard is written as pure functions on small float arrays (:func:`guard_reset`,
:func:`guard_step`: the parameters :func:`SensorFaultPolicy.parameters` and the state of
:data:`GUARD_SIZE` numbers), so that the compiled loop runs *these functions* (numba-compiled,
:mod:`flexarm.sim._kernel`), and the C export writes the same steps in C
(:mod:`flexarm.controllers.export`); the tests hold the three together on faulty streams.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = ["SensorFaultPolicy", "DEFAULT_POLICY", "SensorStatus", "SAFE_COMMAND", "FAULT_1", "FAULT_2", "FAULT_3",
           "STUCK", "SAFE", "RECOVERED", "COMMAND_FAULT", "STATUS_BITS", "GUARD_SIZE", "PARAM_SIZE", "new_guard",
           "guard_reset", "guard_step", "predict_faulty", "describe_status"]

#: The safe command [N m]: no torque increment about the static holding torque (hold the drive).
SAFE_COMMAND = 0.0

#: Status bits: sensor 1 (rod 1), 2 (A2), 3 (tip) rejected this sample.
FAULT_1, FAULT_2, FAULT_3 = 1, 2, 4
#: A sensor is judged stuck.
STUCK = 8
#: The command is the safe command (safe mode).
SAFE = 16
#: Safe mode ended this sample: the state restarted from the current readings.
RECOVERED = 32
#: The controller's own command was not finite: safe command, state restarted.
COMMAND_FAULT = 64
#: Every bit by name (for messages and the C header).
STATUS_BITS = {"FAULT_1": FAULT_1, "FAULT_2": FAULT_2, "FAULT_3": FAULT_3, "STUCK": STUCK, "SAFE": SAFE,
               "RECOVERED": RECOVERED, "COMMAND_FAULT": COMMAND_FAULT}

# --- the parameter vector (float64), see SensorFaultPolicy.parameters
P_ANGLE_LIMIT, P_JUMP, P_JUMP0, P_STUCK_BAND, P_MOVE_BAND, P_N_FAULT, P_N_STUCK, P_N_RECOVER = range(8)
PARAM_SIZE = 8
# --- the guard's state (float64): per sensor i, offsets + i
G_LAST, G_AGE, G_STUCK_REF, G_STUCK_N, G_MOVE_REF, G_MOVE_N = 0, 3, 6, 9, 12, 15
G_FAULTS, G_CLEAN, G_SAFE, G_TOTAL, G_SAFE_N = 18, 19, 20, 21, 22
GUARD_SIZE = 23
#: "Never" for the counters (stuck test off): larger than any run, exact in a double.
NEVER = 1.0e15


#: ``max_rate`` [rad/s] for sensors that do not read the true angle: the jump test is off.
NON_IDEAL_MAX_RATE = 1e6


@dataclass(frozen=True)
class SensorFaultPolicy:
    """The numbers of the sensor-fault policy (module text); times in s, angles in rad.

    Attributes
    ----------
    angle_limit : float
        Largest plausible |reading| [rad] (default 90 deg).
    max_rate : float
        Fastest a tilt angle of the arm can change [rad/s] (:meth:`for_arm` derives it).
    sensor_period : float or None
        The sensors' own sample period [s] when slower than the loop (a reading then changes once
        per sensor period); None = the loop's.
    noise : float
        Standard deviation of the sensors' noise [rad].
    quantisation : float
        Their resolution [rad].
    fault_time : float
        Consecutive faulty time before safe mode [s] (default 0.05 s).
    stuck_time : float
        Time without change (while another sensor moves) that makes a sensor stuck [s] (0.2 s).
    recover_time : float
        Consecutive valid time that ends safe mode [s] (0.02 s).
    move_min : float
        Smallest change that counts as another sensor moving [rad] (1e-4 rad).
    """

    angle_limit: float = math.pi / 2
    max_rate: float = 30.0
    sensor_period: float | None = None
    noise: float = 0.0
    quantisation: float = 0.0
    fault_time: float = 0.05
    stuck_time: float = 0.2
    recover_time: float = 0.02
    move_min: float = 1.0e-4

    def __post_init__(self):
        checks = (("angle_limit", 0.0, math.pi), ("max_rate", 0.0, 1e6), ("fault_time", 0.0, 1e3),
                  ("stuck_time", 0.0, 1e3), ("recover_time", 0.0, 1e3), ("move_min", 0.0, 1.0))
        for name, lo, hi in checks:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and lo < v <= hi):
                raise ConfigError(f"fault_policy.{name}", v, f"a number in ({lo:g}, {hi:g}]")
        for name in ("noise", "quantisation"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and 0.0 <= v <= 1.0):
                raise ConfigError(f"fault_policy.{name}", v, "a number in [0, 1] rad")
        p = self.sensor_period
        if p is not None and not (isinstance(p, (int, float)) and 0.0 < p <= 10.0):
            raise ConfigError("fault_policy.sensor_period", p, "a period in (0, 10] s, or None")

    @classmethod
    def for_arm(cls, arm, **changes) -> "SensorFaultPolicy":
        """The policy for ``arm`` (an :class:`~flexarm.arm.ArmSpec`): its sensors' noise,
        resolution and period, ``max_rate = 10 sqrt(3 g / (root + beam length))``; ``changes``
        override any field."""
        length = float(arm.root.length + arm.beam.length)
        fields = {"max_rate": 10.0 * math.sqrt(3.0 * float(arm.gravity) / length),
                  "sensor_period": float(_sensor_period(arm.sensors)), "noise": float(arm.sensors.noise),
                  "quantisation": float(arm.sensors.quantisation)}
        if getattr(arm.sensors, "kind", "ideal") != "ideal":
            # an inclinometer that reads specific force (alone, or fused with a gyro) swings with the
            # arm's acceleration, far beyond the rate of the true angle: only the reading's own range
            # (atan2's, +-180 deg) and finiteness tell a fault; the jump test is off
            fields.update(angle_limit=math.pi, max_rate=NON_IDEAL_MAX_RATE)
        fields.update(changes)
        return cls(**fields)

    def counts(self, dt: float) -> tuple[int, int, int]:
        """``(n_fault, n_stuck, n_recover)`` in samples of ``dt`` [s] (each >= 1; ``n_stuck`` 0: off)."""
        def n(t):
            return max(1, int(math.ceil(t / dt - 1e-9)))
        stuck_off = self.noise == 0.0 and self.quantisation > 0.0
        return n(self.fault_time), (0 if stuck_off else n(self.stuck_time)), n(self.recover_time)

    def parameters(self, dt: float) -> np.ndarray:
        """The parameter vector the guard functions read, for a loop of period ``dt`` [s]."""
        if not (math.isfinite(dt) and dt > 0):
            raise ConfigError("dt", dt, "a sample period > 0 s")
        period = dt if self.sensor_period is None else max(dt, self.sensor_period)
        n_fault, n_stuck, n_recover = self.counts(dt)
        p = np.empty(PARAM_SIZE)
        p[P_ANGLE_LIMIT] = self.angle_limit
        p[P_JUMP] = self.max_rate * period
        p[P_JUMP0] = 6.0 * self.noise + 2.0 * self.quantisation + 1e-9
        p[P_STUCK_BAND] = self.noise / 4.0
        p[P_MOVE_BAND] = max(3.0 * self.noise + self.quantisation, self.move_min)
        p[P_N_FAULT] = n_fault
        p[P_N_STUCK] = NEVER if n_stuck == 0 else n_stuck
        p[P_N_RECOVER] = n_recover
        return p

    def describe(self, dt: float) -> str:
        """One line: the policy's numbers at ``dt`` (for headers and reports)."""
        p = self.parameters(dt)
        n_fault, n_stuck, n_recover = self.counts(dt)
        stuck = "off" if n_stuck == 0 else f"{n_stuck} samples within {p[P_STUCK_BAND]:.3g} rad"
        return (f"|angle| <= {p[P_ANGLE_LIMIT]:.6g} rad, jump <= {p[P_JUMP]:.6g} rad/sample + {p[P_JUMP0]:.3g} rad, "
                f"safe after {n_fault} faulty samples, stuck {stuck}, recover after {n_recover} valid samples")


#: The policy of a controller built without an arm (a design function called directly).
DEFAULT_POLICY = SensorFaultPolicy()


@dataclass(frozen=True)
class SensorStatus:
    """A status word read out (``word``: the OR of the status bits)."""

    word: int

    @property
    def faulty_sensors(self) -> tuple[int, ...]:
        """Sensors (1, 2, 3) whose reading was rejected."""
        return tuple(i + 1 for i in range(3) if self.word & (1 << i))

    @property
    def safe(self) -> bool:
        """The command was the safe command."""
        return bool(self.word & SAFE)

    @property
    def stuck(self) -> bool:
        return bool(self.word & STUCK)

    @property
    def recovered(self) -> bool:
        return bool(self.word & RECOVERED)

    def __str__(self) -> str:
        return describe_status(self.word)


def describe_status(word: int) -> str:
    """The names of the bits set in ``word`` ("OK" for none)."""
    names = [n for n, b in STATUS_BITS.items() if int(word) & b]
    return "|".join(names) if names else "OK"


def transparent_parameters() -> np.ndarray:
    """Parameters under which the guard never rejects a finite reading and never goes safe (for a
    controller object that brings no policy of its own)."""
    p = np.empty(PARAM_SIZE)
    p[:] = (math.inf, math.inf, math.inf, 0.0, math.inf, NEVER, NEVER, 1.0)
    return p


def new_guard() -> np.ndarray:
    """A guard state (to be set by :func:`guard_reset`)."""
    return np.zeros(GUARD_SIZE)


# ----------------------------------------------------------------------------------------------
# The pure functions.  Plain loops on float64 arrays and math only: numba compiles these very
# functions for the compiled loop (flexarm.sim._kernel), and the C export writes the same steps.
# ----------------------------------------------------------------------------------------------


def guard_reset(reading, fallback, p, g, out):
    """Start the guard from a first ``reading`` (3,) [rad]; ``fallback`` (3,) stands in for a reading
    that is not plausible (then the guard starts in safe mode).  Writes the reading to use to
    ``out`` (3,) and returns the status word."""
    word = 0
    for i in range(3):
        v = reading[i]
        if math.isfinite(v) and abs(v) <= p[P_ANGLE_LIMIT]:
            g[G_LAST + i] = v
            g[G_AGE + i] = 0.0
        else:
            g[G_LAST + i] = fallback[i]
            g[G_AGE + i] = NEVER
            word |= 1 << i
        g[G_STUCK_REF + i] = g[G_LAST + i]
        g[G_STUCK_N + i] = 0.0
        g[G_MOVE_REF + i] = g[G_LAST + i]
        g[G_MOVE_N + i] = NEVER
        out[i] = g[G_LAST + i]
    g[G_FAULTS] = 0.0
    g[G_CLEAN] = 0.0
    g[G_TOTAL] = 0.0
    g[G_SAFE_N] = 0.0
    g[G_SAFE] = 0.0
    if word != 0:
        g[G_SAFE] = 1.0
        g[G_FAULTS] = 1.0
        g[G_TOTAL] = 1.0
        word |= SAFE
    return word


def guard_step(reading, p, g, out):
    """One sample: the three readings [rad] -> ``out`` (3,), the readings the controller may use
    (the last valid one of each faulty sensor), and the status word (module text)."""
    word = 0
    for i in range(3):
        v = reading[i]
        ok = math.isfinite(v) and abs(v) <= p[P_ANGLE_LIMIT]
        if ok:
            bound = p[P_JUMP] * (g[G_AGE + i] + 1.0) + p[P_JUMP0]
            ok = abs(v - g[G_LAST + i]) <= bound
        if ok:
            g[G_LAST + i] = v
            g[G_AGE + i] = 0.0
            if abs(v - g[G_STUCK_REF + i]) > p[P_STUCK_BAND]:
                g[G_STUCK_REF + i] = v
                g[G_STUCK_N + i] = 0.0
            else:
                g[G_STUCK_N + i] += 1.0
            if abs(v - g[G_MOVE_REF + i]) > p[P_MOVE_BAND]:
                g[G_MOVE_REF + i] = v
                g[G_MOVE_N + i] = 0.0
            else:
                g[G_MOVE_N + i] += 1.0
        else:
            if g[G_AGE + i] < NEVER:
                g[G_AGE + i] += 1.0
            g[G_MOVE_N + i] += 1.0
            word |= 1 << i
        out[i] = g[G_LAST + i]
    for i in range(3):
        if g[G_STUCK_N + i] >= p[P_N_STUCK]:
            for j in range(3):
                if j != i and g[G_MOVE_N + j] < p[P_N_STUCK]:
                    word |= STUCK | (1 << i)
    if word != 0:
        g[G_FAULTS] += 1.0
        g[G_CLEAN] = 0.0
        g[G_TOTAL] += 1.0
    else:
        g[G_FAULTS] = 0.0
        g[G_CLEAN] += 1.0
    if g[G_SAFE] == 0.0:
        if g[G_FAULTS] >= p[P_N_FAULT] or (word & STUCK) != 0:
            g[G_SAFE] = 1.0
    elif g[G_CLEAN] >= p[P_N_RECOVER]:
        g[G_SAFE] = 0.0
        word |= RECOVERED
    if g[G_SAFE] != 0.0:
        word |= SAFE
        g[G_SAFE_N] += 1.0
    return word


def _sensor_period(sensors) -> float:
    """The sensors' own output period [s]: ``1 / output_rate`` when they are slower than the loop."""
    rate = getattr(sensors, "output_rate", None)
    return 1.0 / rate if rate else sensors.dt


def predict_faulty(word, Cp, xc, theta_ref, clean):
    """The observer's prediction ``theta_ref_i + Cp[i] . xc`` [rad] in ``clean[i]`` for each sensor
    ``i`` the status ``word`` rejects (not in safe mode: the state is frozen then)."""
    if word & SAFE:
        return
    for i in range(3):
        if word & (1 << i):
            acc = theta_ref[i]
            for j in range(xc.shape[0]):
                acc += Cp[i, j] * xc[j]
            clean[i] = acc
