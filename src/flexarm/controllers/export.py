"""A designed controller in a form that runs on the machine: its numbers, and portable C.

Any flexarm controller (ADRC, PID, LQG) is, per sample, the split form of
:mod:`flexarm.controllers.base` behind the sensor-fault guard of
:mod:`flexarm.controllers.sensor_faults`::

    clean, status = guard(angles)                         [rad]  (faulty readings held)
    y        = clean - target                             [rad]
    u_raw    = Cc x + Dy y
    u        = clip(u_raw, -u_limit, u_limit)             [N m], the torque increment
    x        <- Ac x + By y + Bu u
    command  = holding_torque + u                         [N m], what the drive applies

(in safe mode ``u = 0`` and ``x`` is frozen; on recovery ``x = Ry y``), and its bumpless start
from the first reading ``y0`` with the increment ``u0`` in force is linear, ``x = Ry y0 + Ru u0``
(found by probing ``reset`` and checked to be linear).  The export holds exactly these numbers;
:func:`to_c` writes them with a ``reset`` and a ``step`` function in C99 (no allocation, no header
but ``<stddef.h>``, no ``<math.h>``): the finiteness tests read the bits of the double, so they
hold under ``-ffast-math`` (which lets the compiler assume that no NaN or infinity exists and
drop ``isnan``).  ``step`` takes the target angles (they may change at run time) and the holding
torque (the static torque that holds the arm at the target; the export's value is
``<PREFIX>_HOLDING_TORQUE``) and returns the total command, the status word beside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime, timezone

import numpy as np

from ..errors import ConfigError
from . import sensor_faults as sf
from .base import DiscreteMatrices, start_map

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
        Target absolute tilt angles of sensors 1-3 [rad] (the design's; ``step`` takes the target).
    u_limit : float
        Command limit about the holding torque [N m] (inf: none).
    reset_y : numpy.ndarray
        ``(nc, 3)`` start state per first angle deviation [1/rad].
    reset_u : numpy.ndarray
        ``(nc,)`` start state per command in force [1/(N m)].
    fault_parameters : numpy.ndarray
        The sensor-fault policy's parameter vector at ``dt``
        (:meth:`~flexarm.controllers.sensor_faults.SensorFaultPolicy.parameters`).
    fault_policy : str
        The policy in one line.
    holding_torque : float or None
        Static torque that holds the arm at ``theta_ref`` [N m] (None: not known here).
    provenance : tuple of str
        Where the design comes from (arm, gains), one line each.
    prediction : numpy.ndarray or None
        ``(3, nc)`` the observer's predicted reading deviations ``Cp x`` that replace rejected
        readings (None: rejected readings are held).
    """

    name: str
    matrices: DiscreteMatrices
    theta_ref: np.ndarray
    u_limit: float
    reset_y: np.ndarray
    reset_u: np.ndarray
    fault_parameters: np.ndarray = None
    fault_policy: str = ""
    holding_torque: float | None = None
    provenance: tuple[str, ...] = ()
    prediction: np.ndarray | None = None

    @property
    def dt(self) -> float:
        """Sample period [s]."""
        return self.matrices.dt

    @property
    def order(self) -> int:
        """Number of controller states."""
        return int(self.matrices.Ac.shape[0])


def export_controller(controller, name: str = "controller", holding_torque: float | None = None,
                      provenance=()) -> ControllerExport:
    """The numbers of ``controller`` (any object with the flexarm controller protocol).

    Parameters
    ----------
    controller : DiscreteController
    name : str
    holding_torque : float, optional
        The static holding torque at the controller's target [N m] (the header's default).
    provenance : sequence of str
        Lines naming the arm and the gains the design comes from (for the header's comment).

    Raises
    ------
    ConfigError
        If the controller takes other than three tilt readings (``[sensors] kind = "raw"``), if its start is not linear in the first reading and command (it always is for
        flexarm's controllers; a foreign object might not be), or a holding torque not finite.
    """
    m = controller.discrete_matrices()
    ref = np.asarray(controller.theta_ref, dtype=float).copy()
    if ref.shape != (3,):
        raise ConfigError("controller.theta_ref", ref.shape, "three tilt readings (the export and its fault guard take "
                                                             'three angles; not [sensors] kind = "raw"\'s nine readings)')
    reset_y, reset_u = start_map(controller)
    u_limit = math.inf if controller.u_limit is None else float(controller.u_limit)
    policy = getattr(controller, "fault_policy", sf.DEFAULT_POLICY)
    params = np.array(getattr(controller, "fault_parameters", None)
                      if hasattr(controller, "fault_parameters") else policy.parameters(m.dt), dtype=float)
    if holding_torque is not None and not math.isfinite(holding_torque):
        raise ConfigError("holding_torque", holding_torque, "a finite torque [N m]")
    rows = getattr(controller, "prediction_rows", None)
    Cp = None if rows is None else rows()
    return ControllerExport(name, m, ref, u_limit, reset_y, reset_u, params, policy.describe(m.dt),
                            None if holding_torque is None else float(holding_torque),
                            tuple(str(p) for p in provenance),
                            None if Cp is None else np.asarray(Cp, dtype=float).reshape(3, m.Ac.shape[0]))


def to_dict(export: ControllerExport) -> dict:
    """Plain lists and numbers (for JSON), with units."""
    m = export.matrices
    return {
        "name": export.name,
        "form": ("clean = guard(angles); y = clean - target; u_raw = Cc x + Dy y; u = clip(u_raw, +-u_limit); "
                 "x <- Ac x + By y + Bu u; command = holding_torque + u (safe mode: u = 0, x frozen)"),
        "dt": m.dt,
        "u_limit": export.u_limit,
        "theta_ref": export.theta_ref,
        "holding_torque": export.holding_torque,
        "signals": {"angles": "rod 1, A2, tip: absolute, from the horizontal, up positive [rad]",
                    "command": "torque on rod 1 at O, raising the arm positive [N m]"},
        "states": list(m.states),
        "Ac": m.Ac, "By": m.By, "Bu": m.Bu, "Cc": m.Cc, "Dy": m.Dy,
        "reset_y": export.reset_y, "reset_u": export.reset_u,
        "prediction": export.prediction,
        "sensor_faults": {"policy": export.fault_policy, "parameters": export.fault_parameters,
                          "status_bits": dict(sf.STATUS_BITS), "safe_command": sf.SAFE_COMMAND},
        "provenance": list(export.provenance),
        "units": {"angles": "rad", "u": "N m (about the static holding torque)", "dt": "s"},
    }


def _c_array(values) -> str:
    flat = np.atleast_1d(np.asarray(values, dtype=float))
    if flat.ndim == 1:
        return "{" + ", ".join(_c_number(v) for v in flat) + "}"
    return "{\n    " + ",\n    ".join(_c_array(row) for row in flat) + "}"


def _c_number(v: float) -> str:
    """A double literal; infinity as the largest double (``-ffast-math`` assumes no infinity)."""
    v = float(v)
    if math.isinf(v):
        return "1.7976931348623157e308" if v > 0 else "-1.7976931348623157e308"
    return repr(v)


def _comment(text: str) -> str:
    return text.replace("*/", "* /")


def to_c(export: ControllerExport, prefix: str = "flexarm") -> str:
    """A self-contained C99 header: the numbers, ``<prefix>_reset`` and ``<prefix>_step``.

    Usage on the machine, once per sample period ``<PREFIX>_DT`` [s]::

        <prefix>_state s;  unsigned status;
        <prefix>_reset(&s, first_angles, target, 0.0, &status);
        for (;;) {
            double tau = <prefix>_step(&s, angles, target, <PREFIX>_HOLDING_TORQUE, &status);
            apply(tau);          /* status & <PREFIX>_SAFE: the safe command (hold the drive) */
            wait();
        }

    The guard's finiteness tests read the double's bits (IEEE 754 binary64, checked at compile
    time), so the header behaves the same under ``-O3 -ffast-math``.
    """
    if not prefix.isidentifier():
        raise ConfigError("prefix", prefix, "a C identifier")
    m, nc, P, p = export.matrices, export.order, prefix.upper(), prefix
    if export.fault_parameters is None:
        raise ConfigError("export.fault_parameters", None, "the sensor-fault parameters (export_controller)")
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d")
    hold = export.holding_torque
    prov = "".join(f"\n *   {_comment(line)}" for line in export.provenance) or "\n *   (not recorded)"
    n_fault, n_recover = int(export.fault_parameters[sf.P_N_FAULT]), int(export.fault_parameters[sf.P_N_RECOVER])
    n_stuck = export.fault_parameters[sf.P_N_STUCK]
    stuck = "off" if n_stuck >= sf.NEVER else f"{int(n_stuck)} samples"
    bits = "\n".join(f"#define {P}_{k} {v}u" for k, v in sf.STATUS_BITS.items())
    g = {k: getattr(sf, k) for k in ("G_LAST", "G_AGE", "G_STUCK_REF", "G_STUCK_N", "G_MOVE_REF", "G_MOVE_N",
                                     "G_FAULTS", "G_CLEAN", "G_SAFE", "G_TOTAL", "G_SAFE_N")}
    q = {k: getattr(sf, k) for k in ("P_ANGLE_LIMIT", "P_JUMP", "P_JUMP0", "P_STUCK_BAND", "P_MOVE_BAND",
                                     "P_N_FAULT", "P_N_STUCK", "P_N_RECOVER")}
    return f"""/* {_comment(export.name)}: flexarm controller export ({stamp}).
 *
 * Sample period: {m.dt!r} s ({P}_DT); call {p}_step once per period.
 * Signals, in this order: angles[3] = the tilt sensors on rod 1, at A2 and at the tip: absolute
 *   angles from the horizontal, up (counter-clockwise) positive [rad]; target[3] the same for the
 *   pose to hold.  The command is the torque on rod 1 at O, raising the arm positive [N m]:
 *   command = holding_torque + u, u the controller's increment, |u| <= {_c_number(export.u_limit)} N m.
 * Holding torque: {P}_HOLDING_TORQUE = {"not known here (pass yours)" if hold is None else f"{hold!r} N m"}, the
 *   static torque at the design target {_comment(str([round(float(v), 9) for v in export.theta_ref]))} rad;
 *   pass the drive's holding torque for another target.
 * Per sample: the readings pass the sensor-fault guard, then y = clean - target [rad];
 *   u_raw = Cc x + Dy y; u = clip(u_raw, +-u_limit); x <- Ac x + By y + Bu u.
 * Sensor faults ({_comment(export.fault_policy)}):
 *   a reading that is not finite, beyond the angle limit, or further from the sensor's last valid
 *   reading than the arm can move is not used ({"the observer's prediction Cp x replaces it" if export.prediction is not None else "the last valid reading is held"}); after {n_fault}
 *   consecutive faulty samples, or a sensor stuck for {stuck} while another moves, the command
 *   is the safe command u = 0 (the holding torque only: hold the drive) with the state frozen; after
 *   {n_recover} consecutive valid samples the controller restarts by itself (bumpless from u = 0).
 *   The status word (step's last argument) is the OR of the {P}_* bits below.
 * Provenance:{prov}
 * Only <stddef.h>; no <math.h>: the finiteness tests read the bits of the double, so they hold
 * under -O3 -ffast-math.
 */
#ifndef {P}_H
#define {P}_H
#include <stddef.h>
#define {P}_NC {nc}
#define {P}_DT {m.dt!r}
#define {P}_HOLDING_TORQUE {_c_number(0.0 if hold is None else hold)}
{bits}
#define {P}_GUARD_SIZE {sf.GUARD_SIZE}
#define {P}_PREDICTS {0 if export.prediction is None else 1}
typedef char {p}_needs_ieee_binary64_[(sizeof(double) == 8 && sizeof(unsigned long long) == 8) ? 1 : -1];

static const double {p}_theta_ref[3] = {_c_array(export.theta_ref)};
static const double {p}_u_limit = {_c_number(export.u_limit)};
static const double {p}_Ac[{P}_NC][{P}_NC] = {_c_array(m.Ac)};
static const double {p}_By[{P}_NC][3] = {_c_array(m.By)};
static const double {p}_Bu[{P}_NC] = {_c_array(m.Bu)};
static const double {p}_Cc[{P}_NC] = {_c_array(m.Cc)};
static const double {p}_Dy[3] = {_c_array(m.Dy)};
static const double {p}_Ry[{P}_NC][3] = {_c_array(export.reset_y)};
static const double {p}_Ru[{P}_NC] = {_c_array(export.reset_u)};
/* the observer's predicted reading deviations (Cp x) that replace a rejected reading ({P}_PREDICTS) */
static const double {p}_Cp[3][{P}_NC] = {_c_array(np.zeros((3, nc)) if export.prediction is None else export.prediction)};
/* the sensor-fault policy: angle limit [rad], jump per sample [rad], jump allowance [rad], stuck band [rad],
 * move band [rad], samples to safe mode, samples to stuck (1e15: off), samples to recover */
static const double {p}_fault[8] = {_c_array(export.fault_parameters)};

/* The controller's state: x (the split form's), g (the guard's), status (of the last call). */
typedef struct {{ double x[{P}_NC]; double g[{P}_GUARD_SIZE]; unsigned status; }} {p}_state;

/* Finite, from the bits (exponent not all ones): survives -ffast-math. */
static inline int {p}_finite_(double v) {{
    union {{ double d; unsigned long long u; }} b;
    b.d = v;
    return ((b.u >> 52) & 0x7FFull) != 0x7FFull;
}}
static inline double {p}_abs_(double v) {{ return v < 0.0 ? -v : v; }}

static inline void {p}_restart_(double x[{P}_NC], const double clean[3], const double target[3], double u0) {{
    for (int i = 0; i < {P}_NC; ++i) {{
        x[i] = {p}_Ru[i] * u0;
        for (int j = 0; j < 3; ++j) x[i] += {p}_Ry[i][j] * (clean[j] - target[j]);
    }}
}}

/* A target that is not finite falls back to the design's (status {P}_COMMAND_FAULT). */
static inline unsigned {p}_target_(const double target[3], double t[3]) {{
    unsigned w = 0u;
    for (int j = 0; j < 3; ++j) {{
        int ok = target != NULL && {p}_finite_(target[j]);
        t[j] = ok ? target[j] : {p}_theta_ref[j];
        if (!ok && target != NULL) w = {P}_COMMAND_FAULT;
    }}
    return w;
}}

/* Bumpless start from the first reading (absolute angles [rad]) with the increment u0 [N m] in force.
 * target: the pose to hold (NULL: the design's).  An untrusted reading starts in safe mode. */
static void {p}_reset({p}_state *s, const double angles[3], const double target[3], double u0, unsigned *status) {{
    double *g = s->g, t[3], clean[3];
    const double *fp = {p}_fault;
    unsigned w = {p}_target_(target, t);
    if (!{p}_finite_(u0)) u0 = 0.0;
    for (int i = 0; i < 3; ++i) {{
        double v = angles[i];
        if ({p}_finite_(v) && {p}_abs_(v) <= fp[{q["P_ANGLE_LIMIT"]}]) {{ g[{g["G_LAST"]} + i] = v; g[{g["G_AGE"]} + i] = 0.0; }}
        else {{ g[{g["G_LAST"]} + i] = t[i]; g[{g["G_AGE"]} + i] = {sf.NEVER!r}; w |= 1u << i; }}
        g[{g["G_STUCK_REF"]} + i] = g[{g["G_LAST"]} + i]; g[{g["G_STUCK_N"]} + i] = 0.0;
        g[{g["G_MOVE_REF"]} + i] = g[{g["G_LAST"]} + i]; g[{g["G_MOVE_N"]} + i] = {sf.NEVER!r};
        clean[i] = g[{g["G_LAST"]} + i];
    }}
    g[{g["G_FAULTS"]}] = 0.0; g[{g["G_CLEAN"]}] = 0.0; g[{g["G_TOTAL"]}] = 0.0; g[{g["G_SAFE_N"]}] = 0.0; g[{g["G_SAFE"]}] = 0.0;
    if (w & 7u) {{ g[{g["G_SAFE"]}] = 1.0; g[{g["G_FAULTS"]}] = 1.0; g[{g["G_TOTAL"]}] = 1.0; w |= {P}_SAFE; }}
    {p}_restart_(s->x, clean, t, u0);
    s->status = w;
    if (status != NULL) *status = w;
}}

/* The guard (flexarm.controllers.sensor_faults.guard_step): readings -> clean, status word. */
static inline unsigned {p}_guard_(double *g, const double angles[3], double clean[3]) {{
    const double *fp = {p}_fault;
    unsigned w = 0u;
    for (int i = 0; i < 3; ++i) {{
        double v = angles[i];
        int ok = {p}_finite_(v) && {p}_abs_(v) <= fp[{q["P_ANGLE_LIMIT"]}];
        if (ok) ok = {p}_abs_(v - g[{g["G_LAST"]} + i]) <= fp[{q["P_JUMP"]}] * (g[{g["G_AGE"]} + i] + 1.0) + fp[{q["P_JUMP0"]}];
        if (ok) {{
            g[{g["G_LAST"]} + i] = v; g[{g["G_AGE"]} + i] = 0.0;
            if ({p}_abs_(v - g[{g["G_STUCK_REF"]} + i]) > fp[{q["P_STUCK_BAND"]}]) {{ g[{g["G_STUCK_REF"]} + i] = v; g[{g["G_STUCK_N"]} + i] = 0.0; }}
            else g[{g["G_STUCK_N"]} + i] += 1.0;
            if ({p}_abs_(v - g[{g["G_MOVE_REF"]} + i]) > fp[{q["P_MOVE_BAND"]}]) {{ g[{g["G_MOVE_REF"]} + i] = v; g[{g["G_MOVE_N"]} + i] = 0.0; }}
            else g[{g["G_MOVE_N"]} + i] += 1.0;
        }} else {{
            if (g[{g["G_AGE"]} + i] < {sf.NEVER!r}) g[{g["G_AGE"]} + i] += 1.0;
            g[{g["G_MOVE_N"]} + i] += 1.0;
            w |= 1u << i;
        }}
        clean[i] = g[{g["G_LAST"]} + i];
    }}
    for (int i = 0; i < 3; ++i)
        if (g[{g["G_STUCK_N"]} + i] >= fp[{q["P_N_STUCK"]}])
            for (int j = 0; j < 3; ++j)
                if (j != i && g[{g["G_MOVE_N"]} + j] < fp[{q["P_N_STUCK"]}]) w |= {P}_STUCK | (1u << i);
    if (w != 0u) {{ g[{g["G_FAULTS"]}] += 1.0; g[{g["G_CLEAN"]}] = 0.0; g[{g["G_TOTAL"]}] += 1.0; }}
    else {{ g[{g["G_FAULTS"]}] = 0.0; g[{g["G_CLEAN"]}] += 1.0; }}
    if (g[{g["G_SAFE"]}] == 0.0) {{
        if (g[{g["G_FAULTS"]}] >= fp[{q["P_N_FAULT"]}] || (w & {P}_STUCK)) g[{g["G_SAFE"]}] = 1.0;
    }} else if (g[{g["G_CLEAN"]}] >= fp[{q["P_N_RECOVER"]}]) {{
        g[{g["G_SAFE"]}] = 0.0; w |= {P}_RECOVERED;
    }}
    if (g[{g["G_SAFE"]}] != 0.0) {{ w |= {P}_SAFE; g[{g["G_SAFE_N"]}] += 1.0; }}
    return w;
}}

/* One sample: measured absolute angles [rad], the target angles [rad] (NULL: the design's) and the
 * holding torque [N m] -> the total command [N m] (holding_torque + u); the status word to *status. */
static double {p}_step({p}_state *s, const double angles[3], const double target[3], double holding_torque,
                       unsigned *status) {{
    double clean[3], t[3], y[3], xn[{P}_NC], u = 0.0, u_raw = 0.0;
    unsigned w = {p}_guard_(s->g, angles, clean);
    w |= {p}_target_(target, t);
    if ({P}_PREDICTS && (w & 7u) && !(w & {P}_SAFE))
        for (int i = 0; i < 3; ++i)
            if (w & (1u << i)) {{
                double acc = t[i];
                for (int j = 0; j < {P}_NC; ++j) acc += {p}_Cp[i][j] * s->x[j];
                clean[i] = acc;
            }}
    if (!{p}_finite_(holding_torque)) {{ holding_torque = {P}_HOLDING_TORQUE; w |= {P}_COMMAND_FAULT; }}
    if (w & {P}_RECOVERED) {p}_restart_(s->x, clean, t, 0.0);
    if (!(w & {P}_SAFE)) {{
        for (int j = 0; j < 3; ++j) {{ y[j] = clean[j] - t[j]; u_raw += {p}_Dy[j] * y[j]; }}
        for (int i = 0; i < {P}_NC; ++i) u_raw += {p}_Cc[i] * s->x[i];
        if (!{p}_finite_(u_raw)) {{
            w |= {P}_COMMAND_FAULT;
            {p}_restart_(s->x, clean, t, 0.0);
        }} else {{
            u = u_raw;
            if (u > {p}_u_limit) u = {p}_u_limit;
            if (u < -{p}_u_limit) u = -{p}_u_limit;
            for (int i = 0; i < {P}_NC; ++i) {{
                xn[i] = {p}_Bu[i] * u;
                for (int k = 0; k < {P}_NC; ++k) xn[i] += {p}_Ac[i][k] * s->x[k];
                for (int j = 0; j < 3; ++j) xn[i] += {p}_By[i][j] * y[j];
            }}
            for (int i = 0; i < {P}_NC; ++i) s->x[i] = xn[i];
        }}
    }}
    s->status = w;
    if (status != NULL) *status = w;
    return holding_torque + u;
}}
#endif
"""
