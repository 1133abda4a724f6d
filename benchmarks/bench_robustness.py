"""Settling below 1 deg [s] of every case over the robustness set (elevation x tip mass), one table.

ADRC/PID and the grey-box LQG are designed once on the nominal arm's equivalent model (gains: packaged
tuned_gains.toml: adrc2_tuned, the paper's structure tuned; adrc4_tuned, the order-4 flat-output ADRC
with the mode-2 damper; adrc_tuned, the model-based ADRC; lqg_tuned, LQG from the three angles
without an extended state);
lqr is re-designed on each point's own test-arm model (the full-knowledge reference); the bound
is the LP lower bound of :mod:`flexarm.analysis.bounds` at each point (5 ms input hold).
Run: ``.venv/bin/python benchmarks/bench_robustness.py [duration_s]``.

Designed once means ``adrc_paper`` here is *not* ``run_case(arm_at_point, "adrc_paper")``, which
re-designs on that point's own equivalent model: at 30 deg / 0.25 kg the two give 15.000 s and 9.252 s.
The 15.000 s is genuine, not an artefact of the run length: the tip's slow drift crosses 1 deg at
t = 14.9996 s (1.0015 deg at 14.999 s, 0.9977 deg at 15.000 s) in 15, 20 and 30 s runs alike.
"""

import sys

from flexarm.analysis.bounds import BoundOptions, settling_lower_bound
from flexarm.analysis.metrics import run_metrics
from flexarm.arm import default_arm
from flexarm.controllers.registry import CASES
from flexarm.experiments import run_case
from flexarm.sim import simulate
from flexarm.tuning.objective import build_context

duration = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
arm = default_arm()
ctx = build_context(arm, duration=duration)
# every case of the registry but free and lqr, designed once on the nominal arm
cases = {name: ctx.nominal.spec(name) for name in ctx.nominal.cases() if name not in ("free", "lqr")}
assert set(cases) | {"free", "lqr"} == set(CASES), "a registry case the gains file lacks"
rows = []
for i, (p, ws) in enumerate(zip(ctx.points, ctx.workspaces)):
    ta, imp = ws.test_arm("torque"), ws.impact
    row = {"free": run_metrics(run_case(ws, "free", duration)).settle_1deg_s}
    for name, spec in cases.items():
        row[name] = run_metrics(simulate(ta, ctx.design(spec, i), duration, impact=imp)).settle_1deg_s
    row["lqr (own model)"] = run_metrics(run_case(ws, "lqr", duration)).settle_1deg_s
    row["bound"] = settling_lower_bound(ta, imp, arm.actuator.torque_limit, BoundOptions(input_dt=0.005, horizon=4.0)).lower_bound_s
    rows.append((p.label, row))
    print(f"{p.label} done", file=sys.stderr, flush=True)
names = list(rows[0][1])
print(f"settling below 1 deg [s] after the impact ({duration:g} s runs; inf = not within the run)")
print(f"{'point':>13s} " + " ".join(f"{n:>16s}" for n in names))
for label, row in rows:
    print(f"{label:>13s} " + " ".join(f"{row[n]:16.3f}" for n in names))
print(f"{'worst':>13s} " + " ".join(f"{max(r[n] for _, r in rows):16.3f}" for n in names))
