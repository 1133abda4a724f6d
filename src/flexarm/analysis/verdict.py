"""The verdict of one run: ``settled``, ``not settled within the run``, ``limit cycle`` or ``diverged``.

A run's numbers (a settling time, a peak) do not say how it ended; the verdict does, by this rule,
on the tip-angle deviation ``dtheta_tip`` and the limited command ``u`` of a
:class:`flexarm.sim.SimulationResult`, and on the loop's linear analysis where it exists (the poles
of the *unlimited* sampled loop, :func:`loop_poles`).  The *tail* is the last tenth of the run;
"at the limit" is ``|u| >= u_limit`` (the tighter of the controller's and the actuator's limit).
The first rule that applies decides:

1. ``diverged``: the run left the divergence bound (a tilt-angle deviation beyond the simulator's
   bound, 45 deg, or a non-finite value).
2. ``limit cycle``: bounded, but the command is at the limit during at least
   :data:`LIMIT_FRACTION` (25 %) of the tail, or the unlimited loop is unstable (rule 3's poles)
   and the command reaches the limit in the tail at all: the limit, not the controller, holds the
   arm.
3. ``diverged``: the unlimited linear loop has a pole of growth rate ``ln|z| / dt`` above
   :data:`GROWTH_TOLERANCE` (``1e-4`` 1/s: a time constant beyond any run) while the command is off
   the limit: the run is too short, or its amplitude still too small, to show the growth.  Where
   there is no linear analysis (a sensor slower than the loop, a plant that is not linear), the
   run's own growth decides instead: the RMS tip deviation over the tail above 1.05 times that of
   the tenth before (:attr:`flexarm.analysis.metrics.RunMetrics.stable` false) *and* the tail's
   peak ``|dtheta_tip|`` at or beyond the 1-deg band *and* above the largest ``|dtheta_tip|``
   before the tail (the impact's own swing).  A tail inside the band, or a swing still smaller than
   the run's earlier peak (the beat of two modes decaying, a short run ending in the impact's
   response), is not growth; such a run is ``settled`` or ``not settled within the run`` (a slow
   divergence too small yet to pass the impact's peak shows in a longer run, or by rule 1).
4. ``settled``: ``|dtheta_tip|`` stays below 1 deg from ``settle_1deg_s``
   (:func:`flexarm.signals.settling_time`) to the end, and that is at least :data:`HOLD_FRACTION`
   (5 %) of the run.
5. ``not settled within the run``: everything else (bounded, off the limit, decaying or not yet
   below 1 deg for long enough; a longer run may settle).

:data:`FAILED` (``diverged``, ``limit cycle``) are the outcomes a command reports as a failure
(``flexarm simulate`` exits 3 for them).  The linear analysis includes the actuator lag and a
sensor delay of whole samples (as the loop runs them); it ignores noise and quantisation; there is
none for an electric-cylinder drive (a nonlinear step in the loop) or a sensor slower than the loop.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .metrics import HOLD_FRACTION, RunMetrics, run_metrics, settling_time

__all__ = ["Verdict", "run_verdict", "loop_poles", "OUTCOMES", "FAILED", "LIMIT_FRACTION", "HOLD_FRACTION",
           "GROWTH_TOLERANCE", "SETTLE_BOUND_DEG"]

#: The four outcomes, best first.
OUTCOMES = ("settled", "not settled within the run", "limit cycle", "diverged")
#: The outcomes a command reports as a failure.
FAILED = ("limit cycle", "diverged")
#: Share of the tail's samples at the limit from which a bounded run is a limit cycle [-].
LIMIT_FRACTION = 0.25
#: Growth rate ``ln|z| / dt`` above which a closed-loop pole is unstable [1/s].
GROWTH_TOLERANCE = 1e-4
#: The settling bound of the verdict [deg] (the tighter of the two the metrics report).
SETTLE_BOUND_DEG = 1.0


@dataclass(frozen=True)
class Verdict:
    """How one run ended (see the module text).

    Attributes
    ----------
    outcome : str
        One of :data:`OUTCOMES`.
    reason : str
        One line: which rule decided and on what numbers.
    tail_saturated_fraction : float
        Share of the tail's samples with the command at the limit [-].
    growth_rate : float
        Largest ``ln|z| / dt`` of the unlimited loop's poles [1/s] (nan: no linear analysis).
    """

    outcome: str
    reason: str
    tail_saturated_fraction: float
    growth_rate: float = math.nan

    @property
    def failed(self) -> bool:
        """Diverged or a limit cycle."""
        return self.outcome in FAILED

    @property
    def settled(self) -> bool:
        return self.outcome == "settled"

    def as_dict(self) -> dict:
        return asdict(self)


def loop_poles(plant, controller, delay_samples: int = 0, hold_samples: int = 1) -> np.ndarray | None:
    """The poles ``z`` of the unlimited sampled loop the simulator runs (None: not linear-time-invariant).

    Parameters
    ----------
    plant : flexarm.sim.DiscretePlant
        The test arm discretised at the loop's period (with the actuator lag).
    controller : object or None
        A controller with ``discrete_matrices()`` (the protocol of :mod:`flexarm.sim.protocol`); None: the
        plant alone (``u = 0``).
    delay_samples : int
        Sensor delay in loop samples (the loop reads ``y[k] = C x[k - d]``).
    hold_samples : int
        Loop samples per sensor sample; above 1 the loop is periodic, not time-invariant: None.
        Static or dynamic inclinometers (``atan2``, the fusion's gate): None too; raw readings are
        linear in the state and read through their rows.
        An electric-cylinder drive (its force limits and self-locking nut are stepped nonlinearly in
        the loop, :mod:`flexarm.plant.drive_step`): None too.

    Returns
    -------
    numpy.ndarray or None
        The eigenvalues of the closed-loop state matrix (plant, delay line, controller).
    """
    from ..controllers.design import closed_loop_matrix
    from ..sim.loop import drive_parameters

    if hold_samples > 1 or drive_parameters(plant) is not None:
        return None
    kind = None if plant.sensors is None else plant.sensors.sensors.kind
    if kind in ("static", "dynamic"):        # atan2 and the fusion's gate: not a linear loop
        return None
    Ad = np.asarray(plant.Ad, dtype=float)
    if controller is None:
        return np.linalg.eigvals(Ad)
    nx = Ad.shape[0]
    # what the controller reads: the three angles, or the raw readings' rows (linear in the state)
    Cy = np.asarray(plant.Cs, dtype=float)[plant.sensor_rows]
    m = Cy.shape[0]
    d = max(int(delay_samples), 0)
    # the delay line s_j = y[k - j] (j = 1..d) after the plant state; the controller reads s_d
    Phi = np.zeros((nx + m * d, nx + m * d))
    Phi[:nx, :nx] = Ad
    Gam = np.zeros(nx + m * d)
    Gam[:nx] = np.asarray(plant.Bd, dtype=float)[:, 0]
    if d == 0:
        C = Cy
    else:
        Phi[nx:nx + m, :nx] = Cy
        for j in range(1, d):
            Phi[nx + m * j:nx + m * j + m, nx + m * (j - 1):nx + m * j] = np.eye(m)
        C = np.zeros((m, nx + m * d))
        C[:, nx + m * (d - 1):] = np.eye(m)
    sampled = _Sampled(Phi, Gam, C)
    return np.linalg.eigvals(closed_loop_matrix(sampled, controller.discrete_matrices()))


@dataclass(frozen=True)
class _Sampled:
    """The three matrices :func:`flexarm.controllers.design.closed_loop_matrix` reads."""

    Phi: np.ndarray
    Gam: np.ndarray
    Cy: np.ndarray


def _tail_saturated(result) -> tuple[float, bool]:
    """Share of the tail's samples at the limit, and whether any is."""
    u = np.asarray(result["u"], dtype=float)
    tail = u[-max(len(u) // 10, 1):]
    tail = tail[np.isfinite(tail)]
    limit = float(result.u_limit)
    if not (math.isfinite(limit) and len(tail)):
        return 0.0, False
    at = np.abs(tail) >= limit * (1.0 - 1e-9)
    return float(np.mean(at)), bool(np.any(at))


def _tail_and_earlier_peak(result) -> tuple[float, float]:
    """``max |dtheta_tip|`` [deg] over the tail and over the run before it."""
    tip = np.abs(np.degrees(np.asarray(result["dtheta_tip"], dtype=float)))
    tip = np.where(np.isfinite(tip), tip, np.inf)
    k = max(len(tip) // 10, 1)
    tail = float(np.max(tip[-k:]))
    earlier = float(np.max(tip[:-k])) if len(tip) > k else 0.0
    return tail, earlier


def run_verdict(result, poles: np.ndarray | None = None, metrics: RunMetrics | None = None) -> Verdict:
    """The :class:`Verdict` of ``result`` (a :class:`flexarm.sim.SimulationResult`) by the module's rule.

    Parameters
    ----------
    result : SimulationResult
    poles : numpy.ndarray, optional
        The unlimited loop's poles ``z`` (:func:`loop_poles`); None: no linear analysis (the run's
        growth test stands in).
    metrics : RunMetrics, optional
        ``result``'s metrics if already computed (:func:`flexarm.analysis.metrics.run_metrics`).
    """
    m = run_metrics(result) if metrics is None else metrics
    frac, touches = _tail_saturated(result)
    growth = math.nan
    if poles is not None and len(poles):
        growth = float(np.max(np.log(np.maximum(np.abs(poles), 1e-300)))) / float(result.dt)
    unstable = math.isfinite(growth) and growth > GROWTH_TOLERANCE
    if result.diverged:
        return Verdict("diverged", f"diverged at t = {result.diverged_time:.3f} s ({result.diverged_signal} beyond "
                                   "the divergence bound)", frac, growth)
    if frac >= LIMIT_FRACTION or (unstable and touches):
        unit = "" if result.root == "drive" else " N m"  # an electric cylinder's command is its duty [-]
        why = f"command at the +-{result.u_limit:g}{unit} limit {100 * frac:.0f} % of the last tenth of the run"
        if unstable:
            why += f"; the unlimited loop is unstable (growth {growth:.3g} 1/s)"
        return Verdict("limit cycle", why, frac, growth)
    if unstable:
        return Verdict("diverged", f"the unlimited loop is unstable: a closed-loop pole grows at {growth:.3g} 1/s "
                                   "(the run is too short to show it)", frac, growth)
    if poles is None and not m.stable:
        tail_peak, earlier_peak = _tail_and_earlier_peak(result)
        if tail_peak >= SETTLE_BOUND_DEG and tail_peak > earlier_peak:
            return Verdict("diverged", f"the tip vibration grows over the last tenth of the run to {tail_peak:.3g} deg, "
                                       f"past its earlier peak {earlier_peak:.3g} deg (no linear analysis)",
                           frac, growth)
    t = np.asarray(result.t, dtype=float)
    span = float(t[-1] - t[0])
    settle = m.settle_1deg_s
    if math.isfinite(settle) and t[-1] - settle >= HOLD_FRACTION * span:
        return Verdict("settled", f"below {SETTLE_BOUND_DEG:g} deg at the tip from {settle:.3f} s on", frac, growth)
    entered = settle if math.isfinite(settle) else settling_time(t, np.degrees(result["dtheta_tip"]),
                                                                  SETTLE_BOUND_DEG)
    if math.isfinite(entered):
        why = (f"below {SETTLE_BOUND_DEG:g} deg only from {entered:.3f} s, less than {100 * HOLD_FRACTION:g} % of the "
               "run before its end")
    else:
        why = f"the tip is beyond {SETTLE_BOUND_DEG:g} deg at the end of the run"
    return Verdict("not settled within the run", why, frac, growth)
