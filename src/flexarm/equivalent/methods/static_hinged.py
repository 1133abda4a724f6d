"""``static-hinged``: S2, S3, M and the two *hinged* flexible frequencies ``wh1, wh2`` exactly.

The equivalent model torque-driven (rod 1 free on O, no spring at O, gravity off, rods collinear)
against the beam's modes on a free hinge (:func:`flexarm.beam.hinged_modes`), the modes a
torque-driven loop meets.  The same mass parameters as ``static-modal`` (:mod:`.exact`), but the
*split* of the beam's mass between rods 2 and 3 is free: the dynamics do not see it (only
``m2 + m3`` enters ``a11``, ``G1``), so it only decides whether a real mass distribution exists;
the fit reports the most interior split (the one that maximises the smallest relative slack of
the bounds).

With rod 1 free and no gravity, ``K`` is the spring Laplacian (``adj K = k1 k2 1 1^T``), so the
eigenvalues of ``(K, M)`` are ``0, lam1, lam2`` iff ``E1 = k1 k2 1^T M 1 - lam1 lam2 det M = 0`` and
``E2 = tr(adj(M) K) - (lam1 + lam2) det M = 0``.  Both are bilinear in ``(a22, a33)`` (the rest of
``M`` is known: ``a11`` from rod 1 and the beam's mass, ``a12 = G2 l1``, ``a13 = G3 l1``,
``a23 = G3 l2``); their coefficients are read off four evaluations, ``d2 E1 - d1 E2`` is linear and
``E1`` then a quadratic in ``a33``.  ``w1, w2, R1, R2`` are left free (reported).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from ...arm import ArmSpec
from ..mechanism import spring_stiffness
from ..rods import RodParameters
from ..targets import BeamTargets, beam_rotary_inertia
from .common import static_springs
from .exact import ExactMethod, Moments, rod_parameters, solve

__all__ = ["CONDITIONS_USED", "branches", "fit"]

CONDITIONS_USED = ("S2", "S3", "M", "wh1", "wh2")


_KEPT = np.array([[1, 2], [0, 2], [0, 1]])   # the rows (columns) left when row (column) i is deleted
_R0, _R1 = _KEPT[:, 0][:, None], _KEPT[:, 1][:, None]
_C0, _C1 = _KEPT[:, 0][None, :], _KEPT[:, 1][None, :]
_SIGN = np.array([[1.0, -1.0, 1.0], [-1.0, 1.0, -1.0], [1.0, -1.0, 1.0]])


def _adjugate3(M: np.ndarray) -> np.ndarray:
    """Adjugate of a 3 x 3 matrix by cofactors (defined for singular ``M`` too).

    Cofactor ``(i, j)`` is ``(-1)^(i+j) (m00 m11 - m01 m10)`` of the minor without row ``i`` and
    column ``j``, all nine at once (the same products in the same order as one by one)."""
    c = _SIGN * (M[_R0, _C0] * M[_R1, _C1] - M[_R0, _C1] * M[_R1, _C0])
    return c.T


def branches(arm: ArmSpec, t: BeamTargets, G3: float) -> list[Moments | None]:
    """S2, S3, M, wh1, wh2 for a given first moment ``G3`` of rod 3 (tip mass included) [kg m]."""
    k1, k2, G2 = static_springs(arm, t, G3)
    l1, l2, mt = arm.root.length, t.A1, arm.tip_mass
    lam1, lam2 = t.hinged_omega[0] ** 2, t.hinged_omega[1] ** 2
    a11 = arm.root.inertia + arm.root.mass * arm.root.centroid**2 + (arm.beam.mass + mt) * l1**2
    a23 = G3 * l2
    K = spring_stiffness(k1, k2)

    def matrix(a22: float, a33: float) -> np.ndarray:
        return np.array([[a11, G2 * l1, G3 * l1], [G2 * l1, a22, a23], [G3 * l1, a23, a33]])

    def equations(a22: float, a33: float) -> np.ndarray:
        M = matrix(a22, a33)
        det = float(np.linalg.det(M))
        return np.array([k1 * k2 * M.sum() - lam1 * lam2 * det, np.trace(_adjugate3(M) @ K) - (lam1 + lam2) * det])

    s = beam_rotary_inertia(arm, t.length)          # the scale of a22, a33 [kg m^2]
    e00, e10, e01, e11 = equations(0, 0), equations(s, 0), equations(0, s), equations(s, s)
    al, be, ga, de = e00, (e10 - e00) / s, (e01 - e00) / s, (e11 - e10 - e01 + e00) / s**2
    A0, B0, C0 = de[1] * al[0] - de[0] * al[1], de[1] * be[0] - de[0] * be[1], de[1] * ga[0] - de[0] * ga[1]
    if B0 == 0.0:
        return [None, None]
    p, q = -A0 / B0, -C0 / B0                       # a22 = p + q a33
    qa, qb, qc = de[0] * q, be[0] * q + ga[0] + de[0] * p, al[0] + be[0] * p
    if abs(qa) * s * s <= 1e-14 * (abs(qb) * s + abs(qc)):   # linear: one branch (kept as branch 0)
        roots = [-qc / qb if qb != 0 else math.nan, math.nan]
    else:
        disc = qb * qb - 4 * qa * qc
        if disc < 0:
            return [None, None]
        # the branch is the sign of the square root (continuous in G3 while disc > 0)
        roots = [(-qb - math.sqrt(disc)) / (2 * qa), (-qb + math.sqrt(disc)) / (2 * qa)]
    return [None if not math.isfinite(a33) else
            Moments(k1=k1, k2=k2, G2=G2, G3=G3, a22=p + q * a33, a23=a23, a33=float(a33))
            for a33 in roots]


def _split(arm: ArmSpec, t: BeamTargets, b: Moments, m3: float) -> tuple[float, RodParameters]:
    """Rods of branch ``b`` with rod 3's distributed mass ``m3`` [kg] (rod 2 the rest of the beam's
    mass) and the smallest relative slack of the mass-distribution bounds (> 0: admissible)."""
    l2, l3 = t.rod_lengths
    m2 = arm.beam.mass - m3
    x = rod_parameters(arm, t, b, m2, m3)
    slack = [m2 / arm.beam.mass, m3 / arm.beam.mass]
    for m, d, ic, l in ((m2, x.d2, x.Ic2, l2), (m3, x.d3, x.Ic3, l3)):
        top = m * d * (l - d)
        slack += [d / l, 1 - d / l, ic / abs(top) if top != 0 else -1.0, 1 - ic / top if top > 0 else -1.0]
    return min(slack), x


def _most_interior_split(arm: ArmSpec, t: BeamTargets, b: Moments) -> tuple[RodParameters, list[str]]:
    """The split ``m2 + m3 = beam mass`` that maximises the smallest slack; its violated bounds (if any)."""
    total = arm.beam.mass
    grid = total * np.linspace(1e-3, 1 - 1e-3, 999)
    slack = np.array([_split(arm, t, b, m3)[0] for m3 in grid])
    i = int(np.argmax(slack))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    best = minimize_scalar(lambda m3: -_split(arm, t, b, m3)[0], bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-12 * total})
    m3 = float(best.x) if -best.fun >= slack[i] else float(grid[i])
    x = _split(arm, t, b, m3)[1]
    return x, x.violations(t)


METHOD = ExactMethod(
    name="static-hinged", modal=("wh1", "wh2"), left=("w1", "w2", "R1", "R2"),
    mass_beyond_A1=lambda arm, t: arm.tip_mass, too_light="is smaller than the tip mass alone gives",
    branches=branches, realise=_most_interior_split)


def fit(arm: ArmSpec, t: BeamTargets) -> RodParameters:
    """Rods 2-3 (the beam's mass, split free; free centroids and inertias) and springs meeting
    S2, S3, M, wh1, wh2.

    Raises
    ------
    FitError
        No admissible root (see :func:`.exact.solve`).
    """
    return solve(METHOD, arm, t)
