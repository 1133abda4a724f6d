"""The test arm discretised for the sampled loop.

The plant ``x' = A x + B_u u_a + B_f f`` (``x = [dq, dq']``, plus the actuator-lag state when
``lag > 0``, then the sensors' states when they have dynamics) is discretised *exactly* for a
zero-order-hold command and force (:func:`flexarm.linear.zoh`).  For speed, the discrete plant is
brought to real modal (block-diagonal) form ``z = V^-1 x`` (:func:`scipy.linalg.cdf2rdf`), so that
one sample of the compiled loop (:mod:`flexarm.sim.loop`) costs a few flops per state.  The rows of
its signal matrix are :func:`plant_signals`; :func:`drive_parameters` gives a cylinder drive's
per-sample step (:mod:`flexarm.plant.drive_step`) its parameters.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from scipy.linalg import cdf2rdf, eig

from ..errors import ConfigError
from ..linear import zoh
from ..plant import LinearisedArm
from ..plant.drive import DRIVE_SIGNALS
from ..plant.linearised import DRIVE_ROOT
from ..plant.sensors import SensorDynamics, Sensors, sensor_dynamics


log = logging.getLogger(__name__)

# rows of the plant's signal matrix, in kernel order: the test arm's outputs (the first three are
# the sensor angles; dtheta1 is also the root angle), then the torque at O
PLANT_SIGNALS = ("dtheta1", "dtheta_A2", "dtheta_tip", "tip_deflection", "torque")
_TORQUE = PLANT_SIGNALS.index("torque")
#: Rows appended after :data:`PLANT_SIGNALS` when the sensors have dynamics (kind ``static`` or
#: ``dynamic``): per sensor its filtered specific force and rate, deviations from rest [m/s^2, rad/s].
SENSED_SIGNALS = tuple(f"sensed_{name}{i}" for i in (1, 2, 3) for name in ("fx", "fy", "rate"))


@dataclass(frozen=True, eq=False)
class DiscretePlant:
    """The test arm discretised for a zero-order-hold input at sample period ``dt``.

    Attributes
    ----------
    test_arm : LinearisedArm
    dt : float
        [s].
    lag : float
        Actuator time constant folded into the plant [s].
    Ad, Bd : numpy.ndarray
        ``x[k+1] = Ad x[k] + Bd [u_a, f]``; ``Bd`` is ``(nx, 2)``.
    Cs, Ds : numpy.ndarray
        Signals :data:`PLANT_SIGNALS` ``= Cs x + Ds u_a``.
    V, V_inv : numpy.ndarray or None
        Real modal transformation ``x = V z`` (None when the dense form is used).
    d0, dsup, dsub : numpy.ndarray
        Diagonal, super- and sub-diagonal of the block-diagonal modal ``Ad``.
    Bm, Cm : numpy.ndarray
        Input and signal matrices in the coordinates the kernel steps (modal or original).
    sensors : SensorDynamics or None
        The sensors' dynamics appended to the state (after the arm's and the lag's) and their
        readings appended to the signals (:data:`SENSED_SIGNALS`); None: the sensors read the
        true angles (rows 0..2).
    """

    test_arm: LinearisedArm
    dt: float
    lag: float
    Ad: np.ndarray
    Bd: np.ndarray
    Cs: np.ndarray
    Ds: np.ndarray
    V: np.ndarray | None
    V_inv: np.ndarray | None
    d0: np.ndarray
    dsup: np.ndarray
    dsub: np.ndarray
    Bm: np.ndarray
    Cm: np.ndarray
    sensors: SensorDynamics | None = None

    @property
    def sensor_rows(self) -> np.ndarray:
        """The signal rows the three sensors read (the true angles, or the sensed rows)."""
        return np.arange(3) if self.sensors is None else len(plant_signals(self.test_arm)) + np.arange(len(SENSED_SIGNALS))

    @property
    def sensor_static(self) -> np.ndarray:
        """The sensors' readings at rest [rad]."""
        if self.sensors is None:
            return np.asarray(self.test_arm.static_angles, dtype=float)
        return np.asarray(self.sensors.static_reading, dtype=float)

    @property
    def modal(self) -> bool:
        return self.V is not None

    @property
    def nx(self) -> int:
        return self.Ad.shape[0]

    def to_kernel(self, x: np.ndarray) -> np.ndarray:
        """Original state ``x`` to the kernel's coordinates."""
        return self.V_inv @ x if self.modal else np.array(x, dtype=float)


def continuous_plant(test_arm: LinearisedArm, lag: float = 0.0, sensors: SensorDynamics | None = None):
    """Continuous ``x' = A x + B [u, f]``, signals ``Cs x + Ds u_a`` (lag state after the arm's when
    ``lag > 0``; with ``sensors`` their states last and their readings as :data:`SENSED_SIGNALS`).

    The arm's signals are :func:`plant_signals` of the test arm (with a drive or a rocking chassis,
    the drive's :data:`~flexarm.plant.drive.DRIVE_SIGNALS` after the torque)."""
    A, B, Cs, Ds = _arm_plant(test_arm, lag)
    if sensors is None:
        return A, B, Cs, Ds
    # the inertial outputs y = C x_arm + D [u_a, f] drive the sensors: xs' = As xs + Bs y
    n2 = 2 * test_arm.n
    nx, ns = A.shape[0], sensors.ns
    io = sensors.inertial
    Cy = np.zeros((io.C.shape[0], nx))
    Cy[:, :n2] = io.C
    Dy = np.zeros((io.C.shape[0], 2))
    Dy[:, 1] = io.D[:, 1]
    if lag > 0.0:
        Cy[:, n2] = io.D[:, 0]                 # u_a is the lag state
    else:
        Dy[:, 0] = io.D[:, 0]
    Aa = np.block([[A, np.zeros((nx, ns))], [sensors.B @ Cy, sensors.A]])
    Ba = np.vstack([B, sensors.B @ Dy])
    ny = sensors.C.shape[0]
    Ca = np.block([[Cs, np.zeros((Cs.shape[0], ns))], [np.zeros((ny, nx)), sensors.C]])
    return Aa, Ba, Ca, np.concatenate([Ds, np.zeros(ny)])


def _arm_plant(test_arm: LinearisedArm, lag: float):
    n = test_arm.n
    A, B, Cq = test_arm.state_space()
    dl = test_arm.drive
    names = plant_signals(test_arm)
    torque_row = np.zeros(2 * n)
    feed = 1.0
    if dl is not None:
        torque_row, feed = np.array(dl.torque_row), dl.torque_feedthrough
        if lag > 0.0 and test_arm.root == DRIVE_ROOT:
            raise ConfigError("actuator.lag", lag, "0 s with a cylinder drive (its dynamics are the drive's)")
    elif test_arm.root == "locked":
        cyl = test_arm.arm.cylinder
        torque_row[0], torque_row[n] = -cyl.stiffness, -cyl.damping
    extra = np.zeros((0, 2 * n)) if dl is None else np.array(dl.rows)
    Ds = np.zeros(len(names))
    if lag > 0.0:
        nx = 2 * n + 1
        Aa = np.zeros((nx, nx))
        Aa[:2 * n, :2 * n] = A
        Aa[:2 * n, 2 * n] = B[:, 0]
        Aa[2 * n, 2 * n] = -1.0 / lag
        Ba = np.zeros((nx, 2))
        Ba[2 * n, 0] = 1.0 / lag
        Ba[:2 * n, 1] = B[:, 1]
        Cs = np.zeros((len(names), nx))
        Cs[:_TORQUE, :2 * n] = Cq
        Cs[_TORQUE, :2 * n] = torque_row
        Cs[_TORQUE, 2 * n] = feed
        Cs[_TORQUE + 1:, :2 * n] = extra
        return Aa, Ba, Cs, Ds
    Cs = np.vstack([Cq, torque_row, extra])
    Ds[_TORQUE] = feed
    return A, B, Cs, Ds


def plant_signals(test_arm: LinearisedArm) -> tuple[str, ...]:
    """The rows of the loop's signal matrix for ``test_arm``: :data:`PLANT_SIGNALS`, and with a
    drive or a rocking chassis :data:`flexarm.plant.drive.DRIVE_SIGNALS` after them."""
    return PLANT_SIGNALS + (DRIVE_SIGNALS if test_arm.drive is not None else ())


def drive_parameters(plant: "DiscretePlant") -> tuple[np.ndarray, np.ndarray] | None:
    """The drive step's parameters and its rows ``g`` (:func:`flexarm.plant.drive_step.step_parameters`)
    for a plant driven by a cylinder; None for the others."""
    arm = plant.test_arm
    if arm.root != DRIVE_ROOT:
        return None
    from ..plant.drive_step import step_parameters

    V = plant.V if plant.modal else np.eye(plant.nx)
    return step_parameters(arm, plant_signals(arm), plant.Ad, plant.Bd, plant.Cs, V, plant.dt)


def discretise(test_arm: LinearisedArm, dt: float, lag: float = 0.0, sensors: Sensors | None = None) -> DiscretePlant:
    """Exact zero-order-hold discretisation of the test arm (with the sensors' dynamics, if any).

    Parameters
    ----------
    test_arm : LinearisedArm
    dt : float
        Sample period [s].
    lag : float
        Actuator first-order time constant [s] (0: none).
    sensors : Sensors, optional
        Sensors whose kind has dynamics (``static``, ``dynamic``): appended to the plant
        (:func:`flexarm.plant.sensors.sensor_dynamics`).  None or ``ideal``: none.
    """
    if not (np.isfinite(dt) and dt > 0.0):
        raise ConfigError("dt", dt, "a sample period > 0 s")
    dynamics = None if sensors is None else sensor_dynamics(test_arm, sensors)
    A, B, Cs, Ds = continuous_plant(test_arm, lag, dynamics)
    nx = A.shape[0]
    Ad, Bd = zoh(A, B, dt)
    V = V_inv = None
    try:
        w, v = eig(Ad)
        lam_r, V_r = cdf2rdf(w, v)
        V_inv_r = np.linalg.inv(V_r)
        err = np.linalg.norm(V_r @ lam_r @ V_inv_r - Ad) / np.linalg.norm(Ad)
        cond = np.linalg.cond(V_r)
        if err < 1e-10 and cond < 1e8:
            V, V_inv = V_r, V_inv_r
            d0 = np.ascontiguousarray(np.diag(lam_r))
            dsup = np.concatenate([np.diag(lam_r, 1), [0.0]])
            dsub = np.concatenate([[0.0], np.diag(lam_r, -1)])
            Bm = V_inv @ Bd
            Cm = Cs @ V
        else:
            log.info("modal form rejected (reconstruction %.2g, condition %.2g): dense loop", err, cond)
    except (np.linalg.LinAlgError, ValueError) as exc:  # pragma: no cover - defensive
        log.info("modal form failed (%s): dense loop", exc)
    if V is None:
        d0 = dsup = dsub = np.zeros(nx)
        Bm, Cm = Bd.copy(), Cs.copy()
    return DiscretePlant(test_arm, float(dt), float(lag), Ad, Bd, Cs, Ds, V, V_inv, d0, dsup, dsub,
                         np.ascontiguousarray(Bm), np.ascontiguousarray(Cm), dynamics)
