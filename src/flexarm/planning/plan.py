"""Rest-to-rest moves of the flat output, and the reference the feedback tracks.

A move changes the flat output ``F = c^T q`` of a design model from 0 to ``delta`` [rad] in ``T``
[s] (``F`` is a weighted mean angle, so the arm's elevation changes by ``delta``).  Two kinds:

- :func:`plan_flat`: ``F(t) = delta phi(t/T)`` with the polynomial transition of smoothness
  ``r = 2n + 1`` (:func:`flexarm.planning.profiles.polynomial_transition`), and from the flat
  parameterisation (:mod:`flexarm.flatness`) the whole reference: the coordinates
  ``q = O^-1 [F, F'', ..., F^(2n-2)]``, their rates ``q' = O^-1 [F', F''', ..., F^(2n-1)]`` and the
  feedforward input ``u = a0 F + a2 F'' + ... + a_2n F^(2n)``.  On the (undamped) design model,
  this input takes the model from rest to rest at ``delta`` exactly, with no vibration after ``T``.
- :func:`plan_quasi_static`: any other transition of ``F`` (the operator's trapezoid, the same
  shaped by an input shaper) with the reference the model's static shape at each ``F``
  (``q = O^-1 [F, 0, ..., 0]``) and the static feedforward ``u = a0 F`` (the holding torque's
  change): the feedback does the rest.

:func:`shaped` convolves a transition with a :class:`~flexarm.planning.shapers.Shaper`, the base
transition shortened by the shaper's duration so that the move still ends at ``T``.

:func:`design_mode` gives the mode a shaper is designed on: the design model's first mode with
the root held (``"clamped"``, what a feedback holding the root leaves) or free (``"free"``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..flatness import FlatOutput
from ..linear import LinearModel
from .profiles import Transition, polynomial_transition, trapezoid_transition
from .shapers import Shaper

__all__ = ["MovePlan", "plan_flat", "plan_quasi_static", "shaped", "design_mode", "MODES"]

MODES = ("clamped", "free")


@dataclass(frozen=True)
class MovePlan:
    """A planned move of a design model, sampled.

    Attributes
    ----------
    t : numpy.ndarray
        ``(m,)`` [s].
    F : numpy.ndarray
        ``(m,)`` the planned flat output (deviation from the start) [rad].
    angles : numpy.ndarray
        ``(m, n)`` planned coordinate deviations [rad] (the design model's rod angles, which are
        the three tilt readings).
    rates : numpy.ndarray
        ``(m, n)`` [rad/s].
    u_ff : numpy.ndarray
        ``(m,)`` feedforward torque increment [N m].
    duration : float
        ``T``, when the plan is at rest at ``delta`` [s].
    delta : float
        [rad].
    profile : str
    """

    t: np.ndarray
    F: np.ndarray
    angles: np.ndarray
    rates: np.ndarray
    u_ff: np.ndarray
    duration: float
    delta: float
    profile: str


def _check_delta(delta: float) -> float:
    if not (isinstance(delta, (int, float)) and math.isfinite(delta)):
        raise ConfigError("move", delta, "a finite elevation change [rad]")
    return float(delta)


def plan_flat(flat: FlatOutput, delta: float, duration: float, t, smoothness: int | None = None,
              transition: Transition | None = None) -> MovePlan:
    """The flat rest-to-rest move (module text) of ``flat``'s model by ``delta`` [rad] in ``duration`` [s].

    Parameters
    ----------
    smoothness : int, optional
        Derivatives of ``F`` zero at both ends (default ``2n + 1``; at least ``2n``).
    transition : Transition, optional
        The shape of ``F / delta`` instead of the polynomial (for example the speed-limited
        :func:`flexarm.planning.profiles.cruise_transition`, or a cylinder's constant-speed path); it
        must hold the derivatives up to ``2n``, zero at both ends.
    """
    delta = _check_delta(delta)
    n = flat.n
    if transition is not None:
        if transition.order < 2 * n:
            raise ConfigError("transition", transition.kind, f"one with its derivatives up to {2 * n}")
        tr = transition
    else:
        r = 2 * n + 1 if smoothness is None else int(smoothness)
        if r < 2 * n:
            raise ConfigError("smoothness", r, f"at least {2 * n} (the input holds F^({2 * n}))")
        tr = polynomial_transition(t, duration, r, order=max(r, 2 * n))
    D = delta * tr.derivatives  # D[j] = F^(j)
    angles = flat.angles(D[0:2 * n:2].T)
    rates = flat.rates(D[1:2 * n:2].T)
    u = flat.input(D[0:2 * n + 1:2].T)
    return MovePlan(tr.t, D[0].copy(), angles, rates, u, float(duration), delta, "flat")


def plan_quasi_static(flat: FlatOutput, delta: float, transition: Transition, profile: str,
                      inertia: bool = True) -> MovePlan:
    """The move ``F = delta * transition`` with the model's static shape as the reference.

    The feedforward is ``a0 F + a2 F''`` (``inertia``: the reduced model of the ADRC,
    ``F'' = -(a0/a2) F + b0 u``, fed the planned acceleration; docs/theory.md, Sec. 6) or the static
    holding torque ``a0 F`` alone.  ``transition`` needs its second derivative for ``inertia``.
    """
    delta = _check_delta(delta)
    n = flat.n
    F = delta * transition.derivatives[0]
    dF = delta * transition.derivatives[1]
    u = flat.a[0] * F
    if inertia:
        if transition.order < 2:
            raise ConfigError("transition", transition.kind, "one with its acceleration (order >= 2)")
        u = u + flat.a[1] * delta * transition.derivatives[2]
    shape = flat.angles(np.eye(n)[0])  # q of the static state with F = 1
    return MovePlan(transition.t, F, np.outer(F, shape), np.outer(dF, shape), u, transition.duration, delta, profile)


def shaped(shaper: Shaper, t, duration: float, ramp_fraction: float = 0.25) -> Transition:
    """The trapezoid transition shaped by ``shaper``, ending at ``duration`` [s] (module text)."""
    base = duration - shaper.duration
    if not base > 0.0:
        raise ConfigError("time", duration, f"a move time > {shaper.duration:.3g} s, the {shaper.name} "
                                            f"shaper's own duration")
    t = np.asarray(t, dtype=float)
    derivs = shaper.apply(lambda s: trapezoid_transition(s, base, ramp_fraction).derivatives, t)
    return Transition(t, derivs, float(duration), f"trapezoid shaped by {shaper.name}")


def design_mode(model: LinearModel, mode: str = "clamped") -> tuple[float, float]:
    """The first vibration mode of ``model``: undamped frequency [rad/s] and damping ratio [-].

    ``"clamped"``: the root coordinate ``q[0]`` held (deleted); ``"free"``: the lowest oscillatory
    pole pair of the whole model.  Damping from ``model.C`` (0 when it is zero).
    """
    if mode not in MODES:
        raise ConfigError("shaper mode", mode, f"one of {', '.join(MODES)}")
    M, C, K = (np.asarray(x, dtype=float) for x in (model.M, model.C, model.K))
    if mode == "clamped":
        M, C, K = M[1:, 1:], C[1:, 1:], K[1:, 1:]
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    poles = np.linalg.eigvals(A)
    osc = poles[poles.imag > 1e-9 * np.max(np.abs(poles))]
    if osc.size == 0:
        raise ConfigError("design model", "no oscillatory mode", "a model with a vibration mode to shape")
    p = osc[np.argmin(np.abs(osc))]
    omega = float(abs(p))
    return omega, float(-p.real / omega)
