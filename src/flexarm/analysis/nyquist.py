"""The Nyquist count of a sampled loop: encirclements of -1 on an indented unit circle.

The loop ``L = -K G`` is broken at the plant input (:mod:`flexarm.analysis.loop_response`).  The
Nyquist contour (:func:`nyquist_response`) is the unit circle, indented outside around the loop's
poles on it (the controllers' integrators), so that those count as stable; its clockwise
encirclements ``N`` of -1, the loop's poles outside the unit circle ``P`` and the closed-loop poles
outside ``Z`` satisfy ``Z = N + P`` (python-control's convention).

This module only computes; :mod:`flexarm.plots` draws (``nyquist_plot``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..controllers.design import SampledPlant, closed_loop_matrix, sample_plant
from ..errors import ConfigError
from ..linear import LinearModel
from .loop_response import SampledLoop, frequency_grid

__all__ = ["NyquistResponse", "nyquist_response"]


@dataclass(frozen=True)
class NyquistResponse:
    """The loop on the Nyquist contour and its encirclements of -1.

    The contour is the unit circle ``z = exp(j omega dt)`` traversed from ``omega = -pi/dt`` to
    ``pi/dt``, with a half circle of radius ``indent_radius`` outside around each pole of the loop on
    the unit circle.  Only the upper half (``omega >= 0``) is held; the lower half is its mirror
    image (``L(conj z) = conj L(z)``).

    Attributes
    ----------
    dt : float
        Sample period [s].
    contour : numpy.ndarray
        The upper half of the contour, in order (complex ``z``), from ``z = 1`` (or its indentation)
        to ``z = -1``.
    omega : numpy.ndarray
        ``angle(contour) / dt`` [rad/s] (on an indentation, the angle of its point).
    loop : numpy.ndarray
        ``L`` on ``contour`` (complex).
    encirclements : int
        ``N``: clockwise encirclements of -1 by ``L`` over the whole contour.
    open_loop_unstable : int
        ``P``: poles of the loop (plant and controller) outside the unit circle.
    closed_loop_unstable : int
        ``Z``: closed-loop poles outside the unit circle (from the closed-loop matrix).
    indented : tuple of complex
        The loop's poles on the unit circle (upper half), each passed outside.
    indent_radius : float
        Radius of the indentations [-] (in the z plane; smaller than the distance to any other pole).
    """

    dt: float
    contour: np.ndarray
    omega: np.ndarray
    loop: np.ndarray
    encirclements: int
    open_loop_unstable: int
    closed_loop_unstable: int
    indented: tuple = ()
    indent_radius: float = 1e-4

    @property
    def consistent(self) -> bool:
        """``Z = N + P``: the count agrees with the closed-loop poles."""
        return self.closed_loop_unstable == self.encirclements + self.open_loop_unstable


def _path_pieces(on_circle: list[float], eps: float, plant: SampledPlant, points: int):
    """The upper half contour as pieces ``(kind, parameters)``: ``("circle", omega)`` or
    ``("arc", (centre, phi))``, in order from z = 1 to z = -1."""
    nyq = math.pi / plant.dt
    base = frequency_grid(plant, points)
    pieces = []
    start = 0.0
    for theta in sorted(on_circle):  # angles of the poles on the circle, in [0, pi]
        centre = complex(math.cos(theta), math.sin(theta))
        gap = eps / plant.dt
        if theta > 1e-12:
            w = base[(base > start / plant.dt) & (base < theta / plant.dt - gap)]
            pieces.append(("circle", np.concatenate([[start / plant.dt], w, [theta / plant.dt - gap]])))
            lo = theta - math.pi / 2
        else:
            lo = 0.0
        hi = theta + math.pi / 2 if theta < math.pi - 1e-12 else math.pi
        pieces.append(("arc", (centre, np.linspace(lo, hi, 201))))
        start = theta + eps
    if start < math.pi:
        w = base[(base > start / plant.dt) & (base < nyq)]
        pieces.append(("circle", np.concatenate([[start / plant.dt], w, [nyq]])))
    return pieces


def _refined(fun, s: np.ndarray, max_step: float = 0.15, rounds: int = 30):
    """``(s, 1 + L)`` with points inserted until the angle of ``1 + L`` moves by less than
    ``max_step`` [rad] between neighbours (the count must not skip a turn)."""
    s = np.asarray(s, dtype=float)
    v = 1.0 + fun(s)
    for _ in range(rounds):
        step = np.abs(np.angle(v[1:] / v[:-1]))
        bad = np.nonzero(step > max_step)[0]
        if not bad.size:
            break
        mid = 0.5 * (s[bad] + s[bad + 1])
        s = np.concatenate([s, mid])
        v = np.concatenate([v, 1.0 + fun(mid)])
        order = np.argsort(s)
        s, v = s[order], v[order]
    return s, v


def nyquist_response(model: LinearModel, controller, points: int = 4000,
                     indent_radius: float = 1e-4, on_circle_tol: float = 1e-6) -> NyquistResponse:
    """The loop ``L = -K G`` (broken at the plant input) on the Nyquist contour, and ``N``, ``P``, ``Z``.

    Parameters
    ----------
    model : LinearModel
        The plant; ``C_out`` rows 0..2 the tilt angles [rad].
    controller
        A flexarm controller (``dt``, ``discrete_matrices()``).
    points : int
        Logarithmic grid points of the unit circle's upper half before refinement [-] (>= 100).
    indent_radius : float
        Largest radius of the half circles around the poles on the unit circle [-], in (0, 0.01]; each
        is made smaller than a tenth of its distance to any other pole of the loop or of the closed loop.
    on_circle_tol : float
        A pole with ``| |z| - 1 | <`` this is on the unit circle [-].
    """
    if points < 100:
        raise ConfigError("points", points, "a frequency grid of >= 100 points")
    if not 0.0 < indent_radius <= 0.01:
        raise ConfigError("indent_radius", indent_radius, "a radius in (0, 0.01]")
    plant = sample_plant(model, controller.dt)
    resp = SampledLoop(plant, controller)
    m = controller.discrete_matrices()
    open_poles = np.concatenate([np.linalg.eigvals(plant.Phi), np.linalg.eigvals(resp.Ak)])
    radius = np.abs(open_poles)
    P = int(np.sum(radius > 1.0 + on_circle_tol))
    circle = open_poles[np.abs(radius - 1.0) <= on_circle_tol]
    thetas = sorted({round(float(abs(np.angle(p))), 9) for p in circle})
    closed = np.linalg.eigvals(closed_loop_matrix(plant, m))
    Z = int(np.sum(np.abs(closed) > 1.0))
    # an indentation must pass no other pole of the loop nor any closed-loop pole
    eps = indent_radius
    for theta in thetas:
        centre = complex(math.cos(theta), math.sin(theta))
        near = np.abs(np.concatenate([closed, open_poles]) - centre)
        near = near[near > on_circle_tol]
        if near.size:
            eps = min(eps, 0.1 * float(np.min(near)))
    contour, values = [], []
    for kind, par in _path_pieces(thetas, eps, plant, points):
        if kind == "circle":
            s, v = _refined(resp, par)
            contour.append(np.exp(1j * s * plant.dt))
        else:
            centre, phi = par
            s, v = _refined(lambda f, c=centre: resp.at(c + eps * np.exp(1j * f)), phi)
            contour.append(centre + eps * np.exp(1j * s))
        values.append(v)
    z = np.concatenate(contour)
    w = np.concatenate(values)
    # counter-clockwise turns of 1 + L over the upper half; the lower half (the mirror image run
    # backwards) turns as much again; both ends of the half lie on the real axis
    turns = 2.0 * float(np.sum(np.angle(w[1:] / w[:-1]))) / (2.0 * math.pi)
    N = -int(round(turns))
    return NyquistResponse(dt=plant.dt, contour=z, omega=np.angle(z) / plant.dt, loop=w - 1.0, encirclements=N,
                           open_loop_unstable=P, closed_loop_unstable=Z,
                           indented=tuple(complex(math.cos(t), math.sin(t)) for t in thetas),
                           indent_radius=eps)
