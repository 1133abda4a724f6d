"""The search's candidates: the default grid of each search, scaled by the design model, and the
mode-2 damper's grid.

Every default grid is a multiple of the design model's :class:`GridScales` (its gravity term, the
flat output's inertia, the first flexible mode), so that no number of one arm is in them;
:func:`in_command_units` re-centres a grid for an arm whose command is a cylinder's duty.  The search
that runs them is :mod:`flexarm.tuning.search`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..arm import ArmSpec
from ..controllers.registry import SEARCHES
from ..controllers.specs import ControllerSpec, FlatADRCSpec, LQGSpec, LQRSpec, ModelADRCSpec, PIDSpec
from ..errors import ConfigError

__all__ = ["GridScales", "default_grid", "damper_grid", "in_command_units", "DEFAULT_ADRC_ORDERS", "STRUCTURES"]

#: Chain orders of the ADRC the default search covers (2 = the paper's structure).
DEFAULT_ADRC_ORDERS = (2, 4)
#: The ADRC structures: on the flat output, or on the whole equivalent model.
STRUCTURES = {"flat": FlatADRCSpec, "model": ModelADRCSpec}


@dataclass(frozen=True)
class GridScales:
    """The design model's scales every default grid is built from (no number of one arm in them).

    Attributes
    ----------
    gravity : float
        ``|a0|`` [N m/rad]: the flat output's gravity term, the holding stiffness a loop on F must beat
        (:class:`flexarm.flatness.FlatOutput`).
    inertia : float
        ``a2 = 1 / b0`` [N m s^2/rad]: the flat output's inertia (the inverse of the ADRC's input gain).
    omega_g : float
        ``sqrt(|a0| / a2)`` [rad/s]: the rate of the torque-driven arm's real unstable pole pair.
    omega_1 : float
        The design model's first oscillatory frequency [rad/s] (the first flexible mode).
    """

    gravity: float
    inertia: float
    omega_g: float
    omega_1: float

    def __post_init__(self):
        for name in ("gravity", "inertia", "omega_g", "omega_1"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(name, v, "a finite scale > 0 of the design model")

    @classmethod
    def from_design(cls, dm) -> "GridScales":
        """The scales of a :class:`~flexarm.controllers.registry.DesignModel` (its linear model and flat output)."""
        a = np.asarray(dm.flat.a, dtype=float)
        lam = np.linalg.eigvals(np.linalg.solve(dm.linear.M, dm.linear.K)).real
        osc = np.sort(lam[lam > 0])
        if not len(osc):
            raise ConfigError("design model", "no oscillatory mode", "a flexible arm (a positive eigenvalue of M^-1 K)")
        omega_1 = float(np.sqrt(osc[0]))
        inertia = abs(float(a[1]))
        # an arm near the vertical has almost no gravity term: keep the scale at 1 % of the first mode
        omega_g = max(math.sqrt(abs(float(a[0])) / inertia), 0.01 * omega_1)
        return cls(inertia * omega_g**2, inertia, omega_g, omega_1)


def _weights_grid(spec_type, dt: float, rs, extra_key=None, extra_values=(None,), q_rates=(1e-5, 1e-3),
                  sigma_ws=(0.3, 1.0, 3.0, 10.0, 30.0)) -> list[ControllerSpec]:
    """LQR/Kalman weights ``r`` (``rs``) x ``q_rate`` x ``sigma_w`` (x ``extra_key`` over ``extra_values``)
    at ``dt, 2 dt``: the grids of ``lqg``, ``lqi`` (``q_int``) and the model-based ADRC (``sigma_d``).
    The Kalman gain depends on ``sigma_w / sigma_y`` only, so ``sigma_y`` stays at its default."""
    out = []
    for d, r, qv, sw, x in itertools.product(sorted({dt, 2 * dt}), rs, q_rates, sigma_ws, extra_values):
        extra = {} if x is None else {extra_key: float(x)}
        out.append(spec_type(r=float(r), q_rate=float(qv), sigma_w=float(sw), dt=float(d), **extra))
    return out


#: Spec fields of the default grids in torque units and the power of the torque per command they carry.
_TORQUE_FIELDS = {"r": -2, "sigma_w": 1, "sigma_d": 1, "kp": 1, "ki": 1, "kd": 1}


def in_command_units(grid: list, arm: ArmSpec) -> list:
    """The default grid for ``arm``'s command.  The grids scale with the design model, whose input
    for an electric cylinder is the duty: they then ask for commands of the size a torque source
    limited to ``actuator.torque_limit`` would give, a small fraction of the cylinder's stall torque
    ``s`` (:func:`flexarm.plant.drive.torque_per_command`), too little to leave the self-locking
    screw's stick band.  They are re-centred on the same fraction of the duty's limit: weights on
    the command times ``(s / torque_limit)^2``, gains and noise levels divided by it."""
    if not arm.drive.is_cylinder:
        return grid
    from ..plant.drive import torque_per_command

    g = float(arm.actuator.torque_limit) / torque_per_command(arm)
    out = []
    for spec in grid:
        changes = {k: getattr(spec, k) / g ** p for k, p in _TORQUE_FIELDS.items()
                   if getattr(spec, k, None) is not None}
        out.append(spec.replace(**changes) if changes else spec)
    return out


def default_grid(kind: str, dt: float, orders=DEFAULT_ADRC_ORDERS, structure: str = "flat", *,
                 scales: GridScales) -> list[ControllerSpec]:
    """The coarse grid of the search ``kind`` (a key of :data:`flexarm.controllers.registry.SEARCHES`).

    Every range is a multiple of the design model's :class:`GridScales` (``w_g = omega_g``,
    ``w_1 = omega_1``, ``G = gravity``, ``I = inertia``):

    - ADRC order 2 (the paper's structure): ``omega_o`` in ``0.75 w_g .. 1.5 w_1`` (8, geometric) x
      ``omega_c`` in ``0.4 w_g .. 6 w_g`` (7) at ``dt, 2 dt, 5 dt``.  Order 4 (the first flexible mode
      in the model): ``omega_o = w_1 x (0.15, 0.3, 0.6, 0.9, 1.2)`` x ``omega_c = w_g x (0.75, 1.15,
      1.5, 2.3)`` x the law's and the observer's flexible-mode damping ``flex_zeta`` x
      ``observer_flex_zeta`` (None = every observer pole at ``-omega_o``) at the same periods.
      Order 6: a small slice at ``dt``.
    - PID on F: ``kp = G x (1.2 .. 20)`` (5, geometric: above the gravity term), ``kd = 2 I w_g x
      (0.15 .. 8)`` (5), ``ki = G w_g x (0, 0.3, 2)``, ``tf = (0.02, 0.1, 0.5) / w_g`` (at least 2 dt).
    - LQG weights: ``r = (0.01, 0.03, 0.1, 0.3) / G^2``, ``q_rate = (1.7e-5, 1.7e-3) / w_g^2``,
      ``sigma_w = G x (0.01 .. 1)`` (5); the model-based ADRC's ``sigma_d = G x (1e-4, 3e-4, 1e-3)``;
      ``lqi``: ``r = (0.001, 0.003, 0.01) / G^2``, ``q_int = w_g^2 x (0.6, 3, 12)``.
    - ``lqr`` (the LQG on the nominal test arm's model whose observer models the arm's sensors,
      :class:`~flexarm.controllers.specs.LQRSpec`, case ``lqr_tuned``): about the reference's weights,
      ``r = (0.006, 0.012) / G^2``, ``q_rate = 1.7e-5 / w_g^2``, ``sigma_w = G x (0.08, 0.15)``,
      ``sigma_y = (0.024, 0.04) rad`` (with real sensors the readings' noise is set by the model's
      errors, not by the datasheet), an input-disturbance state (the model-based ADRC's extended
      state) ``sigma_d = G x (0.003, 0.01)`` and a root-angle weight ``q_root = (0.3, 1, 3)`` beside
      the tip's 1, the slowest 5 modes kept, at ``dt``.

    (On the built-in paper arm, ``G = 32.1 N m/rad``, ``w_g = 1.30 rad/s``, ``w_1 = 13.4 rad/s``, the
    ADRC and LQG grids are, to two digits, those its packaged gains were searched on; the PID grid
    lies above the gravity term, where the earlier fixed 2 .. 60 N m/rad did not.)
    """
    if kind not in SEARCHES:
        raise ConfigError("controller", kind, f"one of {', '.join(SEARCHES)}")
    if not isinstance(scales, GridScales):
        raise ConfigError("scales", type(scales).__name__, "the design model's GridScales (GridScales.from_design)")
    G, inertia, wg, w1 = scales.gravity, scales.inertia, scales.omega_g, scales.omega_1
    rs = tuple(f / G**2 for f in (0.01, 0.03, 0.1, 0.3))
    q_rates = tuple(f / wg**2 for f in (1.7e-5, 1.7e-3))
    sigma_ws = tuple(G * f for f in (0.01, 0.03, 0.1, 0.3, 1.0))
    if kind == "adrc" and structure == "model":
        return _weights_grid(ModelADRCSpec, dt, rs, "sigma_d", tuple(G * f for f in (1e-4, 3e-4, 1e-3)), q_rates,
                             sigma_ws)
    if kind == "adrc":
        if structure != "flat":
            raise ConfigError("structure", structure, 'one of "flat", "model"')
        dts = sorted({dt, 2 * dt, 5 * dt})
        bad = [o for o in orders if o not in (2, 4, 6)]
        if bad or not orders:
            raise ConfigError("orders", orders, "one or more of 2, 4, 6")
        out = []
        if 2 in orders:
            out += [FlatADRCSpec(omega_o=float(a), omega_c=float(b), dt=float(d), order=2)
                    for d, a, b in itertools.product(dts, np.geomspace(0.75 * wg, 1.5 * w1, 8),
                                                     np.geomspace(0.4 * wg, 6.0 * wg, 7))]
        if 4 in orders:
            out += [FlatADRCSpec(omega_o=float(a), omega_c=float(b), dt=float(d), order=4, flex_zeta=zc,
                                 observer_flex_zeta=zo)
                    for d, a, b, zc, zo in itertools.product(dts, [w1 * f for f in (0.15, 0.3, 0.6, 0.9, 1.2)],
                                                             [wg * f for f in (0.75, 1.15, 1.5, 2.3)],
                                                             (0.1, 0.2, 0.4, 0.7), (None, 0.2, 0.5))]
        if 6 in orders:
            out += [FlatADRCSpec(omega_o=float(a), omega_c=float(b), dt=float(dt), order=6, flex_zeta=zc,
                                 observer_flex_zeta=zo)
                    for a, b, zc, zo in itertools.product([w1 * f for f in (0.3, 0.9, 1.9)], [wg * f for f in (0.75, 1.5)],
                                                          (0.1, 0.3), (None, 0.2))]
        return out
    if kind == "lqg":
        return _weights_grid(LQGSpec, dt, rs, q_rates=q_rates, sigma_ws=sigma_ws)
    if kind == "lqi":  # the grey-box LQG with integral action on the flat output (weight q_int)
        return _weights_grid(LQGSpec, dt, tuple(f / G**2 for f in (0.001, 0.003, 0.01)), "q_int",
                             tuple(wg**2 * f for f in (0.6, 3.0, 12.0)), q_rates=tuple(f / wg**2 for f in (1.7e-5, 1.7e-4)),
                             sigma_ws=sigma_ws[:2])
    if kind == "lqr":  # the LQG on the test arm's model, its observer modelling the arm's sensors
        return [LQRSpec(r=float(r), q_rate=1.7e-5 / wg**2, sigma_w=float(sw), sigma_y=float(sy), sigma_d=float(sd),
                        q_root=float(qr), modes=5, dt=float(dt))
                for r, sw, sy, sd, qr in itertools.product(tuple(f / G**2 for f in (0.006, 0.012)),
                                                           tuple(G * f for f in (0.08, 0.15)), (0.024, 0.04),
                                                           tuple(G * f for f in (0.003, 0.01)), (0.3, 1.0, 3.0))]
    kps = G * np.geomspace(1.2, 20.0, 5)
    kds = 2.0 * inertia * wg * np.geomspace(0.15, 8.0, 5)
    kis = tuple(G * wg * f for f in (0.0, 0.3, 2.0))
    tfs = tuple(max(f / wg, 2.0 * dt) for f in (0.02, 0.1, 0.5))
    return [PIDSpec(kp=float(a), ki=float(c), kd=float(b), tf=float(f), dt=float(dt))
            for a, b, c, f in itertools.product(kps, kds, kis, tfs)]


def damper_grid(base: FlatADRCSpec, gains=(10.0, 30.0, 100.0, 300.0), phases_deg=(-150, -90, -30, 30, 90, 180),
                zetas=(0.15, 0.4)) -> list[FlatADRCSpec]:
    """The mode-2 damper (:mod:`flexarm.controllers.damper`) on top of the flat-output ADRC ``base``:
    ``damper_gain`` [N m/rad] x ``damper_phase`` [rad] x ``damper_zeta`` [-], plus ``base`` itself
    (its own damper and ``design_fit`` dropped: the search's context holds the fit)."""
    if not isinstance(base, FlatADRCSpec) or base.order not in (4, 6):
        raise ConfigError("order", getattr(base, "order", None), "4 or 6 for the mode-2 damper's base ADRC")
    core = base.replace(damper_gain=None, damper_phase=None, damper_zeta=None, design_fit=None)
    out = [core]
    out += [core.replace(damper_gain=float(g), damper_phase=math.radians(ph), damper_zeta=float(z))
            for g, ph, z in itertools.product(gains, phases_deg, zetas)]
    return out
