"""The two plants side by side: speed in the loop, statics and frequencies, and every case's results.

Plants: the linear test arm (``flexarm.sim.simulate``: exact zero-order hold, compiled loop, and
its Python reference loop) and the Exudyn arm (``flexarm.sim.exudyn_loop``: geometrically exact
ANCF cable, generalized-alpha at the controller's sample period, the controller called from a
pre-step user function).  Prints, measured in this run:

1. simulated seconds per wall second of each plant in the loop (the paper's ADRC, 10 s);
2. static holding torque, tip deflection and the locked arm's first two frequencies on both;
3. per case: below-1-deg time (with the last excursion's peak over the band) and peak tip angle on
   the linear plant as shipped (modal damping), on the linear plant with the calibrated
   Kelvin-Voigt (bending-rate) damping, and on Exudyn with the same damping;
4. ``adrc_paper`` with the impact scaled down: the RMS gap between the two plants' tip angles over
   the RMS of the linear one (geometric nonlinearity shrinks with the amplitude);
5. the wall time of the whole experiment on Exudyn (``--workers`` processes).

``python benchmarks/bench_plants.py [--duration S] [--workers N] [--cases a,b,...] [--quick]``
(``--quick``: parts 1-2 and 4 only).
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace

import numpy as np

from flexarm.analysis.metrics import run_metrics
from flexarm.analysis.settling_margin import tip_settling_margins
from flexarm.arm import default_arm
from flexarm.plant import build_linearised_arm
from flexarm.plant.damping import calibrate_damping
from flexarm.plant.damping_models import with_damping
from flexarm.plant.exudyn import ArmSystem, ExudynOptions
from flexarm.sim import SimOptions, simulate
from flexarm.experiments import Workspace
from flexarm.experiments.exudyn import impact_experiment_exudyn
from flexarm.sim.exudyn_loop import simulate_exudyn


def load() -> str:
    """The machine's load average (1, 5, 15 min), printed beside every timing: the machine is shared."""
    try:
        with open("/proc/loadavg") as f:
            return "load " + " ".join(f.read().split()[:3])
    except OSError:
        return "load unknown"


def linear_case(arm, case, duration, impact, damping=None, method="compiled"):
    """``case`` on the linear plant, as shipped (``damping=None``) or with ``damping``."""
    ws = Workspace(arm)
    plant = build_linearised_arm(arm, ws.spec(case).ROOT, force_position=impact.position)
    plant = plant if damping is None else with_damping(plant, damping)
    return simulate(plant, ws.controller(case), duration, impact=impact, options=SimOptions(name=case, method=method))


def speed(arm, impact, kv):
    ctrl = lambda: Workspace(arm).controller("adrc_paper")  # noqa: E731
    T = 10.0
    rows = []
    linear_case(arm, "adrc_paper", 1.0, impact, kv)      # compile, discretise
    for label, method, T_run in (("linear, compiled ZOH loop", "compiled", 100.0),
                                 ("linear, Python reference loop", "reference", T)):
        t0 = time.perf_counter()
        linear_case(arm, "adrc_paper", T_run, impact, kv, method)
        rows.append((label, T_run / (time.perf_counter() - t0)))
    t0 = time.perf_counter()
    r = simulate_exudyn(arm, ctrl(), T, impact=impact, options=ExudynOptions(damping=kv))
    rows.append(("Exudyn, 20 ANCF elements, 1 ms steps", T / (time.perf_counter() - t0)))
    print(f"1. the paper's ADRC in the loop (simulated s per wall s, higher is faster; {load()})")
    for label, rate in rows:
        print(f"   {label:40s} {rate:10.1f}")
    print(f"   Exudyn: {r.info['exudyn']['newton_iterations'] / (T / r.dt):.1f} Newton iterations per step, "
          f"{r.info['exudyn']['jacobians']} Jacobians; compiled linear loop is {rows[0][1] / rows[2][1]:.0f}x faster")


def statics(arms, kv):
    print("2. statics and the locked arm's frequencies (Exudyn / linear - 1)")
    print(f"   {'arm':14s} {'tau_s [N m]':>12s} {'rel':>9s} {'tip defl [m]':>13s} {'rel':>9s} "
          f"{'w1 [rad/s]':>11s} {'rel':>9s} {'w2 [rad/s]':>11s} {'rel':>9s}")
    for label, arm in arms:
        lin = build_linearised_arm(arm, "locked")
        system = ArmSystem(arm, "locked", kv, None, ExudynOptions())
        st = system.solve_static()
        w = system.frequencies()
        wl = lin.frequencies()
        print(f"   {label:14s} {st.holding_torque:12.5f} {st.holding_torque / lin.holding_torque - 1:9.1e} "
              f"{st.static_tip_deflection:13.6f} {st.static_tip_deflection / lin.static_tip_deflection - 1:9.1e} "
              f"{w[0]:11.5f} {w[0] / wl[0] - 1:9.1e} {w[1]:11.4f} {w[1] / wl[1] - 1:9.1e}")


def _fmt(m, margin):
    t = m.settle_1deg_s
    peak = margin[1.0].last_peak_ratio
    ts = "never" if not math.isfinite(t) else f"{t:6.2f}"
    return f"{ts:>6s} ({peak:5.3f}) {m.peak_tip_deg:5.1f}" if m.stable else f"{'diverges':>20s}"


def cases(arm, impact, kv, duration, workers, names):
    t0 = time.perf_counter()
    exu = impact_experiment_exudyn(arm, names, duration, workers=workers, impact=impact,
                                   options=ExudynOptions(damping=kv))
    wall = time.perf_counter() - t0
    print(f"3. per case, {duration:g} s: below 1 deg [s] (last excursion's peak / 1 deg) and peak tip [deg]")
    print(f"   damping: shipped modal zeta = {arm.modal_damping:g}; matched {kv.describe()}")
    print(f"   {'case':12s} {'linear, shipped':>21s} {'linear, kelvin_voigt':>21s} {'Exudyn, kelvin_voigt':>21s}"
          f"  {'gap':>6s}")
    for name in names:
        ra = linear_case(arm, name, duration, impact)
        rb = linear_case(arm, name, duration, impact, kv)
        rc = exu[name]
        ma, mb, mc = (run_metrics(r) for r in (ra, rb, rc))
        gap = mc.settle_1deg_s - mb.settle_1deg_s
        print(f"   {name:12s} {_fmt(ma, tip_settling_margins(ra)):>21s} {_fmt(mb, tip_settling_margins(rb)):>21s} "
              f"{_fmt(mc, tip_settling_margins(rc)):>21s}  {gap:+6.2f}" if math.isfinite(gap) else
              f"   {name:12s} {_fmt(ma, tip_settling_margins(ra)):>21s} {_fmt(mb, tip_settling_margins(rb)):>21s} "
              f"{_fmt(mc, tip_settling_margins(rc)):>21s}")
    cpu = sum(r.info["cpu_time_s"] for r in exu.values())
    print(f"5. the whole experiment on Exudyn ({len(names)} cases x {duration:g} s, {workers} process(es)): "
          f"{wall:.0f} s wall, {cpu:.0f} CPU s in the runs (wall on an idle machine ~ CPU / {workers}; {load()})")


def amplitude(arm, impact, kv, duration=15.0):
    print("4. adrc_paper with the impact scaled: RMS(Exudyn - linear) / RMS(linear) of the tip angle, "
          f"{duration:g} s, kelvin_voigt on both")
    ctrl = lambda: Workspace(arm).controller("adrc_paper")  # noqa: E731
    for scale in (1.0, 1.0 / 3.0, 0.1):
        imp = impact.scaled(impact.peak_force * scale)
        rl = linear_case(arm, "adrc_paper", duration, imp, kv)
        re = simulate_exudyn(arm, ctrl(), duration, impact=imp, options=ExudynOptions(damping=kv), name="adrc_paper")
        gap = np.sqrt(np.mean((re["dtheta_tip"] - rl["dtheta_tip"]) ** 2)) / np.sqrt(np.mean(rl["dtheta_tip"] ** 2))
        print(f"   force x {scale:5.3f}: root swing {np.degrees(np.max(np.abs(rl['dtheta1']))):5.2f} deg, "
              f"gap {100 * gap:5.1f} %")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=100.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cases", default=None)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    arm = default_arm()
    impact = Workspace(arm).impact
    kv = calibrate_damping(arm, "kelvin_voigt")
    speed(arm, impact, kv)
    steel = replace(arm, beam=replace(arm.beam, youngs_modulus=210e9, density=7850.0))
    statics([("paper", arm), ("steel", steel), ("tip 0.5 kg", arm.with_tip_mass(0.5)),
             ("elevation 10", arm.with_elevation_deg(10.0)), ("elevation 60", arm.with_elevation_deg(60.0))], kv)
    amplitude(arm, impact, kv)
    if not args.quick:
        names = list(Workspace(arm).cases()) if args.cases is None else args.cases.split(",")
        cases(arm, impact, kv, args.duration, args.workers, names)


if __name__ == "__main__":
    main()
