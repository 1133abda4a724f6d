"""The linearised test arm: any beam discretisation linearised about its exact static sag.

This is the arm the controllers are tested on, deliberately *not* the three-rod design model.
:func:`linearise` takes a :class:`~flexarm.plant.discretisation.BeamDiscretisation` (it imports
no particular one; :func:`flexarm.plant.build_linearised_arm` picks it) and returns the finished
:class:`LinearisedArm`:

- the static sag ``q_s`` (:func:`~flexarm.plant.discretisation.static_sag`, rod 1 held at the
  arm's elevation ``theta0``) and the holding torque ``tau_s = dV/dth1``;
- ``K = d^2V/dq^2`` at ``q_s`` (bending stiffness *and* the geometric stiffness of gravity, the
  compressive axial force of an elevated arm) and ``M`` of
  :func:`~flexarm.plant.discretisation.mass_matrix` at ``q_s``;
- the root condition: ``"torque"`` (``tau = tau_s + u``; the inverted-pendulum mode is unstable for
  ``theta0 > 0``) or ``"locked"`` (the cylinder as a torsional spring and damper at O,
  ``arm.cylinder``; ``u`` is then an extra torque at O);
- modal damping ``arm.modal_damping`` on the beam's deformation only: built from the modes of the
  beam clamped to rod 1 (``th1`` held) and added to the block of the coordinates ``1..``;
- the outputs :data:`OUTPUTS` (tilt angles at rod 1, sensor 2 and the tip, tip deflection normal
  to rod 1) and ``B_force``, the generalised force of a unit force along the upward normal of the
  sagged beam at the impact point.

The derivation is in ``docs/theory.md`` (the beam).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from ..arm import ArmSpec
from ..beam import BeamMesh
from ..linear import LinearModel
from .discretisation import BeamDiscretisation, mass_matrix, static_sag

__all__ = ["LinearisedArm", "linearise", "damping_and_root", "ROOT_CONDITIONS", "OUTPUTS"]

log = logging.getLogger(__name__)

ROOT_CONDITIONS = ("torque", "locked")
#: The root of a test arm driven by an electric cylinder (its duty; :mod:`flexarm.plant.drive`).
DRIVE_ROOT = "drive"
#: Rows of ``LinearisedArm.linear.C_out``: deviations from the static state.  Row 0 is the root
#: angle (rod 1 carries tilt sensor 1).
OUTPUTS = ("theta1 [rad]", "theta_A2 [rad]", "theta_tip [rad]", "tip_deflection [m]")


@dataclass(frozen=True, eq=False)
class LinearisedArm:
    """The linearised high-fidelity arm about its exact static sag.

    Attributes
    ----------
    arm : ArmSpec
        The description it was built from.
    root : str
        ``"torque"`` or ``"locked"``.
    mesh : BeamMesh
        Beam nodes from O' [m].
    linear : LinearModel
        ``M dq'' + C dq' + K dq = B u`` with ``dq`` the deviation of ``q`` (``q[0]`` the elevation of
        rod 1 [rad], the rest those of the formulation) from the static state and
        ``u = tau - tau_s`` [N m]; outputs :data:`OUTPUTS` (deviations of the tilt angles at rod 1,
        A2 and the tip [rad], the tip deflection normal to rod 1 [m]).
    B_force : numpy.ndarray
        ``(n,)`` generalised force of a unit force [N] along the upward normal of the sagged
        beam at ``force_position``.
    force_position : float
        Arc length from O' of the impact point [m].
    sensor_positions : tuple of float
        Arc length of tilt sensors 2 (A2) and 3 (tip) from O' [m]; sensor 1 is on rod 1.
    static_q : numpy.ndarray
        Static coordinates [rad, and the formulation's units].
    static_angles : numpy.ndarray
        Static absolute elevations at the three tilt sensors [rad].
    holding_torque : float
        Static torque ``tau_s`` at O [N m].
    static_tip_deflection : float
        Static tip displacement normal to rod 1 [m] (negative: down).
    static_x, static_y : numpy.ndarray
        Static shape of the beam nodes relative to O [m].
    formulation : str
        The discretisation's name (a key of :data:`flexarm.plant.FORMULATIONS`): ``"hermite"``
        (``q = (th1, w_1, w'_1, ..., w_N, w'_N)``) or ``"angle"`` (``q = (th1, psi_1..psi_N)``).
    drive : DriveLinearisation or None
        With a cylinder drive or a rocking chassis (:func:`flexarm.plant.drive.drive_test_arm`):
        where the drive's and the chassis' coordinates are and the drive's signal rows; root
        ``"drive"`` is the electric cylinder driven by its duty.  None: today's arm.
    """

    arm: ArmSpec
    root: str
    mesh: BeamMesh
    linear: LinearModel
    B_force: np.ndarray
    force_position: float
    sensor_positions: tuple[float, float]
    static_q: np.ndarray
    static_angles: np.ndarray
    holding_torque: float
    static_tip_deflection: float
    static_x: np.ndarray
    static_y: np.ndarray
    formulation: str
    drive: object = None

    @property
    def n(self) -> int:
        """Number of coordinates."""
        return self.linear.n

    def frequencies(self) -> np.ndarray:
        """Undamped natural angular frequencies [rad/s]: ``sqrt`` of the eigenvalues of ``(K, M)``.

        An unstable (negative-stiffness) mode is returned as a negative number ``-sqrt(-lambda)``.
        """
        lam = eigh(self.linear.K, self.linear.M, eigvals_only=True)
        return np.sign(lam) * np.sqrt(np.abs(lam))

    def clamped_frequencies(self) -> np.ndarray:
        """Angular frequencies of the beam clamped to rod 1 (``th1`` held) [rad/s]."""
        K, M = self.linear.K[1:, 1:], self.linear.M[1:, 1:]
        lam = eigh(K, M, eigvals_only=True)
        return np.sign(lam) * np.sqrt(np.abs(lam))

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """First-order form ``x' = A x + B [u, f]``, ``y = C x`` with ``x = [dq, dq']``.

        ``u`` [N m] is the torque increment, ``f`` [N] the force along ``B_force``; ``y`` are the
        :data:`OUTPUTS`.  ``B`` is ``(2n, 2)``.
        """
        lin = self.linear
        A, Bu, C, _ = lin.state_space()
        Bf = np.concatenate([np.zeros(lin.n), np.linalg.solve(lin.M, self.B_force)])
        return A, np.column_stack([Bu[:, 0], Bf]), C


def damping_and_root(arm: ArmSpec, K: np.ndarray, M: np.ndarray, root: str) -> tuple[np.ndarray, np.ndarray]:
    """Damping matrix and root condition of a test arm whose coordinate 0 is the root angle.

    The beam's deformation (coordinates 1.., rod 1 held) gets ``arm.modal_damping`` on each of its
    modes; with the motor ``"locked"`` the cylinder adds its stiffness and damping at O.

    Returns
    -------
    K, C : numpy.ndarray
        Stiffness (a new array) and damping.
    """
    n = K.shape[0]
    K = K.copy()
    C = np.zeros((n, n))
    if arm.modal_damping > 0.0:
        Kb, Mb = K[1:, 1:], M[1:, 1:]
        lam, Phi = eigh(Kb, Mb)
        omega = np.sqrt(np.maximum(lam, 0.0))
        MP = Mb @ Phi
        C[1:, 1:] = MP @ np.diag(2.0 * arm.modal_damping * omega) @ MP.T
    if root == "locked":
        K[0, 0] += arm.cylinder.stiffness
        C[0, 0] += arm.cylinder.damping
    return K, C


def _upward_normal(angle: float) -> np.ndarray:
    """Unit normal, rotated +90 deg from the direction at elevation ``angle`` [rad]."""
    return np.array([-np.sin(angle), np.cos(angle)])


def linearise(disc: BeamDiscretisation, root: str, force_position: float,
              sensor_position: float) -> LinearisedArm:
    """The :class:`LinearisedArm` of ``disc`` (module text).

    Parameters
    ----------
    disc : BeamDiscretisation
    root : str
        One of :data:`ROOT_CONDITIONS` (checked by the caller).
    force_position : float
        Impact point, arc length from O' [m] (checked by the caller).
    sensor_position : float
        Tilt sensor 2 (A2), arc length from O' [m]; sensor 3 is at the tip.

    Raises
    ------
    DivergenceError
        When the static sag has no stable solution.
    """
    arm, mesh = disc.arm, disc.mesh
    L = mesh.length
    q_s = static_sag(disc)
    grad, hess = disc.gradient_hessian(q_s)
    K = (hess + hess.T) / 2.0
    tau_s = float(grad[0])
    M = mass_matrix(disc, q_s)
    K, C = damping_and_root(arm, K, M, root)
    B = np.zeros(disc.n)
    B[0] = 1.0                                   # the torque acts on coordinate 0, the root angle

    rows, angles = disc.tilt(q_s, [sensor_position, L, force_position])
    row_root = np.zeros(disc.n)
    row_root[0] = 1.0
    normal0 = _upward_normal(q_s[0])             # normal to rod 1 at rest
    row_defl = normal0 @ disc.jacobian(q_s, [L])[0]
    C_out = np.vstack([row_root, rows[0], rows[1], row_defl])
    B_force = _upward_normal(angles[2]) @ disc.jacobian(q_s, [force_position])[0]
    static_angles = np.array([q_s[0], angles[0], angles[1]])
    nodes_xy = disc.position(q_s, mesh.nodes)
    tip_from_joint = nodes_xy[-1] - arm.root.length * np.array([np.cos(q_s[0]), np.sin(q_s[0])])

    linear = LinearModel(M, C, K, B, C_out, coordinates=disc.coordinates, outputs=OUTPUTS, input="u [N m]")
    for a in (M, C, K, B, C_out, B_force, q_s, static_angles, nodes_xy):
        a.setflags(write=False)
    log.info("test arm (%s, %s root, %d elements): tau_s = %.4g N m, static tip %.3f deg", disc.name, root,
             mesh.elements, tau_s, np.degrees(static_angles[2]))
    return LinearisedArm(arm=arm, root=root, mesh=mesh, linear=linear, B_force=B_force, force_position=force_position,
                         sensor_positions=(sensor_position, L), static_q=q_s, static_angles=static_angles,
                         holding_torque=tau_s, static_tip_deflection=float(normal0 @ tip_from_joint),
                         static_x=nodes_xy[:, 0], static_y=nodes_xy[:, 1], formulation=disc.name)
