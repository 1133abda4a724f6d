"""What a discretisation of the test arm's beam gives, and the parts every discretisation shares.

The test arm is rigid rod 1 (``O-O'``, length ``l1``, absolute elevation ``th1``) carrying a
planar, inextensible, unshearable Euler-Bernoulli beam clamped to it at ``O'``, without rotary
inertia of the sections.  A *discretisation* describes the beam by generalised coordinates ``q``
whose entry 0 is ``th1`` [rad]; it gives (:class:`BeamDiscretisation`) the potential energy
``V(q)`` (gravity and bending) with its gradient and Hessian, the position of beam points and its
Jacobian ``dr/dq``, and the section elevation at points.  From these alone, the same for every
discretisation:

- the static sag: Newton's method on ``dV/dq_i = 0`` for ``i >= 1`` with ``th1`` held
  (:func:`static_sag`), each step scaled so that no section rotation or slope changes by more
  than the discretisation's ``max_step``;
- the mass matrix ``M = int rhoA J^T J ds + m_tip J_L^T J_L + (I_c + m1 d1^2) e0 e0^T``
  (:func:`mass_matrix`), by the element Gauss rule of :class:`Quadrature`.

The two discretisations, :mod:`flexarm.plant.hermite` (the default) and
:mod:`flexarm.plant.angle_rod` (the independent check), implement the protocol;
:mod:`flexarm.plant.linearised` turns any of them into a :class:`~flexarm.plant.LinearisedArm`.
The continuous model and its two discretisations are derived in ``docs/theory.md`` (the beam).
"""

from __future__ import annotations

import logging
from typing import Callable, Protocol

import numpy as np

from ..arm import ArmSpec
from ..beam import BeamMesh
from ..errors import DivergenceError

__all__ = ["BeamDiscretisation", "Quadrature", "static_sag", "mass_matrix", "root_moment"]

log = logging.getLogger(__name__)


class BeamDiscretisation(Protocol):
    """What a discretisation of the test arm's beam must give (module text).

    Attributes
    ----------
    name : str
        Its key in :data:`flexarm.plant.FORMULATIONS` (``"hermite"``, ``"angle"``).
    arm : ArmSpec
        The arm it describes (rod 1, tip mass, gravity).
    mesh : BeamMesh
        Beam elements from O' [m].
    quadrature : Quadrature
        The element Gauss rule its integrals use.
    n : int
        Number of coordinates; ``q[0]`` is the elevation of rod 1 [rad].
    coordinates : tuple of str
        Labels of ``q`` with units.
    rotations : slice
        The entries of ``q[1:]`` that are section rotations or slopes (what :func:`static_sag`
        limits per step).
    max_step : float
        Largest change of one of them in one Newton step [rad or -].
    """

    name: str
    arm: ArmSpec
    mesh: BeamMesh
    quadrature: Quadrature
    n: int
    coordinates: tuple[str, ...]
    rotations: slice
    max_step: float

    def potential(self, q: np.ndarray) -> float:
        """``V(q)`` [J]: gravity and bending, zero at the straight horizontal arm."""

    def gradient_hessian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``dV/dq`` ``(n,)`` and ``d^2V/dq^2`` ``(n, n)``."""

    def position(self, q: np.ndarray, s) -> np.ndarray:
        """``(P, 2)`` position relative to O in the world frame of the beam points at arc lengths ``s`` [m]."""

    def jacobian(self, q: np.ndarray, s) -> np.ndarray:
        """``(P, 2, n)``: ``dr/dq`` of :meth:`position`, world frame."""

    def tilt(self, q: np.ndarray, s) -> tuple[np.ndarray, np.ndarray]:
        """Absolute section elevation at arc lengths ``s``: its gradient ``(P, n)`` and value ``(P,)`` [rad]."""


class Quadrature:
    """Gauss-Legendre rule with ``points`` points per element on a :class:`BeamMesh`.

    Attributes
    ----------
    e, xi : numpy.ndarray
        Element and local coordinate in [0, 1] of every quadrature point.
    s, w : numpy.ndarray
        Arc length from O' [m] and weight [m] of every point.
    rhoA, EI : numpy.ndarray
        Mass per length [kg/m] and bending stiffness [N m^2] at every point.
    W : numpy.ndarray
        Mass outboard of every point, tip mass included [kg].
    """

    def __init__(self, mesh: BeamMesh, tip_mass: float, points: int):
        gx, gw = np.polynomial.legendre.leggauss(points)
        self.mesh = mesh
        self.gx, self.gw = (gx + 1.0) / 2.0, gw / 2.0          # on [0, 1]
        N = mesh.elements
        self.l = np.diff(mesh.nodes)
        outboard = np.concatenate([np.cumsum((mesh.rhoA * self.l)[::-1])[::-1][1:], [0.0]]) + tip_mass
        self.e = np.repeat(np.arange(N), points)
        self.xi = np.tile(self.gx, N)
        self.s = mesh.nodes[self.e] + self.xi * self.l[self.e]
        self.w = np.tile(self.gw, N) * self.l[self.e]
        self.rhoA = mesh.rhoA[self.e]
        self.EI = mesh.EI[self.e]
        self.W = outboard[self.e] + self.rhoA * (mesh.nodes[self.e + 1] - self.s)

    def running_integral(self, integrand: Callable[[np.ndarray, np.ndarray], np.ndarray], s) -> np.ndarray:
        """``int_0^s f ds'`` at arc lengths ``s`` [m]: the whole elements before ``s`` by this rule
        and the partial element ``[s_e, s]`` by the same rule scaled to it.

        ``integrand(e, xi)`` gives ``f`` at local points, ``(P, ...)``; the result is ``(len(s), ...)``.
        """
        e, xi = self.mesh.locate(s)
        at_points = integrand(self.e, self.xi)
        tail = (1,) * (at_points.ndim - 1)
        per_element = np.zeros((self.mesh.elements,) + at_points.shape[1:])
        np.add.at(per_element, self.e, self.w.reshape((-1,) + tail) * at_points)
        before = np.concatenate([np.zeros((1,) + at_points.shape[1:]), np.cumsum(per_element, axis=0)])[e]
        P, Q = len(e), len(self.gx)
        xx = np.repeat(xi, Q) * np.tile(self.gx, P)
        ww = np.repeat(xi * self.l[e], Q) * np.tile(self.gw, P)
        part = ww.reshape((-1,) + tail) * integrand(np.repeat(e, Q), xx)
        return before + part.reshape((P, Q) + at_points.shape[1:]).sum(axis=1)


def root_moment(arm: ArmSpec, mesh: BeamMesh) -> float:
    """``G1`` [kg m]: first moment about O of rod 1 plus the beam and tip mass carried at O'."""
    beam_mass = float(np.sum(mesh.rhoA * np.diff(mesh.nodes)))
    return arm.root.mass * arm.root.centroid + (beam_mass + arm.tip_mass) * arm.root.length


def static_sag(disc: BeamDiscretisation, iterations: int = 60) -> np.ndarray:
    """Exact static sag with rod 1 held at the arm's elevation: damped Newton on ``dV/dq_i = 0``, ``i >= 1``.

    Returns
    -------
    numpy.ndarray
        ``q`` at rest, ``q[0] = arm.elevation``.

    Raises
    ------
    DivergenceError
        When the stiffness is singular, Newton does not converge in ``iterations`` steps, or the
        equilibrium is not stable (the beam buckles).
    """
    q = np.zeros(disc.n)
    q[0] = disc.arm.elevation
    big = np.inf
    for iteration in range(iterations):  # noqa: B007 - read after the loop
        grad, hess = disc.gradient_hessian(q)
        try:
            step = np.linalg.solve(hess[1:, 1:], -grad[1:])
        except np.linalg.LinAlgError:
            raise DivergenceError(f"static sag of the test arm ({disc.name}): singular stiffness "
                                  "(the beam buckles)") from None
        big = float(np.max(np.abs(step[disc.rotations])))
        q[1:] += step * min(1.0, disc.max_step / big) if big > 0 else 0.0
        if big < 1e-13:
            break
    else:
        raise DivergenceError(f"static sag of the test arm ({disc.name}) did not converge "
                              f"(last step {big:.3g})")
    if np.min(np.linalg.eigvalsh(disc.gradient_hessian(q)[1][1:, 1:])) <= 0.0:
        raise DivergenceError(f"static sag of the test arm ({disc.name}) is not a stable equilibrium "
                              "(the beam buckles)")
    log.debug("static sag (%s) converged in %d Newton steps", disc.name, iteration + 1)
    return q


def mass_matrix(disc: BeamDiscretisation, q: np.ndarray) -> np.ndarray:
    """``int rhoA J^T J ds + m_tip J_L^T J_L`` plus rod 1's inertia about O [kg m^2, kg m, kg] at ``q``."""
    quad, arm = disc.quadrature, disc.arm
    J = disc.jacobian(q, quad.s)
    M = np.einsum("p,pai,paj->ij", quad.w * quad.rhoA, J, J)
    J_tip = disc.jacobian(q, [disc.mesh.length])[0]
    M += arm.tip_mass * J_tip.T @ J_tip
    M[0, 0] += arm.root.inertia + arm.root.mass * arm.root.centroid**2
    return (M + M.T) / 2.0
