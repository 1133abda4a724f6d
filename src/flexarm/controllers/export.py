"""A designed controller in a form that runs on the machine: its numbers, and portable C.

Any flexarm controller (ADRC, PID, LQG) is, per sample, the split form of
:mod:`flexarm.controllers.base`::

    y        = angles - theta_ref                        [rad]
    u_raw    = Cc x + Dy y
    u        = clip(u_raw, -u_limit, u_limit)             [N m], the applied command
    x        <- Ac x + By y + Bu u

and its bumpless start from the first reading ``y0`` with the command ``u0`` in force is linear,
``x = Ry y0 + Ru u0`` (found here by probing ``reset`` and checked to be linear).  The export holds
exactly these numbers; :func:`to_c` writes them with a ``reset`` and a ``step`` function in C99
(no allocation, no library beyond ``<stddef.h>``), so the controller the tests simulate is the one
that runs on the machine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime, timezone

import numpy as np

from ..errors import ConfigError
from .base import DiscreteMatrices

__all__ = ["ControllerExport", "export_controller", "to_dict", "to_c"]


@dataclass(frozen=True)
class ControllerExport:
    """The numbers of one sampled controller.

    Attributes
    ----------
    name : str
        What it is (for example ``"adrc_paper"``).
    matrices : DiscreteMatrices
        The split form (``Ac, By, Bu, Cc, Dy, dt``).
    theta_ref : numpy.ndarray
        Target absolute tilt angles of sensors 1-3 [rad].
    u_limit : float
        Command limit about the holding torque [N m] (inf: none).
    reset_y : numpy.ndarray
        ``(nc, 3)`` start state per first angle deviation [1/rad].
    reset_u : numpy.ndarray
        ``(nc,)`` start state per command in force [1/(N m)].
    """

    name: str
    matrices: DiscreteMatrices
    theta_ref: np.ndarray
    u_limit: float
    reset_y: np.ndarray
    reset_u: np.ndarray

    @property
    def dt(self) -> float:
        """Sample period [s]."""
        return self.matrices.dt

    @property
    def order(self) -> int:
        """Number of controller states."""
        return int(self.matrices.Ac.shape[0])


def export_controller(controller, name: str = "controller") -> ControllerExport:
    """The numbers of ``controller`` (any object with the flexarm controller protocol).

    Raises
    ------
    ConfigError
        If the controller's start is not linear in the first reading and command (it always is for
        flexarm's controllers; a foreign object might not be).
    """
    m = controller.discrete_matrices()
    ref = np.asarray(controller.theta_ref, dtype=float).copy()
    nc = m.Ac.shape[0]

    def start(y0: np.ndarray, u0: float) -> np.ndarray:
        controller.reset(ref + y0, u0)
        return np.asarray(controller.state, dtype=float).reshape(nc)

    base = start(np.zeros(3), 0.0)
    reset_y = np.column_stack([start(np.eye(3)[i], 0.0) - base for i in range(3)])
    reset_u = start(np.zeros(3), 1.0) - base
    probe_y, probe_u = np.array([0.3, -0.2, 0.1]), -2.5
    if not (np.allclose(base, 0.0, atol=1e-12)
            and np.allclose(start(probe_y, probe_u), reset_y @ probe_y + reset_u * probe_u, rtol=1e-9, atol=1e-12)):
        raise ConfigError("controller.reset", name, "a start state linear in the first reading and command")
    controller.reset(ref, 0.0)
    u_limit = math.inf if controller.u_limit is None else float(controller.u_limit)
    return ControllerExport(name, m, ref, u_limit, reset_y, reset_u)


def to_dict(export: ControllerExport) -> dict:
    """Plain lists and numbers (for JSON), with units."""
    m = export.matrices
    return {
        "name": export.name,
        "form": "u_raw = Cc x + Dy y; u = clip(u_raw, +-u_limit); x <- Ac x + By y + Bu u; y = angles - theta_ref",
        "dt": m.dt,
        "u_limit": export.u_limit,
        "theta_ref": export.theta_ref,
        "states": list(m.states),
        "Ac": m.Ac, "By": m.By, "Bu": m.Bu, "Cc": m.Cc, "Dy": m.Dy,
        "reset_y": export.reset_y, "reset_u": export.reset_u,
        "units": {"angles": "rad", "u": "N m (about the static holding torque)", "dt": "s"},
    }


def _c_array(values) -> str:
    flat = np.atleast_1d(np.asarray(values, dtype=float))
    if flat.ndim == 1:
        return "{" + ", ".join(repr(float(v)) for v in flat) + "}"
    return "{\n    " + ",\n    ".join(_c_array(row) for row in flat) + "}"


def to_c(export: ControllerExport, prefix: str = "flexarm") -> str:
    """A self-contained C99 header: the numbers, ``<prefix>_reset`` and ``<prefix>_step``.

    Usage on the machine, once per sample period ``<PREFIX>_DT`` [s]::

        double x[<PREFIX>_NC];
        <prefix>_reset(x, first_angles, 0.0);
        for (;;) { double u = <prefix>_step(x, angles); apply(tau_s + u); wait(); }
    """
    if not prefix.isidentifier():
        raise ConfigError("prefix", prefix, "a C identifier")
    m, nc, P = export.matrices, export.order, prefix.upper()
    limit = "INFINITY" if math.isinf(export.u_limit) else repr(export.u_limit)
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d")
    return f"""/* {export.name}: flexarm controller export ({stamp}).
 * Per sample: y = angles - theta_ref [rad]; u_raw = Cc x + Dy y; u = clip(u_raw, +-u_limit);
 * x <- Ac x + By y + Bu u.  u [N m] is the torque increment about the static holding torque.
 */
#ifndef {P}_H
#define {P}_H
#include <math.h>
#define {P}_NC {nc}
#define {P}_DT {m.dt!r}
static const double {prefix}_theta_ref[3] = {_c_array(export.theta_ref)};
static const double {prefix}_u_limit = {limit};
static const double {prefix}_Ac[{P}_NC][{P}_NC] = {_c_array(m.Ac)};
static const double {prefix}_By[{P}_NC][3] = {_c_array(m.By)};
static const double {prefix}_Bu[{P}_NC] = {_c_array(m.Bu)};
static const double {prefix}_Cc[{P}_NC] = {_c_array(m.Cc)};
static const double {prefix}_Dy[3] = {_c_array(m.Dy)};
static const double {prefix}_Ry[{P}_NC][3] = {_c_array(export.reset_y)};
static const double {prefix}_Ru[{P}_NC] = {_c_array(export.reset_u)};

/* Bumpless start from the first reading (absolute angles [rad]) with the command u0 [N m] in force. */
static void {prefix}_reset(double x[{P}_NC], const double angles[3], double u0) {{
    for (int i = 0; i < {P}_NC; ++i) {{
        x[i] = {prefix}_Ru[i] * u0;
        for (int j = 0; j < 3; ++j) x[i] += {prefix}_Ry[i][j] * (angles[j] - {prefix}_theta_ref[j]);
    }}
}}

/* One sample: measured absolute angles [rad] -> applied command [N m]; updates x. */
static double {prefix}_step(double x[{P}_NC], const double angles[3]) {{
    double y[3], xn[{P}_NC], u = 0.0;
    for (int j = 0; j < 3; ++j) {{ y[j] = angles[j] - {prefix}_theta_ref[j]; u += {prefix}_Dy[j] * y[j]; }}
    for (int i = 0; i < {P}_NC; ++i) u += {prefix}_Cc[i] * x[i];
    if (u > {prefix}_u_limit) u = {prefix}_u_limit;
    if (u < -{prefix}_u_limit) u = -{prefix}_u_limit;
    for (int i = 0; i < {P}_NC; ++i) {{
        xn[i] = {prefix}_Bu[i] * u;
        for (int k = 0; k < {P}_NC; ++k) xn[i] += {prefix}_Ac[i][k] * x[k];
        for (int j = 0; j < 3; ++j) xn[i] += {prefix}_By[i][j] * y[j];
    }}
    for (int i = 0; i < {P}_NC; ++i) x[i] = xn[i];
    return u;
}}
#endif
"""
