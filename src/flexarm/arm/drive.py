"""The luffing drive and the chassis under O: :class:`DriveSpec` and :class:`ChassisSpec`.

The drive is the ideal torque at O or a cylinder (electric or hydraulic) from a chassis pin to rod
1; its geometry (pin-to-pin length, moment arm) and its nut model are methods of the spec.  Whether
a drive can hold its arm is :func:`flexarm.arm.plausible.check_drive`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


#: The drives of ``[drive] type``: today's ideal torque at O, a lead-screw electric cylinder, or a
#: hydraulic cylinder on a proportional valve.
DRIVE_TYPES = ("torque", "electric_cylinder", "hydraulic_cylinder")
#: The keys of each cylinder type besides the geometry (``anchor``, ``attach``, ``stroke``) and the
#: mounts (``axial_stiffness``, ``axial_damping``).
DRIVE_KEYS = {
    "electric_cylinder": ("no_load_speed", "stall_force", "efficiency", "lead", "rotor_inertia", "voltage",
                          "stall_current", "rated_force", "duty_rating", "backlash"),
    "hydraulic_cylinder": ("piston_area", "supply_pressure", "tank_pressure", "flow_gain", "valve_time_constant",
                           "deadband", "bulk_modulus", "dead_volume", "leakage", "rod_area"),
}


@dataclass(frozen=True)
class DriveSpec:
    """The luffing drive: an ideal torque at O (``type = "torque"``) or an electric cylinder.

    The cylinder is a pin-to-pin strut from the chassis ``anchor`` to a point on rod 1 at
    ``attach`` from O.  Its length and moment arm follow from the elevation of rod 1 relative to
    the chassis (:meth:`length`, :meth:`moment_arm`; law of cosines).  The electric cylinder is a
    DC motor driving a lead screw: at duty ``d`` in [-1, 1] it extends at
    ``no_load_speed * (d - F / stall_force)`` against a load ``F`` (its torque-speed line), the
    screw's friction is a Coulomb force ``(1/efficiency - 1) |F|`` (so that the load cannot drive
    it back when ``efficiency < 0.5``: self-locking), the rotor and screw inertia reflect to the
    nut as ``rotor_inertia (2 pi / lead)^2`` and the screw, mounts and chassis points are one
    axial spring and damper, behind a play of ``backlash`` between the screw's nut and the spring
    (a dead zone: while it is open the cylinder carries no force and the motor runs unloaded).

    Attributes
    ----------
    type : str
        One of :data:`DRIVE_TYPES`.
    anchor : tuple of float
        Chassis pin ``(x, y)`` relative to O [m] (x toward the boom, y up).
    attach : float or None
        Distance of the rod pin from O along rod 1 [m] (None: at O', the root's length).
    stroke : tuple of float
        Pin-to-pin length limits ``(shortest, longest)`` [m].
    no_load_speed : float
        Extension speed at full duty without load [m/s].
    stall_force : float
        Thrust at full duty and zero speed, raising (screw losses included) [N].
    efficiency : float
        Forward efficiency of screw and gear [-]; below 0.5 the screw is self-locking.
    lead : float
        Nut travel per motor revolution (gear and spindle) [m].
    rotor_inertia : float
        Rotor, gear and screw inertia referred to the motor shaft [kg m^2].
    axial_stiffness : float
        Screw, mounts and chassis points in series [N/m].
    axial_damping : float
        [N s/m].
    voltage : float
        Supply voltage [V] (the current is reported against ``stall_current``).
    stall_current : float
        Motor current at full duty and zero speed [A].
    rated_force : float or None
        The catalogue's rated thrust [N] for the thermal duty (None: half the stall force).
    duty_rating : float
        The catalogue's thermal duty cycle at rated thrust [-].
    backlash : float
        The play of the screw and nut (and the mounts' pins) along the cylinder [m]; 0: none.
    piston_area : float
        Hydraulic: the piston's area, the cap side's [m^2].
    rod_area : float
        Hydraulic: the rod's own cross-section [m^2] (not the rod side's area: that is the annulus
        ``piston_area - rod_area``, :attr:`annulus_area`; 0: a double-rod, symmetric cylinder, one
        area both ways).
    supply_pressure, tank_pressure : float
        Hydraulic: [Pa].
    flow_gain : float
        Hydraulic: the valve's flow at full opening without load [m^3/s].
    valve_time_constant : float
        Hydraulic: the valve's first-order lag [s] (the flow's, in the model).
    deadband : float
        Hydraulic: the valve's overlap, a fraction of the opening [-].
    bulk_modulus : float
        Hydraulic: the oil's effective bulk modulus (hoses included) [Pa].
    dead_volume : float
        Hydraulic: the oil of each chamber and its line at its end of the stroke [m^3].
    leakage : float
        Hydraulic: the valve's and the piston's flow-pressure coefficient [m^3/(s Pa)].

    The hydraulic cylinder uses the same nut model (:meth:`nut_mass` ...): the nut is the oil's
    displaced volume over the piston area, driven at ``flow_gain / piston_area`` per unit opening
    with the leakage as its damping (``piston_area^2 / leakage``) and the valve's lag as its
    inertia; the oil column (:meth:`oil_stiffness`) is a spring in series with the mounts; the
    flow falls with the load as ``sqrt(1 - F / F_push)`` extending and ``sqrt(1 + F / F_pull)``
    retracting (:meth:`flow_factor`, the loop's step).  With unequal areas (``rod_area > 0``) the
    nut is the cap side's: ``flow_gain`` is the flow into the cap side at full opening without load,
    ``F_push = p_s A - p_t A_annulus`` and ``F_pull = p_s A_annulus - p_t A`` (``A = piston_area``
    the cap side's, ``A_annulus = piston_area - rod_area`` the rod side's; :attr:`force_limit`,
    :attr:`pull_force_limit`), and a symmetric valve (one flow coefficient on every edge) retracts
    at ``sqrt(F_pull / F_push)`` of the extending speed (:attr:`retract_speed_ratio`: the cap
    side's larger outflow meters through the same edge).
    """

    type: str = "torque"
    anchor: tuple[float, float] = (0.0, 0.0)
    attach: float | None = None
    stroke: tuple[float, float] = (0.0, 0.0)
    no_load_speed: float = 0.05
    stall_force: float = 3000.0
    efficiency: float = 0.3
    lead: float = 0.001
    rotor_inertia: float = 1.0e-5
    axial_stiffness: float = 5.0e6
    axial_damping: float = 2000.0
    voltage: float = 24.0
    stall_current: float = 40.0
    rated_force: float | None = None
    duty_rating: float = 0.2
    backlash: float = 0.0
    piston_area: float = 1.26e-3
    supply_pressure: float = 1.6e7
    tank_pressure: float = 0.0
    flow_gain: float = 1.0e-4
    valve_time_constant: float = 0.01
    deadband: float = 0.02
    bulk_modulus: float = 7.0e8
    dead_volume: float = 1.0e-4
    leakage: float = 2.0e-12
    rod_area: float = 0.0

    @property
    def is_cylinder(self) -> bool:
        """True for a cylinder (not the ideal torque)."""
        return self.type != "torque"

    @property
    def self_locking(self) -> bool:
        """True when the load cannot drive the screw back (``efficiency < 0.5``)."""
        return self.efficiency < 0.5

    @property
    def friction_ratio(self) -> float:
        """The screw's Coulomb friction per newton of axial load, ``1/efficiency - 1`` [-]."""
        return 1.0 / self.efficiency - 1.0

    @property
    def motor_stall_force(self) -> float:
        """The motor's stall force at the nut without screw friction, ``stall_force / efficiency`` [N]."""
        return self.stall_force / self.efficiency

    @property
    def reflected_mass(self) -> float:
        """Rotor, gear and screw inertia reflected to the nut, ``J (2 pi / lead)^2`` [kg]."""
        return self.rotor_inertia * (2.0 * math.pi / self.lead) ** 2

    @property
    def hydraulic(self) -> bool:
        return self.type == "hydraulic_cylinder"

    # -- the nut model common to both cylinders (see the class text)

    @property
    def speed(self) -> float:
        """The nut's speed at full command without load [m/s]."""
        return self.flow_gain / self.piston_area if self.hydraulic else self.no_load_speed

    @property
    def nut_damping(self) -> float:
        """The nut's damping: the motor line's ``F_i0 / v0``, or ``A^2 / leakage`` [N s/m]."""
        return self.piston_area ** 2 / self.leakage if self.hydraulic else self.motor_stall_force / self.no_load_speed

    @property
    def command_force(self) -> float:
        """The force on the nut per unit of command [N]: ``F_i0``, or ``nut_damping * speed``."""
        return self.nut_damping * self.speed if self.hydraulic else self.motor_stall_force

    @property
    def nut_mass(self) -> float:
        """The nut's inertia: the reflected rotor, or ``nut_damping * valve_time_constant`` [kg]."""
        return self.nut_damping * self.valve_time_constant if self.hydraulic else self.reflected_mass

    @property
    def nut_friction(self) -> float:
        """The Coulomb friction per newton of load [-] (0 for the hydraulic cylinder)."""
        return 0.0 if self.hydraulic else self.friction_ratio

    @property
    def annulus_area(self) -> float:
        """Hydraulic: the rod side's area ``piston_area - rod_area`` [m^2]."""
        return self.piston_area - self.rod_area

    @property
    def force_limit(self) -> float:
        """The thrust at full command and zero speed, extending [N]: the stall force, or
        ``p_s A - p_t A_annulus``, ``A = piston_area``, ``A_annulus = piston_area - rod_area``
        (:attr:`annulus_area`; ``(p_s - p_t) A`` for the symmetric cylinder)."""
        if self.hydraulic:
            return self.supply_pressure * self.piston_area - self.tank_pressure * self.annulus_area
        return self.stall_force

    @property
    def pull_force_limit(self) -> float:
        """The pull at full command and zero speed, retracting [N]: the stall force, or
        ``p_s A_annulus - p_t A``, ``A = piston_area``, ``A_annulus = piston_area - rod_area``
        (:attr:`annulus_area`)."""
        if self.hydraulic:
            return self.supply_pressure * self.annulus_area - self.tank_pressure * self.piston_area
        return self.stall_force

    @property
    def retract_speed_ratio(self) -> float:
        """The no-load retracting speed over the extending one at the same opening [-]:
        ``sqrt(F_pull / F_push)`` for the hydraulic cylinder on a symmetric valve, 1 otherwise."""
        if not self.hydraulic or self.rod_area == 0.0:
            return 1.0
        return math.sqrt(self.pull_force_limit / self.force_limit)

    def flow_factor(self, command: float, force: float) -> float:
        """The nut's speed at ``command`` in [-1, 1] against the axial ``force`` [N] (compression
        > 0), over the no-load speed at full command (:attr:`speed`) [-], in steady state: the
        hydraulic valve's deadband, orifice law per direction and area ratio (class text); the
        electric cylinder's frictionless motor line ``d - F / F_i0``.  The loop's step applies the
        same law per sample; a plain function for other plants."""
        d = min(max(float(command), -1.0), 1.0)
        if not self.hydraulic:
            return d - force / self.motor_stall_force
        x = abs(d)
        x = 0.0 if x <= self.deadband else (x - self.deadband) / (1.0 - self.deadband)
        if d >= 0.0:
            return x * math.sqrt(max(0.0, 1.0 - force / self.force_limit))
        return -x * math.sqrt(max(0.0, 1.0 + force / self.pull_force_limit)) * self.retract_speed_ratio

    def oil_stiffness(self, length: float) -> float:
        """The oil column's stiffness at pin-to-pin ``length`` [N/m]:
        ``beta (A^2 / V_A + A_annulus^2 / V_B)``, ``V_A = V_0 + A (L - L_min)``,
        ``V_B = V_0 + A_annulus (L_max - L)``: ``A = piston_area`` the cap side's area,
        ``A_annulus = piston_area - rod_area`` the rod side's (:attr:`annulus_area`; ``= A`` for the
        symmetric cylinder)."""
        A, A_annulus, lo, hi = self.piston_area, self.annulus_area, self.stroke[0], self.stroke[1]
        va = self.dead_volume + A * (length - lo)
        vb = self.dead_volume + A_annulus * (hi - length)
        if A_annulus == A:
            return self.bulk_modulus * A * A * (1.0 / va + 1.0 / vb)
        return self.bulk_modulus * (A * A / va + A_annulus * A_annulus / vb)

    def series_stiffness(self, length: float) -> float:
        """The nut-to-pin stiffness [N/m]: the mounts, and for hydraulics the oil column in series."""
        if not self.hydraulic:
            return self.axial_stiffness
        return 1.0 / (1.0 / self.oil_stiffness(length) + 1.0 / self.axial_stiffness)

    @property
    def rated(self) -> float:
        """The rated thrust [N] of the thermal duty."""
        return 0.5 * self.stall_force if self.rated_force is None else self.rated_force

    def attach_distance(self, root_length: float) -> float:
        """The rod pin's distance from O [m] (``attach``, default O' at ``root_length``)."""
        return root_length if self.attach is None else self.attach

    def length(self, angle: float, root_length: float) -> float:
        """Pin-to-pin length [m] at rod-1 angle ``angle`` [rad] relative to the chassis:
        ``L^2 = a^2 + |A|^2 - 2 a (x_A cos(angle) + y_A sin(angle))``."""
        a = self.attach_distance(root_length)
        xa, ya = self.anchor
        return math.sqrt(a * a + xa * xa + ya * ya - 2.0 * a * (xa * math.cos(angle) + ya * math.sin(angle)))

    def moment_arm(self, angle: float, root_length: float) -> float:
        """``dL/dangle`` [m]: the torque at O per newton of thrust (> 0 when extending raises rod 1)."""
        a = self.attach_distance(root_length)
        xa, ya = self.anchor
        return a * (xa * math.sin(angle) - ya * math.cos(angle)) / self.length(angle, root_length)

    def moment_arm_slope(self, angle: float, root_length: float) -> float:
        """``d^2L/dangle^2`` [m/rad]."""
        a = self.attach_distance(root_length)
        xa, ya = self.anchor
        r = self.moment_arm(angle, root_length)
        return (a * (xa * math.cos(angle) + ya * math.sin(angle)) - r * r) / self.length(angle, root_length)


@dataclass(frozen=True)
class ChassisSpec:
    """The chassis under O: a rotation about O with a spring, a damper and an inertia.

    Attributes
    ----------
    stiffness : float
        [N m/rad]; ``inf`` is a rigid chassis (the default).
    damping : float
        [N m s/rad].
    inertia : float
        About O [kg m^2].
    """

    stiffness: float = math.inf
    damping: float = 0.0
    inertia: float = 0.0

    @property
    def rigid(self) -> bool:
        return not math.isfinite(self.stiffness)

    def frequency(self) -> float:
        """The chassis' own rocking frequency (arm removed) ``sqrt(k/J) / 2 pi`` [Hz]."""
        return math.sqrt(self.stiffness / self.inertia) / (2.0 * math.pi) if not self.rigid else math.inf
