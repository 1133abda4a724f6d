"""A time-varying target and feedforward for the sampled loop (a planned move).

Without it the loop's controllers hold the constant target ``controller.theta_ref``.  With a
:class:`Tracking`, sample ``k`` of the loop uses::

    y[k]      = meas[k] - theta_ref - angles[k]            (the tracking error)
    u_raw[k]  = u_ff[k] + Cc x_c[k] + Dy y[k]
    u[k]      = clip(u_raw[k], +-u_limit)
    x_c[k+1]  = Ac x_c[k] + By y[k] + Bu (u[k] - u_ff[k])

so every linear controller (ADRC, PID, LQG) works on the deviation from the planned trajectory:
for an observer-based design this is the observer of the absolute state, fed the whole input,
with the reference's own state subtracted (exact when the reference is a trajectory of the
observer's model, as a flat plan of the design model is); the ADRC's extended state then
estimates only what the plan did not foresee.  Past the last sample the last values hold.
The reference loop (``method="reference"``) calls ``controller.step(meas - angles[k])`` and adds
``u_ff[k]``, which is the same while no limit is reached.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = ["Tracking"]


@dataclass(frozen=True)
class Tracking:
    """The planned deviation of the three tilt readings and the feedforward, per sample.

    Attributes
    ----------
    angles : numpy.ndarray
        ``(m, 3)`` target readings at sample ``k`` minus the controller's ``theta_ref`` [rad].
    u_ff : numpy.ndarray
        ``(m,)`` feedforward at sample ``k``, in the controller's command: the torque increment
        [N m], or on a plant driven by an electric cylinder the duty [-] (the drive step of
        :mod:`flexarm.plant.drive_step` then takes ``u`` with it, as the controller's own).
    """

    angles: np.ndarray
    u_ff: np.ndarray

    def __post_init__(self):
        a = np.ascontiguousarray(self.angles, dtype=float)
        u = np.ascontiguousarray(self.u_ff, dtype=float).reshape(-1)
        if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] < 1 or u.shape != (a.shape[0],):
            raise ConfigError("tracking", (np.shape(self.angles), np.shape(self.u_ff)),
                              "angles (m, 3) [rad] and u_ff (m,) [command], m >= 1")
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(u))):
            raise ConfigError("tracking", "non-finite", "finite target angles and feedforward")
        object.__setattr__(self, "angles", a)
        object.__setattr__(self, "u_ff", u)

    def padded(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Both arrays for samples ``0..n-1`` (cut, or the last value held)."""
        m = self.u_ff.shape[0]
        idx = np.minimum(np.arange(n), m - 1)
        return np.ascontiguousarray(self.angles[idx]), np.ascontiguousarray(self.u_ff[idx])
