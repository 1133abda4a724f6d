"""The actuator limit's lower bound on the settling time: block-input LPs against the full LP.

The same bisection over the check instants (:func:`flexarm.analysis.bounds.settling_lower_bound`) on
the built-in arm's torque-driven test arm with the experiment's impact (1 ms input hold, 20 ms checks,
4 s horizon: 4000 inputs), each feasibility question decided two ways in one run: ``lp="blocks"`` (the
inputs held over the check periods, 200 variables, with the dual certificate; the default) and
``lp="full"`` (the LP on all 4000 inputs).  Prints both times, their ratio and both answers.
Run: ``.venv/bin/python benchmarks/bench_bound.py``.
"""

import time

from flexarm.analysis.bounds import BoundOptions, settling_lower_bound
from flexarm.arm import default_arm
from flexarm.experiments import Workspace


def timed(ws, lp):
    t0 = time.perf_counter()
    b = settling_lower_bound(ws.test_arm("torque"), ws.impact, ws.arm.actuator.torque_limit, BoundOptions(lp=lp))
    return time.perf_counter() - t0, b


def main():
    ws = Workspace(default_arm())
    ws.impact  # noqa: B018 - built before the timing
    t_blocks, blocks = timed(ws, "blocks")
    t_full, full = timed(ws, "full")
    print("lower bound on the time below 1 deg, built-in arm (4000 inputs, 201 checks, 40 N m)")
    print(f"block-input LPs: {t_blocks:7.2f} s  bound {blocks.lower_bound_s:.3f} s  questions {blocks.lp_solves}, "
          f"small LPs {blocks.reduced_lp_solves}, full LPs {blocks.full_lp_solves}")
    print(f"full LP:         {t_full:7.2f} s  bound {full.lower_bound_s:.3f} s  questions {full.lp_solves}")
    print(f"ratio full / blocks: {t_full / t_blocks:.1f} x; same bound: {blocks.lower_bound_s == full.lower_bound_s}")


if __name__ == "__main__":
    main()
