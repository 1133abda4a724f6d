"""The sampled closed loop on the test arm, its results and the paper's scenarios."""

from .loop import DiscretePlant, discretise, simulate
from .result import SimulationResult
from .scenarios import CASES, impact_experiment, run_case, size_impact

__all__ = ["CASES", "DiscretePlant", "SimulationResult", "discretise", "impact_experiment", "run_case",
           "simulate", "size_impact"]
