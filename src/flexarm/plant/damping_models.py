"""Structural damping of the beam as a stated model, for the linear test arm and for the Exudyn arm.

Three models of how the beam's material dissipates, each with one coefficient:

- ``"modal"``: the damping ratio ``zeta`` on every mode of the beam clamped to rod 1 (what
  :func:`flexarm.plant.build_linearised_arm` builds from ``arm.modal_damping``);
  ``C = M Phi diag(2 zeta omega) Phi^T M`` on the beam block.
- ``"kelvin_voigt"``: a viscous bending moment proportional to the rate of the material curvature,
  ``m = EI (kappa + beta kappa')``, so that ``delta W = -int beta EI kappa' delta kappa ds``.  Linearised
  about the static sag this is ``C = beta EI int kappa_q kappa_q^T ds``: stiffness-proportional
  damping, ``zeta_n = beta omega_n / 2`` on the clamped beam's modes (higher modes more damped).
  Exudyn's ANCF cable has exactly this term (``bendingDamping = beta EI``), which is why it is the
  model both plants share.
- ``"rayleigh"``: ``C = alpha M_b + beta K_b`` on the beam block with the two coefficients chosen so
  that modes 1 and 2 of the clamped beam have the same ratio ``zeta`` (the coefficient); between
  them the ratio dips, above mode 2 it grows like ``beta omega / 2``.  Linear plant only (Exudyn
  has no mass-proportional damping of the deformation alone).

The damping acts on the beam's deformation only (a rigid rotation of the whole arm is not damped);
with the motor locked the cylinder adds its own damping at O, as in the shipped plant.

:func:`calibrate_coefficient` (and from an arm :func:`flexarm.plant.damping.calibrate_damping`)
finds each model's coefficient for the same free decay as :func:`flexarm.plant.calibrate_modal_damping`: motor locked, hit by the arm file's impact, the tip
below ``bound`` after ``target`` seconds (response in closed form,
:func:`flexarm.plant.impact_response`).  The impact is the experiment's (sized to the file's tip swing
on the shipped, modally damped arm) and kept fixed, so that the models differ in their damping only;
a stiffness-proportional model then swings the tip less (its higher modes lose more of the first
cycle's energy).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import eigh

from ..arm import DAMPING_MODELS
from ..beam.fem import hermite_basis
from ..errors import ConfigError, FitError
from .impact import HalfSineImpact, impact_response
from .linearised import LinearisedArm

__all__ = ["DAMPING_MODELS", "DampingModel", "damping_matrix", "with_damping", "calibrate_coefficient",
           "curvature_jacobian"]

log = logging.getLogger(__name__)


_GX, _GW = np.polynomial.legendre.leggauss(6)
_GX, _GW = (_GX + 1.0) / 2.0, _GW / 2.0


@dataclass(frozen=True)
class DampingModel:
    """A beam damping model and its coefficient.

    Attributes
    ----------
    model : str
        One of :data:`DAMPING_MODELS`.
    coefficient : float
        ``"modal"``, ``"rayleigh"``: the damping ratio ``zeta`` [-] (of every mode; of modes 1 and 2);
        ``"kelvin_voigt"``: ``beta`` [s], the bending damping over the bending stiffness.
    """

    model: str
    coefficient: float

    def __post_init__(self):
        if self.model not in DAMPING_MODELS:
            raise ConfigError("damping.model", self.model, f"one of {', '.join(DAMPING_MODELS)}")
        if not (math.isfinite(self.coefficient) and self.coefficient >= 0.0):
            raise ConfigError(f"damping.{self.model}", self.coefficient, "a coefficient >= 0")

    def describe(self) -> str:
        """One line: the model and its coefficient with its unit."""
        if self.model == "kelvin_voigt":
            return f"kelvin_voigt (bending damping beta = {self.coefficient:.4g} s)"
        return f"{self.model} (zeta = {self.coefficient:.4g})"


def curvature_jacobian(test_arm: LinearisedArm) -> tuple[np.ndarray, np.ndarray]:
    """``d kappa / dq`` at the static sag at quadrature points of the beam, and their weights.

    ``kappa`` is the material curvature ``dpsi/ds`` [1/m]: in the angle formulation ``psi`` is linear
    between nodes (``kappa`` is constant per element), in the Hermite formulation
    ``kappa = w'' / sqrt(1 - w'^2)`` with ``w`` cubic per element (its coordinate layout
    ``(th1, w_1, w'_1, ..., w_N, w'_N)``, clamp at node 0).

    Returns
    -------
    Kq : numpy.ndarray
        ``(P, n)`` [1/(m rad), 1/m^2, 1/m].
    weights : numpy.ndarray
        ``(P,)`` quadrature weights times ``EI`` of the element [N m^3].
    """
    mesh = test_arm.mesh
    n = test_arm.n
    l = np.diff(mesh.nodes)
    N = mesh.elements
    if test_arm.formulation == "angle":
        Kq = np.zeros((N, n))
        for e in range(N):
            if e >= 1:
                Kq[e, e] = -1.0 / l[e]
            Kq[e, e + 1] = 1.0 / l[e]
        return Kq, mesh.EI * l
    e = np.repeat(np.arange(N), len(_GX))
    xi = np.tile(_GX, N)
    B = []
    for d in (1, 2):
        local = hermite_basis(xi, l[e], d).T                 # (P, 4) on (w_e, w'_e, w_e+1, w'_e+1)
        out = np.zeros((len(e), n))
        rows = np.arange(len(e))
        for k in range(4):
            col = 2 * e + k - 1
            keep = col >= 1
            out[rows[keep], col[keep]] += local[keep, k]
        B.append(out)
    B1, B2 = B
    q = np.asarray(test_arm.static_q)
    a, b = B1 @ q, B2 @ q
    c = np.sqrt(1.0 - a * a)
    Kq = B2 / c[:, None] + (b * a / c**3)[:, None] * B1
    return Kq, np.tile(_GW, N) * l[e] * mesh.EI[e]


def _clamped_modes(K: np.ndarray, M: np.ndarray):
    lam, Phi = eigh(K[1:, 1:], M[1:, 1:])
    return np.sqrt(np.maximum(lam, 0.0)), Phi


def damping_matrix(test_arm: LinearisedArm, damping: DampingModel) -> np.ndarray:
    """The test arm's damping matrix for ``damping`` (cylinder damping at O included when locked).

    Parameters
    ----------
    test_arm : LinearisedArm
        Any root condition and formulation; its own ``C`` is not used.
    damping : DampingModel

    Returns
    -------
    numpy.ndarray
        ``(n, n)`` in the test arm's coordinates.
    """
    lin = test_arm.linear
    n = lin.n
    M = np.asarray(lin.M)
    K = np.array(lin.K)
    if test_arm.root == "locked":
        K[0, 0] -= test_arm.arm.cylinder.stiffness        # the beam's own stiffness, rod 1 held
    C = np.zeros((n, n))
    z = damping.coefficient
    if damping.model == "modal" and z > 0.0:
        omega, Phi = _clamped_modes(K, M)
        MP = M[1:, 1:] @ Phi
        C[1:, 1:] = MP @ np.diag(2.0 * z * omega) @ MP.T
    elif damping.model == "kelvin_voigt" and z > 0.0:
        Kq, w = curvature_jacobian(test_arm)
        C = z * (Kq.T * w) @ Kq
        C[0, :] = C[:, 0] = 0.0          # kappa does not depend on th1 (a rigid rotation is not damped)
    elif damping.model == "rayleigh" and z > 0.0:
        omega, _ = _clamped_modes(K, M)
        w1, w2 = omega[0], omega[1]
        alpha, beta = 2.0 * z * w1 * w2 / (w1 + w2), 2.0 * z / (w1 + w2)
        C[1:, 1:] = alpha * M[1:, 1:] + beta * K[1:, 1:]
    if test_arm.root == "locked":
        C[0, 0] += test_arm.arm.cylinder.damping
    return (C + C.T) / 2.0


def with_damping(test_arm: LinearisedArm, damping: DampingModel) -> LinearisedArm:
    """The same linearised arm with its damping matrix replaced by :func:`damping_matrix` (a new object)."""
    C = damping_matrix(test_arm, damping)
    C.setflags(write=False)
    return replace(test_arm, linear=replace(test_arm.linear, C=C))


def calibrate_coefficient(locked: LinearisedArm, impact: HalfSineImpact, model: str, target: float = 90.0,
                          bound: float = math.radians(1.0), iterations: int = 30) -> DampingModel:
    """The coefficient of ``model`` for which ``locked`` (the motor-locked test arm, its own damping
    replaced) hit by ``impact`` settles below ``bound`` [rad] in ``target`` [s].

    The response is in closed form (:func:`flexarm.plant.impact_response`); bisection on the
    logarithm of the coefficient.  :func:`flexarm.plant.damping.calibrate_damping` is the same from
    an arm.

    Raises
    ------
    FitError
        When no coefficient in the search range brackets the target.
    """
    if model not in DAMPING_MODELS:
        raise ConfigError("damping.model", model, f"one of {', '.join(DAMPING_MODELS)}")
    if not target > 0.0:
        raise ConfigError("target", target, "a settling time > 0 s")
    if locked.root != "locked":
        raise ConfigError("root", locked.root, 'the motor-locked test arm ("locked")')
    w1 = float(locked.clamped_frequencies()[0])
    # search range in the model's own coefficient: ratios 1e-4 .. 0.05 on mode 1
    low, high = (2e-4 / w1, 0.1 / w1) if model == "kelvin_voigt" else (1e-4, 0.05)
    # settles later than target <=> the tip reaches bound after target; the decay is then carried by
    # the first mode, so a window of several of its periods after target decides it
    window = np.arange(target, target + max(0.2 * target, 12 * math.pi / w1), 2e-3)

    def late(c: float) -> bool:
        dev = impact_response(with_damping(locked, DampingModel(model, c)), impact, window)[0]
        return bool(np.any(np.abs(dev) >= bound))

    if not (late(low) and not late(high)):
        raise FitError(f"no {model} damping coefficient in [{low:.3g}, {high:.3g}] gives a {target:g} s free decay")
    a, b = math.log(low), math.log(high)
    for _ in range(iterations):
        mid = (a + b) / 2.0
        if late(math.exp(mid)):
            a = mid
        else:
            b = mid
    return DampingModel(model, math.exp(b))
