"""Loop analysis of a sampled controller on a linear plant: poles, margins, gain window, Bode.

The plant (any :class:`~flexarm.linear.LinearModel` whose ``C_out`` rows 0..2 are the three tilt
angles [rad]) is discretised exactly (zero-order hold) at the controller's period and closed with
the controller's unlimited linear form.  The loop is broken at the plant input:
``L(z) = -K(z) G(z)`` with ``G`` from ``u`` [N m] to the angles and ``K`` the controller from the
angle deviations to ``u``; the loop is stable when every closed-loop ``|z| < 1``.

Margins follow python-control's definitions (the gain margin closest to 1 in ``|log GM|``, the
phase margin smallest in magnitude) but are computed on a dense logarithmic frequency grid up
to the Nyquist frequency, with extra points at the plant's lightly damped resonances, and each
crossing refined by root finding on the exact response.  With ``cross_check=True`` python-control's
own ``stability_margins`` is run beside it for the record (it has been seen to miss crossings of
lightly damped sampled loops) and on our frequency data (which checks our crossings); it costs
seconds per loop, so the tests run it and the designs do not.  The *gain window* ``[low, high]`` is the range of actuator-gain
multipliers ``g`` (plant input scaled by ``g``) around ``g = 1`` over which the loop stays
stable, found from the closed-loop poles directly (not from the margins).

The Nyquist contour (:func:`nyquist_response`) is the unit circle, indented outside around the
loop's poles on it (the controllers' integrators), so that those count as stable; its clockwise
encirclements ``N`` of -1, the loop's poles outside the unit circle ``P`` and the closed-loop poles
outside ``Z`` satisfy ``Z = N + P`` (python-control's convention).

This module only computes; :mod:`flexarm.plots` draws (``bode_plot``, ``nyquist_plot``).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ..controllers.design import SampledPlant, closed_loop_matrix, sample_plant
from ..errors import ConfigError
from ..linear import LinearModel

__all__ = ["LoopAnalysis", "NyquistResponse", "loop_analysis", "loop_response", "nyquist_response", "gain_window",
           "load_offset"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class LoopAnalysis:
    """The sampled loop's poles, margins and frequency response.

    Attributes
    ----------
    dt : float
        Sample period [s].
    poles_z : numpy.ndarray
        Discrete closed-loop poles.
    poles : numpy.ndarray
        Their continuous equivalents ``log(z)/dt`` [rad/s].
    stable : bool
        Every ``|z| < 1``.
    max_real_pole : float
        ``max log|z| / dt`` [1/s]; < 0 when stable.
    omega : numpy.ndarray
        Frequency grid [rad/s] up to the Nyquist frequency ``pi/dt``.
    loop : numpy.ndarray
        ``L(exp(j omega dt))`` on the grid (complex).
    gain_margin : float
        Gain factor at the phase crossover whose ``|log GM|`` is smallest [-] (inf if none).
    gain_margin_db : float
        ``20 log10(gain_margin)`` [dB].
    phase_margin_deg : float
        Smallest-magnitude phase margin [deg] (inf if no gain crossover).
    phase_crossover : float
        Frequency of ``gain_margin`` [rad/s] (nan if none).
    gain_crossover : float
        Frequency of ``phase_margin_deg`` [rad/s] (nan if none).
    stability_margin : float
        ``min |1 + L|`` on the grid [-].
    gain_window : tuple of float
        ``(low, high)`` actuator-gain multipliers bounding stability around 1; ``(nan, nan)``
        when unstable at 1; ``0`` / ``inf`` when stable to the end of the scan.
    all_gain_margins, all_phase_margins_deg : numpy.ndarray
        Every crossing found.
    python_control : dict
        With ``cross_check``: ``gain_margin_db``, ``phase_margin_deg`` from
        ``control.stability_margins`` with its default method, ``..._frd`` with ``method="frd"``
        and ``..._grid`` on our frequency data (nan on failure); else empty.
    """

    dt: float
    poles_z: np.ndarray
    poles: np.ndarray
    stable: bool
    max_real_pole: float
    omega: np.ndarray
    loop: np.ndarray
    gain_margin: float
    gain_margin_db: float
    phase_margin_deg: float
    phase_crossover: float
    gain_crossover: float
    stability_margin: float
    gain_window: tuple[float, float]
    all_gain_margins: np.ndarray = field(default_factory=lambda: np.zeros(0))
    all_phase_margins_deg: np.ndarray = field(default_factory=lambda: np.zeros(0))
    python_control: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """JSON-ready summary (poles as ``[re, im]`` of ``log(z)/dt`` [rad/s])."""
        return {
            "stable": bool(self.stable),
            "poles": [[float(p.real), float(p.imag)] for p in self.poles],
            "max_real_pole": self.max_real_pole,
            "phase_margin_deg": self.phase_margin_deg,
            "gain_margin_db": self.gain_margin_db,
            "phase_crossover": self.phase_crossover,
            "gain_crossover": self.gain_crossover,
            "stability_margin": self.stability_margin,
            "gain_window": list(self.gain_window),
            "python_control": dict(self.python_control),
        }


# ----------------------------------------------------------------------------- response


def _modal_form(A: np.ndarray, left: np.ndarray, right: np.ndarray, cond_limit: float):
    """``(lam, left V, V^-1 right)`` of ``A = V diag(lam) V^-1`` (so that ``left (zI - A)^-1 right`` is a
    sum over the modes), or None when ``V`` is worse conditioned than ``cond_limit``."""
    lam, V = np.linalg.eig(A)
    if not np.linalg.cond(V) < cond_limit:
        return None
    return lam, left @ V, np.linalg.solve(V, right)


def _modal_response(form, z: np.ndarray) -> np.ndarray:
    lam, x, y = form
    return (x[None, :] / (z[:, None] - lam[None, :])) @ y


class _Response:
    """Evaluate ``L(z) = -K(z) G(z)`` at any frequency, plant and controller in modal form for speed
    (each where its eigenvectors are well conditioned; else by a linear solve per frequency)."""

    def __init__(self, plant: SampledPlant, controller):
        m = controller.discrete_matrices()
        self.dt = plant.dt
        self.Ak = m.Ac + np.outer(m.Bu, m.Cc)
        self.Bk = m.By + np.outer(m.Bu, m.Dy)
        self.Ck, self.Dk = m.Cc, m.Dy
        # G(z) = Cy (zI - Phi)^-1 Gam per output: x = V^-1 Gam per mode, y = (Cy V)^T
        form = _modal_form(plant.Phi, plant.Cy, plant.Gam, 1e8)
        self.plant_form = None if form is None else (form[0], form[2], form[1].T)
        self.controller_form = _modal_form(self.Ak, self.Ck, self.Bk, 1e6)
        self.plant = plant

    def __call__(self, omega) -> np.ndarray:
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        return self.at(np.exp(1j * w * self.dt))

    def at(self, z) -> np.ndarray:
        """``L(z)`` at any points ``z`` of the complex plane (not poles)."""
        z = np.atleast_1d(np.asarray(z, dtype=complex))
        if self.plant_form is not None:
            G = _modal_response(self.plant_form, z)  # (N, 3)
        else:
            n = self.plant.Phi.shape[0]
            Zs = z[:, None, None] * np.eye(n)[None] - self.plant.Phi[None]
            G = np.einsum("ij,kj->ki", self.plant.Cy, np.linalg.solve(Zs, np.broadcast_to(self.plant.Gam, (len(z), n))[..., None])[..., 0])
        if self.controller_form is not None:
            K = _modal_response(self.controller_form, z) + self.Dk[None, :]
        else:
            nk = self.Ak.shape[0]
            Zk = z[:, None, None] * np.eye(nk)[None] - self.Ak[None]
            X = np.linalg.solve(Zk, np.broadcast_to(self.Bk, (len(z),) + self.Bk.shape))  # (N, nk, 3)
            K = np.einsum("j,kji->ki", self.Ck, X) + self.Dk[None, :]
        return -(K * G).sum(-1)


def _grid(plant: SampledPlant, points: int) -> np.ndarray:
    nyq = math.pi / plant.dt
    w = np.logspace(-3, math.log10(nyq * 0.9999), points)
    # Resolve lightly damped resonances: add points around every plant pole frequency.
    s = np.log(np.linalg.eigvals(plant.Phi).astype(complex)) / plant.dt
    extra = []
    for p in s:
        wn = abs(p.imag)
        if 1e-3 < wn < nyq:
            width = max(abs(p.real), 1e-4 * wn)
            extra.append(wn + width * np.linspace(-20, 20, 81))
    if extra:
        w = np.concatenate([w, np.concatenate(extra)])
    w = np.unique(w[(w > 0) & (w < nyq)])
    return w


def loop_response(model: LinearModel, controller, omega=None, points: int = 20000):
    """``(omega, L)``: the loop broken at the plant input on a grid [rad/s] (default: dense)."""
    plant = sample_plant(model, controller.dt)
    resp = _Response(plant, controller)
    w = _grid(plant, points) if omega is None else np.asarray(omega, dtype=float)
    return w, resp(w)


# ----------------------------------------------------------------------------- margins


def _crossings(resp: _Response, w: np.ndarray, L: np.ndarray):
    mag = np.abs(L) - 1.0
    wgc = []
    for i in np.nonzero(np.sign(mag[:-1]) * np.sign(mag[1:]) < 0)[0]:
        wgc.append(brentq(lambda x: abs(resp(x)[0]) - 1.0, w[i], w[i + 1], xtol=1e-12, rtol=1e-12))
    im = L.imag
    wpc = []
    for i in np.nonzero(np.sign(im[:-1]) * np.sign(im[1:]) < 0)[0]:
        if L.real[i] < 0 or L.real[i + 1] < 0:
            x = brentq(lambda x: resp(x)[0].imag, w[i], w[i + 1], xtol=1e-12, rtol=1e-12)
            if resp(x)[0].real < 0:
                wpc.append(x)
    return np.array(wgc), np.array(wpc)


def _python_control_margins(plant: SampledPlant, controller, omega: np.ndarray, loop: np.ndarray) -> dict:
    """python-control's margins, for the record and as a cross-check.

    ``best`` and ``frd`` are python-control's own methods on its own state-space loop (both have been
    seen to fail on these lightly damped sampled loops); ``*_grid`` is python-control's margin search
    on our frequency data (``control.frd`` of ``loop`` on ``omega``), which checks our crossings.
    """
    import control as ct

    out = {}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            gm, pm, *_ = ct.stability_margins(ct.frd(loop, omega))
        out["gain_margin_db_grid"] = float(20 * math.log10(gm)) if 0 < gm < math.inf else math.inf
        out["phase_margin_deg_grid"] = float(pm)
    except Exception as exc:  # noqa: BLE001 - record, never fail the analysis on the cross-check
        log.warning("python-control margins on the frequency grid failed: %s", exc)
        out["gain_margin_db_grid"] = out["phase_margin_deg_grid"] = math.nan
    try:
        G = ct.ss(plant.Phi, plant.Gam[:, None], plant.Cy, np.zeros((3, 1)), plant.dt)
        Lsys = -(controller.linear_system() * G)
    except Exception as exc:  # noqa: BLE001 - record, never fail the analysis on the cross-check
        log.warning("python-control loop construction failed: %s", exc)
        Lsys = None
    for method, suffix in (("best", ""), ("frd", "_frd")):
        gm_db = pm = math.nan
        if Lsys is not None:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    gm, pm, *_ = ct.stability_margins(Lsys, method=method)
                gm_db = 20 * math.log10(gm) if 0 < gm < math.inf else (math.inf if gm == math.inf else math.nan)
            except Exception as exc:  # noqa: BLE001
                log.warning("python-control stability_margins(%s) failed: %s", method, exc)
        out[f"gain_margin_db{suffix}"] = float(gm_db)
        out[f"phase_margin_deg{suffix}"] = float(pm)
    return out


def _stable_at(plant: SampledPlant, ctrl_m, gain: float) -> bool:
    return bool(np.max(np.abs(np.linalg.eigvals(closed_loop_matrix(plant, ctrl_m, gain)))) < 1.0)


def gain_window(plant: SampledPlant, controller, low: float = 1e-3, high: float = 1e3,
                points: int = 121) -> tuple[float, float]:
    """Actuator-gain multipliers ``(low, high)`` bounding closed-loop stability around ``g = 1``.

    Scans ``g`` logarithmically in ``[low, high]``, then bisects each edge (40 steps).
    ``(nan, nan)`` when the loop is unstable at ``g = 1``; ``0`` or ``inf`` when it stays stable
    to the end of the scan.
    """
    m = controller.discrete_matrices()
    if not _stable_at(plant, m, 1.0):
        return (math.nan, math.nan)
    gains = np.logspace(math.log10(low), math.log10(high), points)
    below, above = gains[gains < 1.0][::-1], gains[gains > 1.0]

    def edge(seq) -> float | None:
        prev = 1.0
        for g in seq:
            if not _stable_at(plant, m, g):
                a, b = prev, g  # stable at a, unstable at b
                for _ in range(40):
                    mid = math.sqrt(a * b)
                    if _stable_at(plant, m, mid):
                        a = mid
                    else:
                        b = mid
                return math.sqrt(a * b)
            prev = g
        return None

    lo, hi = edge(below), edge(above)
    return (0.0 if lo is None else lo, math.inf if hi is None else hi)


def load_offset(model: LinearModel, controller, generalised_force=None) -> np.ndarray:
    """Static tilt deviations [rad] (3,) per unit of a constant *unmodelled* load.

    The sampled closed loop (unlimited command, actuator gain 1) with a constant load added to the
    plant only (the controller is not told): ``x = (I - A_cl)^-1 B_d``.  The load is a torque at the
    root [N m] (default: the model's input column), or a force [N] whose generalised-force vector in
    the model's coordinates is ``generalised_force`` (e.g. :attr:`flexarm.plant.LinearisedArm.B_force` of
    a test arm built with ``force_position`` at the tip).  Zero (to rounding) at the root for a
    design with integral action or an input extended state (ADRC, PID with ``ki > 0``, LQG with
    ``sigma_d > 0``); a load elsewhere bends the beam, so the angles move even when the controller
    holds its own target (the flat ADRC holds ``F``).  NaN when the loop is unstable.

    Parameters
    ----------
    model : LinearModel
        The plant (``C_out`` rows 0..2 the tilt angles, input the root torque [N m]).
    controller
        A flexarm controller (``dt``, ``discrete_matrices()``).
    generalised_force : array_like, optional
        ``(n,)`` generalised force of a unit load [N -> model coordinates]; default: the input.
    """
    plant = sample_plant(model, controller.dt)
    Acl = closed_loop_matrix(plant, controller.discrete_matrices())
    if np.max(np.abs(np.linalg.eigvals(Acl))) >= 1.0:
        return np.full(3, np.nan)
    if generalised_force is None:
        gam_d = plant.Gam
    else:
        b = np.asarray(generalised_force, dtype=float).reshape(model.n)
        gam_d = sample_plant(dataclasses.replace(model, B=b), controller.dt).Gam
    n = plant.Phi.shape[0]
    Bd = np.concatenate([gam_d, np.zeros(Acl.shape[0] - n)])
    x = np.linalg.solve(np.eye(Acl.shape[0]) - Acl, Bd)
    return plant.Cy[:3] @ x[:n]


def loop_analysis(model: LinearModel, controller, points: int = 20000, cross_check: bool = False) -> LoopAnalysis:
    """Closed-loop poles, stability, margins and gain window of ``controller`` on ``model``.

    Parameters
    ----------
    model : LinearModel
        The plant; ``C_out`` rows 0..2 must be the tilt angles [rad] (deviations).
    controller
        A flexarm controller (``dt``, ``discrete_matrices()``, ``linear_system()``).
    points : int
        Logarithmic grid points (resonance points are added) [-].
    cross_check : bool
        Also run python-control's margin searches (:attr:`LoopAnalysis.python_control`; seconds).
    """
    if points < 100:
        raise ConfigError("points", points, "a frequency grid of >= 100 points")
    plant = sample_plant(model, controller.dt)
    m = controller.discrete_matrices()
    z = np.linalg.eigvals(closed_loop_matrix(plant, m))
    s = np.log(z.astype(complex)) / plant.dt
    max_real = float(np.max(np.log(np.abs(z))) / plant.dt)
    resp = _Response(plant, controller)
    w = _grid(plant, points)
    L = resp(w)
    wgc, wpc = _crossings(resp, w, L)
    with np.errstate(divide="ignore"):
        gms = 1.0 / np.abs(resp(wpc)) if wpc.size else np.zeros(0)
    pms = (np.remainder(np.angle(resp(wgc), deg=True), 360.0) - 180.0) if wgc.size else np.zeros(0)
    if gms.size:
        i = int(np.argmin(np.abs(np.log(gms))))
        gm, w_pc = float(gms[i]), float(wpc[i])
    else:
        gm, w_pc = math.inf, math.nan
    if pms.size:
        j = int(np.argmin(np.abs(pms)))
        pm, w_gc = float(pms[j]), float(wgc[j])
    else:
        pm, w_gc = math.inf, math.nan
    gm_db = 20 * math.log10(gm) if 0 < gm < math.inf else (math.inf if gm == math.inf else -math.inf)
    order = np.argsort(-s.real)
    return LoopAnalysis(
        dt=plant.dt, poles_z=z[order], poles=s[order], stable=bool(np.max(np.abs(z)) < 1.0),
        max_real_pole=max_real, omega=w, loop=L, gain_margin=gm, gain_margin_db=gm_db,
        phase_margin_deg=pm, phase_crossover=w_pc, gain_crossover=w_gc,
        stability_margin=float(np.min(np.abs(1.0 + L))), gain_window=gain_window(plant, controller),
        all_gain_margins=gms, all_phase_margins_deg=pms,
        python_control=_python_control_margins(plant, controller, w, L) if cross_check else {})


# ----------------------------------------------------------------------------- Nyquist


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
    base = _grid(plant, points)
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
    resp = _Response(plant, controller)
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
