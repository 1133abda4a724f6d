"""Exceptions raised by flexarm.

Every error a user can cause names the field, the value and what was expected,
in one line (a long value is cut, :data:`MAX_SHOWN`).  The CLI prints ``str(error)`` and exits with
status 2; the other statuses are in :data:`flexarm.cli.EXIT_CODES`.  Every error pickles (a
worker process of ``tune`` sends it back to the parent unchanged).
"""

from __future__ import annotations

__all__ = [
    "FlexArmError",
    "ConfigError",
    "PhysicsError",
    "FitError",
    "NotFlatError",
    "DivergenceError",
    "InputTypeError",
]


class FlexArmError(Exception):
    """Base class of every error flexarm raises on purpose."""


class ConfigError(FlexArmError, ValueError):
    """An arm file or a parameter is missing, misspelt, of the wrong type or out of range."""

    def __init__(self, field: str, value: object, expected: str):
        self.field = field
        self.value = value
        self.expected = expected
        super().__init__(f"{field} = {_show(value)}: expected {expected}")

    def __reduce__(self):
        # Rebuild from the three fields (the default reduce passes only the message, which the
        # three-argument ``__init__`` cannot take), so a worker process can send the error back.
        return (type(self), (self.field, _picklable(self.value), self.expected))


class InputTypeError(FlexArmError, TypeError):
    """A value of the wrong *type* handed to a library call (a string, a dict, a complex number or
    an object array where numbers are expected); same one-line form as :class:`ConfigError`."""

    def __init__(self, field: str, value: object, expected: str):
        self.field = field
        self.value = value
        self.expected = expected
        super().__init__(f"{field} = {_show(value)}: expected {expected}")

    def __reduce__(self):
        # Rebuild from the three fields (the default reduce passes only the message, which the
        # three-argument ``__init__`` cannot take), so a worker process can send the error back.
        return (type(self), (self.field, _picklable(self.value), self.expected))


def _show(value: object) -> str:
    """A value as the user wrote it: plain numbers (no numpy repr), quoted strings."""
    try:
        import numpy as np

        if isinstance(value, np.generic):
            value = value.item()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(value, float) and len(repr(value)) > 12:
        return f"{value:.6g}"
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**15:
        return f"{value:.6g}" if abs(value) < 2**1024 else f"<an integer of {len(str(abs(value)))} digits>"
    shown = repr(value)
    if len(shown) > MAX_SHOWN:
        shown = f"{shown[:MAX_SHOWN // 2]}...{shown[-MAX_SHOWN // 4:]} ({len(shown)} characters)"
    return shown


def _picklable(value: object) -> object:
    """*value* itself if it pickles, else the text the message shows (a lambda, an open file)."""
    import pickle

    try:
        pickle.dumps(value)
    except Exception:  # noqa: BLE001 - any failure to pickle
        return _Shown(_show(value))
    return value


class _Shown(str):
    """A value already in shown form: :func:`_show` prints it as is, not quoted again."""

    def __repr__(self) -> str:
        return str(self)


#: The longest value an error message shows [characters]; a longer one is cut.
MAX_SHOWN = 120


class PhysicsError(FlexArmError, ValueError):
    """The described arm is not physical (for example a section with no material)."""


class FitError(FlexArmError, RuntimeError):
    """The equivalent-model fit has no admissible solution or did not converge."""


class NotFlatError(FlexArmError, ValueError):
    """A linear model is not differentially flat (not controllable) from its input."""


class DivergenceError(FlexArmError, RuntimeError):
    """A simulation or an iterative solver diverged."""
