"""The electric cylinder's nonlinear step: called once per sample by the loop (compiled with it, numba).

Per sample ``k`` the loop gives the controller's command ``u``, the plant's kernel state ``z``,
the impact force ``f`` and the signals ``S[k]`` (:data:`flexarm.plant.drive.DRIVE_SIGNALS` among
them); :func:`drive_step` returns the input of the linear drive plant
(:func:`flexarm.plant.drive.drive_test_arm`) held over the sample:

1. the duty ``d = clip(u, -1, 1)``;
2. the screw's Coulomb friction, capacity ``kappa |F|`` (``F = F_s + dF`` the axial load,
   ``kappa = 1/efficiency - 1``), discretised exactly: ``w`` is the force that stops the nut at the
   next sample (``v[k+1] = a + b u_plant`` is linear in it), clipped to the capacity (sticking when
   it is within, sliding with the full friction against the motion otherwise); with
   ``kappa >= 1`` the load alone cannot move the nut (self-locking);
3. the stroke ends: at an end, a motion outward is stopped (an end-stop force, unlimited);
4. with the motor locked (``locked = 1``) the nut is held whatever the load.

``u_plant = d + (w - F_s) / F_i0``.  Logged per sample: the duty, ``w`` [N], the motor current
per unit of stall current ``d - v / v0`` and 1.0 when the nut sticks or stops.

A hydraulic cylinder (``hydraulic = 1``): the opening ``x = clip(u, -1, 1)`` through the valve's
deadband (``|x| <= deadband`` is closed, the rest rescaled to [0, 1]), times the flow's pressure
factor ``sqrt(max(0, 1 - sign(x) F / F_p))`` (``F_p = (p_s - p_t) A``: no flow into a chamber at
the supply pressure); no friction, ``w = F_s`` (the valve holds the static pressure at null, its
leakage is the nut's damping about it).  Logged: the opening, 0, the pressure factor, the stops.

With unequal piston areas the pressure factor is per direction: ``F_p`` (the push limit)
extending, ``F_pr`` (the pull limit) retracting, and a retracting opening is scaled by
``v_ratio`` (:attr:`flexarm.arm.DriveSpec.retract_speed_ratio`); the symmetric cylinder has
``F_pr = F_p``, ``v_ratio = 1``.

**Backlash** (electric cylinder, ``backlash > 0``): a play of width ``bl`` between the motor's nut
``p`` (the reflected rotor mass ``m``) and the axial spring's end, which is the linear plant's nut
coordinate ``s``.  The gap ``o = s - p`` is 0 on the pushing flank, ``bl`` on the pulling one.  In
contact the step is the one above, and the motor is the plant's nut; when the next sample's axial
force ``F_s + dF[k+1]`` (affine in the plant input, the row ``g_F``) would pull on the pushing
flank (or push on the pulling one), the flanks part: the motor keeps its speed and runs unloaded
on its own line ``m p'' = F_i0 (d - p' / v0)`` (discretised exactly, its state ``p, p'`` kept in
``par``'s last slots), no friction (no load); and the spring's end follows the rod force-free
(the plant input that makes ``F_s + dF[k+1] = 0``).  When the motor reaches a flank again
(``o <= 0`` or ``o >= bl``) it takes the spring's end with its momentum (the plant's nut gets the
motor's speed over that sample, unless that would make the flank pull: then the contact starts
unloaded) and the contact step resumes.  Logged: the gap ``o`` [m].

Plain Python (numba-compatible): :mod:`flexarm.sim._kernel` compiles it with the loop, the
reference loop calls it as it is.  ``par``: :data:`PAR` (the last :data:`STATE` slots are the
step's state, written by it); ``g``: the next sample's nut speed row, then the axial force row
(each of the kernel state's length).
"""

from __future__ import annotations

import numpy as np

__all__ = ["drive_step", "step_parameters", "PAR", "LOG", "STATE"]

PAR = ("F_i0", "F_s", "kappa", "s_lo", "s_hi", "b", "h", "i_force", "i_travel", "i_speed", "locked", "v0",
       "hydraulic", "F_p", "deadband", "F_pr", "v_ratio", "backlash", "tau", "dt", "b_F", "h_F",
       "gap", "free", "motor_pos", "motor_speed")
#: The slots of :data:`PAR` that hold the step's state (the backlash): written by the step.
STATE = ("gap", "free", "motor_pos", "motor_speed")
LOG = ("duty", "friction", "current_pu", "stuck", "gap")


def step_parameters(test_arm, names, Ad, Bd, Cs, V, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The step's ``par`` (:data:`PAR`, its state at rest) and ``g`` for the drive's test arm
    ``test_arm`` (root ``"drive"``) discretised as ``x[k+1] = Ad x[k] + Bd [u, f]``, signals
    ``Cs x`` named ``names``, the loop's state ``z`` with ``x = V z``, period ``dt`` [s]."""
    dl, drive = test_arm.drive, test_arm.arm.drive
    i_v, i_F = names.index("nut_speed"), names.index("drive_force")
    c_v, c_F = Cs[i_v], Cs[i_F]
    g = np.concatenate([c_v @ Ad @ V, c_F @ Ad @ V])
    b, h = float(c_v @ Bd[:, 0]), float(c_v @ Bd[:, 1])
    lo, hi = drive.stroke
    play = 0.0 if drive.hydraulic else float(drive.backlash)
    tau = drive.nut_mass * drive.speed / dl.motor_stall_force
    gap0 = 0.0 if dl.static_force >= 0.0 else play      # the flank the static thrust bears on
    par = np.array([dl.motor_stall_force, dl.static_force, drive.nut_friction, lo - dl.static_length,
                    hi - dl.static_length, b, h, i_F, names.index("nut_travel"), i_v, 0.0,
                    drive.speed, 1.0 if drive.hydraulic else 0.0, drive.force_limit, drive.deadband,
                    drive.pull_force_limit, drive.retract_speed_ratio, play, tau, float(dt),
                    float(c_F @ Bd[:, 0]), float(c_F @ Bd[:, 1]), gap0, 0.0, -gap0, 0.0])
    return par, np.ascontiguousarray(g)


def drive_step(u, z, f, s_row, par, g, log_row):
    F_i0 = par[0]
    F_s = par[1]
    kappa = par[2]
    s_lo = par[3]
    s_hi = par[4]
    b = par[5]
    h = par[6]
    i_force = int(par[7])
    i_travel = int(par[8])
    i_speed = int(par[9])
    locked = par[10] > 0.5
    v0 = par[11]
    hydraulic = par[12] > 0.5
    F_p = par[13]
    deadband = par[14]
    F_pr = par[15]
    v_ratio = par[16]
    play = par[17]
    nz = z.shape[0]
    d = u
    if d > 1.0:
        d = 1.0
    elif d < -1.0:
        d = -1.0
    if locked:
        d = 0.0
    F = F_s + s_row[i_force]
    cap = kappa * abs(F)
    factor = 1.0
    if hydraulic:
        x = abs(d)
        x = 0.0 if x <= deadband else (x - deadband) / (1.0 - deadband)
        drop = 1.0 - F / F_p if d >= 0.0 else 1.0 + F / F_pr
        factor = np.sqrt(drop) if drop > 0.0 else 0.0
        d = x * factor if d >= 0.0 else -x * factor * v_ratio
    a = h * f
    for j in range(nz):
        a += g[j] * z[j]
    backlash = play > 0.0 and not locked and not hydraulic
    free = backlash and par[23] > 0.5
    engaging = False
    parted = False
    s = s_row[i_travel]
    if free:
        o = s - par[24]
        if o <= 0.0 or o >= play:
            par[22] = 0.0 if o <= 0.0 else play
            par[23] = 0.0
            free = False
            engaging = True
    stuck = 0.0
    w = 0.0
    up = 0.0
    if engaging:
        # the motor's nut meets a flank with its own momentum: the plant's nut takes its speed
        tau = par[18]
        e = np.exp(-par[19] / tau)
        up = (v0 * d + (par[25] - v0 * d) * e - a) / b
        a_F = par[21] * f
        for j in range(nz):
            a_F += g[nz + j] * z[j]
        F_next = F_s + a_F + par[20] * up
        if (par[22] == 0.0 and F_next < 0.0) or (par[22] > 0.0 and F_next > 0.0):
            up = (-F_s - a_F) / par[20]       # a flank cannot pull: the contact starts unloaded
        w = F_i0 * (up - d) + F_s
    elif not free:
        # the nut force that makes v[k+1] = 0
        w_stop = F_i0 * (-a / b - d) + F_s
        if locked:
            w = w_stop
        elif hydraulic:
            w = F_s
        elif w_stop > cap:
            w = cap
        elif w_stop < -cap:
            w = -cap
        else:
            w = w_stop
        up = d + (w - F_s) / F_i0
        stuck = 1.0 if w == w_stop else 0.0
        v_next = a + b * up
        if (s >= s_hi and v_next > 0.0) or (s <= s_lo and v_next < 0.0):
            up = -a / b
            w = F_i0 * (up - d) + F_s
            stuck = 1.0
        if backlash:
            a_F = par[21] * f
            for j in range(nz):
                a_F += g[nz + j] * z[j]
            F_next = F_s + a_F + par[20] * up
            if (par[22] == 0.0 and F_next < 0.0) or (par[22] > 0.0 and F_next > 0.0):
                # the flanks part: the motor keeps the nut's position (less the gap) and speed
                free = True
                parted = True
                par[23] = 1.0
                par[24] = s - par[22]
                par[25] = s_row[i_speed]
    if free:
        # the spring's end follows the rod force-free; the motor runs unloaded on its line
        a_F = par[21] * f
        for j in range(nz):
            a_F += g[nz + j] * z[j]
        up = (-F_s - a_F) / par[20]
        w = 0.0
        stuck = 0.0
        tau = par[18]
        dt = par[19]
        e = np.exp(-dt / tau)
        vm = par[25]
        log_row[2] = d - vm / v0
        log_row[4] = par[22] if parted else s - par[24]
        par[24] += v0 * d * dt + (vm - v0 * d) * tau * (1.0 - e)
        par[25] = v0 * d + (vm - v0 * d) * e
    else:
        log_row[2] = factor if hydraulic else d - s_row[i_speed] / v0
        log_row[4] = par[22]
    log_row[0] = u if u < 1.0 and u > -1.0 else (1.0 if u >= 1.0 else -1.0)
    log_row[1] = 0.0 if hydraulic else w
    log_row[3] = stuck
    return up
