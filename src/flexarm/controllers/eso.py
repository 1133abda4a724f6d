"""The third-order extended state observer (ESO) of the grey-box ADRC, exactly discretised.

Reduced model (MATH.md Sec. 5): ``F'' = -(a0/a2) F + b0 u + f``.  Extended state
``x = [F, F', f]``; the known term ``-(a0/a2) F`` is driven by the *measured* ``F`` and the
input ``b0 u``, so the observer is a chain of three integrators with input
``v = b0 u - (a0/a2) F`` into the second state::

    x' = A x + G v,   A = [[0, 1, 0], [0, 0, 1], [0, 0, 0]],   G = [0, 1, 0],   F = x1.

With the measured ``F`` in the model term the estimation error obeys the plain integrator chain,
so gains ``3 wo, 3 wo^2, wo^3`` put every observer pole at ``-wo`` in continuous time.

Sampled (period ``T``), ``v`` held constant over each sample (zero-order hold),
``Phi = expm(A T)``, ``Gam = int_0^T expm(A s) ds G``, and the *current observer*:

    predict   xbar[k] = Phi zhat[k-1] + Gam v[k-1]
    correct   zhat[k] = xbar[k] + L (F[k] - xbar1[k])

whose error evolves as ``e[k] = (I - L C) Phi e[k-1]``; ``L`` places its three eigenvalues at
``exp(-wo T)``: the closed form of Miklosovic, Radke and Gao (2006), ``L = [1 - b^3,
(3/2)(1 - b)^2 (1 + b)/T, (1 - b)^3/T^2]`` with ``b = exp(-wo T)`` (the tests check it against
``control.acker``, which accepts repeated poles but loses digits when ``wo T`` is small).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from ..errors import ConfigError

__all__ = ["ExtendedStateObserver", "design_eso", "continuous_eso"]

_A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
_G = np.array([0.0, 1.0, 0.0])
_C = np.array([1.0, 0.0, 0.0])


@dataclass(frozen=True)
class ExtendedStateObserver:
    """A discrete current-observer ESO ``x = [F, F', f]`` with its poles at ``exp(-wo T)``.

    Attributes
    ----------
    omega_o : float
        Observer bandwidth [rad/s].
    dt : float
        Sample period [s].
    Phi : numpy.ndarray
        ``(3, 3)`` ZOH state transition ``expm(A dt)``.
    Gam : numpy.ndarray
        ``(3,)`` ZOH input vector of ``v = b0 u - (a0/a2) F``.
    L : numpy.ndarray
        ``(3,)`` current-observer gain.
    """

    omega_o: float
    dt: float
    Phi: np.ndarray
    Gam: np.ndarray
    L: np.ndarray

    @property
    def error_matrix(self) -> np.ndarray:
        """``(I - L C) Phi``: the estimation error's one-sample map."""
        return (np.eye(3) - np.outer(self.L, _C)) @ self.Phi

    def correct(self, xbar: np.ndarray, F: float) -> np.ndarray:
        """``zhat = xbar + L (F - xbar1)``."""
        return xbar + self.L * (F - xbar[0])

    def predict(self, zhat: np.ndarray, v: float) -> np.ndarray:
        """``xbar_next = Phi zhat + Gam v``."""
        return self.Phi @ zhat + self.Gam * v


def design_eso(omega_o: float, dt: float) -> ExtendedStateObserver:
    """The exactly discretised current-observer ESO.

    Parameters
    ----------
    omega_o : float
        Observer bandwidth [rad/s], > 0.
    dt : float
        Sample period [s], > 0.
    """
    if not (np.isfinite(omega_o) and omega_o > 0):
        raise ConfigError("omega_o", omega_o, "an observer bandwidth > 0 rad/s")
    if not (np.isfinite(dt) and dt > 0):
        raise ConfigError("dt", dt, "a sample period > 0 s")
    aug = np.zeros((4, 4))
    aug[:3, :3] = _A
    aug[:3, 3] = _G
    E = expm(aug * dt)
    Phi, Gam = E[:3, :3], E[:3, 3]
    # Closed form of the current-observer gain (exact; acker loses digits when omega_o dt << 1).
    b = np.exp(-omega_o * dt)
    one_minus_b = -np.expm1(-omega_o * dt)
    L = np.array([1.0 - b**3, 1.5 * one_minus_b**2 * (1.0 + b) / dt, one_minus_b**3 / dt**2])
    return ExtendedStateObserver(float(omega_o), float(dt), Phi, Gam, L)


def continuous_eso(omega_o: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous ESO ``z' = (A - Lc C) z + Lc F + G v``; returns ``(A - Lc C, Lc, G)``."""
    Lc = np.array([3 * omega_o, 3 * omega_o**2, omega_o**3])
    return _A - np.outer(Lc, _C), Lc, _G.copy()
