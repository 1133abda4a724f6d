"""The compiled per-sample loop (numba).  Internal: called by :mod:`flexarm.sim.loop` only.

(Over 400 lines on purpose: one compiled loop, its hooks and its cache handling; a step moved to
another module would be another compiled call per sample.)

One sample ``k`` (``t_k = k dt``), in this order:

1. plant signals ``s_k = Cm z_k`` (the torque row's feedthrough is added in step 5);
2. divergence check on the three tilt-angle deviations (non-finite or beyond the bound);
3. sensors: what each computes on board (:class:`flexarm.plant.sensors.OnBoard`, the same
   steps): ``ideal`` the static angle plus ``s_k[rows]`` (rows 0..2, the true angles); else from
   the filtered specific force and rate (the rows of the sensors' low-pass appended to the plant)
   ``atan2``, and for ``dynamic`` the complementary filter; ``raw`` passes the nine filtered values
   on (their values at rest plus the rows plus the inertial noise); each value delayed by
   ``delay`` samples, plus noise, quantised to its resolution ``quant[i]``, held for ``hold``
   samples (each reading taken at ``k = phase[i]`` modulo ``hold`` when the sensors are polled in
   turn, all at ``k = 0``); an accelerometer value is first clipped to the full-scale range
   ``sp[11]`` (0: none); then the injected faults of the plan ``fcode``
   (:func:`flexarm.plant.sensor_faults.inject`, this very function compiled).  The loop carries
   ``n_meas = MEAS.shape[1]`` readings: 3 tilts, or the 9 raw readings;
4. controller: the readings through the sensor-fault guard
   (:func:`flexarm.controllers.sensor_faults.guard_step`, this very function compiled; with 9 raw
   readings none: the readings pass as they are, a command that is not finite restarts ``xc``): on
   recovery ``xc <- Ry (clean - theta_ref)`` (the bumpless start with the safe command in force);
   in safe mode ``u = 0`` and ``xc`` frozen; else ``y = clean - theta_ref - ref_dev[k]``,
   ``u_raw = u_ff[k] + Cc xc + Dy y`` (not finite: ``u = 0``, ``xc`` restarted), ``u = clip(u_raw, +-u_lim_ctrl)``,
   ``xc <- Ac xc + By y + Bu (u - u_ff[k])``; then the actuator ``u_a = clip(u, +-u_lim_act)``, or with a
   drive (``drive_on``) ``u_a = drive_step(u, ...)`` (:mod:`flexarm.plant.drive_step`, its log in
   ``DLOG[k]``) (``ref_dev``, ``u_ff``: a planned move, :mod:`flexarm.sim.tracking`, zeros for a
   constant target; without a controller ``u = u_ff[k]``);
5. log, then ``z_{k+1} = Ad z_k + Bm_u u_a + Bm_f f_k`` (block-tridiagonal modal ``Ad`` or dense);
   states below 1e-200 are flushed to zero (subnormal numbers are slow).

What a run uses is said by :class:`Features` (the number of signal rows, dense or modal, the
sensors' on-board mode, injected faults, a planned move, a drive, a controller, the observer's
prediction); a run skips the steps of what it does not use (the paper's case, ideal sensors on the
torque-driven arm with no faults and no move, skips step 3's filters, the fault injection, the move
and the drive).  Only the number of signal rows is compiled in (one compiled loop per count): step
1 sums eight rows side by side in registers, each in the order of one row at a time (the same
bits).  The other features are arguments: as constants of the compiled code they saved about 3 %
of the paper's case (18.6 against 19.2 ms per 100 s simulated) and would cost a compile of a few
seconds per set on a new machine.  Every feature's steps are the same operations in the same order
whatever else a run uses (a run with a move of zeros and faults after its end gives the same bits
as one without).

Hooks: a per-sample step of another module (the drive step, the fault injection, the guard) is a
plain numba-compatible function compiled here (:func:`_build`), called under its feature's flag
with the arrays it owns (the drive step: its parameters ``DPAR``, row ``DG`` and log row
``DLOG[k]``); changing such a function needs its source hash updated below, nothing else here.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..controllers.sensor_faults import COMMAND_FAULT, RECOVERED, SAFE, guard_step, predict_faulty
from ..plant.drive_step import drive_step
from ..plant.sensor_faults import inject
from ._numba_cache import compile_locked

__all__ = ["run_loop", "Features"]


def _make_loop(ns):
    """The loop for ``ns`` signal rows (module text).  ``ns`` is a constant of the compiled code, so
    that step 1 keeps its eight sums in registers; the features (:class:`Features`) are its first
    arguments, and a feature a run does not use costs a predicted branch per sample."""

    def _run_loop(dense, smode, has_faults, tracking, drive_on, ctrl_on, pred_on,
                  d0, dsup, dsub, Ad, Bmu, Bmf, Cm, Dm, z0, force, n_steps,
                  Ac, By, Bc, Cc, Dy, xc0, u_lim_ctrl, u_lim_act,
                  y_static, theta_ref, ref_dev, u_ff, noise, quant, delay, hold, phase, div_limit,
                  fp, g, Ry, S, MEAS, URAW, UC, STATUS, ZF, rows, DPAR, DG, DLOG, fcode,
                  sp, inoise, SH, Cp):
        nz = z0.shape[0]
        nc = xc0.shape[0]
        z = z0.copy()
        zn = np.empty(nz)
        # the signal rows in blocks of eight (zero-padded), each block's eight rows side by side
        nb = (ns + 7) // 8
        CB = np.zeros((nb, nz, 8))
        for i in range(ns):
            for j in range(nz):
                CB[i // 8, j, i % 8] = Cm[i, j]
        xc = xc0.copy()
        xcn = np.empty(nc)
        nm = MEAS.shape[1]
        y = np.zeros(nm)
        meas = np.zeros(nm)
        fm = np.zeros(nm)
        held = np.full(nm, np.nan)
        clean = np.zeros(nm)
        tgt = np.zeros(nm)
        for i in range(nm):
            tgt[i] = theta_ref[i] + 0.0
        # hk[i] = (k - phase[i]) mod hold: reading i is taken when it is 0 (and at k = 0)
        hk = np.empty(nm, np.int64)
        for i in range(nm):
            hk[i] = (hold - phase[i] % hold) % hold
        for k in range(n_steps + 1):
            # 1. plant signals, eight rows side by side (their sums in the order of one row at a time)
            for b in range(nb):
                a0 = 0.0
                a1 = 0.0
                a2 = 0.0
                a3 = 0.0
                a4 = 0.0
                a5 = 0.0
                a6 = 0.0
                a7 = 0.0
                for j in range(nz):
                    zj = z[j]
                    a0 += CB[b, j, 0] * zj
                    a1 += CB[b, j, 1] * zj
                    a2 += CB[b, j, 2] * zj
                    a3 += CB[b, j, 3] * zj
                    a4 += CB[b, j, 4] * zj
                    a5 += CB[b, j, 5] * zj
                    a6 += CB[b, j, 6] * zj
                    a7 += CB[b, j, 7] * zj
                o = 8 * b
                m = ns - o
                S[k, o] = a0
                if m > 1:
                    S[k, o + 1] = a1
                if m > 2:
                    S[k, o + 2] = a2
                if m > 3:
                    S[k, o + 3] = a3
                if m > 4:
                    S[k, o + 4] = a4
                if m > 5:
                    S[k, o + 5] = a5
                if m > 6:
                    S[k, o + 6] = a6
                if m > 7:
                    S[k, o + 7] = a7
            # 2. divergence
            for i in range(3):
                v = S[k, i]
                if not np.isfinite(v) or abs(v) > div_limit:
                    for j in range(nz):
                        ZF[j] = z[j]
                    return 1, k, i
            # 3. sensors: what each computes on board (plant.sensors.OnBoard), then the bus
            if smode == 3:
                for i in range(nm):
                    v = y_static[i] + S[k, rows[i]] + inoise[k, i]
                    if sp[11] > 0.0 and i % 3 != 2:
                        v = min(max(v, -sp[11]), sp[11])
                    SH[k, i] = v
            else:
                for i in range(3):
                    if smode == 0:
                        SH[k, i] = y_static[i] + S[k, rows[i]]
                    else:
                        fx = sp[2 * i] + S[k, rows[3 * i]] + inoise[k, 3 * i]
                        fy = sp[2 * i + 1] + S[k, rows[3 * i + 1]] + inoise[k, 3 * i + 1]
                        if sp[11] > 0.0:
                            fx = min(max(fx, -sp[11]), sp[11])
                            fy = min(max(fy, -sp[11]), sp[11])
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
            kd = k - delay
            if kd < 0:
                kd = 0
            for i in range(nm):
                if k == 0 or hk[i] == 0:
                    v = SH[kd, i] + noise[k, i]
                    if quant[i] > 0.0:
                        v = np.round(v / quant[i]) * quant[i]
                    meas[i] = v
                hk[i] += 1
                if hk[i] == hold:
                    hk[i] = 0
            for i in range(nm):
                fm[i] = meas[i]
            if has_faults:
                _inject(fcode[k], fm, held)
            for i in range(nm):
                MEAS[k, i] = fm[i]
            # 4. controller (behind the sensor-fault guard) and actuator
            uff = 0.0
            if tracking:
                uff = u_ff[k]
                for i in range(nm):
                    tgt[i] = theta_ref[i] + ref_dev[k, i]
            u_raw = uff
            u = uff
            word = 0
            if ctrl_on:
                u = 0.0
                run = False
                if nm == 3:
                    word = _guard(fm, fp, g, clean)
                else:
                    for i in range(nm):
                        clean[i] = fm[i]
                if pred_on:
                    if word & 7:
                        _predict(word, Cp, xc, tgt, clean)
                if word & RECOVERED:
                    _restart(xc, Ry, clean, tgt)
                if not word & SAFE:
                    for i in range(nm):
                        y[i] = clean[i] - tgt[i]
                    for j in range(nc):
                        u_raw += Cc[j] * xc[j]
                    for i in range(nm):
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
                        for j in range(nm):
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
            if dense:
                for i in range(nz):
                    acc = Bmu[i] * ua + Bmf[i] * f
                    for j in range(nz):
                        acc += Ad[i, j] * z[j]
                    zn[i] = acc
            elif nz == 1:
                zn[0] = d0[0] * z[0] + Bmu[0] * ua + Bmf[0] * f
            else:
                # the ends apart, so that the middle runs without a test
                zn[0] = d0[0] * z[0] + Bmu[0] * ua + Bmf[0] * f + dsup[0] * z[1]
                for i in range(1, nz - 1):
                    zn[i] = d0[i] * z[i] + Bmu[i] * ua + Bmf[i] * f + dsup[i] * z[i + 1] + dsub[i] * z[i - 1]
                m = nz - 1
                zn[m] = d0[m] * z[m] + Bmu[m] * ua + Bmf[m] * f + dsub[m] * z[m - 1]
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

    return _run_loop


def _restart_py(xc, Ry, clean, theta_ref):
    """``xc = Ry (clean - theta_ref)``: the bumpless start with the safe command (0) in force."""
    for i in range(xc.shape[0]):
        acc = 0.0
        for j in range(clean.shape[0]):
            acc += Ry[i, j] * (clean[j] - theta_ref[j])
        xc[i] = acc


# ------------------------------------------------------------------------------ compilation
#
# Each count of signal rows is compiled on first use (about 5 s), cached on disk when numba finds a
# writable cache folder (next to this file, NUMBA_CACHE_DIR or the user's cache): the loop is a
# closure over the count, and numba's cache keys a closure by its cells' values, so every count has
# its own entry in one index.  Without a cache folder, numba refuses cache=True ("cannot cache
# function"); the loops then compile uncached (every new process pays the compile) and say so once.
#
# numba's cache index is not safe for two processes saving different counts at once (a sweep's Dask
# workers on a new machine): a loop is compiled (or loaded) before its first call with new argument
# types under a lock in its cache folder (:mod:`flexarm.sim._numba_cache`).
#
# numba's cache does not see a change in a function the cached one calls: the kernel's cache key
# is this file and _run_loop's bytecode, not those of the functions it calls from other modules.
# GUARD_SOURCE_SHA256 pins the source of controllers.sensor_faults.guard_step, predict_faulty and
# plant.sensor_faults.inject (tests/test_faults.py checks it), so a change there forces an edit
# here, which invalidates the cache.
GUARD_SOURCE_SHA256 = "668b6a360a11f09f96d8b39d618fd23a106d12e48f95025954cc1ab232699735"
# DRIVE_SOURCE_SHA256 does the same for plant.drive_step.drive_step (tests/test_drive.py checks it).
DRIVE_SOURCE_SHA256 = "7a8678058e7ee73bdfc4daa213442492cde7d95de17ec2e5891a772fdb9600d8"

_compiled = {}   # "cached": whether the loops are cached on disk; ("signals", ns): the compiled loop


class Features(NamedTuple):
    """What a run uses: ``signals``, the number of signal rows (the compiled loop is specialised
    on it); ``dense``: the plant in its dense form (the modal form rejected); ``sensors``: the on-board
    mode (0 ideal, 1 static, 2 dynamic, 3 raw, :data:`flexarm.plant.sensors.ONBOARD_MODES`); ``faults``:
    injected faults; ``tracking``: a planned move (target deviation and feedforward per sample);
    ``drive``: an electric cylinder's step; ``control``: a controller (else ``u = u_ff``);
    ``predict``: the observer's prediction of rejected readings."""

    signals: int
    dense: bool
    sensors: int
    faults: bool
    tracking: bool
    drive: bool
    control: bool
    predict: bool


def _build(cache: bool, features: Features):
    from numba import njit

    global _guard, _restart, _drive_step, _inject, _predict
    if _compiled.get("helpers") != cache:
        _guard = njit(cache=cache, fastmath=False, nogil=True)(guard_step)
        _predict = njit(cache=cache, fastmath=False, nogil=True)(predict_faulty)
        _inject = njit(cache=cache, fastmath=False, nogil=True)(inject)
        _drive_step = njit(cache=cache, fastmath=False, nogil=True)(drive_step)
        _restart = njit(cache=cache, fastmath=False, nogil=True)(_restart_py)
        _compiled["helpers"] = cache
    return njit(cache=cache, fastmath=False, nogil=True)(_make_loop(int(features.signals)))


def _key(features: Features) -> tuple:
    """What the compiled loop is specialised on."""
    return ("signals", int(features.signals))


def _flags(features: Features) -> tuple:
    """The features the loop takes as arguments, in its order."""
    return (bool(features.dense), int(features.sensors), bool(features.faults), bool(features.tracking),
            bool(features.drive), bool(features.control), bool(features.predict))


def _uncached(features: Features, reason: str):
    import warnings

    if _compiled.get("cached") is not False:
        msg = (f"flexarm: no writable numba cache ({reason}); the simulation loop is compiled without a cache "
               "(each new process compiles it again, about 10 s); set NUMBA_CACHE_DIR to a writable folder")
        warnings.warn(msg, RuntimeWarning, stacklevel=3)
    for key in [k for k in _compiled if isinstance(k, tuple)]:
        del _compiled[key]        # compiled for a cache: rebuilt without one when next used
    _compiled["cached"] = False
    _compiled[_key(features)] = _build(False, features)
    return _compiled[_key(features)]


def _loop(features: Features):
    key = _key(features)
    if key not in _compiled:
        if _compiled.get("cached") is False:
            return _uncached(features, "")
        try:
            _compiled[key] = _build(True, features)
            _compiled["cached"] = True
        except (RuntimeError, OSError) as exc:  # numba: "cannot cache function ...: no locator available"
            return _uncached(features, str(exc).split(":")[0])
    return _compiled[key]


def cache_in_use() -> bool | None:
    """Whether the compiled loops are cached on disk (None: none compiled yet)."""
    return _compiled.get("cached")


def run_loop(features: Features, *args):
    """The compiled loop for a run with ``features`` (module text); ``args`` as :func:`_make_loop`'s
    loop's after its feature flags."""
    loop = _loop(features)
    full = (*_flags(features), *args)
    try:
        compile_locked(loop, full)
        return loop(*full)
    except OSError as exc:  # the cache folder was found but writing the compiled code failed
        if not _compiled.get("cached"):
            raise
        return _uncached(features, f"writing the cache failed: {exc}")(*full)
