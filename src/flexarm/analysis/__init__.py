"""Analysis of designed controllers: frequency response, margins, stability windows."""

from .frequency import LoopAnalysis, gain_window, loop_analysis
from .load_offset import load_offset
from .loop_response import loop_response
from .nyquist import NyquistResponse, nyquist_response

__all__ = ["LoopAnalysis", "NyquistResponse", "gain_window", "load_offset", "loop_analysis", "loop_response",
           "nyquist_response"]
