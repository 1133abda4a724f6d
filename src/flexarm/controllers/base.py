"""What every discrete controller of flexarm shares: the reference, the limit, the split form.

A controller reads the three measured absolute tilt angles [rad] once per sample and returns
the torque increment ``u = dtau`` [N m] about the static holding torque, limited to
``+-u_limit``.  Internally it works on ``y = angles - theta_ref`` and on the flat output
``F = c^T y``.

Split form (for compiled loops and for analysis), one sample ``k``::

    u_raw[k]   = Cc x_c[k] + Dy y[k]
    u[k]       = clip(u_raw[k], -u_limit, u_limit)          (the applied command)
    x_c[k+1]   = Ac x_c[k] + By y[k] + Bu u[k]

:meth:`DiscreteController.linear_system` closes ``u = u_raw`` (no limit).

Sensor faults: :meth:`DiscreteController.step` passes the readings through the sensor-fault guard
of :mod:`flexarm.controllers.sensor_faults` first (rejected readings held, safe command
:data:`~flexarm.controllers.sensor_faults.SAFE_COMMAND` after a run of faults or a stuck sensor,
recovery by itself); :meth:`~DiscreteController.step_checked` returns the status word beside the
command.  Readings must be three real numbers: a string, a mapping, complex numbers or an object
array raise :class:`~flexarm.errors.InputTypeError` (a ``TypeError``), a wrong count
:class:`~flexarm.errors.ConfigError`; NaN, inf or absurd values are faults, not errors.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError, InputTypeError
from . import sensor_faults as sf

__all__ = ["DiscreteMatrices", "DiscreteController", "uniform_reference", "real_readings", "start_map"]


@dataclass(frozen=True)
class DiscreteMatrices:
    """``x_c[k+1] = Ac x_c + By y + Bu u``, ``u_raw = Cc x_c + Dy y`` (see the module text).

    Attributes
    ----------
    Ac : numpy.ndarray
        ``(nc, nc)``.
    By : numpy.ndarray
        ``(nc, 3)`` from the angle deviations [rad].
    Bu : numpy.ndarray
        ``(nc,)`` from the applied (limited) command [N m].
    Cc : numpy.ndarray
        ``(nc,)``.
    Dy : numpy.ndarray
        ``(3,)``.
    dt : float
        Sample period [s].
    states : tuple of str
        Labels of ``x_c``.
    """

    Ac: np.ndarray
    By: np.ndarray
    Bu: np.ndarray
    Cc: np.ndarray
    Dy: np.ndarray
    dt: float
    states: tuple[str, ...] = ()


def start_map(controller) -> tuple[np.ndarray, np.ndarray]:
    """``(Ry, Ru)``: the controller's bumpless start ``x = Ry (angles - theta_ref) + Ru u0`` after
    ``reset(angles, u0)``, probed (``(nc, 3)`` [1/rad] and ``(nc,)`` [1/(N m)]); the controller is
    left reset at ``theta_ref``.

    Raises
    ------
    ConfigError
        If the start is not linear in the first reading and command.
    """
    ref = np.asarray(controller.theta_ref, dtype=float).copy()
    nc = np.atleast_2d(controller.discrete_matrices().Ac).shape[0]

    def start(y0, u0):
        controller.reset(ref + y0, u0)
        return np.asarray(controller.state, dtype=float).reshape(nc)

    base = start(np.zeros(3), 0.0)
    reset_y = np.column_stack([start(np.eye(3)[i] * 1e-2, 0.0) - base for i in range(3)]) / 1e-2
    reset_u = start(np.zeros(3), 1.0) - base
    probe_y, probe_u = np.array([0.03, -0.02, 0.01]), -2.5
    ok = (np.allclose(base, 0.0, atol=1e-12)
          and np.allclose(start(probe_y, probe_u), reset_y @ probe_y + reset_u * probe_u, rtol=1e-9, atol=1e-12))
    controller.reset(ref, 0.0)
    if not ok:
        raise ConfigError("controller.reset", type(controller).__name__,
                          "a start state linear in the first reading and command")
    return reset_y, reset_u


def uniform_reference(theta0: float, n: int = 3) -> np.ndarray:
    """The paper's single target elevation for every rod (docs/theory.md Sec. 5) [rad].

    Mind that ``c^T (theta - theta0)`` differs from ``c^T (theta - theta_s)`` by the static sag
    ``c^T (theta_s - theta0)``: a controller aimed at it lifts the arm until the weighted mean
    angle equals ``theta0``.
    """
    return np.full(n, float(theta0))


def check_common(dt: float, u_limit: float | None, theta_ref, n: int) -> tuple[float, float | None, np.ndarray]:
    """Validate ``dt`` [s], ``u_limit`` [N m] and ``theta_ref`` [rad] (``None`` = zeros)."""
    if not (np.isfinite(dt) and dt > 0):
        raise ConfigError("dt", dt, "a sample period > 0 s")
    if u_limit is not None and not (np.isfinite(u_limit) and u_limit > 0):
        raise ConfigError("u_limit", u_limit, "a torque limit > 0 N m, or None for no limit")
    ref = np.zeros(n) if theta_ref is None else np.asarray(theta_ref, dtype=float)
    if ref.shape != (n,) or not np.all(np.isfinite(ref)):
        raise ConfigError("theta_ref", theta_ref, f"{n} finite target angles [rad]")
    return float(dt), (None if u_limit is None else float(u_limit)), ref


def real_readings(angles, n: int = 3, field: str = "angles") -> np.ndarray:
    """``angles`` as ``(n,)`` float64, refusing what is not ``n`` real numbers.

    Raises
    ------
    InputTypeError
        A string, bytes, a mapping, complex numbers, booleans or an object array (e.g. holding None).
    ConfigError
        Not ``n`` values.
    """
    if type(angles) is np.ndarray and angles.dtype == np.float64 and angles.shape == (n,):
        return angles.copy()  # the common case, fast
    if isinstance(angles, (str, bytes, Mapping)):
        raise InputTypeError(field, type(angles).__name__, f"{n} real numbers (absolute tilt angles [rad])")
    try:
        a = np.asarray(angles)
    except (TypeError, ValueError) as exc:  # ragged sequences and the like
        raise InputTypeError(field, type(angles).__name__, f"{n} real numbers ({exc})") from None
    if a.dtype.kind not in "fiu":
        raise InputTypeError(field, f"{type(angles).__name__} of {a.dtype}",
                             f"{n} real numbers (absolute tilt angles [rad])")
    if a.shape != (n,):
        raise ConfigError(field, a.shape, f"shape ({n},) (absolute tilt angles [rad])")
    return a.astype(np.float64, copy=True)


class DiscreteController:
    """Shared behaviour; subclasses implement ``_start(a, u)`` (the bumpless start from a reading
    ``a`` with ``u`` in force), ``_update(a) -> u`` (one sample on trusted readings) and
    ``discrete_matrices``; :meth:`reset` and :meth:`step` wrap them in the sensor-fault guard."""

    dt: float
    u_limit: float | None
    theta_ref: np.ndarray
    c: np.ndarray
    #: The sensor-fault policy (:meth:`set_fault_policy`; the registry's designs use the arm's).
    fault_policy: sf.SensorFaultPolicy = sf.DEFAULT_POLICY

    # -- the guarded protocol

    def set_fault_policy(self, policy: sf.SensorFaultPolicy) -> None:
        """Use ``policy`` from now on (the controller restarts at ``theta_ref``)."""
        if not isinstance(policy, sf.SensorFaultPolicy):
            raise ConfigError("fault_policy", type(policy).__name__, "a SensorFaultPolicy")
        self.fault_policy = policy
        self._fault_p = policy.parameters(self.dt)
        self._fault_p.setflags(write=False)
        self.reset(self.theta_ref)

    @property
    def fault_parameters(self) -> np.ndarray:
        """The policy's parameter vector at this controller's ``dt`` (what the guard functions read)."""
        p = getattr(self, "_fault_p", None)
        if p is None:
            p = self._fault_p = self.fault_policy.parameters(self.dt)
            p.setflags(write=False)
        return p

    def reset(self, angles, u: float = 0.0) -> None:
        """Bumpless start from measured absolute angles [rad] with the command ``u`` [N m] in force.

        An untrusted reading (not finite, beyond the policy's range) is replaced by ``theta_ref``
        and the controller starts in safe mode (it leaves it once valid readings come).
        """
        a = real_readings(angles, self.theta_ref.shape[0])
        if isinstance(u, (bool, complex, str)) or not math.isfinite(float(u)):
            raise ConfigError("u", u, "a finite command [N m]")
        # the guard's arrays as Python lists here: the same functions, several times faster per sample
        # than element access on numpy arrays (the compiled loop runs them on arrays)
        self._guard = sf.new_guard().tolist()
        self._guard_p = self.fault_parameters.tolist()
        self._clean = [0.0, 0.0, 0.0]
        self._status = sf.guard_reset(a.tolist(), self.theta_ref.tolist(), self._guard_p, self._guard, self._clean)
        self._start(np.array(self._clean), float(u))

    def step(self, angles) -> float:
        """One sample: measured absolute angles [rad] -> applied command ``u`` [N m] (see
        :meth:`step_checked`, which also returns the status word)."""
        return self.step_checked(angles)[0]

    def step_checked(self, angles) -> tuple[float, int]:
        """One sample through the sensor-fault guard: ``(u [N m], status word)``.

        The status bits are those of :mod:`flexarm.controllers.sensor_faults`; in safe mode ``u`` is
        :data:`~flexarm.controllers.sensor_faults.SAFE_COMMAND` and the state is frozen.
        """
        a = real_readings(angles, self.theta_ref.shape[0])
        if not hasattr(self, "_guard"):
            self.reset(self.theta_ref)
        word = sf.guard_step(a.tolist(), self._guard_p, self._guard, self._clean)
        clean = np.array(self._clean)
        if word & (sf.FAULT_1 | sf.FAULT_2 | sf.FAULT_3):
            Cp = self.prediction_rows()
            if Cp is not None:
                sf.predict_faulty(word, Cp, self.state, self.theta_ref, clean)
        if word & sf.RECOVERED:
            self._start(clean, sf.SAFE_COMMAND)
        if word & sf.SAFE:
            u = sf.SAFE_COMMAND
            self.signals = {**self.signals, "u_raw": u, "u": u}
        else:
            u = self._update(clean)
            if not (math.isfinite(u) and math.isfinite(self.signals.get("u_raw", u))):
                word |= sf.COMMAND_FAULT
                self._start(clean, sf.SAFE_COMMAND)
                u = sf.SAFE_COMMAND
                self.signals = {**self.signals, "u_raw": u, "u": u}
        self._status = word
        self.signals["status"] = float(word)
        return u, word

    def prediction_rows(self) -> np.ndarray | None:
        """``Cp`` (3, nc): the observer's prediction of the three reading deviations for this sample
        from the state, ``y_pred = Cp x_c`` (None: no observer of the readings; faulty readings are held)."""
        return None

    @property
    def status(self) -> sf.SensorStatus:
        """The status of the last sample (or of the reset)."""
        return sf.SensorStatus(int(getattr(self, "_status", 0)))

    @property
    def fault_counts(self) -> tuple[int, int]:
        """``(faulty samples, samples in safe mode)`` since the last reset."""
        g = getattr(self, "_guard", None)
        return (0, 0) if g is None else (int(g[sf.G_TOTAL]), int(g[sf.G_SAFE_N]))

    def F(self, angles) -> float:
        """Flat output ``c^T (angles - theta_ref)`` of a measurement [rad]."""
        return float(self.c @ (self._angles(angles) - self.theta_ref))

    def limit(self, u_raw: float) -> float:
        """``u_raw`` clipped to ``+-u_limit`` [N m] (a NaN stays NaN: :meth:`step_checked` answers it)."""
        u = float(u_raw)
        if self.u_limit is None:
            return u
        return self.u_limit if u > self.u_limit else (-self.u_limit if u < -self.u_limit else u)

    def _angles(self, angles) -> np.ndarray:
        return real_readings(angles, self.theta_ref.shape[0])

    def discrete_matrices(self) -> DiscreteMatrices:  # pragma: no cover - abstract
        raise NotImplementedError

    def linear_system(self):
        """The unlimited controller as a discrete :class:`control.StateSpace`.

        Inputs: the three angle deviations ``y = angles - theta_ref`` [rad]; output: ``u`` [N m],
        fed back into the controller's own state (``u_applied = u_raw``).
        """
        import control as ct

        m = self.discrete_matrices()
        A = m.Ac + np.outer(m.Bu, m.Cc)
        B = m.By + np.outer(m.Bu, m.Dy)
        n_y = m.Dy.shape[0]
        return ct.ss(A, B, m.Cc[None, :], m.Dy[None, :], self.dt,
                     inputs=[f"dth{i + 1}" for i in range(n_y)], outputs=["u"],
                     states=list(m.states) or None)
