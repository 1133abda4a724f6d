"""flexarm: make long flexible arms stop shaking.

The pipeline (data flows one way)::

    load_arm ─> ArmSpec ─┬─> beam_modes, static_sag, sensor_placement          (flexarm.beam)
                         ├─> fit_equivalent ─> EquivalentFit(.linear: LinearModel) (flexarm.equivalent)
                         │       └─> flat_output ─> FlatOutput                    (flexarm.flatness)
                         │             └─> design_adrc / design_pid ─> controller  (flexarm.controllers)
                         ├─> build_linearised_arm ─> LinearisedArm                             (flexarm.plant)
                         └─> simulate ─> SimulationResult                          (flexarm.sim)
                                   └─> run_metrics, loop_analysis, nyquist_response (flexarm.analysis)
    Workspace(arm) ─> run_case, compare ─> CompareResult                            (flexarm.experiments)
    any of these ─> run_plot, bode_plot, nyquist_plot, mode_shapes_plot ─> Figure   (flexarm.plots)

The names below are imported lazily, so ``import flexarm`` stays cheap (sympy and numba load
only when the stage that needs them is used).
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_EXPORTS = {
    # the arm
    "ArmSpec": "flexarm.arm", "load_arm": "flexarm.arm", "default_arm": "flexarm.arm",
    "parse_arm": "flexarm.arm", "Section": "flexarm.arm",
    # errors
    "FlexArmError": "flexarm.errors", "ConfigError": "flexarm.errors", "PhysicsError": "flexarm.errors",
    "FitError": "flexarm.errors", "NotFlatError": "flexarm.errors", "DivergenceError": "flexarm.errors",
    # beam
    "beam_modes": "flexarm.beam", "fem_modes": "flexarm.beam", "static_sag": "flexarm.beam",
    "sensor_placement": "flexarm.beam",
    # equivalent model and linear models
    "fit_equivalent": "flexarm.equivalent", "EquivalentModel": "flexarm.equivalent",
    "static_state": "flexarm.equivalent", "linearize": "flexarm.equivalent",
    "LinearModel": "flexarm.linear",
    # flat output and controllers
    "flat_output": "flexarm.flatness", "FlatOutput": "flexarm.flatness",
    "design_adrc": "flexarm.controllers", "design_pid": "flexarm.controllers",
    "design_pid_tuned": "flexarm.controllers", "PAPER_ADRC": "flexarm.controllers",
    "PAPER_PID": "flexarm.controllers",
    # test arm, simulation, analysis
    "build_linearised_arm": "flexarm.plant", "simulate": "flexarm.sim", "SimulationResult": "flexarm.sim",
    "SimOptions": "flexarm.sim",
    # the experiments on one arm
    "Workspace": "flexarm.experiments", "run_case": "flexarm.experiments", "compare": "flexarm.experiments",
    "CompareOptions": "flexarm.experiments",
    "impact_experiment": "flexarm.experiments",
    "run_metrics": "flexarm.analysis.metrics", "loop_analysis": "flexarm.analysis.frequency",
    "nyquist_response": "flexarm.analysis.nyquist",
    # figures (matplotlib only when one is drawn)
    "run_plot": "flexarm.plots", "tip_overlay_plot": "flexarm.plots", "bode_plot": "flexarm.plots",
    "nyquist_plot": "flexarm.plots", "mode_shapes_plot": "flexarm.plots",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flexarm' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return __all__
