"""The continuous arm: section, modes (analytic and finite elements), static sag, sensor placement."""

from .fem import BeamMesh, assemble, fem_modes, uniform_mesh
from .modes import BeamModes, beam_modes, cantilever_modes, cantilever_roots
from .placement import SensorPlacement, sensor_placement
from .statics import StaticSag, static_sag, static_sag_elastica, static_sag_linear

__all__ = [
    "BeamMesh",
    "BeamModes",
    "SensorPlacement",
    "StaticSag",
    "assemble",
    "beam_modes",
    "cantilever_modes",
    "cantilever_roots",
    "fem_modes",
    "sensor_placement",
    "static_sag",
    "static_sag_elastica",
    "static_sag_linear",
    "uniform_mesh",
]
