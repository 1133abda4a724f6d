"""The LQG's own discrete model: the design model in first order (or its slowest modes), the
sensors' dynamics and latency appended, an input-disturbance state appended.

:func:`first_order_model` gives ``x = [q, q'] = T z`` of a :class:`~flexarm.linear.LinearModel`
(optionally modally truncated, the damping projected); :func:`with_sensors` appends a
:class:`MeasurementModel` (what the readings are, as linear dynamics of the plant, and their delay
line); :func:`with_input_disturbance` appends the extended state that the law cancels.  The design
on them is :func:`flexarm.controllers.lqg.design_lqg`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eig

from ..errors import ConfigError
from ..linear import LinearModel, zoh

__all__ = ["MeasurementModel", "first_order_model", "with_sensors", "with_input_disturbance", "modes_seen",
           "SEEN_BAND"]

#: A mode is seen by an accelerometer behind a first-order low-pass of cutoff ``f_c`` up to
#: ``SEEN_BAND f_c`` (there the filter still passes a quarter of the amplitude, and a mode's
#: acceleration grows with the square of its frequency): the modes a raw-reading observer keeps.
SEEN_BAND = 4.0


@dataclass(frozen=True, eq=False)
class MeasurementModel:
    """The sensors as an observer may model them: linear dynamics driven by outputs of the plant model.

    ``xs' = A xs + B (Cx x + Du u + Df f)`` with ``x = [q, q']`` of the design model, the readings'
    deviations ``C xs`` [rad], taken ``delay`` loop samples late (latency, plus half the hold of a
    slower output rate).  Built from a sensor description by the caller (the experiments'
    workspace from :func:`flexarm.plant.sensors.sensor_dynamics`).  The readings are three tilt
    angles, or (``[sensors] kind = "raw"``) the nine filtered specific forces and rates
    themselves, ``C`` then ``(9, ns)`` and the controller takes nine readings.

    Attributes
    ----------
    A, B, C : numpy.ndarray
        ``(ns, ns)``, ``(ns, p)``, ``(ny, ns)`` (``ny`` 3 tilts, or 9 raw readings).
    Cx, Du, Df : numpy.ndarray
        ``(p, 2n)``, ``(p,)``, ``(p,)``: the plant outputs that drive the sensors (specific
        forces [m/s^2] and rates [rad/s]) and their feedthrough of the command [N m] and of the
        disturbance force [N].
    delay : int
        Samples between the sensors' reading and the controller's.
    Ca, C0 : numpy.ndarray or None
        ``(p, n)``, ``(p, 2n)``: the drive split as ``Cx = C0 + Ca Aq``, ``Du = Ca Bq_u`` with
        ``dq'' = Aq x + Bq_u u + ...`` the plant's dynamics (``Ca``: the outputs' dependence on the
        accelerations).  Given, the observer's model drives the sensors with *its own* accelerations
        (a modally truncated model's, not the full model's feedthrough, which a truncated model
        would see as a constant acceleration under a constant torque); None: ``Cx``, ``Du`` as given.
    observer_modes : int or None
        The modes the observer keeps at least (its law acts on the design's ``modes`` only, zero on
        the others); None: the design's.
    scale : numpy.ndarray or None
        ``(ny,)`` each reading's noise standard deviation per radian of the design's angle noise
        ``sigma_y`` (raw readings: ``g`` for a specific force [m/s^2 per rad], the gyro's for a
        rate); None: the readings are angles (ones).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Cx: np.ndarray
    Du: np.ndarray
    Df: np.ndarray
    delay: int = 0
    scale: np.ndarray | None = None
    Ca: np.ndarray | None = None
    C0: np.ndarray | None = None
    observer_modes: int | None = None

    @property
    def n_readings(self) -> int:
        """Readings per sample (3 tilts, or 9 raw readings)."""
        return int(self.C.shape[0])


def with_sensors(T, sensors: MeasurementModel, dt: float, A, Bu, Bd):
    """The discrete model ``[z; xs; delay line]`` with the sensors driven by the plant (reduced
    coordinates ``x = T z``) and the measurement row of the delayed readings."""
    nz, ns, d = A.shape[0], sensors.A.shape[0], int(sensors.delay)
    Bs = sensors.B
    if sensors.Ca is None:
        Cx, Du = sensors.Cx @ T, sensors.Du
    else:                         # the model's own accelerations dq'' = T[n:] (A z + Bu u)
        n = T.shape[0] // 2
        Tv = T[n:, :]
        Cx, Du = sensors.C0 @ T + sensors.Ca @ Tv @ A, sensors.Ca @ Tv @ Bu
    Ac = np.block([[A, np.zeros((nz, ns))], [Bs @ Cx, sensors.A]])
    Bc = np.column_stack([np.concatenate([Bu, Bs @ Du]), np.concatenate([Bd, Bs @ sensors.Df])])
    Pa, Ga = zoh(Ac, Bc, dt)
    nxa = nz + ns
    p = sensors.C.shape[0]                                         # 3 tilts, or 9 raw readings
    Cm = np.hstack([np.zeros((p, nz)), sensors.C])
    if d == 0:
        return Pa, Ga, Cm
    N = nxa + p * d
    Phi_d = np.zeros((N, N))
    Phi_d[:nxa, :nxa] = Pa
    Phi_d[nxa:nxa + p, :nxa] = Cm                                  # w1+ = y now
    for j in range(1, d):
        Phi_d[nxa + p * j:nxa + p * j + p, nxa + p * (j - 1):nxa + p * j] = np.eye(p)
    G_d = np.vstack([Ga, np.zeros((p * d, 2))])
    C_d = np.zeros((p, N))
    C_d[:, N - p:] = np.eye(p)                                     # the reading d samples old
    return Phi_d, G_d, C_d


def modes_seen(model: LinearModel, filter_hz: float) -> int:
    """How many of ``model``'s modes lie below ``SEEN_BAND * filter_hz`` [Hz]: those an accelerometer
    behind a first-order low-pass of ``filter_hz`` sees (:attr:`MeasurementModel.observer_modes`)."""
    from scipy.linalg import eigh

    w = np.sqrt(np.abs(eigh(model.K, model.M, eigvals_only=True)))
    return int(np.sum(w < 2.0 * np.pi * SEEN_BAND * float(filter_hz)))


def first_order_model(model: LinearModel, modes: int | None, B_dist):
    """``(A, Bu, Bd, Cy, Cv, T)`` of the first-order model, optionally in the slowest ``modes``
    modes; ``x = [q, q'] = T z`` maps the model's state to the full one."""
    n = model.n
    Cy = np.asarray(model.C_out[:3], dtype=float)
    Bdist = np.zeros(n) if B_dist is None else np.asarray(B_dist, dtype=float).reshape(n)
    if modes is None or modes >= n:
        A, Bs, _, _ = model.state_space()
        Minv = np.linalg.inv(model.M)
        Bd = np.concatenate([np.zeros(n), Minv @ Bdist])
        Cq = np.hstack([Cy, np.zeros_like(Cy)])
        Cv = np.hstack([np.zeros_like(Cy), Cy])
        return A, Bs[:, 0], Bd, Cq, Cv, np.eye(2 * n)
    if modes < 1:
        raise ConfigError("modes", modes, "a number of modes >= 1, or None")
    lam, V = eig(model.K, model.M)
    lam = lam.real
    order = np.argsort(lam)
    V = np.real(V[:, order[:modes]])
    V = V / np.sqrt(np.einsum("ij,ik,kj->j", V, model.M, V))   # mass-normalised: V^T M V = I
    Kr = V.T @ model.K @ V
    Cr = V.T @ model.C @ V
    m = modes
    A = np.block([[np.zeros((m, m)), np.eye(m)], [-Kr, -Cr]])
    Bu = np.concatenate([np.zeros(m), V.T @ model.B])
    Bd = np.concatenate([np.zeros(m), V.T @ Bdist])
    Cq = np.hstack([Cy @ V, np.zeros((3, m))])
    Cv = np.hstack([np.zeros((3, m)), Cy @ V])
    T = np.block([[V, np.zeros_like(V)], [np.zeros_like(V), V]])
    return A, Bu, Bd, Cq, Cv, T


def with_input_disturbance(Phi, Gam, Cq, K, W, q_d):
    """The model with an input-disturbance state appended (``d+ = d``, acting like ``u``), the law
    that cancels it (``K_a = [K, 1]``) and its process noise ``q_d`` [(N m)^2] per sample."""
    nx = Phi.shape[0]
    Phi_a = np.block([[Phi, Gam[:, None]], [np.zeros((1, nx)), np.ones((1, 1))]])
    W_a = np.zeros((nx + 1, nx + 1))
    W_a[:nx, :nx], W_a[nx, nx] = W, q_d
    return Phi_a, np.append(Gam, 0.0), np.hstack([Cq, np.zeros((Cq.shape[0], 1))]), np.append(K, 1.0), W_a
