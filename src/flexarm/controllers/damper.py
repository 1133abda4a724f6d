"""An add-on damper for the arm's second torque-driven flexible mode, in parallel with an ADRC.

The order-4 ADRC's reduced model holds the rigid pair and the first flexible mode only; the second
torque-driven mode (~42 rad/s on the built-in arm) is left nearly undamped.  :class:`ModeDamper`
adds a second feedback path built only from design-side information (the beam stage's modes on a
free hinge, :func:`flexarm.beam.hinged_modes`; never the test arm):

- a *modal sensor* ``s = w . y`` on the three tilt deviations ``y = angles - theta_ref``, with ``w``
  orthogonal to the rigid motion ``(1, 1, 1)`` and to mode 1's sensor angles and scaled so that
  ``w . phi_2 = 1`` (``s`` reads mode 2's amplitude in tip-angle-like units [rad]);
- a resonant filter tuned to mode 2's frequency ``omega_d`` [rad/s] with damping ``zeta_d``,
  whose response at ``omega_d`` is ``gain * exp(j phase)``::

      H(s) = gain * 2 zeta_d omega_d (cos(phase) s - sin(phase) omega_d) / (s^2 + 2 zeta_d omega_d s + omega_d^2)

  (zero at DC for ``phase = 0``; ``-2 zeta_d sin(phase) gain`` at DC otherwise, on a signal that
  does not see the rigid motion); discretised by zero-order hold at the loop's ``dt`` (so the
  damper's output is the filter state's, one sample behind its input: no direct feedthrough).

The command is ``u = clip(u_adrc + u_d, +-u_limit)`` and the *limited total* ``u`` is what the
ADRC's observer is told was applied (``b0 u``): the damper's torque is a known input acting on
``F``, so the observer does not read it as a disturbance and the ADRC does not fight it.

Split form: ``x_c = [xbar (the ADRC's prediction), xf (the filter's two states)]``::

    Ac = blkdiag(Ac_adrc, Af),  By = [By_adrc; Bf w^T],  Bu = [Bu_adrc; 0],
    Cc = [Cc_adrc, Cf],         Dy = Dy_adrc.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigError
from ..linear import zoh
from .adrc import ADRC
from .base import DiscreteController, DiscreteMatrices

__all__ = ["ModeDamper", "DamperFilter", "modal_weights", "design_mode_damper"]


class DamperFilter:
    """The discrete resonant filter ``xf+ = Af xf + Bf s``, ``u_d = Cf xf`` (module text)."""

    def __init__(self, omega: float, zeta: float, gain: float, phase: float, dt: float):
        if not (math.isfinite(omega) and omega > 0):
            raise ConfigError("damper omega", omega, "a frequency > 0 rad/s")
        if not (math.isfinite(zeta) and 0 < zeta <= 1):
            raise ConfigError("damper_zeta", zeta, "a damping ratio in (0, 1]")
        if not (math.isfinite(gain) and math.isfinite(phase)):
            raise ConfigError("damper_gain/phase", (gain, phase), "finite numbers")
        self.omega, self.zeta, self.gain, self.phase, self.dt = float(omega), float(zeta), float(gain), \
            float(phase), float(dt)
        # controllable canonical form: x1' = x2, x2' = -w^2 x1 - 2 z w x2 + s; out = n0 x1 + n1 x2
        w = self.omega
        Ac = np.array([[0.0, 1.0], [-w * w, -2.0 * zeta * w]])
        Bc = np.array([0.0, 1.0])
        self.C = gain * 2.0 * zeta * w * np.array([-math.sin(phase) * w, math.cos(phase)])
        self.A, self.B = zoh(Ac, Bc, dt)
        self.Ac_cont, self.Bc_cont = Ac, Bc

    def response(self, omega: float) -> complex:
        """The continuous filter's ``H(j omega)`` [N m/rad]."""
        s = 1j * omega
        return complex(self.C @ np.linalg.solve(s * np.eye(2) - self.Ac_cont, self.Bc_cont))


def modal_weights(mode_angles, target: int = 1) -> np.ndarray:
    """Weights ``w`` (3,) on the three sensor angles: ``w . (1,1,1) = 0``, ``w . phi_j = 0`` for the
    other listed mode (the first two rows of ``mode_angles`` are used), ``w . phi_target = 1``.

    ``mode_angles``: ``(>= 2, 3)`` sensor angles of the flexible modes (rows), e.g.
    :attr:`flexarm.beam.HingedModes.angles`.
    """
    phi = np.asarray(mode_angles, dtype=float)
    if phi.ndim != 2 or phi.shape[0] < 2 or phi.shape[1] != 3:
        raise ConfigError("mode_angles", phi.shape, "(>= 2, 3) sensor angles of two modes or more")
    other = phi[1 - target]
    w = np.cross(np.ones(3), other)
    d = float(w @ phi[target])
    if abs(d) < 1e-9 * np.linalg.norm(w) * np.linalg.norm(phi[target]):
        raise ConfigError("mode_angles", phi, "a target mode that the rigid motion and the other mode do not span")
    return w / d


class ModeDamper(DiscreteController):
    """An :class:`~flexarm.controllers.ADRC` plus the mode-2 damper path (module text).

    Attributes
    ----------
    adrc : ADRC
    weights : numpy.ndarray
        ``(3,)`` modal sensor ``s = weights . y``.
    filter : DamperFilter
    signals : dict
        The ADRC's signals plus ``s`` (modal sensor [rad]), ``u_adrc``, ``u_damper`` [N m].
    """

    def __init__(self, adrc: ADRC, weights, filt: DamperFilter):
        if abs(filt.dt - adrc.dt) > 1e-12:
            raise ConfigError("damper dt", filt.dt, f"the ADRC's sample period {adrc.dt}")
        self.adrc = adrc
        self.weights = np.asarray(weights, dtype=float)
        if self.weights.shape != adrc.c.shape:
            raise ConfigError("weights", self.weights.shape, f"shape {adrc.c.shape}")
        self.filter = filt
        self.c = adrc.c
        self.dt = adrc.dt
        self.u_limit = adrc.u_limit
        self.theta_ref = adrc.theta_ref
        self.order = adrc.order
        self.signals: dict[str, float] = {}
        self.reset(self.theta_ref)

    def _start(self, angles, u: float = 0.0) -> None:
        """Bumpless start: the ADRC's reset (first command ``u``), the filter at rest (``u_d = 0``)."""
        self.adrc._start(angles, u)
        self._xf = np.zeros(2)
        s = float(self.weights @ (self._angles(angles) - self.theta_ref))
        self.signals = {**self.adrc.signals, "s": s, "u_adrc": float(u), "u_damper": 0.0}

    def _update(self, angles) -> float:
        """One sample on trusted readings: absolute angles [rad] -> applied command ``u`` [N m]
        (:meth:`step` guards the readings first)."""
        a = self.adrc
        y = self._angles(angles) - self.theta_ref
        F = float(a.c @ y)
        s = float(self.weights @ y)
        zhat = a.eso.correct(a._xbar, F)
        u_a = float(a.Kz @ zhat)
        u_d = float(self.filter.C @ self._xf)
        u_raw = u_a + u_d
        u = self.limit(u_raw)
        a._xbar = a.eso.predict(zhat, a.b0 * u - a._p * F)
        self._xf = self.filter.A @ self._xf + self.filter.B * s
        self.signals = {"F": F, **{f"z{i + 1}": float(v) for i, v in enumerate(zhat)}, "s": s,
                        "u_adrc": u_a, "u_damper": u_d, "u_raw": u_raw, "u": u}
        return u

    @property
    def state(self) -> np.ndarray:
        """``x_c = [xbar, xf]``."""
        return np.concatenate([self.adrc.state, self._xf])

    def discrete_matrices(self) -> DiscreteMatrices:
        """The split form of one sample (see the module text)."""
        m = self.adrc.discrete_matrices()
        na = m.Ac.shape[0]
        Ac = np.zeros((na + 2, na + 2))
        Ac[:na, :na], Ac[na:, na:] = m.Ac, self.filter.A
        By = np.vstack([m.By, np.outer(self.filter.B, self.weights)])
        return DiscreteMatrices(Ac=Ac, By=By, Bu=np.concatenate([m.Bu, np.zeros(2)]),
                                Cc=np.concatenate([m.Cc, self.filter.C]), Dy=m.Dy.copy(), dt=self.dt,
                                states=tuple(m.states) + ("damper_x1", "damper_x2"))


def design_mode_damper(adrc: ADRC, arm, gain: float, phase: float = 0.0, zeta: float = 0.2,
                       omega: float | None = None, weights=None) -> ModeDamper:
    """The ADRC ``adrc`` with a damper on the second torque-driven mode of ``arm``'s beam stage.

    Parameters
    ----------
    adrc : ADRC
    arm : ArmSpec
        The *design* arm: its beam on a free hinge (:func:`flexarm.beam.hinged_modes`) gives the
        frequency ``omega`` and the modal weights.
    gain : float
        ``|H(j omega)|`` [N m per rad of ``s``] (the sign flips the phase by 180 deg).
    phase : float
        Phase of ``H`` at ``omega`` [rad] (> 0: lead).
    zeta : float
        The filter's damping ratio (its bandwidth) [-].
    omega, weights : optional
        Override the frequency [rad/s] / the modal weights (3,).
    """
    if omega is None or weights is None:
        from ..beam import hinged_modes

        h = hinged_modes(arm, 2)
        omega = float(h.omega[1]) if omega is None else omega
        weights = modal_weights(h.angles, 1) if weights is None else weights
    return ModeDamper(adrc, weights, DamperFilter(float(omega), float(zeta), float(gain), float(phase), adrc.dt))
