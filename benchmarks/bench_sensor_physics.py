"""What real inclinometers do to the packaged designs: every case against every sensor preset.

The sensors read what MEMS inclinometers read (:mod:`flexarm.plant.sensors`): ``ideal`` (the true
angles, the reference column), ``static`` (accelerometer-only tilt, SCL3300-class, 10 Hz filter,
100 Hz output, 10 ms latency) and ``dynamic`` (gyro-fused, QG65D-class: 1 s complementary filter,
100 Hz, 15 ms, gyro bias 0.1 deg/s, noise).  Every case of the registry runs the paper's impact
on the paper arm, on a non-paper arm (30 deg, 2 kg at the tip, its own designs), and, with
``--points``, on each of the tuner's nine operating points with the nominal designs (the worst is
printed; ``pid_paper`` is left out: unstable even with ideal sensors).  The arm's ``[sensors]`` is the preset (:func:`flexarm.plant.sensors.arm_with_sensors`),
so a design that models the sensors (``lqr``, ``lqr_sensed``) sees them; the others do not.  Each cell: time to stay below 1 deg [s] / peak command [N m], "unstable", or "inf"
(stable, not settled within the run); the ratio is against the ideal sensors in the same run.

Run: ``.venv/bin/python benchmarks/bench_sensor_physics.py [duration_s] [--points] [--sensitivity]``
(``--sensitivity``: the dynamic preset's assumed values varied one at a time for four designs).
"""

import math
import sys

from flexarm.analysis.metrics import run_metrics
from flexarm.arm import default_arm
from flexarm.experiments import Workspace, run_case
from flexarm.plant.sensors import arm_with_sensors
from flexarm.tuning.points import default_set

from _runs import cell, settle

args = [a for a in sys.argv[1:] if not a.startswith("--")]
duration = float(args[0]) if args else 20.0
points = "--points" in sys.argv
KINDS = ("ideal", "static", "dynamic")


def table(title, runs):
    """``runs(case, kind) -> RunMetrics``."""
    ws_cases = [c for c in nominal.cases() if c not in ("free", "pid_paper")]
    print(f"\n{title}: below 1 deg [s] / peak command [N m], {duration:g} s runs")
    print(f"{'case':>12}  " + "  ".join(f"{k:>13}" for k in KINDS) + "   dynamic / ideal")
    for c in ws_cases:
        ms = {k: runs(c, k) for k in KINDS}
        ratio = settle(ms["dynamic"]) / settle(ms["ideal"]) if math.isfinite(settle(ms["ideal"])) else math.nan
        print(f"{c:>12}  " + "  ".join(f"{cell(ms[k]):>13}" for k in KINDS) + f"   {ratio:8.2f}")


def workspaces(arm):
    return {k: Workspace(arm_with_sensors(arm, k)) for k in KINDS}


nominal = workspaces(default_arm())["ideal"]
paper = workspaces(default_arm())
if "--sensitivity-only" not in sys.argv:
    table("paper arm", lambda c, k: run_metrics(run_case(paper[k], c, duration)))
    other = workspaces(default_arm().with_elevation_deg(30.0).with_tip_mass(2.0))
    table("non-paper arm (30 deg, 2 kg tip mass, its own designs)",
          lambda c, k: run_metrics(run_case(other[k], c, duration)))
if points:
    point_ws = {k: [Workspace(p.apply(paper[k].arm)) for p in default_set(default_arm())] for k in KINDS}

    def worst(c, k):
        ms = [run_metrics(run_case(w, c, duration, design=paper[k])) for w in point_ws[k]]
        return max(ms, key=lambda m: (not m.stable, settle(m)))

    table("worst of the nine operating points (nominal designs)", worst)

if "--sensitivity" in sys.argv or "--sensitivity-only" in sys.argv:
    from dataclasses import replace

    from flexarm.plant.sensors import PRESETS

    base = PRESETS["dynamic"]
    variants = {"preset (T 1 s, 15 ms, gate 0.1 g)": base}
    variants.update({f"fusion time {T:g} s": replace(base, fusion_time=T) for T in (0.5, 2.0, 5.0)})
    variants.update({f"latency {d * 1e3:g} ms": replace(base, delay=d) for d in (0.005, 0.030)})
    variants.update({"no acceleration rejection": replace(base, accel_gate=0.0),
                     "gate 0.3 g": replace(base, accel_gate=0.3),
                     "gyro bias 0.5 deg/s": replace(base, gyro_bias=math.radians(0.5)),
                     "output 1 kHz": replace(base, rate=None)})
    sens_cases = ("adrc_tuned", "lqg_tuned", "lqr", "lqr_sensed")
    print(f"\nthe dynamic preset's values, paper arm: below 1 deg [s] / peak command [N m], {duration:g} s runs")
    width = max(len(k) for k in variants)
    print(f"{'dynamic inclinometer':>{width}}  " + "  ".join(f"{c:>11}" for c in sens_cases))
    for label, s in variants.items():
        ws = Workspace(arm_with_sensors(default_arm(), s))
        print(f"{label:>{width}}  " + "  ".join(f"{cell(run_metrics(run_case(ws, c, duration))):>11}" for c in sens_cases))
