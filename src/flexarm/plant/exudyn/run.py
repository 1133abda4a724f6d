"""A dynamic run of the Exudyn arm, sampled: a callback reads the arm and sets the command once per sample.

Exudyn integrates the arm (generalized-alpha, fixed step ``dt / substeps``, Newton on the
nonlinear equations); a pre-step user function runs at every step.  At the start of each sample
``k`` (time ``k dt``) it records the arm's signals, asks ``sample(k, angles)`` for the torque
increment (or, with a cylinder, the nut's plant input: :meth:`ArmSystem.set_inputs`) and holds it,
with the impact force's mean over that sample, until the next sample (zero-order hold, as the
linear loop); before every integrator step it turns the co-rotated damping matrix to rod 1's angle
(:mod:`flexarm.plant.exudyn.damping`).  The loop around it (sensors, controller, limits, the
drive's step) is the caller's.

The hold and the integrator.  Generalized-alpha at spectral radius 1 is the trapezoidal rule: over a
step it integrates the mean of the loads at the step's two ends, so a load changed at the start of
a step acts as the mean of the old and the new value over that step -- half a step late.  Handed
to Exudyn as it is, a command held from ``k dt`` acts ``dt / 2`` (0.5 ms at 1 kHz) later than on
the linear plant's exact zero-order hold, which is enough to halve the closed-loop damping of a
marginally damped loop (the tuned PID's tail: below 1 deg after 87 s instead of 53 s).  So each
held input ``x_k`` (torque and force) goes to Exudyn as ``v_k = x_k + c (x_k - x_(k-1))`` with
``c = 1 / (2 substeps)``: the load the integrator sees then has the held value's mean over the
sample and no lag to first order in ``dt`` (:attr:`ExudynOptions.hold_compensation`; off: the
plain hand-over).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ...errors import ConfigError
from .model import ArmSystem, ExudynStatics
from .options import quiet

__all__ = ["ExudynRun", "run_sampled"]

log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class ExudynRun:
    """The recorded samples of one run (every array has one row per sample, NaN after a stop).

    Attributes
    ----------
    t : numpy.ndarray
        ``(n + 1,)`` sample times ``k dt`` [s].
    angles : numpy.ndarray
        ``(n + 1, 3)`` true absolute tilt angles at rod 1, A2 and the tip [rad].
    tip_deflection : numpy.ndarray
        Tip displacement along the static normal of rod 1, from the static state [m].
    root_angle : numpy.ndarray
        Rod 1's angle from the static state [rad].
    torque : numpy.ndarray
        Torque increment at O [N m]: the applied command, or the cylinder's ``-k phi - c phi'``
        when the motor is locked.
    stopped : str or None
        ``"callback"`` (the sampler asked to stop), ``"solver"`` (Newton failed), None (ran to the end).
    stopped_sample : int
        First sample not recorded (``n + 1`` when the run was not stopped).
    statics : ExudynStatics
    wall_time : float
        [s] of the dynamic solve.
    newton_iterations : int
    jacobians : int
        Jacobian evaluations of the integrator.
    """

    t: np.ndarray
    angles: np.ndarray
    tip_deflection: np.ndarray
    root_angle: np.ndarray
    torque: np.ndarray
    stopped: str | None
    stopped_sample: int
    statics: ExudynStatics
    wall_time: float
    newton_iterations: int
    jacobians: int


def run_sampled(system: ArmSystem, duration: float, dt: float, sample: Callable[[int, np.ndarray], float | None],
                force: np.ndarray | None = None) -> ExudynRun:
    """Run ``system`` from its static state for ``duration`` [s] in samples of ``dt`` [s].

    Parameters
    ----------
    system : ArmSystem
        A freshly built system (its static sag is solved here unless it was).
    duration, dt : float
        [s]; ``round(duration / dt)`` samples.
    sample : callable
        ``sample(k, angles) -> u``: called at every sample ``k = 0..n`` with the true absolute tilt
        angles [rad]; returns the torque increment [N m] held until sample ``k + 1`` (ignored when the
        motor is locked and at ``k = n``), or None to stop the run.
    force : numpy.ndarray, optional
        ``(n,)`` mean impact force of each sample [N].
    """
    if not (math.isfinite(dt) and dt > 0.0):
        raise ConfigError("dt", dt, "a sample period > 0 s")
    n = int(round(duration / dt))
    if n < 1:
        raise ConfigError("duration", duration, f"at least one sample period ({dt:g} s)")
    f = np.zeros(n) if force is None else np.asarray(force, dtype=float)
    if f.shape != (n,):
        raise ConfigError("force", f.shape, f"({n},) mean forces [N], one per sample")
    exu = system.exu
    system.release()
    statics = system.statics
    substeps = system.options.substeps
    h = dt / substeps
    locked = system.root == "locked"
    cyl = system.arm.cylinder
    angles = np.full((n + 1, 3), np.nan)
    defl = np.full(n + 1, np.nan)
    root = np.full(n + 1, np.nan)
    torque = np.full(n + 1, np.nan)
    tip0 = system.tip_static
    normal0 = system.normal0
    lead = 1.0 / (2.0 * substeps) if system.options.hold_compensation else 0.0
    state = {"k": 0, "stopped": None, "held": (0.0, 0.0)}

    def record(k: int) -> float | None:
        phi, rate, a, tip = system.read()
        angles[k] = a
        defl[k] = normal0 @ (tip - tip0)
        root[k] = phi
        u = sample(k, a)
        torque[k] = -cyl.stiffness * phi - cyl.damping * rate if locked else (0.0 if u is None else u)
        return u

    damper = system.damper if system.damper is not None and system.damper.co_rotated else None
    i_phi = system.mbs.GetNodeODE2Index(system.n_rod) + 2

    def pre_step(mbs, t: float) -> bool:
        j = int(round(t / h)) - 1             # Exudyn passes the end time of the step it is about to take
        if damper is not None:
            damper.update(float(mbs.systemData.GetODE2Coordinates()[i_phi]))
        if j % substeps:
            return True
        k = j // substeps
        if k >= n:
            return True
        u = record(k)
        state["k"] = k + 1
        if u is None:
            state["stopped"] = "callback"
            return False
        u_k = 0.0 if locked else float(u)
        u_prev, f_prev = state["held"]
        state["held"] = (u_k, float(f[k]))
        system.set_inputs(u_k + lead * (u_k - u_prev), f[k] + lead * (f[k] - f_prev))
        return True

    system.mbs.SetPreStepUserFunction(pre_step)
    sims = system.settings
    sims.timeIntegration.numberOfSteps = n * substeps
    sims.timeIntegration.endTime = n * dt
    started = time.perf_counter()
    with quiet(exu):
        try:
            system.mbs.SolveDynamic(sims, storeSolver=True)
        except exu.SolverError:
            state["stopped"] = "solver"
    wall = time.perf_counter() - started
    if state["stopped"] is None:
        record(n)
        state["k"] = n + 1
    k_end = state["k"]
    it = system.mbs.sys["dynamicSolver"].it if "dynamicSolver" in system.mbs.sys else None
    iterations = int(it.newtonStepsCount) if it is not None else -1
    jacobians = int(it.newtonJacobiCount) if it is not None else -1
    log.info("Exudyn run: %.4g s simulated in %.3g s wall (%d Newton iterations, %d Jacobians)%s", n * dt, wall,
             iterations, jacobians, f", stopped at sample {k_end} ({state['stopped']})" if state["stopped"] else "")
    return ExudynRun(t=np.arange(n + 1) * dt, angles=angles, tip_deflection=defl, root_angle=root, torque=torque,
                     stopped=state["stopped"], stopped_sample=k_end, statics=statics, wall_time=wall,
                     newton_iterations=iterations, jacobians=jacobians)
