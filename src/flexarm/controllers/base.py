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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = ["DiscreteMatrices", "DiscreteController", "uniform_reference"]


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


class DiscreteController:
    """Shared behaviour; subclasses implement ``reset``, ``step`` and ``discrete_matrices``."""

    dt: float
    u_limit: float | None
    theta_ref: np.ndarray
    c: np.ndarray

    def F(self, angles) -> float:
        """Flat output ``c^T (angles - theta_ref)`` of a measurement [rad]."""
        return float(self.c @ (self._angles(angles) - self.theta_ref))

    def limit(self, u_raw: float) -> float:
        """``u_raw`` clipped to ``+-u_limit`` [N m]."""
        if self.u_limit is None:
            return float(u_raw)
        return float(np.clip(u_raw, -self.u_limit, self.u_limit))

    def _angles(self, angles) -> np.ndarray:
        a = np.asarray(angles, dtype=float)
        if a.shape != self.theta_ref.shape:
            raise ConfigError("angles", a.shape, f"shape {self.theta_ref.shape} (absolute tilt angles [rad])")
        return a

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
