"""Second-order linear models ``M q'' + C q' + K q = B u``, ``y = C_out q``.

The one linear-model type of the pipeline: the equivalent mechanism linearised about its static
state and the high-fidelity arm both produce one; the flat output, the controllers' design and
the frequency analysis consume it.  State order for first-order form: ``x = [q, q']``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import ConfigError

__all__ = ["LinearModel"]


@dataclass(frozen=True)
class LinearModel:
    """A linear second-order model with one input.

    Attributes
    ----------
    M, C, K : numpy.ndarray
        ``(n, n)`` mass [kg m^2 or kg], damping and stiffness matrices.
    B : numpy.ndarray
        ``(n,)`` input vector.
    C_out : numpy.ndarray
        ``(p, n)`` output matrix acting on the coordinates ``q``.
    coordinates : tuple of str
        Labels of ``q`` (for example ``("th1", "th2", "th3")``) with units in brackets.
    outputs : tuple of str
        Labels of ``y``.
    input : str
        Label of ``u``.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    B: np.ndarray
    C_out: np.ndarray
    coordinates: tuple[str, ...] = field(default=())
    outputs: tuple[str, ...] = field(default=())
    input: str = "u"

    def __post_init__(self):
        n = np.shape(self.M)[0]
        for name, shape in (("M", (n, n)), ("C", (n, n)), ("K", (n, n)), ("B", (n,))):
            if np.shape(getattr(self, name)) != shape:
                raise ConfigError(f"LinearModel.{name}", np.shape(getattr(self, name)), f"shape {shape}")
        if np.ndim(self.C_out) != 2 or np.shape(self.C_out)[1] != n:
            raise ConfigError("LinearModel.C_out", np.shape(self.C_out), f"shape (p, {n})")

    @property
    def n(self) -> int:
        """Number of coordinates."""
        return int(np.shape(self.M)[0])

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """First-order form ``x' = A x + Bs u``, ``y = Cs x`` with ``x = [q, q']``."""
        n = self.n
        Minv_K = np.linalg.solve(self.M, self.K)
        Minv_C = np.linalg.solve(self.M, self.C)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv_K, -Minv_C]])
        Bs = np.concatenate([np.zeros(n), np.linalg.solve(self.M, self.B)])[:, None]
        Cs = np.hstack([self.C_out, np.zeros_like(self.C_out)])
        Ds = np.zeros((Cs.shape[0], 1))
        return A, Bs, Cs, Ds

    def to_control(self):
        """The model as a :class:`control.StateSpace` (python-control)."""
        import control as ct

        A, Bs, Cs, Ds = self.state_space()
        states = [f"{c}" for c in self.coordinates] + [f"d{c}" for c in self.coordinates] if self.coordinates else None
        return ct.ss(A, Bs, Cs, Ds, inputs=[self.input], outputs=list(self.outputs) or None, states=states)

    def poles(self) -> np.ndarray:
        """Eigenvalues of the first-order form [rad/s]."""
        return np.linalg.eigvals(self.state_space()[0])
