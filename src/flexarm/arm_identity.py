"""Which arm a result belongs to: a hash of the arm's physical content and a machine-independent name.

A tuned design is tuned for one arm; the gains file records that arm (:mod:`flexarm.controllers.gains_file`)
so that using the design on another arm can be said.  :func:`physical_hash` is the identity:
every value of the :class:`~flexarm.arm.ArmSpec` (the operating elevation, the root, beam and
section, the tip mass, damping, cylinder, actuator, sensors, impact and gravity), *not* its
``source`` (where the file lies) and not the beam's ``elements`` (how finely the test arm is
discretised, not what the arm is).  Two files that describe the same arm in different words (a
comment, key order, ``30`` or ``30.0``, a default written out) hash the same; any physical change
(one digit of one value) changes it.

The hash is the first 16 hex digits of the SHA-256 of the canonical JSON of those values (floats
by their shortest round-trip text, keys sorted), leaving out every value equal to its field's
default: an arm written with a default spelt out hashes as the arm without it, and a new field
added to the arm description with a default that keeps the old physics changes no recorded hash.  :func:`arm_name` is the file's name without its
folders (``<built-in paper arm>`` stays as it is), so that nothing machine-specific is recorded.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from pathlib import PurePath

from .arm import ArmSpec
from .errors import ConfigError

__all__ = ["physical_hash", "arm_name", "is_paper_arm", "HASH_DIGITS"]

#: Hex digits of the hash kept (64 bits).
HASH_DIGITS = 16

#: Fields that are not the arm's physics: where it was read from, what was assumed for it (the
#: values are the arm's; the record of where they came from is not), how finely it is discretised.
_NOT_PHYSICAL = {("source",), ("assumed",), ("beam", "elements")}


def _default(f: dataclasses.Field):
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


def _is_default(value, f: dataclasses.Field) -> bool:
    d = _default(f)
    if d is dataclasses.MISSING:
        return False
    try:
        return bool(value == d) and type(value) is type(d)
    except (TypeError, ValueError):
        return False


def _canonical(value, path=()):
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _canonical(getattr(value, f.name), path + (f.name,))
                for f in dataclasses.fields(value)
                if path + (f.name,) not in _NOT_PHYSICAL and not _is_default(getattr(value, f.name), f)}
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):  # 1000 and 1000.0 are one value
        if not math.isfinite(value):
            return repr(value)
        return float(value) + 0.0  # -0.0 -> 0.0
    if isinstance(value, (tuple, list)):
        return [_canonical(v, path) for v in value]
    try:  # numpy scalars
        return _canonical(value.item(), path)
    except AttributeError:
        raise ConfigError("arm", type(value).__name__, "an ArmSpec of numbers and strings") from None


def physical_hash(arm: ArmSpec) -> str:
    """The identity of ``arm``'s physical content (module text): 16 hex digits."""
    if not isinstance(arm, ArmSpec):
        raise ConfigError("arm", type(arm).__name__, "an ArmSpec (flexarm.load_arm)")
    text = json.dumps(_canonical(arm), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:HASH_DIGITS]


def arm_name(arm: ArmSpec) -> str:
    """``arm``'s name without any folder: its file's name (``pruning_boom.toml``), or its label."""
    src = str(arm.source)
    if src.startswith("<"):
        return src
    return PurePath(src.replace("\\", "/")).name or src


_PAPER_HASH: list[str] = []


def is_paper_arm(arm: ArmSpec) -> bool:
    """Whether ``arm`` is physically the built-in paper arm (the same :func:`physical_hash`): the
    commands print their remarks about the paper only then."""
    if not _PAPER_HASH:
        from .arm import default_arm

        _PAPER_HASH.append(physical_hash(default_arm()))
    return physical_hash(arm) == _PAPER_HASH[0]
