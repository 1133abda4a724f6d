"""The compiled per-sample loop (numba).  Internal: called by :mod:`flexarm.sim.loop` only.

One sample ``k`` (``t_k = k dt``), in this order:

1. plant signals ``s_k = Cm z_k`` (the torque row's feedthrough is added in step 5);
2. divergence check on the three tilt-angle deviations (non-finite or beyond the bound);
3. sensors: the true angles ``static + s_k[0:3]`` delayed by ``delay`` samples, plus noise,
   quantised, held for ``hold`` samples;
4. controller: ``y = meas - theta_ref - ref_dev[k]``, ``u_raw = u_ff[k] + Cc xc + Dy y``,
   ``u = clip(u_raw, +-u_lim_ctrl)``, ``xc <- Ac xc + By y + Bu (u - u_ff[k])``; then the actuator
   ``u_a = clip(u, +-u_lim_act)`` (``ref_dev``, ``u_ff``: a planned move, :mod:`flexarm.sim.tracking`;
   zeros for a constant target);
5. log, then ``z_{k+1} = Ad z_k + Bm_u u_a + Bm_f f_k`` (block-tridiagonal modal ``Ad`` or dense);
   states below 1e-200 are flushed to zero (subnormal numbers are slow).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["run_loop"]


@njit(cache=True, fastmath=False, nogil=True)
def run_loop(tridiagonal, d0, dsup, dsub, Ad, Bmu, Bmf, Cm, Dm, z0, force, n_steps,
             ctrl_on, Ac, By, Bc, Cc, Dy, xc0, u_lim_ctrl, u_lim_act,
             y_static, theta_ref, ref_dev, u_ff, noise, quant, delay, hold, div_limit,
             S, MEAS, URAW, UC, ZF):
    nz = z0.shape[0]
    ns = Cm.shape[0]
    nc = xc0.shape[0]
    z = z0.copy()
    zn = np.empty(nz)
    xc = xc0.copy()
    xcn = np.empty(nc)
    y = np.zeros(3)
    meas = np.zeros(3)
    for k in range(n_steps + 1):
        # 1. plant signals
        for i in range(ns):
            acc = 0.0
            for j in range(nz):
                acc += Cm[i, j] * z[j]
            S[k, i] = acc
        # 2. divergence
        for i in range(3):
            v = S[k, i]
            if not np.isfinite(v) or abs(v) > div_limit:
                for j in range(nz):
                    ZF[j] = z[j]
                return 1, k, i
        # 3. sensors
        if k % hold == 0:
            kd = k - delay
            if kd < 0:
                kd = 0
            for i in range(3):
                v = y_static[i] + S[kd, i] + noise[k, i]
                if quant > 0.0:
                    v = np.round(v / quant) * quant
                meas[i] = v
        for i in range(3):
            MEAS[k, i] = meas[i]
        # 4. controller and actuator
        uff = u_ff[k]
        u_raw = uff
        if ctrl_on:
            for i in range(3):
                y[i] = meas[i] - theta_ref[i] - ref_dev[k, i]
            for j in range(nc):
                u_raw += Cc[j] * xc[j]
            for i in range(3):
                u_raw += Dy[i] * y[i]
        u = u_raw
        if u > u_lim_ctrl:
            u = u_lim_ctrl
        elif u < -u_lim_ctrl:
            u = -u_lim_ctrl
        if ctrl_on:
            for i in range(nc):
                acc = Bc[i] * (u - uff)
                for j in range(nc):
                    acc += Ac[i, j] * xc[j]
                for j in range(3):
                    acc += By[i, j] * y[j]
                xcn[i] = acc
            for i in range(nc):
                xc[i] = xcn[i]
        ua = u
        if ua > u_lim_act:
            ua = u_lim_act
        elif ua < -u_lim_act:
            ua = -u_lim_act
        URAW[k] = u_raw
        UC[k] = u
        for i in range(ns):
            S[k, i] += Dm[i] * ua
        if k == n_steps:
            break
        # 5. plant update
        f = force[k]
        if tridiagonal:
            for i in range(nz):
                acc = d0[i] * z[i] + Bmu[i] * ua + Bmf[i] * f
                if i + 1 < nz:
                    acc += dsup[i] * z[i + 1]
                if i > 0:
                    acc += dsub[i] * z[i - 1]
                zn[i] = acc
        else:
            for i in range(nz):
                acc = Bmu[i] * ua + Bmf[i] * f
                for j in range(nz):
                    acc += Ad[i, j] * z[j]
                zn[i] = acc
        for i in range(nz):
            v = zn[i]
            # flush values far below any physical scale: decaying stiff modes would otherwise
            # become subnormal numbers, which make floating-point arithmetic ~10x slower
            if abs(v) < 1e-200:
                v = 0.0
            z[i] = v
    for i in range(nz):
        ZF[i] = z[i]
    return 0, n_steps, -1
