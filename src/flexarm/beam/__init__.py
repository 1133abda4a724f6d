"""The continuous arm: section, modes (analytic and finite elements), static sag, sensor placement."""

from ..arm import ArmSpec
from ..errors import ConfigError
from .fem import BeamMesh, assemble, fem_modes, uniform_mesh
from .modes import BeamModes, cantilever_modes, cantilever_roots
from .pinned import HingedModes, hinged_matrices, hinged_modes
from .placement import SensorPlacement, sensor_placement
from .statics import StaticSag, static_sag, static_sag_elastica, static_sag_linear

__all__ = [
    "BeamMesh",
    "BeamModes",
    "HingedModes",
    "SensorPlacement",
    "StaticSag",
    "assemble",
    "beam_modes",
    "cantilever_modes",
    "cantilever_roots",
    "fem_modes",
    "hinged_matrices",
    "hinged_modes",
    "sensor_placement",
    "static_sag",
    "static_sag_elastica",
    "static_sag_linear",
    "uniform_mesh",
]


def beam_modes(arm: ArmSpec, n_modes: int = 3, method: str = "analytic") -> BeamModes:
    """Modes of the arm's cantilever: ``"analytic"`` (uniform beam, tip mass) or ``"fem"``
    (Hermite elements, ``arm.beam.elements``)."""
    if method == "analytic":
        return cantilever_modes(arm.beam, arm.tip_mass, n_modes)
    if method == "fem":
        return fem_modes(arm.beam, arm.tip_mass, n_modes)
    raise ConfigError("method", method, 'one of "analytic", "fem"')
