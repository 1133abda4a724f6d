"""Outputs that are really atomic: a killed run leaves the old folder or the new one, never a mix."""

import os
import random
import signal
import stat
import subprocess
import sys
import textwrap

import pytest

from flexarm.cli import main
from flexarm.cli._common import output_dir, write_text_atomic
from flexarm.errors import ConfigError

WRITER = textwrap.dedent("""
    import sys, time
    from flexarm.cli._common import output_dir
    run, out = sys.argv[1], sys.argv[2]
    print("ready", flush=True)
    with output_dir(out, owns=("case_*.txt",)) as tmp:
        for i in range(6):
            (tmp / f"case_{i}.txt").write_text(f"{run}\\n" * 2000)
            time.sleep(0.02)
        (tmp / "metrics.json").write_text(run)
""")
FILES = sorted([f"case_{i}.txt" for i in range(6)] + ["metrics.json", "notes.txt"])


def _runs_in(folder):
    """The run ids the folder's files hold (one id: not mixed), and its file names."""
    names = sorted(os.listdir(folder))
    ids = {(folder / n).read_text().split("\n")[0] for n in names if n != "notes.txt"}
    return ids, names


def _hidden(parent):
    return [n for n in os.listdir(parent) if n.startswith(".")]


@pytest.mark.slow
def test_twenty_kills_leave_the_old_folder_or_the_new_never_a_mix(tmp_path):
    """20 SIGKILLs at random moments of a writer like the commands' (six files, then the swap)."""
    out = tmp_path / "results"
    out.mkdir()
    (out / "notes.txt").write_text("the user's")
    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    rng = random.Random(7)
    done = {"none"}
    subprocess.run([sys.executable, str(script), "run0", str(out)], check=True, capture_output=True)
    done = {"run0"}
    outcomes = {"old": 0, "new": 0}
    for k in range(1, 21):
        proc = subprocess.Popen([sys.executable, str(script), f"run{k}", str(out)], stdout=subprocess.PIPE)
        assert proc.stdout.readline().strip() == b"ready"
        try:
            proc.wait(timeout=rng.uniform(0.0, 0.2))
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGKILL)
            proc.wait()
        ids, names = _runs_in(out)
        assert names == FILES, names          # all files, none missing, none extra
        assert len(ids) == 1, ids             # one run's files, never two
        (run,) = ids
        assert run in done | {f"run{k}"}
        outcomes["new" if run == f"run{k}" else "old"] += 1
        done.add(run)
        assert (out / "notes.txt").read_text() == "the user's"
    # the next complete run removes what the killed ones left beside the folder
    subprocess.run([sys.executable, str(script), "final", str(out)], check=True, capture_output=True)
    assert _runs_in(out) == ({"final"}, FILES)
    assert _hidden(tmp_path) == []
    assert outcomes["old"] > 0  # some kills landed while writing (the old folder stayed)


def test_a_failing_body_changes_nothing_and_leaves_nothing(tmp_path):
    out = tmp_path / "r"
    with output_dir(out) as tmp:
        (tmp / "a.txt").write_text("1")
    with pytest.raises(RuntimeError):
        with output_dir(out) as tmp:
            (tmp / "a.txt").write_text("2")
            raise RuntimeError("boom")
    assert (out / "a.txt").read_text() == "1"
    assert _hidden(tmp_path) == []


def test_stale_folder_of_a_dead_run_is_removed_and_a_live_ones_kept(tmp_path):
    out = tmp_path / "r"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".r.flexarm-{dead.pid}-abc123"
    stale.mkdir()
    (stale / "half.png").write_text("")
    live = tmp_path / f".r.flexarm-{os.getppid()}-abc123"  # our parent is alive
    live.mkdir()
    other = tmp_path / ".r.tmp"  # the user's, not ours
    other.mkdir()
    with output_dir(out) as tmp:
        (tmp / "a.txt").write_text("1")
    assert sorted(_hidden(tmp_path)) == sorted([live.name, other.name])


def test_symlinked_out_folder_is_followed_not_replaced(tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    (real / "keep.txt").write_text("k")
    link = tmp_path / "link"
    link.symlink_to(real)
    with output_dir(link) as tmp:
        (tmp / "a.txt").write_text("1")
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert sorted(os.listdir(real)) == ["a.txt", "keep.txt"]


def test_single_file_writes_never_touch_the_users_tmp_file_and_follow_symlinks(tmp_path):
    target = tmp_path / "ctrl.h"
    users = tmp_path / "ctrl.h.tmp"
    users.write_text("the user's")
    target.write_text("old")
    os.chmod(target, 0o640)
    write_text_atomic("--out", target, "new")
    assert target.read_text() == "new" and users.read_text() == "the user's"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    link = tmp_path / "link.h"
    link.symlink_to(target)
    write_text_atomic("--out", link, "newer")
    assert link.is_symlink() and target.read_text() == "newer"
    assert sorted(os.listdir(tmp_path)) == ["ctrl.h", "ctrl.h.tmp", "link.h"]
    with pytest.raises(ConfigError, match="--out"):
        write_text_atomic("--out", tmp_path, "x")


def test_init_through_a_symlink_writes_the_target(tmp_path, capsys):
    target = tmp_path / "arm.toml"
    target.write_text("old")
    link = tmp_path / "my_arm.toml"
    link.symlink_to(target)
    assert main(["init", str(link)]) == 2  # exists: refused without --force
    assert main(["init", "--force", str(link)]) == 0
    assert link.is_symlink() and "[beam]" in target.read_text()
    assert (tmp_path / "my_arm.toml.tmp").exists() is False


def test_a_device_is_written_to_never_replaced(tmp_path):
    write_text_atomic("--out", "/dev/null", "nothing")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = subprocess.Popen(["cat", str(fifo)], stdout=subprocess.PIPE)
    write_text_atomic("--out", fifo, "through the pipe")
    assert reader.communicate(timeout=10)[0] == b"through the pipe"
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


@pytest.mark.slow
def test_killed_simulate_leaves_its_out_folder_old_or_new(tmp_path):
    """The real command, killed at random moments of its run: its three files change together or not at all."""
    import hashlib

    out = tmp_path / "run"

    def digest():
        return {n: hashlib.sha256((out / n).read_bytes()).hexdigest() for n in sorted(os.listdir(out))}

    def simulate(duration):
        return subprocess.Popen([sys.executable, "-m", "flexarm", "simulate", "--duration", str(duration),
                                 "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                env={**os.environ, "OPENBLAS_NUM_THREADS": "1"})

    assert simulate(2.0).wait(timeout=600) in (0, 3)
    before = digest()
    assert set(before) == {"run.png", "timeseries.csv", "metrics.json"}
    rng = random.Random(3)
    for k in range(4):
        proc = simulate(2.5 + 0.5 * k)  # another duration: every file differs from the last run's
        try:
            proc.wait(timeout=rng.uniform(1.0, 8.0))
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGKILL)
            proc.wait()
        now = digest()
        assert set(now) == set(before)
        same = [n for n in now if now[n] == before[n]]
        assert len(same) in (0, len(now)), same  # all old or all new
        before = now
    assert simulate(2.0).wait(timeout=600) in (0, 3)
    assert _hidden(tmp_path) == []
