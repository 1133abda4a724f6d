"""Grey-box linear ADRC on the flat output (MATH.md Sec. 5).

Control law (poles of the nominal loop at ``-wc``, known model term ``m = a0/a2``)::

    u = [wc^2 (r - z1) - 2 wc z2 - z3 + m z1] / b0,    r = 0 (F is measured from theta_ref)

One sample of :meth:`ADRC.step` (order of operations):

1. ``y = angles - theta_ref``, ``F = c^T y``;
2. correct the prediction: ``zhat = xbar + L (F - xbar1)`` (current observer);
3. ``u_raw = Kz . zhat``; ``u = clip(u_raw, +-u_limit)``;
4. predict the next sample with the *applied* ``u``: ``xbar = Phi zhat + Gam (b0 u - m F)``;
5. return ``u``.

So the controller state is the prediction ``x_c = xbar`` and the split form is
``Cc = Kz (I - L C)``, ``Dy = (Kz . L) c^T``, ``Ac = Phi (I - L C)``,
``By = (Phi L - m Gam) c^T``, ``Bu = b0 Gam``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..flatness import FlatOutput
from .base import DiscreteController, DiscreteMatrices, check_common
from .eso import ExtendedStateObserver, continuous_eso, design_eso

__all__ = ["ADRC", "ADRCGains", "design_adrc", "PAPER_ADRC"]

log = logging.getLogger(__name__)
_C = np.array([1.0, 0.0, 0.0])


@dataclass(frozen=True)
class ADRCGains:
    """ADRC bandwidths.

    Attributes
    ----------
    omega_o : float
        Observer bandwidth [rad/s].
    omega_c : float
        Controller bandwidth [rad/s].
    """

    omega_o: float
    omega_c: float


#: The paper's gains (Sec. 6.2.4; units not printed, read as rad/s).
PAPER_ADRC = ADRCGains(omega_o=1.1, omega_c=1.32)


class ADRC(DiscreteController):
    """Discrete grey-box ADRC; build it with :func:`design_adrc`.

    Attributes
    ----------
    dt : float
        Sample period [s].
    u_limit : float or None
        Command limit, +- about the holding torque [N m]; None = unlimited.
    theta_ref : numpy.ndarray
        ``(3,)`` target absolute angles [rad].
    c : numpy.ndarray
        Flat-output weights.
    omega_o, omega_c : float
        Bandwidths [rad/s].
    b0 : float
        ``1/a2`` [rad/(N m s^2)].
    model_term : float
        ``a0/a2`` [1/s^2].
    eso : ExtendedStateObserver
    Kz : numpy.ndarray
        ``(3,)`` control-law row on ``zhat`` [N m per state unit].
    signals : dict
        Last ``F``, ``z1``, ``z2``, ``z3``, ``u_raw``, ``u``.
    """

    def __init__(self, flat: FlatOutput, eso: ExtendedStateObserver, omega_c: float, dt: float,
                 u_limit: float | None, theta_ref: np.ndarray):
        self.flat = flat
        self.c = np.asarray(flat.c, dtype=float)
        self.eso = eso
        self.dt = dt
        self.u_limit = u_limit
        self.theta_ref = theta_ref
        self.omega_o = eso.omega_o
        self.omega_c = float(omega_c)
        self.b0 = flat.b0
        self.model_term = flat.model_term
        wc, m = self.omega_c, self.model_term
        self.Kz = np.array([-wc**2 + m, -2.0 * wc, -1.0]) / self.b0
        self.signals: dict[str, float] = {}
        self.reset(theta_ref)

    def reset(self, angles, u: float = 0.0) -> None:
        """Bumpless start from measured absolute angles [rad] with the command ``u`` [N m] in force.

        ``z1 = F``, ``z2 = 0`` and ``z3`` such that the first command equals ``u``
        (``z3 = (m - wc^2) F - b0 u``); the observer then converges at ``-wo``.
        """
        F = self.F(angles)
        z3 = (self.model_term - self.omega_c**2) * F - self.b0 * float(u)
        self._xbar = np.array([F, 0.0, z3])
        self.signals = {"F": F, "z1": F, "z2": 0.0, "z3": z3, "u_raw": float(u), "u": float(u)}

    def step(self, angles) -> float:
        """One sample: measured absolute angles [rad] -> applied command ``u`` [N m]."""
        F = self.F(angles)
        zhat = self.eso.correct(self._xbar, F)
        u_raw = float(self.Kz @ zhat)
        u = self.limit(u_raw)
        self._xbar = self.eso.predict(zhat, self.b0 * u - self.model_term * F)
        self.signals = {"F": F, "z1": float(zhat[0]), "z2": float(zhat[1]), "z3": float(zhat[2]),
                        "u_raw": u_raw, "u": u}
        return u

    @property
    def state(self) -> np.ndarray:
        """The controller state ``x_c`` (the observer's prediction for the next sample)."""
        return self._xbar.copy()

    def discrete_matrices(self) -> DiscreteMatrices:
        """The split form of one sample (see the module text)."""
        ILC = np.eye(3) - np.outer(self.eso.L, _C)
        Phi, Gam, L = self.eso.Phi, self.eso.Gam, self.eso.L
        return DiscreteMatrices(
            Ac=Phi @ ILC,
            By=np.outer(Phi @ L - self.model_term * Gam, self.c),
            Bu=self.b0 * Gam,
            Cc=self.Kz @ ILC,
            Dy=float(self.Kz @ L) * self.c,
            dt=self.dt,
            states=("z1_pred", "z2_pred", "z3_pred"),
        )

    def continuous_system(self):
        """The continuous-time ADRC (ESO with gains ``3wo, 3wo^2, wo^3``) from ``y`` to ``u``.

        For checking the design: on the reduced model its loop has poles at ``-wc`` (twice) and
        ``-wo`` (three times).
        """
        import control as ct

        Ao, Lc, G = continuous_eso(self.omega_o)
        # z' = Ao z + Lc F + G (b0 u - m F),  u = Kz z
        A = Ao + self.b0 * np.outer(G, self.Kz)
        B = np.outer(Lc - self.model_term * G, self.c)
        return ct.ss(A, B, self.Kz[None, :], np.zeros((1, self.c.shape[0])))


def design_adrc(flat: FlatOutput, omega_o: float, omega_c: float, dt: float,
                u_limit: float | None = None, theta_ref=None) -> ADRC:
    """The grey-box ADRC of a flat output.

    Parameters
    ----------
    flat : FlatOutput
        Gives ``c``, ``b0 = 1/a2`` and the model term ``a0/a2``.
    omega_o, omega_c : float
        Observer and controller bandwidths [rad/s]; :data:`PAPER_ADRC` holds the paper's.
    dt : float
        Sample period [s].
    u_limit : float or None
        Command limit +- [N m] about the holding torque; None = unlimited.
    theta_ref : array_like or None
        Target absolute angles [rad], ``(n,)``; None = zeros (the angles are deviations
        already).  Pass the static angles of the equivalent model, or
        :func:`~flexarm.controllers.uniform_reference` for the paper's single target.
    """
    if not (np.isfinite(omega_c) and omega_c > 0):
        raise ConfigError("omega_c", omega_c, "a controller bandwidth > 0 rad/s")
    dt, u_limit, ref = check_common(dt, u_limit, theta_ref, flat.n)
    eso = design_eso(omega_o, dt)
    if omega_o * dt > 0.5:
        log.warning("omega_o dt = %.3g: the sample period is long for this observer bandwidth", omega_o * dt)
    return ADRC(flat, eso, omega_c, dt, u_limit, ref)
