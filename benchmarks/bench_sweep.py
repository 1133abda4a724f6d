"""Sweep throughput: samples per second on Dask with 2 workers against 1, and the obvious serial loop.

The targets: 10 000 samples x 3 cases of 20 s impact runs in at most 15 minutes on this
2-core machine, and 2 workers at least 1.7 times as fast as 1 on the same spec.  This measures, in
one run, ``N`` samples (default 160) of the spec below (tip mass, elevation, E and sensor delay varied; the paper arm;
``adrc_paper``, ``adrc_tuned``, ``lqg_tuned``; 20 s runs):

- ``flexarm.sweep.run_sweep`` on a local cluster of 2 workers and of 1 worker (fresh folders, so
  nothing resumes), alternated over ``ROUNDS`` rounds; the rate is the steady one, samples over wall
  time from a quarter of the samples done to nine tenths (``Progress``: every worker has started and
  designed its cases; the last batches, fewer than the workers, are out), and the wall time with the
  cluster's start is printed beside it; the 2 / 1 ratio is the median of the rounds';
- the executor alone on a warm cluster (``Executor.map`` of the sweep's job over ``N / 2`` samples
  once every worker has designed its cases), 2 workers against 1, alternated the same way;
- the obvious alternative without Dask: a loop over ``flexarm.run_case(sample_arm, case, 20)`` in
  one process (which designs on the sample's arm each time), on ``N / 8`` samples, once with the
  BLAS threads numpy starts with and once with one BLAS thread (what Dask gives its workers; on a
  loaded 2-core machine OpenBLAS's own threads make the small matrix products of a design hundreds of
  times slower).

10 000 samples are *extrapolated* from the 2-worker rate (said so in the output), unless ``N`` is
10 000.  The machine is shared: the 1-minute load average is printed before and after each
measurement; a load above the core count makes every number here slower and the 2 / 1 ratio lower.

Run: ``.venv/bin/python benchmarks/bench_sweep.py [N]`` (``--serial N`` is its own subprocess).
"""

import os
import sys
import tempfile
import time
from pathlib import Path

import json
import subprocess

import numpy as np

SERIAL = len(sys.argv) > 1 and sys.argv[1] == "--serial"
N = int(sys.argv[-1]) if len(sys.argv) > 1 and sys.argv[-1] != "--serial" else 160
#: Alternated rounds of (2 workers, 1 worker): the shared machine's load drifts between measurements.
ROUNDS = 3
TARGET_SAMPLES, TARGET_S = 10_000, 15 * 60

SPEC = f"""
cases = ["adrc_paper", "adrc_tuned", "lqg_tuned"]
samples = {N}
seed = 1
duration = 20.0
[vary]
tip_mass = {{ uniform = [0.0, 0.5] }}
elevation_deg = {{ uniform = [15.0, 45.0] }}
youngs_modulus_pct = {{ normal = [0.0, 10.0] }}
"sensors.delay" = {{ choice = [0.0, 0.005, 0.01] }}
[pass]
settle_1deg_s = 5.0
"""


def load() -> str:
    return f"load {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"


def sweep(spec, workers: int) -> dict:
    from flexarm.sweep import run_sweep

    states = []
    before = load()
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        run_sweep(spec, Path(tmp) / "out", workers=workers, progress=states.append)
    wall = time.perf_counter() - started
    # the steady rate: from a quarter of the samples done to nine tenths (every worker has started,
    # designed its cases and is busy; the tail, when fewer batches than workers are left, is out)
    first = next(p for p in states if p.done >= 0.25 * p.total)
    last = next(p for p in states if p.done >= 0.9 * p.total)
    steady = (last.done - first.done) / (last.elapsed_s - first.elapsed_s)
    return {"workers": workers, "wall": wall, "rate": steady, "before": before, "after": load()}


def warmed(spec, workers: int, n: int) -> dict:
    """The executor alone on a warm cluster (every worker has designed its cases): ``n`` samples of the
    sweep's job through ``Executor.map``, timed from submission to the last result."""
    from flexarm.sweep import Executor, WorkerSetup
    from flexarm.sweep.job import build_worker, sample_rows

    setup = WorkerSetup.of(build_worker, spec)
    with Executor(workers=workers) as ex:
        ex.map(setup, sample_rows, range(2 * workers), batch_size=1)      # each worker designs once
        before = load()
        started = time.perf_counter()
        ex.map(setup, sample_rows, range(1000, 1000 + n))
        wall = time.perf_counter() - started
    return {"workers": workers, "wall": wall, "rate": n / wall, "before": before, "after": load()}


def serial(spec, n: int) -> dict:
    import flexarm
    from flexarm.sweep import apply_values, sample_values
    from flexarm.sweep.job import build_worker, sample_rows

    before = load()
    started = time.perf_counter()
    for i in range(n):
        arm = apply_values(spec.arm, sample_values(spec, i))
        for case in spec.cases:
            flexarm.run_metrics(flexarm.run_case(arm, case.case, spec.duration))
    wall = time.perf_counter() - started
    # the sweep's own job in this process (designed once), for its CPU time per sample
    state = build_worker(spec)
    sample_rows(state, 0)
    cpu, started = time.process_time(), time.perf_counter()
    for i in range(1, n + 1):
        sample_rows(state, i)
    job_cpu, job_wall = (time.process_time() - cpu) / n, (time.perf_counter() - started) / n
    return {"wall": wall, "rate": n / wall, "before": before, "after": load(), "job_cpu": job_cpu,
            "job_wall": job_wall}


def main() -> None:
    from flexarm.sweep import parse_spec

    spec = parse_spec(SPEC, "<bench spec>")
    if SERIAL:
        print(json.dumps(serial(spec, max(4, N // 8))))
        return
    rounds = [(sweep(spec, 2), sweep(spec, 1)) for _ in range(ROUNDS)]   # alternated: the load drifts
    warm = [(warmed(spec, 2, N // 2), warmed(spec, 1, N // 2)) for _ in range(ROUNDS)]
    two = max((r[0] for r in rounds), key=lambda r: r["rate"])
    loop = serial(spec, max(4, N // 8))
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    done = subprocess.run([sys.executable, __file__, "--serial", str(N)], capture_output=True, text=True, env=env,
                          check=True)
    loop1 = json.loads(done.stdout.strip().splitlines()[-1])
    print(f"bench_sweep: {N} samples x {len(spec.cases)} cases of {spec.duration:g} s impact runs "
          f"(paper arm; {', '.join(spec.dimensions)} varied)")
    print(f"{'executor':<44} {'samples/s':>10} {'wall [s]':>9}   load before / after")
    for r in [r for pair in rounds for r in pair]:
        print(f"{'Dask LocalCluster, ' + str(r['workers']) + ' worker(s)':<44} {r['rate']:>10.3f} {r['wall']:>9.1f}   "
              f"{r['before']} / {r['after']}")
    for r in [r for pair in warm for r in pair]:
        print(f"{'Executor.map on a warm cluster, ' + str(r['workers']) + ' worker(s)':<44} {r['rate']:>10.3f} "
              f"{r['wall']:>9.1f}   {r['before']} / {r['after']}   ({N // 2} samples)")
    for label, r in (("default BLAS threads", loop), ("1 BLAS thread", loop1)):
        print(f"{'serial run_case loop, ' + label:<44} {r['rate']:>10.3f} {r['wall']:>9.1f}   "
              f"{r['before']} / {r['after']}   ({max(4, N // 8)} samples)")
    ratios = [a["rate"] / b["rate"] for a, b in rounds]
    ratio = float(np.median(ratios))
    print(f"2 workers / 1 worker, run_sweep, per round: {', '.join(f'{x:.2f}x' for x in ratios)}; median {ratio:.2f}x "
          f"(target >= 1.7x: {'met' if ratio >= 1.7 else 'NOT met'}); below the rates are the best of the rounds")
    wr = [a["rate"] / b["rate"] for a, b in warm]
    print(f"2 workers / 1 worker, Executor.map on a warm cluster, per round: {', '.join(f'{x:.2f}x' for x in wr)}; "
          f"median {float(np.median(wr)):.2f}x")
    start_cost = two["wall"] - N / two["rate"]
    if N >= TARGET_SAMPLES:
        est, how = two["wall"] * TARGET_SAMPLES / N, "measured"
    else:
        est, how = start_cost + TARGET_SAMPLES / two["rate"], f"EXTRAPOLATED from {N} samples"
    print(f"{TARGET_SAMPLES} samples x 3 cases on 2 workers: {est / 60:.1f} min ({how}: "
          f"{start_cost:.1f} s start + {TARGET_SAMPLES} / {two['rate']:.3f} samples/s; target <= 15 min: "
          f"{'met' if est <= TARGET_S else 'NOT met'})")
    print(f"Dask 2 workers / serial loop: {two['rate'] / loop['rate']:.2f}x (default BLAS threads), "
          f"{two['rate'] / loop1['rate']:.2f}x (1 BLAS thread)")
    cpu = loop1["job_cpu"]
    idle = 2.0 / cpu
    print(f"the sweep's job in one process (1 BLAS thread): {cpu * 1e3:.1f} ms CPU per sample ({loop1['job_wall'] * 1e3:.1f} "
          f"ms wall); on 2 idle cores that is at most {idle:.1f} samples/s, {TARGET_SAMPLES} samples in "
          f"{(start_cost + TARGET_SAMPLES / idle) / 60:.1f} min (an ESTIMATE from CPU time, not a wall-clock "
          f"measurement)")


if __name__ == "__main__":
    main()
