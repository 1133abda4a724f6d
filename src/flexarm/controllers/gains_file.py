"""The gains file: the tuned controllers' specs as TOML (``data/tuned_gains.toml``), read and checked.

Layout: a comment header (what produced it), then one table per case of the registry
(:data:`flexarm.controllers.registry.CASES`) whose entry takes a table (``pid_tuned``,
``adrc2_tuned``, ``adrc4_tuned``, ``adrc_tuned``, ``lqg_tuned``, ``lqi_tuned``, ``lqr``)::

    [adrc_tuned]            # structure = "model": the model-based ADRC; else the flat-output ADRC
    structure = "model"
    dt = 0.002
    sigma_d = 0.0245
    ...
    [adrc_tuned.result]     # optional: what the search found (a record, not read by the designs)
    arm = "pruning_boom.toml"           # the arm it was tuned for: its name ...
    arm_hash = "57c4c06986f47138"       # ... and flexarm.arm_identity.physical_hash of it
    produced_by = "flexarm tune pruning_boom.toml --controller adrc"
    worst_settle_1deg_s = 3.87

Every table is checked against its spec (:mod:`flexarm.controllers.specs`): types, ranges (the same
rules as the command-line options), required keys; an unknown table or key is refused and the
closest known name is given.

**Provenance**: a table's result record names the arm it was tuned for (``arm``: the file's name,
no folders; ``arm_hash``: :func:`flexarm.arm_identity.physical_hash`, 16 hex digits) and the command
(``produced_by``, no machine paths).  :meth:`GainsFile.provenance` reads them,
:meth:`GainsFile.tuned_elsewhere` lists the tables tuned for an arm other than a given one (the
commands warn and label them "tuned for <arm>").  A table without them has an unknown provenance.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

from ..arm import read_toml
from ..arm_identity import HASH_DIGITS, physical_hash
from ..errors import ConfigError
from .registry import CASES, resolve_case, table_spec
from .specs import ControllerSpec

__all__ = ["GainsFile", "Provenance", "default_gains_path", "drive_gains_path", "load_gains", "parse_gains", "gains_text",
           "write_gains", "PACKAGED", "PACKAGED_DRIVE", "PACKAGED_HYDRAULIC"]

#: The source name of the packaged gains file.
PACKAGED = "<packaged gains>"
#: The source name of the gains packaged for an electric-cylinder arm.
PACKAGED_DRIVE = "<packaged drive gains>"
#: The source name of the gains packaged for a hydraulic-cylinder arm.
PACKAGED_HYDRAULIC = "<packaged hydraulic drive gains>"


@dataclass(frozen=True)
class Provenance:
    """What a table records of where it comes from (None: not recorded).

    Attributes
    ----------
    arm : str or None
        The name of the arm it was tuned for (:func:`flexarm.arm_identity.arm_name`).
    arm_hash : str or None
        :func:`flexarm.arm_identity.physical_hash` of that arm.
    produced_by : str or None
        The command (or the procedure) that produced it.
    """

    arm: str | None = None
    arm_hash: str | None = None
    produced_by: str | None = None

    def matches(self, arm) -> bool | None:
        """Whether the table was tuned for ``arm`` (an ArmSpec); None when no hash is recorded."""
        return None if self.arm_hash is None else self.arm_hash == physical_hash(arm)

    def as_dict(self) -> dict:
        return {"arm": self.arm, "arm_hash": self.arm_hash, "produced_by": self.produced_by}


_HASH = re.compile(f"[0-9a-f]{{{HASH_DIGITS}}}")


@dataclass(frozen=True, eq=False)
class GainsFile:
    """A checked gains file.

    Attributes
    ----------
    source : str
        Its path, or :data:`PACKAGED`.
    specs : Mapping[str, ControllerSpec]
        ``{case: spec}`` in file order.
    results : Mapping[str, dict]
        ``{case: result table}`` for the cases that have one.
    """

    source: str
    specs: Mapping[str, ControllerSpec] = field(default_factory=dict)
    results: Mapping[str, dict] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "specs", MappingProxyType(dict(self.specs)))
        object.__setattr__(self, "results", MappingProxyType(dict(self.results)))

    def spec(self, case: str) -> ControllerSpec | None:
        """The spec of ``case``'s table (None: the file has none)."""
        return self.specs.get(case)

    def with_case(self, case: str, spec: ControllerSpec, result: dict | None = None) -> "GainsFile":
        """A copy with ``case``'s table replaced (or added) by ``spec`` and its ``result`` record."""
        if type(spec) not in resolve_case(case).tables:
            raise ConfigError(f"[{case}]", type(spec).__name__,
                              "one of " + ", ".join(t.__name__ for t in resolve_case(case).tables))
        results = {k: v for k, v in self.results.items() if k != case}
        if result is not None:
            results[case] = dict(result)
        return GainsFile(self.source, {**self.specs, case: spec}, results)

    def only(self, cases) -> "GainsFile":
        """A copy with only the tables of ``cases`` (and their records: their provenance travels)."""
        keep = [c for c in self.specs if c in set(cases)]
        return GainsFile(self.source, {c: self.specs[c] for c in keep},
                         {c: self.results[c] for c in keep if c in self.results})

    def provenance(self, case: str) -> Provenance:
        """What ``case``'s table records of the arm it was tuned for and the command."""
        r = self.results.get(case, {})
        return Provenance(r.get("arm"), r.get("arm_hash"), r.get("produced_by"))

    def tuned_elsewhere(self, arm, cases=None) -> dict[str, Provenance]:
        """``{case: provenance}`` of the tables (of ``cases``, default all) recorded as tuned for an arm
        whose physical content is not ``arm``'s."""
        names = self.specs if cases is None else [c for c in cases if c in self.specs]
        out = {}
        for case in names:
            p = self.provenance(case)
            if p.matches(arm) is False:
                out[case] = p
        return out


def default_gains_path() -> Path:
    """The gains file packaged with flexarm."""
    return Path(str(resources.files("flexarm") / "data" / "tuned_gains.toml"))


def drive_gains_path(drive_type: str = "electric_cylinder") -> Path:
    """The gains file packaged for arms driven by a cylinder of ``drive_type``: tuned on the
    packaged ``cylinder`` example arm (``"electric_cylinder"``) or on the ``hydraulic`` one
    (``"hydraulic_cylinder"``)."""
    name = "drive_gains_hydraulic.toml" if drive_type == "hydraulic_cylinder" else "drive_gains.toml"
    return Path(str(resources.files("flexarm") / "data" / name))


def parse_gains(doc: dict, source: str = "<gains>") -> GainsFile:
    """A :class:`GainsFile` from the parsed TOML ``doc`` (``{case: {key: value, "result": {...}}}``)."""
    tables = [n for n, c in CASES.items() if c.tables]
    specs, results = {}, {}
    for case, table in doc.items():
        if case not in tables:
            close = difflib.get_close_matches(case, tables, n=1)
            hint = f"; did you mean {close[0]}?" if close else ""
            shown = sorted(table) if isinstance(table, dict) else table  # its keys, not every value
            raise ConfigError(f"{source}:[{case}]", shown, f"one of the tables {', '.join(tables)} (unknown table{hint})")

        def where(key: str, case=case) -> str:
            return f"{source}:[{case}]" + (f".{key}" if key else "")

        specs[case] = table_spec(case, table, where)
        result = table.get("result")
        if result is not None:
            if not isinstance(result, dict):
                raise ConfigError(where("result"), result, "a table (the search's record)")
            h = result.get("arm_hash")
            if h is not None and not (isinstance(h, str) and _HASH.fullmatch(h)):
                raise ConfigError(where("result.arm_hash"), h,
                                  f"{HASH_DIGITS} lower-case hex digits (flexarm.arm_identity.physical_hash)")
            for key in ("arm", "produced_by"):
                if result.get(key) is not None and not isinstance(result[key], str):
                    raise ConfigError(where(f"result.{key}"), result[key], "a string")
            results[case] = result
    return GainsFile(source, specs, results)


def load_gains(path: str | Path | None = None, field: str = "gains file") -> GainsFile:
    """The checked gains file at ``path`` (default: the packaged one).

    ``field`` names the file in the errors (the command line passes its option, ``--gains``).

    Raises
    ------
    ConfigError
        When the file does not exist, is a folder or cannot be read, is not TOML, or holds an
        unknown table or key, a missing key, a wrong type or a value out of range.
    """
    p = default_gains_path() if path is None else Path(path)
    source = PACKAGED if path is None else (PACKAGED_DRIVE if p == drive_gains_path() else
                                            PACKAGED_HYDRAULIC if p == drive_gains_path("hydraulic_cylinder") else str(p))
    if path is None and not p.exists():
        return GainsFile(PACKAGED)
    doc = read_toml(p, field, "gains file")  # a regular file, bounded in size, nesting and string length
    return parse_gains(doc, source)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        if math.isnan(v):
            return "nan"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise ConfigError("gains value", v, "a number, string, bool or list")


def gains_text(gains: GainsFile, header: str) -> str:
    """The TOML text of ``gains`` with a ``#`` comment ``header``."""
    lines = ["# " + h for h in header.strip().splitlines()] + [""]
    for case, spec in gains.specs.items():
        lines.append(f"[{case}]")
        lines.extend(f"{k} = {_value(v)}" for k, v in spec.to_table().items())
        result = gains.results.get(case)
        if result:
            lines.append(f"\n[{case}.result]")
            lines.extend(f"{k} = {_value(v)}" for k, v in result.items() if v is not None)
        lines.append("")
    return "\n".join(lines)


def write_gains(path: str | Path, gains: GainsFile, header: str) -> Path:
    """Write ``gains`` to ``path`` (see :func:`gains_text`)."""
    p = Path(path)
    p.write_text(gains_text(gains, header), encoding="utf-8")
    return p
