"""``"modal"`` and ``"rayleigh"`` damping on the Exudyn arm: a damping matrix that turns with rod 1.

Exudyn's ANCF cable has only a material (Kelvin-Voigt) damping; the modal and Rayleigh models of
:mod:`flexarm.plant.damping_models` are a damping matrix on all coordinates (an
``ObjectGenericODE2`` over rod 1's node, the beam's nodes and the tip mass's), built once from
Exudyn's own linearisation at the static sag with rod 1 held:

    C0 = M Phi diag(2 zeta_n omega_n) Phi^T M

over the modes of the constrained system (``zeta_n`` the same on every mode, or Rayleigh's
``alpha / (2 omega_n) + beta omega_n / 2`` with equal ratios on modes 1 and 2; the modes above
:data:`DAMPED_BAND` left undamped), acting on the velocities relative to a rigid rotation of the
whole arm about O, ``q' - G phi'`` (so that, as on the linear plant, a rigid rotation is not damped).

**Co-rotated.**  A matrix fixed at the sag is right for the small swings of the impact, but a
luffing move turns the arm by tens of degrees, and a fixed ``C0`` would then read the rotated
positions and slopes as deformation and brake the move.  So the damping acts in the frame of
rod 1: every planar vector of the beam's coordinates (node positions, slopes, the tip mass) is
turned back by rod 1's rotation from the sag ``phi``, damped by ``C0``, and the force turned
forward again, ``C(phi) = R(phi) C0 R(phi)^T`` (``R`` block-diagonal, the identity on rod 1's own
coordinates).  Because ``R(phi)^T G(phi) = G0``, the rigid rotation about O stays undamped at any
angle.  :meth:`CoRotatedDamping.update` re-sets the matrix before an integrator step when ``phi``
has moved by more than :data:`ROTATION_STEP` since the last one (a new matrix every few steps of a
large move), so the damping is exact to that angle.
"""

from __future__ import annotations

import math

import numpy as np

from .options import DAMPED_BAND, quiet

__all__ = ["CoRotatedDamping", "ROTATION_STEP", "DAMPED_BAND"]

#: A change of rod 1's angle [rad] after which the damping matrix is turned again (5e-4 rad: the
#: matrix then lags the arm by at most 0.03 deg; the damping forces' direction is off by that).
ROTATION_STEP = 5e-4


class CoRotatedDamping:
    """The modal / Rayleigh damping matrix of one :class:`~flexarm.plant.exudyn.model.ArmSystem` (module text).

    Parameters
    ----------
    system : ArmSystem
        Solved at its static sag (rod 1 held); its damper object ``o_damp`` over ``ode2_nodes``.
    co_rotated : bool
        Turn the matrix with rod 1 (True) or keep the sag's (False: the older, fixed matrix).
    """

    def __init__(self, system, co_rotated: bool = True):
        self.system = system
        self.co_rotated = bool(co_rotated)
        self.C0 = self._matrix_at_sag()
        n = self.C0.shape[0]
        self.pairs = (n - 3) // 2            # after rod 1's 3 coordinates, planar pairs
        self.phi = 0.0
        self.updates = 0
        self._terms = None

    def _matrix_at_sag(self) -> np.ndarray:
        from exudyn.solver import ComputeLinearizedSystem
        from scipy.linalg import eigh

        s = self.system
        mbs, exu = s.mbs, s.exu
        with quiet(exu):
            M = np.asarray(ComputeLinearizedSystem(mbs, s.settings)[0])
            Mp, Kp, _, _, Nul = ComputeLinearizedSystem(mbs, s.settings, projectIntoConstraintNullspace=True,
                                                        returnConstraintJacobian=True, returnConstraintNullspace=True)
        lam, Phi = eigh(np.asarray(Kp), np.asarray(Mp))          # rod 1 held: every mode is the beam's
        omega = np.sqrt(np.maximum(lam, 0.0))
        z = s.damping.coefficient
        if s.damping.model == "modal":
            zeta = np.full_like(omega, z)
        else:                                                     # rayleigh: equal ratios on modes 1 and 2
            w1, w2 = omega[0], omega[1]
            alpha, beta = 2.0 * z * w1 * w2 / (w1 + w2), 2.0 * z / (w1 + w2)
            zeta = alpha / (2.0 * np.maximum(omega, 1e-12)) + beta * omega / 2.0
        keep = omega < DAMPED_BAND
        omega, zeta, Phi = omega[keep], zeta[keep], Phi[:, keep]
        MP = M @ (np.asarray(Nul).T @ Phi)                        # Exudyn gives the null space as rows
        C = (MP * (2.0 * zeta * omega)) @ MP.T
        # velocities relative to a rigid rotation of the static arm about O: q' - G phi'
        OV = exu.OutputVariableType
        idx = np.concatenate([mbs.GetNodeODE2Index(n) + np.arange(len(mbs.GetNodeOutput(n, OV.Coordinates)))
                              for n in s.ode2_nodes])
        q = np.asarray(mbs.systemData.GetODE2Coordinates()) + np.asarray(mbs.systemData.GetODE2Coordinates(
            exu.ConfigurationType.Reference))
        G = np.zeros(M.shape[0])
        i_phi = mbs.GetNodeODE2Index(s.n_rod) + 2
        G[i_phi] = 1.0
        for n in s.ode2_nodes[1:]:
            i = mbs.GetNodeODE2Index(n)
            for j in range(0, len(mbs.GetNodeOutput(n, OV.Coordinates)), 2):
                G[i + j], G[i + j + 1] = -q[i + j + 1], q[i + j]
        T = np.eye(M.shape[0])
        T[:, i_phi] -= G
        C = T.T @ C @ T
        C = (C + C.T) / 2.0
        return C[np.ix_(idx, idx)]

    def _expansion(self) -> tuple[np.ndarray, ...]:
        """``(M0, M1, M2, M3, M4, M5)`` with ``R C0 R^T = M0 + c M1 + s M2 + c^2 M3 + s^2 M4 + c s M5``
        (``c, s`` of the angle): ``R = P_rod + c P_pairs + s J``, ``J`` the quarter turn of every pair."""
        n = self.C0.shape[0]
        Pr = np.zeros((n, n))
        Pr[:3, :3] = np.eye(3)
        Pp = np.eye(n) - Pr
        J = np.zeros((n, n))
        for j in range(3, n, 2):
            J[j, j + 1], J[j + 1, j] = -1.0, 1.0
        C = self.C0
        return (Pr @ C @ Pr, Pr @ C @ Pp + Pp @ C @ Pr, Pr @ C @ J.T + J @ C @ Pr, Pp @ C @ Pp, J @ C @ J.T,
                Pp @ C @ J.T + J @ C @ Pp)

    def matrix(self, phi: float) -> np.ndarray:
        """``R(phi) C0 R(phi)^T`` [N s/m, ...] for rod 1 turned by ``phi`` [rad] from the sag."""
        if not self.co_rotated or phi == 0.0:
            return self.C0
        if self._terms is None:
            self._terms = self._expansion()
        c, s_ = math.cos(phi), math.sin(phi)
        M0, M1, M2, M3, M4, M5 = self._terms
        return M0 + c * M1 + s_ * M2 + (c * c) * M3 + (s_ * s_) * M4 + (c * s_) * M5

    def install(self) -> None:
        """Set the matrix at the sag on the damper object."""
        self.phi = 0.0
        self.system.mbs.SetObjectParameter(self.system.o_damp, "dampingMatrix", self.C0)

    def update(self, phi: float) -> bool:
        """Turn the matrix to rod 1's angle ``phi`` [rad from the sag] if it moved by more than
        :data:`ROTATION_STEP`; True when it did."""
        if not self.co_rotated or abs(phi - self.phi) <= ROTATION_STEP:
            return False
        self.phi = float(phi)
        self.system.mbs.SetObjectParameter(self.system.o_damp, "dampingMatrix", self.matrix(self.phi))
        self.updates += 1
        return True
