"""flexarm report: one self-contained HTML file, parsed (every section, every image decodes, nothing
from the network) and rendered by headless Chromium to a screenshot that is not blank."""

import base64
import io
import re
import shutil
import subprocess
from html.parser import HTMLParser

import numpy as np
import pytest

import flexarm
from flexarm.cli import main
from flexarm.report import SECTION_KEYS

from models import OTHER_ARM


class _Collect(HTMLParser):
    def __init__(self):
        super().__init__()
        self.sections, self.images, self.links, self.text = [], [], [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "section":
            self.sections.append(a.get("id"))
        if tag == "img":
            self.images.append(a.get("src", ""))
        for key in ("src", "href"):
            if key in a:
                self.links.append(a[key])
        if tag in ("script", "link", "iframe", "object", "embed"):
            self.links.append(f"<{tag}>")

    def handle_data(self, data):
        self.text.append(data)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """The report of a 3.2 m aluminium arm with two cases and a small sweep of it."""
    base = tmp_path_factory.mktemp("report")
    (base / "arm.toml").write_text(OTHER_ARM)
    (base / "spec.toml").write_text('arm = "arm.toml"\ncases = ["free", "lqr"]\nsamples = 3\nduration = 1.0\n'
                                    '[vary]\ntip_mass = { uniform = [0.0, 0.4] }\n[pass]\nsettle_3deg_s = 1.0\n')
    assert main(["sweep", str(base / "spec.toml"), "--out", str(base / "sweep"), "--workers", "1"]) == 0
    out = base / "report.html"
    assert main(["report", str(base / "arm.toml"), "--cases", "free,lqr", "--duration", "3",
                 "--sweep", str(base / "sweep"), "--out", str(out)]) == 0
    page = out.read_text(encoding="utf-8")
    parsed = _Collect()
    parsed.feed(page)
    return base, out, page, parsed


@pytest.mark.slow
def test_every_section_is_there_and_says_what_the_library_says(report):
    base, _, _, parsed = report
    assert parsed.sections == [f"section-{k}" for k in SECTION_KEYS]
    text = " ".join(parsed.text)
    arm = flexarm.load_arm(base / "arm.toml")
    omega1 = flexarm.beam_modes(arm, 4).omega[0]
    assert f"{omega1:.4g}" in text
    c = flexarm.flat_output(flexarm.fit_equivalent(arm).linear).c
    assert all(f"{x:.4g}" in text for x in c)
    assert "Clopper-Pearson" in text and "flexarm simulate" in text and "lqr" in text


def test_every_image_is_an_embedded_png_and_nothing_comes_from_the_network(report):
    from PIL import Image

    _, _, page, parsed = report
    # 1 modes figure, 1 Bode plot (lqr; free has no controller), 1 impact overlay, 2 sweep figures
    assert len(parsed.images) == 5
    for src in parsed.images:
        assert src.startswith("data:image/png;base64,")
        data = base64.b64decode(src.split(",", 1)[1], validate=True)
        with Image.open(io.BytesIO(data)) as im:
            im.verify()
            assert im.size[0] > 300 and im.size[1] > 200
    assert all(link.startswith(("data:", "#")) for link in parsed.links), parsed.links
    assert not re.search(r"https?://", page)


def _chromium():
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("Debian's chromium is not installed (.ci/run installs it: apt-get install -y chromium)")


def test_chromium_renders_it_to_a_screenshot_that_is_not_blank(report, tmp_path):
    from PIL import Image

    _, out, _, _ = report
    shot = tmp_path / "shot.png"
    cmd = [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}",
           f"--screenshot={shot}", "--window-size=1200,2400", out.as_uri()]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert done.returncode == 0 and shot.is_file(), done.stderr[-2000:]
    with Image.open(shot) as im:
        gray = np.asarray(im.convert("L"), dtype=float)
    assert gray.shape == (2400, 1200)
    assert gray.std() > 20.0                          # text, tables and figures, not one colour
    assert np.mean(gray < 128) > 0.01                 # some ink on the page


@pytest.mark.parametrize("argv,message", [
    (["--out", "r.txt"], r"--out = 'r\.txt': expected an \.html file"),
    (["--cases", "adrc_fast", "--out", "r.html"], r"--cases = 'adrc_fast': expected cases of free"),
    (["--sweep", ".", "--out", "r.html"], r"--sweep = '\.': expected a flexarm sweep folder with its summary\.json"),
    (["--duration", "0", "--out", "r.html"], r"--duration = 0\.0: expected a duration in \[1, 3600\] s"),
])
def test_bad_options_are_one_line_exit_2_and_write_nothing(argv, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["report", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.search(message, err[0]), err
    assert list(tmp_path.iterdir()) == []


def test_the_designs_section_says_which_tables_were_tuned_for_another_arm(other_arm):
    from flexarm.report.document import Text
    from flexarm.report.experiment_sections import design_sections

    fit = flexarm.fit_equivalent(other_arm)
    lines = [b.text for b in design_sections(other_arm, fit, ["adrc_paper", "adrc_tuned"]).blocks
             if isinstance(b, Text)]
    tuned = next(t for t in lines if t.startswith("adrc_tuned:"))
    assert "tuned for <built-in paper arm>, not for this arm" in tuned
    assert "tuned for" not in next(t for t in lines if t.startswith("adrc_paper:"))
