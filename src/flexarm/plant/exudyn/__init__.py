"""The arm in Exudyn: a second, independent, geometrically exact plant (rigid rod, ANCF cable beam).

``ArmSystem(arm, root, damping, force_position, options)`` builds the multibody system
(:mod:`.model`; the co-rotated modal / Rayleigh damping :mod:`.damping`, the cylinder drive and the
rocking chassis :mod:`.drive`, the inertial sensors' readings :mod:`.inertial`);
:meth:`ArmSystem.solve_static` is Exudyn's static sag, :meth:`ArmSystem.frequencies` its linearised
frequencies, and :func:`run_sampled` a dynamic run with a per-sample callback (the closed loop
around it is :mod:`flexarm.sim.exudyn_loop`).  ``exudyn`` is an optional dependency:
:func:`require_exudyn` raises a one-line :class:`flexarm.errors.ConfigError` without it.
"""

from .model import ArmSystem, ExudynStatics
from .options import EXUDYN_VERSION, ExudynOptions, exudyn_available, require_exudyn
from .run import ExudynRun, run_sampled

__all__ = ["EXUDYN_VERSION", "ArmSystem", "ExudynOptions", "ExudynStatics", "ExudynRun", "exudyn_available",
           "require_exudyn", "run_sampled"]
