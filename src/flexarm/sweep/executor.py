"""The executor: evaluations mapped over items on Dask, in batches, with a per-worker set-up.

:class:`Executor` opens a ``dask.distributed`` client: on a :class:`~distributed.LocalCluster` of
``workers`` single-threaded processes (default: the machine's cores) or on a running scheduler's
address (``tcp://host:port``; its workers must import the same flexarm).  The nannies start the
worker processes with one BLAS thread each (Dask's ``distributed.nanny.pre-spawn-environ``), which
is also what keeps results bit-for-bit the same across runs: a BLAS call's rounding can depend on
its thread count.

:meth:`Executor.map_batched` runs ``work(context, item)`` over ``items``: the items travel in
batches (one task each, so that a task's overhead is spread over several items), a bounded number of
batches is in flight (so that a killed run loses little and memory stays bounded), and each worker
builds ``context = setup.build(*setup.args)`` once, the first time a batch of that set-up reaches it
(kept per worker thread under ``setup.key``; the set-up itself is sent to each worker once).  Batches
are handed back as they finish, in any order, with the items' positions.

The sweep and the tuner share it.  The tuner's grid, for example, is one call::

    with Executor(scheduler, workers) as ex:
        evaluations = ex.map(WorkerSetup.of(build_context, arm, points, duration, ...), evaluate, grid,
                             progress=show)

(``build_context`` and ``evaluate(ctx, candidate)`` of :mod:`flexarm.tuning.objective`; the
multi-start refinement maps a ``refine(ctx, start)`` over its starts the same way).
"""

from __future__ import annotations

import hashlib
import logging
import math
import os
import pickle
import threading
import time
from dataclasses import dataclass
from typing import Any, Callable, Iterator, Sequence

from ..errors import ConfigError

__all__ = ["WorkerSetup", "Progress", "ProgressMeter", "Executor", "default_batch_size", "default_workers"]

log = logging.getLogger(__name__)

#: Batches in flight per worker thread.
IN_FLIGHT = 3
MAX_BATCH = 16
#: How long to try to reach a scheduler at an address.
CONNECT_TIMEOUT = "10s"


@dataclass(frozen=True)
class WorkerSetup:
    """What each worker builds once: ``build(*args)``, kept under ``key`` (which must change when the
    arguments do; :meth:`of` makes one from them).  ``build`` must be importable (a module-level
    function)."""

    key: str
    build: Callable
    args: tuple = ()

    @classmethod
    def of(cls, build: Callable, *args) -> "WorkerSetup":
        """The set-up ``build(*args)`` keyed by a hash of the function's name and its pickled arguments."""
        blob = pickle.dumps((build.__module__, build.__qualname__, args), protocol=5)
        return cls(f"{build.__qualname__}-{hashlib.sha256(blob).hexdigest()[:16]}", build, tuple(args))


@dataclass(frozen=True)
class Progress:
    """How far a map is: ``done`` of ``total`` items after ``elapsed_s`` [s], at ``rate`` [items/s],
    ``eta_s`` [s] left (nan before the first batch)."""

    done: int
    total: int
    elapsed_s: float
    rate: float
    eta_s: float


class ProgressMeter:
    """Counts finished items and estimates the rate and the time left from the run so far."""

    def __init__(self, total: int, clock: Callable[[], float] = time.perf_counter):
        self.total, self.done, self._clock = int(total), 0, clock
        self._start = clock()

    def add(self, n: int) -> Progress:
        self.done += int(n)
        elapsed = self._clock() - self._start
        rate = self.done / elapsed if elapsed > 0 and self.done else math.nan
        eta = (self.total - self.done) / rate if rate > 0 else math.nan
        return Progress(self.done, self.total, elapsed, rate, eta)


def default_workers() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def default_batch_size(items: int, threads: int) -> int:
    """Items per task: about 8 batches per worker thread, at most :data:`MAX_BATCH`, at least 1."""
    return max(1, min(MAX_BATCH, math.ceil(items / (8 * max(threads, 1)))))


# ----------------------------------------------------------------------------- on the workers

_CONTEXTS: dict = {}
_LOCK = threading.Lock()


def _context(setup: WorkerSetup):
    key = (setup.key, threading.get_ident())
    with _LOCK:
        if key in _CONTEXTS:
            return _CONTEXTS[key]
    context = setup.build(*setup.args)
    with _LOCK:
        stale = [k for k in _CONTEXTS if k[0] != setup.key]
        for k in stale[: max(0, len(_CONTEXTS) - 8)]:
            del _CONTEXTS[k]
        _CONTEXTS[key] = context
    return context


def run_batch(setup: WorkerSetup, work: Callable, batch: Sequence) -> list:
    """``[work(context, item) for item in batch]`` with this worker's context of ``setup``."""
    context = _context(setup)
    return [work(context, item) for item in batch]


def flexarm_version() -> str:
    """The installed flexarm's version (a worker that can run this can import the package)."""
    from importlib.metadata import version

    return version("flexarm")


# ----------------------------------------------------------------------------- on the client


class Executor:
    """A Dask client for the duration of a ``with`` block.

    Parameters
    ----------
    scheduler : str
        ``"local"`` (a local cluster of processes) or a running scheduler's address.
    workers : int, optional
        Processes of the local cluster (default :func:`default_workers`); not with an address.
    """

    def __init__(self, scheduler: str = "local", workers: int | None = None):
        if not isinstance(scheduler, str) or not scheduler:
            raise ConfigError("--scheduler", scheduler, '"local" or a scheduler address (tcp://host:port)')
        if workers is not None:
            if scheduler != "local":
                raise ConfigError("--workers", workers, "no value with --scheduler ADDRESS (its workers are its own)")
            if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 256:
                raise ConfigError("--workers", workers, "a whole number of processes in [1, 256]")
        self.scheduler = scheduler
        self.workers = workers
        self._client = self._cluster = None

    def __enter__(self) -> "Executor":
        from distributed import Client, LocalCluster

        if self.scheduler == "local":
            self._cluster = LocalCluster(n_workers=self.workers or default_workers(), threads_per_worker=1,
                                         processes=True, host="127.0.0.1", dashboard_address=None,
                                         silence_logs=logging.ERROR)
            self._client = Client(self._cluster)
        else:
            try:
                self._client = Client(self.scheduler, timeout=CONNECT_TIMEOUT)
                self._client.wait_for_workers(1, timeout=60)
            except (OSError, TimeoutError, ValueError) as exc:
                self.__exit__(None, None, None)
                raise ConfigError("--scheduler", self.scheduler,
                                  f"the address of a running Dask scheduler with workers ({exc})") from None
        self._check_workers()
        return self

    def _check_workers(self) -> None:
        ours = flexarm_version()
        try:
            versions = self._client.run(flexarm_version)
        except Exception as exc:  # noqa: BLE001 - any failure to import flexarm on a worker
            self.__exit__(None, None, None)
            raise ConfigError("--scheduler", self.scheduler, f"workers that import flexarm ({exc})") from None
        other = {addr: v for addr, v in versions.items() if v != ours}
        if other:
            self.__exit__(None, None, None)
            raise ConfigError("--scheduler", self.scheduler, f"workers with flexarm {ours} (found {other})")

    def __exit__(self, *exc) -> None:
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None

    @property
    def threads(self) -> int:
        """Worker threads of the cluster (tasks that run at once)."""
        return sum(self._client.nthreads().values())

    def map_batched(self, setup: WorkerSetup, work: Callable[[Any, Any], Any], items: Sequence,
                    batch_size: int | None = None,
                    progress: Callable[[Progress], None] | None = None) -> Iterator[tuple[list[int], list]]:
        """Run ``work(context, item)`` over ``items``; yield ``(positions, results)`` per finished batch.

        Parameters
        ----------
        setup : WorkerSetup
        work : callable
            ``work(context, item)``, importable.
        items : sequence
        batch_size : int, optional
            Items per task (default :func:`default_batch_size`).
        progress : callable, optional
            Called with a :class:`Progress` after each batch.
        """
        from distributed import as_completed

        if self._client is None:
            raise RuntimeError("Executor.map_batched outside its with block")
        items = list(items)
        size = default_batch_size(len(items), self.threads) if batch_size is None else int(batch_size)
        if size < 1:
            raise ConfigError("batch_size", batch_size, "a whole number >= 1")
        batches = [list(range(i, min(i + size, len(items)))) for i in range(0, len(items), size)]
        meter = ProgressMeter(len(items))
        if not batches:
            return
        shared = self._client.scatter(setup, broadcast=True, hash=False)
        pending = iter(batches)
        queue = as_completed()
        running: dict = {}

        def submit() -> None:
            positions = next(pending, None)
            if positions is not None:
                fut = self._client.submit(run_batch, shared, work, [items[p] for p in positions], pure=False)
                running[fut.key] = (fut, positions)
                queue.add(fut)

        for _ in range(IN_FLIGHT * self.threads):
            submit()
        try:
            for fut in queue:
                results = fut.result()
                _, positions = running.pop(fut.key)
                submit()
                state = meter.add(len(positions))
                yield positions, results
                if progress is not None:
                    progress(state)
        finally:
            if running:
                self._client.cancel([f for f, _ in running.values()])

    def map(self, setup: WorkerSetup, work: Callable[[Any, Any], Any], items: Sequence,
            batch_size: int | None = None, progress: Callable[[Progress], None] | None = None) -> list:
        """``[work(context, item) for item in items]``, in order, computed as :meth:`map_batched`."""
        items = list(items)
        out: list = [None] * len(items)
        for positions, results in self.map_batched(setup, work, items, batch_size, progress):
            for p, r in zip(positions, results):
                out[p] = r
        return out
