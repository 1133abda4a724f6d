"""A whole sweep: the folder, the samples still to run, the executor and the summary.

:func:`run_sweep` checks the folder (:meth:`.store.ResultStore.open`: new, or the same sweep to
resume), runs the samples whose rows are missing on the :class:`~.executor.Executor` (each worker
designs the cases once, :func:`.job.build_worker`), writes each finished batch to Parquet as it
arrives, and then summarises every row of the folder (:func:`.summary.summarise`,
``summary.json``).  It draws and saves no figure: :func:`.figures.sweep_figures` draws them and
``flexarm sweep`` saves them beside the summary.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .executor import Executor, Progress, WorkerSetup
from .job import build_worker, sample_rows
from .spec import SweepSpec
from .store import ResultStore, write_json_atomic

__all__ = ["SweepRun", "run_sweep", "SUMMARY"]

log = logging.getLogger(__name__)

SUMMARY = "summary.json"


@dataclass(frozen=True)
class SweepRun:
    """What :func:`run_sweep` did: the folder, the summary, how many samples it ran now and found
    done, and its wall time [s]."""

    folder: Path
    summary: dict
    ran: int
    resumed: int
    wall_time_s: float


def run_sweep(spec: SweepSpec, out: str | Path, scheduler: str = "local", workers: int | None = None,
              progress: Callable[[Progress], None] | None = None, batch_size: int | None = None,
              on_start: Callable[[int, int, int], None] | None = None) -> SweepRun:
    """Run (or resume) ``spec`` into the folder ``out``.

    Parameters
    ----------
    spec : SweepSpec
    out : str or Path
        The sweep's folder (:mod:`.store`).
    scheduler : str
        ``"local"`` or a Dask scheduler's address (:class:`~.executor.Executor`).
    workers : int, optional
        Processes of the local cluster (default: the machine's cores).
    progress : callable, optional
        ``progress(Progress)`` after each batch (samples done of those to run now).
    batch_size : int, optional
        Samples per task (default :func:`~.executor.default_batch_size`).
    on_start : callable, optional
        ``on_start(to_run, done, workers)`` once the cluster is up.
    """
    started = time.perf_counter()
    executor = Executor(scheduler, workers)  # its options are checked before the folder is touched
    done = ResultStore.check(out, spec)
    todo = [i for i in range(spec.samples) if i not in done]
    log.info("sweep %s: %d samples to run, %d found in %s", spec.fingerprint(), len(todo), len(done), out)
    if todo:
        with executor:  # the cluster is up (or the scheduler reached) before the folder is made
            store = ResultStore.open(out, spec)
            if on_start is not None:
                on_start(len(todo), len(done), executor.threads)
            setup = WorkerSetup(f"sweep-{spec.fingerprint()}", build_worker, (spec,))
            for _, rows in executor.map_batched(setup, sample_rows, todo, batch_size, progress):
                store.write([row for sample in rows for row in sample])
    else:
        store = ResultStore.open(out, spec)
    from .summary import summarise

    table = store.read()
    summary = summarise(spec, table)
    summary["wall_time_s"] = time.perf_counter() - started
    summary["ran_now"] = len(todo)
    write_json_atomic(store.folder / SUMMARY, summary)
    return SweepRun(store.folder, summary, len(todo), len(done), summary["wall_time_s"])
