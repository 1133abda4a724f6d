"""ESO, grey-box ADRC and PID: discretisation, pole placement, split form, bumpless start, saturation."""

import math

import control as ct
import numpy as np
import pytest
from scipy.linalg import expm

from flexarm.controllers import (PAPER_ADRC, PAPER_PID, PIDGains, SampledPlant, closed_loop_poles, design_adrc,
                                 design_eso, design_pid, uniform_reference)
from flexarm.errors import ConfigError
from flexarm.flatness import flat_output
from models import three_rod_model


@pytest.fixture(scope="module")
def hand():
    model, th = three_rod_model()
    return model, th, flat_output(model)


def _reduced_plant(flat, dt):
    """The reduced model F'' = -(a0/a2) F + b0 u, ZOH, with outputs y such that c^T y = F."""
    m, b0 = flat.model_term, flat.b0
    aug = np.zeros((3, 3))
    aug[:2, :2] = [[0.0, 1.0], [-m, 0.0]]
    aug[1, 2] = b0
    E = expm(aug * dt)
    Cy = np.outer(flat.c / (flat.c @ flat.c), [1.0, 0.0])
    return SampledPlant(E[:2, :2], E[:2, 2], Cy, dt)


# ----------------------------------------------------------------------------- ESO


@pytest.mark.parametrize("wo, dt", [(1.1, 1e-3), (1.1, 0.05), (20.0, 1e-3), (5.0, 0.02)])
def test_eso_gain_matches_the_closed_form_and_poles_sit_at_exp(wo, dt):
    eso = design_eso(wo, dt)
    b = math.exp(-wo * dt)
    # Miklosovic, Radke & Gao (2006), current-observer ESO of order 3
    L_ref = [1 - b**3, 1.5 * (1 - b) ** 2 * (1 + b) / dt, (1 - b) ** 3 / dt**2]
    np.testing.assert_allclose(eso.L, L_ref, rtol=1e-9)
    if wo * dt >= 0.05:  # acker's controllability matrix is well conditioned here
        L_acker = ct.acker(eso.Phi.T, (eso.Phi[0])[:, None], [b, b, b])
        np.testing.assert_allclose(eso.L, np.ravel(L_acker), rtol=1e-9)
    # characteristic polynomial of the error map = (z - b)^3 (robust to the repeated root)
    np.testing.assert_allclose(np.poly(eso.error_matrix), np.poly([b, b, b]), atol=1e-12)
    # the ZOH matrices agree with python-control's c2d of the integrator chain
    chain = ct.ss([[0, 1, 0], [0, 0, 1], [0, 0, 0]], [[0], [1], [0]], [[1, 0, 0]], 0)
    d = ct.c2d(chain, dt, "zoh")
    np.testing.assert_allclose(eso.Phi, d.A, atol=1e-14)
    np.testing.assert_allclose(eso.Gam, d.B[:, 0], atol=1e-14)


def assert_split_form_reproduces_step(ctrl, th, y, rel, abs_, limit=2.0):
    """Iterate ``discrete_matrices()`` with clipping at ``+-limit`` beside ``step()`` over the
    deviations ``y`` (rows) from ``th``, from the controller's current (reset) state."""
    m = ctrl.discrete_matrices()
    xc = ctrl.state.copy()
    clipped = 0
    for k in range(len(y)):
        u_step = ctrl.step(th + y[k])
        u_raw = m.Cc @ xc + m.Dy @ y[k]
        u = float(np.clip(u_raw, -limit, limit))
        clipped += abs(u) == limit
        xc = m.Ac @ xc + m.By @ y[k] + m.Bu * u
        assert u_step == pytest.approx(u, rel=rel, abs=abs_)
        assert ctrl.signals["u_raw"] == pytest.approx(u_raw, rel=rel, abs=abs_)
    assert 20 < clipped < len(y)  # both regimes were exercised


def test_eso_error_obeys_the_triple_pole_recurrence():
    """On an exactly sampled double integrator with a constant disturbance (model term 0)."""
    wo, dt, b0, f_true = 3.0, 0.01, 0.7, 0.4
    eso = design_eso(wo, dt)
    rng = np.random.default_rng(3)
    x = np.array([0.2, -0.1])  # F, F'
    xbar = np.zeros(3)
    errs = []
    for _ in range(60):
        zhat = eso.correct(xbar, x[0])
        errs.append(x[0] - zhat[0])
        u = rng.normal()
        xbar = eso.predict(zhat, b0 * u)
        v = b0 * u + f_true  # exact ZOH step of the double integrator with constant input v
        x = np.array([x[0] + dt * x[1] + 0.5 * dt**2 * v, x[1] + dt * v])
    e = np.array(errs)
    p = math.exp(-wo * dt)
    rec = e[3:] - 3 * p * e[2:-1] + 3 * p**2 * e[1:-2] - p**3 * e[:-3]
    assert np.max(np.abs(rec)) < 1e-12 * np.max(np.abs(e))
    assert np.max(np.abs(e)) > 1e-4  # the test is not vacuous


# ----------------------------------------------------------------------------- ADRC design


def test_continuous_adrc_on_reduced_model_has_poles_at_minus_wc_and_minus_wo(hand):
    _, _, flat = hand
    wo, wc = 2.0, 1.5  # distinct bandwidths so the two clusters are told apart
    ad = design_adrc(flat, wo, wc, 1e-3)
    m, b0 = flat.model_term, flat.b0
    red = ct.ss([[0, 1], [-m, 0]], [[0], [b0]], np.outer(flat.c / (flat.c @ flat.c), [1, 0]), 0)
    loop = ct.feedback(red, ad.continuous_system(), sign=+1)
    np.testing.assert_allclose(np.poly(loop.poles()).real, np.poly([-wc] * 2 + [-wo] * 3), rtol=1e-9, atol=1e-9)


def test_sampled_adrc_on_reduced_model_converges_to_the_design_poles(hand):
    _, _, flat = hand
    wo, wc = PAPER_ADRC.omega_o, PAPER_ADRC.omega_c
    target = np.poly([-wc] * 2 + [-wo] * 3)
    errs = []
    for dt in (1e-2, 1e-3):
        ad = design_adrc(flat, wo, wc, dt)
        s = np.log(closed_loop_poles(_reduced_plant(flat, dt), ad.discrete_matrices()).astype(complex)) / dt
        errs.append(np.max(np.abs(np.poly(s).real - target)))
    assert errs[1] < 0.02 * np.max(np.abs(target))
    assert errs[1] / errs[0] == pytest.approx(0.1, rel=0.3)  # first order in dt


def test_paper_gains_by_name():
    assert (PAPER_ADRC.omega_o, PAPER_ADRC.omega_c) == (1.1, 1.32)
    assert (PAPER_PID.kp, PAPER_PID.ki, PAPER_PID.kd) == (8.0, 0.2, 4.0)


def test_grey_box_terms_come_from_the_flat_model(hand):
    _, _, flat = hand
    ad = design_adrc(flat, 1.1, 1.32, 1e-3)
    assert ad.b0 == pytest.approx(1 / flat.a[1])
    assert ad.model_term == pytest.approx(flat.a[0] / flat.a[1])


# ----------------------------------------------------------------------------- split form and step()


def _controllers(flat, ref, u_limit):
    return {
        "adrc": design_adrc(flat, 3.0, 2.0, 0.01, u_limit=u_limit, theta_ref=ref),
        "pid1": design_pid(flat, PIDGains(60.0, 5.0, 20.0, 0.05), 0.01, u_limit=u_limit, theta_ref=ref),
        "pid2": design_pid(flat, PIDGains(60.0, 5.0, 20.0, 0.05, filter_order=2), 0.01, u_limit=u_limit, theta_ref=ref),
    }


@pytest.mark.parametrize("name", ["adrc", "pid1", "pid2"])
def test_split_form_with_clipping_reproduces_step(hand, name):
    _, th, flat = hand
    ctrl = _controllers(flat, th, u_limit=2.0)[name]
    rng = np.random.default_rng(7)
    y = np.cumsum(rng.normal(scale=0.01, size=(400, 3)), axis=0)  # random walk of deviations
    start = th + y[0]
    ctrl.reset(start, u=0.5)
    assert_split_form_reproduces_step(ctrl, th, y, rel=1e-10, abs_=1e-12)


@pytest.mark.parametrize("name", ["adrc", "pid1", "pid2"])
def test_linear_system_matches_unlimited_step(hand, name):
    _, th, flat = hand
    ctrl = _controllers(flat, th, u_limit=None)[name]
    rng = np.random.default_rng(11)
    y = rng.normal(scale=0.01, size=(200, 3))
    ctrl.reset(th)
    x0 = ctrl.state
    u = np.array([ctrl.step(th + yk) for yk in y])
    resp = ct.forced_response(ctrl.linear_system(), U=y.T, X0=x0)
    np.testing.assert_allclose(resp.outputs[0], u, rtol=1e-9, atol=1e-12 * np.abs(u).max())


@pytest.mark.parametrize("name, tol", [("adrc", 1e-12), ("pid1", 1e-12), ("pid2", 1e-12),
                                       ("adrc4", 1e-9), ("adrc4_flex", 1e-9), ("adrc6", 1e-9)])
@pytest.mark.parametrize("u0", [0.0, 1.7])
def test_bumpless_start(hand, name, tol, u0):
    """The first command after ``reset(angles, u)`` is ``u`` (order 2, PID; and orders 4 / 6)."""
    _, th, flat = hand
    ctrl = {**_controllers(flat, th, u_limit=None), **_order4_controllers(flat, th, u_limit=None)}[name]
    measured = th + np.array([0.01, -0.02, 0.03])
    ctrl.reset(measured, u=u0)
    assert ctrl.step(measured) == pytest.approx(u0, abs=tol)


def test_uniform_reference_shifts_F_by_the_static_sag(hand):
    _, th, flat = hand
    ctrl = design_adrc(flat, 1.1, 1.32, 1e-3, theta_ref=uniform_reference(th[0]))
    assert ctrl.F(th) == pytest.approx(flat.c @ (th - th[0]))
    assert ctrl.F(th) < 0  # the sagged arm sits below the uniform target


# ----------------------------------------------------------------------------- saturation


def test_saturated_eso_disturbance_estimate_stays_bounded(hand):
    """Reduced plant (true f = 0), unstable model term, a bump that drives the limit for 0.3 s."""
    _, _, flat = hand
    dt, lim = 1e-3, 3.0
    plant = _reduced_plant(flat, dt)
    F0 = 0.03
    assert flat.b0 * lim > abs(flat.model_term) * F0  # the limited torque can still win
    ad = design_adrc(flat, 5.0, 2.0, dt, u_limit=lim)
    x = np.array([F0, 0.0])
    ad.reset(np.zeros(3))  # the arm is bumped to F0 just before the first sample
    z3, us, raw, Fs = [], [], [], []
    for _ in range(int(20 / dt)):
        us.append(ad.step(plant.Cy @ x))
        z3.append(ad.signals["z3"])
        raw.append(ad.signals["u_raw"])
        Fs.append(x[0])
        x = plant.Phi @ x + plant.Gam * us[-1]
    z3, us, raw, Fs = map(np.array, (z3, us, raw, Fs))
    saturated = np.abs(us) == lim
    assert saturated.sum() > 200  # saturated for more than 0.2 s
    # An observer fed u_raw would book the excess b0 (u_raw - u) as disturbance; this one does not.
    excess = flat.b0 * np.max(np.abs(raw) - lim)
    assert np.max(np.abs(z3)) < 0.5 * excess
    # After the transient the estimate returns to the true disturbance (0) and F to 0.
    assert np.max(np.abs(z3[int(2 / dt):])) < 0.05 * abs(flat.model_term) * F0
    assert abs(Fs[-1]) < 1e-3 * F0


def test_pid_back_calculation_keeps_the_integrator_bounded(hand):
    _, _, flat = hand
    dt, lim = 1e-3, 1.0
    pid = design_pid(flat, PIDGains(100.0, 50.0, 5.0, 0.02), dt, u_limit=lim)
    bounded = []
    for kaw in (pid.kaw, 0.0):
        p = design_pid(flat, PIDGains(100.0, 50.0, 5.0, 0.02, kaw=kaw), dt, u_limit=lim)
        y = np.full(3, 0.05)  # a constant error the limited torque cannot remove
        for _ in range(5000):
            p.step(y)
        bounded.append(abs(p.signals["I"]))
    # with back-calculation, I settles where u_raw - u balances Ki F: |I| ~ lim + kp F + Ki F / kaw
    F = flat.c @ np.full(3, 0.05)
    assert bounded[0] < lim + 100.0 * F + 50.0 * F / pid.kaw + 1e-6
    assert bounded[1] == pytest.approx(50.0 * F * 5.0, rel=1e-3)  # no anti-windup: pure ramp Ki F t


# ----------------------------------------------------------------------------- validation


@pytest.mark.parametrize("kwargs, match", [
    ({"omega_o": 0.0}, "omega_o"),
    ({"omega_c": -1.0}, "omega_c"),
    ({"dt": 0.0}, "dt"),
    ({"u_limit": -2.0}, "u_limit"),
    ({"theta_ref": [0.1, 0.2]}, "theta_ref"),
])
def test_adrc_rejects_bad_parameters(hand, kwargs, match):
    _, _, flat = hand
    args = {"omega_o": 1.1, "omega_c": 1.32, "dt": 1e-3} | kwargs
    with pytest.raises(ConfigError, match=match):
        design_adrc(flat, **args)


@pytest.mark.parametrize("kwargs, match", [
    ({"kp": -1.0}, "kp"), ({"tf": 0.0}, "tf"), ({"kaw": 1e6}, "kaw"), ({"filter_order": 3}, "filter_order"),
])
def test_pid_rejects_bad_parameters(hand, kwargs, match):
    _, _, flat = hand
    args = {"kp": 8.0, "ki": 0.2, "kd": 4.0, "tf": 0.02} | kwargs
    with pytest.raises(ConfigError, match=match):
        design_pid(flat, PIDGains(**args), 1e-3)


def test_step_rejects_wrong_shape(hand):
    _, _, flat = hand
    with pytest.raises(ConfigError, match="angles"):
        design_adrc(flat, 1.1, 1.32, 1e-3).step([0.1, 0.2])


# ----------------------------------------------------------------------------- higher chain orders (issue 6)

from flexarm.controllers import ESO_ORDERS, ADRCOptions, flexible_pole_set, reduced_model_terms  # noqa: E402
from flexarm.controllers.eso import _current_observer_gain  # noqa: E402


def _known_q(flat, order, known="measured"):
    _, m = reduced_model_terms(flat, order)
    q = -m
    if known == "measured":
        q[0] = 0.0
    return q


@pytest.mark.parametrize("wo, dt", [(1.1, 1e-3), (8.0, 1e-3), (13.0, 5e-3), (5.0, 0.02), (20.0, 0.01)])
@pytest.mark.parametrize("with_model", [False, True])
def test_order4_eso_poles_sit_at_exp_five_fold(hand, wo, dt, with_model):
    _, _, flat = hand
    q = _known_q(flat, 4) if with_model else None
    eso = design_eso(wo, dt, order=4, q=q)
    b = math.exp(-wo * dt)
    assert eso.L.shape == (5,) and eso.Phi.shape == (5, 5)
    # characteristic polynomial of the error map = (z - b)^5 (robust to the repeated root)
    np.testing.assert_allclose(np.poly(eso.error_matrix), np.poly([b] * 5), atol=1e-10)
    if wo * dt >= 0.05:  # acker on (Phi^T, (C Phi)^T) is well conditioned here
        L_acker = ct.acker(eso.Phi.T, eso.Phi[0][:, None], [b] * 5)
        np.testing.assert_allclose(eso.L, np.ravel(L_acker), rtol=1e-7)
    # the ZOH matrices agree with python-control's c2d of the (model-carrying) chain
    A = np.eye(5, k=1)
    if q is not None:
        A[3, :4] += q
    d = ct.c2d(ct.ss(A, np.eye(5)[:, [3]], np.eye(5)[[0]], 0), dt, "zoh")
    np.testing.assert_allclose(eso.Phi, d.A, atol=1e-12)
    np.testing.assert_allclose(eso.Gam, d.B[:, 0], atol=1e-12)


def test_generic_observer_gain_reproduces_the_order2_closed_form():
    for wo, dt in [(1.1, 1e-3), (20.0, 1e-3), (5.0, 0.02)]:
        eso = design_eso(wo, dt)
        np.testing.assert_allclose(_current_observer_gain(eso.Phi, dt, math.exp(-wo * dt)), eso.L, rtol=1e-8)


def test_eso_accepts_a_pole_set(hand):
    _, _, flat = hand
    p = flexible_pole_set(flat, 4, 3.0, 0.3, count=5)
    eso = design_eso(3.0, 1e-3, order=4, q=_known_q(flat, 4), poles=p)
    # characteristic polynomials (eigenvalues of a triple root are only good to eps^(1/3))
    np.testing.assert_allclose(np.poly(eso.error_matrix), np.poly(np.exp(p * 1e-3)).real, atol=1e-10)


def _reduced4(flat):
    b0, m = reduced_model_terms(flat, 4)
    A = np.eye(4, k=1)
    A[3] = -m
    B = np.zeros((4, 1))
    B[3, 0] = b0
    return ct.ss(A, B, np.outer(flat.c / (flat.c @ flat.c), [1, 0, 0, 0]), 0)


@pytest.mark.parametrize("known", ["measured", "estimated"])
def test_continuous_order4_adrc_on_reduced_model_has_poles_at_minus_wc_and_minus_wo(hand, known):
    _, _, flat = hand
    wo, wc = 2.0, 1.5
    ad = design_adrc(flat, wo, wc, 1e-3, options=ADRCOptions(order=4, known=known))
    loop = ct.feedback(_reduced4(flat), ad.continuous_system(), sign=+1)
    np.testing.assert_allclose(np.poly(loop.poles()).real, np.poly([-wc] * 4 + [-wo] * 5), rtol=1e-8, atol=1e-8)


def test_flexible_pole_set_keeps_the_mode_frequencies_and_the_loop_gets_them(hand):
    _, _, flat = hand
    b0, m = reduced_model_terms(flat, 4)
    assert b0 == pytest.approx(1 / flat.a[2]) and m[0] == pytest.approx(flat.a[0] / flat.a[2])
    assert m[2] == pytest.approx(flat.a[1] / flat.a[2]) and m[1] == m[3] == 0.0
    wf = np.max(np.abs(np.roots([1.0, 0.0, m[2], 0.0, m[0]])))  # the reduced model's flexible mode
    p = flexible_pole_set(flat, 4, 1.5, 0.4)
    np.testing.assert_allclose(np.sort(np.abs(p)), [1.5, 1.5, wf, wf], rtol=1e-10)
    np.testing.assert_allclose(np.sort(-p.real / np.abs(p)), [0.4, 0.4, 1.0, 1.0], rtol=1e-10)
    ad = design_adrc(flat, 2.0, 1.5, 1e-3, options=ADRCOptions(order=4, flex_zeta=0.4))
    loop = ct.feedback(_reduced4(flat), ad.continuous_system(), sign=+1)
    np.testing.assert_allclose(np.poly(loop.poles()).real, np.poly(np.concatenate([p, [-2.0] * 5])).real,
                               rtol=1e-8, atol=1e-8)


def test_order2_through_the_generic_interface_is_the_paper_adrc(hand):
    _, th, flat = hand
    assert reduced_model_terms(flat, 2)[0] == flat.b0
    a = design_adrc(flat, 3.0, 2.0, 0.01, theta_ref=th)
    b = design_adrc(flat, 3.0, 2.0, 0.01, theta_ref=th, options=ADRCOptions(order=2))
    for k in ("Ac", "By", "Bu", "Cc", "Dy"):
        assert np.array_equal(getattr(a.discrete_matrices(), k), getattr(b.discrete_matrices(), k))


def _order4_controllers(flat, ref, u_limit):
    return {
        "adrc4": design_adrc(flat, 8.0, 2.0, 0.01, u_limit=u_limit, theta_ref=ref, options=ADRCOptions(order=4)),
        "adrc4_flex": design_adrc(flat, 8.0, 1.5, 0.005, u_limit=u_limit, theta_ref=ref,
                                  options=ADRCOptions(order=4, flex_zeta=0.5, observer_flex_zeta=0.2, known="estimated")),
        "adrc6": design_adrc(flat, 8.0, 2.0, 0.01, u_limit=u_limit, theta_ref=ref, options=ADRCOptions(order=6)),
    }


@pytest.mark.parametrize("name", ["adrc4", "adrc4_flex", "adrc6"])
def test_higher_order_split_form_with_clipping_reproduces_step(hand, name):
    _, th, flat = hand
    ctrl = _order4_controllers(flat, th, u_limit=2.0)[name]
    rng = np.random.default_rng(7)
    y = np.cumsum(rng.normal(scale=0.003, size=(400, 3)), axis=0)
    ctrl.reset(th + y[0], u=0.5)
    assert len(ctrl.discrete_matrices().states) == ctrl.order + 1
    assert_split_form_reproduces_step(ctrl, th, y, rel=1e-9, abs_=1e-9)


@pytest.mark.parametrize("kwargs, match", [
    ({"order": 3}, "order"), ({"order": 8}, "order"), ({"known": "guessed"}, "known"),
    ({"order": 2, "flex_zeta": 0.3}, "order"), ({"order": 4, "flex_zeta": 1.5}, "zeta"),
    ({"order": 4, "poles": [-1.0, -2.0]}, "poles"),
])
def test_higher_order_adrc_rejects_bad_parameters(hand, kwargs, match):
    _, _, flat = hand
    with pytest.raises(ConfigError, match=match):
        design_adrc(flat, 2.0, 1.5, 1e-3, options=ADRCOptions(**kwargs))


def test_adrc_options_are_checked_once_when_built(hand):
    # the options exist valid or not at all: no flat output is needed to reject them
    with pytest.raises(ConfigError, match="observer_poles"):
        ADRCOptions(order=4, observer_poles=[-1.0, -2.0, -3.0, -4.0])
    with pytest.raises(ConfigError, match="flex_zeta"):
        ADRCOptions(order=4, flex_zeta=0.3, poles=[-1.0, -2.0, -3.0, -4.0])
    o = ADRCOptions(order=4, poles=[-1.0, -2.0, complex(-1, 1), complex(-1, -1)])
    assert not o.poles.flags.writeable
    with pytest.raises(ConfigError, match="options"):
        design_adrc(hand[2], 2.0, 1.5, 1e-3, options={"order": 4})


def test_the_adrc_keywords_of_a_gains_table_are_the_specs():
    """The spec is the one list of the ADRC's optional keys (its group "adrc"), typed by its rules."""
    import dataclasses

    from flexarm.controllers.specs import FlatADRCSpec

    spec = FlatADRCSpec.from_table({"omega_o": 1.0, "omega_c": 1.0, "order": 4.0, "flex_zeta": 0.5})
    assert spec.group("adrc") == {"order": 4, "flex_zeta": 0.5} and isinstance(spec.group("adrc")["order"], int)
    assert set(FlatADRCSpec.params()) - {"dt", "design_fit", "design_tip_mass", "omega_o", "omega_c"} == {
        name for name, p in FlatADRCSpec.params().items() if p.group in ("adrc", "damper")}
    keywords = {name for name, p in FlatADRCSpec.params().items() if p.group == "adrc"}
    assert keywords <= {f.name for f in dataclasses.fields(ADRCOptions)}
    o = ADRCOptions(**spec.group("adrc"))
    assert (o.order, o.flex_zeta, o.known, o.observer_flex_zeta) == (4, 0.5, "measured", None)
    with pytest.raises(ConfigError, match="order"):
        FlatADRCSpec.from_table({"omega_o": 1.0, "omega_c": 1.0, "order": 4.5})
    assert ESO_ORDERS == (2, 4, 6)
