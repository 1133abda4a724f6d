"""The sweep's spec: a TOML file validated into a frozen :class:`SweepSpec` before any work is done.

::

    arm = "my_arm.toml"           # optional (relative to the spec's folder): the built-in paper arm without it
    gains = "tuned_gains.toml"    # optional: the gains file of the tuned cases (default: the packaged one)
    cases = ["adrc_paper", "adrc_tuned", { case = "adrc_tuned", gains = "other.toml", name = "adrc_other" }]
    samples = 2000                # optional with grids only (default: one per grid point)
    seed = 1                      # optional, default 0
    duration = 20.0               # simulated time per run [s], optional, default 20
    [vary]                        # each one of grid = [...], uniform = [lo, hi], normal = [mean, sd], choice = [...]
    tip_mass = { uniform = [0.0, 0.5] }
    [pass]                        # upper bounds on metrics; a pass is always also stable
    settle_1deg_s = 5.0

Grid dimensions make a full factorial (the first listed varies slowest); sample ``i`` sits at grid
point ``i mod G``, so ``samples`` must be a multiple of the ``G`` grid points and each point gets
``samples / G`` draws of the random dimensions.  A ``normal`` is truncated at 5 standard
deviations, which must lie inside the dimension's admissible range.  Every error names the field,
the value and what was expected (:class:`flexarm.errors.ConfigError`).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Mapping

from ..arm import ArmSpec, default_arm, load_arm, parse_toml, read_toml
from ..errors import ConfigError
from .adapter import ROWS_VERSION, case_table, known_cases, spec_record
from .dimensions import EXCLUSIVE, dimension

__all__ = ["Distribution", "CaseEntry", "PassCriteria", "SweepSpec", "load_spec", "parse_spec",
           "DISTRIBUTIONS", "BOUNDED_METRICS", "NORMAL_TRUNCATION"]

#: The forms of a dimension's values.
DISTRIBUTIONS = ("grid", "uniform", "normal", "choice")
#: A normal draw beyond this many standard deviations is drawn again.
NORMAL_TRUNCATION = 5.0
#: Metrics a ``[pass]`` table may bound from above (``final_tip_offset_deg``: its magnitude).
BOUNDED_METRICS = ("settle_1deg_s", "settle_3deg_s", "peak_tip_deg", "peak_command", "rms_command",
                   "saturated_fraction", "root_excursion_deg", "peak_torque", "final_tip_offset_deg")
_KEYS = ("arm", "gains", "cases", "samples", "seed", "duration", "vary", "pass")
MAX_SAMPLES = 10_000_000
MAX_VALUES = 100_000


@dataclass(frozen=True)
class Distribution:
    """How one dimension's values are made: ``kind`` of :data:`DISTRIBUTIONS` and its numbers
    (``grid``/``choice``: the values; ``uniform``: ``(low, high)``; ``normal``: ``(mean, sd)``)."""

    kind: str
    values: tuple


@dataclass(frozen=True)
class CaseEntry:
    """One case of the sweep: its results' label, the registry case and its spec.

    ``table`` is the case's spec (:mod:`flexarm.controllers.specs`), read from ``gains`` or the
    registry's built-in one, so that workers need no file.
    """

    name: str
    case: str
    gains: str | None
    table: object = field(default=None, compare=False)


@dataclass(frozen=True)
class PassCriteria:
    """A run passes when it is stable and every bounded metric is at most its bound."""

    bounds: tuple[tuple[str, float], ...] = ()

    def passed(self, metrics: Mapping) -> bool:
        """``metrics`` (a :class:`~flexarm.analysis.metrics.RunMetrics` dict) meet the criteria (a
        non-finite metric never meets a bound)."""
        if not metrics.get("stable", False):
            return False
        for name, bound in self.bounds:
            value = float(metrics[name])
            if name == "final_tip_offset_deg":
                value = abs(value)
            if not value <= bound:
                return False
        return True

    def as_dict(self) -> dict:
        return {"stable": True, **dict(self.bounds)}


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep (module text).  ``arm`` is the nominal arm every controller is designed on."""

    source: str
    arm_path: str | None
    arm: ArmSpec
    cases: tuple[CaseEntry, ...]
    samples: int
    seed: int
    duration: float
    vary: tuple[tuple[str, Distribution], ...]
    criteria: PassCriteria

    @property
    def dimensions(self) -> tuple[str, ...]:
        """The varied dimensions, in the spec's order."""
        return tuple(name for name, _ in self.vary)

    @property
    def grid(self) -> tuple[tuple[str, tuple], ...]:
        """The grid dimensions and their values (the first varies slowest)."""
        return tuple((name, d.values) for name, d in self.vary if d.kind == "grid")

    @property
    def grid_points(self) -> int:
        return math.prod(len(v) for _, v in self.grid)

    def canonical(self) -> dict:
        """Everything that decides the rows, as plain JSON (the arm by its values, not its path)."""
        return {
            "arm": self.arm_path, "arm_values": repr(replace(self.arm, source="")),
            "cases": [{"name": c.name, "case": c.case, "spec": spec_record(c.table)} for c in self.cases],
            "samples": self.samples, "seed": self.seed, "duration": self.duration,
            "vary": {name: {d.kind: list(d.values)} for name, d in self.vary},
            "pass": self.criteria.as_dict(),
        }

    def fingerprint(self) -> str:
        """A hash of :meth:`canonical` without ``samples`` (a folder can be extended by more samples
        of the same sweep, whose first rows do not change) and with the rows' meaning
        (:data:`~.adapter.ROWS_VERSION`)."""
        doc = {k: v for k, v in self.canonical().items() if k not in ("samples", "arm")}
        doc["rows_version"] = ROWS_VERSION
        return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _number(field_: str, value, expected: str = "a finite number") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(field_, value, expected)
    return float(value)


def _whole(field_: str, value, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise ConfigError(field_, value, f"a whole number in [{low}, {high}]")
    return value


def _distribution(name: str, table) -> Distribution:
    field_ = f"vary.{name}"
    dim = dimension(f"[vary] key {name!r}", name)
    forms = " = [...], ".join(DISTRIBUTIONS) + " = [...]"
    if not isinstance(table, dict) or len(table) != 1 or next(iter(table)) not in DISTRIBUTIONS:
        raise ConfigError(field_, table, f"a table with one of {forms}")
    kind, raw = next(iter(table.items()))
    field_ = f"{field_}.{kind}"
    if not isinstance(raw, list) or not raw:
        raise ConfigError(field_, raw, "a non-empty list of numbers")
    if dim.integer and kind not in ("grid", "choice"):
        raise ConfigError(field_, raw, f"grid or choice of whole numbers ({name} is a whole number)")
    if kind in ("grid", "choice"):
        if len(raw) > MAX_VALUES:
            raise ConfigError(field_, f"{len(raw)} values", f"at most {MAX_VALUES} values")
        return Distribution(kind, tuple(dim.check(f"{field_}[{i}]", v) for i, v in enumerate(raw)))
    if len(raw) != 2:
        raise ConfigError(field_, raw, "[low, high]" if kind == "uniform" else "[mean, standard deviation]")
    a, b = (_number(f"{field_}[{i}]", v) for i, v in enumerate(raw))
    if kind == "uniform":
        if not a < b:
            raise ConfigError(field_, raw, "[low, high] with low < high")
        dim.check(f"{field_}[0]", a)
        dim.check(f"{field_}[1]", b)
        return Distribution(kind, (a, b))
    k = NORMAL_TRUNCATION
    if not b > 0 or not (dim.admits(a - k * b) and dim.admits(a + k * b)):
        raise ConfigError(field_, raw, f"[mean, sd > 0] with mean +- {k:g} sd inside {dim.range_text} "
                                       f"(draws are truncated at {k:g} sd; use uniform near a bound)")
    return Distribution(kind, (a, b))


def _case(i: int, entry, gains: Path | None, base: Path, seen: set) -> CaseEntry:
    field_ = f"cases[{i}]"
    if isinstance(entry, str):
        case, name, path = entry, entry, gains
    elif isinstance(entry, dict):
        unknown = set(entry) - {"case", "gains", "name"}
        if unknown or "case" not in entry:
            raise ConfigError(field_, entry, "a case name, or a table with case and optional gains, name")
        case = entry["case"]
        name = entry.get("name", case)
        path = _path(f"{field_}.gains", entry["gains"], base) if "gains" in entry else gains
        if not isinstance(name, str) or not name.isidentifier():
            raise ConfigError(f"{field_}.name", name, "a name of letters, digits and _")
    else:
        raise ConfigError(field_, entry, "a case name, or a table with case and optional gains, name")
    if case not in known_cases():
        raise ConfigError(f"{field_}", case, f"one of the cases {', '.join(known_cases())}")
    if name in seen:
        raise ConfigError(f"{field_}.name", name, "a name no other case of the sweep has")
    seen.add(name)
    table = case_table(f"{field_}", case, None if path is None else str(path))
    return CaseEntry(name, case, None if path is None else str(path), table)


def _path(field_: str, value, base: Path) -> Path:
    if not isinstance(value, str) or not value:
        raise ConfigError(field_, value, "a file path (relative to the spec's folder)")
    p = Path(value).expanduser()
    p = p if p.is_absolute() else base / p
    if not p.is_file():
        raise ConfigError(field_, value, f"an existing file ({p} is not one)")
    return p.resolve()


def parse_spec(text: str, source: str = "<string>", base: str | Path = ".") -> SweepSpec:
    """Validate the text of a spec; relative paths are read from ``base``.

    Raises
    ------
    ConfigError
        The first thing wrong, in one line.
    """
    return _spec_from(parse_toml(text, "spec", source, "sweep spec"), source, base)


def _spec_from(doc: dict, source: str, base: str | Path) -> SweepSpec:
    base = Path(base)
    for key in doc:
        if key not in _KEYS:
            raise ConfigError(key, doc[key], f"one of the keys {', '.join(_KEYS)} (unknown key)")
    arm_path = _path("arm", doc["arm"], base) if "arm" in doc else None
    arm = load_arm(arm_path) if arm_path is not None else default_arm()
    gains = _path("gains", doc["gains"], base) if "gains" in doc else None
    raw_cases = doc.get("cases")
    if not isinstance(raw_cases, list) or not raw_cases:
        raise ConfigError("cases", raw_cases, "a non-empty list of cases (for example [\"adrc_paper\"])")
    seen: set = set()
    cases = tuple(_case(i, c, gains, base, seen) for i, c in enumerate(raw_cases))
    seed = _whole("seed", doc.get("seed", 0), 0, 2**63 - 1)
    duration = _number("duration", doc.get("duration", 20.0), "a duration in [0.1, 3600] s")
    if not 0.1 <= duration <= 3600.0:
        raise ConfigError("duration", duration, "a duration in [0.1, 3600] s")
    vary_doc = doc.get("vary", {})
    if not isinstance(vary_doc, dict):
        raise ConfigError("[vary]", vary_doc, "a table of dimensions")
    vary = tuple((name, _distribution(name, t)) for name, t in vary_doc.items())
    for a, b in EXCLUSIVE:
        if a in vary_doc and b in vary_doc:
            raise ConfigError(f"vary.{b}", vary_doc[b], f"no value: {a} is varied, and both set the impact's size")
    grid_points = math.prod(len(d.values) for _, d in vary if d.kind == "grid")
    random = any(d.kind != "grid" for _, d in vary)
    if "samples" in doc:
        samples = _whole("samples", doc["samples"], 1, MAX_SAMPLES)
    elif grid_points > 1 and not random:
        samples = grid_points
    else:
        raise ConfigError("samples", None, "a number of samples (the key is missing)")
    if samples % grid_points:
        raise ConfigError("samples", samples, f"a multiple of the grid's {grid_points} points")
    criteria = _criteria(doc.get("pass", {}))
    return SweepSpec(source, None if arm_path is None else str(arm_path), arm, cases, samples, seed, duration,
                     vary, criteria)


def _criteria(table) -> PassCriteria:
    if not isinstance(table, dict):
        raise ConfigError("[pass]", table, "a table of metric bounds")
    bounds = []
    for name, value in table.items():
        if name == "stable":
            if value is not True:
                raise ConfigError("pass.stable", value, "true (a pass is always stable)")
            continue
        if name not in BOUNDED_METRICS:
            raise ConfigError(f"pass.{name}", value, f"one of the metrics stable, {', '.join(BOUNDED_METRICS)}")
        bound = _number(f"pass.{name}", value, "an upper bound >= 0")
        if bound < 0:
            raise ConfigError(f"pass.{name}", value, "an upper bound >= 0")
        bounds.append((name, bound))
    return PassCriteria(tuple(bounds))


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a spec file (relative paths in it are read from its folder)."""
    p = Path(path)
    doc = read_toml(p, "spec", "sweep spec")  # a regular file, bounded in size, nesting and string length
    return _spec_from(doc, str(p), p.resolve().parent)
