"""The luffing cylinder and the rocking chassis on the Exudyn arm: a force element with its own coordinates.

The same physics as the linear test arm's (:mod:`flexarm.plant.drive`, :class:`~flexarm.arm.DriveSpec`),
with the geometry exact:

- the chassis angle ``psi`` about O (when the chassis is not rigid): ``J psi'' + c psi' + k psi``
  equals minus the deviation of the drive's torque on rod 1 from the holding torque (the drive
  pushes rod 1 and the chassis apart; the hinge O stays put);
- the cylinder is a strut from the chassis ``anchor`` (turned with the chassis) to the pin on rod 1
  at ``attach`` from O; its pin-to-pin length ``L`` and moment arm ``r = dL/dth`` are the spec's
  (:meth:`~flexarm.arm.DriveSpec.length`, :meth:`~flexarm.arm.DriveSpec.moment_arm`) at the elevation
  of rod 1 relative to the chassis ``th1 - psi``, at every Newton iteration;
- the nut travel ``s`` (unless the nut is locked): the nut's inertia ``m`` and its motor line's
  damping (:attr:`~flexarm.arm.DriveSpec.nut_mass`, :attr:`~flexarm.arm.DriveSpec.nut_damping`), driven by
  ``F_i0 u_p`` (``u_p`` the plant input of :func:`flexarm.plant.drive_step.drive_step`, held over the
  sample), against the axial force's deviation;
- the axial force (compression > 0) ``F = F_s + k_a (s - (L - L_s)) + c_a (s' - L')``, ``k_a`` the
  series stiffness at the static length (mounts, and the oil column for a hydraulic cylinder), on
  rod 1 as the torque ``F r`` and on the chassis as ``-(F r - tau_s)``.

The element is an ``ObjectGenericODE2`` over rod 1's node and a ``NodeGenericODE2`` holding
``(psi, s)`` (those present): the nut's and the chassis' own mass, damping and stiffness as its
constant matrices, the strut as its force user function with its exact Jacobian (for Newton).
``F_s = tau_s / r`` is set after the static sag (solved with rod 1 held and the strut unloaded), so
that the run starts at rest with the nut at ``s = 0``.  With the torque source and a rocking
chassis the same element carries only the chassis (the torque's reaction, and with the motor
locked ``arm.cylinder`` between rod 1 and the chassis).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["DriveElement", "needs_drive_element"]


def needs_drive_element(arm) -> bool:
    """True when the Exudyn arm carries a cylinder or a rocking chassis."""
    return arm.drive.is_cylinder or not arm.chassis.rigid


class DriveElement:
    """The strut, the nut and the chassis of one :class:`~flexarm.plant.exudyn.model.ArmSystem` (module text).

    Parameters
    ----------
    system : ArmSystem
        Under construction: its ``mbs``, ``n_rod``, ``arm`` and ``root`` are set.
    nut_locked : bool
        Hold the nut (the motor-locked arm).
    """

    def __init__(self, system, nut_locked: bool):
        from exudyn import itemInterface as ei

        exu = system.exu
        arm = system.arm
        self.system = system
        self.spec = d = arm.drive
        self.chassis = ch = arm.chassis
        self.cylinder = d.is_cylinder
        self.has_psi = not ch.rigid
        self.has_nut = d.is_cylinder and not nut_locked
        self.torque_locked = (not d.is_cylinder) and nut_locked
        th0, lr = arm.elevation, arm.root.length
        self.th0, self.lr = th0, lr
        if self.cylinder:
            self.L_s = d.length(th0, lr)
            self.r_s = d.moment_arm(th0, lr)
            self.k_a = d.series_stiffness(self.L_s)
            self.c_a = d.axial_damping
            self.F_i0 = d.command_force
        else:
            self.L_s = self.r_s = self.k_a = self.c_a = self.F_i0 = 0.0
        self.F_s = 0.0                       # set after the static sag
        self.tau_s = 0.0
        self.command = 0.0                   # u_p (cylinder) or the torque increment (torque source), held
        n = int(self.has_psi) + int(self.has_nut)
        self.i_psi = 3 if self.has_psi else None
        self.i_s = 3 + int(self.has_psi) if self.has_nut else None
        size = 3 + n
        M, C, K = np.zeros((size, size)), np.zeros((size, size)), np.zeros((size, size))
        if self.has_psi:
            M[3, 3], C[3, 3], K[3, 3] = ch.inertia, ch.damping, ch.stiffness
        if self.has_nut:
            i = self.i_s
            M[i, i], C[i, i] = d.nut_mass, d.nut_damping
        mbs = system.mbs
        self.node = None if n == 0 else mbs.AddNode(ei.NodeGenericODE2(
            referenceCoordinates=[0.0] * n, initialCoordinates=[0.0] * n, initialCoordinates_t=[0.0] * n,
            numberOfODE2Coordinates=n))
        self.object = mbs.AddObject(ei.ObjectGenericODE2(
            nodeNumbers=[system.n_rod] + ([] if self.node is None else [self.node]), massMatrix=exu.MatrixContainer(M),
            dampingMatrix=exu.MatrixContainer(C), stiffnessMatrix=exu.MatrixContainer(K),
            forceUserFunction=self._force, jacobianUserFunction=self._jacobian))
        self.size = size

    # ------------------------------------------------------------------ the strut
    def strut(self, dth: float, psi: float, dth_t: float, psi_t: float, s: float, s_t: float):
        """Axial force ``F`` [N], moment arm ``r`` [m], pin-to-pin length ``L`` [m] and its rate [m/s]
        at rod 1 ``dth`` [rad] from ``theta0``, the chassis at ``psi`` [rad], the nut at ``s`` [m]."""
        ang = self.th0 + dth - psi
        L = self.spec.length(ang, self.lr)
        r = self.spec.moment_arm(ang, self.lr)
        L_t = r * (dth_t - psi_t)
        F = self.F_s + self.k_a * (s - (L - self.L_s)) + self.c_a * (s_t - L_t)
        return F, r, L, L_t

    def _force(self, mbs, t, itemNumber, q, q_t):
        dth, dth_t = q[2], q_t[2]
        psi = q[3] if self.has_psi else 0.0
        psi_t = q_t[3] if self.has_psi else 0.0
        out = [0.0] * len(q)
        if self.cylinder:
            s = q[self.i_s] if self.has_nut else 0.0
            s_t = q_t[self.i_s] if self.has_nut else 0.0
            F, r, _, _ = self.strut(dth, psi, dth_t, psi_t, s, s_t)
            tau = F * r                        # on rod 1
            out[2] = tau
            if self.has_nut:
                out[self.i_s] = self.F_i0 * self.command - (F - self.F_s)
            if self.has_psi:
                out[3] = -(tau - self.tau_s)
        else:                                  # the torque source (its torque is the system's load on rod 1)
            tau_dev = self.command
            if self.torque_locked:
                cyl = self.system.arm.cylinder
                tau_dev = -cyl.stiffness * (dth - psi) - cyl.damping * (dth_t - psi_t)
                out[2] = tau_dev
            out[3] = -tau_dev
        return out

    def _jacobian(self, mbs, t, itemNumber, q, q_t, f_q, f_v):
        """``-(d force / d q) f_q - (d force / d q') f_v``: Exudyn's left-hand side's Jacobian of the user force."""
        n = self.size
        dq = np.zeros((n, n))                 # d out / d q
        dv = np.zeros((n, n))                 # d out / d q'
        i_th, i_psi, i_s = 2, self.i_psi, self.i_s
        dth, dth_t = q[2], q_t[2]
        psi = q[3] if self.has_psi else 0.0
        psi_t = q_t[3] if self.has_psi else 0.0
        if self.cylinder:
            s = q[i_s] if self.has_nut else 0.0
            s_t = q_t[i_s] if self.has_nut else 0.0
            F, r, _, _ = self.strut(dth, psi, dth_t, psi_t, s, s_t)
            r2 = self.spec.moment_arm_slope(self.th0 + dth - psi, self.lr)
            w = dth_t - psi_t
            # dF and d ang per coordinate (rod, chassis, nut)
            gq = {i_th: (-self.k_a * r - self.c_a * r2 * w, 1.0)}
            gv = {i_th: -self.c_a * r}
            if self.has_psi:
                gq[i_psi] = (self.k_a * r + self.c_a * r2 * w, -1.0)
                gv[i_psi] = self.c_a * r
            if self.has_nut:
                gq[i_s] = (self.k_a, 0.0)
                gv[i_s] = self.c_a
            for j, (dF, dang) in gq.items():
                dtau = r * dF + F * r2 * dang
                dq[i_th, j] = dtau
                if self.has_nut:
                    dq[i_s, j] = -dF
                if self.has_psi:
                    dq[i_psi, j] = -dtau
            for j, dF in gv.items():
                dv[i_th, j] = r * dF
                if self.has_nut:
                    dv[i_s, j] = -dF
                if self.has_psi:
                    dv[i_psi, j] = -r * dF
        elif self.torque_locked:
            cyl = self.system.arm.cylinder
            for j, sign in ((i_th, 1.0), (i_psi, -1.0)):
                dq[i_th, j], dv[i_th, j] = -cyl.stiffness * sign, -cyl.damping * sign
                dq[i_psi, j], dv[i_psi, j] = cyl.stiffness * sign, cyl.damping * sign
        return -(dq * f_q + dv * f_v)

    # ------------------------------------------------------------------ statics and reading
    def set_static(self, holding_torque: float) -> None:
        """After the static sag: the strut carries ``tau_s`` (``F_s = tau_s / r``)."""
        self.tau_s = float(holding_torque)
        self.F_s = self.tau_s / self.r_s if self.cylinder else 0.0

    @property
    def torque_load(self) -> bool:
        """True when rod 1's torque is the system's torque load (the torque source), False for a cylinder."""
        return not self.cylinder

    def read(self) -> tuple[float, float, float, float, float, float]:
        """``(dF, s, s', psi, L', tau - tau_s)``: the axial force's deviation [N], the nut travel [m] and
        speed [m/s], the chassis angle [rad], the cylinder's speed [m/s] and the drive's torque on rod 1
        minus the holding torque [N m] (the torque source: NaN, or with the motor locked ``arm.cylinder``'s
        torque between rod 1 and the chassis), current state."""
        mbs = self.system.mbs
        sd = mbs.systemData
        q, q_t = sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t()
        i_rod = mbs.GetNodeODE2Index(self.system.n_rod) + 2
        i0 = mbs.GetNodeODE2Index(self.node) if self.node is not None else -1
        dth, dth_t = float(q[i_rod]), float(q_t[i_rod])
        psi = float(q[i0]) if self.has_psi else 0.0
        psi_t = float(q_t[i0]) if self.has_psi else 0.0
        if not self.cylinder:
            if not self.torque_locked:
                return 0.0, 0.0, 0.0, psi, 0.0, math.nan
            cyl = self.system.arm.cylinder
            return 0.0, 0.0, 0.0, psi, 0.0, -cyl.stiffness * (dth - psi) - cyl.damping * (dth_t - psi_t)
        j = i0 + int(self.has_psi)
        s = float(q[j]) if self.has_nut else 0.0
        s_t = float(q_t[j]) if self.has_nut else 0.0
        F, r, _, L_t = self.strut(dth, psi, dth_t, psi_t, s, s_t)
        return F - self.F_s, s, s_t, psi, L_t, F * r - self.tau_s

    def prediction(self, dF: float, s_t: float, dt: float) -> tuple[float, float]:
        """``(a, b)`` of the nut's speed one sample ``dt`` [s] ahead, ``v = a + b u_p``: the nut's own
        equation with the axial force's spring part held over the sample (what
        :func:`~flexarm.plant.drive_step.drive_step` needs for the screw's friction and the stroke ends)."""
        d = self.spec
        m, c = d.nut_mass, d.nut_damping + self.c_a
        e = math.exp(-c * dt / m)
        held = dF - self.c_a * s_t                  # the part of dF that does not follow the nut's speed
        return s_t * e - (1.0 - e) * held / c, (1.0 - e) * self.F_i0 / c

    def force_prediction(self, dF: float, s_t: float, L_t: float, a: float, b: float, dt: float) -> tuple[float, float]:
        """``(a_F, b_F)`` of the axial force's deviation one sample ``dt`` [s] ahead, ``dF = a_F + b_F u_p``,
        given the nut speed's prediction ``a + b u_p`` (:meth:`prediction`): the nut's travel at the
        mean of its two speeds, the cylinder's length at its present speed ``L_t`` [m/s] (what the
        step's backlash needs to know when a flank would pull)."""
        k, c = self.k_a, self.c_a
        return (dF + k * dt * (0.5 * (s_t + a) - L_t) + c * (a - s_t), b * (0.5 * k * dt + c))
