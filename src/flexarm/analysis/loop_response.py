"""The sampled loop broken at the plant input, evaluated anywhere: ``L(z) = -K(z) G(z)``.

The plant (any :class:`~flexarm.linear.LinearModel` whose ``C_out`` rows 0..2 are the three tilt
angles [rad]) is discretised exactly (zero-order hold) at the controller's period; ``G`` is from
``u`` [N m] to the angles and ``K`` the controller's unlimited linear form from the angle deviations
to ``u``.  :class:`SampledLoop` evaluates ``L`` at frequencies or points of the z plane (the margins
of :mod:`flexarm.analysis.frequency` and the contour of :mod:`flexarm.analysis.nyquist` both read
it); :func:`frequency_grid` is the dense grid they start from.
"""

from __future__ import annotations

import math

import numpy as np

from ..controllers.design import SampledPlant, sample_plant
from ..linear import LinearModel

__all__ = ["SampledLoop", "frequency_grid", "loop_response"]


def _modal_form(A: np.ndarray, left: np.ndarray, right: np.ndarray, cond_limit: float):
    """``(lam, left V, V^-1 right)`` of ``A = V diag(lam) V^-1`` (so that ``left (zI - A)^-1 right`` is a
    sum over the modes), or None when ``V`` is worse conditioned than ``cond_limit``."""
    lam, V = np.linalg.eig(A)
    if not np.linalg.cond(V) < cond_limit:
        return None
    return lam, left @ V, np.linalg.solve(V, right)


def _modal_response(form, z: np.ndarray) -> np.ndarray:
    lam, x, y = form
    return (x[None, :] / (z[:, None] - lam[None, :])) @ y


class SampledLoop:
    """The loop ``L(z) = -K(z) G(z)`` of ``controller`` on the sampled ``plant``, evaluated at any
    frequency (:meth:`__call__`, [rad/s]) or point of the z plane (:meth:`at`); plant and controller in
    modal form for speed (each where its eigenvectors are well conditioned; else by a linear solve per
    frequency)."""

    def __init__(self, plant: SampledPlant, controller):
        m = controller.discrete_matrices()
        self.dt = plant.dt
        self.Ak = m.Ac + np.outer(m.Bu, m.Cc)
        self.Bk = m.By + np.outer(m.Bu, m.Dy)
        self.Ck, self.Dk = m.Cc, m.Dy
        # G(z) = Cy (zI - Phi)^-1 Gam per output: x = V^-1 Gam per mode, y = (Cy V)^T
        form = _modal_form(plant.Phi, plant.Cy, plant.Gam, 1e8)
        self.plant_form = None if form is None else (form[0], form[2], form[1].T)
        self.controller_form = _modal_form(self.Ak, self.Ck, self.Bk, 1e6)
        self.plant = plant

    def __call__(self, omega) -> np.ndarray:
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        return self.at(np.exp(1j * w * self.dt))

    def at(self, z) -> np.ndarray:
        """``L(z)`` at any points ``z`` of the complex plane (not poles)."""
        z = np.atleast_1d(np.asarray(z, dtype=complex))
        if self.plant_form is not None:
            G = _modal_response(self.plant_form, z)  # (N, 3)
        else:
            n = self.plant.Phi.shape[0]
            Zs = z[:, None, None] * np.eye(n)[None] - self.plant.Phi[None]
            G = np.einsum("ij,kj->ki", self.plant.Cy, np.linalg.solve(Zs, np.broadcast_to(self.plant.Gam, (len(z), n))[..., None])[..., 0])
        if self.controller_form is not None:
            K = _modal_response(self.controller_form, z) + self.Dk[None, :]
        else:
            nk = self.Ak.shape[0]
            Zk = z[:, None, None] * np.eye(nk)[None] - self.Ak[None]
            X = np.linalg.solve(Zk, np.broadcast_to(self.Bk, (len(z),) + self.Bk.shape))  # (N, nk, 3)
            K = np.einsum("j,kji->ki", self.Ck, X) + self.Dk[None, :]
        return -(K * G).sum(-1)


def frequency_grid(plant: SampledPlant, points: int) -> np.ndarray:
    """``points`` logarithmic frequencies [rad/s] from 1e-3 to the Nyquist frequency, with 81 more
    around each of the plant's lightly damped resonances."""
    nyq = math.pi / plant.dt
    w = np.logspace(-3, math.log10(nyq * 0.9999), points)
    # Resolve lightly damped resonances: add points around every plant pole frequency.
    s = np.log(np.linalg.eigvals(plant.Phi).astype(complex)) / plant.dt
    extra = []
    for p in s:
        wn = abs(p.imag)
        if 1e-3 < wn < nyq:
            width = max(abs(p.real), 1e-4 * wn)
            extra.append(wn + width * np.linspace(-20, 20, 81))
    if extra:
        w = np.concatenate([w, np.concatenate(extra)])
    w = np.unique(w[(w > 0) & (w < nyq)])
    return w


def loop_response(model: LinearModel, controller, omega=None, points: int = 20000):
    """``(omega, L)``: the loop broken at the plant input on a grid [rad/s] (default: dense)."""
    plant = sample_plant(model, controller.dt)
    resp = SampledLoop(plant, controller)
    w = frequency_grid(plant, points) if omega is None else np.asarray(omega, dtype=float)
    return w, resp(w)
