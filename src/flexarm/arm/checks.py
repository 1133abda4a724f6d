"""The checks of one value of the arm's description, shared by the file's schema
(:mod:`flexarm.arm.schema`) and the specs' ``with_*`` variants (:mod:`flexarm.arm.spec`).

Each ``check(name, value)`` returns the checked value (SI, as given) or raises
:class:`~flexarm.errors.ConfigError` naming the field, the value and what was expected.
"""

from __future__ import annotations

import math
from typing import Any, Callable

from ..errors import ConfigError

__all__ = ["DAMPING_MODELS", "number", "positive", "nonnegative", "check_range", "between", "one_of"]

#: The beam damping models of ``[damping] model`` (:mod:`flexarm.plant.damping_models`).
DAMPING_MODELS = ("modal", "kelvin_voigt", "rayleigh")


def number(name: str, value: Any) -> float:
    """``value`` as a float: a finite real number (not a bool)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(name, value, "a finite number")
    try:
        v = float(value)
    except OverflowError:  # an integer beyond the float range
        raise ConfigError(name, value, "a finite number (this integer is beyond the float range)") from None
    if not math.isfinite(v):
        raise ConfigError(name, value, "a finite number")
    return v


def positive(name: str, value: Any) -> float:
    """A finite number > 0."""
    v = number(name, value)
    if v <= 0.0:
        raise ConfigError(name, value, "a number > 0")
    return v


def nonnegative(name: str, value: Any) -> float:
    """A finite number >= 0."""
    v = number(name, value)
    if v < 0.0:
        raise ConfigError(name, value, "a number >= 0")
    return v


def check_range(name: str, value: Any, low: float, high: float) -> float:
    """A finite number in the closed range [low, high]."""
    v = number(name, value)
    if not low <= v <= high:
        raise ConfigError(name, value, f"a number in [{low:g}, {high:g}]")
    return v


def between(low: float, high: float) -> Callable[[str, Any], float]:
    """A rule for a number in the closed range [low, high]."""
    return lambda name, value: check_range(name, value, low, high)


def one_of(name: str, value: Any, choices: tuple[str, ...]) -> str:
    """One of the strings ``choices``."""
    if not isinstance(value, str) or value not in choices:
        raise ConfigError(name, value, "one of " + ", ".join(f'"{c}"' for c in choices))
    return value
