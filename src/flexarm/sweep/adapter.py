"""The one place the sweep calls the experiment: design on the nominal arm, run on a sample's arm.

A deployed controller is designed once, on the arm's file, and then meets whatever machine it is on.
So :func:`design_cases` designs every case on the *nominal* arm (once per worker: the caller keeps
the :class:`Designs`), and :func:`run_sample` runs them on one sample's test arm: its linearised
Hermite arm, torque-driven (or motor-locked for ``free``), hit by the sample's impact, with its
sensors and actuator.

The impact is the same bump on every machine: :func:`experiment_arm` fixes the nominal experiment's
peak force (sized once, on the nominal motor-locked arm, for the file's tip swing, or the file's
``peak_force``) in the arm every sample starts from, so that a sample's place, length or stiffness
of the bump changes what it does, not how hard it is.  A sample that varies
``impact.tip_swing_deg`` has its force sized again on its own motor-locked arm (as the experiment
does); one that varies ``impact.peak_force`` takes that force.
The only thing a controller takes from the sample is its target, the tilt readings at rest (what a
machine holding its pose reads off its sensors), as :mod:`flexarm.tuning` does at its operating
points.  The loop hands the sample's exact holding torque to every controller, as the experiment does.

The library calls are behind these functions only (the experiments' :class:`~flexarm.experiments.Workspace`
of the nominal arm for the designs and of each sample's arm for its test arms and impact, the
registry's specs, :func:`flexarm.sim.simulate` and :func:`flexarm.analysis.metrics.run_metrics`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError

__all__ = ["Designs", "design_cases", "experiment_arm", "run_sample", "sample_metrics", "aimed", "case_table", "known_cases",
           "METRIC_FIELDS", "ROWS_VERSION"]

#: The meaning of a run (what this module runs on a sample, and how); part of a sweep's fingerprint,
#: so that a folder written under another meaning is not resumed.  Raise it when that changes.
ROWS_VERSION = 3
#: The metrics of one run, in the order of the results' columns.
METRIC_FIELDS = ("stable", "diverged", "diverged_time_s", "peak_tip_deg", "settle_3deg_s", "settle_1deg_s",
                 "peak_command", "rms_command", "saturated_fraction", "root_excursion_deg", "peak_torque",
                 "final_tip_offset_deg", "sensor_faults", "safe_mode_s")


def known_cases() -> tuple[str, ...]:
    """Every case of the experiment (:data:`flexarm.controllers.registry.CASES`)."""
    from ..controllers.registry import CASES

    return tuple(CASES)


def case_table(field: str, case: str, gains: str | None):
    """``case``'s spec (:mod:`flexarm.controllers.specs`): the gains file ``gains``'s table (None: the
    packaged file), else the registry's built-in one; checked now, so that a missing table stops the
    sweep before any work.  Workers get the spec itself and need no file."""
    from ..controllers.gains_file import load_gains
    from ..controllers.registry import builtin_spec, resolve_case

    name = resolve_case(case, field).name
    spec = load_gains(gains).spec(name) or builtin_spec(name)
    if spec is None:
        where = gains or "the packaged gains file"
        raise ConfigError(field, case, f"a case with a [{name}] table in {where} (flexarm tune --out)")
    return spec


def spec_record(spec) -> dict:
    """A spec as plain JSON (its type and its gains-file table), for a sweep's fingerprint."""
    return {"type": type(spec).__name__, **spec.to_table()}


@dataclass(eq=False)
class Designs:
    """The cases designed on the nominal arm: ``{name: controller}`` (None for ``free``)."""

    nominal: ArmSpec
    controllers: dict


def design_cases(nominal: ArmSpec, cases: Mapping[str, tuple]) -> Designs:
    """Design every ``{name: (case, spec, gains file)}`` on ``nominal`` (its equivalent model, its
    sensor rate unless the spec has ``dt``, its actuator limit, aimed at its own readings at rest);
    a spec of None is looked up (:func:`case_table`)."""
    from ..experiments import Workspace

    ws = Workspace(nominal)
    controllers = {}
    for name, (case, spec, gains_file) in cases.items():
        spec = case_table("case", case, gains_file) if spec is None else spec
        controllers[name] = ws.controller(spec)
    return Designs(nominal, controllers)


def experiment_arm(nominal: ArmSpec) -> ArmSpec:
    """``nominal`` with its experiment's impact force fixed (module text): the arm every sample's
    dimensions are applied to."""
    from dataclasses import replace

    from ..experiments import Workspace

    force = float(Workspace(nominal).impact.peak_force)
    return replace(nominal, impact=replace(nominal.impact, peak_force=force))


class _Aimed:
    """A designed controller aimed at other absolute angles: it reads ``angles + (its own target -
    theta_ref)``, which is the same deviation ``angles - theta_ref`` its split form acts on (the
    loop protocol of :mod:`flexarm.sim.protocol`).  The designed controller is shared, not copied: runs
    reset it."""

    def __init__(self, controller, theta_ref: np.ndarray):
        self._inner = controller
        self.theta_ref = np.asarray(theta_ref, dtype=float)
        self._shift = np.asarray(controller.theta_ref, dtype=float) - self.theta_ref

    dt = property(lambda self: self._inner.dt)
    u_limit = property(lambda self: self._inner.u_limit)

    def reset(self, angles, u: float = 0.0) -> None:
        self._inner.reset(np.asarray(angles, dtype=float) + self._shift, u)

    def step(self, angles) -> float:
        return self._inner.step(np.asarray(angles, dtype=float) + self._shift)

    def discrete_matrices(self):
        return self._inner.discrete_matrices()

    def __getattr__(self, name):  # state, signals, ...: the designed controller's
        return getattr(self._inner, name)


def aimed(controller, theta_ref):
    """``controller`` aimed at ``theta_ref`` [rad] (3,): its ``with_target`` where it has one, else a
    view that shifts its readings (:class:`_Aimed`)."""
    with_target = getattr(controller, "with_target", None)
    if with_target is not None:
        return with_target(theta_ref)
    return _Aimed(controller, theta_ref)


def run_sample(designs: Designs, arm: ArmSpec, duration: float, names=None) -> dict:
    """Run the designed cases ``names`` (default all) on ``arm``'s test arm; ``{name: SimulationResult}``.

    The impact (:func:`experiment_arm`: the arm's ``peak_force``, or sized for its tip swing on its
    motor-locked arm when it has none), the test arms and their discretisations are built once for
    the sample (its workspace) and shared by its cases.
    """
    from ..experiments import Workspace
    from ..sim import SimOptions, simulate

    names = list(designs.controllers) if names is None else list(names)
    ws = Workspace(arm)
    out = {}
    for name in names:
        controller = designs.controllers[name]
        root = "locked" if controller is None else "torque"
        plant = ws.test_arm(root)
        dt = arm.sensors.dt if controller is None else controller.dt
        if controller is not None:
            controller = aimed(controller, np.array(plant.static_angles))
        out[name] = simulate(ws.discrete(root, dt, arm.actuator.lag), controller, duration, impact=ws.impact, options=SimOptions(name=name))
    return out


def sample_metrics(result) -> dict:
    """``{metric: value}`` of one run, :data:`METRIC_FIELDS`, its ``verdict``
    (:func:`flexarm.analysis.verdict.run_verdict` of the run alone, as ``flexarm simulate --vary``
    gives it), plus the impact's ``impact_peak_force`` [N] (the size it took on this sample's arm)."""
    from ..analysis.metrics import run_metrics
    from ..analysis.verdict import run_verdict

    metrics = run_metrics(result)
    m = metrics.as_dict()
    out = {k: m[k] for k in METRIC_FIELDS}
    out["verdict"] = run_verdict(result, None, metrics).outcome
    out["impact_peak_force"] = float(result.info["impact"]["peak_force"])
    return out
