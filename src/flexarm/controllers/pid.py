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

    def __init__(self, c, kp, ki, kd, tf, kaw, filter_order, dt, u_limit, theta_ref):
        self.c = np.asarray(c, dtype=float)
        self.kp, self.ki, self.kd, self.tf, self.kaw = map(float, (kp, ki, kd, tf, kaw))
        self.filter_order = int(filter_order)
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


def design_pid(flat: FlatOutput, kp: float, ki: float, kd: float, tf: float, dt: float,
               u_limit: float | None = None, kaw: float | None = None, theta_ref=None,
               filter_order: int = 1) -> PID:
    """A discrete PID on the flat output ``F`` of ``flat``.

    Parameters
    ----------
    flat : FlatOutput
    kp, ki, kd : float
        Gains on ``F`` [rad]: [N m/rad], [N m/(rad s)], [N m s/rad]; >= 0.
    tf : float
        Derivative filter time constant [s], > 0.
    dt : float
        Sample period [s].
    u_limit : float or None
        Command limit +- [N m]; None = unlimited.
    kaw : float or None
        Back-calculation gain [1/s], in ``[0, 2/dt)``.  None = ``sqrt(ki/kd)`` when both are
        positive (tracking time ``Tt = sqrt(Ti Td)``, Astrom and Hagglund), else ``1/tf``.
    theta_ref : array_like or None
        Target absolute angles [rad]; None = zeros.
    filter_order : {1, 2}
        Order of the derivative filter.
    """
    for name, v in (("kp", kp), ("ki", ki), ("kd", kd)):
        if not (np.isfinite(v) and v >= 0):
            raise ConfigError(name, v, "a gain >= 0")
    if not (np.isfinite(tf) and tf > 0):
        raise ConfigError("tf", tf, "a derivative filter time constant > 0 s")
    if filter_order not in (1, 2):
        raise ConfigError("filter_order", filter_order, "1 or 2")
    dt, u_limit, ref = check_common(dt, u_limit, theta_ref, flat.n)
    if kaw is None:
        kaw = np.sqrt(ki / kd) if ki > 0 and kd > 0 else 1.0 / tf
    if not (np.isfinite(kaw) and 0 <= kaw * dt < 2):
        raise ConfigError("kaw", kaw, f"a back-calculation gain in [0, {2 / dt:g}) 1/s")
    return PID(flat.c, kp, ki, kd, tf, kaw, filter_order, dt, u_limit, ref)
