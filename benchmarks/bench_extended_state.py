"""What the ADRC's extended state costs and buys on this arm. One table, measured in one run.

The grey-box LQG (``lqg_tuned``: three tilt angles, the equivalent three-rod model, packaged
weights, no extended state) is run over the robustness set (designed once on the nominal arm, the
tuner's own objective and constraints: gain window, 10 ms delay margin) with an *input-disturbance*
state added to its estimator and cancelled by its law (``sigma_d``, the ADRC's extended state on the
whole model) at several intensities, *without retuning the other weights*; then the packaged
model-based ADRC ``adrc_tuned`` (the same structure with all four weights tuned together) and the
flat-output ``adrc4_tuned``.  The last column is the static tip error a constant unmodelled 10 N m
at the root leaves (0 with an extended state).  Cells: time to stay below 1 deg [s]; ``U``
unstable, ``G`` gain window fails, ``D`` the delayed run fails.
Run: ``.venv/bin/python benchmarks/bench_extended_state.py``.
"""

import math

import numpy as np

from flexarm.analysis.frequency import load_offset
from flexarm.arm import default_arm
from flexarm.gains import case_params
from flexarm.tuning.objective import Candidate, build_context, evaluate, make_candidate

arm = default_arm()
lqg = case_params("lqg_tuned")
ctx = build_context(arm, duration=20.0, delay_margin=0.010, design_fit=lqg.get("design_fit"))
rows = [(f"lqg_tuned, sigma_d = {sd:g} N m/sqrt(s)", Candidate("lqg", {**lqg, "sigma_d": sd}))
        for sd in (0.0, 0.0003, 0.001, 0.003, 0.01, 0.03, 0.1)]
rows.append(("adrc_tuned (model-based, all tuned)", Candidate("adrc", case_params("adrc_tuned"))))
rows.append(("adrc4_tuned (flat output, order 4)", Candidate("adrc", case_params("adrc4_tuned"))))


def cell(p) -> str:
    flags = ("" if p.stable else "U") + ("" if p.gain_window_ok else "G") + ("" if p.delay_ok else "D")
    t = "inf" if math.isinf(p.settle_1deg_s) else f"{p.settle_1deg_s:.2f}"
    return t + flags


print("settling below 1 deg [s] over the robustness set, 20 s runs, designed once on the nominal arm")
labels = [p.label for p in ctx.points]
print(f"{'design':>42s} " + " ".join(f"{lab:>13s}" for lab in labels) + f" {'worst':>8s} {'10 N m load':>12s}")
nominal = ctx.test_arms[ctx.nominal_index]
for name, cand in rows:
    ev = evaluate(ctx, cand, stop_early=False)
    worst = f"{ev.worst_settle_1deg_s:.2f}" if ev.feasible else "infeas."
    controller = make_candidate(ctx, cand, np.array(nominal.static_angles))
    offset = 0.0 + round(math.degrees(10.0 * float(load_offset(nominal.linear, controller)[2])), 2)  # no "-0.00"
    print(f"{name:>42s} " + " ".join(f"{cell(p):>13s}" for p in ev.points) + f" {worst:>8s} {offset:9.2f} deg",
          flush=True)
