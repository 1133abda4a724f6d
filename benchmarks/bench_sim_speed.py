"""Speed of the closed-loop impact experiment: the compiled ZOH loop against scipy's solve_ivp and numpy.

All simulate the same sampled loop: the paper's ADRC at 1 kHz on the torque-driven 20-element
test arm, hit by the sized half-sine impact.  Ours: exact zero-order-hold discretisation in modal
form, the per-sample loop compiled with numba (``flexarm.sim.simulate``), a 100 s run; and the
whole case as a user runs it, ``flexarm.run_case(workspace, "adrc_paper", 100)`` (the workspace
warm: its test arm, impact, design and discretised plant built by an earlier call).
solve_ivp: the controller's ``step()`` every sample, the continuous plant integrated over each
sample with the command held (``scipy.integrate.solve_ivp``, the faster of RK45 and LSODA,
rtol 1e-6), on a shorter run (its rate does not depend on the length).  numpy: the plant alone,
``x = Ad x + Bd u`` with the same discrete matrices (dense, the same state size), no controller,
100 s: the cheapest loop one writes by hand.  Prints every rate in simulated seconds per wall
second, the ratios, and how far apart the tip angles of ours and solve_ivp are.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from flexarm.arm import default_arm
from flexarm.experiments import Workspace, run_case
from flexarm.sim.loop import continuous_plant, simulate


def best_rate(run, duration, repeats=5):
    """Simulated seconds per wall second of ``run()`` (the fastest of ``repeats``) and its result."""
    best, result = np.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - t0)
    return duration / best, result


def ours(ws, duration=100.0):
    controller, impact = ws.controller("adrc_paper"), ws.impact
    discrete = ws.discrete("torque", controller.dt, ws.arm.actuator.lag)
    simulate(discrete, controller, 1.0, impact=impact)  # JIT load / compile
    return best_rate(lambda: simulate(discrete, controller, duration, impact=impact), duration)


def numpy_zoh(ws, duration=100.0):
    """The plant alone in numpy: ``x = Ad x + Bd u`` per sample (dense, the loop's own matrices)."""
    d = ws.discrete("torque", 1e-3, ws.arm.actuator.lag)
    Ad, Bd = np.ascontiguousarray(d.Ad), np.ascontiguousarray(d.Bd)
    n = int(round(duration / d.dt))
    u = np.zeros((n, 2))
    u[:20, 1] = 100.0

    def run():
        x = np.zeros(d.nx)
        for k in range(n):
            x = Ad @ x + Bd @ u[k]
        return x

    return best_rate(run, duration, repeats=2)


def with_solve_ivp(plant, controller, impact, duration, method):
    A, B, Cs, _ = continuous_plant(plant)
    dt = controller.dt
    n = int(round(duration / dt))
    x = np.zeros(A.shape[0])
    tip = np.empty(n + 1)
    controller.reset(plant.static_angles, 0.0)
    t0 = time.perf_counter()
    for k in range(n + 1):
        y = Cs @ x
        tip[k] = y[2]
        u = controller.step(plant.static_angles + y[:3])
        if k == n:
            break
        def rhs(t, s, u=u):
            return A @ s + B[:, 0] * u + B[:, 1] * impact.force(t)

        x = solve_ivp(rhs, (k * dt, (k + 1) * dt), x, method=method, rtol=1e-6, atol=1e-10).y[:, -1]
    return duration / (time.perf_counter() - t0), tip


def main():
    ws = Workspace(default_arm())
    plant, impact = ws.test_arm("torque"), ws.impact
    rate, result = ours(ws)
    run_case(ws, "adrc_paper", 1.0)  # the workspace warm
    case_rate, _ = best_rate(lambda: run_case(ws, "adrc_paper", 100.0), 100.0)
    np_rate, _ = numpy_zoh(ws)
    ivp = {}
    for method in ("RK45", "LSODA"):
        ivp[method] = with_solve_ivp(plant, ws.controller("adrc_paper"), impact, 1.0, method)
    method = max(ivp, key=lambda m: ivp[m][0])
    ivp_rate, tip = ivp[method]
    diff = np.max(np.abs(np.degrees(tip - result["dtheta_tip"][:len(tip)])))
    nx = ws.discrete("torque", 1e-3, ws.arm.actuator.lag).nx
    print(f"closed loop: paper ADRC at 1 kHz, {plant.mesh.elements}-element test arm ({nx} states), sized impact")
    print(f"ours (compiled ZOH loop, 100 s run):     {rate:10.0f} simulated s per wall s")
    print(f"run_case(workspace, adrc_paper, 100 s):  {case_rate:10.0f} simulated s per wall s")
    print(f"numpy x = Ad x + Bd u (plant alone):     {np_rate:10.0f} simulated s per wall s")
    for m, (r, _) in ivp.items():
        print(f"solve_ivp {m:<5} (1 s run, per sample):   {r:10.3f} simulated s per wall s")
    print(f"ratio ours / best solve_ivp ({method}):      {rate / ivp_rate:10.0f} x")
    print(f"max tip-angle difference over 1 s:       {diff:10.2e} deg")
    print(f"ratio run_case / numpy ZOH loop:          {case_rate / np_rate:10.1f} x   "
          f"(compiled loop alone: {rate / np_rate:.1f} x)")
    print(f"targets: >= 1000 s/s ({'met' if rate >= 1000 else 'MISSED'}), "
          f">= 100 x solve_ivp ({'met' if rate >= 100 * ivp_rate else 'MISSED'}), "
          f"run_case >= 10 x numpy ({'met' if case_rate >= 10 * np_rate else 'MISSED'})")


if __name__ == "__main__":
    main()
