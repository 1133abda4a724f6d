"""Every packaged design against every sensor preset: below 1 deg, peak command, stable or not.

The presets (:data:`flexarm.plant.sensors.PRESETS`, ``--sensors``): ``ideal`` (the true angles, the
column every other is compared with in the same run), ``static`` (accelerometer-only tilt,
SCL3300-class), ``dynamic`` (gyro-fused, QG65D-class) and ``raw`` (a BMI088-class 6-axis IMU: the
specific forces and rates themselves; only the sensor-aware LQG cases take them, the others read
"refused").  The arm's ``[sensors]`` is the preset
(:func:`flexarm.plant.sensors.arm_with_sensors`), so a design that models its sensors (``lqr``,
``lqr_sensed``) sees them; the others do not.  For each case: the paper's impact on the built-in
arm ("nominal") and the worst of the tuner's nine operating points (15/30/45 deg x 0/0.25/0.5 kg,
the nominal designs run at each point, as ``flexarm tune`` judges them).  Each cell: time to stay
below 1 deg [s] / peak command [N m], "unstable" (diverged, a limit cycle or still growing) or
"inf" (stable, not settled within the run); the last column is the dynamic preset's worst time
over the ideal sensors' (the cost of real sensors), the next the raw IMU's worst over the dynamic
inclinometer's.

With ``--imperfections``: the older table of one bus imperfection at a time (noise,
quantisation, delay, a 100 Hz output) on ideal angles, nominal arm.

Run: ``.venv/bin/python benchmarks/bench_sensors.py [duration_s] [--imperfections] [--cases=a,b]``
(``--cases``: only those cases' rows).
"""

import math
import sys

from flexarm.analysis.metrics import run_metrics
from flexarm.arm import default_arm
from flexarm.experiments import Workspace, run_case
from flexarm.plant.sensors import PRESETS, Sensors, arm_with_sensors
from flexarm.sim import SimOptions
from flexarm.tuning.points import default_set

from _runs import cell, settle

args = [a for a in sys.argv[1:] if not a.startswith("--")]
duration = float(args[0]) if args else 20.0
KINDS = tuple(PRESETS)


arm = default_arm()
nominal = {k: Workspace(arm_with_sensors(arm, k)) for k in KINDS}
points = {k: [Workspace(p.apply(nominal[k].arm)) for p in default_set(arm)] for k in KINDS}
cases = [c for c in nominal["ideal"].cases() if c not in ("free", "pid_paper")]
only = next((a.split("=", 1)[1].split(",") for a in sys.argv[1:] if a.startswith("--cases=")), None)
cases = cases if only is None else [c for c in cases if c in only]

print(f"every packaged design x every sensor preset, built-in arm, {duration:g} s runs "
      f"(pid_paper omitted: unstable even with ideal sensors)")
print("cells: below 1 deg [s] / peak command [N m]; nominal = the paper's arm, worst = the worst of the nine points")
print(f"{'case':>12}  " + "  ".join(f"{k + ' nominal':>16}  {k + ' worst':>14}" for k in KINDS)
      + "  dynamic/ideal worst  raw/dynamic worst")
for c in cases:
    row, worst_t = [], {}
    for k in KINDS:
        if c not in nominal[k].cases():          # raw readings: only the designs whose observer takes them
            worst_t[k] = math.nan
            row.append(f"{'refused':>16}  {'refused':>14}")
            continue
        m_nom = run_metrics(run_case(nominal[k], c, duration))
        ms = [run_metrics(run_case(w, c, duration, design=nominal[k])) for w in points[k]]
        worst = max(ms, key=lambda m: (not m.stable, settle(m)))
        worst_t[k] = settle(worst)
        row.append(f"{cell(m_nom):>16}  {cell(worst):>14}")
    ratio = worst_t["dynamic"] / worst_t["ideal"] if math.isfinite(worst_t["ideal"]) else math.nan
    raw = worst_t.get("raw", math.nan) / worst_t["dynamic"] if math.isfinite(worst_t["dynamic"]) else math.nan
    print(f"{c:>12}  " + "  ".join(row) + f"  {ratio:19.2f}  {raw:17.2f}")

if "--imperfections" in sys.argv:
    ws = nominal["ideal"]
    deg = math.radians
    IMPERFECTIONS = {
        "ideal": Sensors(),
        "noise 0.02 deg": Sensors(noise=deg(0.02), seed=1),
        "noise 0.1 deg": Sensors(noise=deg(0.1), seed=1),
        "quantisation 0.01 deg": Sensors(quantisation=deg(0.01)),
        "delay 5 ms": Sensors(delay=0.005),
        "delay 20 ms": Sensors(delay=0.020),
        "100 Hz sampling": Sensors(rate=100.0),
        "MEMS-like (100 Hz, 5 ms, 0.05 / 0.01 deg)": Sensors(rate=100.0, noise=deg(0.05), quantisation=deg(0.01),
                                                             delay=0.005, seed=1),
    }
    print(f"\none imperfection at a time on ideal angles, built-in arm: below 1 deg [s], {duration:g} s runs")
    width = max(len(k) for k in IMPERFECTIONS)
    print(f"{'sensors':>{width}}  " + "  ".join(f"{c:>11}" for c in cases))
    for name, sensors in IMPERFECTIONS.items():
        cells = []
        for c in cases:
            m = run_metrics(run_case(ws, c, duration, options=SimOptions(sensors=sensors)))
            cells.append("unstable" if not m.stable else "inf" if math.isinf(m.settle_1deg_s) else f"{m.settle_1deg_s:.2f}")
        print(f"{name:>{width}}  " + "  ".join(f"{v:>11}" for v in cells))
