"""The compiled loop's numba cache shared by processes compiling at once (a sweep's Dask workers
on a new machine): each compile-and-save holds a lock in the cache folder (``sim/_numba_cache.py``)."""

import fcntl
import json
import os
import subprocess
import sys

import pytest

from flexarm.sim import _numba_cache

CHILD = """
import hashlib, json, sys
import numpy as np
from flexarm.arm import default_arm
from flexarm.experiments import run_case
from flexarm.plant.sensors import arm_with_sensors
from flexarm.sim import _kernel

out = {}
for preset in sys.argv[1:]:
    r = run_case(arm_with_sensors(default_arm(), preset), "adrc_paper", 2.0)
    digest = hashlib.sha256(b"".join(np.ascontiguousarray(r.signals[k]).tobytes() for k in sorted(r.signals)))
    out[preset] = {"digest": digest.hexdigest(), "peak": float(np.max(np.abs(r.signals["dtheta_tip"])))}
for key, loop in _kernel._compiled.items():
    if isinstance(key, tuple):
        st = loop.stats
        out[str(key[1])] = {"hits": sum(st.cache_hits.values()), "misses": sum(st.cache_misses.values())}
out["cached"] = _kernel.cache_in_use()
print(json.dumps(out))
"""


def _start(env, *presets):
    return subprocess.Popen([sys.executable, "-c", CHILD, *presets], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _result(p):
    stdout, stderr = p.communicate(timeout=900)
    assert p.returncode == 0, stderr
    return json.loads(stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_two_processes_compiling_two_row_counts_at_once_leave_a_cache_both_load(tmp_path):
    """From an empty NUMBA_CACHE_DIR, one process compiles the loop for 5 signal rows (ideal sensors)
    while another compiles it for 14 (static sensors); a third then loads both from the cache (no
    compile) and gets the same numbers, bit for bit."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba"), "OPENBLAS_NUM_THREADS": "1"}
    a, b = _start(env, "ideal"), _start(env, "static")
    first = {**_result(a), **_result(b)}
    assert first["5"]["misses"] == 1 and first["14"]["misses"] == 1      # each compiled its own count
    again = _result(_start(env, "ideal", "static"))
    assert again["cached"] is True
    assert again["5"] == {"hits": 1, "misses": 0} and again["14"] == {"hits": 1, "misses": 0}
    for preset in ("ideal", "static"):
        assert again[preset] == first[preset]
    assert first["ideal"]["digest"] != first["static"]["digest"]
    locks = list((tmp_path / "numba").rglob(_numba_cache.LOCK_NAME))
    assert len(locks) == 1


def _locked_elsewhere(folder) -> bool:
    """Whether another open file holds the lock (a second descriptor's non-blocking flock fails)."""
    with open(os.path.join(folder, _numba_cache.LOCK_NAME), "a+b") as f:
        try:
            fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        fcntl.flock(f.fileno(), fcntl.LOCK_UN)
        return False


def test_cache_lock_is_exclusive_and_released(tmp_path):
    folder = tmp_path / "not" / "yet"
    with _numba_cache.cache_lock(str(folder)):
        assert _locked_elsewhere(folder)
    assert not _locked_elsewhere(folder)


def test_a_new_signature_compiles_under_the_lock_once(tmp_path):
    """The compile (numba's load-or-compile-and-save) runs holding the lock; a signature compiled
    already is not compiled again; a callable without a numba cache is called as it is."""

    class Cache:
        _cache_path = str(tmp_path)

    class Dispatcher:
        _cache = Cache()

        def __init__(self):
            self.overloads, self.compiled = {}, []

        def typeof_pyval(self, value):
            return type(value).__name__

        def compile(self, sig):
            assert _locked_elsewhere(tmp_path)
            self.compiled.append(sig)
            self.overloads[sig] = object()

    d = Dispatcher()
    _numba_cache.compile_locked(d, (True, 1, 2.0))
    _numba_cache.compile_locked(d, (False, 3, 4.0))
    assert d.compiled == [("bool", "int", "float")]
    _numba_cache.compile_locked(d, (1.0, 3, 4.0))
    assert d.compiled == [("bool", "int", "float"), ("float", "int", "float")]
    assert not _locked_elsewhere(tmp_path)
    _numba_cache.compile_locked(lambda *args: None, (True,))       # not a dispatcher: nothing to do
