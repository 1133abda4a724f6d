"""The arm description: a TOML file validated into frozen objects in SI units.

The public file format (see ``data/paper_arm.toml``)::

    [arm]          elevation_deg, gravity
    [root]         length, mass, centroid, inertia
    [beam]         length, youngs_modulus, density, elements
    [beam.section] shape = "rect_tube" (width, height, wall) | "custom" (area, second_moment)
    [tip]          mass
    [damping]      model = "modal" | "kelvin_voigt" | "rayleigh", modal_ratio, coefficient
    [cylinder]     stiffness, damping
    [actuator]     torque_limit, max_torque, lag
    [sensors]      rate, noise_deg, quantisation_deg, delay, seed, kind, output_rate, filter_hz,
                   fusion_time, accel_noise, gyro_noise_deg, gyro_bias_deg, misalignment_deg,
                   accel_gate, accel_bias, accel_walk, gyro_walk_deg, scale_error, cross_axis,
                   accel_resolution, gyro_resolution_deg, accel_range, polled; injected faults: dropout_rate,
                   dropout_burst, nan_frame_rate, stuck_sensor, stuck_at, stuck_for, faults_from,
                   faults_until
    [impact]       position_fraction, duration, tip_swing_deg, peak_force
    [drive]        type ("torque" | "electric_cylinder"), anchor, attach, stroke, the cylinder's data
    [chassis]      stiffness, damping, inertia (absent: rigid)

Angles are degrees in the file and radians inside (``ArmSpec.elevation``).

Every value is checked twice: its type and range (the schema), then its plausibility for a flexible
arm (:data:`PLAUSIBLE`, ranges in SI), where a value off by a unit factor (mm for m, GPa for Pa, g for
kg, g/cm^3 for kg/m^3, radians for degrees) is named with the likely slip.  A value that matters and
that the file does not give is derived from the arm by a stated rule (:data:`DERIVED_RULES`) and
recorded in ``ArmSpec.assumed``.  Input files are bounded (:data:`MAX_FILE_BYTES`,
:data:`MAX_DEPTH`, :data:`MAX_STRING`); :func:`read_toml` reads any of flexarm's TOML inputs so.
Variants are made with :func:`dataclasses.replace`, e.g.
``replace(arm, elevation=np.radians(45))`` or :meth:`ArmSpec.with_tip_mass`.

The package's modules, one concept each: :mod:`~flexarm.arm.spec` (the frozen specs of the arm and
its parts), :mod:`~flexarm.arm.drive` (the luffing drive and the chassis), :mod:`~flexarm.arm.sensor_faults`
(the injected sensor faults' spec),
:mod:`~flexarm.arm.checks` (one value's checks), :mod:`~flexarm.arm.schema` (the file's tables and
keys: required or default, type and range; the defaults are the specs'),
:mod:`~flexarm.arm.plausible` (plausible ranges with the unit slips, the whole arm's checks, the
drive's strength), :mod:`~flexarm.arm.derived` (the values derived from the arm itself),
:mod:`~flexarm.arm.toml_input` (bounded reading of any TOML input), :mod:`~flexarm.arm.reading`
(text or file to an :class:`ArmSpec`) and :mod:`~flexarm.arm.files` (the packaged arm files'
texts).  Every public name is importable from ``flexarm.arm``.
"""

from __future__ import annotations

from .derived import (ACTUATOR_LIMIT_FRACTION, CYLINDER_DAMPING_RATIO as CYLINDER_DAMPING_RATIO,
                      CYLINDER_FREQUENCY_MULTIPLE as CYLINDER_FREQUENCY_MULTIPLE,
                      DERIVED_RULES as DERIVED_RULES,
                      first_frequency_estimate, holding_torque_estimate, rigid_holding_torque)
from .drive import DRIVE_KEYS, DRIVE_TYPES, ChassisSpec, DriveSpec
from .files import EXAMPLES, TEMPLATE_DERIVED as TEMPLATE_DERIVED, arm_template_text, default_arm_text, example_arm_text
from .plausible import (FIRST_FREQUENCY_HZ as FIRST_FREQUENCY_HZ, MAX_ROOT_TO_BEAM as MAX_ROOT_TO_BEAM,
                        MAX_SAG_SLOPE as MAX_SAG_SLOPE, MAX_TIP_TO_BEAM as MAX_TIP_TO_BEAM, PLAUSIBLE as PLAUSIBLE,
                        ZERO_OR_AT_LEAST as ZERO_OR_AT_LEAST, check_drive)
from .reading import default_arm, example_arm, load_arm, parse_arm
from .schema import (DAMPING_MODELS, DRIVE_SCHEMA as DRIVE_SCHEMA, MAX_ELEMENTS, REQUIRED_TABLES as REQUIRED_TABLES,
                     SCHEMA as SCHEMA, SECTION_KEYS as SECTION_KEYS, Rule as Rule)
from .sensor_faults import SensorFaultSpec
from .spec import (DEFAULT_MODAL_RATIO as DEFAULT_MODAL_RATIO, ActuatorSpec, ArmSpec, BeamSpec, CylinderSpec, ImpactSpec,
                   RootSpec, Section, SensorSpec)
from .toml_input import MAX_DEPTH, MAX_FILE_BYTES, MAX_STRING, parse_toml, read_toml

__all__ = [
    "DAMPING_MODELS",
    "Section",
    "RootSpec",
    "BeamSpec",
    "CylinderSpec",
    "ActuatorSpec",
    "SensorSpec",
    "SensorFaultSpec",
    "ImpactSpec",
    "DriveSpec",
    "ChassisSpec",
    "DRIVE_TYPES",
    "DRIVE_KEYS",
    "ArmSpec",
    "load_arm",
    "parse_arm",
    "default_arm",
    "default_arm_text",
    "arm_template_text",
    "EXAMPLES",
    "example_arm",
    "example_arm_text",
    "check_drive",
    "rigid_holding_torque",
    "read_toml",
    "parse_toml",
    "holding_torque_estimate",
    "first_frequency_estimate",
    "MAX_FILE_BYTES",
    "MAX_DEPTH",
    "MAX_STRING",
    "MAX_ELEMENTS",
    "ACTUATOR_LIMIT_FRACTION",
]
