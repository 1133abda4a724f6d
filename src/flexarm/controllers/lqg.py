"""LQG (an LQR law on a Kalman observer) from the three tilt angles, designed on any :class:`~flexarm.linear.LinearModel`.

Two uses:

- the *reference*: on the high-fidelity arm's own model (``build_linearised_arm(arm, "torque").linear``)
  it is the best a model-based controller with full knowledge of that model does with the same
  three sensors and the same actuator limit (case ``lqr``);
- a *grey-box* design: on the equivalent three-rod model (``fit_equivalent(arm).linear``, the
  same model the ADRC is designed on, six states) it knows nothing of the test arm (case
  ``lqg_tuned``, weights from ``flexarm tune --controller lqg``).

Design (discrete, at the controller's sample period ``dt``, plant ZOH-discretised exactly):

- state ``x = [q, q']`` of the model (deviation from the static state), ``y = C_out[:3] q``;
- LQR: minimise ``sum x^T Q x + r u^2`` with ``Q = Cy^T diag(q_angles) Cy + Cv^T diag(q_rates) Cv``
  (``Cv`` the angle *rates*), gain ``K`` from :func:`scipy.linalg.solve_discrete_are`;
- Kalman filter (current-estimator form): process noise of standard deviation ``sigma_w`` [N m]
  on the input channel (and optionally ``sigma_f`` [N] through a disturbance vector ``B_dist``,
  e.g. the impact point's), white measurement noise ``sigma_y`` [rad] on each angle.

One sample of :meth:`LQG.step`::

    xhat = xbar + L (y - Cy xbar)          (correct with the angle deviations y)
    u_raw = -K xhat;   u = clip(u_raw)
    xbar  = Phi xhat + Gam u               (predict with the *applied* u: no windup)

Split form: ``Cc = -K (I - L Cy)``, ``Dy = -K L``, ``Ac = Phi (I - L Cy)``, ``By = Phi L``,
``Bu = Gam``.  With ``sigma_d > 0`` (:class:`LQGWeights`) the controller's model carries one more
state, an input disturbance ``d`` that the estimator tracks and the law cancels
(``u = -K xhat - dhat``): the ADRC's extended state on the whole model
(:mod:`flexarm.controllers.model_adrc`).  With ``modes`` the observer and regulator use only the
slowest ``modes`` modes of ``(K, M)`` (modal truncation, the damping projected), which keeps the
controller small.

Over 400 lines on purpose: the one design (its checks, the law, the observer with the sensors'
model, the integral action on measured or estimated angles) and the controller that runs it,
with its raw-reading path, belong together; the models it is built on are in :mod:`.lqg_model`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import solve_discrete_are

from ..errors import ConfigError
from ..linear import LinearModel, zoh
from . import sensor_faults as sf
from .base import DiscreteController, DiscreteMatrices, check_common, real_readings
from .lqg_model import MeasurementModel, first_order_model, with_input_disturbance, with_sensors

__all__ = ["LQG", "LQGParts", "LQGWeights", "design_lqg", "DEFAULT_LQG", "lqg_weights"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class LQGWeights:
    """Weights of the LQG design.

    Attributes
    ----------
    q_angles : tuple of float
        Weights on the three tilt-angle deviations (rod 1, A2, tip) [1/rad^2].
    q_rates : tuple of float
        Weights on their rates [1/(rad/s)^2].
    r : float
        Weight on the command [1/(N m)^2].
    sigma_w : float
        Process-noise standard deviation on the input channel [N m] (Kalman design).
    sigma_f : float
        Process-noise standard deviation of a force through ``B_dist`` [N] (0: none).
    sigma_y : float
        Measurement-noise standard deviation of each angle [rad].
    modes : int or None
        Keep only the slowest ``modes`` modes for the controller (None: the full model).
    q_int : float
        Weight on the integral ``z = sum dt (w . y)`` of a measured angle combination ``w`` (the
        flat output's ``c``, passed to :func:`design_lqg` as ``int_weights``) [1/(rad s)^2] (0: no
        integral action, the default).  With ``q_int > 0`` the law also feeds back ``z``, so at
        rest ``w . y = 0`` under any constant load, wherever it acts.  ``z`` keeps integrating
        while the command is at its limit (no anti-windup yet; the packaged ``lqi_tuned`` never
        reaches the limit in the impact experiment).
    sigma_d : float
        Random-walk intensity of an *input disturbance* state ``d`` [N m/sqrt(s)] (0: none, the
        default).  With ``sigma_d > 0`` the estimator carries ``d`` (``x+ = Phi x + Gam (u + d)``,
        ``d+ = d + w``, ``var(w) = sigma_d^2 dt``) and the law cancels it, ``u = -K xhat - dhat``:
        the extended state of an ADRC (the total disturbance at the input), estimated here from
        the three angles on the whole model (a model-based ESO).
    """

    q_angles: tuple[float, float, float] = (0.0, 0.0, 1.0)
    q_rates: tuple[float, float, float] = (0.0, 0.0, 0.0)
    r: float = 1e-5
    sigma_w: float = 5.0
    sigma_f: float = 20.0
    sigma_y: float = 1e-3
    modes: int | None = 10
    sigma_d: float = 0.0
    q_int: float = 0.0


#: The default reference design (weights picked once by hand on the built-in arm, see docs/tuning.md).
DEFAULT_LQG = LQGWeights()


def lqg_weights(params: dict) -> LQGWeights:
    """:class:`LQGWeights` from a spec's weights (``r``, ``q_rate`` the tip-rate weight ``q_rates[2]``,
    ``sigma_w``, ``sigma_f``, ``sigma_y``, ``modes``, ``sigma_d``, ``q_int``, ``q_root`` the
    root-angle weight ``q_angles[0]``: the fields of the LQG specs' group ``"lqg"``,
    :mod:`flexarm.controllers.specs`); other keys are not read, a missing key keeps
    :data:`DEFAULT_LQG`'s value (``modes = 0`` the default truncation; the equivalent model has
    fewer modes anyway)."""
    w = DEFAULT_LQG
    changes = {k: float(params[k]) for k in ("r", "sigma_w", "sigma_f", "sigma_y", "sigma_d", "q_int")
               if params.get(k) is not None}
    if params.get("q_rate") is not None:
        changes["q_rates"] = (0.0, 0.0, float(params["q_rate"]))
    if params.get("q_root") is not None:
        changes["q_angles"] = (float(params["q_root"]),) + tuple(w.q_angles[1:])
    if params.get("modes"):
        changes["modes"] = int(params["modes"])
    return replace(w, **changes)


@dataclass(frozen=True, eq=False)
class LQGParts:
    """What :func:`design_lqg` computes for an :class:`LQG`: its discrete model, gains and integral action.

    Attributes
    ----------
    Phi, Gam, Cy : numpy.ndarray
        The controller's discrete model (state, input column, measured rows).
    K : numpy.ndarray
        ``(nx,)`` regulator row [N m per state unit].
    L : numpy.ndarray
        ``(nx, 3)`` Kalman gain (current-estimator form).
    Kz : float
        Gain on the integral state [N m/(rad s)] (0 without integral action).
    int_weights : numpy.ndarray or None
        ``(3,)`` the integrated angle combination (None: no integrator state).
    int_row : numpy.ndarray or None
        ``(nx,)`` with raw readings (no angle is read): the integrand is the *estimated* angle
        combination ``int_row . xhat`` (``int_weights`` on the estimate's tilt rows); None: the
        measured ``int_weights . y``.
    """

    Phi: np.ndarray
    Gam: np.ndarray
    Cy: np.ndarray
    K: np.ndarray
    L: np.ndarray
    Kz: float = 0.0
    int_weights: np.ndarray | None = None
    int_row: np.ndarray | None = None


class LQG(DiscreteController):
    """Discrete LQG from the three tilt angles; build it with :func:`design_lqg`.

    Attributes
    ----------
    dt, u_limit, theta_ref
        As for every controller (:mod:`flexarm.controllers.base`).
    c : numpy.ndarray
        ``(0, 0, 1)``: :meth:`F` reports the tip-angle deviation (there is no flat output here).
    K : numpy.ndarray
        ``(nx,)`` regulator row [N m per state unit].
    L : numpy.ndarray
        ``(nx, 3)`` Kalman gain (current-estimator form).
    Phi, Gam, Cy : numpy.ndarray
        The controller's discrete model.
    weights : LQGWeights
    Kz : float
        Gain on the integral state ``z`` [N m/(rad s)] (0 without integral action).
    int_weights : numpy.ndarray or None
        ``(3,)`` the integrated angle combination ``w`` (None: no integrator state).
    signals : dict
        Last ``F`` (tip), ``u_raw``, ``u``.
    """

    def __init__(self, parts: LQGParts, dt, u_limit, theta_ref, weights):
        self.Phi, self.Gam, self.Cy = parts.Phi, parts.Gam, parts.Cy
        self.n_y = int(self.Cy.shape[0])
        self.K, self.L = parts.K, parts.L
        self.Kz = float(parts.Kz)
        w = parts.int_weights
        self.int_weights = None if w is None else np.asarray(w, dtype=float).reshape(3)
        self.int_row = None if parts.int_row is None else np.asarray(parts.int_row, dtype=float).reshape(-1)
        self.dt, self.u_limit, self.theta_ref = dt, u_limit, theta_ref
        self.weights = weights
        self.c = np.array([0.0, 0.0, 1.0]) if self.n_y == 3 else np.zeros(self.n_y)   # raw: no angle read
        self.signals: dict[str, float] = {}
        self.reset(theta_ref)

    @property
    def nx(self) -> int:
        return self.Phi.shape[0]

    def _start(self, angles, u: float = 0.0) -> None:
        """Start from rest: the prediction ``xbar = 0`` (the arm at its static state).

        ``u`` is recorded only; the estimator starts at rest, so the first command is ``-K L y``.
        """
        self._xbar = np.zeros(self.nx)
        self._z = 0.0
        self.signals = {"F": self.F(angles), "u_raw": float(u), "u": float(u)}

    def _update(self, angles) -> float:
        """One sample on trusted readings: absolute angles [rad] -> applied command ``u`` [N m]
        (:meth:`step` guards the readings first)."""
        y = self._angles(angles) - self.theta_ref
        xhat = self._xbar + self.L @ (y - self.Cy @ self._xbar)
        u_raw = float(-self.K @ xhat - self.Kz * self._z)
        u = self.limit(u_raw)
        self._xbar = self.Phi @ xhat + self.Gam * u
        if self.int_row is not None:      # raw readings: the integral of the estimated combination
            self._z += self.dt * float(self.int_row @ xhat)
        elif self.int_weights is not None:
            self._z += self.dt * float(self.int_weights @ y)
        self.signals = {"F": float(y[2]) if self.n_y == 3 else 0.0, "u_raw": u_raw, "u": u}
        return u

    # -- nine raw readings (``[sensors] kind = "raw"``): the readings pass unguarded (the sensor-fault
    #    guard handles three tilt readings; the loops refuse injected faults with raw readings), a
    #    command that is not finite restarts the estimator with the safe command

    def reset(self, angles, u: float = 0.0) -> None:
        """Bumpless start (:meth:`DiscreteController.reset`); with nine raw readings [m/s^2, rad/s]
        no guard: they must be finite."""
        if self.n_y == 3:
            return super().reset(angles, u)
        a = real_readings(angles, self.n_y, "readings")
        if isinstance(u, (bool, complex, str)) or not np.isfinite(float(u)):
            raise ConfigError("u", u, "a finite command [N m]")
        self._status = 0
        self._start(a, float(u))

    def step_checked(self, readings) -> tuple[float, int]:
        """One sample (:meth:`DiscreteController.step_checked`); with nine raw readings unguarded."""
        if self.n_y == 3:
            return super().step_checked(readings)
        a = real_readings(readings, self.n_y, "readings")
        if not hasattr(self, "_xbar"):
            self.reset(self.theta_ref)
        u = self._update(a)
        word = 0
        if not (np.isfinite(u) and np.isfinite(self.signals.get("u_raw", u))):
            word = sf.COMMAND_FAULT
            self._start(a, sf.SAFE_COMMAND)
            u = sf.SAFE_COMMAND
            self.signals = {**self.signals, "u_raw": u, "u": u}
        self._status = word
        self.signals["status"] = float(word)
        return u, word

    def prediction_rows(self) -> np.ndarray:
        """``Cp = [Cy, 0]``: the estimator's predicted readings ``Cy xbar`` (a rejected reading is
        replaced by it: the estimator coasts on its model for that sensor); None with nine raw
        readings (no guard)."""
        if self.n_y != 3:
            return None
        Cp = np.zeros((3, self.state.shape[0]))
        Cp[:, :self.nx] = self.Cy
        return Cp

    @property
    def state(self) -> np.ndarray:
        """The controller state ``x_c`` (the estimator's prediction for the next sample, then ``z``)."""
        return self._xbar.copy() if self.int_weights is None else np.append(self._xbar, self._z)

    def discrete_matrices(self) -> DiscreteMatrices:
        """The split form of one sample (see the module text)."""
        ILC = np.eye(self.nx) - self.L @ self.Cy
        Ac, By, Bu, Cc = self.Phi @ ILC, self.Phi @ self.L, self.Gam.copy(), -self.K @ ILC
        states = tuple(f"xhat{i}" for i in range(self.nx))
        if self.int_weights is not None:  # z+ = z + dt w . y (raw: dt r . xhat);  u gets -Kz z
            n = self.nx
            if self.int_row is None:
                Az, Bz = np.zeros((1, n)), self.dt * self.int_weights[None, :]
            else:
                Az, Bz = self.dt * (self.int_row @ ILC)[None, :], self.dt * (self.int_row @ self.L)[None, :]
            Ac = np.block([[Ac, np.zeros((n, 1))], [Az, np.ones((1, 1))]])
            By = np.vstack([By, Bz])
            Bu, Cc, states = np.append(Bu, 0.0), np.append(Cc, -self.Kz), states + ("z",)
        return DiscreteMatrices(Ac=Ac, By=By, Bu=Bu, Cc=Cc, Dy=-self.K @ self.L, dt=self.dt, states=states)


def _observer_modes(modes: int | None, sensors: MeasurementModel, n: int) -> int | None:
    """The modes the observer keeps: the design's ``modes``, or more when the sensors ask for more
    (:attr:`MeasurementModel.observer_modes`: raw accelerometers see every mode their low-pass
    passes); None: the full model."""
    want = getattr(sensors, "observer_modes", None)
    if modes is None or want is None or want <= modes:
        return modes
    return int(min(want, n - 1))      # (a modal truncation: the law is padded in modal coordinates)


def _padded_gain(K: np.ndarray, m: int, m_obs: int) -> np.ndarray:
    """The law ``K`` on ``[q_r, v_r]`` of ``m`` modes as a row on ``m_obs >= m`` modes (zero on the
    modes it does not act on; the slowest ``m`` come first in both)."""
    out = np.zeros(2 * m_obs)
    out[:m], out[m_obs:m_obs + m] = K[:m], K[m:2 * m]
    return out


def design_lqg(model: LinearModel, dt: float, weights: LQGWeights = DEFAULT_LQG, u_limit: float | None = None,
               theta_ref=None, B_dist=None, int_weights=None, sensors: MeasurementModel | None = None) -> LQG:
    """An LQG controller on ``model`` from its three tilt angles.

    Parameters
    ----------
    model : LinearModel
        Plant; ``C_out`` rows 0..2 = the tilt-angle deviations [rad], input ``u`` [N m].  Pass the
        high-fidelity arm's model for the reference design that knows everything (case ``lqr``).
    dt : float
        Sample period [s].
    weights : LQGWeights
    u_limit : float or None
        Command limit +- [N m]; None = unlimited.  (LQR itself is unconstrained; the limit is
        applied to its command and the estimator is fed the applied value.)
    theta_ref : array_like or None
        Target absolute angles [rad] (the static readings); None = zeros.
    B_dist : array_like or None
        ``(n,)`` generalised force of a unit disturbance force (e.g. ``LinearisedArm.B_force``) for the
        Kalman design; None: input-channel noise only.
    int_weights : array_like or None
        ``(3,)`` the measured angle combination whose integral ``weights.q_int`` penalises (e.g. the
        flat output's ``c``); required when ``q_int > 0``.  The LQR is then solved on
        ``[x; z]`` with ``z+ = z + dt w . Cy x``; with nine raw readings (no angle read) the
        controller integrates the estimated combination ``w . Cy xhat``.
    sensors : MeasurementModel, optional
        What the sensors read, as linear dynamics of ``model`` (an accelerometer tilt behind its
        filter, a complementary filter, the latency; or the nine raw specific forces and rates,
        then ``theta_ref`` is their nine values at rest and the controller takes nine readings,
        each reading's noise ``sigma_y`` times its ``scale``): the Kalman filter estimates the state from
        the readings through them (its model is ``[x; xs; delay line]``), while the regulator
        weighs the true angles (its gain is zero on the sensor states: they do not act on the arm).
        None: the readings are the angles.

    Raises
    ------
    ConfigError
        On bad weights, or when a Riccati equation has no stabilising solution.
    """
    if model.C_out.shape[0] < 3:
        raise ConfigError("model.C_out", model.C_out.shape, "at least 3 rows (the tilt angles)")
    qa, qv = np.asarray(weights.q_angles, float), np.asarray(weights.q_rates, float)
    if qa.shape != (3,) or qv.shape != (3,) or np.any(qa < 0) or np.any(qv < 0) or not (np.all(np.isfinite(qa))
                                                                                      and np.all(np.isfinite(qv))):
        raise ConfigError("weights.q_angles/q_rates", (weights.q_angles, weights.q_rates), "three finite weights >= 0 each")
    for name in ("r", "sigma_w", "sigma_y"):
        v = getattr(weights, name)
        if not (np.isfinite(v) and v > 0):
            raise ConfigError(f"weights.{name}", v, "a finite value > 0")
    for name in ("sigma_f", "sigma_d", "q_int"):
        v = getattr(weights, name)
        if not (np.isfinite(v) and v >= 0):
            raise ConfigError(f"weights.{name}", v, "a finite value >= 0")
    n_y = 3 if sensors is None else sensors.n_readings
    dt, u_limit, ref = check_common(dt, u_limit, theta_ref, n_y)
    w_int = None
    if weights.q_int > 0:
        w_int = None if int_weights is None else np.asarray(int_weights, dtype=float).reshape(-1)
        if w_int is None or w_int.shape != (3,) or not np.all(np.isfinite(w_int)) or not np.any(w_int):
            raise ConfigError("int_weights", int_weights, "three finite angle weights, not all 0 (q_int > 0)")
    A, Bu, Bd, Cq, Cv, T = first_order_model(model, weights.modes, B_dist)
    Phi, G = zoh(A, np.column_stack([Bu, Bd]), dt)
    Gam, Gam_d = G[:, 0], G[:, 1]
    nx = Phi.shape[0]
    Cmeas = Cq
    Q = Cq.T @ np.diag(qa) @ Cq + Cv.T @ np.diag(qv) @ Cv + 1e-9 * np.eye(nx)
    R = np.array([[weights.r]])
    Kz = 0.0
    try:
        if w_int is None:
            P = solve_discrete_are(Phi, Gam[:, None], Q, R)
            K = np.linalg.solve(R + Gam[None, :] @ P @ Gam[:, None], Gam[None, :] @ P @ Phi)[0]
        else:  # integral action: the LQR on [x; z], z+ = z + dt w . Cy x
            Phi_z = np.block([[Phi, np.zeros((nx, 1))], [dt * (w_int @ Cq)[None, :], np.ones((1, 1))]])
            Gam_z = np.append(Gam, 0.0)
            Q_z = np.block([[Q, np.zeros((nx, 1))], [np.zeros((1, nx)), np.full((1, 1), weights.q_int)]])
            P = solve_discrete_are(Phi_z, Gam_z[:, None], Q_z, R)
            K_z = np.linalg.solve(R + Gam_z[None, :] @ P @ Gam_z[:, None], Gam_z[None, :] @ P @ Phi_z)[0]
            K, Kz = K_z[:nx], float(K_z[nx])
        rho_c = np.max(np.abs(np.linalg.eigvals(Phi - np.outer(Gam, K))))
        int_row = None
        if sensors is not None:       # the observer's model: the arm, the sensors, the latency
            m_obs = _observer_modes(weights.modes, sensors, model.n)
            Cq_obs = Cq
            if m_obs != weights.modes:    # the observer keeps more modes than the law acts on
                A, Bu, Bd, Cq_obs, _, T = first_order_model(model, m_obs, B_dist)
                K = _padded_gain(K, nx // 2, A.shape[0] // 2)
                nx = A.shape[0]
            Phi, G, Cmeas = with_sensors(T, sensors, dt, A, Bu, Bd)
            Gam, Gam_d = G[:, 0], G[:, 1]
            K = np.concatenate([K, np.zeros(Phi.shape[0] - nx)])
            if w_int is not None and n_y != 3:    # no angle read: integrate the estimated one
                int_row = np.concatenate([w_int @ Cq_obs, np.zeros(Phi.shape[0] - nx)])
        W = weights.sigma_w**2 * np.outer(Gam, Gam) + weights.sigma_f**2 * np.outer(Gam_d, Gam_d)
        if weights.sigma_d > 0:  # the extended state d at the input: estimated, then cancelled
            Phi, Gam, Cmeas, K, W = with_input_disturbance(Phi, Gam, Cmeas, K, W, weights.sigma_d**2 * dt)
            int_row = None if int_row is None else np.append(int_row, 0.0)
        W = W + 1e-12 * np.eye(Phi.shape[0])
        if sensors is None or sensors.scale is None:
            V = weights.sigma_y**2 * np.eye(3)
        else:                         # each reading's noise in proportion (raw: specific force, rate)
            V = weights.sigma_y**2 * np.diag(np.asarray(sensors.scale, dtype=float)**2)
        S = solve_discrete_are(Phi.T, Cmeas.T, W, V)       # a-priori error covariance
        L = S @ Cmeas.T @ np.linalg.inv(Cmeas @ S @ Cmeas.T + V)  # current-estimator gain
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise ConfigError("weights", weights, f"weights with a stabilising Riccati solution ({exc})") from None
    rho_o = np.max(np.abs(np.linalg.eigvals(Phi - L @ Cmeas @ Phi)))
    log.info("LQG (%d states, dt %g s): regulator |z|max %.6f, estimator |z|max %.6f", Phi.shape[0], dt, rho_c,
             rho_o)
    return LQG(LQGParts(Phi, Gam, Cmeas, K, L, Kz, w_int, int_row), dt, u_limit, ref, weights)
