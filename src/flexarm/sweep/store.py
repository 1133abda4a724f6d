"""The sweep's folder: its manifest and its rows, streamed to Parquet as batches finish.

Layout::

    DIR/sweep.json            the spec as run (canonical form), its fingerprint, the flexarm version
    DIR/rows/part-*.parquet   one file per finished batch (pyarrow), each written whole to a
                              temporary name and renamed, so a killed sweep leaves only whole files
    DIR/summary.json, *.png   the summary (written by :mod:`.summary` and :mod:`.figures`)

Resuming: a folder that holds the same sweep (same fingerprint) is continued: the samples found in
its files are not run again, and the batches that were running when it was killed are run from the
start (their rows were never written).  Every sample's rows are in one file, so a sample is either
wholly there or not at all.  A folder of another sweep, or any other non-empty folder, is refused.
"""

from __future__ import annotations

import contextlib
import json
import os
import uuid
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import ConfigError
from .adapter import METRIC_FIELDS
from .dimensions import DIMENSIONS
from .job import OUTPUT_COLUMNS
from .sampling import input_columns
from .spec import SweepSpec

__all__ = ["ResultStore", "row_schema", "write_json_atomic", "MANIFEST", "ROWS"]

MANIFEST = "sweep.json"
ROWS = "rows"


def row_schema(spec: SweepSpec) -> pa.Schema:
    """The columns of a row: ``sample``, ``case``, the inputs, :data:`~.job.OUTPUT_COLUMNS`."""
    fields = [pa.field("sample", pa.int64(), nullable=False), pa.field("case", pa.string(), nullable=False)]
    fields += [pa.field(n, pa.int64() if DIMENSIONS[n].integer else pa.float64(), nullable=False)
               for n in input_columns(spec)]
    for name in OUTPUT_COLUMNS:
        if name in ("stable", "diverged", "passed"):
            fields.append(pa.field(name, pa.bool_(), nullable=False))
        elif name in ("error", "verdict"):  # verdict: null for a sample that failed before its run
            fields.append(pa.field(name, pa.string()))
        else:
            assert name == "impact_peak_force" or name in METRIC_FIELDS
            fields.append(pa.field(name, pa.float64(), nullable=False))
    return pa.schema(fields)


def write_json_atomic(path: Path, payload: dict) -> Path:
    """``payload`` as JSON at ``path``, through a temporary file renamed over it."""
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        tmp.write_text(json.dumps(payload, indent=2, allow_nan=False) + "\n", encoding="utf-8")
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
    return path


class ResultStore:
    """The rows of one sweep in its folder (module text); open it with :meth:`open`."""

    def __init__(self, folder: Path, spec: SweepSpec):
        self.folder = Path(folder)
        self.spec = spec
        self.schema = row_schema(spec)

    @property
    def rows_folder(self) -> Path:
        return self.folder / ROWS

    @classmethod
    def check(cls, folder: str | Path, spec: SweepSpec) -> set[int]:
        """Refuse, before any work, a folder that cannot hold this sweep (``--out`` errors, or more
        samples in it than the spec asks); the samples it holds."""
        folder = Path(folder)
        if folder.exists() and not folder.is_dir():
            raise ConfigError("--out", str(folder), "a folder (a file of that name exists)")
        if not folder.resolve().parent.is_dir():
            raise ConfigError("--out", str(folder), f"a folder whose parent {folder.resolve().parent} exists")
        manifest = folder / MANIFEST
        if manifest.is_file():
            try:
                held = json.loads(manifest.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise ConfigError("--out", str(folder), f"a folder with a readable {MANIFEST} ({exc})") from None
            if held.get("fingerprint") != spec.fingerprint():
                raise ConfigError("--out", str(folder), f"a new folder, or one of this sweep (it holds sweep "
                                                        f"{held.get('fingerprint')} of {held.get('source')}, "
                                                        f"this is {spec.fingerprint()})")
        elif folder.is_dir() and any(folder.iterdir()):
            raise ConfigError("--out", str(folder), f"a new or empty folder, or one of this sweep (it has no {MANIFEST})")
        done = cls(folder, spec).done_samples() if (folder / ROWS).is_dir() else set()
        if done and max(done) >= spec.samples:
            raise ConfigError("samples", spec.samples, f"at least {max(done) + 1} (the folder holds that many)")
        return done

    @classmethod
    def open(cls, folder: str | Path, spec: SweepSpec) -> "ResultStore":
        """The store of ``spec`` in ``folder``: created, or continued when it holds this sweep."""
        cls.check(folder, spec)
        folder = Path(folder)
        store = cls(folder, spec)
        try:
            store.rows_folder.mkdir(parents=True, exist_ok=True)
            for stale in store.rows_folder.glob(".*.tmp"):
                stale.unlink()
            if not (folder / MANIFEST).is_file():
                write_json_atomic(folder / MANIFEST, {"fingerprint": spec.fingerprint(), "source": spec.source,
                                                      "spec": spec.canonical(), "flexarm": _version()})
        except OSError as exc:
            raise ConfigError("--out", str(folder), f"a folder that can be written ({exc.strerror})") from None
        return store

    def parts(self) -> list[Path]:
        return sorted(self.rows_folder.glob("part-*.parquet"))

    def done_samples(self) -> set[int]:
        """The samples whose rows are in the folder."""
        done: set[int] = set()
        for part in self.parts():
            done.update(pq.read_table(part, columns=["sample"]).column("sample").to_pylist())
        return done

    def write(self, rows: list[dict]) -> Path:
        """Write one batch's ``rows`` as one Parquet file (whole, or not at all)."""
        table = pa.Table.from_pylist(rows, schema=self.schema)
        first = min(r["sample"] for r in rows)
        name = f"part-{first:09d}-{uuid.uuid4().hex[:8]}.parquet"
        tmp = self.rows_folder / f".{name}.tmp"
        try:
            pq.write_table(table, tmp)
            os.replace(tmp, self.rows_folder / name)
        finally:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
        return self.rows_folder / name

    def read(self) -> pa.Table:
        """Every row of the sweep's ``samples`` (sample < spec.samples), sorted by sample and case order."""
        parts = self.parts()
        if not parts:
            return self.schema.empty_table()
        table = pa.concat_tables([pq.read_table(p, schema=self.schema) for p in parts])
        order = {c.name: i for i, c in enumerate(self.spec.cases)}
        case_rank = pa.array([order[c] for c in table.column("case").to_pylist()], pa.int64())
        table = table.append_column("_case_rank", case_rank)
        table = table.sort_by([("sample", "ascending"), ("_case_rank", "ascending")]).drop_columns(["_case_rank"])
        mask = pa.array([s < self.spec.samples for s in table.column("sample").to_pylist()])
        return table.filter(mask)


def _version() -> str:
    from .executor import flexarm_version

    return flexarm_version()
