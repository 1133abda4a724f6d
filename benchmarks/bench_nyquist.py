"""The Nyquist count: flexarm's ``nyquist_response`` against python-control's ``nyquist_response``.

For every controlled case of the registry on the paper arm and on the 3.6 m / 0.3 kg / 40 deg arm
of the tests, both count the clockwise encirclements ``N`` of -1 by the loop at the plant input;
the closed-loop poles give the truth, ``Z = N + P``.  python-control runs with its default grid
(1000 points) and with 20 000 points.  Printed per loop: the three counts, whether each is
consistent with ``Z``, and the wall times; at the end the median time ratio (python-control's
over ours) and how many counts each got right.  The machine is shared: the 1-minute load average
is printed.

Run: ``.venv/bin/python benchmarks/bench_nyquist.py``.
"""

import dataclasses
import os
import statistics
import time
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import control as ct
import numpy as np

from flexarm.analysis import nyquist_response
from flexarm.arm import default_arm
from flexarm.controllers.design import sample_plant
from flexarm.experiments import Workspace


def _python_control(model, controller, omega_num):
    plant = sample_plant(model, controller.dt)
    G = ct.ss(plant.Phi, plant.Gam[:, None], plant.Cy, np.zeros((3, 1)), plant.dt)
    loop = -(controller.linear_system() * G)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        started = time.perf_counter()
        count = int(ct.nyquist_response(loop, omega_num=omega_num).count)
    return count, time.perf_counter() - started


def main():
    paper = default_arm()
    a = paper.with_elevation_deg(40.0).with_tip_mass(0.3)
    other = dataclasses.replace(a, beam=dataclasses.replace(a.beam, length=3.6),
                                sensors=dataclasses.replace(a.sensors, rate=500.0), source="<3.6 m, 0.3 kg>")
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"{'arm':<14} {'case':<12} {'Z':>2} {'P':>2} {'ours':>5} {'ct1000':>6} {'ct20000':>7}"
          f" {'ours [s]':>9} {'ct1000 [s]':>10} {'ct20000 [s]':>11}")
    right = {"ours": 0, "ct1000": 0, "ct20000": 0}
    ratios, loops = [], 0
    for name, arm in (("paper", paper), ("3.6 m arm", other)):
        ws = Workspace(arm)
        for case in (c for c in ws.cases() if c != "free"):
            c = ws.controller(case)
            started = time.perf_counter()
            ny = nyquist_response(ws.fit.linear, c)
            ours_s = time.perf_counter() - started
            n1, t1 = _python_control(ws.fit.linear, c, 1000)
            n2, t2 = _python_control(ws.fit.linear, c, 20000)
            truth = ny.closed_loop_unstable - ny.open_loop_unstable
            for key, n in (("ours", ny.encirclements), ("ct1000", n1), ("ct20000", n2)):
                right[key] += int(n == truth)
            loops += 1
            ratios.append(t2 / ours_s)
            print(f"{name:<14} {case:<12} {ny.closed_loop_unstable:>2} {ny.open_loop_unstable:>2} "
                  f"{ny.encirclements:>5} {n1:>6} {n2:>7} {ours_s:>9.3f} {t1:>10.3f} {t2:>11.3f}")
    print(f"\ncounts consistent with Z = N + P: ours {right['ours']}/{loops}, python-control (1000 points) "
          f"{right['ct1000']}/{loops}, python-control (20000 points) {right['ct20000']}/{loops}")
    print(f"time, python-control (20000 points) / ours: median {statistics.median(ratios):.2f}x")
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
