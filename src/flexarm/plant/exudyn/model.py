"""The arm file's arm as an Exudyn multibody system: rigid root rod, ANCF cable beam, tip mass, gravity.

A second plant, independent of the linearised Hermite test arm: a geometrically exact flexible
multibody model built and solved by Exudyn (a C++ engine), sharing nothing with flexarm's own
plant but the arm file.

- Rod 1 (O-O') is an ``ObjectRigidBody2D`` whose node sits at the hinge O (reference angle
  ``theta0``, centre of mass at ``arm.root.centroid`` along the rod, inertia about O); the hinge is
  two coordinate constraints on the node's position.
- The beam is ``arm.beam.elements`` ``ObjectANCFCable2D`` elements (Euler-Bernoulli, large
  deformation, material curvature) on ``NodePoint2DSlope1`` nodes, straight along rod 1 in the
  reference configuration, with the beam's ``EI``, ``rhoA`` and axial stiffness ``E A`` (nearly
  inextensible: the linear plant is exactly so).  Node 0 is clamped to the rod at O' by a
  ``GenericJoint`` (planar position and rotation).
- The tip mass is an ``ObjectMassPoint2D`` tied to the last node by two coordinate constraints.
- Gravity acts on every body as a mass-proportional load.
- The drive is a torque on rod 1, ``tau = tau_s + u``; with the motor ``"locked"`` the cylinder is a
  rotational spring-damper at O (``arm.cylinder``) about the static angle, and ``tau_s`` holds the
  static load.  A cylinder drive (``[drive] type``) and a rocking chassis are a force element with
  the nut's and the chassis' own coordinates (:mod:`flexarm.plant.exudyn.drive`); the nut held
  is the motor-locked arm.
- The impact is a force on the beam at its arc length, along the upward normal of the sagged beam
  there (fixed in direction, as in the linear plant).
- Damping (:mod:`flexarm.plant.damping_models`, the same three models as the linear plant):
  ``"kelvin_voigt"`` is the cable's own ``bendingDamping = beta EI`` (material, geometrically
  exact).  ``"modal"`` and ``"rayleigh"`` are a damping matrix on all coordinates built from
  Exudyn's own linearisation at the static sag and turned with rod 1
  (:mod:`flexarm.plant.exudyn.damping`), so that neither a rigid rotation nor a large luffing
  move is damped.  Nothing else dissipates but the drive and, when asked, the integrator
  (:attr:`ExudynOptions.spectral_radius`).

The static sag is Exudyn's own static solver with rod 1 held at ``theta0`` by a coordinate
constraint; its reaction is the holding torque ``tau_s``.  The dynamic run starts from that state
with the constraint switched off.  Angles are the cable's slope angle ``atan2(r'_y, r'_x)`` at the
sensor points, rod 1's node angle for sensor 1.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from ...arm import ArmSpec
from ...beam import beam_modes, sensor_placement
from ...errors import ConfigError, DivergenceError
from ..damping_models import DampingModel
from .damping import CoRotatedDamping
from .drive import DriveElement, needs_drive_element
from .options import ExudynOptions, quiet, require_exudyn

__all__ = ["ExudynStatics", "ArmSystem", "ROOTS"]

log = logging.getLogger(__name__)

ROOTS = ("torque", "locked")


@dataclass(frozen=True, eq=False)
class ExudynStatics:
    """The static sag as Exudyn's static solver finds it (rod 1 held at ``theta0``).

    Attributes
    ----------
    static_angles : numpy.ndarray
        Absolute elevations at rod 1, A2 and the tip [rad].
    holding_torque : float
        ``tau_s`` at O [N m] (the reaction of the constraint that holds rod 1).
    static_tip_deflection : float
        Tip displacement normal to rod 1 from the straight beam [m] (negative: down).
    node_xy : numpy.ndarray
        ``(elements + 1, 2)`` positions of the beam nodes relative to O [m].
    sensor_positions : tuple of float
        Arc lengths of sensors 2 (A2) and 3 (tip) from O' [m].
    force_position : float
        Arc length of the impact point from O' [m].
    force_direction : numpy.ndarray
        ``(2,)`` upward unit normal of the sagged beam at the impact point (world frame).
    """

    static_angles: np.ndarray
    holding_torque: float
    static_tip_deflection: float
    node_xy: np.ndarray
    sensor_positions: tuple[float, float]
    force_position: float
    force_direction: np.ndarray


class ArmSystem:
    """One Exudyn model of an arm, from its construction through the static sag to a dynamic run.

    Parameters
    ----------
    arm : ArmSpec
    root : str
        ``"torque"`` or ``"locked"``.
    damping : DampingModel or None
        Any of :data:`flexarm.plant.damping_models.DAMPING_MODELS` (None: no material damping).
    force_position : float or None
        Impact point, arc length from O' [m] (default ``arm.impact.position_fraction * L``).
    options : ExudynOptions

    Notes
    -----
    An ``ArmSystem`` is a live, mutable Exudyn system: build one per run.
    """

    def __init__(self, arm: ArmSpec, root: str, damping: DampingModel | None, force_position: float | None,
                 options: ExudynOptions):
        exu = require_exudyn()
        from exudyn import itemInterface as ei

        if root not in ROOTS:
            raise ConfigError("root", root, f"one of {', '.join(ROOTS)}")
        if damping is not None and not isinstance(damping, DampingModel):
            raise ConfigError("damping", damping, "a DampingModel (flexarm.plant.damping_models)")
        self.damping = damping
        self.exu, self.arm, self.root, self.options = exu, arm, root, options
        beam = arm.beam
        L = beam.length
        self.N = N = options.elements or beam.elements
        self.le = le = L / N
        s_force = arm.impact.position_fraction * L if force_position is None else float(force_position)
        if not 0.0 < s_force <= L:
            raise ConfigError("force_position", force_position, f"an arc length in (0, {L:g}] m")
        self.force_position = s_force
        self.a2 = float(sensor_placement(beam_modes(arm, 2, "analytic")).A2)
        th0 = arm.elevation
        e = np.array([math.cos(th0), math.sin(th0)])
        self.normal0 = np.array([-e[1], e[0]])
        g = arm.gravity
        gravity = [0.0, -g, 0.0]

        self.SC = exu.SystemContainer()
        mbs = self.mbs = self.SC.AddSystem()
        ground = mbs.AddNode(ei.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
        m_ground = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))

        # rod 1: node at O, centre of mass along the rod, inertia about O
        r = arm.root
        self.n_rod = mbs.AddNode(ei.NodeRigidBody2D(referenceCoordinates=[0.0, 0.0, th0]))
        rod = mbs.AddObject(ei.ObjectRigidBody2D(mass=r.mass, inertia=r.inertia + r.mass * r.centroid**2,
                                                 centerOfMass=[r.centroid, 0.0], nodeNumber=self.n_rod))
        mbs.AddLoad(ei.LoadMassProportional(markerNumber=mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=rod)),
                                            loadVector=gravity))
        for c in (0, 1):
            mbs.AddObject(ei.CoordinateConstraint(markerNumbers=[
                m_ground, mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=self.n_rod, coordinate=c))]))
        m_phi = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=self.n_rod, coordinate=2))
        self.o_hold = mbs.AddObject(ei.CoordinateConstraint(markerNumbers=[m_ground, m_phi]))
        self.l_torque = mbs.AddLoad(ei.Torque(markerNumber=mbs.AddMarker(
            ei.MarkerBodyRigid(bodyNumber=rod, localPosition=[0.0, 0.0, 0.0])), loadVector=[0.0, 0.0, 0.0]))
        self.drive = DriveElement(self, nut_locked=root == "locked") if needs_drive_element(arm) else None
        if root == "locked" and self.drive is None:
            mbs.AddObject(ei.ObjectConnectorCoordinateSpringDamper(
                markerNumbers=[m_ground, m_phi], stiffness=arm.cylinder.stiffness, damping=arm.cylinder.damping))

        # the beam
        EA = options.axial_stiffness or beam.youngs_modulus * beam.section.area
        d_K = damping.coefficient * beam.EI if damping is not None and damping.model == "kelvin_voigt" else 0.0
        origin = r.length * e
        self.nodes = [mbs.AddNode(ei.NodePoint2DSlope1(referenceCoordinates=[*(origin + i * le * e), *e]))
                      for i in range(N + 1)]
        self.elements = []
        for i in range(N):
            cable = mbs.AddObject(ei.ObjectANCFCable2D(length=le, massPerLength=beam.rhoA, bendingStiffness=beam.EI,
                                                       axialStiffness=EA, bendingDamping=d_K,
                                                       nodeNumbers=[self.nodes[i], self.nodes[i + 1]]))
            self.elements.append(cable)
            mbs.AddLoad(ei.LoadMassProportional(markerNumber=mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=cable)),
                                                loadVector=gravity))
        mbs.AddObject(ei.GenericJoint(markerNumbers=[
            mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=rod, localPosition=[r.length, 0.0, 0.0])),
            mbs.AddMarker(ei.MarkerNodeRigid(nodeNumber=self.nodes[0]))], constrainedAxes=[1, 1, 0, 0, 0, 1]))

        if arm.tip_mass > 0.0:
            n_tip = mbs.AddNode(ei.NodePoint2D(referenceCoordinates=list(origin + L * e)))
            tip = mbs.AddObject(ei.ObjectMassPoint2D(mass=arm.tip_mass, nodeNumber=n_tip))
            mbs.AddLoad(ei.LoadMassProportional(markerNumber=mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=tip)),
                                                loadVector=gravity))
            for c in (0, 1):
                mbs.AddObject(ei.CoordinateConstraint(markerNumbers=[
                    mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=self.nodes[-1], coordinate=c)),
                    mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=n_tip, coordinate=c))]))

        self.force_element, self.force_local = self.locate(s_force)
        self.l_force = mbs.AddLoad(ei.Force(markerNumber=mbs.AddMarker(ei.MarkerBodyPosition(
            bodyNumber=self.elements[self.force_element], localPosition=[self.force_local, 0.0, 0.0])),
            loadVector=[0.0, 0.0, 0.0]))
        self.o_damp = None
        self.damper: CoRotatedDamping | None = None
        if damping is not None and damping.model != "kelvin_voigt" and damping.coefficient > 0.0:
            self.ode2_nodes = [self.n_rod, *self.nodes] + ([n_tip] if arm.tip_mass > 0.0 else [])
            size = 3 + 4 * (N + 1) + (2 if arm.tip_mass > 0.0 else 0)
            zero = exu.MatrixContainer(np.zeros((size, size)))
            self.o_damp = mbs.AddObject(ei.ObjectGenericODE2(nodeNumbers=self.ode2_nodes, massMatrix=exu.MatrixContainer(),
                                                             stiffnessMatrix=exu.MatrixContainer(), dampingMatrix=zero))
        mbs.Assemble()
        self.settings = self._settings()
        self.statics: ExudynStatics | None = None
        self.tip_static = None

    # ------------------------------------------------------------------ helpers
    def locate(self, s: float) -> tuple[int, float]:
        """Element index and local axial coordinate [m] of the beam point at arc length ``s`` [m]."""
        e = min(max(int(math.floor(s / self.le + 1e-12)), 0), self.N - 1)
        return e, s - e * self.le

    def _settings(self):
        exu = self.exu
        sims = exu.SimulationSettings()
        sims.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        sims.staticSolver.numberOfLoadSteps = 10
        sims.staticSolver.newton.relativeTolerance = 1e-9
        sims.staticSolver.newton.absoluteTolerance = 1e-10
        sims.staticSolver.verboseMode = 0
        sims.timeIntegration.verboseMode = 0
        sims.timeIntegration.adaptiveStep = False
        sims.timeIntegration.generalizedAlpha.spectralRadius = self.options.spectral_radius
        sims.timeIntegration.newton.relativeTolerance = self.options.newton_tolerance
        sims.solution.file.write = False
        sims.solution.sensors.active = False
        sims.show.computationTime = False
        sims.show.statistics = False
        sims.show.globalTimers = False
        return sims

    def slope_angle(self, s: float) -> float:
        """Absolute slope angle ``atan2(r'_y, r'_x)`` of the beam at arc length ``s`` [rad], current state."""
        e, x = self.locate(s)
        return float(self.mbs.GetObjectOutputBody(self.elements[e], self.exu.OutputVariableType.Rotation,
                                                  localPosition=[x, 0.0, 0.0]))

    def rod_state(self) -> tuple[float, float]:
        """Rod 1's angle from ``theta0`` [rad] and its rate [rad/s]."""
        OV = self.exu.OutputVariableType
        return (float(self.mbs.GetNodeOutput(self.n_rod, OV.Coordinates)[2]),
                float(self.mbs.GetNodeOutput(self.n_rod, OV.Coordinates_t)[2]))

    def tip_position(self) -> np.ndarray:
        """Tip position relative to O [m], current state."""
        return np.asarray(self.mbs.GetNodeOutput(self.nodes[-1], self.exu.OutputVariableType.Position))[:2]

    def _prepare_reader(self) -> None:
        """Index and shape-function rows for :meth:`read`: one read of the coordinates per sample."""
        mbs, exu = self.mbs, self.exu
        ref = np.asarray(mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Reference))
        i_rod = mbs.GetNodeODE2Index(self.n_rod) + 2
        rows = []
        for s_point in (self.a2, self.arm.beam.length):
            e, x = self.locate(s_point)
            xi = x / self.le
            # d/dx of the cable's cubic Hermite interpolation on (r_i, r'_i, r_j, r'_j)
            d = np.array([(-6.0 * xi + 6.0 * xi * xi) / self.le, 1.0 - 4.0 * xi + 3.0 * xi * xi,
                          (6.0 * xi - 6.0 * xi * xi) / self.le, -2.0 * xi + 3.0 * xi * xi])
            i0 = mbs.GetNodeODE2Index(self.nodes[e])
            i1 = mbs.GetNodeODE2Index(self.nodes[e + 1])
            rows.append((np.array([i0, i0 + 2, i1, i1 + 2]), np.array([i0 + 1, i0 + 3, i1 + 1, i1 + 3]), d))
        i_tip = mbs.GetNodeODE2Index(self.nodes[-1])
        self._reader = (ref, i_rod, rows, np.array([i_tip, i_tip + 1]))

    def read(self) -> tuple[float, float, np.ndarray, np.ndarray]:
        """Rod 1's angle from ``theta0`` [rad] and rate [rad/s], the three absolute tilt angles [rad] and
        the tip position relative to O [m], current state: the same as :meth:`rod_state`,
        :meth:`angles` and :meth:`tip_position`, from one read of the coordinates."""
        if getattr(self, "_reader", None) is None:
            self._prepare_reader()
        ref, i_rod, rows, i_tip = self._reader
        sd = self.mbs.systemData
        q = np.asarray(sd.GetODE2Coordinates()) + ref
        rate = float(sd.GetODE2Coordinates_t()[i_rod])
        phi = float(q[i_rod] - ref[i_rod])
        (ax, ay, da), (bx, by, db) = rows
        angles = np.array([self.arm.elevation + phi, math.atan2(da @ q[ay], da @ q[ax]),
                           math.atan2(db @ q[by], db @ q[bx])])
        return phi, rate, angles, q[i_tip]

    def angles(self) -> np.ndarray:
        """True absolute tilt angles at rod 1, A2 and the tip [rad], current state."""
        return np.array([self.arm.elevation + self.rod_state()[0], self.slope_angle(self.a2),
                         self.slope_angle(self.arm.beam.length)])

    # ------------------------------------------------------------------ statics
    def solve_static(self) -> ExudynStatics:
        """Exudyn's static solver with rod 1 held; the result becomes the initial state of a run."""
        exu = self.exu
        with quiet(exu):
            try:
                self.mbs.SolveStatic(self.settings)
            except exu.SolverError as exc:
                raise DivergenceError(f"Exudyn static sag did not converge ({exc})") from None
        tau_s = float(self.mbs.GetObjectOutput(self.o_hold, exu.OutputVariableType.Force))
        state = self.mbs.systemData.GetSystemState(exu.ConfigurationType.Current)
        self.mbs.systemData.SetSystemState(state, exu.ConfigurationType.Initial)
        OV = exu.OutputVariableType
        node_xy = np.array([self.mbs.GetNodeOutput(n, OV.Position)[:2] for n in self.nodes])
        tip = node_xy[-1]
        straight_tip = (self.arm.root.length + self.arm.beam.length) * np.array([-self.normal0[1], self.normal0[0]])
        th_f = self.slope_angle(self.force_position)
        self.tip_static = tip.copy()
        self.statics = ExudynStatics(
            static_angles=self.angles(), holding_torque=tau_s,
            static_tip_deflection=float(self.normal0 @ (tip - straight_tip)), node_xy=node_xy,
            sensor_positions=(self.a2, self.arm.beam.length), force_position=self.force_position,
            force_direction=np.array([-math.sin(th_f), math.cos(th_f)]))
        for a in (self.statics.static_angles, self.statics.node_xy, self.statics.force_direction):
            a.setflags(write=False)
        if self.drive is not None:
            self.drive.set_static(tau_s)
        if self.o_damp is not None:
            self.damper = CoRotatedDamping(self, self.options.co_rotated_damping)
            self.damper.install()
        log.info("Exudyn arm (%d ANCF elements, %s root): tau_s = %.6g N m, static tip %.5f deg", self.N, self.root,
                 tau_s, math.degrees(self.statics.static_angles[2]))
        return self.statics

    def release(self) -> None:
        """From the static solution to the dynamic system: rod 1 free, ``tau_s`` applied at O."""
        if self.statics is None:
            self.solve_static()
        self.mbs.SetObjectParameter(self.o_hold, "activeConnector", False)
        self.set_inputs(0.0, 0.0)

    def set_inputs(self, command: float, force: float) -> None:
        """The held inputs: ``command`` is the torque increment at O [N m] (the torque ``tau_s + command``
        acts on rod 1) or, with a cylinder, its plant input ``u_p`` [-] (:mod:`flexarm.plant.exudyn.drive`);
        ``force`` the impact force [N] along its normal."""
        cylinder = self.drive is not None and self.drive.cylinder
        torque = 0.0 if cylinder else self.statics.holding_torque + float(command)
        self.mbs.SetLoadParameter(self.l_torque, "loadVector", [0.0, 0.0, torque])
        if self.drive is not None:
            self.drive.command = float(command)
        d = self.statics.force_direction
        self.mbs.SetLoadParameter(self.l_force, "loadVector", [float(force) * d[0], float(force) * d[1], 0.0])

    def frequencies(self) -> np.ndarray:
        """Undamped natural frequencies [rad/s] of the system linearised at the static state.

        Exudyn's ``ComputeODE2Eigenvalues`` (dense; constraints by projection onto the null space of
        their Jacobian); an unstable mode (the torque-driven arm's inverted pendulum) is returned as
        ``-sqrt(-lambda)``, first.
        """
        self.release()
        with quiet(self.exu):
            values, _ = self.mbs.ComputeODE2Eigenvalues(self.settings, useAbsoluteValues=False)
        lam = np.sort(np.real(np.asarray(values)))
        return np.sign(lam) * np.sqrt(np.abs(lam))
