"""Model updating: the arm's uncertain parameters fitted so that the test arm's modes match the identified ones.

The model of a log is the motor-locked test arm (:func:`flexarm.plant.build_linearised_arm` with
``"locked"``): its complex modes (eigenvalues of the first-order form) give each mode's natural
frequency, damping ratio (the beam's modal damping *and* the locked drive's damping) and shape at
the three sensors (normalised to the tip).  The identified quantities it is fitted to, each weighted
by its identified standard deviation, are every usable mode's frequency, damping ratio and the two
shape components ``s1 = theta1 / theta_tip`` and ``s2 = theta_A2 / theta_tip``.

The pairing of identified and model modes is made once, on the starting arm: an assignment
(:func:`scipy.optimize.linear_sum_assignment`) minimising ``|ln(f_id / f_seen)| + (1 - MAC) / 2``,
with ``f_seen`` the frequency a model mode appears at in the sampled log (folded about multiples of
the sample rate, :func:`folded`).  An identified mode that pairs with a model mode above the Nyquist
frequency is not used (it may be that mode's alias), nor is a pair whose frequencies differ by more
than a factor 1.5.  This relies on the starting arm being within some 20 % of the real one in
frequency, and on the shapes at the sensors telling neighbouring modes apart.

Parameters (:data:`PARAMETERS`): bending stiffness ``EI`` [N m^2], mass per length ``rhoA``
[kg/m], tip mass [kg], modal damping ratio [-], the locked drive's stiffness [N m/rad].  The
positive ones are fitted in logarithms, the tip mass as it is (bounded at 0), by
:func:`scipy.optimize.least_squares` (trust region, finite differences).  Their covariance is
``(J^T J)^-1`` of the weighted residuals at the solution, multiplied by the reduced chi-square when
that exceeds 1 (the model explains the data worse than their uncertainty says); the 95 % intervals
are ``+-1.96`` standard deviations in the fitted coordinate.

What the data cannot separate is said: scaling every mass and every stiffness of the arm by one
factor leaves its frequencies and shapes unchanged, so from modes alone ``EI`` and ``rhoA`` are known
only through ``EI / rhoA`` (and the tip mass only through its ratio to ``rhoA``); the known root
segment (its mass and inertia, not fitted) breaks that scaling only weakly.  :func:`update_arm`
therefore holds ``rhoA`` at the file's value unless asked to fit it, and reports the correlation
and the weakest direction of the fit with every parameter free.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import eig
from scipy.optimize import least_squares, linear_sum_assignment

from ..arm import ArmSpec
from ..errors import ConfigError, FitError
from ..plant import build_linearised_arm
from .parameters import DEFAULT_FIT, PARAMETERS
from .poles import mac

__all__ = ["PARAMETERS", "DEFAULT_FIT", "ModelMode", "FittedParameter", "Residual",
           "Calibration", "arm_parameters", "arm_with", "check_fit", "folded", "model_modes", "update_arm"]

log = logging.getLogger(__name__)

_LINEAR = ("tip_mass",)          # fitted as they are; the others in logarithms


@dataclass(frozen=True)
class ModelMode:
    """A mode of the motor-locked test arm: frequency [Hz], damping ratio [-], tip-normalised real shape (3,)."""

    frequency: float
    damping_ratio: float
    shape: np.ndarray


@dataclass(frozen=True)
class FittedParameter:
    """A fitted parameter: value, standard deviation, 95 % interval, starting value (SI units, :data:`UNITS`)."""

    name: str
    value: float
    std: float
    ci95: tuple[float, float]
    initial: float


@dataclass(frozen=True)
class Residual:
    """One identified quantity against the model.

    Attributes
    ----------
    quantity : str
        ``"f1"``, ``"zeta1"``, ``"s1_1"`` (mode 1, sensor 1 over the tip), ...
    identified, identified_std : float
    initial : float
        The starting arm's value.
    model : float
        The calibrated arm's value.
    residual : float
        ``model - identified``.
    normalised : float
        ``residual / identified_std``.
    """

    quantity: str
    identified: float
    identified_std: float
    initial: float
    model: float
    residual: float
    normalised: float


@dataclass(frozen=True, eq=False)
class Calibration:
    """The result of :func:`update_arm`.

    Attributes
    ----------
    arm : ArmSpec
        The calibrated arm.
    start : ArmSpec
    fitted : tuple of FittedParameter
    held : dict
        Parameters not fitted, at the starting arm's values.
    residuals : tuple of Residual
    pairs : tuple of (int, int)
        (identified mode index, model mode index), both from 0.
    unused : tuple of (int, str)
        Identified modes not used, and why.
    correlation : numpy.ndarray
        Correlation matrix of the fitted parameters.
    chi2, dof : float, int
        Weighted sum of squared residuals and its degrees of freedom.
    all_free : dict
        The fit's sensitivity with every parameter of :data:`PARAMETERS` free at the solution:
        ``"condition"`` (of the weighted Jacobian in logarithmic coordinates), ``"weakest"``
        (the direction it hardly sees, per parameter), ``"correlation"`` (of EI and rhoA).
    notes : tuple of str
        What cannot be told apart, and what was held.
    """

    arm: ArmSpec
    start: ArmSpec
    fitted: tuple[FittedParameter, ...]
    held: dict
    residuals: tuple[Residual, ...]
    pairs: tuple[tuple[int, int], ...]
    unused: tuple[tuple[int, str], ...]
    correlation: np.ndarray
    chi2: float
    dof: int
    all_free: dict
    notes: tuple[str, ...]

    def value(self, name: str) -> float:
        """A parameter of the calibrated arm (fitted or held) [SI]."""
        return arm_parameters(self.arm)[name]


def arm_parameters(arm: ArmSpec) -> dict:
    """The :data:`PARAMETERS` of ``arm`` [SI]."""
    return {"bending_stiffness": arm.beam.EI, "mass_per_length": arm.beam.rhoA, "tip_mass": arm.tip_mass,
            "modal_damping": arm.modal_damping, "cylinder_stiffness": arm.cylinder.stiffness}


def arm_with(arm: ArmSpec, values: dict) -> ArmSpec:
    """``arm`` with some :data:`PARAMETERS` replaced: ``EI`` through Young's modulus and ``rhoA``
    through the density (the section is kept)."""
    unknown = set(values) - set(PARAMETERS)
    if unknown:
        raise ConfigError("parameter", sorted(unknown)[0], f"one of {', '.join(PARAMETERS)}")
    beam = arm.beam
    if "bending_stiffness" in values:
        beam = replace(beam, youngs_modulus=float(values["bending_stiffness"]) / beam.section.second_moment)
    if "mass_per_length" in values:
        beam = replace(beam, density=float(values["mass_per_length"]) / beam.section.area)
    out = replace(arm, beam=beam)
    if "tip_mass" in values:
        out = replace(out, tip_mass=max(0.0, float(values["tip_mass"])))
    if "modal_damping" in values:
        out = replace(out, modal_damping=float(values["modal_damping"]))
    if "cylinder_stiffness" in values:
        out = replace(out, cylinder=replace(out.cylinder, stiffness=float(values["cylinder_stiffness"])))
    return out


def model_modes(arm: ArmSpec, count: int = 8) -> tuple[ModelMode, ...]:
    """The first ``count`` oscillating modes of the motor-locked test arm of ``arm``, ascending."""
    plant = build_linearised_arm(arm, "locked")
    A = plant.linear.state_space()[0]
    lam, vec = eig(A)
    up = np.nonzero(lam.imag > 0.0)[0]
    up = up[np.argsort(np.abs(lam[up]))][:count]
    n = plant.n
    rows = np.asarray(plant.linear.C_out)[:3]
    out = []
    for k in up:
        shape = rows @ vec[:n, k]
        out.append(ModelMode(float(abs(lam[k]) / (2 * math.pi)), float(-lam[k].real / abs(lam[k])),
                             (shape / shape[2]).real))
    return tuple(out)


def folded(frequency: float, nyquist: float) -> float:
    """The frequency [Hz] a mode at ``frequency`` appears at when sampled with that Nyquist frequency."""
    rate = 2.0 * nyquist
    return abs(frequency - rate * round(frequency / rate))


def _pair(modes, model: tuple[ModelMode, ...], nyquist: float):
    """Pair identified modes with the model's, each model mode at the frequency it appears at in the log.

    An identified mode that pairs best with a model mode above the Nyquist frequency (folded into the
    band) is not used: it may be that mode's alias."""
    if not modes:
        return [], []
    seen = [folded(m.frequency, nyquist) for m in model]
    cost = np.array([[abs(math.log(m.frequency / f)) + 0.5 * (1.0 - mac(m.shape.astype(complex),
                                                                        mm.shape.astype(complex)))
                      for mm, f in zip(model, seen)] for m in modes])
    rows, cols = linear_sum_assignment(cost)
    pairs, unused = [], []
    for j, k in zip(rows, cols):
        ratio = modes[j].frequency / seen[k]
        if model[k].frequency >= nyquist:
            unused.append((int(j), f"pairs with the starting arm's mode {k + 1} ({model[k].frequency:.4g} Hz), "
                                   f"above the Nyquist frequency {nyquist:.4g} Hz: it may be its alias"))
        elif abs(math.log(ratio)) > math.log(1.5):
            unused.append((int(j), f"no mode of the starting arm within a factor 1.5 (nearest "
                                   f"{model[k].frequency:.4g} Hz)"))
        else:
            pairs.append((int(j), int(k)))
    paired = {j for j, _ in pairs} | {j for j, _ in unused}
    unused += [(j, "no mode of the starting arm left to pair with") for j in range(len(modes)) if j not in paired]
    return sorted(pairs), sorted(unused)


def _targets(modes, pairs):
    """(names, values, stds, (model mode, what)) of the identified quantities."""
    names, values, stds, what = [], [], [], []
    for j, k in pairs:
        m = modes[j]
        for name, value, std, key in ((f"f{k + 1}", m.frequency, m.frequency_std, "f"),
                                      (f"zeta{k + 1}", m.damping_ratio, m.damping_ratio_std, "z"),
                                      (f"s1_{k + 1}", m.shape[0], m.shape_std[0], 0),
                                      (f"s2_{k + 1}", m.shape[1], m.shape_std[1], 1)):
            if math.isfinite(std) and std > 0.0:
                names.append(name)
                values.append(value)
                stds.append(std)
                what.append((k, key))
    return names, np.array(values), np.array(stds), what


def _predict(arm: ArmSpec, what, count: int) -> np.ndarray:
    mm = model_modes(arm, count)
    out = []
    for k, key in what:
        m = mm[k]
        out.append(m.frequency if key == "f" else m.damping_ratio if key == "z" else m.shape[key])
    return np.array(out)


def _to_x(name: str, value: float, ref: float) -> float:
    return value if name in _LINEAR else math.log(value / ref)


def _from_x(name: str, x: float, ref: float) -> float:
    return x if name in _LINEAR else ref * math.exp(x)


def _sensitivity(arm: ArmSpec, what, stds, count: int) -> dict:
    """Condition, weakest direction and the EI-rhoA correlation with every parameter free (log coordinates,
    the tip mass relative to the beam's mass)."""
    base = arm_parameters(arm)
    y0 = _predict(arm, what, count)
    step = 1e-4
    J = np.empty((len(y0), len(PARAMETERS)))
    for c, name in enumerate(PARAMETERS):
        if name == "tip_mass":
            delta = step * arm.beam.mass
            bumped = {name: base[name] + delta}
            scale = arm.beam.mass
        else:
            bumped = {name: base[name] * math.exp(step)}
            delta, scale = step, 1.0
        J[:, c] = (_predict(arm_with(arm, bumped), what, count) - y0) / stds / delta * scale
    _, s, vt = np.linalg.svd(J, full_matrices=False)
    cov = np.linalg.pinv(J.T @ J)
    d = np.sqrt(np.abs(np.diag(cov)))
    corr = cov / np.outer(d, d)
    i, r = PARAMETERS.index("bending_stiffness"), PARAMETERS.index("mass_per_length")
    weakest = vt[-1] / np.max(np.abs(vt[-1]))
    return {"condition": float(s[0] / s[-1]) if s[-1] > 0 else math.inf,
            "weakest": {name: float(v) for name, v in zip(PARAMETERS, weakest)},
            "correlation_bending_stiffness_mass_per_length": float(corr[i, r])}


def check_fit(fit) -> tuple[str, ...]:
    """``fit`` as a tuple of distinct names from :data:`PARAMETERS` (``ConfigError`` naming ``--fit`` otherwise)."""
    fit = tuple(fit)
    for name in fit:
        if name not in PARAMETERS:
            raise ConfigError("--fit", name, f"names from {', '.join(PARAMETERS)}")
    if len(set(fit)) != len(fit) or not fit:
        raise ConfigError("--fit", ",".join(fit), "one or more distinct parameter names")
    return fit


def update_arm(arm: ArmSpec, modes, nyquist: float, fit=DEFAULT_FIT, count: int = 8) -> Calibration:
    """Fit the parameters ``fit`` of ``arm`` so that its locked test arm's modes match ``modes``.

    Parameters
    ----------
    arm : ArmSpec
        The starting arm (its other parameters are held).
    modes : sequence of IdentifiedMode
        Ascending frequency (:func:`flexarm.identify.modal.identify_modes`).
    nyquist : float
        The log's Nyquist frequency [Hz].
    fit : sequence of str
        Names from :data:`PARAMETERS`.
    count : int
        Modes of the model considered for the pairing.

    Raises
    ------
    ConfigError
        On an unknown parameter name.
    FitError
        When no identified mode pairs with the model, or there are fewer quantities than parameters.
    """
    fit = check_fit(fit)
    start_modes = model_modes(arm, count)
    pairs, unused = _pair(modes, start_modes, nyquist)
    if not pairs:
        raise FitError("no identified mode pairs with a mode of the starting arm below the Nyquist frequency")
    names, values, stds, what = _targets(modes, pairs)
    if len(values) < len(fit):
        raise FitError(f"{len(values)} identified quantities cannot fix {len(fit)} parameters ({', '.join(fit)})")
    base = arm_parameters(arm)
    ref = {k: (v if v > 0 else 1.0) for k, v in base.items()}
    # start strictly inside the bound (at the bound the trust region's scaling stalls every parameter)
    x0 = np.array([max(base[n], 0.02 * arm.beam.mass) if n in _LINEAR else _to_x(n, base[n], ref[n]) for n in fit])
    lower = np.array([0.0 if n in _LINEAR else -np.inf for n in fit])

    def candidate(x):
        return arm_with(arm, {n: _from_x(n, xi, ref[n]) for n, xi in zip(fit, x)})

    def residuals(x):
        return (_predict(candidate(x), what, count) - values) / stds

    x_scale = np.array([max(0.1 * arm.beam.mass, 0.01) if n in _LINEAR else 0.1 for n in fit])
    sol = least_squares(residuals, x0, bounds=(lower, np.inf), x_scale=x_scale, diff_step=1e-5, xtol=1e-10,
                        ftol=1e-10, gtol=1e-10, max_nfev=300)
    log.debug("least_squares: %s (%d evaluations)", sol.message, sol.nfev)
    if not sol.success:
        raise FitError(f"model updating did not converge ({sol.message})")
    J = sol.jac
    chi2 = float(np.sum(sol.fun**2))
    dof = len(values) - len(fit)
    inflate = max(1.0, chi2 / dof) if dof > 0 else 1.0
    cov = np.linalg.pinv(J.T @ J) * inflate
    sd = np.sqrt(np.abs(np.diag(cov)))
    corr = cov / np.outer(np.where(sd > 0, sd, 1.0), np.where(sd > 0, sd, 1.0))
    fitted = []
    for n, xi, s in zip(fit, sol.x, sd):
        v = _from_x(n, xi, ref[n])
        if n in _LINEAR:
            ci, std = (max(0.0, v - 1.96 * s), v + 1.96 * s), s
        else:
            ci, std = (v * math.exp(-1.96 * s), v * math.exp(1.96 * s)), v * s
        fitted.append(FittedParameter(n, v, float(std), (float(ci[0]), float(ci[1])), base[n]))
    calibrated = candidate(sol.x)
    initial = _predict(arm, what, count)
    final = _predict(calibrated, what, count)
    res = tuple(Residual(q, float(v), float(s), float(i0), float(m), float(m - v), float((m - v) / s))
                for q, v, s, i0, m in zip(names, values, stds, initial, final))
    held = {n: base[n] for n in PARAMETERS if n not in fit}
    sens = _sensitivity(calibrated, what, stds, count)
    notes = []
    if "mass_per_length" not in fit:
        notes.append(f"mass_per_length held at the file's {base['mass_per_length']:.5g} kg/m: modes alone fix only "
                     f"EI / rhoA and the tip mass over rhoA (a common factor on every mass and stiffness changes "
                     f"no frequency or shape; with both free the fit's correlation of EI and rhoA is "
                     f"{sens['correlation_bending_stiffness_mass_per_length']:.4f}); weigh the beam to fix rhoA")
    elif "bending_stiffness" in fit:
        notes.append(f"EI and rhoA are fitted together: only their ratio is well determined (correlation "
                     f"{corr[fit.index('bending_stiffness'), fit.index('mass_per_length')]:.4f})")
    if "modal_damping" in fit:
        notes.append("modal_damping is one ratio for every beam mode; each mode's damping in the model also "
                     "holds the locked drive's damping (cylinder.damping, held)")
    log.info("model updating: chi2 %.3g over %d dof, %d function evaluations", chi2, dof, sol.nfev)
    return Calibration(calibrated, arm, tuple(fitted), held, res, tuple(pairs), tuple(unused), corr, chi2, dof,
                       sens, tuple(notes))
