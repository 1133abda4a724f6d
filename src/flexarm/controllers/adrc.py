"""Grey-box linear ADRC on the flat output, of chain order 2 (the paper's), 4 or 6 (docs/theory.md Sec. 6).

Reduced model of order ``n`` (``b0 = 1/a_n``, known terms ``m_k = a_k/a_n``, k even < n)::

    F^(n) = -sum_k m_k F^(k) + b0 u + f

``n = 2`` is the paper's ``F'' = -(a0/a2) F + b0 u + f``; ``n = 4`` keeps the unstable pair *and*
the first flexible mode of the flat model in the known part (``F'''' = -(a0/a4) F - (a2/a4) F'' +
u/a4 + f``); ``n = 6`` is the whole flat model (``f`` = model error only).

Control law (poles of the nominal loop at ``-wc``, ``n`` times; ``r = 0``: F is measured from
``theta_ref``)::

    u = [-sum_{k<n} kc_k z_{k+1} - z_{n+1} + sum_k m_k z_{k+1}] / b0,   s^n + sum kc_k s^k = (s + wc)^n

which for ``n = 2`` is ``u = [wc^2 (r - z1) - 2 wc z2 - z3 + m z1] / b0``.  In the observer the term
on ``F`` is driven by the measured ``F`` (``known="measured"``, the paper's) or by its estimate
``z1`` (``known="estimated"``); the terms on ``F''``, ``F''''`` (not measured) always by the
estimates (they are part of the observer's state matrix, see :mod:`.eso`).

One sample of :meth:`ADRC.step` (order of operations):

1. ``y = angles - theta_ref``, ``F = c^T y``;
2. correct the prediction: ``zhat = xbar + L (F - xbar1)`` (current observer);
3. ``u_raw = Kz . zhat``; ``u = clip(u_raw, +-u_limit)``;
4. predict the next sample with the *applied* ``u``: ``xbar = Phi zhat + Gam (b0 u - p F)``
   (``p = m0`` with ``known="measured"``, else 0);
5. return ``u``.

So the controller state is the prediction ``x_c = xbar`` and the split form is
``Cc = Kz (I - L C)``, ``Dy = (Kz . L) c^T``, ``Ac = Phi (I - L C)``,
``By = (Phi L - p Gam) c^T``, ``Bu = b0 Gam``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..flatness import FlatOutput
from .base import DiscreteController, DiscreteMatrices, check_common
from .eso import ESO_ORDERS, ExtendedStateObserver, continuous_eso, design_eso

__all__ = ["ADRC", "ADRCGains", "ADRCOptions", "design_adrc", "PAPER_ADRC", "KNOWN_TERMS", "reduced_model_terms",
           "reduced_damping",
           "flexible_pole_set"]

log = logging.getLogger(__name__)

#: Where the observer's known term on ``F`` takes ``F`` from.
KNOWN_TERMS = ("measured", "estimated")


def _pole_array(name: str, poles, count: int, what: str):
    """``poles`` as a read-only complex array of ``count`` finite poles closed under conjugation (None: None)."""
    if poles is None:
        return None
    p = np.array(poles, dtype=complex)
    if p.shape != (count,) or not np.all(np.isfinite(p)) or not np.allclose(np.sort_complex(p),
                                                                             np.sort_complex(np.conj(p))):
        raise ConfigError(name, poles, f"{count} finite {what} poles closed under conjugation [rad/s]")
    p.setflags(write=False)
    return p


@dataclass(frozen=True, eq=False)
class ADRCOptions:
    """The ADRC's structure besides its bandwidths and period (checked once, here).

    Attributes
    ----------
    order : int
        Chain order of the reduced model: 2 (the paper's, third-order ESO), 4 (fifth-order ESO,
        keeps the first flexible mode in the model) or 6 (the whole flat model).
    known : str
        ``"measured"`` (the paper's) or ``"estimated"``: whether the observer's known term on ``F``
        uses the measured ``F`` or its estimate ``z1``.
    poles : array_like or None
        ``(order,)`` continuous poles [rad/s] of the nominal loop's law instead of ``-omega_c``
        ``order`` times (e.g. :func:`flexible_pole_set`).
    observer_poles : array_like or None
        ``(order+1,)`` continuous observer poles [rad/s] instead of ``-omega_o`` ``order+1`` times.
    flex_zeta : float or None
        Shorthand (order 4, 6): ``poles = flexible_pole_set(flat, order, omega_c, flex_zeta)``: the
        rigid pair at ``-omega_c``, the flexible modes kept at their frequency with damping ratio
        ``flex_zeta`` [-].
    observer_flex_zeta : float or None
        Likewise for the observer: ``flexible_pole_set(flat, order, omega_o, observer_flex_zeta, order+1)``.
    damping : float or None
        Order 2: a known damping term ``m_1`` [1/s] of the reduced model, ``F'' = -m_0 F - m_1 F' +
        b0 u + f`` (the flat output neglects damping; a drive that is mostly damping gives it from
        its linearisation, :func:`reduced_damping`).  The observer carries it as a known term, and
        the law keeps its pole: ``poles = (-omega_c, -m_1)`` unless ``poles`` are given (the law
        does not cancel the drive's own damping, it places the other pole).  None or 0: none.
        Not a gains-file key (not a field of :class:`~flexarm.controllers.specs.FlatADRCSpec`): the
        design sets it from the design model.
    """

    order: int = 2
    known: str = "measured"
    poles: np.ndarray | None = None
    observer_poles: np.ndarray | None = None
    flex_zeta: float | None = None
    observer_flex_zeta: float | None = None
    damping: float | None = None

    def __post_init__(self):
        if isinstance(self.order, bool) or self.order not in ESO_ORDERS:
            raise ConfigError("order", self.order, f"a chain order in {ESO_ORDERS} (2 = the paper's reduced model)")
        if self.known not in KNOWN_TERMS:
            raise ConfigError("known", self.known, f"one of {', '.join(KNOWN_TERMS)}")
        for key, poles in (("flex_zeta", "poles"), ("observer_flex_zeta", "observer_poles")):
            zeta = getattr(self, key)
            if zeta is None:
                continue
            if self.order == 2:
                raise ConfigError("order", self.order, f"4 or 6 with {key} (order 2 has no flexible mode)")
            if not (isinstance(zeta, (int, float)) and np.isfinite(zeta) and 0 < zeta <= 1):
                raise ConfigError(key, zeta, "a damping ratio (zeta) in (0, 1]")
            if getattr(self, poles) is not None:
                raise ConfigError(key, zeta, f"None when {poles} are given")
        if self.damping is not None and self.damping != 0.0:
            if self.order != 2:
                raise ConfigError("damping", self.damping, "None for a chain order other than 2")
            if not (isinstance(self.damping, (int, float)) and np.isfinite(self.damping) and self.damping > 0):
                raise ConfigError("damping", self.damping, "a known damping term > 0 1/s")
        object.__setattr__(self, "poles", _pole_array("poles", self.poles, self.order, "control-law"))
        object.__setattr__(self, "observer_poles",
                           _pole_array("observer_poles", self.observer_poles, self.order + 1, "observer"))


@dataclass(frozen=True)
class ADRCGains:
    """ADRC bandwidths.

    Attributes
    ----------
    omega_o : float
        Observer bandwidth [rad/s].
    omega_c : float
        Controller bandwidth [rad/s].
    """

    omega_o: float
    omega_c: float


#: The paper's gains (Sec. 6.2.4; units not printed, read as rad/s).
PAPER_ADRC = ADRCGains(omega_o=1.1, omega_c=1.32)


def reduced_model_terms(flat: FlatOutput, order: int = 2) -> tuple[float, np.ndarray]:
    """``(b0, m)`` of the order-``n`` reduced model: ``b0 = 1/a_n`` [rad/(N m s^n)] and
    ``m = (m_0, ..., m_{n-1})`` with ``m_k = a_k/a_n`` for even ``k`` and 0 for odd [1/s^(n-k)]."""
    if order not in ESO_ORDERS:
        raise ConfigError("order", order, f"a chain order in {ESO_ORDERS} (2 = the paper's reduced model)")
    a = np.asarray(flat.a, dtype=float)
    if len(a) <= order // 2:
        raise ConfigError("order", order, f"at most {2 * (len(a) - 1)} for this flat output (a = {list(a)})")
    an = a[order // 2]
    if order == 2:
        return flat.b0, np.array([flat.model_term, 0.0])
    m = np.zeros(order)
    m[0::2] = a[: order // 2] / an
    return 1.0 / an, m


class ADRC(DiscreteController):
    """Discrete grey-box ADRC; build it with :func:`design_adrc`.

    Attributes
    ----------
    dt : float
        Sample period [s].
    u_limit : float or None
        Command limit, +- about the holding torque [N m]; None = unlimited.
    theta_ref : numpy.ndarray
        ``(3,)`` target absolute angles [rad].
    c : numpy.ndarray
        Flat-output weights.
    omega_o, omega_c : float
        Bandwidths [rad/s].
    order : int
        Chain order ``n`` of the reduced model (2 = the paper's).
    known : str
        ``"measured"`` or ``"estimated"``: what drives the observer's known term on ``F``.
    b0 : float
        ``1/a_n`` [rad/(N m s^n)].
    model_term : float
        ``m_0 = a0/a_n`` [1/s^n] (``a0/a2`` for order 2).
    model_terms : numpy.ndarray
        ``(n,)`` all known terms ``m_k`` (see :func:`reduced_model_terms`).
    eso : ExtendedStateObserver
    Kz : numpy.ndarray
        ``(n+1,)`` control-law row on ``zhat`` [N m per state unit].
    signals : dict
        Last ``F``, ``z1`` .. ``z{n+1}``, ``u_raw``, ``u``.
    """

    def __init__(self, flat: FlatOutput, eso: ExtendedStateObserver, omega_c: float, dt: float,
                 u_limit: float | None, theta_ref: np.ndarray, known: str = "measured", poles=None):
        self.flat = flat
        self.c = np.asarray(flat.c, dtype=float)
        self.eso = eso
        self.order = eso.order
        self.known = known
        self.dt = dt
        self.u_limit = u_limit
        self.theta_ref = theta_ref
        self.omega_o = eso.omega_o
        self.omega_c = float(omega_c)
        self.b0, self.model_terms = reduced_model_terms(flat, self.order)
        # a known damping term of the order-2 reduced model rides in the observer's known terms
        self.damping = float(-eso.q[1]) if self.order == 2 and eso.q is not None else 0.0
        if self.damping:
            self.model_terms = self.model_terms.copy()
            self.model_terms[1] = self.damping
        self.model_term = float(self.model_terms[0])
        wc, m = self.omega_c, self.model_term
        self.poles = None if poles is None else np.asarray(poles, dtype=complex)
        if self.order == 2 and poles is None and not self.damping:
            self.Kz = np.array([-wc**2 + m, -2.0 * wc, -1.0]) / self.b0
        else:
            roots = np.full(self.order, -wc) if poles is None else self.poles
            kc = np.poly(roots)[::-1][: self.order].real  # kc_0 .. kc_{n-1}
            self.Kz = np.append(-kc + self.model_terms, -1.0) / self.b0
        #: the known term on the measured F in the observer's input (0 when it is estimated)
        self._p = self.model_term if known == "measured" else 0.0
        self.signals: dict[str, float] = {}
        self.reset(theta_ref)

    def _start(self, angles, u: float = 0.0) -> None:
        """Bumpless start from measured absolute angles [rad] with the command ``u`` [N m] in force.

        ``z1 = F``, ``z2 .. zn = 0`` and ``z_{n+1}`` such that the first command equals ``u``
        (``z_{n+1} = (m0 - kc0) F - b0 u``); the observer then converges at ``-wo``.
        """
        F = self.F(angles)
        if self.order == 2 and self.poles is None and not self.damping:
            zf = (self.model_term - self.omega_c**2) * F - self.b0 * float(u)
        else:
            zf = self.b0 * self.Kz[0] * F - self.b0 * float(u)
        self._xbar = np.zeros(self.order + 1)
        self._xbar[0], self._xbar[-1] = F, zf
        self.signals = {"F": F, **{f"z{i + 1}": float(v) for i, v in enumerate(self._xbar)},
                        "u_raw": float(u), "u": float(u)}

    def _update(self, angles) -> float:
        """One sample on trusted readings: absolute angles [rad] -> applied command ``u`` [N m]
        (:meth:`step` guards the readings first)."""
        F = self.F(angles)
        zhat = self.eso.correct(self._xbar, F)
        u_raw = float(self.Kz @ zhat)
        u = self.limit(u_raw)
        self._xbar = self.eso.predict(zhat, self.b0 * u - self._p * F)
        self.signals = {"F": F, **{f"z{i + 1}": float(v) for i, v in enumerate(zhat)}, "u_raw": u_raw, "u": u}
        return u

    @property
    def state(self) -> np.ndarray:
        """The controller state ``x_c`` (the observer's prediction for the next sample)."""
        return self._xbar.copy()

    def discrete_matrices(self) -> DiscreteMatrices:
        """The split form of one sample (see the module text)."""
        ILC = np.eye(self.order + 1) - np.outer(self.eso.L, self.eso.C)
        Phi, Gam, L = self.eso.Phi, self.eso.Gam, self.eso.L
        return DiscreteMatrices(
            Ac=Phi @ ILC,
            By=np.outer(Phi @ L - self._p * Gam, self.c),
            Bu=self.b0 * Gam,
            Cc=self.Kz @ ILC,
            Dy=float(self.Kz @ L) * self.c,
            dt=self.dt,
            states=tuple(f"z{i + 1}_pred" for i in range(self.order + 1)),
        )

    def continuous_system(self):
        """The continuous-time ADRC (ESO poles at ``-wo``) from ``y`` to ``u``.

        For checking the design: on the reduced model of its order its loop has poles at ``-wc``
        (``n`` times) and ``-wo`` (``n + 1`` times).
        """
        import control as ct

        Ao, Lc, G = continuous_eso(self.omega_o, self.order, self.eso.q, self.eso.poles)
        # z' = Ao z + Lc F + G (b0 u - p F),  u = Kz z
        A = Ao + self.b0 * np.outer(G, self.Kz)
        B = np.outer(Lc - self._p * G, self.c)
        return ct.ss(A, B, self.Kz[None, :], np.zeros((1, self.c.shape[0])))


def flexible_pole_set(flat: FlatOutput, order: int, omega: float, zeta: float, count: int | None = None) -> np.ndarray:
    """A pole set that damps the reduced model's flexible modes without moving their frequencies.

    The order-``n`` reduced model ``s^n + m_{n-2} s^(n-2) + ... + m_0`` has one real pole pair
    (the arm tipping over, ``+-p``) and ``n/2 - 1`` flexible pairs ``+-j w_i``.  Returned: the
    rigid part at ``-omega`` (``count - (n - 2)`` times; default ``count = n``) and each flexible
    pair at ``w_i (-zeta +- j sqrt(1 - zeta^2))``, i.e. the same natural frequency with damping
    ratio ``zeta``.  A law or observer that only adds damping needs far less gain than one that
    drags a 12 rad/s mode down to ``-omega`` (and is far less sensitive to the mode being off).

    Parameters
    ----------
    flat : FlatOutput
    order : int
        4 or 6.
    omega : float
        Rigid-part bandwidth [rad/s].
    zeta : float
        Damping ratio of the flexible pairs, in (0, 1].
    count : int, optional
        Number of poles (``n`` for the control law, ``n + 1`` for the observer).
    """
    if order not in (4, 6):
        raise ConfigError("order", order, "4 or 6 (order 2 has no flexible mode)")
    if not (np.isfinite(zeta) and 0 < zeta <= 1):
        raise ConfigError("zeta", zeta, "a damping ratio in (0, 1]")
    if not (np.isfinite(omega) and omega > 0):
        raise ConfigError("omega", omega, "a bandwidth > 0 rad/s")
    _, m = reduced_model_terms(flat, order)
    # s^n + sum m_k s^k in s^2 = lam: lam^(n/2) + m_{n-2} lam^(n/2-1) + ... + m_0
    lam = np.roots(np.concatenate([[1.0], m[order - 2::-2]]))
    flex = np.sort(np.sqrt(np.abs(lam[lam.real < 0].real)))
    count = order if count is None else int(count)
    rigid = count - 2 * len(flex)
    if rigid < 1:
        raise ConfigError("count", count, f"more than {2 * len(flex)} poles")
    w = np.sqrt(1.0 - zeta**2)
    p = [complex(-omega)] * rigid
    for wf in flex:
        p += [wf * complex(-zeta, w), wf * complex(-zeta, -w)]
    return np.array(p)


def design_adrc(flat: FlatOutput, omega_o: float, omega_c: float, dt: float,
                u_limit: float | None = None, theta_ref=None, options: ADRCOptions | None = None) -> ADRC:
    """The grey-box ADRC of a flat output.

    Parameters
    ----------
    flat : FlatOutput
        Gives ``c``, ``b0 = 1/a_n`` and the known terms ``a_k/a_n``.
    omega_o, omega_c : float
        Observer and controller bandwidths [rad/s]; :data:`PAPER_ADRC` holds the paper's.
    dt : float
        Sample period [s].
    u_limit : float or None
        Command limit +- [N m] about the holding torque; None = unlimited.
    theta_ref : array_like or None
        Target absolute angles [rad], ``(n,)``; None = zeros (the angles are deviations
        already).  Pass the static angles of the equivalent model, or
        :func:`~flexarm.controllers.uniform_reference` for the paper's single target.
    options : ADRCOptions, optional
        Chain order, known term and pole sets (default: the paper's structure, order 2).
    """
    if not (np.isfinite(omega_c) and omega_c > 0):
        raise ConfigError("omega_c", omega_c, "a controller bandwidth > 0 rad/s")
    opts = ADRCOptions() if options is None else options
    if not isinstance(opts, ADRCOptions):
        raise ConfigError("options", type(opts).__name__, "an ADRCOptions")
    order, known = opts.order, opts.known
    dt, u_limit, ref = check_common(dt, u_limit, theta_ref, flat.n)
    b0, m = reduced_model_terms(flat, order)
    poles, observer_poles = opts.poles, opts.observer_poles
    damping = float(opts.damping or 0.0)
    if damping:
        m = m.copy()
        m[1] = damping
        if poles is None:
            poles = np.array([-float(omega_c), -damping], dtype=complex)
    if opts.flex_zeta is not None:
        poles = flexible_pole_set(flat, order, omega_c, opts.flex_zeta)
    if opts.observer_flex_zeta is not None:
        if not (np.isfinite(omega_o) and omega_o > 0):
            raise ConfigError("omega_o", omega_o, "an observer bandwidth > 0 rad/s")
        observer_poles = flexible_pole_set(flat, order, omega_o, opts.observer_flex_zeta, order + 1)
    q = -m.copy()
    if known == "measured":
        q[0] = 0.0
    eso = design_eso(omega_o, dt, order, q, observer_poles)
    if omega_o * dt > 0.5:
        log.warning("omega_o dt = %.3g: the sample period is long for this observer bandwidth", omega_o * dt)
    return ADRC(flat, eso, omega_c, dt, u_limit, ref, known, poles)


def reduced_damping(linear, flat: FlatOutput) -> float:
    """The damping term ``m_1`` [1/s] of the order-2 reduced model of ``linear`` (``M q'' + C q' +
    K q = B u``, coordinates the rods' angles): the damping of the rigid rotation over its input
    gain, ``b0 (1^T C 1) / (1^T B)`` (``b0 = 1/a2`` of ``flat``: the reduced model's ``F'' = b0 u``
    is that rotation's ``(1^T M 1) F'' = (1^T B) u`` with the flat output's inertia)."""
    one = np.ones(linear.n)
    return float(flat.b0 * (one @ np.asarray(linear.C) @ one) / (one @ np.asarray(linear.B)))
