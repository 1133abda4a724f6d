"""Shared fixtures, built once per test run: the preset arms and their workspaces.

A workspace (:class:`flexarm.experiments.Workspace`) builds each piece of an arm once (the
equivalent fit, the test arms, the sized impact, the discretised plants, the designs); the tests
share these, so the expensive pieces are computed once per session, not once per test.

The suite's matrices are small (at most a few hundred states): BLAS runs them on one thread.  A
second BLAS thread gains nothing at this size, and on a busy 2-core machine it makes one 83 x 83
``expm`` take 1 s instead of 5 ms (measured).  Set before numpy loads; a value already in the
environment is kept.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

# Under pytest-xdist (``make test`` runs the suite on every core) the workers share one numba cache
# (next to the kernel's source, or NUMBA_CACHE_DIR): numba's cache index is not safe for two
# processes saving different specialisations at once, so the loop compiles or loads under a file
# lock in that folder (flexarm.sim._numba_cache; tests/test_kernel_cache_lock.py), and a row count
# one worker compiled the other loads.

import pytest  # noqa: E402

from flexarm.arm import default_arm  # noqa: E402
from flexarm.experiments import Workspace  # noqa: E402


@pytest.fixture(scope="session")
def paper_arm():
    """The built-in paper arm (4.2 m cantilever, 30x20x2 mm tube, E = 27 GPa, 30 deg)."""
    return default_arm()


@pytest.fixture(scope="session")
def paper_ws(paper_arm):
    """The paper arm's workspace with the packaged gains file."""
    return Workspace(paper_arm)


@pytest.fixture(scope="session")
def other_arm(paper_arm):
    """An arm that is not the paper's: 3.6 m beam, 0.3 kg at the tip, 40 deg, a 2 ms loop."""
    import dataclasses

    a = paper_arm.with_elevation_deg(40.0).with_tip_mass(0.3)
    return dataclasses.replace(a, beam=dataclasses.replace(a.beam, length=3.6),
                               sensors=dataclasses.replace(a.sensors, rate=500.0), source="<test arm: 3.6 m, 0.3 kg>")


@pytest.fixture(scope="session")
def other_ws(other_arm):
    return Workspace(other_arm)


@pytest.fixture
def without_exudyn(monkeypatch):
    """Python as on a machine without Exudyn: importing ``exudyn`` (or a submodule) fails."""
    import builtins

    real_import = builtins.__import__

    def no_exudyn(name, *args, **kwargs):
        if name == "exudyn" or name.startswith("exudyn."):
            raise ImportError("no exudyn")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_exudyn)
