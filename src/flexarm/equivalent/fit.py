"""The equivalence fit: ``m2, m3, k1, k2`` of the three-rod model from the beam (MATH.md Sec. 3).

Rod 1 is the measured root segment (``arm.root``).  Rods 2 and 3 split the beam at ``A1`` (the
zero of mode 2's slope): ``l2 = A1``, ``l3 = L - A1``; they are uniform (centroid ``l/2``,
inertia ``m l^2/12``) and a tip mass, when the arm has one, is a known point mass at the end of
rod 3 (so ``masses[2] = m3 + m_tip``; the fit finds the distributed ``m3``).

The seven conditions, each a dimensionless residual (equivalent minus beam, over a scale):

======  ===================================================================  ==========================
name    condition                                                            scale
======  ===================================================================  ==========================
S2      static elevation of rod 2 = beam elevation at sensor 2 (A2)          beam sag angle at A2
S3      static elevation of rod 3 = beam elevation at the tip                beam sag angle at the tip
M       static moment at O', ``k1 (th1 - th2)`` = beam root moment          beam root moment
w1, w2  clamped two-rod natural frequencies = beam's first two               beam frequency
R1, R2  clamped two-rod mode ratios ``dth3/dth2`` = beam ``phi'(L)/phi'(A2)``  beam ratio
======  ===================================================================  ==========================

Beam targets.  The static targets come from the geometrically exact elastica
(:func:`flexarm.beam.static_sag_elastica`): the mechanism's statics are exact (finite
rotations, moments from the true horizontal lever arms), so the like-for-like target is the
exact beam; this arm is soft and linear theory under-predicts its sag by 6-7 %.  The modal
targets are the beam's clamped-free modes without gravity about the straight beam, so the
equivalent's clamped frequencies and ratios are computed the same way: rod 1 held, rods
collinear, no gravity stiffness (``M_c`` = the ``a_ij`` block of rods 2-3, ``K_c`` = the spring
block).  :attr:`EquivalentFit.clamped_loaded` gives them about the static state with gravity.

Methods (``fit_equivalent(arm, method=...)``):

- ``"static-w1"`` (default): the square set S2, S3, M, w1, solved exactly.  With the beam's
  angles, S3 gives ``k2``, S2 with M gives ``k1`` and one linear relation between ``m2`` and ``m3``;
  ``w1`` then fixes ``m3`` (a scalar root).  Why the default: the statics fix the holding torque
  and the static angles every controller linearises about, the first mode is the one the
  controllers fight, and a square set has a unique, exact answer; the modal conditions cannot
  all hold anyway (the hinge is fixed at A1 and the modal conditions are scale-free).  It leaves
  ``w2`` about 30 % low and ``R1``, ``R2`` 6 % and 15 % off on the paper arm (reported).
- ``"paper"``: the paper's reading, eqs. (9), (15), (16): the two static balances written with
  the beam's angles, the root moment, and per mode one row of the adjugate of
  ``B(w) = K_c - w^2 M_c`` at the beam's ``w_n`` set to the beam's ``R_n``
  (see below for the row).  These are five equations in four unknowns, so "solved
  numerically" is read as least squares; the unknowns are not constrained, and a negative mass
  or stiffness is a :class:`~flexarm.errors.FitError`.  The row used is row 2,
  ``(-B21, B11)``, i.e. rod 2's equation of motion, which holds all four unknowns; row 1 is rod
  3's equation alone (no ``k1``, no ``m2``) and its least-squares answer degenerates (``m3 -> 0``,
  ``w1`` 70 % high on the paper arm).
- ``"lsq"``: weighted least squares of all seven residuals (equal weights by default; pass
  ``weights``), in log-parameters (admissible by construction), started from ``"static-w1"``.
- ``"static-modal"``: S2, S3, M, w1 *and* w2 exactly (MATH.md Sec. 2 lets each rod's centroid
  ``d_i`` and centroidal inertia ``Ic_i`` differ from the uniform rod).  The scale-freeness of the
  modal conditions (Sec. 3) is broken by the masses, which are not fitted but measured: each rod
  carries its beam segment, ``m2 = rhoA l2``, ``m3 = rhoA l3`` (the total is then the beam's mass).
  The unknowns are ``k1, k2, d2, d3, Ic2, Ic3``; the sixth condition is the rigid-body inertia of
  rods 2-3 about O', ``a22 + 2 a23 + a33``, equal to the beam's ``rhoA L^3/3 + m_tip L^2`` (the
  beam's mass properties are exact data, not fitted).  Why these: the dynamics of the mechanism
  see the mass parameters only through ``m2 + m3``, ``G2``, ``G3``, ``a22`` and ``a33``; statics fix
  ``k1``, ``G2(G3)`` and ``k2(G3)``; ``w1, w2`` then fix ``a22, a33`` (closed form, a quadratic);
  the inertia about O' fixes ``G3`` (a scalar root).  With the masses fixed, ``d_i = G_i/m_i`` and
  ``Ic_i = J_i - m_i d_i^2`` follow.  Admissible means a real mass distribution along each
  rod's segment: ``0 < d_i < l_i`` and ``0 < Ic_i <= m_i d_i (l_i - d_i)`` (the largest spread of a
  mass ``m_i`` on ``[0, l_i]`` with mean ``d_i``: all of it at the two ends).  ``R1``, ``R2`` are
  left free (reported).
- ``"static-hinged"``: S2, S3, M and the two *hinged* flexible frequencies ``wh1, wh2`` exactly:
  the equivalent model torque-driven (rod 1 free on O, no spring at O, gravity off, rods
  collinear) against the beam's modes on a free hinge (:func:`flexarm.beam.hinged_modes`), the
  modes a torque-driven loop meets.  The same mass parameters as ``"static-modal"`` (``m2 + m3``
  = the beam's mass, ``G2``, ``G3``, ``a22``, ``a33``, the rigid-body inertia about O' = the
  beam's), but the *split* of the beam's mass between rods 2 and 3 is free: the dynamics do not
  see it (only ``m2 + m3`` enters ``a11``, ``G1``; ``G2``, ``a22`` are free anyway), so it only
  decides whether a real mass distribution exists.  With each rod carrying its own segment there
  is none on the paper arm (``Ic2 < 0`` on every branch); with the split free there is, and the
  fit reports the most interior split (the one that maximises the smallest relative slack of the
  bounds).  The hinged conditions: ``det(K - lam M) = -det(M) lam (lam - wh1^2)(lam - wh2^2)``
  (``K`` is singular, ``adj K = k1 k2 1 1^T``) iff ``k1 k2 1^T M 1 = wh1^2 wh2^2 det M`` and
  ``tr(adj(M) K) = (wh1^2 + wh2^2) det M``: both bilinear in ``(a22, a33)``, so a linear
  combination is linear and the rest a quadratic (closed form, up to two branches).  Then the
  inertia about O' fixes ``G3`` (a scalar root).  ``w1, w2, R1, R2`` are left (reported).

Every fit also reports the hinged frequencies and their residuals ``wh1, wh2``
(:data:`HINGED_CONDITIONS`, :attr:`EquivalentFit.hinged`), and the same frequencies about the
static state with gravity (what the torque-driven loop linearises).

Joint dampers: ``(c1, c2)`` solve ``phi_n^T C_c phi_n = 2 zeta w_n`` (mass-normalised clamped
modes, ``zeta = arm.modal_damping``) for both modes; if that needs a negative damper, that one is
zero and the other is sized so that mode 1 gets ``zeta`` exactly (mode 2 then gets more: on the
paper arm ``c = (0.80, 0)`` N m s/rad and mode 2 gets about twice ``zeta``).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import eigh
from scipy.optimize import brentq, least_squares, minimize_scalar

from ..arm import ArmSpec
from ..beam import beam_modes, hinged_modes, sensor_placement, static_sag
from ..errors import ConfigError, DivergenceError, FitError, PhysicsError
from ..linear import LinearModel
from .linearize import linearize
from .mechanism import EquivalentModel
from .statics import StaticState, static_state

__all__ = ["BeamTargets", "ClampedModes", "EquivalentFit", "HingedFrequencies", "beam_rotary_inertia", "beam_targets",
           "clamped_modes", "condition_residuals", "fit_equivalent", "hinged_frequencies", "hinged_residuals",
           "METHODS", "DEFAULT_METHOD", "CONDITIONS", "HINGED_CONDITIONS"]

log = logging.getLogger(__name__)

CONDITIONS = ("S2", "S3", "M", "w1", "w2", "R1", "R2")
#: The torque-driven (rod 1 on a free hinge, gravity off) flexible frequencies, reported for every method.
HINGED_CONDITIONS = ("wh1", "wh2")
#: ``lsq`` keeps each of m2, m3, k1, k2 within this factor of the uniform beam's (segment mass, 3 EI/l).
LSQ_RANGE = 1e3
#: A log-parameter closer than this to its bound counts as at the bound (an inadmissible fit).
LSQ_BOUND_TOL = 1e-3
METHODS = ("static-w1", "paper", "lsq", "static-modal", "static-hinged")
DEFAULT_METHOD = "static-w1"


@dataclass(frozen=True)
class BeamTargets:
    """What the equivalent model is fitted to, from the continuous beam.

    Attributes
    ----------
    elevation : float
        Root elevation ``theta0`` (rod 1) [rad].
    A1, A2, length : float
        Hinge 2-3, sensor 2 and the tip along the beam from O' [m].
    angle_sensor2, angle_tip : float
        Static section elevations at A2 and at the tip [rad].
    root_moment : float
        Static gravity moment at O' [N m].
    omega : tuple of float
        First two clamped-free frequencies [rad/s].
    ratios : tuple of float
        ``(R1, R2)``, ``R_n = phi_n'(L) / phi_n'(A2)`` [-].
    sag_method : str
        ``"elastica"`` or ``"linear"``.
    hinged_omega : tuple of float
        First two flexible frequencies of the arm on a free hinge at O, gravity off
        (:func:`flexarm.beam.hinged_modes`) [rad/s].
    hinged_ratios : tuple of float
        Their ``theta(L) / theta(A2)`` (absolute section angles) [-].
    """

    elevation: float
    A1: float
    A2: float
    length: float
    angle_sensor2: float
    angle_tip: float
    root_moment: float
    omega: tuple[float, float]
    ratios: tuple[float, float]
    sag_method: str = "elastica"
    hinged_omega: tuple[float, ...] = ()
    hinged_ratios: tuple[float, ...] = ()


@dataclass(frozen=True)
class HingedFrequencies:
    """The equivalent model torque-driven (rod 1 free on O, no spring at O) against the beam.

    Attributes
    ----------
    omega : numpy.ndarray
        ``(wh1, wh2)`` gravity off, rods collinear (comparable with ``targets.hinged_omega``) [rad/s].
    ratios : numpy.ndarray
        ``dth3/dth2`` of those modes [-] (the beam's: ``targets.hinged_ratios``).
    omega_loaded : numpy.ndarray
        The same about the static state with gravity stiffness (the flexible poles of
        :attr:`EquivalentFit.linear` without damping) [rad/s].
    residuals : dict
        ``wh1, wh2`` (:data:`HINGED_CONDITIONS`): ``omega / beam - 1`` [-].
    """

    omega: np.ndarray
    ratios: np.ndarray
    omega_loaded: np.ndarray
    residuals: dict


@dataclass(frozen=True)
class ClampedModes:
    """Modes of the two-rod part with rod 1 held.

    Attributes
    ----------
    omega : numpy.ndarray
        ``(w1, w2)`` [rad/s].
    ratios : numpy.ndarray
        ``dth3/dth2`` of each mode [-].
    shapes : numpy.ndarray
        ``(2, 2)`` mass-normalised mode shapes (columns) in ``(th2, th3)``.
    """

    omega: np.ndarray
    ratios: np.ndarray
    shapes: np.ndarray


@dataclass(frozen=True)
class EquivalentFit:
    """A fitted equivalent model with the evidence.

    Attributes
    ----------
    model : EquivalentModel
    method : str
    residuals : dict
        Condition name (:data:`CONDITIONS`) -> dimensionless residual.
    targets : BeamTargets
    clamped : ClampedModes
        The equivalent's clamped modes, unloaded (comparable with ``targets.omega``, ``targets.ratios``).
    clamped_loaded : ClampedModes
        The same about the static state, with gravity stiffness.
    static : StaticState
        At ``arm.elevation``.
    linear : LinearModel
        About ``static``.
    conditions_used : tuple of str
        The conditions the method imposes (or fits).
    hinged : HingedFrequencies
        The torque-driven flexible frequencies against the beam's on a free hinge.
    """

    model: EquivalentModel
    method: str
    residuals: dict
    targets: BeamTargets
    clamped: ClampedModes
    clamped_loaded: ClampedModes
    static: StaticState
    linear: LinearModel
    conditions_used: tuple[str, ...] = field(default=())
    hinged: HingedFrequencies | None = None


# ----------------------------------------------------------------------------- targets


def beam_targets(arm: ArmSpec, sag_method: str = "elastica") -> BeamTargets:
    """The beam's static elevations at A2 and the tip, root moment, first two modes and ratios.

    Parameters
    ----------
    arm : ArmSpec
    sag_method : str
        ``"elastica"`` (default; see the module docstring) or ``"linear"``.
    """
    modes = beam_modes(arm, 3)
    place = sensor_placement(modes)
    sag = static_sag(arm, sag_method)
    hinged = hinged_modes(arm, 2, A2=place.A2)
    return BeamTargets(
        elevation=float(arm.elevation), A1=place.A1, A2=place.A2, length=arm.beam.length,
        angle_sensor2=float(sag.elevation_at(place.A2)), angle_tip=float(sag.tip_elevation),
        root_moment=float(sag.root_moment), omega=(float(modes.omega[0]), float(modes.omega[1])),
        ratios=(float(place.R[0]), float(place.R[1])), sag_method=sag_method,
        hinged_omega=tuple(float(w) for w in hinged.omega), hinged_ratios=tuple(float(r) for r in hinged.ratios))


# ----------------------------------------------------------------------------- model pieces


def _rods(arm: ArmSpec, targets: BeamTargets, m2: float, m3: float, k1: float, k2: float,
          damping=(0.0, 0.0)) -> EquivalentModel:
    """Model with uniform rods 2, 3 (distributed masses m2, m3) plus the tip mass on rod 3."""
    l1, l2, l3 = arm.root.length, targets.A1, targets.length - targets.A1
    mt = arm.tip_mass
    m3_total = m3 + mt
    d3 = (m3 * l3 / 2 + mt * l3) / m3_total
    ic3 = m3 * l3**2 / 12 + m3 * (l3 / 2 - d3) ** 2 + mt * (l3 - d3) ** 2
    return EquivalentModel(
        lengths=(l1, l2, l3), masses=(arm.root.mass, m2, m3_total),
        centroids=(arm.root.centroid, l2 / 2, d3),
        inertias=(arm.root.inertia, m2 * l2**2 / 12, ic3),
        stiffness=(k1, k2), damping=tuple(damping), gravity=arm.gravity)


def _clamped_matrices(model: EquivalentModel, angles=None, gravity: bool = False):
    a = model.inertia_coefficients[1:, 1:]
    k1, k2 = model.stiffness
    K = np.array([[k1 + k2, -k2], [-k2, k2]])
    if angles is None:
        return K, a
    th2, th3 = angles[1], angles[2]
    M = a * np.array([[1.0, math.cos(th2 - th3)], [math.cos(th2 - th3), 1.0]])
    if gravity:
        G = model.first_moments
        K = K - model.gravity * np.diag([G[1] * math.sin(th2), G[2] * math.sin(th3)])
    return K, M


def clamped_modes(model: EquivalentModel, state: StaticState | None = None) -> ClampedModes:
    """Modes of rods 2-3 with rod 1 held: unloaded (``state=None``) or about ``state`` with gravity.

    Raises
    ------
    PhysicsError
        The loaded clamped part is unstable (a non-positive eigenvalue).
    """
    K, M = _clamped_matrices(model, None if state is None else state.angles, gravity=state is not None)
    w2, v = eigh(K, M)
    if np.min(w2) <= 0.0:
        raise PhysicsError(f"the clamped two-rod part is unstable (omega^2 = {w2})")
    return ClampedModes(np.sqrt(w2), v[1] / v[0], v)


def _dampers(model: EquivalentModel, zeta: float) -> tuple[float, float]:
    if zeta == 0.0:
        return (0.0, 0.0)
    modes = clamped_modes(model)
    # phi^T C_c phi with C_c = c1 [[1,0],[0,0]] + c2 [[1,-1],[-1,1]]
    A = np.array([[phi[0] ** 2, (phi[0] - phi[1]) ** 2] for phi in modes.shapes.T])
    target = 2 * zeta * modes.omega
    c = np.linalg.solve(A, target)
    if np.all(c >= 0):
        return float(c[0]), float(c[1])
    # infeasible with two non-negative dampers: keep the one that the exact answer keeps positive
    # and size it for mode 1 exactly (mode 2 then gets what it gets; reported by the damped poles)
    if c[0] >= 0:
        return float(target[0] / A[0, 0]), 0.0
    return 0.0, float(target[0] / A[0, 1])


def condition_residuals(model: EquivalentModel, targets: BeamTargets,
                        state: StaticState | None = None) -> dict[str, float]:
    """Dimensionless residual of every condition (:data:`CONDITIONS`) of ``model`` against ``targets``."""
    if state is None:
        state = static_state(model, targets.elevation)
    th1, th2, th3 = state.angles
    modes = clamped_modes(model)
    t = targets
    return {
        "S2": (th2 - t.angle_sensor2) / (t.elevation - t.angle_sensor2),
        "S3": (th3 - t.angle_tip) / (t.elevation - t.angle_tip),
        "M": (state.spring_moments[0] - t.root_moment) / t.root_moment,
        "w1": (modes.omega[0] - t.omega[0]) / t.omega[0],
        "w2": (modes.omega[1] - t.omega[1]) / t.omega[1],
        "R1": (modes.ratios[0] - t.ratios[0]) / t.ratios[0],
        "R2": (modes.ratios[1] - t.ratios[1]) / t.ratios[1],
    }


def _hinged_matrices(model: EquivalentModel, state: StaticState | None = None):
    """``K, M`` of the whole mechanism with rod 1 free on O (no spring at O): collinear and without
    gravity (``state=None``) or about ``state`` with the gravity stiffness ``-g G_i sin th_i``."""
    a = model.inertia_coefficients
    k1, k2 = model.stiffness
    K = np.array([[k1, -k1, 0.0], [-k1, k1 + k2, -k2], [0.0, -k2, k2]])
    if state is None:
        return K, a
    th = np.asarray(state.angles, dtype=float)
    M = a * np.cos(th[:, None] - th[None, :])
    K = K - model.gravity * np.diag(model.first_moments * np.sin(th))
    return K, M


def hinged_frequencies(model: EquivalentModel, state: StaticState | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Flexible frequencies of the mechanism torque-driven (rod 1 free on O, damping ignored).

    Parameters
    ----------
    model : EquivalentModel
    state : StaticState, optional
        None: rods collinear, gravity off (comparable with :func:`flexarm.beam.hinged_modes`);
        else about ``state`` with the gravity stiffness (the undamped flexible poles of the
        linear model about it).

    Returns
    -------
    omega : numpy.ndarray
        ``(wh1, wh2)`` [rad/s]: the two eigenvalues of ``(K, M)`` other than the rigid one (the one
        nearest zero; negative for an elevated arm, the inverted pendulum).
    ratios : numpy.ndarray
        ``dth3/dth2`` of each mode [-].

    Raises
    ------
    PhysicsError
        A flexible eigenvalue is not positive.
    """
    K, M = _hinged_matrices(model, state)
    lam, v = eigh(K, M)
    keep = np.sort(np.argsort(np.abs(lam))[1:])
    if np.min(lam[keep]) <= 0.0:
        raise PhysicsError(f"the torque-driven mechanism has a non-oscillating flexible mode (omega^2 = {lam})")
    return np.sqrt(lam[keep]), v[2, keep] / v[1, keep]


def hinged_residuals(model: EquivalentModel, targets: BeamTargets) -> dict[str, float]:
    """``wh1, wh2`` (:data:`HINGED_CONDITIONS`): equivalent hinged frequency over the beam's, minus 1."""
    omega, _ = hinged_frequencies(model)
    return {name: float(omega[i] / targets.hinged_omega[i] - 1.0) for i, name in enumerate(HINGED_CONDITIONS)}


def _hinged_comparison(model: EquivalentModel, targets: BeamTargets, state: StaticState) -> HingedFrequencies:
    omega, ratios = hinged_frequencies(model)
    loaded, _ = hinged_frequencies(model, state)
    return HingedFrequencies(omega=omega, ratios=ratios, omega_loaded=loaded,
                             residuals=hinged_residuals(model, targets))


# ----------------------------------------------------------------------------- methods


def _check_elevation(arm: ArmSpec) -> None:
    e = arm.elevation_deg
    if not (math.isfinite(e) and -90.0 < e < 90.0):
        raise FitError(f"arm.elevation_deg = {round(e, 6)!r}: expected strictly between -90 and 90 deg "
                       "(a vertical arm has no static sag to fit the springs to)")


def _check_sag(arm: ArmSpec, t: BeamTargets) -> None:
    if not (t.elevation - t.angle_sensor2 > 1e-9 and t.angle_sensor2 - t.angle_tip > 1e-9 and t.root_moment > 0):
        raise FitError(f"arm.elevation_deg = {round(arm.elevation_deg, 6)!r}: expected an elevation at which the beam sags "
                       f"(static sag at A2 {math.degrees(t.elevation - t.angle_sensor2):.3g} deg, root moment "
                       f"{t.root_moment:.4g} N m; strictly between -90 and 90 deg)")


def _static_line(arm: ArmSpec, t: BeamTargets):
    """S2, S3 and M with the beam's angles: k1, k2(m3) and m2(m3)."""
    g, l2, l3, mt = arm.gravity, t.A1, t.length - t.A1, arm.tip_mass
    c2, c3 = math.cos(t.angle_sensor2), math.cos(t.angle_tip)
    k1 = t.root_moment / (t.elevation - t.angle_sensor2)

    def parameters(m3: float) -> tuple[float, float, float, float]:
        G3 = m3 * l3 / 2 + mt * l3
        # g (G2 c2 + G3 c3) = M0 with G2 = m2 l2/2 + (m3 + mt) l2
        m2 = (t.root_moment / g - (m3 + mt) * l2 * c2 - G3 * c3) / (l2 / 2 * c2)
        k2 = g * G3 * c3 / (t.angle_sensor2 - t.angle_tip)
        return m2, m3, k1, k2

    # m2 > 0  <=>  m3 < m3_max
    m3_max = (t.root_moment / g - mt * l2 * c2 - mt * l3 * c3) / (l2 * c2 + l3 / 2 * c3)
    return parameters, m3_max


def _fit_static_w1(arm: ArmSpec, t: BeamTargets) -> tuple[float, float, float, float]:
    _check_sag(arm, t)
    parameters, m3_max = _static_line(arm, t)
    if m3_max <= 0:
        raise FitError(f"no admissible static fit: the root moment {t.root_moment:.4g} N m is smaller than "
                       f"the tip mass alone gives (m2 would be negative)")

    def w1_error(m3: float) -> float:
        return clamped_modes(_rods(arm, t, *parameters(m3))).omega[0] / t.omega[0] - 1.0

    grid = m3_max * np.linspace(1e-4, 1 - 1e-4, 200)
    values = np.array([w1_error(m3) for m3 in grid])
    roots = [brentq(w1_error, grid[i], grid[i + 1], xtol=1e-14 * m3_max, rtol=1e-14)
             for i in np.nonzero(np.sign(values[:-1]) != np.sign(values[1:]))[0]]
    if not roots:
        raise FitError(f"no admissible S2-S3-M-w1 fit: with the static conditions met the clamped w1 ranges "
                       f"{(values.min() + 1) * t.omega[0]:.4g}..{(values.max() + 1) * t.omega[0]:.4g} rad/s, "
                       f"the beam's is {t.omega[0]:.4g} rad/s (try method 'lsq')")

    def others(m3: float) -> float:
        try:
            r = condition_residuals(_rods(arm, t, *parameters(m3)), t)
        except (DivergenceError, PhysicsError):
            return math.inf
        return r["w2"] ** 2 + r["R1"] ** 2 + r["R2"] ** 2

    best = min(roots, key=others)
    if len(roots) > 1:
        log.info("static-w1: %d roots in m3 %s; kept %.6g (best w2, R1, R2)", len(roots), roots, best)
    return parameters(best)


def _paper_equations(arm: ArmSpec, t: BeamTargets, x: np.ndarray) -> np.ndarray:
    """The paper's five equations with the beam's angles and frequencies, dimensionless.

    Polynomial in the signed unknowns ``x = (m2, m3, k1, k2)``, so a negative root is visible.
    """
    m2, m3, k1, k2 = x
    l2, l3, mt, g = t.A1, t.length - t.A1, arm.tip_mass, arm.gravity
    G2 = m2 * l2 / 2 + (m3 + mt) * l2
    G3 = m3 * l3 / 2 + mt * l3
    c2, c3 = math.cos(t.angle_sensor2), math.cos(t.angle_tip)
    M0 = t.root_moment
    res = [(k1 * (t.elevation - t.angle_sensor2) - k2 * (t.angle_sensor2 - t.angle_tip) - g * G2 * c2) / M0,
           (k2 * (t.angle_sensor2 - t.angle_tip) - g * G3 * c3) / M0,
           (g * (G2 * c2 + G3 * c3) - M0) / M0]
    # clamped, collinear: M_c = [[a22, a23], [a23, a33]], B(w) = K_c - w^2 M_c.
    a22 = m2 * l2**2 / 3 + (m3 + mt) * l2**2
    a23 = G3 * l2
    for w, R in zip(t.omega, t.ratios):
        B11 = k1 + k2 - w**2 * a22
        B12 = -k2 - w**2 * a23
        # adj(B) row 2 = (-B21, B11): dth3/dth2 = -B11/B12 = R  (rod 2's equation, all four unknowns;
        # row 1 holds rod 3's equation only, without k1 and m2, and drives m3 to zero).
        res.append((B11 + R * B12) / (abs(k1 + k2) + w**2 * abs(a22)))
    return np.array(res)


def _uniform_start(arm: ArmSpec, t: BeamTargets) -> np.ndarray:
    """Beam mass split at A1 and the clamped springs of each piece, ``3 EI / l``."""
    l2, l3 = t.A1, t.length - t.A1
    return np.array([arm.beam.rhoA * l2, arm.beam.rhoA * l3, 3 * arm.beam.EI / l2, 3 * arm.beam.EI / l3])


def _fit_paper(arm: ArmSpec, t: BeamTargets) -> tuple[float, float, float, float]:
    _check_sag(arm, t)
    try:
        start = np.array(_fit_static_w1(arm, t))
    except FitError:
        start = _uniform_start(arm, t)
    scale = np.abs(start)
    sol = least_squares(lambda z: _paper_equations(arm, t, z * scale), np.ones(4), method="lm",
                        xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=4000)
    if not sol.success:
        raise FitError(f"the paper's equations (9), (15), (16) did not converge: {sol.message}")
    x = sol.x * scale
    if np.any(x <= 0):
        names = ("m2", "m3", "k1", "k2")
        bad = ", ".join(f"{n} = {v:.4g}" for n, v in zip(names, x) if v <= 0)
        raise FitError(f"the paper's equations (9), (15), (16) have no admissible solution ({bad})")
    log.info("paper: least-squares cost %.3g of its five equations", sol.cost)
    return tuple(float(v) for v in x)


def _fit_lsq(arm: ArmSpec, t: BeamTargets, weights: dict | None) -> tuple[float, float, float, float]:
    _check_sag(arm, t)
    w = {name: 1.0 for name in CONDITIONS}
    if weights:
        for name, value in weights.items():
            if name not in w:
                raise ConfigError("weights", name, f"a condition among {', '.join(CONDITIONS)}")
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ConfigError(f"weights[{name}]", value, "a finite weight >= 0")
            w[name] = float(value)
    wv = np.array([w[n] for n in CONDITIONS])
    try:
        start = np.array(_fit_static_w1(arm, t))
    except FitError:
        start = _uniform_start(arm, t)
    big = 1e3
    # each parameter within LSQ_RANGE of the uniform beam's (segment mass, 3 EI / l): a rod with
    # 1e-3 of its segment's mass, or a spring 1e3 times stiffer than its segment, is no equivalent
    scale = np.log(_uniform_start(arm, t))
    lower, upper = scale - math.log(LSQ_RANGE), scale + math.log(LSQ_RANGE)
    z0 = np.clip(np.log(start), lower + 1e-9, upper - 1e-9)

    def residuals(z: np.ndarray) -> np.ndarray:
        try:
            r = condition_residuals(_rods(arm, t, *np.exp(z)), t)
        except (DivergenceError, PhysicsError, ConfigError):
            return np.full(len(CONDITIONS), big)
        return wv * np.array([r[n] for n in CONDITIONS])

    sol = least_squares(residuals, z0, bounds=(lower, upper), method="trf", x_scale=1.0, xtol=1e-12, ftol=1e-12,
                        gtol=1e-12, max_nfev=2000)
    if not sol.success:
        raise FitError(f"weighted least squares of the seven conditions did not converge: {sol.message}")
    if np.any(np.abs(sol.fun) >= big):
        raise FitError("weighted least squares of the seven conditions ends on a model whose static state "
                       "is unstable or not found")
    names = ("m2", "m3", "k1", "k2")
    units = ("kg", "kg", "N m/rad", "N m/rad")
    at_bound = [f"{n} = {math.exp(z):.4g} {u} at its {'lower' if z - lo < hi - z else 'upper'} bound "
                f"{math.exp(lo if z - lo < hi - z else hi):.4g} {u}"
                for n, u, z, lo, hi in zip(names, units, sol.x, lower, upper)
                if min(z - lo, hi - z) < LSQ_BOUND_TOL]
    if at_bound:
        raise FitError("no admissible least-squares fit of the seven conditions: " + ", ".join(at_bound)
                       + f" (the bounds are 1/{LSQ_RANGE:g} and {LSQ_RANGE:g} times the uniform beam's segment "
                       "mass and 3 EI/l; try method 'static-w1')")
    return tuple(float(v) for v in np.exp(sol.x))


def _general_rods(arm: ArmSpec, t: BeamTargets, x: dict, damping=(0.0, 0.0)) -> EquivalentModel:
    """Model from distributed-rod parameters ``x`` (``m2, m3, d2, d3, Ic2, Ic3, k1, k2``; rod 3's
    are its distributed part) plus the tip mass as a point mass at the end of rod 3."""
    l1, l2, l3 = arm.root.length, t.A1, t.length - t.A1
    mt = arm.tip_mass
    m3, d3, ic3 = x["m3"], x["d3"], x["Ic3"]
    m3_total = m3 + mt
    d3_total = (m3 * d3 + mt * l3) / m3_total
    ic3_total = ic3 + m3 * (d3 - d3_total) ** 2 + mt * (l3 - d3_total) ** 2
    return EquivalentModel(
        lengths=(l1, l2, l3), masses=(arm.root.mass, x["m2"], m3_total),
        centroids=(arm.root.centroid, x["d2"], d3_total), inertias=(arm.root.inertia, x["Ic2"], ic3_total),
        stiffness=(x["k1"], x["k2"]), damping=tuple(damping), gravity=arm.gravity)


def _static_modal_branches(arm: ArmSpec, t: BeamTargets, G3: float) -> list[dict]:
    """S2, S3, M, w1, w2 for a given first moment ``G3`` of rod 3 (tip mass included) [kg m].

    Statics with the beam's angles: ``k1 = M0/(th0 - th_A2)``, ``g (G2 c2 + G3 c3) = M0``,
    ``k2 (th_A2 - th_tip) = g G3 c3``.  Clamped modes: ``det(K_c - lam M_c)`` has the roots
    ``lam1, lam2 = w1^2, w2^2`` iff ``det M_c = k1 k2/(lam1 lam2)`` and
    ``(k1 + k2) a33 + k2 a22 + 2 k2 a23 = (lam1 + lam2) det M_c`` (``a23 = G3 l2`` known): a
    quadratic in ``a33``, so up to two branches.
    """
    g, l2 = arm.gravity, t.A1
    c2, c3 = math.cos(t.angle_sensor2), math.cos(t.angle_tip)
    k1 = t.root_moment / (t.elevation - t.angle_sensor2)
    G2 = (t.root_moment / g - G3 * c3) / c2
    k2 = g * G3 * c3 / (t.angle_sensor2 - t.angle_tip)
    lam1, lam2 = t.omega[0] ** 2, t.omega[1] ** 2
    a23 = G3 * l2
    det = k1 * k2 / (lam1 * lam2)
    q = (lam1 + lam2) * det - 2 * k2 * a23
    disc = q * q - 4 * (k1 + k2) * k2 * (det + a23**2)
    if disc < 0:
        return []
    out = []
    for sign in (-1.0, 1.0):
        a33 = (q + sign * math.sqrt(disc)) / (2 * (k1 + k2))
        a22 = (q - (k1 + k2) * a33) / k2
        out.append({"G2": G2, "G3": G3, "k1": k1, "k2": k2, "a22": a22, "a33": a33, "a23": a23})
    return out


def _rod_parameters(arm: ArmSpec, t: BeamTargets, b: dict) -> dict:
    """Distributed-rod parameters from a branch (masses = the beam segments')."""
    l2, l3, mt, rhoA = t.A1, t.length - t.A1, arm.tip_mass, arm.beam.rhoA
    m2, m3 = rhoA * l2, rhoA * l3
    G2_own = b["G2"] - (m3 + mt) * l2          # rod 2's own first moment about O'
    J2_own = b["a22"] - (m3 + mt) * l2**2       # rod 2's own inertia about O'
    G3_own = b["G3"] - mt * l3                   # rod 3's distributed part about A1
    J3_own = b["a33"] - mt * l3**2
    d2, d3 = G2_own / m2, G3_own / m3
    return {"m2": m2, "m3": m3, "d2": d2, "d3": d3, "Ic2": J2_own - m2 * d2**2, "Ic3": J3_own - m3 * d3**2,
            "k1": b["k1"], "k2": b["k2"]}


def _admissible(arm: ArmSpec, t: BeamTargets, x: dict) -> list[str]:
    """The violated bounds of a real mass distribution on each rod's segment (empty: admissible)."""
    bad = []
    for i, l in ((2, t.A1), (3, t.length - t.A1)):
        m, d, ic = x[f"m{i}"], x[f"d{i}"], x[f"Ic{i}"]
        if not 0.0 < d < l:
            bad.append(f"d{i} = {d:.4g} m outside (0, {l:.4g})")
        elif not 0.0 < ic <= m * d * (l - d) * (1 + 1e-12):
            bad.append(f"Ic{i} = {ic:.4g} kg m^2 outside (0, m{i} d{i} (l{i} - d{i}) = {m * d * (l - d):.4g}]")
    if not (x["k1"] > 0 and x["k2"] > 0):
        bad.append(f"k = ({x['k1']:.4g}, {x['k2']:.4g}) not positive")
    return bad


def beam_rotary_inertia(arm: ArmSpec, length: float | None = None) -> float:
    """The beam's (and tip mass's) moment of inertia about O' as a rigid body [kg m^2]:
    ``rhoA L^3 / 3 + m_tip L^2``."""
    L = arm.beam.length if length is None else length
    return arm.beam.rhoA * L**3 / 3 + arm.tip_mass * L**2


def _fit_static_modal(arm: ArmSpec, t: BeamTargets) -> dict:
    _check_sag(arm, t)
    l2, l3, mt = t.A1, t.length - t.A1, arm.tip_mass
    c2, c3 = math.cos(t.angle_sensor2), math.cos(t.angle_tip)
    target = beam_rotary_inertia(arm, t.length)
    # G3 between the tip mass's own moment and the value that leaves rod 2 without first moment
    lo = mt * l3
    hi = (t.root_moment / arm.gravity - (arm.beam.rhoA * l3 + mt) * l2 * c2) / c3
    if hi <= lo:
        raise FitError(f"no admissible static-modal fit: the root moment {t.root_moment:.4g} N m leaves rod 2 "
                       "no first moment of its own (try method 'lsq')")
    grid = np.linspace(lo, hi, 401)[1:-1]

    def error(G3: float, branch: int) -> float:
        bs = _static_modal_branches(arm, t, G3)
        if not bs:
            return math.nan
        b = bs[branch]
        return (b["a22"] + 2 * b["a23"] + b["a33"]) / target - 1.0

    roots, rejected = [], []
    for branch in (0, 1):
        values = np.array([error(G3, branch) for G3 in grid])
        for i in range(len(grid) - 1):
            if np.isfinite(values[i]) and np.isfinite(values[i + 1]) and np.sign(values[i]) != np.sign(values[i + 1]):
                G3 = brentq(error, grid[i], grid[i + 1], args=(branch,), xtol=1e-15, rtol=1e-14)
                x = _rod_parameters(arm, t, _static_modal_branches(arm, t, G3)[branch])
                bad = _admissible(arm, t, x)
                (rejected if bad else roots).append((x, bad))
    if not roots:
        why = "; ".join(", ".join(b) for _, b in rejected) if rejected else (
            "the beam's rotary inertia about O' is out of reach with w1, w2 and the statics met")
        raise FitError(f"no admissible static-modal fit (S2, S3, M, w1, w2 and the beam's mass properties): {why} "
                       "(try method 'static-w1' or 'lsq')")

    def others(x: dict) -> float:
        try:
            r = condition_residuals(_general_rods(arm, t, x), t)
        except (DivergenceError, PhysicsError, ConfigError):
            return math.inf
        return r["R1"] ** 2 + r["R2"] ** 2

    best = min((x for x, _ in roots), key=others)
    if len(roots) > 1:
        log.info("static-modal: %d admissible roots; kept G3 = %.6g (best R1, R2)", len(roots),
                 best["m3"] * best["d3"] + mt * l3)
    return best


def _adjugate3(M: np.ndarray) -> np.ndarray:
    """Adjugate of a 3 x 3 matrix by cofactors (defined for singular ``M`` too)."""
    c = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            minor = np.delete(np.delete(M, i, 0), j, 1)
            c[i, j] = (-1) ** (i + j) * (minor[0, 0] * minor[1, 1] - minor[0, 1] * minor[1, 0])
    return c.T


def _static_hinged_branches(arm: ArmSpec, t: BeamTargets, G3: float) -> list[dict]:
    """S2, S3, M, wh1, wh2 for a given first moment ``G3`` of rod 3 (tip mass included) [kg m].

    Statics as in :func:`_static_modal_branches`.  With rod 1 free and no gravity, ``K`` is the
    spring Laplacian (``adj K = k1 k2 1 1^T``), so the eigenvalues of ``(K, M)`` are ``0, lam1, lam2``
    iff ``E1 = k1 k2 1^T M 1 - lam1 lam2 det M = 0`` and ``E2 = tr(adj(M) K) - (lam1 + lam2) det M = 0``.
    Both are bilinear in ``(a22, a33)`` (the rest of ``M`` is known: ``a11`` from rod 1 and the beam's
    mass, ``a12 = G2 l1``, ``a13 = G3 l1``, ``a23 = G3 l2``); their coefficients are read off four
    evaluations, ``d2 E1 - d1 E2`` is linear and ``E1`` then a quadratic in ``a33``.
    """
    g, l1, l2, l3, mt = arm.gravity, arm.root.length, t.A1, t.length - t.A1, arm.tip_mass
    c2, c3 = math.cos(t.angle_sensor2), math.cos(t.angle_tip)
    k1 = t.root_moment / (t.elevation - t.angle_sensor2)
    G2 = (t.root_moment / g - G3 * c3) / c2
    k2 = g * G3 * c3 / (t.angle_sensor2 - t.angle_tip)
    lam1, lam2 = t.hinged_omega[0] ** 2, t.hinged_omega[1] ** 2
    a11 = arm.root.inertia + arm.root.mass * arm.root.centroid**2 + (arm.beam.mass + mt) * l1**2
    a23 = G3 * l2
    K = np.array([[k1, -k1, 0.0], [-k1, k1 + k2, -k2], [0.0, -k2, k2]])

    def matrix(a22: float, a33: float) -> np.ndarray:
        return np.array([[a11, G2 * l1, G3 * l1], [G2 * l1, a22, a23], [G3 * l1, a23, a33]])

    def equations(a22: float, a33: float) -> np.ndarray:
        M = matrix(a22, a33)
        det = float(np.linalg.det(M))
        return np.array([k1 * k2 * M.sum() - lam1 * lam2 * det, np.trace(_adjugate3(M) @ K) - (lam1 + lam2) * det])

    s = beam_rotary_inertia(arm, t.length)          # the scale of a22, a33 [kg m^2]
    e00, e10, e01, e11 = equations(0, 0), equations(s, 0), equations(0, s), equations(s, s)
    al, be, ga, de = e00, (e10 - e00) / s, (e01 - e00) / s, (e11 - e10 - e01 + e00) / s**2
    A0, B0, C0 = de[1] * al[0] - de[0] * al[1], de[1] * be[0] - de[0] * be[1], de[1] * ga[0] - de[0] * ga[1]
    if B0 == 0.0:
        return [None, None]
    p, q = -A0 / B0, -C0 / B0                       # a22 = p + q a33
    qa, qb, qc = de[0] * q, be[0] * q + ga[0] + de[0] * p, al[0] + be[0] * p
    if abs(qa) * s * s <= 1e-14 * (abs(qb) * s + abs(qc)):   # linear: one branch (kept as branch 0)
        roots = [-qc / qb if qb != 0 else math.nan, math.nan]
    else:
        disc = qb * qb - 4 * qa * qc
        if disc < 0:
            return [None, None]
        # the branch is the sign of the square root (continuous in G3 while disc > 0)
        roots = [(-qb - math.sqrt(disc)) / (2 * qa), (-qb + math.sqrt(disc)) / (2 * qa)]
    return [None if not math.isfinite(a33) else
            {"G2": G2, "G3": G3, "k1": k1, "k2": k2, "a22": p + q * a33, "a33": float(a33), "a23": a23}
            for a33 in roots]


def _split_slack(arm: ArmSpec, t: BeamTargets, b: dict, m3: float) -> tuple[float, dict]:
    """Rod parameters of branch ``b`` with rod 3's distributed mass ``m3`` [kg] (rod 2 the rest of the
    beam's mass) and the smallest relative slack of the mass-distribution bounds (> 0: admissible)."""
    l2, l3, mt = t.A1, t.length - t.A1, arm.tip_mass
    m2 = arm.beam.mass - m3
    G2_own, J2_own = b["G2"] - (m3 + mt) * l2, b["a22"] - (m3 + mt) * l2**2
    G3_own, J3_own = b["G3"] - mt * l3, b["a33"] - mt * l3**2
    d2, d3 = G2_own / m2, G3_own / m3
    x = {"m2": m2, "m3": m3, "d2": d2, "d3": d3, "Ic2": J2_own - m2 * d2**2, "Ic3": J3_own - m3 * d3**2,
         "k1": b["k1"], "k2": b["k2"]}
    slack = [m2 / arm.beam.mass, m3 / arm.beam.mass]
    for m, d, ic, l in ((m2, d2, x["Ic2"], l2), (m3, d3, x["Ic3"], l3)):
        top = m * d * (l - d)
        slack += [d / l, 1 - d / l, ic / abs(top) if top != 0 else -1.0, 1 - ic / top if top > 0 else -1.0]
    return min(slack), x


def _most_interior_split(arm: ArmSpec, t: BeamTargets, b: dict) -> tuple[dict, list[str]]:
    """The split ``m2 + m3 = beam mass`` that maximises the smallest slack; its violated bounds (if any)."""
    total = arm.beam.mass
    grid = total * np.linspace(1e-3, 1 - 1e-3, 999)
    slack = np.array([_split_slack(arm, t, b, m3)[0] for m3 in grid])
    i = int(np.argmax(slack))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    best = minimize_scalar(lambda m3: -_split_slack(arm, t, b, m3)[0], bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-12 * total})
    m3 = float(best.x) if -best.fun >= slack[i] else float(grid[i])
    x = _split_slack(arm, t, b, m3)[1]
    return x, _admissible(arm, t, x)


def _fit_static_hinged(arm: ArmSpec, t: BeamTargets) -> dict:
    _check_sag(arm, t)
    l2, l3, mt = t.A1, t.length - t.A1, arm.tip_mass
    c2, c3 = math.cos(t.angle_sensor2), math.cos(t.angle_tip)
    target = beam_rotary_inertia(arm, t.length)
    # G3 between the tip mass's own moment and the value that leaves rods 2-3 no first moment of rod 2
    lo = mt * l3
    hi = (t.root_moment / arm.gravity - mt * l2 * c2) / c3
    if hi <= lo:
        raise FitError(f"no admissible static-hinged fit: the root moment {t.root_moment:.4g} N m is smaller than "
                       "the tip mass alone gives (try method 'lsq')")
    grid = np.linspace(lo, hi, 401)[1:-1]

    def error(G3: float, branch: int) -> float:
        b = _static_hinged_branches(arm, t, G3)[branch]
        if b is None:
            return math.nan
        return (b["a22"] + 2 * b["a23"] + b["a33"]) / target - 1.0

    roots, rejected = [], []
    for branch in (0, 1):
        values = np.array([error(G3, branch) for G3 in grid])
        for i in range(len(grid) - 1):
            if np.isfinite(values[i]) and np.isfinite(values[i + 1]) and np.sign(values[i]) != np.sign(values[i + 1]):
                try:
                    G3 = brentq(error, grid[i], grid[i + 1], args=(branch,), xtol=1e-15, rtol=1e-14)
                except ValueError:          # the branch leaves the reals inside the step: no root there
                    continue
                b = _static_hinged_branches(arm, t, G3)[branch]
                if b is None:
                    continue
                x, bad = _most_interior_split(arm, t, b)
                (rejected if bad else roots).append((x, bad))
    if not roots:
        why = "; ".join(", ".join(b) for _, b in rejected) if rejected else (
            "the beam's rotary inertia about O' is out of reach with wh1, wh2 and the statics met")
        raise FitError(f"no admissible static-hinged fit (S2, S3, M, wh1, wh2 and the beam's mass properties): "
                       f"{why} (try method 'static-w1' or 'lsq')")

    def others(x: dict) -> float:
        try:
            r = condition_residuals(_general_rods(arm, t, x), t)
        except (DivergenceError, PhysicsError, ConfigError):
            return math.inf
        return r["w1"] ** 2 + r["w2"] ** 2 + r["R1"] ** 2 + r["R2"] ** 2

    best = min((x for x, _ in roots), key=others)
    if len(roots) > 1:
        log.info("static-hinged: %d admissible roots; kept G3 = %.6g (best w1, w2, R1, R2)", len(roots),
                 best["m3"] * best["d3"] + mt * l3)
    return best


def fit_equivalent(arm: ArmSpec, method: str = DEFAULT_METHOD, weights: dict | None = None,
                   sag_method: str = "elastica", damping: bool = True) -> EquivalentFit:
    """Fit the three-rod / two-spring model to ``arm`` (``m2, m3, k1, k2``; see the module docstring).

    Parameters
    ----------
    arm : ArmSpec
    method : str
        ``"static-w1"`` (default), ``"paper"``, ``"lsq"``, ``"static-modal"`` or ``"static-hinged"``.
    weights : dict, optional
        ``"lsq"`` only: condition name -> weight (default 1 each).
    sag_method : str
        Static targets from the ``"elastica"`` (default) or ``"linear"`` sag.
    damping : bool
        Add joint dampers for ``arm.modal_damping`` on the clamped modes (else ``c = 0``).

    Returns
    -------
    EquivalentFit

    Raises
    ------
    ConfigError
        Unknown ``method`` or bad ``weights``.
    FitError
        No admissible solution (negative mass or stiffness, no root, no convergence, an
        unstable static state).
    """
    if method not in METHODS:
        raise ConfigError("method", method, f"one of {', '.join(METHODS)}")
    if weights is not None and method != "lsq":
        raise ConfigError("weights", weights, 'None unless method = "lsq"')
    _check_elevation(arm)
    try:
        t = beam_targets(arm, sag_method)
    except (DivergenceError, PhysicsError) as exc:
        raise FitError(f"no beam targets to fit: {exc}") from None
    if method in ("static-modal", "static-hinged"):
        if method == "static-modal":
            x, used = _fit_static_modal(arm, t), ("S2", "S3", "M", "w1", "w2")
        else:
            x, used = _fit_static_hinged(arm, t), ("S2", "S3", "M") + HINGED_CONDITIONS
        model = _general_rods(arm, t, x)
        if damping:
            model = _general_rods(arm, t, x, damping=_dampers(model, arm.modal_damping))
    else:
        if method == "static-w1":
            params, used = _fit_static_w1(arm, t), ("S2", "S3", "M", "w1")
        elif method == "paper":
            params, used = _fit_paper(arm, t), ("S2", "S3", "M", "R1", "R2")
        else:
            params, used = _fit_lsq(arm, t, weights), CONDITIONS
        model = _rods(arm, t, *params)
        if damping:
            model = _rods(arm, t, *params, damping=_dampers(model, arm.modal_damping))
    try:
        state = static_state(model, arm.elevation)
        loaded = clamped_modes(model, state)
        hinged = _hinged_comparison(model, t, state)
    except (DivergenceError, PhysicsError) as exc:
        raise FitError(f"the {method} fit gives an inadmissible model: {exc}") from None
    residuals = condition_residuals(model, t, state)
    log.info("equivalent fit (%s): %s", method, {k: round(v, 6) for k, v in residuals.items()})
    return EquivalentFit(model=model, method=method, residuals=residuals, targets=t,
                         clamped=clamped_modes(model), clamped_loaded=loaded, static=state,
                         linear=linearize(model, state), conditions_used=used, hinged=hinged)
