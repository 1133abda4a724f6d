"""The curated public API: every name resolves, and importing the package stays cheap."""

import subprocess
import sys

import flexarm


def test_every_exported_name_resolves():
    for name in flexarm.__all__:
        assert getattr(flexarm, name) is not None, name


def test_import_does_not_load_heavy_stages():
    code = "import sys, flexarm, flexarm.cli; print(sorted(m for m in ('sympy', 'numba') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_pipeline_from_the_top_level(paper_arm):
    fit = flexarm.fit_equivalent(paper_arm)
    flat = flexarm.flat_output(fit.linear)
    assert abs(sum(flat.c) - 1.0) < 1e-12
    ctrl = flexarm.design_adrc(flat, 1.1, 1.32, 1e-3, theta_ref=fit.static.angles)
    assert ctrl.dt == 1e-3
