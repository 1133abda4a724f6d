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

The internal low-pass is linear and driven by the test arm's linear inertial outputs
(:func:`sensor_dynamics`): the simulation appends its states to the plant's, discretised exactly
with it (the acceleration's feedthrough of the torque and the impact force included).  What each
sensor computes from the filtered values is not linearised (:class:`OnBoard`, run by the compiled
loop and the reference loop alike): ``atan2`` of the specific force, which matters, because during
the paper's impact the accelerometers see several g, and the complementary filter on it.  The
kinematics are the test arm's, first order (the centripetal terms are of second order).  The
noise of the accelerometers and the gyros (white, given as densities) passes through the same
low-pass, and the gyro biases add to the rates (:func:`inertial_noise`).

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
           "SensorDynamics", "sensor_dynamics", "inertial_noise", "gyro_biases", "arm_with_sensors", "OnBoard",
           "ONBOARD_MODES"]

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
    accel_gate : float
        Acceleration rejection of the fusion (``dynamic``): while the specific force differs from
        the gravity the fused angle expects by more than ``accel_gate g``, the accelerometer is
        not used and the fused angle follows the gyro alone (0: off).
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
    accel_gate: float = 0.0

    def __post_init__(self):
        if self.rate is not None and not self.rate > 0.0:
            raise ConfigError("sensors.rate", self.rate, "a rate > 0 Hz or None")
        if self.kind not in SENSOR_KINDS:
            raise ConfigError("sensors.kind", self.kind, "one of " + ", ".join(f'"{k}"' for k in SENSOR_KINDS))
        for name in ("noise", "quantisation", "delay", "accel_noise", "gyro_noise", "gyro_bias", "accel_gate"):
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
        return (float(self.filter_hz), float(self.misalignment))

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
                       accel_gate=0.1,                          # ASSUMED: "acceleration compensation"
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
                   misalignment=s.misalignment, accel_gate=s.accel_gate)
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
                   kind=s.kind, misalignment=s.misalignment,
                   accel_gate=s.accel_gate if s.accel_gate is not None else base.accel_gate, **physical)


@dataclass(frozen=True, eq=False)
class SensorDynamics:
    """The sensors' internal low-pass, driven by the inertial outputs of :mod:`flexarm.plant.inertial`.

    ``xs' = A xs + B y_in`` with ``y_in`` the 9 rows of
    :data:`~flexarm.plant.inertial.INERTIAL_OUTPUTS`; ``C xs`` are the 9 filtered deviations the
    on-board computation reads (:class:`OnBoard`: ``atan2``, the fusion).

    Attributes
    ----------
    A, B, C : numpy.ndarray
        ``(9, 9)`` each.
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

    def linear_reading(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C)``: the whole chain linearised about rest, ``xs' = A xs + B y_in``, the three
        readings' deviations ``C xs`` [rad]: the low-pass, ``atan2`` linearised at the static
        specific force ``f0`` (``d theta_a = (f0y d fx - f0x d fy) / |f0|^2``) and, for
        ``dynamic``, the complementary filter's three states.  What an observer may model."""
        f0 = np.asarray(self.inertial.static_force)
        grad = np.zeros((3, 9))
        for i in range(3):
            fx, fy = f0[i]
            grad[i, 3 * i], grad[i, 3 * i + 1] = fy / (fx * fx + fy * fy), -fx / (fx * fx + fy * fy)
        if self.sensors.kind == "static":
            return self.A.copy(), self.B.copy(), grad
        rate_rows = np.zeros((3, 9))
        rate_rows[np.arange(3), 3 * np.arange(3) + 2] = 1.0
        T = self.sensors.fusion_time
        A = np.zeros((12, 12))
        A[:9, :9] = self.A
        A[9:, :9] = rate_rows + grad / T        # theta' = w + (theta_a - theta) / T
        A[9:, 9:] = -np.eye(3) / T
        B = np.zeros((12, 9))
        B[:9] = self.B
        C = np.zeros((3, 12))
        C[:, 9:] = np.eye(3)
        return A, B, C

    def onboard_parameters(self, dt: float) -> np.ndarray:
        """The numbers the on-board computation reads at loop period ``dt`` [s]:
        ``[f0x1, f0y1, f0x2, f0y2, f0x3, f0y3, a, T, band, g, dt]`` with ``a = exp(-dt / T)``
        (``T``, ``a`` 0 for ``static``) and ``band = accel_gate g`` [m/s^2] (0: no gating)."""
        f0 = np.asarray(self.inertial.static_force, dtype=float).reshape(-1)
        T = float(self.sensors.fusion_time) if self.sensors.kind == "dynamic" else 0.0
        g = float(np.hypot(*f0[:2]))
        return np.concatenate([f0, [np.exp(-dt / T) if T > 0 else 0.0, T, self.sensors.accel_gate * g, g, dt]])


#: ``OnBoard`` modes, as the compiled loop reads them.
ONBOARD_MODES = {"ideal": 0, "static": 1, "dynamic": 2}


class OnBoard:
    """What each sensor computes on board every loop sample, from its filtered specific force and rate.

    ``static``: ``theta_a = atan2(f0x + d fx + n_x, f0y + d fy + n_y)`` (exact, not linearised:
    during an impact the accelerometers see several g, far from the linear range).  ``dynamic``:
    the complementary filter ``theta' = w + (theta_a - theta) / T`` stepped exactly for inputs
    held over the sample, ``theta <- a theta + (1 - a) (theta_a + T w)``, started in its steady
    state; while the specific force is further than ``accel_gate g`` from the gravity the fused
    angle expects, ``g (sin theta, cos theta)`` (an acceleration, or a wrong direction), the gyro
    alone, ``theta <- theta + dt w``.  ``ideal``: the static angle plus the true deviation.  The compiled loop runs the same
    steps (:mod:`flexarm.sim._kernel`).

    Parameters
    ----------
    mode : int
        :data:`ONBOARD_MODES`.
    params : numpy.ndarray
        :meth:`SensorDynamics.onboard_parameters` (unused for ``ideal``).
    static : numpy.ndarray
        ``(3,)`` static readings [rad] (``ideal``).
    inertial_noise : numpy.ndarray
        ``(n_samples, 9)`` added to the filtered ``fx, fy, rate`` [m/s^2, rad/s].
    """

    def __init__(self, mode: int, params, static, inertial_noise):
        self.mode, self.p = int(mode), np.asarray(params, dtype=float)
        self.static = np.asarray(static, dtype=float)
        self.noise = np.asarray(inertial_noise, dtype=float)
        self.fused = np.zeros(3)

    def step(self, k: int, rows: np.ndarray) -> np.ndarray:
        """The three values at sample ``k`` [rad] from the sensed rows (3 deviations for ``ideal``,
        else the 9 filtered deviations)."""
        if self.mode == 0:
            return self.static + rows
        f = rows + self.noise[k]
        out = np.empty(3)
        a, T, band, g, dt = self.p[6:11]
        for i in range(3):
            fx, fy = self.p[2 * i] + f[3 * i], self.p[2 * i + 1] + f[3 * i + 1]
            ta = np.arctan2(fx, fy)
            if self.mode == 1:
                out[i] = ta
            else:
                w = f[3 * i + 2]
                if k == 0:
                    self.fused[i] = ta + T * w
                elif band > 0.0 and np.hypot(fx - g * np.sin(self.fused[i]), fy - g * np.cos(self.fused[i])) > band:
                    self.fused[i] = self.fused[i] + dt * w
                else:
                    self.fused[i] = a * self.fused[i] + (1.0 - a) * (ta + T * w)
                out[i] = self.fused[i]
        return out


def sensor_dynamics(test_arm, sensors: Sensors) -> SensorDynamics | None:
    """The internal low-pass of ``sensors`` on ``test_arm`` (None for ``kind = "ideal"``; module text)."""
    if sensors.kind == "ideal":
        return None
    if getattr(test_arm, "drive", None) is not None:
        raise ConfigError("sensors.kind", sensors.kind,
                          '"ideal" with a cylinder drive or a rocking chassis (their accelerations are not modelled yet)')
    from .inertial import inertial_outputs

    io = inertial_outputs(test_arm, sensors.misalignment)
    wc = 2.0 * np.pi * sensors.filter_hz
    A, B, C = -wc * np.eye(9), wc * np.eye(9), np.eye(9)
    static = np.asarray(test_arm.static_angles, dtype=float) + io.misalignment
    for m in (A, B, C, static):
        m.setflags(write=False)
    return SensorDynamics(A, B, C, io, static, sensors)


def gyro_biases(sensors: Sensors) -> np.ndarray:
    """The three gyros' constant biases [rad/s]: normal, standard deviation ``gyro_bias``, from ``seed``."""
    return np.random.default_rng([int(sensors.seed), 14]).normal(0.0, sensors.gyro_bias, 3)


def inertial_noise(sensors: Sensors, dt: float, n_samples: int) -> np.ndarray:
    """``(n_samples, 9)`` noise on the filtered ``fx, fy, rate`` of the three sensors at loop period
    ``dt`` [s]: white accelerometer and gyro noise of the given densities (per-sample standard
    deviation ``density / sqrt(2 dt)``, held over the sample) through the internal low-pass
    (stepped exactly), plus each gyro's constant bias (``dynamic``).  Reproducible from ``seed``."""
    out = np.zeros((n_samples, 9))
    if sensors.kind == "ideal":
        return out
    if sensors.accel_noise > 0.0 or sensors.gyro_noise > 0.0:
        from scipy.signal import lfilter

        rng = np.random.default_rng([int(sensors.seed), 13])
        sd = 1.0 / np.sqrt(2.0 * dt)
        w = np.zeros((n_samples, 9))
        w[:, 0::3] = rng.normal(0.0, sensors.accel_noise * sd, (n_samples, 3))
        w[:, 1::3] = rng.normal(0.0, sensors.accel_noise * sd, (n_samples, 3))
        w[:, 2::3] = rng.normal(0.0, sensors.gyro_noise * sd, (n_samples, 3))
        a = np.exp(-2.0 * np.pi * sensors.filter_hz * dt)
        out = lfilter([0.0, 1.0 - a], [1.0, -a], w, axis=0)          # x[k+1] = a x[k] + (1 - a) w[k]
    if sensors.kind == "dynamic":
        out[:, 2::3] += gyro_biases(sensors)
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
        ``(n_samples, 3)`` noise on the readings [rad] (default: ``sensors.noise_samples``; the
        loop passes the same draw as the compiled loop).
    onboard : OnBoard, optional
        The sensors' own computation: :meth:`read` is then given what they sense (the rows of
        the plant's sensor signals) and steps it.
    """

    def __init__(self, sensors: Sensors, dt: float, n_samples: int, noise: np.ndarray | None = None,
                 onboard: OnBoard | None = None):
        self.onboard = onboard
        self.delay = sensors.delay_samples(dt)
        self.hold = sensors.hold_samples(dt)
        self.q = sensors.quantisation
        self.noise = sensors.noise_samples(n_samples) if noise is None else np.asarray(noise, dtype=float)
        self.history: list[np.ndarray] = []
        self.last = np.zeros(3)

    def read(self, k: int, true_angles: np.ndarray) -> np.ndarray:
        """Readings [rad] at sample ``k`` given what the sensors see at that sample [rad] (the true
        absolute angles for ``ideal``, the static reading plus the sensor dynamics' output else)."""
        seen = np.array(true_angles, dtype=float)
        self.history.append(self.onboard.step(k, seen) if self.onboard is not None else seen)
        if k % self.hold != 0:
            return self.last.copy()
        value = self.history[max(k - self.delay, 0)] + self.noise[k]
        if self.q > 0.0:
            value = np.round(value / self.q) * self.q
        self.last = value
        return value.copy()
