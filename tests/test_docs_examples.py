"""Every ``python`` example in README.md and docs/*.md runs as written.

A block is run in a fresh namespace, in a temporary folder holding ``my_arm.toml`` (the built-in arm
file, as ``flexarm init`` writes it).  A block preceded by the line ``<!-- fragment: ... -->`` is an
excerpt that names the caller's objects and is only compiled, not run.
"""

import re
from pathlib import Path

import pytest

from flexarm.arm import default_arm_text

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"(<!-- fragment:[^\n]*-->\n)?```python\n(.*?)```", re.S)


def _examples():
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for k, match in enumerate(BLOCK.finditer(page.read_text())):
            yield pytest.param(match.group(2), bool(match.group(1)), id=f"{page.relative_to(ROOT)}#{k + 1}")


@pytest.mark.slow
@pytest.mark.parametrize(("code", "fragment"), list(_examples()))
def test_example_runs(code, fragment, tmp_path, monkeypatch):
    compiled = compile(code, "<example>", "exec")
    if fragment:
        return
    (tmp_path / "my_arm.toml").write_text(default_arm_text())
    monkeypatch.chdir(tmp_path)
    exec(compiled, {"__name__": "__example__"})


def test_there_are_examples():
    assert sum(1 for _ in _examples()) >= 3
