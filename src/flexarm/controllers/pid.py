"""PID on the flat output: derivative on the measurement, filtered; back-calculation anti-windup.

Continuous prototype (``e = r - F``, ``r = 0``)::

    u = Kp e + I - Kd s / (tf s + 1)^N F,    I' = Ki e + kaw (u_applied - u_raw)

with a derivative filter of order ``N = 1`` (the usual one) or ``N = 2``.  Sampled exactly:
the filter chain ``xf' = (F - xf)/tf`` (N = 1) or ``xf1' = (F - xf1)/tf, xf2' = (xf1 - xf2)/tf``
(N = 2) is ZOH-discretised with ``F`` held over the sample; the derivative is read as
``(F_in - x_last)/tf`` of the last stage's input and state; the integrator is forward Euler.

One sample of :meth:`PID.step` (order of operations):

1. ``y = angles - theta_ref``, ``F = c^T y``;
2. ``D = -Kd (w - xf_N)/tf`` with ``w`` the last stage's input (``F`` for N = 1, ``xf1`` for N = 2);
3. ``u_raw = -Kp F + I + D``; ``u = clip(u_raw, +-u_limit)``;
4. ``I += dt (-Ki F + kaw (u - u_raw))``; filter states advance with ``F`` held;
5. return ``u``.

Note (docs/theory.md Sec. 8, and proved here): on an *undamped* model whose ``u -> F`` transfer
function has only even powers of ``s`` (as the flat output's does), no PID with a first-order
derivative filter is asymptotically stable: the closed-loop polynomial has
``p8 = tf a6, p7 = a6, p6 = tf a4, p5 = a4``, so the Hurwitz determinant
``Delta_2 = p7 p6 - p8 p5`` is zero for every gain.  Stability needs damping in the plant.
"""

from __future__ import annotations

import dataclasses
import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..flatness import FlatOutput
from ..linear import zoh
from .base import DiscreteController, DiscreteMatrices, check_common

__all__ = ["PID", "PIDGains", "design_pid", "PAPER_PID"]


@dataclass(frozen=True)
class PIDGains:
    """PID gains on ``F`` [rad].

    Attributes
    ----------
    kp : float
        [N m/rad].
    ki : float
        [N m/(rad s)].
    kd : float
        [N m s/rad].
    tf : float
        Derivative filter time constant [s].
    kaw : float or None
        Back-calculation gain [1/s]; None = the default of :func:`design_pid`.
    filter_order : int
        1 or 2.
    """

    kp: float
    ki: float
    kd: float
    tf: float
    kaw: float | None = None
    filter_order: int = 1

    def __post_init__(self):
        for name in ("kp", "ki", "kd"):
            v = getattr(self, name)
            if not (isinstance(v, numbers.Real) and np.isfinite(v) and v >= 0):
                raise ConfigError(name, v, "a gain >= 0")
        if not (isinstance(self.tf, numbers.Real) and np.isfinite(self.tf) and self.tf > 0):
            raise ConfigError("tf", self.tf, "a derivative filter time constant > 0 s")
        if self.kaw is not None and not (isinstance(self.kaw, numbers.Real) and np.isfinite(self.kaw) and self.kaw >= 0):
            raise ConfigError("kaw", self.kaw, "a back-calculation gain >= 0 1/s, or None")
        if isinstance(self.filter_order, bool) or self.filter_order not in (1, 2):
            raise ConfigError("filter_order", self.filter_order, "1 or 2")


#: The paper's gains (Sec. 6.2.3; units not printed, read as N m/rad etc. on F in rad).
#: The filter constant is not in the paper: 0.02 s (pole at 50 rad/s, above mode 2) is assumed.
PAPER_PID = PIDGains(kp=8.0, ki=0.2, kd=4.0, tf=0.02)


class PID(DiscreteController):
    """Discrete PID on the flat output; build it with :func:`design_pid`.

    Attributes
    ----------
    dt, u_limit, theta_ref, c
        As for every controller (see :mod:`flexarm.controllers.base`).
    kp, ki, kd, tf, kaw : float
        Gains [N m/rad, N m/(rad s), N m s/rad], filter constant [s], anti-windup gain [1/s].
    filter_order : int
    signals : dict
        Last ``F``, ``I``, ``D``, ``u_raw``, ``u``.
    """

    def __init__(self, c, gains: PIDGains, dt, u_limit, theta_ref):
        self.c = np.asarray(c, dtype=float)
        self.kp, self.ki, self.kd, self.tf, self.kaw = map(float, (gains.kp, gains.ki, gains.kd, gains.tf, gains.kaw))
        self.filter_order = int(gains.filter_order)
        self.dt = dt
        self.u_limit = u_limit
        self.theta_ref = theta_ref
        self.alpha = float(np.exp(-dt / self.tf))
        # ZOH of the filter chain x' = Af x + bf F (N = 1 or 2), exact.
        N = self.filter_order
        Af = (-np.eye(N) + np.eye(N, k=-1)) / self.tf
        bf = np.zeros(N)
        bf[0] = 1.0 / self.tf
        self.Phi_f, self.gam_f = zoh(Af, bf, dt)
        self.signals: dict[str, float] = {}
        self.reset(theta_ref)

    def _start(self, angles, u: float = 0.0) -> None:
        """Bumpless start: filter states at the measured ``F`` (no derivative kick), ``I`` set so
        that the first command equals ``u`` [N m]."""
        F = self.F(angles)
        self._xf = np.full(self.filter_order, F)
        self._I = float(u) + self.kp * F
        self.signals = {"F": F, "I": self._I, "D": 0.0, "u_raw": float(u), "u": float(u)}

    def _update(self, angles) -> float:
        """One sample on trusted readings: absolute angles [rad] -> applied command ``u`` [N m]
        (:meth:`step` guards the readings first)."""
        F = self.F(angles)
        w = F if self.filter_order == 1 else self._xf[-2]
        D = -self.kd * (w - self._xf[-1]) / self.tf
        u_raw = -self.kp * F + self._I + D
        u = self.limit(u_raw)
        self._I += self.dt * (-self.ki * F + self.kaw * (u - u_raw))
        self._xf = self.Phi_f @ self._xf + self.gam_f * F
        self.signals = {"F": F, "I": self._I, "D": D, "u_raw": u_raw, "u": u}
        return u

    @property
    def state(self) -> np.ndarray:
        """``x_c = [I, xf...]``."""
        return np.concatenate([[self._I], self._xf])

    def discrete_matrices(self) -> DiscreteMatrices:
        """The split form of one sample; ``x_c = [I, xf1(, xf2)]``."""
        N, T, g = self.filter_order, self.dt, self.kd / self.tf
        n = N + 1
        # u_raw = Cc x + dF F  with F = c^T y
        Cc = np.zeros(n)
        Cc[0] = 1.0
        Cc[-1] = g
        dF = -self.kp
        if N == 1:
            dF -= g
        else:
            Cc[1] = -g
        Ac = np.zeros((n, n))
        bF = np.zeros(n)
        Bu = np.zeros(n)
        # I+ = I + T(-Ki F + kaw (u - u_raw))
        Ac[0] = np.eye(n)[0] - T * self.kaw * Cc
        bF[0] = T * (-self.ki - self.kaw * dF)
        Bu[0] = T * self.kaw
        Ac[1:, 1:] = self.Phi_f
        bF[1:] = self.gam_f
        return DiscreteMatrices(Ac=Ac, By=np.outer(bF, self.c), Bu=Bu, Cc=Cc, Dy=dF * self.c, dt=T,
                                states=("I",) + tuple(f"xf{i + 1}" for i in range(N)))


def design_pid(flat: FlatOutput, gains: PIDGains, dt: float, u_limit: float | None = None, theta_ref=None) -> PID:
    """A discrete PID on the flat output ``F`` of ``flat``.

    Parameters
    ----------
    flat : FlatOutput
    gains : PIDGains
        ``kp, ki, kd`` on ``F`` [rad] (>= 0), the derivative filter's ``tf`` [s] and order, the
        back-calculation gain ``kaw`` [1/s], in ``[0, 2/dt)``; ``kaw = None``: ``sqrt(ki/kd)`` when
        both are positive (tracking time ``Tt = sqrt(Ti Td)``, Astrom and Hagglund), else ``1/tf``.
        :data:`PAPER_PID` holds the paper's.
    dt : float
        Sample period [s].
    u_limit : float or None
        Command limit +- [N m]; None = unlimited.
    theta_ref : array_like or None
        Target absolute angles [rad]; None = zeros.
    """
    if not isinstance(gains, PIDGains):
        raise ConfigError("gains", type(gains).__name__, "a PIDGains")
    dt, u_limit, ref = check_common(dt, u_limit, theta_ref, flat.n)
    kaw = gains.kaw
    if kaw is None:
        kaw = np.sqrt(gains.ki / gains.kd) if gains.ki > 0 and gains.kd > 0 else 1.0 / gains.tf
    if not (np.isfinite(kaw) and 0 <= kaw * dt < 2):
        raise ConfigError("kaw", kaw, f"a back-calculation gain in [0, {2 / dt:g}) 1/s")
    return PID(flat.c, dataclasses.replace(gains, kaw=float(kaw)), dt, u_limit, ref)
