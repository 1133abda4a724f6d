"""The extended state observer (ESO) of the grey-box ADRC, of any chain order, exactly discretised.

Reduced model of order ``n`` (docs/theory.md Sec. 6 for ``n = 2``; ``n = 4, 6`` keep more of the flat
model ``u = a0 F + a2 F'' + a4 F'''' + a6 F^(6)``)::

    F^(n) = -sum_{k even, k < n} (a_k / a_n) F^(k) + b0 u + f,     b0 = 1 / a_n.

Extended state ``x = [F, F', ..., F^(n-1), f]`` (``n + 1`` states).  The known terms enter in two
ways: the one on ``F`` itself may be driven by the *measured* ``F`` (an input, as the paper's
``n = 2`` observer does), the others (``F''``, ``F''''``: not measured) by the observer's own
states, i.e. they are part of its state matrix::

    x' = A x + G v,   A = chain + G q^T,   G = e_n,   v = b0 u + p F,   F = x1,

where ``q`` (``n`` entries on ``x1..xn``, zero on ``f``) are the known terms carried by the state
and ``p`` the one on the measured ``F``.  With ``q = 0`` (order 2, measured ``F``) the estimation
error obeys the plain integrator chain.

Sampled (period ``T``), ``v`` held constant over each sample (zero-order hold),
``Phi = expm(A T)``, ``Gam = int_0^T expm(A s) ds G``, and the *current observer*:

    predict   xbar[k] = Phi zhat[k-1] + Gam v[k-1]
    correct   zhat[k] = xbar[k] + L (F[k] - xbar1[k])

whose error evolves as ``e[k] = (I - L C) Phi e[k-1]``; ``L`` places all ``n + 1`` eigenvalues at
``exp(-wo T)``.  Order 2 with ``q = 0``: the closed form of Miklosovic, Radke and Gao (2006),
``L = [1 - b^3, (3/2)(1 - b)^2 (1 + b)/T, (1 - b)^3/T^2]``, ``b = exp(-wo T)`` (the tests check it
against ``control.acker``, which accepts repeated poles but loses digits when ``wo T`` is small).
Otherwise Ackermann's formula on the pair ``(Phi, C Phi)`` (``(I - L C) Phi = Phi - L C Phi``) in
coordinates scaled by ``diag(1, T, ..., T^n)``, where the observability matrix is well conditioned.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb

import numpy as np

from ..errors import ConfigError
from ..linear import zoh

__all__ = ["ExtendedStateObserver", "design_eso", "continuous_eso", "ESO_ORDERS"]

#: Chain orders ``n`` an ESO can be built for (observer of ``n + 1`` states).
ESO_ORDERS = (2, 4, 6)


def _chain(order: int, q=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A, G, C)`` of the extended chain of ``order`` with the state-carried known terms ``q``."""
    N = order + 1
    A = np.eye(N, k=1)
    G = np.zeros(N)
    G[order - 1] = 1.0
    if q is not None:
        A[order - 1, :order] += np.asarray(q, dtype=float)
    C = np.zeros(N)
    C[0] = 1.0
    return A, G, C


@dataclass(frozen=True)
class ExtendedStateObserver:
    """A discrete current-observer ESO ``x = [F, ..., F^(n-1), f]`` with its poles at ``exp(-wo T)``.

    Attributes
    ----------
    omega_o : float
        Observer bandwidth [rad/s].
    dt : float
        Sample period [s].
    Phi : numpy.ndarray
        ``(n+1, n+1)`` ZOH state transition ``expm(A dt)``.
    Gam : numpy.ndarray
        ``(n+1,)`` ZOH input vector of ``v = b0 u + p F``.
    L : numpy.ndarray
        ``(n+1,)`` current-observer gain.
    order : int
        Chain order ``n`` (2 = the paper's third-order ESO).
    q : numpy.ndarray or None
        Known terms carried by the state (``F^(n) += q . x[:n]``) [1/s^(n-k)]; None = none.
    poles : numpy.ndarray or None
        Continuous poles placed (discrete ``exp(p dt)``) when not ``-omega_o`` ``n+1`` times [rad/s].
    """

    omega_o: float
    dt: float
    Phi: np.ndarray
    Gam: np.ndarray
    L: np.ndarray
    order: int = 2
    q: np.ndarray | None = None
    poles: np.ndarray | None = None

    @property
    def C(self) -> np.ndarray:
        """Output row ``e1`` (the observer measures ``F = x1``)."""
        c = np.zeros(self.order + 1)
        c[0] = 1.0
        return c

    @property
    def error_matrix(self) -> np.ndarray:
        """``(I - L C) Phi``: the estimation error's one-sample map."""
        return (np.eye(self.order + 1) - np.outer(self.L, self.C)) @ self.Phi

    def correct(self, xbar: np.ndarray, F: float) -> np.ndarray:
        """``zhat = xbar + L (F - xbar1)``."""
        return xbar + self.L * (F - xbar[0])

    def predict(self, zhat: np.ndarray, v: float) -> np.ndarray:
        """``xbar_next = Phi zhat + Gam v``."""
        return self.Phi @ zhat + self.Gam * v


def _check_order(order) -> int:
    if order not in ESO_ORDERS:
        raise ConfigError("order", order, f"a chain order in {ESO_ORDERS} (2 = the paper's reduced model)")
    return int(order)


def _poly_of_matrix(M: np.ndarray, roots) -> np.ndarray:
    """``prod_i (M - r_i I)`` for roots closed under conjugation (real quadratic factors; exact-ish
    when the roots sit near 1, where the expanded polynomial would lose digits)."""
    N = M.shape[0]
    out = np.eye(N)
    I = np.eye(N)
    for r in _real_factors(roots):
        out = out @ ((M - r[0] * I) if len(r) == 1 else (M @ M - r[0] * M + r[1] * I))
    return out


def _real_factors(roots) -> list[tuple]:
    """``[(r,)]`` for a real root, ``[(2 Re r, |r|^2)]`` for a conjugate pair (upper root kept)."""
    out = []
    for r in np.asarray(roots, dtype=complex):
        if abs(r.imag) <= 1e-12 * max(1.0, abs(r)):
            out.append((float(r.real),))
        elif r.imag > 0:
            out.append((2.0 * r.real, abs(r) ** 2))
    return out


def _check_poles(poles, N: int) -> np.ndarray:
    p = np.asarray(poles, dtype=complex)
    ok = p.shape == (N,) and np.all(np.isfinite(p)) and np.all(p.real < 0)
    if ok:
        up, lo = np.sort_complex(p[p.imag > 0]), np.sort_complex(np.conj(p[p.imag < 0]))
        ok = up.shape == lo.shape and np.allclose(up, lo)
    if not ok:
        raise ConfigError("poles", poles, f"{N} continuous poles with negative real part, closed under conjugation")
    return p


def _current_observer_gain(Phi: np.ndarray, dt: float, pole) -> np.ndarray:
    """``L`` with the eigenvalues of ``(I - L e1^T) Phi`` at ``pole`` (one value: all of them;
    else one per state) (scaled Ackermann)."""
    N = Phi.shape[0]
    D = dt ** np.arange(N)
    Ps = Phi * D[None, :] / D[:, None]  # D^-1 Phi D
    H = Ps[0]  # C Phi_s, C D = e1
    O = np.empty((N, N))
    row = H.copy()
    for k in range(N):
        O[k] = row
        row = row @ Ps
    pPhi = _poly_of_matrix(Ps, np.broadcast_to(np.asarray(pole, dtype=complex), (N,)))
    en = np.zeros(N)
    en[-1] = 1.0
    Ls = pPhi @ np.linalg.solve(O, en)
    return D * Ls


def design_eso(omega_o: float, dt: float, order: int = 2, q=None, poles=None) -> ExtendedStateObserver:
    """The exactly discretised current-observer ESO.

    Parameters
    ----------
    omega_o : float
        Observer bandwidth [rad/s], > 0.
    dt : float
        Sample period [s], > 0.
    order : int
        Chain order ``n`` in :data:`ESO_ORDERS` (observer of ``n + 1`` states); 2 = the paper's.
    q : array_like or None
        ``(n,)`` known terms carried by the observer's state (``F^(n) += q . [F, ..., F^(n-1)]``)
        [1/s^(n-k)]; None = none (the plain chain).
    poles : array_like or None
        ``(n+1,)`` continuous observer poles [rad/s] (discrete ``exp(p dt)``) instead of ``-omega_o``
        ``n+1`` times; closed under conjugation.
    """
    if not (np.isfinite(omega_o) and omega_o > 0):
        raise ConfigError("omega_o", omega_o, "an observer bandwidth > 0 rad/s")
    if not (np.isfinite(dt) and dt > 0):
        raise ConfigError("dt", dt, "a sample period > 0 s")
    order = _check_order(order)
    if q is not None:
        q = np.asarray(q, dtype=float)
        if q.shape != (order,) or not np.all(np.isfinite(q)):
            raise ConfigError("q", q, f"{order} finite known-term coefficients")
        if not np.any(q):
            q = None
    A, G, _ = _chain(order, q)
    N = order + 1
    Phi, Gam = zoh(A, G, dt)
    if poles is not None:
        L = _current_observer_gain(Phi, dt, np.exp(_check_poles(poles, N) * dt))
    elif order == 2 and q is None:
        # Closed form of the current-observer gain (exact; acker loses digits when omega_o dt << 1).
        b = np.exp(-omega_o * dt)
        one_minus_b = -np.expm1(-omega_o * dt)
        L = np.array([1.0 - b**3, 1.5 * one_minus_b**2 * (1.0 + b) / dt, one_minus_b**3 / dt**2])
    else:
        L = _current_observer_gain(Phi, dt, float(np.exp(-omega_o * dt)))
    return ExtendedStateObserver(float(omega_o), float(dt), Phi, Gam, L, order, q,
                                 None if poles is None else np.asarray(poles, dtype=complex))


def continuous_eso(omega_o: float, order: int = 2, q=None, poles=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous ESO ``z' = (A - Lc C) z + Lc F + G v``; returns ``(A - Lc C, Lc, G)``.

    Every pole of ``A - Lc C`` at ``-omega_o``: for the plain chain ``Lc_k = C(n+1, k+1) wo^(k+1)``
    (``3wo, 3wo^2, wo^3`` for order 2); with known terms ``q`` in the state or explicit ``poles``
    [rad/s], Ackermann's formula.
    """
    order = _check_order(order)
    A, G, C = _chain(order, q)
    N = order + 1
    if poles is None and (q is None or not np.any(q)):
        Lc = np.array([comb(N, k + 1) * omega_o ** (k + 1) for k in range(N)], dtype=float)
    else:
        O = np.array([C @ np.linalg.matrix_power(A, k) for k in range(N)])
        roots = np.full(N, -omega_o, dtype=complex) if poles is None else _check_poles(poles, N)
        pA = _poly_of_matrix(A, roots)
        en = np.zeros(N)
        en[-1] = 1.0
        Lc = pA @ np.linalg.solve(O, en)
    return A - np.outer(Lc, C), Lc, G
