"""The compiled per-sample loop (numba).  Internal: called by :mod:`flexarm.sim.loop` only.

One sample ``k`` (``t_k = k dt``), in this order:

1. plant signals ``s_k = Cm z_k`` (the torque row's feedthrough is added in step 5);
2. divergence check on the three tilt-angle deviations (non-finite or beyond the bound);
3. sensors: what each computes on board (:class:`flexarm.plant.sensors.OnBoard`, the same
   steps): ``ideal`` the static angle plus ``s_k[rows]`` (rows 0..2, the true angles); else from
   the filtered specific force and rate (the rows of the sensors' low-pass appended to the plant)
   ``atan2``, and for ``dynamic`` the complementary filter; that value delayed by ``delay``
   samples, plus noise, quantised, held for ``hold`` samples;
   then the injected faults of the plan ``fcode``
   (:func:`flexarm.plant.sensor_faults.inject`, this very function compiled);
4. controller: the readings through the sensor-fault guard
   (:func:`flexarm.controllers.sensor_faults.guard_step`, this very function compiled): on
   recovery ``xc <- Ry (clean - theta_ref)`` (the bumpless start with the safe command in force);
   in safe mode ``u = 0`` and ``xc`` frozen; else ``y = clean - theta_ref - ref_dev[k]``,
   ``u_raw = u_ff[k] + Cc xc + Dy y`` (not finite: ``u = 0``, ``xc`` restarted), ``u = clip(u_raw, +-u_lim_ctrl)``,
   ``xc <- Ac xc + By y + Bu (u - u_ff[k])``; then the actuator ``u_a = clip(u, +-u_lim_act)``, or with a
   drive (``drive_on``) ``u_a = drive_step(u, ...)`` (:mod:`flexarm.plant.drive_step`, its log in
   ``DLOG[k]``) (``ref_dev``, ``u_ff``: a planned move, :mod:`flexarm.sim.tracking`, zeros for a
   constant target; without a controller ``u = u_ff[k]``);
5. log, then ``z_{k+1} = Ad z_k + Bm_u u_a + Bm_f f_k`` (block-tridiagonal modal ``Ad`` or dense);
   states below 1e-200 are flushed to zero (subnormal numbers are slow).
"""

from __future__ import annotations

import numpy as np

from ..controllers.sensor_faults import COMMAND_FAULT, RECOVERED, SAFE, guard_step, predict_faulty
from ..plant.drive_step import drive_step
from ..plant.sensor_faults import inject

__all__ = ["run_loop"]


def _run_loop(tridiagonal, d0, dsup, dsub, Ad, Bmu, Bmf, Cm, Dm, z0, force, n_steps,
              ctrl_on, Ac, By, Bc, Cc, Dy, xc0, u_lim_ctrl, u_lim_act,
              y_static, theta_ref, ref_dev, u_ff, noise, quant, delay, hold, div_limit,
              fp, g, Ry, S, MEAS, URAW, UC, STATUS, ZF, rows, drive_on, DPAR, DG, DLOG, has_faults, fcode,
              smode, sp, inoise, SH, pred_on, Cp):
    nz = z0.shape[0]
    ns = Cm.shape[0]
    nc = xc0.shape[0]
    z = z0.copy()
    zn = np.empty(nz)
    xc = xc0.copy()
    xcn = np.empty(nc)
    y = np.zeros(3)
    meas = np.zeros(3)
    fm = np.zeros(3)
    held = np.full(3, np.nan)
    clean = np.zeros(3)
    tgt = np.zeros(3)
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
        # 3. sensors: what each computes on board (plant.sensors.OnBoard), then the bus
        for i in range(3):
            if smode == 0:
                SH[k, i] = y_static[i] + S[k, rows[i]]
            else:
                fx = sp[2 * i] + S[k, rows[3 * i]] + inoise[k, 3 * i]
                fy = sp[2 * i + 1] + S[k, rows[3 * i + 1]] + inoise[k, 3 * i + 1]
                ta = np.arctan2(fx, fy)
                if smode == 1:
                    SH[k, i] = ta
                else:
                    w = S[k, rows[3 * i + 2]] + inoise[k, 3 * i + 2]
                    if k == 0:
                        SH[k, i] = ta + sp[7] * w
                    elif sp[8] > 0.0 and np.hypot(fx - sp[9] * np.sin(SH[k - 1, i]),
                                                  fy - sp[9] * np.cos(SH[k - 1, i])) > sp[8]:
                        SH[k, i] = SH[k - 1, i] + sp[10] * w
                    else:
                        SH[k, i] = sp[6] * SH[k - 1, i] + (1.0 - sp[6]) * (ta + sp[7] * w)
        if k % hold == 0:
            kd = k - delay
            if kd < 0:
                kd = 0
            for i in range(3):
                v = SH[kd, i] + noise[k, i]
                if quant > 0.0:
                    v = np.round(v / quant) * quant
                meas[i] = v
        for i in range(3):
            fm[i] = meas[i]
        if has_faults:
            _inject(fcode[k], fm, held)
        for i in range(3):
            MEAS[k, i] = fm[i]
        # 4. controller (behind the sensor-fault guard) and actuator
        uff = u_ff[k]
        for i in range(3):
            tgt[i] = theta_ref[i] + ref_dev[k, i]
        u_raw = uff
        u = 0.0
        word = 0
        run = False
        if not ctrl_on:
            u = uff
        if ctrl_on:
            word = _guard(fm, fp, g, clean)
            if pred_on and word & 7:
                _predict(word, Cp, xc, tgt, clean)
            if word & RECOVERED:
                _restart(xc, Ry, clean, tgt)
            if not word & SAFE:
                for i in range(3):
                    y[i] = clean[i] - tgt[i]
                for j in range(nc):
                    u_raw += Cc[j] * xc[j]
                for i in range(3):
                    u_raw += Dy[i] * y[i]
                if np.isfinite(u_raw):
                    run = True
                else:
                    word |= COMMAND_FAULT
                    _restart(xc, Ry, clean, tgt)
                    u_raw = 0.0
        if run:
            u = u_raw
            if u > u_lim_ctrl:
                u = u_lim_ctrl
            elif u < -u_lim_ctrl:
                u = -u_lim_ctrl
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
        if drive_on:
            ua = _drive_step(u, z, force[k] if k < n_steps else 0.0, S[k], DPAR, DG, DLOG[k])
        elif ua > u_lim_act:
            ua = u_lim_act
        elif ua < -u_lim_act:
            ua = -u_lim_act
        URAW[k] = u_raw
        UC[k] = u
        STATUS[k] = word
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


def _restart_py(xc, Ry, clean, theta_ref):
    """``xc = Ry (clean - theta_ref)``: the bumpless start with the safe command (0) in force."""
    for i in range(xc.shape[0]):
        acc = 0.0
        for j in range(3):
            acc += Ry[i, j] * (clean[j] - theta_ref[j])
        xc[i] = acc


# ------------------------------------------------------------------------------ compilation
#
# Compiled on first use, cached on disk when numba finds a writable cache folder (next to this file,
# NUMBA_CACHE_DIR or the user's cache).  Without one, numba refuses cache=True ("cannot cache
# function"); the loop then compiles uncached (every new process pays the compile) and says so once.
#
# numba's cache does not see a change in a function the cached one calls: the kernel's cache key
# is this file and _run_loop's bytecode, not those of the functions it calls from other modules.
# GUARD_SOURCE_SHA256 pins the source of controllers.sensor_faults.guard_step, predict_faulty and
# plant.sensor_faults.inject (tests/test_faults.py checks it), so a change there forces an edit
# here, which invalidates the cache.
GUARD_SOURCE_SHA256 = "668b6a360a11f09f96d8b39d618fd23a106d12e48f95025954cc1ab232699735"
# DRIVE_SOURCE_SHA256 does the same for plant.drive_step.drive_step (tests/test_drive.py checks it).
DRIVE_SOURCE_SHA256 = "7a8678058e7ee73bdfc4daa213442492cde7d95de17ec2e5891a772fdb9600d8"

_compiled = {}


def _build(cache: bool):
    from numba import njit

    global _guard, _restart, _drive_step, _inject, _predict
    _guard = njit(cache=cache, fastmath=False, nogil=True)(guard_step)
    _predict = njit(cache=cache, fastmath=False, nogil=True)(predict_faulty)
    _inject = njit(cache=cache, fastmath=False, nogil=True)(inject)
    _drive_step = njit(cache=cache, fastmath=False, nogil=True)(drive_step)
    _restart = njit(cache=cache, fastmath=False, nogil=True)(_restart_py)
    return njit(cache=cache, fastmath=False, nogil=True)(_run_loop)


def _uncached(reason: str):
    import warnings

    msg = (f"flexarm: no writable numba cache ({reason}); the simulation loop is compiled without a cache "
           "(each new process compiles it again, about 10 s); set NUMBA_CACHE_DIR to a writable folder")
    warnings.warn(msg, RuntimeWarning, stacklevel=3)
    _compiled["loop"] = _build(False)
    _compiled["cached"] = False
    return _compiled["loop"]


def _loop():
    if "loop" not in _compiled:
        try:
            _compiled["loop"] = _build(True)
            _compiled["cached"] = True
        except (RuntimeError, OSError) as exc:  # numba: "cannot cache function ...: no locator available"
            return _uncached(str(exc).split(":")[0])
    return _compiled["loop"]


def cache_in_use() -> bool | None:
    """Whether the compiled loop is cached on disk (None: not compiled yet)."""
    return _compiled.get("cached")


def run_loop(*args):
    """The compiled loop (module text); arguments as :func:`_run_loop`'s."""
    loop = _loop()
    try:
        return loop(*args)
    except OSError as exc:  # the cache folder was found but writing the compiled code failed
        if not _compiled.get("cached"):
            raise
        return _uncached(f"writing the cache failed: {exc}")(*args)
