"""The values derived from the arm itself.

The rigid arm's holding torque and inertia, the beam's first frequency (estimates), and from them
the defaults of what an arm file may leave out (the actuator's limit, the locked cylinder, the
modal damping), each by a stated rule (:data:`DERIVED_RULES`).
"""

from __future__ import annotations

import math

from ..errors import ConfigError
from .spec import ArmSpec, BeamSpec, RootSpec


#: The rule of the default actuator limit: this fraction of the holding torque (the paper arm's
#: assumed 40 N m is 0.62 of its rigid-arm estimate, 0.60 of its holding torque).
ACTUATOR_LIMIT_FRACTION = 0.6
#: The default locked cylinder: the rigid arm on the spring at this multiple of the beam's first
#: frequency, with this damping ratio (the paper arm's assumed 5e4 N m/rad and 50 N m s/rad follow).
CYLINDER_FREQUENCY_MULTIPLE = 10.0
CYLINDER_DAMPING_RATIO = 0.025

#: How each derived default is found (printed with the value).
DERIVED_RULES = {
    "actuator.torque_limit": f"{ACTUATOR_LIMIT_FRACTION:g} x the holding torque (rigid-arm estimate {{holding:.4g}} N m)",
    "actuator.torque_limit/max": "actuator.max_torque - the holding torque (rigid-arm estimate {holding:.4g} N m)",
    "cylinder.stiffness": f"the rigid arm's inertia about O ({{inertia:.4g}} kg m^2) x ({CYLINDER_FREQUENCY_MULTIPLE:g} x the "
                          "beam's first frequency {omega:.4g} rad/s)^2",
    "cylinder.damping": f"a damping ratio of {CYLINDER_DAMPING_RATIO:g} on the locked rigid mode",
    "damping.modal_ratio": "light structural damping, as calibrated on a bolted aluminium tube; "
                           "measure yours with flexarm identify",
}


def _rigid_inertia(root: "RootSpec", beam: "BeamSpec", tip_mass: float) -> float:
    """The straight arm's moment of inertia about O [kg m^2]."""
    a, b = root.length, root.length + beam.length
    return (root.inertia + root.mass * root.centroid**2 + beam.rhoA * (b**3 - a**3) / 3.0
            + tip_mass * b**2)


def holding_torque_estimate(arm: "ArmSpec") -> float:
    """The torque at O that holds the straight (rigid) arm at its elevation [N m].

    The beam's sag changes it by a few per cent; the equivalent model's static state gives the
    exact one (``fit.static.holding_torque``).
    """
    return _holding(arm.root, arm.beam, arm.tip_mass, arm.elevation, arm.gravity)


def _holding(root, beam, tip_mass, elevation, gravity) -> float:
    lever = (root.mass * root.centroid + beam.mass * (root.length + beam.length / 2.0)
             + tip_mass * (root.length + beam.length))
    return abs(gravity * math.cos(elevation) * lever)


def first_frequency_estimate(arm: "ArmSpec") -> float:
    """The beam's first clamped bending frequency with the tip mass, Rayleigh's estimate [rad/s]."""
    return _omega1(arm.beam, arm.tip_mass)


def _omega1(beam, tip_mass) -> float:
    # 3 EI / L^3 on 0.2427 m_beam + m_tip: exact (3.516^2) without a tip mass, within 1 % with one
    return math.sqrt(3.0 * beam.EI / beam.length**3 / (0.2427 * beam.mass + tip_mass))


def rigid_holding_torque(arm: "ArmSpec") -> float:
    """The torque at O [N m] that holds the arm straight at its elevation (gravity, no sag): the
    estimate the drive's strength is checked against before any work."""
    r, b = arm.root, arm.beam
    lever = r.mass * r.centroid + b.mass * (r.length + b.length / 2.0) + arm.tip_mass * (r.length + b.length)
    return arm.gravity * math.cos(arm.elevation) * lever


def _derived_defaults(root, beam, tip_mass, elevation, gravity, act: dict, cyl: dict) -> dict:
    """The values of the actuator and the locked cylinder the file may leave out, from the arm:
    ``{field: (value, how)}``; a ``max_torque`` below the holding torque is an error here."""
    holding = _holding(root, beam, tip_mass, elevation, gravity)
    out = {}
    if act["max_torque"] is not None:
        if not act["max_torque"] > holding:
            raise ConfigError("actuator.max_torque", act["max_torque"],
                              f"a drive torque above the {holding:.4g} N m that holding the arm at its elevation needs")
        if act["torque_limit"] is not None and holding + act["torque_limit"] > act["max_torque"] * (1 + 1e-9):
            raise ConfigError("actuator.torque_limit", act["torque_limit"],
                              f"at most actuator.max_torque - the holding torque = {act['max_torque'] - holding:.4g} N m")
        out["actuator.torque_limit"] = (act["max_torque"] - holding,
                                        DERIVED_RULES["actuator.torque_limit/max"].format(holding=holding))
    elif holding > 0.0:
        out["actuator.torque_limit"] = (ACTUATOR_LIMIT_FRACTION * holding,
                                        DERIVED_RULES["actuator.torque_limit"].format(holding=holding))
    else:  # a vertical arm needs no holding torque: the limit must be given
        if act["torque_limit"] is None:
            raise ConfigError("actuator.torque_limit", None, "a value (the arm needs no holding torque at this "
                                                             "elevation to derive it from)")
    inertia = _rigid_inertia(root, beam, tip_mass)
    omega = _omega1(beam, tip_mass)
    stiffness = cyl["stiffness"] if cyl["stiffness"] is not None else inertia * (CYLINDER_FREQUENCY_MULTIPLE * omega) ** 2
    out["cylinder.stiffness"] = (stiffness, DERIVED_RULES["cylinder.stiffness"].format(inertia=inertia, omega=omega))
    out["cylinder.damping"] = (2.0 * CYLINDER_DAMPING_RATIO * math.sqrt(stiffness * inertia),
                               DERIVED_RULES["cylinder.damping"])
    return out
