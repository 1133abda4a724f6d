"""Whole sweeps on Dask: the same rows bit for bit whatever the workers, after a kill and a restart, on
a real multi-process cluster; the folder and summary.json; a row re-run as its printed command.

The sweep runs on an arm that is not the paper's (3.2 m, 69 GPa, 25 deg, 0.2 kg at the tip).
"""

import json
import os
import shlex
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest

from flexarm.sweep import load_spec, run_sweep
from flexarm.sweep.adapter import METRIC_FIELDS
from flexarm.sweep.store import ResultStore

from models import OTHER_ARM

BIN = Path(sys.executable).parent
SPEC = """
arm = "arm.toml"
cases = ["free", "lqr"]
samples = 12
seed = 7
duration = 2.0
[vary]
tip_mass = { uniform = [0.0, 0.4] }
elevation_deg = { uniform = [15.0, 40.0] }
youngs_modulus_pct = { normal = [0.0, 8.0] }
"sensors.delay" = { choice = [0.0, 0.01] }
"sensors.noise_deg" = { choice = [0.0, 0.05] }
[pass]
settle_1deg_s = 0.9
"""


def write_spec(folder: Path, text: str = SPEC) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "arm.toml").write_text(OTHER_ARM)
    (folder / "spec.toml").write_text(text)
    return folder / "spec.toml"



def assert_same_rows(a: pa.Table, b: pa.Table) -> None:
    """Equal column by column; floats compared as their bits (NaN included)."""
    assert a.column_names == b.column_names and a.num_rows == b.num_rows
    for name in a.column_names:
        x, y = a.column(name), b.column(name)
        if pa.types.is_floating(x.type):
            xs, ys = x.to_numpy().view(np.uint64), y.to_numpy().view(np.uint64)
            assert np.array_equal(xs, ys), name
        else:
            assert x.to_pylist() == y.to_pylist(), name


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted sweep on a local cluster of 2 workers."""
    base = tmp_path_factory.mktemp("reference")
    spec = load_spec(write_spec(base))
    run = run_sweep(spec, base / "out", workers=2)
    return spec, run, ResultStore(base / "out", spec).read()


@pytest.mark.slow
def test_the_folder_holds_the_rows_and_the_summary(reference):
    spec, run, table = reference
    assert run.ran == 12 and run.resumed == 0
    assert table.num_rows == 24
    for column in ("sample", "case", "tip_mass", "elevation_deg", "youngs_modulus_pct", "sensors.delay",
                   "sensors.noise_deg", "sensors.seed", "stable", "settle_1deg_s", "peak_tip_deg", "passed"):
        assert column in table.column_names
    assert table.column("sample").to_pylist() == [i // 2 for i in range(24)]
    summary = json.loads((run.folder / "summary.json").read_text())
    assert set(summary["cases"]) == {"free", "lqr"}
    for case in summary["cases"].values():
        assert set(case) >= {"n", "pass_rate", "pass_rate_ci"} and case["n"] == 12
        lo, hi = case["pass_rate_ci"]
        assert lo <= case["pass_rate"] <= hi
    lqr = [r for r in table.to_pylist() if r["case"] == "lqr"]
    assert summary["cases"]["lqr"]["passed"] == sum(r["passed"] for r in lqr)
    assert all(r["passed"] == (r["stable"] and r["settle_1deg_s"] <= 0.9) for r in lqr)
    assert 0 < summary["cases"]["lqr"]["passed"] < 12, "the criteria should split this sweep"
    assert summary["cases"]["free"]["passed"] == 0                    # the free decay takes ~30 s
    assert "figures" not in summary and not list(run.folder.glob("*.png"))   # the library draws, saves nothing


def test_the_command_saves_the_figures_the_library_draws(reference, tmp_path):
    import dataclasses
    import shutil

    from flexarm.cli.sweep import save_figures
    from flexarm.sweep.figures import sweep_figures

    spec, run, table = reference
    run = dataclasses.replace(run, folder=Path(shutil.copytree(run.folder, tmp_path / "copy")))
    drawn = sweep_figures(spec, table)
    assert list(drawn) == ["pass_rate.png", "settling.png"]
    assert all(len(fig.axes) >= len(spec.dimensions) for fig in drawn.values())   # a panel per dimension
    saved = save_figures(spec, run)
    assert saved.summary["figures"] == ["pass_rate.png", "settling.png"]
    assert json.loads((run.folder / "summary.json").read_text())["figures"] == saved.summary["figures"]
    assert all((run.folder / f).stat().st_size > 10_000 for f in saved.summary["figures"])


@pytest.mark.slow
def test_the_rows_do_not_depend_on_the_workers_nor_on_extending_the_sweep(reference, tmp_path):
    spec, _, table = reference
    first = write_spec(tmp_path, SPEC.replace("samples = 12", "samples = 5"))
    part = run_sweep(load_spec(first), tmp_path / "out", workers=1)
    assert part.ran == 5
    full = run_sweep(load_spec(write_spec(tmp_path)), tmp_path / "out", workers=1)
    assert (full.ran, full.resumed) == (7, 5)
    assert_same_rows(ResultStore(tmp_path / "out", spec).read(), table)


@pytest.mark.slow
def test_a_killed_sweep_restarted_gives_the_same_rows(reference, tmp_path):
    spec, _, table = reference
    path = write_spec(tmp_path)
    out = tmp_path / "out"
    argv = [str(BIN / "flexarm"), "sweep", str(path), "--out", str(out), "--workers", "2"]
    parts_at_kill = int(np.random.default_rng(20261216).integers(2, 10))     # of the 12 batches of 1 sample
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 300
        while len(list((out / "rows").glob("part-*.parquet"))) < parts_at_kill:
            assert proc.poll() is None, "the sweep ended before it was killed"
            assert time.monotonic() < deadline
            time.sleep(0.01)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    left = ResultStore(out, spec)
    done = left.done_samples()
    assert parts_at_kill <= len(done) < 12, "killed part way"
    rerun = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    assert rerun.returncode == 0, rerun.stderr
    assert f"({len(done)} done before)" in rerun.stderr
    after = ResultStore(out, spec).read()
    assert len(set(zip(after.column("sample").to_pylist(), after.column("case").to_pylist()))) == after.num_rows
    assert_same_rows(after, table)


def test_a_folder_of_another_sweep_is_refused(reference, tmp_path, capsys):
    from flexarm.cli import main

    _, run, _ = reference
    other = write_spec(tmp_path, SPEC.replace("seed = 7", "seed = 8"))
    assert main(["sweep", str(other), "--out", str(run.folder)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "expected a new folder, or one of this sweep" in err[0]


@pytest.mark.slow
def test_the_worst_rows_re_run_as_their_printed_commands(reference):
    _, run, table = reference
    by_key = {(r["sample"], r["case"]): r for r in table.to_pylist()}
    summary = json.loads((run.folder / "summary.json").read_text())
    for case in ("lqr", "free"):
        worst = summary["worst"][case][0]
        argv = shlex.split(worst["command"])
        env = dict(os.environ, **dict(a.split("=", 1) for a in argv if "=" in a and not a.startswith("-")
                                      and argv.index(a) < argv.index("flexarm")))
        cmd = argv[argv.index("flexarm"):]
        done = subprocess.run([str(BIN / "flexarm"), *cmd[1:], "--json"], capture_output=True, text=True, env=env,
                              timeout=300)
        assert done.returncode == 0, done.stderr
        metrics = json.loads(done.stdout)["metrics"]
        row = by_key[(worst["sample"], case)]
        shared = [key for key in metrics if key in row]
        assert set(METRIC_FIELDS) | {"verdict"} <= set(shared)
        for key in shared:
            value, expected = metrics[key], row[key]
            assert (value is None and not np.isfinite(expected)) or value == expected, (case, key, value, expected)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_the_same_spec_runs_on_a_scheduler_with_two_worker_processes(reference, tmp_path):
    spec, _, table = reference
    port, http = _free_port(), _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard", "--dashboard-address", f"127.0.0.1:{http}"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen([str(BIN / "dask"), "worker", address, "--host", "127.0.0.1",
                                           "--nthreads", "1", "--no-dashboard", "--death-timeout", "120",
                                           "--local-directory", str(tmp_path / "dask")],
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                          start_new_session=True))
        from distributed import Client

        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=120)
            assert len(client.scheduler_info()["workers"]) == 2
        path = write_spec(tmp_path)
        done = subprocess.run([str(BIN / "flexarm"), "sweep", str(path), "--out", str(tmp_path / "out"),
                               "--scheduler", address, "--json"], capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr
        assert "on 2 workers" in done.stderr
        assert json.loads(done.stdout)["cases"]["lqr"]["n"] == 12
        assert_same_rows(ResultStore(tmp_path / "out", spec).read(), table)
    finally:
        for p in reversed(procs):
            os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
