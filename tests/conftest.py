"""Shared fixtures: the preset arms."""

import pytest

from flexarm.arm import default_arm


@pytest.fixture(scope="session")
def paper_arm():
    """The built-in paper arm (4.2 m cantilever, 30x20x2 mm tube, E = 27 GPa, 30 deg)."""
    return default_arm()
