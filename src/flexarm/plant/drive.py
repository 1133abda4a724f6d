"""The luffing drive and the rocking chassis on the test arm: the linear part of their physics.

The arm's :class:`~flexarm.arm.DriveSpec` and :class:`~flexarm.arm.ChassisSpec` add coordinates
to the torque-driven test arm (:func:`drive_test_arm`):

- the chassis angle ``phi`` about O (when the chassis is not rigid): ``J phi'' + c phi' + k phi``
  equals minus the drive's torque on rod 1 (the drive pushes rod 1 and the chassis apart);
- the cylinder's nut travel ``s`` (electric cylinder, unless the nut is locked): the rotor, gear
  and screw inertia reflected to the nut ``m = J (2 pi / lead)^2``, the motor's torque-speed line
  ``F_i = F_i0 (d - s' / v0)`` (``F_i0 = stall_force / efficiency``, ``v0`` the no-load speed), and
  the axial spring ``dF = k_a (s - r dth) + c_a (s' - r dth')`` between the nut and the cylinder's
  pin-to-pin length, ``dth = dth1 - phi`` the elevation of rod 1 relative to the chassis and
  ``r = dL/dth`` the moment arm.  The torque on rod 1 is ``r dF + F_s r' dth`` (``F_s`` the static
  thrust, ``r' = d^2L/dth^2``: the moment arm turns with the rod).
- a hydraulic cylinder is the same nut (:class:`~flexarm.arm.DriveSpec`): the displaced oil volume
  over the piston area, driven by the valve's flow, damped by the leakage, lagged by the valve; the
  oil column is a spring in series with the mounts, evaluated at the static piston position.

The input ``u`` of the resulting linear model is the duty, relative to the duty that would hold
the arm without screw friction; the loop's drive step (:mod:`flexarm.plant.drive_step`) adds the
screw's Coulomb friction (self-locking), the duty limit, the backlash (a dead zone between the
motor's nut and the axial spring, with its own state), the valve's deadband and per-direction flow
law (unequal piston areas) and the stroke ends per sample, and feeds the model
``u = d + (w - F_s) / F_i0`` (``w`` the friction and end-stop force on the nut).  With
the nut locked (``s = 0``) the cylinder is a spring ``k_a r^2 - F_s r'`` and damper ``c_a r^2``
about O, between rod 1 and the chassis: the motor-locked test arm, ``u`` an extra torque.

The design side (:func:`drive_design_model`) linearises the same drive for the equivalent model:
a stiff screw (the nut follows the rod), so that the drive is a torque ``r F0 d`` with the viscous
damping ``r^2 F0 / v0`` of its speed-load line (``F0`` the stall force), the reflected inertia
``m r^2`` and the geometric stiffness ``-F_s r'`` at O; its input is the duty.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError
from ..linear import LinearModel
from .linearised import DRIVE_ROOT

__all__ = ["DriveLinearisation", "drive_test_arm", "drive_design_model", "DRIVE_SIGNALS", "needs_drive_plant",
           "static_thrust", "torque_per_command"]

#: The drive's signals the loop logs after the torque, rows of :attr:`DriveLinearisation.rows`:
#: the deviation of the axial force [N], of the nut travel [m], the nut speed [m/s], the
#: chassis angle [rad] and the cylinder speed (pin to pin) [m/s].
DRIVE_SIGNALS = ("drive_force", "nut_travel", "nut_speed", "chassis_angle", "cylinder_speed")


def needs_drive_plant(arm: ArmSpec) -> bool:
    """True when the arm's test arm is not today's (a cylinder drive or a chassis that rocks)."""
    return arm.drive.is_cylinder or not arm.chassis.rigid


def torque_per_command(arm: ArmSpec) -> float:
    """The torque at O [N m] of one unit of the controllers' command: 1 for the torque source, the
    stall torque ``force_limit |r|`` for a cylinder (its duty or opening; ``r`` at the elevation)."""
    d = arm.drive
    if not d.is_cylinder:
        return 1.0
    return d.force_limit * abs(d.moment_arm(arm.elevation, arm.root.length))


def static_thrust(arm: ArmSpec, holding_torque: float) -> float:
    """The cylinder's static thrust ``F_s = tau_s / r`` [N] (compression > 0)."""
    return holding_torque / arm.drive.moment_arm(arm.elevation, arm.root.length)


@dataclass(frozen=True, eq=False)
class DriveLinearisation:
    """How the drive and the chassis sit in an augmented test arm.

    Attributes
    ----------
    kind : str
        ``"torque"`` (the torque source, reacting on the chassis), ``"electric_cylinder"`` (the
        nut is a coordinate) or ``"locked"`` (a cylinder with its nut held).
    moment_arm, moment_arm_slope : float
        ``r`` [m] and ``r'`` [m/rad] at the static state (0 for the torque source).
    static_force : float
        ``F_s`` [N].
    static_length : float
        Pin-to-pin length at rest [m].
    i_chassis, i_nut : int or None
        Indices of ``phi`` and ``s`` in the coordinates (None: absent).
    rows : numpy.ndarray
        ``(len(DRIVE_SIGNALS), 2n)`` signal rows on ``x = [dq, dq']``.
    torque_row : numpy.ndarray
        ``(2n,)`` the drive's torque on rod 1 minus the holding torque [N m] (plus ``u`` for the
        torque source and the locked cylinder: see ``torque_feedthrough``).
    torque_feedthrough : float
        The torque row's coefficient of ``u``.
    motor_stall_force : float
        ``F_i0`` [N] (cylinders).
    """

    kind: str
    moment_arm: float
    moment_arm_slope: float
    static_force: float
    static_length: float
    i_chassis: int | None
    i_nut: int | None
    rows: np.ndarray
    torque_row: np.ndarray
    torque_feedthrough: float
    motor_stall_force: float


def drive_test_arm(base, nut_locked: bool = False):
    """The test arm ``base`` (torque-driven, :class:`~flexarm.plant.LinearisedArm`) with the arm's
    drive and chassis (module text).

    Parameters
    ----------
    base : LinearisedArm
        Built with ``root = "torque"``.
    nut_locked : bool
        Hold the cylinder's nut (the motor-locked arm; root ``"locked"``).  For the torque source
        it adds ``arm.cylinder`` between rod 1 and the chassis.

    Returns
    -------
    LinearisedArm
        Root ``"drive"`` (an electric cylinder driven by its duty), ``"locked"`` or ``"torque"``;
        coordinates ``(q, phi, s)`` (those present), ``drive`` its :class:`DriveLinearisation`.
    """
    if base.root != "torque":
        raise ConfigError("base.root", base.root, 'a torque-driven test arm ("torque")')
    arm: ArmSpec = base.arm
    drive, chassis = arm.drive, arm.chassis
    lin = base.linear
    n0 = lin.n
    has_phi = not chassis.rigid
    has_nut = drive.is_cylinder and not nut_locked
    n = n0 + int(has_phi) + int(has_nut)
    i_phi = n0 if has_phi else None
    i_s = (n0 + int(has_phi)) if has_nut else None
    M = np.zeros((n, n))
    C = np.zeros((n, n))
    K = np.zeros((n, n))
    M[:n0, :n0], C[:n0, :n0], K[:n0, :n0] = lin.M, lin.C, lin.K
    e = np.zeros(n)                       # dth = e^T q: rod 1 relative to the chassis
    e[0] = 1.0
    if has_phi:
        e[i_phi] = -1.0
        M[i_phi, i_phi] = chassis.inertia
        C[i_phi, i_phi] = chassis.damping
        K[i_phi, i_phi] = chassis.stiffness
    B = np.zeros(n)
    nx = 2 * n
    rows = np.zeros((len(DRIVE_SIGNALS), nx))
    torque_row = np.zeros(nx)
    if has_phi:
        rows[3, i_phi] = 1.0
    r = r2 = F_s = L_s = 0.0
    F_i0 = 0.0
    feed = 0.0
    if drive.is_cylinder:
        L_s = drive.length(arm.elevation, arm.root.length)
        r = drive.moment_arm(arm.elevation, arm.root.length)
        r2 = drive.moment_arm_slope(arm.elevation, arm.root.length)
        F_s = base.holding_torque / r
        ka, ca = drive.series_stiffness(L_s), drive.axial_damping
        F_i0 = drive.command_force
        EE = np.outer(e, e)
        K += (ka * r * r - F_s * r2) * EE
        C += ca * r * r * EE
        rows[4, n:] = r * e               # cylinder speed r dth'
        if has_nut:
            es = np.zeros(n)
            es[i_s] = 1.0
            M[i_s, i_s] = drive.nut_mass
            K[i_s, i_s] += ka
            C[i_s, i_s] += ca + drive.nut_damping
            K += -ka * r * (np.outer(e, es) + np.outer(es, e))
            C += -ca * r * (np.outer(e, es) + np.outer(es, e))
            B[i_s] = F_i0
            rows[0, :n] = ka * (es - r * e)
            rows[0, n:] = ca * (es - r * e)
            rows[1, i_s] = 1.0
            rows[2, n + i_s] = 1.0
            # torque on rod 1: r dF + F_s r' dth
            torque_row[:n] = r * rows[0, :n] + F_s * r2 * e
            torque_row[n:] = r * rows[0, n:]
        else:
            B[:] = e                      # an extra torque between rod 1 and the chassis
            rows[0, :n] = -ka * r * e
            rows[0, n:] = -ca * r * e
            torque_row[:n] = -(ka * r * r - F_s * r2) * e
            torque_row[n:] = -ca * r * r * e
            feed = 1.0
    else:
        B[:] = e
        feed = 1.0
        if nut_locked:
            cyl = arm.cylinder
            K += cyl.stiffness * np.outer(e, e)
            C += cyl.damping * np.outer(e, e)
            torque_row[:n] = -cyl.stiffness * e
            torque_row[n:] = -cyl.damping * e
    kind = "locked" if (drive.is_cylinder and nut_locked) else drive.type
    root = DRIVE_ROOT if has_nut else ("locked" if nut_locked else "torque")
    coords = tuple(lin.coordinates) + (("phi [rad]",) if has_phi else ()) + (("s [m]",) if has_nut else ())
    C_out = np.zeros((lin.C_out.shape[0], n))
    C_out[:, :n0] = lin.C_out
    B_force = np.zeros(n)
    B_force[:n0] = base.B_force
    static_q = np.zeros(n)
    static_q[:n0] = base.static_q
    for a in (M, C, K, B, C_out, B_force, static_q, rows, torque_row):
        a.setflags(write=False)
    unit = ("u [opening]" if drive.hydraulic else "u [duty]") if has_nut else "u [N m]"
    linear = LinearModel(M, C, K, B, C_out, coordinates=coords, outputs=lin.outputs, input=unit)
    dl = DriveLinearisation(kind, float(r), float(r2), float(F_s), float(L_s), i_phi, i_s, rows, torque_row,
                            feed, float(F_i0))
    return replace(base, root=root, linear=linear, B_force=B_force, static_q=static_q, drive=dl)


def drive_design_model(linear: LinearModel, arm: ArmSpec, holding_torque: float) -> LinearModel:
    """The design model ``linear`` (input: torque at O on coordinate 0) driven by the arm's
    electric cylinder instead: input the duty (module text); ``linear`` itself for the torque.

    Parameters
    ----------
    linear : LinearModel
        The equivalent model about its static state, ``B = e1``.
    arm : ArmSpec
    holding_torque : float
        The design model's static torque at O [N m].
    """
    drive = arm.drive
    if not drive.is_cylinder:
        return linear
    th, lr = arm.elevation, arm.root.length
    r, r2 = drive.moment_arm(th, lr), drive.moment_arm_slope(th, lr)
    F_s = holding_torque / r
    M, C, K = (np.array(a, dtype=float) for a in (linear.M, linear.C, linear.K))
    force = drive.command_force / (1.0 + drive.nut_friction)   # the thrust per unit command, raising
    M[0, 0] += drive.nut_mass * r * r
    C[0, 0] += force / drive.speed * r * r
    K[0, 0] += -F_s * r2
    B = np.asarray(linear.B, dtype=float) * force * r
    if not math.isfinite(float(np.sum(B))):
        raise ConfigError("drive", drive.type, "a finite linearisation")
    return LinearModel(M, C, K, B, np.array(linear.C_out), coordinates=linear.coordinates, outputs=linear.outputs,
                       input="u [opening]" if drive.hydraulic else "u [duty]")
