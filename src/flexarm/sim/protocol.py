"""The controller protocol of the sampled loop, and what the compiled loop reads of a controller.

Controller protocol: ``dt`` [s], ``u_limit`` [N m] or None, ``reset(angles, u=0.0)``,
``step(angles) -> u`` (limited), ``theta_ref`` (3,) [rad], and for the compiled loop
``discrete_matrices()``: ``x_c[k+1] = Ac x_c + By y + Bu u``, ``u_raw = Cc x_c + Dy y`` with
``y = angles - theta_ref`` and ``u`` the limited command.  The compiled loop needs the state
``x_c`` right after ``reset``; it reads ``controller.state`` (or ``x``/``x_c``).

:func:`controller_split_form` reads a controller into a :class:`SplitForm`, :func:`controller_guard`
its sensor-fault guard (:mod:`flexarm.controllers.sensor_faults`), :func:`fault_summary` what the
guard did in a run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError


@dataclass(frozen=True)
class SplitForm:
    """A linear controller in the split form the compiled loop runs (see module docstring)."""

    Ac: np.ndarray
    By: np.ndarray
    Bu: np.ndarray
    Cc: np.ndarray
    Dy: np.ndarray
    x0: np.ndarray


def _get(obj, *names):
    for name in names:
        if isinstance(obj, dict) and name in obj:
            return obj[name]
        if hasattr(obj, name):
            return getattr(obj, name)
    return None


def _n_readings(controller) -> int:
    """Readings per sample the controller takes: 3 tilts, or its ``theta_ref``'s length (9 with
    ``[sensors] kind = "raw"``)."""
    ref = getattr(controller, "theta_ref", None)
    return 3 if ref is None else int(np.asarray(ref).size)


def controller_split_form(controller) -> SplitForm:
    """Read ``controller.discrete_matrices()`` and the state after ``reset`` into a :class:`SplitForm`."""
    dm = controller.discrete_matrices()
    if isinstance(dm, (tuple, list)) and not hasattr(dm, "Ac"):
        parts = list(dm)
        if len(parts) < 5:
            raise ConfigError("controller.discrete_matrices()", f"{len(parts)} items", "(Ac, By, Bu, Cc, Dy)")
        Ac, By, Bu, Cc, Dy = parts[:5]
        x0 = parts[5] if len(parts) > 5 else None
    else:
        Ac, By, Bu, Cc, Dy = (_get(dm, n) for n in ("Ac", "By", "Bu", "Cc", "Dy"))
        x0 = _get(dm, "x0", "x_c", "state")
    if x0 is None:
        x0 = _get(controller, "state", "x_c", "x")
    if any(m is None for m in (Ac, By, Bu, Cc, Dy)) or x0 is None:
        raise ConfigError("controller", type(controller).__name__,
                          "a controller with discrete_matrices() (Ac, By, Bu, Cc, Dy) and its state after reset()")
    Ac = np.atleast_2d(np.asarray(Ac, dtype=float))
    nc = Ac.shape[0]
    ny = _n_readings(controller)
    By = np.asarray(By, dtype=float).reshape(nc, ny)
    Bu = np.asarray(Bu, dtype=float).reshape(nc)
    Cc = np.asarray(Cc, dtype=float).reshape(nc)
    Dy = np.asarray(Dy, dtype=float).reshape(ny)
    x0 = np.asarray(x0, dtype=float).reshape(nc)
    return SplitForm(*(np.ascontiguousarray(a) for a in (Ac, By, Bu, Cc, Dy, x0)))


def controller_guard(controller, meas0):
    """``(parameters, guard state after the reset, Ry)`` of the controller's sensor-fault guard for the
    compiled loop (:mod:`flexarm.controllers.sensor_faults`), the controller reset from ``meas0``.

    A controller object without a policy of its own gets a transparent guard (never safe)."""
    from ..controllers import sensor_faults as sf
    from ..controllers.base import start_map

    if controller is None:
        return sf.transparent_parameters(), sf.new_guard(), np.zeros((1, 3))
    ny = _n_readings(controller)
    if ny != 3:
        # the nine raw readings: no guard (the loop refuses injected faults with them); the restart
        # after a command that is not finite is the controller's start, probed
        return sf.transparent_parameters(), sf.new_guard(), _start_map(controller, np.asarray(meas0, dtype=float))
    params = getattr(controller, "fault_parameters", None)
    if params is None:
        controller.reset(meas0, 0.0)
        g = sf.new_guard()
        p = sf.transparent_parameters()
        sf.guard_reset(np.asarray(meas0, dtype=float), np.asarray(controller.theta_ref, dtype=float), p, g,
                       np.empty(3))
        return p, g, np.zeros((controller_split_form(controller).x0.shape[0], 3))
    Ry, _ = start_map(controller)
    controller.reset(meas0, 0.0)
    # the guard in the loop's coordinates (a view that shifts the readings, such as the sweep's aimed
    # controller, keeps its own guard on the shifted ones): the same reset on the loop's first reading
    p = np.asarray(params, dtype=float)
    g = sf.new_guard()
    sf.guard_reset(np.asarray(meas0, dtype=float), np.asarray(controller.theta_ref, dtype=float), p, g, np.empty(3))
    return p, g, Ry


def _start_map(controller, meas0) -> np.ndarray:
    """``Ry`` (nc, ny) of a controller of ``ny`` readings: its state after ``reset(theta_ref + y0)``
    is ``Ry y0`` (probed; the controller is left reset on ``meas0``)."""
    ref = np.asarray(controller.theta_ref, dtype=float)
    nc = controller_split_form(controller).x0.shape[0]

    def start(y0):
        controller.reset(ref + y0, 0.0)
        return np.asarray(controller.state, dtype=float).reshape(nc)

    base = start(np.zeros(ref.size))
    Ry = np.column_stack([start(np.eye(ref.size)[i] * 1e-2) - base for i in range(ref.size)]) / 1e-2
    probe = np.linspace(-0.03, 0.02, ref.size)
    if not (np.allclose(base, 0.0, atol=1e-12) and np.allclose(start(probe), Ry @ probe, rtol=1e-9, atol=1e-12)):
        raise ConfigError("controller.reset", type(controller).__name__, "a start state linear in the first reading")
    controller.reset(meas0, 0.0)
    return Ry


def _status_word(controller) -> int:
    status = getattr(controller, "status", None)
    return int(getattr(status, "word", 0) or 0)


def python_command(controller, k: int, reading: np.ndarray, ref_dev: np.ndarray, u_ff: float) -> tuple[float, int]:
    """Sample ``k``'s command [N m] and the guard's status word, as the loops that step a controller in
    Python (the reference loop, the Exudyn loop) take them: the feedforward ``u_ff`` alone without a
    controller; else the controller reset on the first ``reading`` (the safe command ``u = 0`` in
    force), its step on ``reading - ref_dev`` [rad] plus ``u_ff``."""
    if controller is None:
        return float(u_ff), 0
    if k == 0:
        controller.reset(reading, 0.0)
    return float(controller.step(reading - ref_dev)) + float(u_ff), _status_word(controller)


def fault_summary(status: np.ndarray, dt: float) -> dict:
    """What the sensor-fault guard did in a run: ``faulty_samples`` (a reading rejected or a sensor
    stuck), ``safe_samples``, ``safe_time`` [s], ``recoveries``."""
    from ..controllers import sensor_faults as sf

    if not np.any(status):        # the usual run: nothing to count
        return {"faulty_samples": 0, "safe_samples": 0, "safe_time": 0.0, "recoveries": 0, "command_faults": 0}
    w = np.asarray(status, dtype=np.int64)
    faulty = (w & (sf.FAULT_1 | sf.FAULT_2 | sf.FAULT_3 | sf.STUCK)) != 0
    safe = (w & sf.SAFE) != 0
    return {"faulty_samples": int(faulty.sum()), "safe_samples": int(safe.sum()), "safe_time": float(safe.sum() * dt),
            "recoveries": int(((w & sf.RECOVERED) != 0).sum()),
            "command_faults": int(((w & sf.COMMAND_FAULT) != 0).sum())}
