"""Analysis of designed controllers: frequency response, margins, stability windows."""

from .frequency import LoopAnalysis, bode_plot, gain_window, loop_analysis, loop_response

__all__ = ["LoopAnalysis", "bode_plot", "gain_window", "loop_analysis", "loop_response"]
