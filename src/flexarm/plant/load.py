"""An unknown load hung at the tip: the static disturbance a controller must live with.

The robustness set changes the tip mass, but the experiment hands every controller the exact
holding torque of each point; on a machine the extra weight is unknown.  Its static effect on the
torque-driven test arm is a constant force at the tip along the beam's upward normal,
``-m g cos(theta_tip)`` [N] (``theta_tip`` the tip's static elevation); its inertia is left out.
:func:`flexarm.analysis.load_offset.load_offset` turns it into the static tilt error of a loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..arm import ArmSpec
from ..errors import ConfigError
from .build import build_linearised_arm
from .linearised import LinearisedArm

__all__ = ["TipLoad", "tip_load"]


@dataclass(frozen=True, eq=False)
class TipLoad:
    """``test_arm`` (torque-driven, force point at the tip) and the ``force`` [N] of ``mass`` [kg]."""

    test_arm: LinearisedArm
    mass: float
    force: float

    @property
    def generalised_force(self):
        """The load's generalised force in the test arm's coordinates [N m or N per coordinate]."""
        return self.force * self.test_arm.B_force


def tip_load(arm: ArmSpec, mass: float) -> TipLoad:
    """The static tip load of an extra ``mass`` [kg] at the tip of ``arm``'s torque-driven test arm."""
    if not (isinstance(mass, (int, float)) and math.isfinite(mass) and mass >= 0):
        raise ConfigError("load mass", mass, "a mass >= 0 kg")
    ta = build_linearised_arm(arm, "torque", force_position=arm.beam.length)
    return TipLoad(ta, mass, -mass * arm.gravity * math.cos(float(ta.static_angles[2])))
