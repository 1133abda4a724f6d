"""docs/guide.md shows what the commands print on its boom (docs/my_boom.toml): the quick ones re-run here."""

from pathlib import Path

from flexarm.cli import main

DOCS = Path(__file__).resolve().parents[1] / "docs"


def test_the_guides_modes_output_is_what_modes_prints(capsys, monkeypatch):
    monkeypatch.chdir(DOCS)
    assert main(["modes", "my_boom.toml"]) == 0
    out, err = capsys.readouterr()
    guide = (DOCS / "guide.md").read_text()
    for line in out.splitlines() + err.splitlines():
        assert line.rstrip() in guide, line


def test_the_guides_unit_slips_are_refused_as_shown(capsys, monkeypatch, tmp_path):
    text = (DOCS / "my_boom.toml").read_text()
    guide = (DOCS / "guide.md").read_text()
    for old, new in (("height = 0.050 ", "height = 50.0  "), ("\nmass = 1.5 ", "\nmass = 1500")):
        assert old in text
        path = tmp_path / "slip.toml"
        path.write_text(text.replace(old, new))
        assert main(["modes", str(path)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].replace(str(path), "slip.toml") in guide.replace("slip2.toml", "slip.toml")
