"""Loop analysis of a sampled controller on a linear plant: poles, margins, gain window.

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

The loop's evaluation is :mod:`flexarm.analysis.loop_response`; its Nyquist count is
:mod:`flexarm.analysis.nyquist`, the static offset under a load :mod:`flexarm.analysis.load_offset`.
This module only computes; :mod:`flexarm.plots` draws (``bode_plot``).
"""

from __future__ import annotations

import logging
import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ..controllers.design import SampledPlant, closed_loop_matrix, sample_plant
from ..errors import ConfigError
from ..linear import LinearModel
from .loop_response import SampledLoop, frequency_grid

__all__ = ["LoopAnalysis", "loop_analysis", "gain_window"]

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



def _crossings(resp: SampledLoop, w: np.ndarray, L: np.ndarray):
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
    resp = SampledLoop(plant, controller)
    w = frequency_grid(plant, points)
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
