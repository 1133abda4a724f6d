"""What an accelerometer and a gyro at each sensor point of the test arm read: exact linear outputs.

A MEMS inclinometer does not read its angle: it reads the *specific force* at its point,
``s = a - g_vec`` (the point's acceleration minus gravity, ``g_vec = (0, -g)``; at rest
``s = (0, g)``, "up"), resolved in its own frame, and, if it has a gyro, the angular rate of the
section it is screwed to.  Its frame is the local beam tangent turned by a mounting misalignment
``mu``: axis ``x`` along ``e(psi) = (cos psi, sin psi)``, axis ``y`` along
``n(psi) = (-sin psi, cos psi)``, with ``psi = phi + mu`` and ``phi`` the section's absolute
angle.  So

    f_x = s . e(psi),   f_y = s . n(psi),   rate = phi',
    tilt = atan2(f_x, f_y)                  (= psi exactly at rest: the static reading)

(:func:`tilt_from_specific_force`).  The three sensor points are: sensor 1 on rod 1 at O' (the
clamp of the beam, arc length 0; its section angle is the root angle ``th1``), sensor 2 at A2,
sensor 3 at the tip (:attr:`~flexarm.plant.LinearisedArm.sensor_positions`).

Linearised about the static state (zero velocity) with the test arm's own model
``M dq'' + C dq' + K dq = B u + B_force f``, every term of first order is kept and nothing is
differenced:

    d a     = J dq''  (J = dr/dq at the static state: the velocity terms are of second order),
    dq''    = M^-1 (-K dq - C dq' + B u + B_force f),
    d f_x   = e . d a + g cos(psi0) dphi,     d f_y = n . d a - g sin(psi0) dphi,
    d rate  = t . dq'                          (t the section's tilt row, ``dphi = t . dq``),

the ``g`` terms being gravity seen from the turning frame.  These are linear outputs
``y = C x + D [u, f]`` of the state ``x = [dq, dq']`` with a feedthrough of the input and the
force (the acceleration responds at once to a torque).  To first order the accelerometer tilt is
``dphi + d a_x / g`` (``a_x`` the horizontal acceleration), whatever the misalignment: the
acceleration error of a static inclinometer; on the paper's arm the first mode's tip
acceleration is ``omega1^2`` times its displacement, about 0.6 g at a 5 deg swing.

With a cylinder drive or a rocking chassis (:func:`flexarm.plant.drive.drive_test_arm`) the
coordinates are ``(q, phi_c, s)``: the beam's (rod 1's angle absolute), the chassis angle about O
and the nut travel.  The chassis turns about O, which stays put, and the nut acts on rod 1 through
the cylinder's axial spring, so neither moves a sensor point nor turns its frame: ``J`` and the
tilt rows have zero columns on them, and they enter the rows above through ``M^-1 (K, C, B)`` of
the drive arm only (docs/sensors.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .build import FORMULATIONS
from .linearised import LinearisedArm

__all__ = ["InertialOutputs", "inertial_outputs", "tilt_from_specific_force", "INERTIAL_OUTPUTS"]

#: Row order of :attr:`InertialOutputs.C`: per sensor (1, 2, 3) the specific force along its
#: ``x`` and ``y`` axes [m/s^2] and the angular rate [rad/s].
INERTIAL_OUTPUTS = tuple(f"{name}{i}" for i in (1, 2, 3) for name in ("fx", "fy", "rate"))


@dataclass(frozen=True, eq=False)
class InertialOutputs:
    """Specific force and angular rate at the three sensor points as linear outputs of the test arm.

    Attributes
    ----------
    C : numpy.ndarray
        ``(9, 2n)`` on ``x = [dq, dq']``; rows :data:`INERTIAL_OUTPUTS` (deviations from the static
        state) [m/s^2, rad/s].
    D : numpy.ndarray
        ``(9, 2)`` feedthrough of ``[u, f]`` (torque increment [N m], impact force [N]).
    static_force : numpy.ndarray
        ``(3, 2)`` specific force ``(f_x, f_y)`` at rest [m/s^2]: ``g (sin psi0, cos psi0)``.
    frame_angles : numpy.ndarray
        ``(3,)`` static absolute angle ``psi0 = phi0 + mu`` of each sensor's ``x`` axis [rad].
    positions : numpy.ndarray
        ``(3, 2)`` static positions of the sensor points relative to O [m].
    misalignment : numpy.ndarray
        ``(3,)`` mounting misalignment ``mu`` [rad].
    acceleration_rows : numpy.ndarray or None
        ``(9, n)`` the rows' dependence on the coordinates' accelerations ``dq''`` (``e . J``,
        ``n . J``, 0 for the rates), and
    kinematic_rows : numpy.ndarray or None
        ``(9, 2n)`` the rest (gravity turned with the frame, the rates): ``C = kinematic_rows +
        acceleration_rows Aq``, ``D = acceleration_rows Bq`` with ``dq'' = Aq x + Bq [u, f]`` the
        arm's own dynamics; a reduced model puts its own ``dq''`` in their place
        (:func:`flexarm.controllers.lqg_model.with_sensors`).  None where not known.
    """

    C: np.ndarray
    D: np.ndarray
    static_force: np.ndarray
    frame_angles: np.ndarray
    positions: np.ndarray
    misalignment: np.ndarray
    acceleration_rows: np.ndarray | None = None
    kinematic_rows: np.ndarray | None = None


def tilt_from_specific_force(fx, fy):
    """The static inclinometer's angle ``atan2(f_x, f_y)`` [rad] from its frame's specific force."""
    return np.arctan2(fx, fy)


def inertial_outputs(test_arm: LinearisedArm, misalignment=0.0) -> InertialOutputs:
    """The accelerometer and gyro outputs of the three sensors (module text).

    Parameters
    ----------
    test_arm : LinearisedArm
    misalignment : float or array_like
        Mounting misalignment of each sensor's frame from the local tangent [rad] (one value for
        all three, or three).

    Returns
    -------
    InertialOutputs
    """
    lin = test_arm.linear
    n = lin.n
    mu = np.broadcast_to(np.asarray(misalignment, dtype=float), (3,)).copy()
    s_points = [0.0, *test_arm.sensor_positions]
    dl = test_arm.drive
    n0 = n - (0 if dl is None else int(dl.i_chassis is not None) + int(dl.i_nut is not None))
    disc = FORMULATIONS[test_arm.formulation](test_arm.arm, test_arm.mesh)
    q0 = np.asarray(test_arm.static_q, dtype=float)[:n0]      # the beam's coordinates come first
    if disc.n != n0:
        raise ConfigError("test_arm.linear.coordinates", n,
                          f"the beam's {disc.n} coordinates plus the chassis angle and the nut travel (those present)")
    Jb = disc.jacobian(q0, s_points)                          # (3, 2, n0) world frame
    J = np.zeros((3, 2, n))                                   # the chassis angle and the nut travel
    J[:, :, :Jb.shape[2]] = Jb                                # move no sensor point (module text)
    tilt_rows = lin.C_out[:3]                                 # dphi = t . dq per sensor
    # dq'' = Aq x + Bq [u, f]
    Minv = np.linalg.inv(lin.M)
    Aq = np.hstack([-Minv @ lin.K, -Minv @ lin.C])            # (n, 2n)
    Bq = np.column_stack([Minv @ lin.B, Minv @ test_arm.B_force])
    g = test_arm.arm.gravity
    psi0 = np.asarray(test_arm.static_angles, dtype=float) + mu
    C = np.zeros((9, 2 * n))
    D = np.zeros((9, 2))
    Ca = np.zeros((9, n))                                     # d rows / d dq''
    C0 = np.zeros((9, 2 * n))                                 # the rest: gravity turned, the rates
    for i in range(3):
        e = np.array([np.cos(psi0[i]), np.sin(psi0[i])])
        nrm = np.array([-np.sin(psi0[i]), np.cos(psi0[i])])
        Ja = J[i]                                             # (2, n): d a = Ja dq''
        tilt = np.concatenate([tilt_rows[i], np.zeros(n)])
        C[3 * i] = e @ Ja @ Aq + g * np.cos(psi0[i]) * tilt
        C[3 * i + 1] = nrm @ Ja @ Aq - g * np.sin(psi0[i]) * tilt
        C[3 * i + 2, n:] = tilt_rows[i]
        D[3 * i] = e @ Ja @ Bq
        D[3 * i + 1] = nrm @ Ja @ Bq
        Ca[3 * i], Ca[3 * i + 1] = e @ Ja, nrm @ Ja
        C0[3 * i] = g * np.cos(psi0[i]) * tilt
        C0[3 * i + 1] = -g * np.sin(psi0[i]) * tilt
        C0[3 * i + 2, n:] = tilt_rows[i]
    static_force = g * np.column_stack([np.sin(psi0), np.cos(psi0)])
    positions = disc.position(q0, s_points)
    for a in (C, D, static_force, psi0, positions, mu, Ca, C0):
        a.setflags(write=False)
    return InertialOutputs(C, D, static_force, psi0, positions, mu, Ca, C0)
