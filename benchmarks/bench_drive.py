"""The drive's speed against the settling time: the best design beside the lower bound, per no-load speed.

On the packaged electric-cylinder example (``flexarm init --example cylinder``) with its no-load
speed set to 10, 20, 40, 80 and 160 mm/s (the lead scaled with it, so the motor turns as fast and
the reflected inertia falls with the square of the lead; stall force and everything else as in the
file): the time below 1 deg after the paper's impact of

- the grey-box LQG of the drive's gains file (``lqg_tuned``, tuned on the 50 mm/s example);
- ``9-pt``: the same structure tuned for that speed over the nine operating points (elevation
  15/30/45 deg x tip 0/0.25/0.5 kg; the gains files ``benchmarks/drive_gains_<v>mm_s.toml``, for
  the speeds where the packaged gains do not settle) and its worst time of the nine;
- ``1-pt``: the same structure re-tuned here at the nominal point only (``flexarm tune``'s lqg search
  on one point, 20 Nelder-Mead steps; skipped with ``--quick``);
- ``lqr``, the LQG on the test arm's own model (full knowledge, not a design);
- ``adrc_tuned``, the model-based ADRC of the drive's gains file, and ``adrc_paper``, the paper's
  ADRC structure and gains (order 2 on the flat output) designed for the drive (its damping a known
  term of the reduced model);
- the lower bound of the drive's linear test arm with the duty limit and the nut's speed limit
  (:func:`flexarm.analysis.bounds.settling_lower_bound` with
  :func:`~flexarm.analysis.bounds.drive_speed_limit`), and the ratio best / bound;

and for reference the ideal torque source of the built-in paper arm (``adrc_tuned`` and its bound
at +-40 N m).  Then what the electric cylinder's backlash does to the packaged ``lqg_tuned`` (nominal
and worst of the nine points), what a 25 mm rod in the hydraulic example's 40 mm bore does to its
packaged designs, and the chassis example with its chassis stiffness scaled to rock at about 2, 3
and 4 Hz: the same designs, stable or not, and their times.

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_drive.py [--quick]`` (a few minutes).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from flexarm.analysis.bounds import drive_speed_limit, settling_lower_bound
from flexarm.analysis.metrics import run_metrics
from flexarm.arm import default_arm, example_arm
from flexarm.controllers.gains_file import load_gains
from flexarm.experiments import Workspace
from flexarm.experiments.impact import run_case

SPEEDS_MM_S = (10.0, 20.0, 40.0, 80.0, 160.0)
BACKLASH_MM = (0.0, 0.1, 0.2, 0.3, 0.5)
POINTS = [(e, m) for e in (15.0, 30.0, 45.0) for m in (0.0, 0.25, 0.5)]
DURATION = 12.0
HERE = Path(__file__).resolve().parent


def rocking_hz(locked) -> float:
    """The frequency [Hz] of the locked arm's mode in which the chassis moves most."""
    from scipy.linalg import eig

    lam, V = eig(locked.linear.K, locked.linear.M)
    share = np.abs(V[locked.drive.i_chassis]) / np.linalg.norm(V, axis=0)
    return float(np.sqrt(abs(lam[np.argmax(share)].real)) / (2 * np.pi))


def settle(ws, case, design=None):
    """Time below 1 deg [s] (inf: not within the run, or diverged)."""
    r = run_case(ws, case, DURATION, **({} if design is None else {"design": design}))
    return math.inf if r.diverged else run_metrics(r).settle_1deg_s


def nine(arm, case, gains=None):
    """``(nominal, worst)`` [s] of ``case`` designed once on ``arm`` and run at the nine points."""
    nominal = Workspace(arm, gains=gains)
    times = []
    for e, m in POINTS:
        ws = Workspace(arm.with_elevation_deg(e).with_tip_mass(m), gains=gains)
        times.append(settle(ws, case, design=nominal))
    return settle(nominal, case), max(times)


def retuned(arm):
    """The grey-box LQG tuned for this drive at the nominal point (flexarm tune's lqg search, one
    point, 20 Nelder-Mead steps): its time below 1 deg [s]."""
    from flexarm.tuning.objective import ObjectiveOptions
    from flexarm.tuning.points import OperatingPoint
    from flexarm.tuning.search import SearchOptions, tune

    point = OperatingPoint(arm.elevation_deg, arm.tip_mass)
    res = tune(arm, "lqg", points=(point,), objective=ObjectiveOptions(duration=DURATION),
               search=SearchOptions(workers=1, maxiter=20))
    return res.best.worst_settle_1deg_s if res.best.feasible else math.inf


def drive_bound(ws):
    ta = ws.test_arm("torque")
    speed = drive_speed_limit(ta)
    return settling_lower_bound(ta, ws.impact, ws.command_limit,
                                **({} if speed is None else {"speed_row": speed[0], "speed_limit": speed[1]}))


def main(quick: bool = False):
    started = time.perf_counter()
    cyl = example_arm("cylinder")
    print("electric cylinder (packaged example), time below 1 deg after the impact [s]")
    print(f"{'no-load speed':>14} {'lqg_tuned':>10} {'9-pt':>6} {'9-pt worst':>10} {'1-pt':>6} {'lqr':>7} "
          f"{'adrc_tuned':>10} {'adrc_paper':>10} {'bound':>6} {'best/bound':>10}")
    print("(best: the best of lqg_tuned, 9-pt, 1-pt and adrc_tuned; lqr knows the test arm and is not a design;"
          " bound: duty and nut speed limits)")
    for v in SPEEDS_MM_S:
        v0 = v * 1e-3
        drive = replace(cyl.drive, no_load_speed=v0, lead=cyl.drive.lead * v0 / cyl.drive.no_load_speed)
        arm = replace(cyl, drive=drive)
        ws = Workspace(arm)
        t_lqg = settle(ws, "lqg_tuned")
        own = HERE / f"drive_gains_{v:.0f}mm_s.toml"
        t_own, w_own = nine(arm, "lqg_tuned", load_gains(own)) if own.exists() else (math.nan, math.nan)
        t_one = math.nan if quick else retuned(arm)
        t_lqr = settle(ws, "lqr")
        t_adrc = settle(ws, "adrc_tuned")
        t_paper = settle(ws, "adrc_paper")
        best = min(t for t in (t_lqg, t_own, t_one, t_adrc) if not math.isnan(t))
        b = drive_bound(ws).lower_bound_s
        print(f"{v:>9.0f} mm/s {t_lqg:>10.3f} {t_own:>6.3f} {w_own:>10.3f} {t_one:>6.3f} {t_lqr:>7.3f} "
              f"{t_adrc:>10.3f} {t_paper:>10.3f} {b:>6.3f} {best / b if b > 0 else math.inf:>10.2f}")
    paper = Workspace(default_arm())
    t_torque = settle(paper, "adrc_tuned")
    b_torque = settling_lower_bound(paper.test_arm("torque"), paper.impact, paper.command_limit).lower_bound_s
    print(f"{'torque source':>14} adrc_tuned {t_torque:.3f} s on the paper arm (+-40 N m, no rate limit), "
          f"bound {b_torque:.3f} s, ratio {t_torque / b_torque:.2f}")

    print("\nbacklash of the electric cylinder (packaged example, packaged lqg_tuned), time below 1 deg [s]")
    print(f"{'backlash':>9} {'nominal':>8} {'worst of 9':>10} {'gap open [%]':>12} {'peak force [N]':>14}")
    for bl in BACKLASH_MM:
        arm = replace(cyl, drive=replace(cyl.drive, backlash=bl * 1e-3))
        t_nom, t_worst = nine(arm, "lqg_tuned")
        r = run_case(Workspace(arm), "lqg_tuned", DURATION)
        gap = r.signals.get("backlash_gap")
        open_pct = 0.0 if gap is None else 100.0 * float(np.mean((gap > 0.0) & (gap < bl * 1e-3)))
        F = Workspace(arm).test_arm("torque").drive.static_force + r["drive_force"]
        print(f"{bl:>6.1f} mm {t_nom:>8.3f} {t_worst:>10.3f} {open_pct:>12.2f} {np.max(np.abs(F)):>14.0f}")

    print("\nunequal piston areas (hydraulic example, packaged designs), time below 1 deg [s]")
    hyd = example_arm("hydraulic")
    print(f"{'cylinder':>28} {'adrc_tuned':>10} {'lqg_tuned':>10} {'lqg worst of 9':>14} {'retract/extend speed':>20}")
    for label, rod in (("symmetric (double rod)", 0.0), ("25 mm rod in 40 mm bore", math.pi * 0.0125 ** 2)):
        arm = replace(hyd, drive=replace(hyd.drive, rod_area=rod))
        ws = Workspace(arm)
        t_nom, t_worst = nine(arm, "lqg_tuned")
        print(f"{label:>28} {settle(ws, 'adrc_tuned'):>10.3f} {t_nom:>10.3f} {t_worst:>14.3f} "
              f"{arm.drive.retract_speed_ratio:>20.3f}")

    print("\nchassis example (electric cylinder on a rocking chassis), time below 1 deg [s]")
    ch = example_arm("chassis")
    print(f"{'chassis':>26} {'lqg_tuned':>10} {'lqr':>7} {'free':>7} {'stable (lqg, lqr)':>18}")
    for label, scale in (("rigid", None), ("k x 0.44 (~2 Hz)", 0.44), ("k x 1 (~3 Hz)", 1.0),
                         ("k x 1.78 (~4 Hz)", 1.78)):
        arm = replace(ch, chassis=replace(ch.chassis, stiffness=math.inf)) if scale is None else replace(
            ch, chassis=replace(ch.chassis, stiffness=ch.chassis.stiffness * scale,
                                damping=ch.chassis.damping * math.sqrt(scale)))
        ws = Workspace(arm)
        ms = {c: run_metrics(run_case(ws, c, DURATION)) for c in ("lqg_tuned", "lqr", "free")}
        if scale is not None:
            label += f" [{rocking_hz(ws.test_arm('locked')):.2f} Hz]"
        print(f"{label:>26} {ms['lqg_tuned'].settle_1deg_s:>10.3f} {ms['lqr'].settle_1deg_s:>7.3f} "
              f"{ms['free'].settle_1deg_s:>7.3f} {str((ms['lqg_tuned'].stable, ms['lqr'].stable)):>18}")
    print(f"\n({time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv[1:])
