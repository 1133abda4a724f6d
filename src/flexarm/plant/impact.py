"""The impact: a short half-sine force normal to the beam (paper Sec. 6.2).

``F(t) = F_peak sin(pi (t - t0) / T)`` for ``t0 <= t <= t0 + T``, zero elsewhere, acting along the
upward normal of the sagged beam at arc length ``position`` from O'.  Its impulse is
``int F dt = 2 F_peak T / pi``.  The sampled loop applies it as the exact mean force over each
sample (zero-order hold), so the discrete impulse equals the continuous one.

The arm file's ``[impact]`` (:class:`flexarm.arm.ImpactSpec`) describes the pulse relative to the
arm (a fraction of the beam length, a tip swing to size it for); :func:`impact_from_arm` makes the
pulse.  :func:`impact_response` is the open-loop response in closed form (modal superposition, no
simulation), and :func:`size_impact` scales the pulse to a tip swing with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..arm import ArmSpec
from ..errors import ConfigError

__all__ = ["HalfSineImpact", "impact_from_arm", "impact_response", "size_impact"]


@dataclass(frozen=True)
class HalfSineImpact:
    """A half-sine force pulse.

    Attributes
    ----------
    peak_force : float
        [N]; the sign gives the direction along the beam's upward normal.
    duration : float
        Length of the half sine ``T`` [s].
    start : float
        Time of onset ``t0`` [s].
    position : float
        Point of application, arc length from O' [m].
    """

    peak_force: float
    duration: float
    start: float
    position: float

    def __post_init__(self):
        if not np.isfinite(self.peak_force):
            raise ConfigError("impact.peak_force", self.peak_force, "a finite force [N]")
        if not self.duration > 0.0:
            raise ConfigError("impact.duration", self.duration, "a duration > 0 s")
        if not self.start >= 0.0:
            raise ConfigError("impact.start", self.start, "a time >= 0 s")
        if not self.position > 0.0:
            raise ConfigError("impact.position", self.position, "an arc length > 0 m")

    @property
    def impulse(self) -> float:
        """``int F dt = 2 F_peak T / pi`` [N s]."""
        return 2.0 * self.peak_force * self.duration / np.pi

    def force(self, t) -> np.ndarray:
        """Force at the times ``t`` [s] [N]."""
        t = np.asarray(t, dtype=float)
        tau = (t - self.start) / self.duration
        return np.where((tau >= 0.0) & (tau <= 1.0), self.peak_force * np.sin(np.pi * np.clip(tau, 0.0, 1.0)), 0.0)

    def _primitive(self, t: np.ndarray) -> np.ndarray:
        tau = np.clip((np.asarray(t, dtype=float) - self.start) / self.duration, 0.0, 1.0)
        return self.peak_force * self.duration / np.pi * (1.0 - np.cos(np.pi * tau))

    def sample_means(self, dt: float, n_samples: int) -> np.ndarray:
        """Mean force over each sample ``[k dt, (k+1) dt)`` for ``k = 0..n_samples-1`` [N].

        Only the samples about the pulse are evaluated: before and after it the primitive is
        constant, so the others are exactly 0 (the same numbers as evaluating every sample)."""
        out = np.zeros(n_samples)
        k0 = min(max(int(np.floor(self.start / dt)) - 1, 0), n_samples)
        k1 = min(int(np.ceil((self.start + self.duration) / dt)) + 1, n_samples)
        if k1 > k0:
            edges = np.arange(k0, k1 + 1) * dt
            out[k0:k1] = np.diff(self._primitive(edges)) / dt
        return out

    def scaled(self, peak_force: float) -> "HalfSineImpact":
        """The same pulse with another peak force [N]."""
        return HalfSineImpact(float(peak_force), self.duration, self.start, self.position)


def impact_from_arm(arm: ArmSpec, peak_force: float | None = None, start: float = 0.0) -> HalfSineImpact:
    """The arm file's impact (``[impact]``) starting at ``start`` [s]; ``peak_force`` [N] overrides the file's.

    A file without ``peak_force`` gives a unit pulse (1 N) that :func:`size_impact` scales to the
    file's ``tip_swing_deg``.
    """
    imp = arm.impact
    force = peak_force if peak_force is not None else (imp.peak_force if imp.peak_force is not None else 1.0)
    return HalfSineImpact(float(force), imp.duration, start, imp.position_fraction * arm.beam.length)


def impact_response(test_arm, impact: HalfSineImpact, t: np.ndarray, outputs=(2,)) -> np.ndarray:
    """Open-loop response to the impact (``u = 0``) by modal superposition, in closed form.

    For each eigenvalue ``lam`` of the continuous plant, with ``w = pi / T`` and ``t' = t - t0``:

    - during the pulse: ``z(t') = b F (w e^{lam t'} - lam sin(w t') - w cos(w t')) / (lam^2 + w^2)``,
    - after it: ``z(t') = e^{lam (t' - T)} z(T)``, ``z(T) = b F w (1 + e^{lam T}) / (lam^2 + w^2)``.

    This is independent of the sampled loop (no zero-order hold), which is why the tests use it.
    After the pulse, times on a uniform grid (``numpy.arange``, to round-off) are evaluated in
    blocks: ``e^{lam (a_m + j h)} = e^{lam a_m} e^{lam j h}`` with ``a_m`` the first time of block
    ``m``, both factors evaluated directly (no recurrence, so no error builds up), which turns the
    sum over the modes into one matrix product and needs about ``2 sqrt(n)`` exponentials per
    eigenvalue instead of ``n``; other times are evaluated one by one.  The two agree to round-off.

    Parameters
    ----------
    test_arm : flexarm.plant.LinearisedArm
    impact : HalfSineImpact
    t : numpy.ndarray
        Times [s].
    outputs : sequence of int
        Rows of ``test_arm.linear.C_out`` (default 2: the tip-angle deviation [rad]).

    Returns
    -------
    numpy.ndarray
        ``(len(outputs), len(t))``.
    """
    A, B, C = test_arm.state_space()
    lam, V = np.linalg.eig(A)
    b = np.linalg.solve(V, B[:, 1]) * impact.peak_force
    C = C[list(outputs)] @ V
    w = np.pi / impact.duration
    T = impact.duration
    tt = np.asarray(t, dtype=float) - impact.start
    den = lam**2 + w**2
    zT = b * w * (1.0 + np.exp(lam * T)) / den
    out = np.zeros((len(outputs), len(tt)))
    during = (tt >= 0.0) & (tt <= T)
    after = tt > T
    if np.any(during):
        td = tt[during][None, :]
        z = (b / den)[:, None] * (w * np.exp(lam[:, None] * td) - lam[:, None] * np.sin(w * td) - w * np.cos(w * td))
        out[:, during] = np.real(C @ z)
    if np.any(after):
        out[:, after] = _exponential_sum(C * zT[None, :], lam, tt[after] - T)
    return out


def _exponential_sum(g: np.ndarray, lam: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``Re sum_i g[:, i] e^{lam_i t}`` at the times ``t`` [s]: ``(len(g), len(t))``.

    On a uniform grid (to round-off) by blocks of ``N`` samples, one matrix product (see
    :func:`impact_response`); otherwise one exponential per eigenvalue and time, ``chunk`` times
    at once (bounded memory)."""
    n = len(t)
    chunk = 4096
    if n >= 64:
        h = (t[-1] - t[0]) / (n - 1)
        grid = t[0] + h * np.arange(n)
        if h > 0.0 and np.max(np.abs(t - grid)) <= 16.0 * np.finfo(float).eps * max(abs(t[0]), abs(t[-1])):
            N = int(np.ceil(np.sqrt(n)))
            M = -(-n // N)
            base = np.exp(lam[:, None] * (h * np.arange(N))[None, :])       # (modes, N)
            anchor = np.exp(t[::N][:, None] * lam[None, :])                 # (M, modes)
            P = (anchor[None, :, :] * g[:, None, :]).reshape(len(g) * M, len(lam))
            out = P.real @ base.real - P.imag @ base.imag                   # Re(P base)
            return out.reshape(len(g), M * N)[:, :n]
    out = np.empty((len(g), n))
    for k in range(0, n, chunk):
        tk = t[k:k + chunk]
        out[:, k:k + chunk] = np.real(g @ np.exp(lam[:, None] * tk[None, :]))
    return out


def size_impact(test_arm, impact: HalfSineImpact, tip_swing: float, window: float = 3.0) -> HalfSineImpact:
    """Scale ``impact`` so that the peak tip-angle deviation is ``tip_swing`` [rad] (linear plant).

    The peak is taken over ``window`` [s] after the onset (sampled at 1 ms), by
    :func:`impact_response` on ``test_arm`` (normally the motor-locked arm).
    """
    if not tip_swing > 0.0:
        raise ConfigError("tip_swing", tip_swing, "an angle > 0 rad")
    t = impact.start + np.arange(0.0, window, 1e-3)
    unit = impact.scaled(1.0)
    peak = float(np.max(np.abs(impact_response(test_arm, unit, t)[0])))
    return impact.scaled(tip_swing / peak)
