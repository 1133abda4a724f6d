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

Plain Python (numba-compatible): :mod:`flexarm.sim._kernel` compiles it with the loop, the
reference loop calls it as it is.  ``par`` (:data:`PAR`): ``F_i0, F_s, kappa, s_lo, s_hi, b, h, i_force, i_travel, i_speed, locked, v0``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["drive_step", "PAR", "LOG"]

PAR = ("F_i0", "F_s", "kappa", "s_lo", "s_hi", "b", "h", "i_force", "i_travel", "i_speed", "locked", "v0",
       "hydraulic", "F_p", "deadband")
LOG = ("duty", "friction", "current_pu", "stuck")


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
        drop = 1.0 - F / F_p if d >= 0.0 else 1.0 + F / F_p
        factor = np.sqrt(drop) if drop > 0.0 else 0.0
        d = (x if d >= 0.0 else -x) * factor
    a = h * f
    for j in range(z.shape[0]):
        a += g[j] * z[j]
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
    s = s_row[i_travel]
    if (s >= s_hi and v_next > 0.0) or (s <= s_lo and v_next < 0.0):
        up = -a / b
        w = F_i0 * (up - d) + F_s
        stuck = 1.0
    log_row[0] = u if u < 1.0 and u > -1.0 else (1.0 if u >= 1.0 else -1.0)
    log_row[1] = 0.0 if hydraulic else w
    log_row[2] = factor if hydraulic else d - s_row[i_speed] / v0
    log_row[3] = stuck
    return up
