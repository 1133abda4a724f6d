"""One sample's work on a worker: its values, its arm, every case on it, one row per case.

A worker builds a :class:`WorkerState` once (the cases designed on the nominal arm) and then turns
sample indices into rows.  A row holds the sample, the case, every input (the varied dimensions
and the noise seed), the size the impact took on that arm, every metric of the run, whether it
passed the spec's criteria and, when the sample could not be built or run (a non-physical arm), the
error: such a row has NaN metrics and does not pass.  Rows hold nothing that depends on when or
where they were run (no wall times), so a sweep's rows are the same however it is run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..arm import ArmSpec
from ..errors import FlexArmError
from .adapter import METRIC_FIELDS, Designs, design_cases, experiment_arm, run_sample, sample_metrics
from .dimensions import apply_values
from .sampling import sample_values
from .spec import SweepSpec

__all__ = ["WorkerState", "build_worker", "sample_rows", "OUTPUT_COLUMNS"]

#: The columns after the inputs: the impact's size [N], the metrics, the verdict, the error.
OUTPUT_COLUMNS = ("impact_peak_force", *METRIC_FIELDS, "verdict", "passed", "error")

_FAILED = {**{k: (False if k in ("stable", "diverged") else math.nan) for k in ("impact_peak_force", *METRIC_FIELDS)},
           "verdict": None}


@dataclass(eq=False)
class WorkerState:
    """What a worker builds once per sweep: the spec, its cases designed on the nominal arm, and the
    arm every sample starts from (:func:`~.adapter.experiment_arm`: the nominal impact force fixed)."""

    spec: SweepSpec
    designs: Designs
    base: ArmSpec


def build_worker(spec: SweepSpec) -> WorkerState:
    """Design the spec's cases on its nominal arm (the expensive set-up a worker does once)."""
    designs = design_cases(spec.arm, {c.name: (c.case, c.table, c.gains) for c in spec.cases})
    return WorkerState(spec, designs, experiment_arm(spec.arm))


def sample_rows(state: WorkerState, index: int) -> list[dict]:
    """The rows of sample ``index``, one per case of the spec, in the spec's order."""
    spec = state.spec
    values = sample_values(spec, index)
    error = None
    try:
        results = run_sample(state.designs, apply_values(state.base, values), spec.duration)
        metrics = {name: sample_metrics(r) for name, r in results.items()}
    except (FlexArmError, np.linalg.LinAlgError) as exc:
        error = f"{type(exc).__name__}: {exc}"
        metrics = {}
    rows = []
    for case in spec.cases:
        m = metrics.get(case.name, _FAILED)
        rows.append({"sample": index, "case": case.name, **values, **m,
                     "passed": error is None and spec.criteria.passed(m), "error": error})
    return rows
