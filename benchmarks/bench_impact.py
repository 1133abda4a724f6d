"""Speed of the closed-form impact response: the blocked evaluation against the direct one.

Ours: ``flexarm.plant.impact_response``, which on a uniform time grid evaluates
``e^{lam (a_m + j h)} = e^{lam a_m} e^{lam j h}`` in blocks (one matrix product).  The
alternative: the direct evaluation it replaced (one complex exponential per eigenvalue and time;
the copy below is the reference of ``tests/test_impact_response.py``).  Both on the paper arm,
motor-locked (82 states), the damping calibration's grid (225 s at 2 ms, 112,500 samples); then
``calibrate_modal_damping`` (its 40-step bisection, each step one such response) with either.
Prints the times, the ratios and how far apart the results are.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

import flexarm.plant.damping as damping
from flexarm.arm import default_arm
from flexarm.plant import build_linearised_arm, impact_from_arm, impact_response, size_impact
from flexarm.plant.build import modal_arm


def direct_impact_response(test_arm, impact, t, outputs=(2,)):
    A, B, C = test_arm.state_space()
    lam, V = np.linalg.eig(A)
    b = np.linalg.solve(V, B[:, 1]) * impact.peak_force
    C = C[list(outputs)] @ V
    w = np.pi / impact.duration
    T = impact.duration
    tt = np.asarray(t, dtype=float) - impact.start
    den = lam**2 + w**2
    zT = b * w * (1.0 + np.exp(lam * T)) / den
    out = np.zeros((len(outputs), len(tt)))
    during = (tt >= 0.0) & (tt <= T)
    after = tt > T
    if np.any(during):
        td = tt[during][None, :]
        z = (b / den)[:, None] * (w * np.exp(lam[:, None] * td) - lam[:, None] * np.sin(w * td) - w * np.cos(w * td))
        out[:, during] = np.real(C @ z)
    if np.any(after):
        ta = tt[after][None, :] - T
        out[:, after] = np.real(C @ (zT[:, None] * np.exp(lam[:, None] * ta)))
    return out


def best(run, repeats=3):
    t_best, result = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = run()
        t_best = min(t_best, time.perf_counter() - t0)
    return t_best, result


def main():
    arm = default_arm()
    plant = build_linearised_arm(replace(modal_arm(arm), modal_damping=0.0033), "locked")
    impact = size_impact(plant, impact_from_arm(arm), arm.impact.tip_swing)
    t = np.arange(0.0, 225.0, 2e-3)
    t_ours, ours = best(lambda: impact_response(plant, impact, t))
    t_direct, direct = best(lambda: direct_impact_response(plant, impact, t))
    diff = np.max(np.abs(ours - direct)) / np.max(np.abs(direct))
    print(f"impact_response, {plant.state_space()[0].shape[0]} states, {len(t)} samples:")
    print(f"  ours (blocked) {t_ours * 1e3:8.1f} ms   direct {t_direct * 1e3:8.1f} ms   "
          f"ratio {t_direct / t_ours:5.1f} x   max difference {diff:.1e} of the peak")

    t0 = time.perf_counter()
    cal = damping.calibrate_modal_damping(arm)
    t_cal = time.perf_counter() - t0
    damping.impact_response = direct_impact_response
    try:
        t0 = time.perf_counter()
        cal_direct = damping.calibrate_modal_damping(arm)
        t_cal_direct = time.perf_counter() - t0
    finally:
        damping.impact_response = impact_response
    print("calibrate_modal_damping(paper arm), 40 bisection steps:")
    print(f"  ours {t_cal:6.2f} s   direct {t_cal_direct:6.2f} s   ratio {t_cal_direct / t_cal:5.1f} x   "
          f"zeta {cal.modal_ratio!r} vs {cal_direct.modal_ratio!r}, settles in {cal.settle_time:g} s vs "
          f"{cal_direct.settle_time:g} s")


if __name__ == "__main__":
    main()
