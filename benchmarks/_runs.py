"""Formatting shared by the sensor benchmarks (a script's folder is on its path: ``from _runs import ...``)."""

import math


def cell(m) -> str:
    if not m.stable:
        return "unstable"
    if math.isinf(m.settle_1deg_s):
        return "inf"
    return f"{m.settle_1deg_s:.2f}/{m.peak_command:.0f}"


def settle(m) -> float:
    return m.settle_1deg_s if m.stable else math.inf
