"""numba's cache shared by processes that compile at once: compile-and-save under a file lock.

numba's cache index (one ``.nbi`` file per function, naming a data file ``.nbc`` per
specialisation) is not safe for two processes saving different specialisations of one function
at once, e.g. a sweep's Dask workers on a new machine each compiling the loop for another count of
signal rows (:mod:`flexarm.sim._kernel`): each reads the index, adds its entry and writes it back,
so both can take the same data-file number and the last writer's index names the other's machine
code.  :func:`compile_locked` therefore compiles a loop, or loads it from the cache (numba's
``Dispatcher.compile``: load, else compile and save), before its first call with new argument
types, holding an exclusive lock (``fcntl.flock``) on :data:`LOCK_NAME` in the loop's cache folder:
one process compiles and saves at a time, and the next one reads the index the last one wrote.
Loading an entry already in the cache holds the lock for the few milliseconds of the load.
"""

from __future__ import annotations

import contextlib
import os

__all__ = ["LOCK_NAME", "cache_lock", "compile_locked"]

#: The lock file in a cached loop's numba cache folder.
LOCK_NAME = "flexarm-kernel.lock"


@contextlib.contextmanager
def cache_lock(folder: str):
    """Hold an exclusive lock on :data:`LOCK_NAME` in ``folder`` (created if missing) while in the block.

    Where ``fcntl`` is missing (Windows) the block runs unlocked."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not on POSIX
        yield
        return
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, LOCK_NAME), "a+b") as f:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f.fileno(), fcntl.LOCK_UN)


def _cache_folder(loop) -> str | None:
    """The numba cache folder of a caching dispatcher (None for an uncached one or another callable)."""
    return getattr(getattr(loop, "_cache", None), "_cache_path", None)


def compile_locked(loop, args: tuple) -> None:
    """Compile ``loop`` for the types of ``args``, or load it from its cache, under the cache folder's
    lock, unless it is compiled for them already (then nothing to do)."""
    folder = _cache_folder(loop)
    if folder is None or not hasattr(loop, "overloads"):
        return
    sig = tuple(loop.typeof_pyval(a) for a in args)
    if sig in loop.overloads:
        return
    with cache_lock(folder):
        loop.compile(sig)
