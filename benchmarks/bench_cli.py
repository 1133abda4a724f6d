"""Each subcommand as a user runs it: a fresh ``flexarm`` process, its wall time against Python's own start.

Every command runs in a new process (the installed ``flexarm`` script beside this interpreter), with
the on-disk caches warm (one untimed run of each first: Python's bytecode, numba's compiled loop);
the reference is ``python -c "import numpy, scipy.linalg"`` timed the same way in the same run, and
each command's time is printed as a ratio to it (the fastest of ``REPEATS`` runs each, on a shared
machine the least disturbed).  The targets are the ratios the command line is held to.

The equivalent mechanism's equations are generated once into the package (no sympy at run time);
if a process ever derived them again, its cost would be measured here (a process that derives, minus
one that only imports) and subtracted in a second ratio column; today it prints "none".
Run: ``.venv/bin/python benchmarks/bench_cli.py [repeats]``; with ``OPENBLAS_NUM_THREADS=1`` in the
environment every process (the reference too) runs BLAS on one thread (printed).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPEATS = int(sys.argv[1]) if len(sys.argv) > 1 else 5
PYTHON = sys.executable
FLEXARM = str(Path(PYTHON).with_name("flexarm"))

#: (label, argv, target ratio, fits an equivalent model)
COMMANDS = [
    ("flexarm --help", ["--help"], 1.5, False),
    ("flexarm modes --json", ["modes", "--json"], 3.0, False),
    ("flexarm equivalent --json", ["equivalent", "--json"], 3.0, True),
    ("flexarm design --json", ["design", "--json"], 6.0, True),
    ("flexarm simulate --controller adrc --duration 100 --json",
     ["simulate", "--controller", "adrc", "--duration", "100", "--json"], 5.0, True),
    ("flexarm compare --json (every case and the bound)", ["compare", "--json", "--quiet"], 40.0, True),
]

#: Prints the derivation's own time, measured inside the process.
DERIVE = ("import time; from flexarm.equivalent.mechanism import equations; t = time.perf_counter(); equations(); "
          "print(time.perf_counter() - t)")


def wall(argv, repeats: int = REPEATS) -> float:
    """The fastest wall time [s] of ``repeats`` fresh processes running ``argv``."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       cwd=tempfile.gettempdir())
        times.append(time.perf_counter() - t0)
    return min(times)


def derivation_time(repeats: int = REPEATS) -> float | None:
    """The symbolic derivation's cost per process [s], the fastest of ``repeats`` fresh processes
    (None when the package has no such step)."""
    times = []
    for _ in range(repeats):
        run = subprocess.run([PYTHON, "-c", DERIVE], capture_output=True, text=True, cwd=tempfile.gettempdir())
        if run.returncode != 0:
            return None
        times.append(float(run.stdout.split()[-1]))
    return min(times)


def main() -> None:
    for _, argv, _, _ in COMMANDS:  # caches warm: bytecode, numba's compiled loop
        subprocess.run([FLEXARM, *argv], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = wall([PYTHON, "-c", "import numpy, scipy.linalg"], max(REPEATS, 5))
    derive = derivation_time()
    rows = []
    for label, argv, target, fits in COMMANDS:
        t = wall([FLEXARM, *argv], min(REPEATS, 3) if argv[0] == "compare" else REPEATS)
        without = t - derive if (fits and derive is not None) else t
        rows.append((label, t, t / base, without / base, target))
    width = max(len(r[0]) for r in rows)
    print(f"fresh processes, caches warm, fastest of {REPEATS} (OPENBLAS_NUM_THREADS = "
          f"{os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}, load {os.getloadavg()[0]:.1f}); "
          f"reference: python -c \"import numpy, scipy.linalg\" = {base:.3f} s")
    print("symbolic derivation per process: " + ("none" if derive is None else f"{derive:.2f} s (subtracted in the "
                                                                                "last ratio of the commands that fit)"))
    print(f"{'command':<{width}}  {'wall [s]':>9}  {'ratio':>6}  {'w/o deriv.':>10}  {'target':>6}  verdict")
    for label, t, ratio, ratio_wo, target in rows:
        verdict = "met" if ratio <= target else ("met without the derivation" if ratio_wo <= target else "MISSED")
        print(f"{label:<{width}}  {t:9.3f}  {ratio:6.1f}  {ratio_wo:10.1f}  {target:6.1f}  {verdict}")


if __name__ == "__main__":
    main()
