"""The three tilt sensors (rod 1, A2, tip): what they measure, sampling, noise, quantisation, delay.

**What a sensor measures** (``Sensors.kind``, :data:`SENSOR_KINDS`):

- ``"ideal"`` (the default): the true absolute angle of its section.
- ``"static"``: an accelerometer-only inclinometer: ``atan2`` of the specific force in its own
  frame (:mod:`flexarm.plant.inertial`) behind its internal first-order low-pass ``filter_hz``.
  It reads the angle at rest and is corrupted by the arm's own acceleration while it moves (to
  first order by ``a_x / g``, ``a_x`` the horizontal acceleration of its point).
- ``"raw"``: a raw 6-axis IMU: the controller receives the filtered specific force ``f_x, f_y``
  [m/s^2] and the rate [rad/s] of each sensor themselves (nine readings, per sensor in the order
  of :data:`~flexarm.plant.inertial.INERTIAL_OUTPUTS`), with the same low-pass, noise, gyro bias
  and bus (latency, output rate) as the other kinds, rounded to ``accel_resolution`` and
  ``gyro_resolution``; no tilt is computed on board (a model-based observer takes them as linear
  outputs of its model, :meth:`SensorDynamics.linear_reading`).
- ``"dynamic"``: a gyro-fused ("dynamic") inclinometer: the same accelerometer tilt ``theta_a``
  and the gyro's rate ``w`` (same internal low-pass) fused on board by a complementary filter of
  crossover time ``fusion_time`` ``T``: ``theta' = w + (theta_a - theta) / T``, i.e. the gyro
  above ``1 / (2 pi T)`` and the accelerometer below.  (A steady-state Kalman filter of the angle
  driven by the gyro, with the accelerometer tilt as its measurement, is exactly this filter with
  ``T`` = accelerometer tilt noise density / gyro noise density; vendors pick ``T`` larger so that
  vibration does not leak in.)

**This module** holds the description (:class:`Sensors`, built from the arm file's
``[sensors]`` by :func:`sensors_from_arm`, so that each default is written once: the file's in
:class:`~flexarm.arm.spec.SensorSpec`, each kind's physical values here) and the presets.  What a
sensor computes on board (its low-pass driven by the test arm's inertial outputs, ``atan2``, the
fusion, the accelerometer and gyro noise) is :mod:`flexarm.plant.sensor_onboard`; how the values
reach the controller (latency, output noise, resolution, output rate) :mod:`flexarm.plant.sensor_bus`.
Both are re-exported here.  Noise is drawn once per run from generators seeded by ``seed``, so a
run is reproducible and the compiled loop and the reference loop see the same numbers.

Presets (:data:`PRESETS`, ``--sensors``) hold datasheet-like values with their sources.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from types import MappingProxyType

import numpy as np

from ..arm import ArmSpec
from ..arm.spec import SensorSpec
from ..errors import ConfigError

__all__ = ["Sensors", "sensors_from_arm", "SensorChain", "SENSOR_KINDS", "PRESETS", "PRESET_SOURCES", "preset",
           "SensorDynamics", "sensor_dynamics", "inertial_noise", "gyro_biases", "accel_biases", "sensing_matrix", "raw_rest", "arm_with_sensors", "OnBoard",
           "ONBOARD_MODES"]

#: What a sensor measures (module text).
SENSOR_KINDS = ("ideal", "static", "dynamic", "raw")

_DEG = np.pi / 180.0
_UG = 9.80665e-6

#: The arm file's defaults (:class:`~flexarm.arm.spec.SensorSpec`): the one place they are written.
_FILE = SensorSpec()

#: The physical values of each kind that a sensor description leaves unset (None) takes: the one
#: place they are written (the presets and the arm file's unset values both read them).  Where
#: each comes from (a datasheet, or ASSUMED) is :data:`PRESET_SOURCES`; ``ideal`` reads none of them,
#: and no kind clips its accelerometers (``accel_range`` 0).
_G0 = 9.80665
_NONE = dict(accel_resolution=0.0, gyro_resolution=0.0)      # (not read: the tilt kinds round the angle)
_NO_GYRO = dict(gyro_noise=0.0, gyro_bias=0.0, gyro_walk=0.0)
_ERRORS = dict(accel_bias=1e-3 * _G0, accel_walk=20.0 * _UG, scale_error=0.005, cross_axis=0.01, accel_range=0.0)
_PHYSICAL = MappingProxyType({
    "ideal": dict(filter_hz=10.0, fusion_time=1.0, accel_noise=0.0, accel_gate=0.0, **_NO_GYRO,
                  **{k: 0.0 for k in _ERRORS}, **_NONE),
    # an SCL3300-class element in a packaged static inclinometer (fusion_time, accel_gate: not read)
    "static": dict(filter_hz=10.0, fusion_time=1.0, accel_noise=17.0 * _UG, accel_gate=0.0, **_NO_GYRO,
                   **_ERRORS, **_NONE),
    # a QG65D-class dynamic (gyro-fused) CANopen inclinometer
    "dynamic": dict(filter_hz=40.0, fusion_time=1.0, accel_noise=17.0 * _UG, gyro_noise=0.01 * _DEG,
                    gyro_bias=0.1 * _DEG, gyro_walk=0.001 * _DEG, accel_gate=0.1, **_ERRORS, **_NONE),
    # a raw 6-axis MEMS IMU, BMI088-class (fusion_time, accel_gate: not read)
    "raw": dict(filter_hz=40.0, fusion_time=1.0, accel_noise=175.0 * _UG, gyro_noise=0.014 * _DEG,
                gyro_bias=1.0 * _DEG, gyro_walk=0.001 * _DEG, accel_gate=0.0, **_ERRORS,
                accel_resolution=12.0 * _G0 / 2**16,       # 16 bit over +-6 g
                gyro_resolution=500.0 * _DEG / 2**16),     # 16 bit over +-250 deg/s
})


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
        One of :data:`SENSOR_KINDS`: ``"ideal"``, ``"static"``, ``"dynamic"``, ``"raw"``.
    filter_hz : float or None
        (None, as every physical value below left None: the kind's value.)  Cutoff of the internal first-order low-pass of the accelerometer and gyro [Hz]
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
    accel_bias : float
        Standard deviation of each accelerometer axis's constant bias [m/s^2], drawn per axis from
        ``seed`` (an angle offset through ``atan2``, taken out by the tare at rest).
    accel_walk, gyro_walk : float
        Random walk of the accelerometer [(m/s^2)/sqrt(s)] and gyro [(rad/s)/sqrt(s)] biases from
        the run's start (the tare at rest does not remove it).
    scale_error, cross_axis : float
        Standard deviations of each axis's scale-factor error and of the accelerometers' cross-axis
        sensitivity [-], drawn from ``seed`` (:func:`sensing_matrix`).
    accel_resolution, gyro_resolution : float or None
        Resolution of the raw outputs [m/s^2], [rad/s] (``raw``: its readings are rounded to these
        instead of ``quantisation``; ``accel_resolution``, ``gyro_resolution_deg`` in the file).
    accel_range : float or None
        Full-scale range of each accelerometer axis [m/s^2]: the sensed specific force is clipped
        to +- this before ``atan2`` (or as the raw reading); 0: not clipped.
    polled : bool
        The three sensors polled in turn on one bus: sensor ``i`` (0, 1, 2) is sampled ``i / 3`` of
        an output period after sensor 0 (:meth:`poll_phases`); False: all three at one instant (a
        synchronised bus, e.g. CANopen SYNC).
    """

    rate: float | None = _FILE.output_rate
    noise: float = _FILE.noise
    quantisation: float = _FILE.quantisation
    delay: float = _FILE.delay
    seed: int = _FILE.seed
    kind: str = _FILE.kind
    filter_hz: float | None = None
    fusion_time: float | None = None
    accel_noise: float | None = None
    gyro_noise: float | None = None
    gyro_bias: float | None = None
    misalignment: float = _FILE.misalignment
    accel_gate: float | None = None
    accel_bias: float | None = None
    accel_walk: float | None = None
    gyro_walk: float | None = None
    scale_error: float | None = None
    cross_axis: float | None = None
    accel_resolution: float | None = None
    gyro_resolution: float | None = None
    accel_range: float | None = None
    polled: bool = _FILE.polled

    def __post_init__(self):
        if self.kind in _PHYSICAL:  # a value left None is the kind's (checked below when the kind is not)
            for name, value in _PHYSICAL[self.kind].items():
                if getattr(self, name) is None:
                    object.__setattr__(self, name, value)
        if self.rate is not None and not self.rate > 0.0:
            raise ConfigError("sensors.rate", self.rate, "a rate > 0 Hz or None")
        if self.kind not in SENSOR_KINDS:
            raise ConfigError("sensors.kind", self.kind, "one of " + ", ".join(f'"{k}"' for k in SENSOR_KINDS))
        for name in ("noise", "quantisation", "delay", "accel_noise", "gyro_noise", "gyro_bias", "accel_gate",
                     "accel_bias", "accel_walk", "gyro_walk", "scale_error", "cross_axis",
                     "accel_resolution", "gyro_resolution", "accel_range"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0.0):
                raise ConfigError(f"sensors.{name}", v, "a finite number >= 0")
        for name in ("filter_hz", "fusion_time"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0.0):
                raise ConfigError(f"sensors.{name}", v, "a finite number > 0")
        if not isinstance(self.polled, bool):
            raise ConfigError("sensors.polled", self.polled, "true or false")
        if not (np.isfinite(self.misalignment) and abs(self.misalignment) < np.pi / 2):
            raise ConfigError("sensors.misalignment", self.misalignment, "a finite angle below 90 deg [rad]")
        if self.kind == "raw":
            for name, instead in (("noise", "accel_noise and gyro_noise"),
                                  ("quantisation", "accel_resolution and gyro_resolution")):
                if getattr(self, name) != 0.0:
                    raise ConfigError(f"sensors.{name}", getattr(self, name),
                                      f'0 with kind = "raw" (an angle\'s; its readings have {instead})')

    @property
    def ideal(self) -> bool:
        """True angles with no noise, quantisation or delay."""
        return self.kind == "ideal" and self.noise == 0.0 and self.quantisation == 0.0 and self.delay == 0.0

    @property
    def dynamics(self) -> tuple:
        """What decides the sensors' linear dynamics (:func:`sensor_dynamics`); ``()`` for ``ideal``."""
        if self.kind == "ideal":
            return ()
        axes = (int(self.seed), float(self.scale_error), float(self.cross_axis)) if (
            self.scale_error or self.cross_axis) else ()
        if self.kind == "raw":       # its readings at rest are the specific force and rates, not the angles
            axes = axes + ("raw",)
        return (float(self.filter_hz), float(self.misalignment)) + axes

    @property
    def n_readings(self) -> int:
        """Readings per sample: 9 for ``raw`` (per sensor ``f_x, f_y, rate``), else 3 (the tilts)."""
        return 9 if self.kind == "raw" else 3

    def resolutions(self) -> np.ndarray:
        """``(n_readings,)`` the resolution of each reading [rad, or m/s^2 and rad/s for ``raw``]."""
        if self.kind == "raw":
            return np.tile([self.accel_resolution, self.accel_resolution, self.gyro_resolution], 3).astype(float)
        return np.full(3, float(self.quantisation))

    def poll_phases(self, dt: float) -> np.ndarray:
        """``(n_readings,)`` int: the loop sample, within each output period, at which each reading is
        taken (every reading of sensor ``i`` at ``(i hold) // 3`` when :attr:`polled`, else 0)."""
        per = self.n_readings // 3
        if not self.polled:
            return np.zeros(self.n_readings, dtype=np.int64)
        return np.repeat((np.arange(3) * self.hold_samples(dt)) // 3, per).astype(np.int64)

    def delay_samples(self, dt: float) -> int:
        """Delay in loop samples of ``dt`` [s]."""
        return int(round(self.delay / dt))

    def hold_samples(self, dt: float) -> int:
        """Loop samples per sensor sample (1 when the sensor is as fast as the loop or faster)."""
        if self.rate is None:
            return 1
        return max(1, int(round(1.0 / (self.rate * dt))))

    def noise_samples(self, n_samples: int) -> np.ndarray:
        """``(n_samples, 3)`` white output noise [rad], drawn from the seeded generator (``raw``:
        ``(n_samples, 9)`` zeros: its noise is the accelerometers' and gyros')."""
        if self.noise == 0.0:
            return np.zeros((n_samples, self.n_readings))
        return np.random.default_rng(self.seed).normal(0.0, self.noise, (n_samples, 3))


#: The packaged sensor presets: a kind (its physical values :data:`_PHYSICAL`'s) and the bus of a
#: packaged sensor: vendors of CANopen / RS485 dynamic inclinometers give a 100 Hz output,
#: 10-50 ms latency and a 0.01 deg resolution; the static sensor's bus is ASSUMED alike.
PRESETS: MappingProxyType[str, Sensors] = MappingProxyType({
    "ideal": Sensors(),
    "static": Sensors(kind="static", rate=100.0, delay=0.010, quantisation=0.01 * _DEG, seed=1),
    "dynamic": Sensors(kind="dynamic", rate=100.0, delay=0.015, quantisation=0.01 * _DEG, seed=1),
    "raw": Sensors(kind="raw", rate=100.0, delay=0.015, seed=1),
})


#: Where each preset value comes from, per preset and :class:`Sensors` field (units as the arm file
#: writes them): what ``flexarm init --sensors`` writes beside each value; docs/sensors.md has the
#: same table.  "ASSUMED": no datasheet gives it.
PRESET_SOURCES: MappingProxyType[str, dict] = MappingProxyType({
    "static": {
        "rate": "Hz; ASSUMED: a packaged bus sensor",
        "delay": "s; ASSUMED: bus latency",
        "quantisation": "deg; typical packaged output resolution",
        "filter_hz": "Hz; Murata SCL3300 datasheet, inclination modes: 10 Hz low-pass",
        "accel_noise": "(m/s^2)/sqrt(Hz); SCL3300: about 0.001 deg/sqrt(Hz)",
        "accel_bias": "m/s^2; ASSUMED: 1 mg per axis after calibration",
        "accel_walk": "(m/s^2)/sqrt(s); ASSUMED: 20 ug/sqrt(s)",
        "scale_error": "ASSUMED: 0.5 % per axis",
        "cross_axis": "ASSUMED: 1 %",
        "fusion_time": "not read by a static inclinometer (no fusion)",
        "accel_gate": "not read by a static inclinometer (no fusion)",
    },
    "dynamic": {
        "rate": "Hz; vendors of CANopen / RS485 dynamic inclinometers (QG65D-class): 100 Hz output",
        "delay": "s; vendors: 10-50 ms latency",
        "quantisation": "deg; vendors: 0.01 deg resolution",
        "filter_hz": "Hz; ASSUMED: internal low-pass ahead of the fusion",
        "fusion_time": "s; ASSUMED: complementary-filter crossover 0.16 Hz",
        "accel_noise": "(m/s^2)/sqrt(Hz); an SCL3300-class element",
        "gyro_noise": "(deg/s)/sqrt(Hz); ASSUMED: a typical MEMS gyro",
        "gyro_bias": "deg/s; vendors' range 0.05-0.5 deg/s",
        "accel_gate": "fraction of g; ASSUMED: vendors advertise acceleration compensation without numbers",
        "accel_bias": "m/s^2; ASSUMED: 1 mg per axis after calibration",
        "accel_walk": "(m/s^2)/sqrt(s); ASSUMED: 20 ug/sqrt(s)",
        "gyro_walk": "(deg/s)/sqrt(s); ASSUMED",
        "scale_error": "ASSUMED: 0.5 % per axis",
        "cross_axis": "ASSUMED: 1 %",
    },
    "raw": {
        "rate": "Hz; ASSUMED: the dynamic preset's bus (100 Hz)",
        "delay": "s; ASSUMED: the dynamic preset's latency",
        "filter_hz": "Hz; ASSUMED: the IMU's digital low-pass as a first order",
        "accel_noise": "(m/s^2)/sqrt(Hz); Bosch BMI088 data sheet: accelerometer noise density 175 ug/sqrt(Hz)",
        "gyro_noise": "(deg/s)/sqrt(Hz); BMI088 data sheet: gyro rate noise density 0.014 deg/s/sqrt(Hz)",
        "gyro_bias": "deg/s; BMI088 data sheet: zero-rate offset +-1 deg/s, taken as one sigma",
        "accel_bias": "m/s^2; ASSUMED: 1 mg per axis after calibration",
        "accel_walk": "(m/s^2)/sqrt(s); ASSUMED: 20 ug/sqrt(s)",
        "gyro_walk": "(deg/s)/sqrt(s); ASSUMED",
        "scale_error": "ASSUMED: 0.5 % per axis",
        "cross_axis": "ASSUMED: 1 %",
        "accel_resolution": "m/s^2; BMI088: 16 bit, over an ASSUMED +-6 g range",
        "gyro_resolution": "deg/s; BMI088: 16 bit, over an ASSUMED +-250 deg/s range",
        "fusion_time": "not read by a raw IMU (no fusion)",
        "accel_gate": "not read by a raw IMU (no fusion)",
    },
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
    physical = ("filter_hz", "fusion_time", "accel_noise", "gyro_noise", "gyro_bias", "accel_gate", "accel_bias",
                "accel_walk", "gyro_walk", "scale_error", "cross_axis")
    # what a kind does not read is left unset (the file's default), so that the arm's physical identity
    # is that of its sensors: ideal reads no physical value, only raw its resolutions
    values = {name: (None if s.kind == "ideal" else getattr(s, name)) for name in physical}
    values.update({name: (getattr(s, name) if s.kind == "raw" else None)
                   for name in ("accel_resolution", "gyro_resolution")})
    values["accel_range"] = s.accel_range if s.kind != "ideal" and s.accel_range else None   # 0: every kind's
    spec = replace(arm.sensors, output_rate=s.rate, noise=s.noise, quantisation=s.quantisation, delay=s.delay,
                   seed=s.seed, kind=s.kind, misalignment=s.misalignment, polled=s.polled, **values)
    return replace(arm, sensors=spec)


def sensors_from_arm(arm: ArmSpec) -> Sensors:
    """The arm file's ``[sensors]`` as the runtime's :class:`Sensors`: its values, and for the physical
    values it leaves unset (``filter_hz``, ``fusion_time``, ``accel_noise``, ``gyro_noise``,
    ``gyro_bias``, ``accel_gate``, ``accel_bias``, ``accel_walk``, ``gyro_walk``, ``scale_error``,
    ``cross_axis``, ``accel_resolution``, ``gyro_resolution``, ``accel_range``) those of its ``kind``.  Rate, noise, resolution and delay are
    always the file's."""
    s = arm.sensors
    same = {f.name: getattr(s, f.name) for f in fields(Sensors) if f.name != "rate"}  # None: the kind's value
    return Sensors(rate=s.output_rate if s.output_rate is not None else s.rate, **same)


# the on-board computation and the bus, re-exported here (one place to import the sensors from)
from .sensor_bus import SensorChain  # noqa: E402
from .sensor_onboard import (ONBOARD_MODES, OnBoard, SensorDynamics, accel_biases, gyro_biases,  # noqa: E402
                             inertial_noise, raw_rest, sensing_matrix, sensor_dynamics)
