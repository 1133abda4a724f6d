"""What the ADRC's extended state costs and buys on this arm. One table, measured in one run.

The grey-box LQG (``lqg_tuned``: three tilt angles, the equivalent three-rod model, packaged
weights, no extended state) is run over the robustness set (designed once on the nominal arm, the
tuner's own objective and constraints: gain window, 10 ms delay margin) with an *input-disturbance*
state added to its estimator and cancelled by its law (``sigma_d``, the ADRC's extended state on the
whole model) at several intensities, *without retuning the other weights*; then the packaged
model-based ADRC ``adrc_tuned`` (the same structure with all four weights tuned together) and the
flat-output ``adrc4_tuned`` and ``lqi_tuned`` (integral action on F).  The last two columns are the
static tip error an unknown load leaves: 10 N m at the root (0 with an extended state), and 0.5 kg
hung at the tip (:func:`flexarm.plant.tip_load`; a loop that holds F still sees the beam bend).
Cells: time to stay below 1 deg [s]; ``U`` unstable, ``G`` gain window fails, ``D`` the delayed
run fails.
Run: ``.venv/bin/python benchmarks/bench_extended_state.py``.
"""

import math

from flexarm.analysis.load_offset import load_offset
from flexarm.arm import default_arm
from flexarm.controllers.gains_file import load_gains
from flexarm.tuning.objective import build_context, evaluate

arm = default_arm()
gains = load_gains()
lqg = gains.spec("lqg_tuned")
ctx = build_context(arm, duration=20.0, delay_margin=0.010, design_fit=lqg.design_fit)
rows = [(f"lqg_tuned, sigma_d = {sd:g} N m/sqrt(s)", lqg.replace(sigma_d=sd))
        for sd in (0.0, 0.0003, 0.001, 0.003, 0.01, 0.03, 0.1)]
rows.append(("adrc_tuned (model-based, all tuned)", gains.spec("adrc_tuned")))
rows.append(("adrc4_tuned (flat output, order 4)", gains.spec("adrc4_tuned")))
if gains.spec("lqi_tuned"):
    rows.append(("lqi_tuned (integral action on F)", gains.spec("lqi_tuned")))


def cell(p) -> str:
    flags = ("" if p.stable else "U") + ("" if p.gain_window_ok else "G") + ("" if p.delay_ok else "D")
    t = "inf" if math.isinf(p.settle_1deg_s) else f"{p.settle_1deg_s:.2f}"
    return t + flags


print("settling below 1 deg [s] over the robustness set, 20 s runs, designed once on the nominal arm")
labels = [p.label for p in ctx.points]
print(f"{'design':>42s} " + " ".join(f"{lab:>13s}" for lab in labels)
      + f" {'worst':>8s} {'10 N m root':>12s} {'0.5 kg tip':>12s}")
nominal = ctx.workspaces[ctx.nominal_index]
load = nominal.tip_load(0.5)
for name, spec in rows:
    ev = evaluate(ctx, spec, stop_early=False)
    worst = f"{ev.worst_settle_1deg_s:.2f}" if ev.feasible else "infeas."
    controller = ctx.design(spec, ctx.nominal_index)
    root = 0.0 + round(math.degrees(10.0 * float(load_offset(nominal.test_arm("torque").linear, controller)[2])), 2)
    tip = math.degrees(float(load_offset(load.test_arm.linear, controller, load.generalised_force)[2]))
    print(f"{name:>42s} " + " ".join(f"{cell(p):>13s}" for p in ev.points)
          + f" {worst:>8s} {root:9.2f} deg {tip:9.2f} deg", flush=True)
