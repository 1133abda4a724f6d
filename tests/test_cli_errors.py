"""Bad options across the subcommands: one line naming the option, exit 2, no traceback, nothing written."""

import pytest

from flexarm.cli import main


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("argv,field", [
    (["design", "--dt", "0.2"], "--dt = 0.2"),
    (["design", "--dt", "0"], "--dt = 0.0"),
    (["simulate", "--controller", "adrc", "--dt", "2", "--duration", "1"], "--dt = 2.0"),
    (["simulate", "--controller", "adrc", "--duration", "0.0001"], "duration = 0.0001"),
    (["simulate", "--controller", "none", "--duration", "10000", "--dt", "1e-5"], "duration / dt"),
    (["simulate", "--controller", "adrc", "--peak-force", "-10"], "--peak-force = -10.0"),
    (["compare", "--duration", "-1"], "--duration = -1.0"),
])
def test_bad_options(capsys, argv, field):
    code, out, err = run_cli(capsys, *argv)
    assert code == 2, err
    assert out == ""
    assert len(err.strip().splitlines()) == 1 and field in err and "expected" in err


def test_compare_checks_out_before_running(tmp_path, capsys):
    afile = tmp_path / "afile"
    afile.write_text("keep me")
    code, _, err = run_cli(capsys, "compare", "--quiet", "--out", str(afile))
    assert code == 2 and "a folder (a file of that name exists)" in err
    assert afile.read_text() == "keep me"
    code, _, err = run_cli(capsys, "compare", "--quiet", "--out", str(tmp_path / "missing" / "dir"))
    assert code == 2 and "whose parent" in err


def test_unwritable_out_folder(tmp_path, capsys, monkeypatch):
    """A folder the user may not write into (simulated: this suite may run as root)."""
    import tempfile

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkdtemp", refuse)
    code, _, err = run_cli(capsys, "modes", "--json")  # no --out: unaffected
    assert code == 0
    code, _, err = run_cli(capsys, "design", "--controller", "adrc", "--out", str(tmp_path / "figs"))
    assert code == 2 and "--out" in err and "can be written (Permission denied)" in err
    assert not (tmp_path / "figs").exists()


def test_out_under_a_file_is_refused_and_nothing_is_left(tmp_path, capsys):
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    code, _, err = run_cli(capsys, "init", str(blocker / "arm.toml"))
    assert code == 2 and "arm.toml" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blocker"]


def test_output_dir_replaces_its_own_earlier_files_only(tmp_path):
    from flexarm.cli._common import output_dir

    out = tmp_path / "results"
    out.mkdir()
    (out / "case_old.png").write_text("stale")
    (out / "notes.txt").write_text("the user's")
    with output_dir(out, owns=("case_*.png",)) as tmp:
        (tmp / "case_new.png").write_text("fresh")
    assert sorted(p.name for p in out.iterdir()) == ["case_new.png", "notes.txt"]
    # a failing body changes nothing
    with pytest.raises(RuntimeError):
        with output_dir(out, owns=("case_*.png",)) as tmp:
            (tmp / "case_other.png").write_text("half")
            raise RuntimeError("boom")
    assert sorted(p.name for p in out.iterdir()) == ["case_new.png", "notes.txt"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".results")]
