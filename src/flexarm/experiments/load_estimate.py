"""The tip mass a machine estimates with its arm at rest, before it works.

A machine does not know what its tip carries, but it sits at rest before it works, and what it
reads then shows the load:

- ``"holding"``: the command that holds the arm (the torque-driven test arm's holding torque),
  against what the arm it was designed for needs at the same elevation;
- ``"sag"``: the tip reading minus the root reading (the sensors at rest: a heavier tip sags the
  beam more), against the designed-for arm's at the same elevation; the sensors' own offsets
  (misalignment, a gyro fusion's bias offset) are the same on both and cancel.

The reading's change is turned into a mass by the equivalent model's slope (the model with 1 kg
more at the tip; both readings are nearly linear in the mass): :func:`estimate_tip_mass`.  The
slope is the equivalent model's, the readings are the test arm's, so the estimate of a changed
load is not exact (on the built-in paper arm a few per cent of the change).

:func:`tip_mass_at_rest` is what a design scheduled on the load asks (the ``load_estimate`` of
:class:`~flexarm.controllers.specs.LQRSpec`, through
:attr:`flexarm.controllers.registry.DesignContext.tip_mass_at_rest`); a planned move asks
:func:`estimate_tip_mass` for the plan (:func:`flexarm.experiments.move_plans.move_setup`).
"""

from __future__ import annotations

from ..errors import ConfigError

__all__ = ["LOAD_ESTIMATES", "estimate_tip_mass", "reading_at_rest", "tip_mass_at_rest"]

#: How the unknown tip mass may be estimated at rest (``"none"``: it is not).
LOAD_ESTIMATES = ("none", "holding", "sag")


def _kind(kind: str) -> str:
    if kind not in LOAD_ESTIMATES[1:]:
        raise ConfigError("load_estimate", kind, f"one of {', '.join(LOAD_ESTIMATES[1:])}")
    return kind


def estimate_tip_mass(design, change: float, kind: str = "holding") -> float:
    """The tip mass [kg] beyond the arm of the workspace ``design``'s that explains, at rest, ``change``:

    - ``"holding"``: the holding command minus the nominal arm's holding torque [N m];
    - ``"sag"``: the tip reading minus the root reading, minus the nominal arm's [rad] (the sensors
      at rest: the beam sags more under a heavier tip; what a drive that holds with no command, a
      self-locking screw, still shows).

    The equivalent model with 1 kg more at the tip gives the slope (both are nearly linear in the mass).
    """
    def measure(fit):
        st = fit.static
        return float(st.holding_torque) if kind == "holding" else float(st.angles[2] - st.angles[0])

    _kind(kind)
    nominal = measure(design.fit)
    slope = measure(design.design_model(tip_mass=design.arm.tip_mass + 1.0).fit) - nominal
    if not abs(slope) > 0.0:
        raise ConfigError("load_estimate", kind, "a reading that changes with the tip mass")
    return change / slope


def reading_at_rest(ws, kind: str = "holding") -> float:
    """What ``ws``'s arm shows at rest for the estimate ``kind``: its torque-driven test arm's holding
    torque [N m] (``"holding"``), or its tip reading minus its root reading [rad] (``"sag"``,
    :meth:`~flexarm.experiments.Workspace.readings_at_rest`)."""
    if _kind(kind) == "holding":
        return float(ws.test_arm("torque").holding_torque)
    at_rest = ws.readings_at_rest()
    if at_rest.size != 3:
        raise ConfigError("load_estimate", kind, '"holding" with [sensors] kind = "raw" (the sag is read in tilt angles)')
    return float(at_rest[2] - at_rest[0])


def tip_mass_at_rest(known, plant, kind: str = "holding") -> float:
    """The tip mass [kg] a machine designed for the arm of the workspace ``known`` estimates for the
    arm of the workspace ``plant`` at rest.

    ``plant``'s reading at rest (:func:`reading_at_rest`) minus that of ``known``'s arm at ``plant``'s
    elevation (the machine reads its elevation; ``known`` itself when the elevations agree), turned
    into a mass by :func:`estimate_tip_mass` and added to ``known``'s tip mass (never below 0).
    ``plant`` is ``known``: its own tip mass, exactly.
    """
    _kind(kind)
    if plant is known:
        return float(known.arm.tip_mass)
    ref = known
    if plant.arm.elevation != known.arm.elevation:
        ref = known.at_elevation(plant.arm.elevation)
    if kind == "holding" and ref.arm.drive.is_cylinder and ref.arm.drive.self_locking:
        raise ConfigError("load_estimate", kind, '"sag" on a self-locking cylinder (it holds with no command: '
                                                 'the holding command shows no load)')
    change = reading_at_rest(plant, kind) - reading_at_rest(ref, kind)
    return max(0.0, float(ref.arm.tip_mass) + estimate_tip_mass(ref, change, kind))
