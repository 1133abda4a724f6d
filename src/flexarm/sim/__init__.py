"""The sampled closed loop on the test arm and its results."""

from .loop import DiscretePlant, discretise, simulate
from .options import SimOptions
from .result import SimulationResult
from .tracking import Tracking

__all__ = ["DiscretePlant", "SimOptions", "SimulationResult", "Tracking", "discretise", "simulate"]
