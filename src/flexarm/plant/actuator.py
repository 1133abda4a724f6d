"""The torque actuator at O: a limit about the holding torque and an optional first-order lag.

The command ``u`` [N m] is the torque increment ``tau - tau_s``.  The actuator clips it to
``+-torque_limit`` and, with ``lag > 0``, delivers ``T_lag tau_a' + tau_a = u_clipped``.  The lag
becomes one extra state of the plant, discretised exactly with it (zero-order hold of the command).
A real electric cylinder is also rate-limited and not backdrivable; that is not modelled.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError

__all__ = ["Actuator", "actuator_from_arm"]


@dataclass(frozen=True)
class Actuator:
    """Torque actuator.

    Attributes
    ----------
    torque_limit : float
        +- limit of the torque increment [N m]; ``inf`` for none.
    lag : float
        First-order time constant [s]; 0 is ideal.
    """

    torque_limit: float = np.inf
    lag: float = 0.0

    def __post_init__(self):
        if not self.torque_limit > 0.0:
            raise ConfigError("actuator.torque_limit", self.torque_limit, "a limit > 0 N m (inf for none)")
        if not (np.isfinite(self.lag) and self.lag >= 0.0):
            raise ConfigError("actuator.lag", self.lag, "a time constant >= 0 s")

    def clip(self, u: float) -> float:
        """The command after the limit [N m]."""
        return float(min(max(u, -self.torque_limit), self.torque_limit))


def actuator_from_arm(arm: ArmSpec) -> Actuator:
    """The arm file's ``[actuator]``."""
    return Actuator(arm.actuator.torque_limit, arm.actuator.lag)
