"""The runs a candidate is judged by at one operating point (:mod:`flexarm.tuning.objective`): the
impact run on the torque-driven test arm, the gain window of the unlimited sampled loop, and the
impact run with the tilt sensors delayed by the delay margin.

The gain window connects the controller to the test arm's angles (``Workspace.sampled``), not to
its sensors' dynamics: for a design that models its sensors it checks the loop as if they were ideal.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np


from ..experiments import Workspace

__all__ = ["checked_delay", "delay_check", "GAIN_CHECKS"]

#: Actuator-gain multipliers at which the unlimited loop must be stable (window >= [0.7, 1.5]).
GAIN_CHECKS = (0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5)


def _simulate(ws: Workspace, controller, duration: float, sensors=None):
    """The impact run of ``controller`` on ``ws``'s torque-driven test arm."""
    from ..sim import SimOptions, simulate

    return simulate(ws.discrete("torque", controller.dt, ws.arm.actuator.lag), controller, duration, impact=ws.impact, options=SimOptions(sensors=sensors))


def _sampled_raw(ws: Workspace, dt: float):
    """The torque-driven test arm sampled at ``dt`` [s] with its nine raw readings as outputs: the
    arm, the sensors' low-pass and latency (:meth:`Workspace.measurement_model`), the delayed
    readings' rows (:func:`flexarm.controllers.lqg_model.with_sensors` on the whole model)."""
    from ..controllers.lqg_model import first_order_model, with_sensors
    from ..linear import SampledPlant

    A, Bu, Bd, _, _, T = first_order_model(ws.test_arm("torque").linear, None, None)
    Phi, G, Cm = with_sensors(T, ws.measurement_model(dt), dt, A, Bu, Bd)
    return SampledPlant(Phi, G[:, 0], Cm, float(dt))


def _gain_ok(ws: Workspace, controller) -> bool:
    from ..controllers import closed_loop_matrix

    raw = getattr(controller, "n_y", 3) != 3      # nine raw readings: the plant read through the sensors
    plant = _sampled_raw(ws, controller.dt) if raw else ws.sampled(controller.dt)
    m = controller.discrete_matrices()
    for g in GAIN_CHECKS:
        if np.max(np.abs(np.linalg.eigvals(closed_loop_matrix(plant, m, g)))) >= 1.0:
            return False
    return True


def checked_delay(delay_margin: float, dt: float) -> float:
    """The delay [s] the check simulates: ``delay_margin`` rounded *up* to whole periods ``dt``.

    (:class:`~flexarm.plant.sensors.Sensors` rounds to the nearest sample; rounding up keeps the
    check at least as hard as asked, e.g. 5 ms at a 2 ms loop is checked at 6 ms.)
    """
    if delay_margin <= 0.0:
        return 0.0
    return math.ceil(delay_margin / dt - 1e-9) * dt


def delay_check(ws: Workspace, controller, duration: float, delay_margin: float):
    """The impact run of ``controller`` on the workspace's test arm with the tilt sensors delayed.

    Parameters
    ----------
    ws : Workspace
        The operating point's.
    controller : object
        A designed controller (its ``dt`` [s] is the loop period).
    duration : float
        Simulated time [s].
    delay_margin : float
        Sensor delay [s] (> 0), rounded up to whole periods by :func:`checked_delay`.

    Returns
    -------
    RunMetrics
        Of the delayed run; :func:`evaluate`'s check passes when it is ``stable``, ``settle_1deg_s`` is
        finite and the run's verdict (:func:`flexarm.experiments.case_verdict`, the delay in the
        loop's poles) is ``settled``.
    """
    from ..analysis.metrics import run_metrics

    return run_metrics(_delayed_run(ws, controller, duration, delay_margin)[0])


def _delayed_run(ws: Workspace, controller, duration: float, delay_margin: float):
    """The delayed-sensor run and its sensors (:func:`delay_check`)."""
    from ..plant import sensors_from_arm

    own = sensors_from_arm(ws.arm)
    sensors = dataclasses.replace(own, delay=own.delay + checked_delay(delay_margin, controller.dt))
    return _simulate(ws, controller, duration, sensors), sensors
