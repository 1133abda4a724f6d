"""What each tilt sensor does on board: its internal low-pass, ``atan2`` and the gyro fusion, its noise.

The internal low-pass of the accelerometer and the gyro is linear and driven by the test arm's
linear inertial outputs (:func:`sensor_dynamics`, :mod:`flexarm.plant.inertial`): the simulation
appends its states to the plant's, discretised exactly with it.  What each sensor computes from the
filtered values is not linearised (:class:`OnBoard`, run by the compiled loop and the reference
loop alike): ``atan2`` of the specific force and, for the ``dynamic`` kind, the complementary
filter on it; the ``raw`` kind passes the filtered specific force and rates on as they are.  The accelerometers' and gyros' noise (white, given as densities) passes through the
same low-pass, and the gyro biases add to the rates (:func:`inertial_noise`).  The sensor
description itself (:class:`~flexarm.plant.sensors.Sensors`) and its presets are in
:mod:`flexarm.plant.sensors`; what the bus does afterwards in :mod:`flexarm.plant.sensor_bus`.
"""

from __future__ import annotations

from dataclasses import dataclass
import numpy as np


__all__ = ["SensorDynamics", "sensor_dynamics", "OnBoard", "ONBOARD_MODES", "inertial_noise", "gyro_biases",
           "accel_biases", "sensing_matrix", "raw_rest"]


@dataclass(frozen=True, eq=False)
class SensorDynamics:
    """The sensors' internal low-pass, driven by the inertial outputs of :mod:`flexarm.plant.inertial`.

    ``xs' = A xs + B y_in`` with ``y_in`` the 9 rows of
    :data:`~flexarm.plant.inertial.INERTIAL_OUTPUTS`; ``C xs`` are the 9 filtered deviations as the
    sensors' axes read them (``C``: their scale and cross-axis errors, :func:`sensing_matrix`), what
    the on-board computation reads (:class:`OnBoard`: ``atan2``, the fusion).

    Attributes
    ----------
    A, B, C : numpy.ndarray
        ``(9, 9)`` each.
    inertial : InertialOutputs
        The arm's outputs that drive it (``C``, ``D`` on the plant's ``[x, (u, f)]``).
    static_reading : numpy.ndarray
        ``(3,)`` readings at rest [rad]: the section angles plus the misalignment (``raw``:
        ``(9,)``, per sensor the static specific force ``f_x, f_y`` as the axes read it, ``C f0``
        [m/s^2], and the rate 0).
    sensors : Sensors
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    inertial: object
    static_reading: np.ndarray
    sensors: object  # a flexarm.plant.sensors.Sensors (which imports this module)

    @property
    def ns(self) -> int:
        return self.A.shape[0]

    def linear_reading(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C)``: the whole chain linearised about rest, ``xs' = A xs + B y_in``, the three
        readings' deviations ``C xs`` [rad]: the low-pass, ``atan2`` linearised at the static
        specific force ``f0`` (``d theta_a = (f0y d fx - f0x d fy) / |f0|^2``) and, for
        ``dynamic``, the complementary filter's three states; for ``raw`` the nine filtered
        deviations themselves (``C = I``, the nominal axes: specific force and rate are linear in
        the arm's state and input, no ``atan2``, no fusion).  What an observer may model."""
        if self.sensors.kind == "raw":
            return self.A.copy(), self.B.copy(), np.eye(9)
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

    def sensed_static_force(self) -> np.ndarray:
        """``(3, 2)`` the static specific force as each sensor's axes read it [m/s^2]: through
        ``C`` (the scale and cross-axis errors, :func:`sensing_matrix`; the bias is in the noise)."""
        f0 = np.zeros(9)
        f0[0::3], f0[1::3] = np.asarray(self.inertial.static_force, dtype=float).T
        f = self.C @ f0
        return np.column_stack([f[0::3], f[1::3]])

    def reading_at_rest(self) -> np.ndarray:
        """``(3,)`` what the sensors read with the arm at rest [rad], noise aside: the section angles
        plus the misalignment, the axes' scale and cross-axis errors (:meth:`sensed_static_force`)
        and the accelerometers' biases through ``atan2`` (:func:`accel_biases`)
        and, for ``dynamic``, each complementary filter's steady offset ``T b`` from its gyro's bias
        ``b`` (:func:`gyro_biases`), every accelerometer value clipped to its full-scale range.  A
        machine tares its controller on these readings; the true angles are :attr:`static_reading` without the misalignment.
        ``raw``: ``(9,)``, per sensor the static specific force as its axes read it plus the
        accelerometer's biases [m/s^2], and the gyro's bias [rad/s]."""
        out = np.array(self.static_reading, dtype=float)
        r = self.sensors.accel_range
        clip = (lambda v: np.clip(v, -r, r)) if r > 0.0 else (lambda v: v)
        if self.sensors.kind == "raw":
            b = accel_biases(self.sensors)
            out[0::3] = clip(out[0::3] + b[:, 0])
            out[1::3] = clip(out[1::3] + b[:, 1])
            out[2::3] += gyro_biases(self.sensors)
            return out
        f0 = np.asarray(self.inertial.static_force, dtype=float).reshape(3, 2)
        f = clip(self.sensed_static_force() + accel_biases(self.sensors))
        out += np.arctan2(f[:, 0], f[:, 1]) - np.arctan2(f0[:, 0], f0[:, 1])
        if self.sensors.kind == "dynamic":
            out += self.sensors.fusion_time * gyro_biases(self.sensors)
        return out

    def onboard_parameters(self, dt: float) -> np.ndarray:
        """The numbers the on-board computation reads at loop period ``dt`` [s]:
        ``[f0x1, f0y1, f0x2, f0y2, f0x3, f0y3, a, T, band, g, dt, range]`` (``f0`` the static specific
        force as the axes read it, :meth:`sensed_static_force`) with ``a = exp(-dt / T)``
        (``T``, ``a`` 0 for ``static``), ``band = accel_gate g`` [m/s^2] (0: no gating) and the
        accelerometers' full-scale ``range`` [m/s^2] (0: not clipped)."""
        f0 = self.sensed_static_force().reshape(-1)
        T = float(self.sensors.fusion_time) if self.sensors.kind == "dynamic" else 0.0
        g = float(np.hypot(*np.asarray(self.inertial.static_force, dtype=float)[0]))
        return np.concatenate([f0, [np.exp(-dt / T) if T > 0 else 0.0, T, self.sensors.accel_gate * g, g, dt,
                                    self.sensors.accel_range]])


#: ``OnBoard`` modes, as the compiled loop reads them.
ONBOARD_MODES = {"ideal": 0, "static": 1, "dynamic": 2, "raw": 3}


class OnBoard:
    """What each sensor computes on board every loop sample, from its filtered specific force and rate.

    ``static``: ``theta_a = atan2(f0x + d fx + n_x, f0y + d fy + n_y)`` (exact, not linearised:
    during an impact the accelerometers see several g, far from the linear range).  ``dynamic``:
    the complementary filter ``theta' = w + (theta_a - theta) / T`` stepped exactly for inputs
    held over the sample, ``theta <- a theta + (1 - a) (theta_a + T w)``, started in its steady
    state; while the specific force is further than ``accel_gate g`` from the gravity the fused
    angle expects, ``g (sin theta, cos theta)`` (an acceleration, or a wrong direction), the gyro
    alone, ``theta <- theta + dt w``.  ``ideal``: the static angle plus the true deviation.
    ``raw``: the nine values ``f0 + d f + n`` as they are (``static`` the readings at rest).  With
    a full-scale ``accel_range`` every accelerometer value is first clipped to it.  The compiled
    loop runs the same steps (:mod:`flexarm.sim._kernel`).

    Parameters
    ----------
    mode : int
        :data:`ONBOARD_MODES`.
    params : numpy.ndarray
        :meth:`SensorDynamics.onboard_parameters` (unused for ``ideal``).
    static : numpy.ndarray
        ``(3,)`` static readings [rad] (``ideal``; ``raw``: the ``(9,)`` readings at rest).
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
        else the 9 filtered deviations; ``raw``: the nine readings)."""
        if self.mode == 0:
            return self.static + rows
        r = self.p[11]
        if self.mode == 3:
            out = self.static + rows + self.noise[k]
            if r > 0.0:
                out[0::3], out[1::3] = np.clip(out[0::3], -r, r), np.clip(out[1::3], -r, r)
            return out
        f = rows + self.noise[k]
        out = np.empty(3)
        a, T, band, g, dt = self.p[6:11]
        for i in range(3):
            fx, fy = self.p[2 * i] + f[3 * i], self.p[2 * i + 1] + f[3 * i + 1]
            if r > 0.0:
                fx, fy = min(max(fx, -r), r), min(max(fy, -r), r)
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


def sensor_dynamics(test_arm, sensors) -> SensorDynamics | None:
    """The internal low-pass of ``sensors`` on ``test_arm`` (None for ``kind = "ideal"``; module text)."""
    if sensors.kind == "ideal":
        return None
    from .inertial import inertial_outputs

    io = inertial_outputs(test_arm, sensors.misalignment)
    wc = 2.0 * np.pi * sensors.filter_hz
    A, B, C = -wc * np.eye(9), wc * np.eye(9), sensing_matrix(sensors)
    if sensors.kind == "raw":
        static = raw_rest(io, C)
    else:
        static = np.asarray(test_arm.static_angles, dtype=float) + io.misalignment
    for m in (A, B, C, static):
        m.setflags(write=False)
    return SensorDynamics(A, B, C, io, static, sensors)


def raw_rest(inertial, C) -> np.ndarray:
    """``(9,)`` the raw readings at rest without biases: per sensor the static specific force as the
    axes ``C`` read it [m/s^2] and the rate 0."""
    f0 = np.zeros(9)
    f0[0::3], f0[1::3] = np.asarray(inertial.static_force, dtype=float).T
    return C @ f0


def gyro_biases(sensors) -> np.ndarray:
    """The three gyros' constant biases [rad/s]: normal, standard deviation ``gyro_bias``, from ``seed``."""
    return np.random.default_rng([int(sensors.seed), 14]).normal(0.0, sensors.gyro_bias, 3)


def accel_biases(sensors) -> np.ndarray:
    """``(3, 2)`` the accelerometers' constant biases on ``fx, fy`` [m/s^2]: normal, standard deviation
    ``accel_bias``, from ``seed``."""
    return np.random.default_rng([int(sensors.seed), 15]).normal(0.0, sensors.accel_bias, (3, 2))


def sensing_matrix(sensors) -> np.ndarray:
    """``(9, 9)`` what the three sensors' axes read of the true ``fx, fy, rate``: per sensor
    ``[[1 + s_x, c_xy, 0], [c_yx, 1 + s_y, 0], [0, 0, 1 + s_w]]`` with the scale-factor errors ``s``
    (standard deviation ``scale_error``) and the accelerometer's cross-axis sensitivities ``c``
    (``cross_axis``), drawn from ``seed``; the identity when both are 0."""
    M = np.eye(9)
    if sensors.scale_error == 0.0 and sensors.cross_axis == 0.0:
        return M
    rng = np.random.default_rng([int(sensors.seed), 17])
    scale = rng.normal(0.0, sensors.scale_error, (3, 3))
    cross = rng.normal(0.0, sensors.cross_axis, (3, 2))
    for i in range(3):
        j = 3 * i
        M[j:j + 3, j:j + 3] += np.diag(scale[i])
        M[j, j + 1], M[j + 1, j] = cross[i]
    return M


def inertial_noise(sensors, dt: float, n_samples: int) -> np.ndarray:
    """``(n_samples, 9)`` errors on the filtered ``fx, fy, rate`` of the three sensors at loop period
    ``dt`` [s], reproducible from ``seed`` and drawn sample by sample (two runs of different lengths
    share the samples they both have):

    - white accelerometer and gyro noise of the given densities (per-sample standard deviation
      ``density / sqrt(2 dt)``, held over the sample) through the internal low-pass (stepped exactly)
      and the axes' scale and cross-axis errors (:func:`sensing_matrix`);
    - each accelerometer axis's constant bias (:func:`accel_biases`) and, for ``dynamic`` and
      ``raw``, each gyro's (:func:`gyro_biases`);
    - the biases' random walk from the run's start (``accel_walk``, ``gyro_walk``: increments of
      standard deviation ``walk sqrt(dt)`` per sample), which a tare at rest does not remove.
    """
    out = np.zeros((n_samples, 9))
    if sensors.kind == "ideal":
        return out
    gyro = 1.0 if sensors.kind in ("dynamic", "raw") else 0.0     # a static inclinometer has no gyro
    if sensors.accel_noise > 0.0 or sensors.gyro_noise > 0.0:
        from scipy.signal import lfilter

        rng = np.random.default_rng([int(sensors.seed), 13])
        sd = np.tile([sensors.accel_noise, sensors.accel_noise, sensors.gyro_noise], 3) / np.sqrt(2.0 * dt)
        w = rng.standard_normal((n_samples, 9)) * sd    # row by row: a longer run starts with the same noise
        a = np.exp(-2.0 * np.pi * sensors.filter_hz * dt)
        out = lfilter([0.0, 1.0 - a], [1.0, -a], w, axis=0)          # x[k+1] = a x[k] + (1 - a) w[k]
        out = out @ sensing_matrix(sensors).T                        # the noise is sensed by the same axes
    if sensors.accel_walk > 0.0 or sensors.gyro_walk * gyro > 0.0:
        rng = np.random.default_rng([int(sensors.seed), 16])
        step = np.tile([sensors.accel_walk, sensors.accel_walk, sensors.gyro_walk * gyro], 3) * np.sqrt(dt)
        walk = np.cumsum(rng.standard_normal((n_samples, 9)) * step, axis=0)
        out += walk - walk[0]                                        # the bias at the start is the constant one
    b = accel_biases(sensors)
    out[:, 0::3] += b[:, 0]
    out[:, 1::3] += b[:, 1]
    if sensors.kind in ("dynamic", "raw"):
        out[:, 2::3] += gyro_biases(sensors)
    return out
