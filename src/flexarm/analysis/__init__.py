"""Analysis of designed controllers: frequency response, margins, stability windows."""

from .frequency import LoopAnalysis, NyquistResponse, gain_window, loop_analysis, loop_response, nyquist_response

__all__ = ["LoopAnalysis", "NyquistResponse", "gain_window", "loop_analysis", "loop_response", "nyquist_response"]
