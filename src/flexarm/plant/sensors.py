"""The three tilt sensors (rod 1, A2, tip): what they measure, sampling, noise, quantisation, delay.

**What a sensor measures** (``Sensors.kind``, :data:`SENSOR_KINDS`):

- ``"ideal"`` (the default): the true absolute angle of its section.
- ``"static"``: an accelerometer-only inclinometer: ``atan2`` of the specific force in its own
  frame (:mod:`flexarm.plant.inertial`) behind its internal first-order low-pass ``filter_hz``.
  It reads the angle at rest and is corrupted by the arm's own acceleration while it moves (to
  first order by ``a_x / g``, ``a_x`` the horizontal acceleration of its point).
- ``"dynamic"``: a gyro-fused ("dynamic") inclinometer: the same accelerometer tilt ``theta_a``
  and the gyro's rate ``w`` (same internal low-pass) fused on board by a complementary filter of
  crossover time ``fusion_time`` ``T``: ``theta' = w + (theta_a - theta) / T``, i.e. the gyro
  above ``1 / (2 pi T)`` and the accelerometer below.  (A steady-state Kalman filter of the angle
  driven by the gyro, with the accelerometer tilt as its measurement, is exactly this filter with
  ``T`` = accelerometer tilt noise density / gyro noise density; vendors pick ``T`` larger so that
  vibration does not leak in.)

Both are linear time-invariant systems driven by the test arm's linear inertial outputs
(:func:`sensor_dynamics`): the simulation appends their states to the plant's, discretised
exactly with it, so the internal filter, the fusion and the acceleration error cost no change of
the loop.  ``atan2`` is linearised about the static reading there, which is of the order the test
arm itself is (its kinematics are first order: the centripetal terms, like the curvature of
``atan2``, are second order; ``atan(a/g)`` and ``a/g`` differ by 10 % of the acceleration error at
0.6 g).  The noise of the accelerometers and the gyros (white, given as densities) and the gyro
biases pass through the same filters and are added to the reading (:func:`reading_noise`): by
superposition this is exact for the linear chain.

**How it reaches the controller** (every kind): every sample ``k`` of the loop, sensor ``i``'s
output is delayed by ``delay_samples`` samples (the bus latency), plus white Gaussian noise
``noise``, rounded to the resolution, and held for ``hold_samples`` loop samples (an output rate
``rate`` slower than the controller's).  The order is delay, noise, quantisation, hold.  Noise is
drawn once for the whole run from ``numpy.random.default_rng(seed)``, so a run is reproducible and
the compiled loop and the reference loop see the same numbers.

Presets (:data:`PRESETS`, ``--sensors``) hold datasheet-like values with their sources.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError

__all__ = ["Sensors", "sensors_from_arm", "SensorChain", "SENSOR_KINDS", "PRESETS", "preset",
           "SensorDynamics", "sensor_dynamics", "reading_noise", "gyro_biases", "arm_with_sensors"]

#: What a sensor measures (module text).
SENSOR_KINDS = ("ideal", "static", "dynamic")


@dataclass(frozen=True)
class Sensors:
    """Tilt-sensor model (module text).

    Attributes
    ----------
    rate : float or None
        Output rate of the sensors [Hz]; None samples at the loop rate.
    noise : float
        Standard deviation of white noise on the output angle [rad].
    quantisation : float
        Resolution of the output [rad]; 0 is none.
    delay : float
        Transport delay (bus latency) [s], rounded to whole loop samples.
    seed : int
        Seed of the noise.
    kind : str
        One of :data:`SENSOR_KINDS`: ``"ideal"``, ``"static"``, ``"dynamic"``.
    filter_hz : float
        Cutoff of the internal first-order low-pass of the accelerometer and gyro [Hz]
        (``static``, ``dynamic``).
    fusion_time : float
        Crossover time constant ``T`` of the on-board complementary filter [s] (``dynamic``).
    accel_noise : float
        Accelerometer noise density per axis [(m/s^2)/sqrt(Hz)].
    gyro_noise : float
        Gyro rate noise density [(rad/s)/sqrt(Hz)] (``dynamic``).
    gyro_bias : float
        Standard deviation of each gyro's constant bias [rad/s], drawn per sensor from ``seed``
        (``dynamic``: the complementary filter turns it into an angle offset ``bias * T``).
    misalignment : float
        Mounting misalignment of each sensor's frame from the local beam tangent [rad]: a
        constant offset of the reading (``static``, ``dynamic``).
    """

    rate: float | None = None
    noise: float = 0.0
    quantisation: float = 0.0
    delay: float = 0.0
    seed: int = 0
    kind: str = "ideal"
    filter_hz: float = 10.0
    fusion_time: float = 1.0
    accel_noise: float = 0.0
    gyro_noise: float = 0.0
    gyro_bias: float = 0.0
    misalignment: float = 0.0

    def __post_init__(self):
        if self.rate is not None and not self.rate > 0.0:
            raise ConfigError("sensors.rate", self.rate, "a rate > 0 Hz or None")
        if self.kind not in SENSOR_KINDS:
            raise ConfigError("sensors.kind", self.kind, "one of " + ", ".join(f'"{k}"' for k in SENSOR_KINDS))
        for name in ("noise", "quantisation", "delay", "accel_noise", "gyro_noise", "gyro_bias"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0.0):
                raise ConfigError(f"sensors.{name}", v, "a finite number >= 0")
        for name in ("filter_hz", "fusion_time"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0.0):
                raise ConfigError(f"sensors.{name}", v, "a finite number > 0")
        if not (np.isfinite(self.misalignment) and abs(self.misalignment) < np.pi / 2):
            raise ConfigError("sensors.misalignment", self.misalignment, "a finite angle below 90 deg [rad]")

    @property
    def ideal(self) -> bool:
        """True angles with no noise, quantisation or delay."""
        return self.kind == "ideal" and self.noise == 0.0 and self.quantisation == 0.0 and self.delay == 0.0

    @property
    def dynamics(self) -> tuple:
        """What decides the sensors' linear dynamics (:func:`sensor_dynamics`); ``()`` for ``ideal``."""
        if self.kind == "ideal":
            return ()
        return (self.kind, float(self.filter_hz), float(self.misalignment),
                float(self.fusion_time) if self.kind == "dynamic" else None)

    def delay_samples(self, dt: float) -> int:
        """Delay in loop samples of ``dt`` [s]."""
        return int(round(self.delay / dt))

    def hold_samples(self, dt: float) -> int:
        """Loop samples per sensor sample (1 when the sensor is as fast as the loop or faster)."""
        if self.rate is None:
            return 1
        return max(1, int(round(1.0 / (self.rate * dt))))

    def noise_samples(self, n_samples: int) -> np.ndarray:
        """``(n_samples, 3)`` white output noise [rad], drawn from the seeded generator."""
        if self.noise == 0.0:
            return np.zeros((n_samples, 3))
        return np.random.default_rng(self.seed).normal(0.0, self.noise, (n_samples, 3))


_DEG = np.pi / 180.0
_UG = 9.80665e-6

#: The packaged sensor presets: kind and datasheet-like values.  Sources: the Murata SCL3300
#: datasheet (3-axis inclinometer: inclination modes with a 10 Hz low-pass, noise density about
#: 0.001 deg/sqrt(Hz), i.e. about 17 ug/sqrt(Hz)); vendors' pages of CANopen / RS485 dynamic
#: inclinometers (QG65D-class: gyro-fused, 100 Hz output, 10-50 ms latency, gyro bias
#: 0.05-0.5 deg/s, resolution 0.01 deg).  Values not taken from a datasheet are ASSUMED (the
#: table in docs/sensors.md marks each one).
PRESETS: MappingProxyType[str, Sensors] = MappingProxyType({
    "ideal": Sensors(),
    # SCL3300-class element in a packaged static inclinometer
    "static": Sensors(kind="static", filter_hz=10.0,            # SCL3300 inclination mode: 10 Hz LPF
                      accel_noise=17.0 * _UG,                   # SCL3300: ~0.001 deg/sqrt(Hz)
                      rate=100.0,                               # ASSUMED: a packaged bus sensor
                      delay=0.010,                              # ASSUMED: bus latency
                      quantisation=0.01 * _DEG,                 # typical packaged output resolution
                      seed=1),
    # QG65D-class dynamic (gyro-fused) CANopen inclinometer
    "dynamic": Sensors(kind="dynamic", filter_hz=40.0,          # ASSUMED: internal LPF ahead of fusion
                       fusion_time=1.0,                         # ASSUMED: crossover 0.16 Hz
                       accel_noise=17.0 * _UG,                  # SCL3300-class element
                       gyro_noise=0.01 * _DEG,                  # ASSUMED: MEMS gyro ~0.01 deg/s/sqrt(Hz)
                       gyro_bias=0.1 * _DEG,                    # vendor range 0.05-0.5 deg/s
                       rate=100.0,                              # vendors: 100 Hz output
                       delay=0.015,                             # vendors: 10-50 ms; the 10-20 ms
                       quantisation=0.01 * _DEG,                # vendors: 0.01 deg resolution
                       seed=1),
})


def preset(name: str) -> Sensors:
    """The :data:`PRESETS` entry ``name``."""
    if name not in PRESETS:
        raise ConfigError("--sensors", name, "one of " + ", ".join(PRESETS))
    return PRESETS[name]


def arm_with_sensors(arm: ArmSpec, sensors: Sensors | str) -> ArmSpec:
    """``arm`` with its ``[sensors]`` replaced by ``sensors`` (or the preset of that name); the loop
    rate stays the arm's, ``sensors.rate`` becomes the sensors' output rate.  What ``--sensors``
    does: the designs of a workspace on the result see the sensors too."""
    s = preset(sensors) if isinstance(sensors, str) else sensors
    spec = replace(arm.sensors, output_rate=s.rate, noise=s.noise, quantisation=s.quantisation, delay=s.delay,
                   seed=s.seed, kind=s.kind, filter_hz=s.filter_hz, fusion_time=s.fusion_time,
                   accel_noise=s.accel_noise, gyro_noise=s.gyro_noise, gyro_bias=s.gyro_bias,
                   misalignment=s.misalignment)
    return replace(arm, sensors=spec)


def sensors_from_arm(arm: ArmSpec) -> Sensors:
    """The arm file's ``[sensors]``: its values, and for the physical values it leaves unset
    (``filter_hz``, ``fusion_time``, ``accel_noise``, ``gyro_noise``, ``gyro_bias``) those of
    the preset of its ``kind``.  Rate, noise, resolution and delay are always the file's."""
    s = arm.sensors
    base = PRESETS[s.kind]
    physical = {k: getattr(base, k) if getattr(s, k) is None else getattr(s, k)
                for k in ("filter_hz", "fusion_time", "accel_noise", "gyro_noise", "gyro_bias")}
    return Sensors(s.output_rate if s.output_rate is not None else s.rate, s.noise, s.quantisation, s.delay, s.seed,
                   kind=s.kind, misalignment=s.misalignment, **physical)


@dataclass(frozen=True, eq=False)
class SensorDynamics:
    """The sensors' linear dynamics, driven by the inertial outputs of :mod:`flexarm.plant.inertial`.

    ``xs' = A xs + B y_in`` with ``y_in`` the 9 rows of
    :data:`~flexarm.plant.inertial.INERTIAL_OUTPUTS`; the three readings' deviations from the
    static state are ``C xs``, and a reading is ``static_reading + C xs``.

    Attributes
    ----------
    A, B, C : numpy.ndarray
        ``(ns, ns)``, ``(ns, 9)``, ``(3, ns)``.
    inertial : InertialOutputs
        The arm's outputs that drive it (``C``, ``D`` on the plant's ``[x, (u, f)]``).
    static_reading : numpy.ndarray
        ``(3,)`` readings at rest [rad]: the section angles plus the misalignment.
    sensors : Sensors
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    inertial: object
    static_reading: np.ndarray
    sensors: Sensors

    @property
    def ns(self) -> int:
        return self.A.shape[0]


def sensor_dynamics(test_arm, sensors: Sensors) -> SensorDynamics | None:
    """The linear dynamics of ``sensors`` on ``test_arm`` (None for ``kind = "ideal"``; module text).

    States: the internal low-pass of the 9 inertial outputs (``fx, fy, rate`` per sensor), and for
    ``"dynamic"`` the three fused angles.  The accelerometer tilt is ``atan2`` linearised at the
    static specific force ``f0``: ``d theta_a = (f0y d fx - f0x d fy) / |f0|^2``.
    """
    if sensors.kind == "ideal":
        return None
    from .inertial import inertial_outputs

    io = inertial_outputs(test_arm, sensors.misalignment)
    wc = 2.0 * np.pi * sensors.filter_hz
    f0 = np.asarray(io.static_force)
    grad = np.zeros((3, 9))                     # d theta_a / d (fx, fy, rate) per sensor
    for i in range(3):
        fx, fy = f0[i]
        grad[i, 3 * i], grad[i, 3 * i + 1] = fy / (fx * fx + fy * fy), -fx / (fx * fx + fy * fy)
    rate_rows = np.zeros((3, 9))
    rate_rows[np.arange(3), 3 * np.arange(3) + 2] = 1.0
    if sensors.kind == "static":
        A = -wc * np.eye(9)
        B = wc * np.eye(9)
        C = grad
    else:
        T = sensors.fusion_time
        A = np.zeros((12, 12))
        A[:9, :9] = -wc * np.eye(9)
        A[9:, :9] = rate_rows + grad / T        # theta' = w + (theta_a - theta) / T
        A[9:, 9:] = -np.eye(3) / T
        B = np.zeros((12, 9))
        B[:9] = wc * np.eye(9)
        C = np.zeros((3, 12))
        C[:, 9:] = np.eye(3)
    static = np.asarray(test_arm.static_angles, dtype=float) + io.misalignment
    for a in (A, B, C, static):
        a.setflags(write=False)
    return SensorDynamics(A, B, C, io, static, sensors)


def gyro_biases(sensors: Sensors) -> np.ndarray:
    """The three gyros' constant biases [rad/s]: normal, standard deviation ``gyro_bias``, from ``seed``."""
    return np.random.default_rng([int(sensors.seed), 14]).normal(0.0, sensors.gyro_bias, 3)


def reading_noise(sensors: Sensors, dynamics: SensorDynamics | None, dt: float, n_samples: int) -> np.ndarray:
    """``(n_samples, 3)`` noise on the three readings [rad] at loop period ``dt`` [s].

    The white output noise of :meth:`Sensors.noise_samples` plus, for the non-ideal kinds, the
    response of the sensors' dynamics (ZOH-discretised at ``dt``) to white accelerometer and gyro
    noise of the given densities (per-sample standard deviation ``density / sqrt(2 dt)``) and to
    the gyros' constant biases (from their steady state: the sensors have been running), delayed
    by the sensors' latency like the signal.  Reproducible from ``seed``; the white output noise
    is the same draw as for the ideal kind.
    """
    out = sensors.noise_samples(n_samples)
    if dynamics is None or (sensors.accel_noise == 0.0 and sensors.gyro_noise == 0.0 and sensors.gyro_bias == 0.0):
        return out
    from ..linear import zoh

    bias = np.zeros(9)
    if sensors.kind == "dynamic":
        bias[2::3] = gyro_biases(sensors)
    rng = np.random.default_rng([int(sensors.seed), 13])
    w = np.zeros((n_samples, 9))
    sd = 1.0 / np.sqrt(2.0 * dt)
    w[:, 0::3] = rng.normal(0.0, sensors.accel_noise * sd, (n_samples, 3))
    w[:, 1::3] = rng.normal(0.0, sensors.accel_noise * sd, (n_samples, 3))
    w[:, 2::3] = rng.normal(0.0, sensors.gyro_noise * sd, (n_samples, 3))
    Phi, Gam = zoh(dynamics.A, dynamics.B, dt)
    xs = np.linalg.solve(np.eye(dynamics.ns) - Phi, Gam @ bias)       # the biases' steady state
    resp = np.empty((n_samples, 3))
    drive = w + bias
    C = dynamics.C
    for k in range(n_samples):
        resp[k] = C @ xs
        xs = Phi @ xs + Gam @ drive[k]
    d = sensors.delay_samples(dt)
    if d > 0:
        resp = np.concatenate([np.repeat(resp[:1], d, axis=0), resp[:-d]])[:n_samples]
    return out + resp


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
        ``(n_samples, 3)`` noise on the readings [rad] (default: ``sensors.noise_samples``; the
        loop passes :func:`reading_noise` for the non-ideal kinds).
    """

    def __init__(self, sensors: Sensors, dt: float, n_samples: int, noise: np.ndarray | None = None):
        self.delay = sensors.delay_samples(dt)
        self.hold = sensors.hold_samples(dt)
        self.q = sensors.quantisation
        self.noise = sensors.noise_samples(n_samples) if noise is None else np.asarray(noise, dtype=float)
        self.history: list[np.ndarray] = []
        self.last = np.zeros(3)

    def read(self, k: int, true_angles: np.ndarray) -> np.ndarray:
        """Readings [rad] at sample ``k`` given what the sensors see at that sample [rad] (the true
        absolute angles for ``ideal``, the static reading plus the sensor dynamics' output else)."""
        self.history.append(np.array(true_angles, dtype=float))
        if k % self.hold != 0:
            return self.last.copy()
        value = self.history[max(k - self.delay, 0)] + self.noise[k]
        if self.q > 0.0:
            value = np.round(value / self.q) * self.q
        self.last = value
        return value.copy()
