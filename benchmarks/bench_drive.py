"""The drive's speed against the settling time: the best design beside the lower bound, per no-load speed.

On the packaged electric-cylinder example (``flexarm init --example cylinder``) with its no-load
speed set to 10, 20, 40, 80 and 160 mm/s (the lead scaled with it, so the motor turns as fast and
the reflected inertia falls with the square of the lead; stall force and everything else as in the
file): the time below 1 deg after the paper's impact of

- the grey-box LQG of the drive's gains file (``lqg_tuned``, tuned on the 50 mm/s example) and the
  same structure re-tuned for that drive at the nominal point (``re-tuned``: ``flexarm tune``'s lqg
  search on one point, the best design of the row);
- ``lqr``, the LQG on the test arm's own model (full knowledge);
- ``adrc_tuned``, the model-based ADRC of the drive's gains file, and ``adrc_paper``, the paper's
  ADRC structure and gains (order 2 on the flat output) designed for the drive;
- the lower bound of the drive's linear test arm with the duty limit (the speed-load line
  included; :func:`flexarm.analysis.bounds.settling_lower_bound`), and the ratio best / bound;

and for reference the ideal torque source of the built-in paper arm (``adrc_tuned`` and its bound
at +-40 N m).  Then the chassis example with its chassis stiffness scaled to rock at about 2, 3
and 4 Hz: the same designs, stable or not, and their times.

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_drive.py`` (a few minutes).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from flexarm.analysis.bounds import settling_lower_bound
from flexarm.analysis.metrics import run_metrics
from flexarm.arm import default_arm, example_arm
from flexarm.experiments import Workspace
from flexarm.experiments.impact import run_case

SPEEDS_MM_S = (10.0, 20.0, 40.0, 80.0, 160.0)
DURATION = 12.0


def rocking_hz(locked) -> float:
    """The frequency [Hz] of the locked arm's mode in which the chassis moves most."""
    from scipy.linalg import eig

    lam, V = eig(locked.linear.K, locked.linear.M)
    share = np.abs(V[locked.drive.i_chassis]) / np.linalg.norm(V, axis=0)
    return float(np.sqrt(abs(lam[np.argmax(share)].real)) / (2 * np.pi))


def settle(ws, case):
    m = run_metrics(run_case(ws, case, DURATION))
    return m.settle_1deg_s if m.stable else math.inf


def retuned(arm):
    """The grey-box LQG tuned for this drive at the nominal point (flexarm tune's lqg search, one
    point, 20 Nelder-Mead steps): its time below 1 deg [s] and its spec."""
    from flexarm.tuning.objective import ObjectiveOptions
    from flexarm.tuning.points import OperatingPoint
    from flexarm.tuning.search import SearchOptions, tune

    point = OperatingPoint(arm.elevation_deg, arm.tip_mass)
    res = tune(arm, "lqg", points=(point,), objective=ObjectiveOptions(duration=DURATION),
               search=SearchOptions(workers=1, maxiter=20))
    return (res.best.worst_settle_1deg_s if res.best.feasible else math.inf), res.best.spec


def main():
    started = time.perf_counter()
    cyl = example_arm("cylinder")
    print("electric cylinder (packaged example), time below 1 deg after the impact [s]")
    print(f"{'no-load speed':>14} {'lqg_tuned':>10} {'re-tuned':>8} {'lqr':>7} {'adrc_tuned':>10} "
          f"{'adrc_paper':>10} {'bound':>7} {'best/bound':>10}")
    print("(best: the best of lqg_tuned, re-tuned and adrc_tuned; lqr knows the test arm and is not a design)")
    for v in SPEEDS_MM_S:
        v0 = v * 1e-3
        drive = replace(cyl.drive, no_load_speed=v0, lead=cyl.drive.lead * v0 / cyl.drive.no_load_speed)
        ws = Workspace(replace(cyl, drive=drive))
        t_lqg = settle(ws, "lqg_tuned")
        t_best, spec = retuned(ws.arm)
        t_lqr = settle(ws, "lqr")
        t_adrc = settle(ws, "adrc_tuned")
        t_paper = settle(ws, "adrc_paper")
        best = min(t_best, t_lqg, t_adrc)
        b = settling_lower_bound(ws.test_arm("torque"), ws.impact, ws.command_limit).lower_bound_s
        print(f"{v:>9.0f} mm/s {t_lqg:>10.3f} {t_best:>8.3f} {t_lqr:>7.3f} "
              f"{t_adrc:>10.3f} {t_paper:>10.3f} {b:>7.3f} {best / b if b > 0 else math.inf:>10.2f}")
    paper = Workspace(default_arm())
    t_torque = settle(paper, "adrc_tuned")
    b_torque = settling_lower_bound(paper.test_arm("torque"), paper.impact, paper.command_limit).lower_bound_s
    print(f"{'torque source':>14} adrc_tuned {t_torque:.3f} s on the paper arm (+-40 N m), bound {b_torque:.3f} s, "
          f"ratio {t_torque / b_torque:.2f}")

    print("\nchassis example (electric cylinder on a rocking chassis), time below 1 deg [s]")
    ch = example_arm("chassis")
    print(f"{'chassis':>22} {'lqg_tuned':>10} {'lqr':>7} {'free':>7} {'stable (lqg, lqr)':>18}")
    for label, scale in (("rigid", None), ("k x 0.44 (~2 Hz)", 0.44), ("k x 1 (~3 Hz)", 1.0),
                         ("k x 1.78 (~4 Hz)", 1.78)):
        arm = replace(ch, chassis=replace(ch.chassis, stiffness=math.inf)) if scale is None else replace(
            ch, chassis=replace(ch.chassis, stiffness=ch.chassis.stiffness * scale,
                                damping=ch.chassis.damping * math.sqrt(scale)))
        ws = Workspace(arm)
        ms = {c: run_metrics(run_case(ws, c, DURATION)) for c in ("lqg_tuned", "lqr", "free")}
        if scale is not None:
            label += f" [{rocking_hz(ws.test_arm('locked')):.2f} Hz]"
        print(f"{label:>22} {ms['lqg_tuned'].settle_1deg_s:>10.3f} {ms['lqr'].settle_1deg_s:>7.3f} "
              f"{ms['free'].settle_1deg_s:>7.3f} {str((ms['lqg_tuned'].stable, ms['lqr'].stable)):>18}")
    print(f"\n({time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
