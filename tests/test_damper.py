"""The mode-2 damper add-on (flexarm.controllers.damper)."""

import math

import numpy as np
import pytest
from scipy.linalg import expm

from flexarm.controllers import ADRCOptions, ModeDamper, design_adrc, design_mode_damper
from flexarm.controllers.damper import DamperFilter, modal_weights
from flexarm.controllers.sensor_faults import SensorFaultPolicy
from flexarm.controllers.specs import FlatADRCSpec
from flexarm.errors import ConfigError


@pytest.fixture(scope="module")
def damped(paper_ws):
    adrc = design_adrc(paper_ws.flat, 11.9, 1.09, 0.001, u_limit=0.6, theta_ref=paper_ws.theta_ref(),
                       options=ADRCOptions(order=4, flex_zeta=0.7, observer_flex_zeta=0.19))
    damped = design_mode_damper(adrc, paper_ws.arm, gain=100.0, phase=-math.pi / 2, zeta=0.3)
    damped.set_fault_policy(SensorFaultPolicy(max_rate=1e6))  # the tests' readings jump more than an arm can
    return damped


def test_split_form_reproduces_step(damped):
    """x+ = Ac x + By y + Bu u, u = clip(Cc x + Dy y): sample by sample, with the limit active."""
    rng = np.random.default_rng(3)
    ref = damped.theta_ref
    damped.reset(ref + 0.01 * rng.standard_normal(3), u=0.1)
    m = damped.discrete_matrices()
    x = damped.state
    clipped = 0
    for k in range(400):
        y = 0.02 * np.sin(0.043 * k + np.arange(3)) + 0.005 * rng.standard_normal(3)
        u = damped.step(ref + y)
        u_raw = m.Cc @ x + m.Dy @ y
        u_ref = float(np.clip(u_raw, -damped.u_limit, damped.u_limit))
        clipped += abs(u_raw) > damped.u_limit
        assert u == pytest.approx(u_ref, abs=1e-10)
        assert damped.signals["u_raw"] == pytest.approx(u_raw, abs=1e-10)
        x = m.Ac @ x + m.By @ y + m.Bu * u_ref
        np.testing.assert_allclose(damped.state, x, atol=1e-10)
    assert clipped > 0  # the limited command was exercised
    assert m.Ac.shape == (damped.adrc.order + 3,) * 2 and m.states[-2:] == ("damper_x1", "damper_x2")


def test_linear_system_and_compiled_loop(damped, paper_ws):
    from flexarm.sim import SimOptions
    from flexarm.sim.loop import simulate

    sys = damped.linear_system()
    assert sys.nstates == damped.adrc.order + 3 and sys.ninputs == 3
    imp, ta = paper_ws.impact, paper_ws.test_arm("torque")
    a = simulate(ta, damped, 1.0, impact=imp, options=SimOptions(method="compiled"))
    b = simulate(ta, damped, 1.0, impact=imp, options=SimOptions(method="reference"))
    assert not a.diverged
    np.testing.assert_allclose(a.signals["u"], b.signals["u"], atol=1e-6)


def test_modal_weights_cancel_mode1_and_rigid():
    phi = np.array([[0.2, -0.1, 0.9], [0.6, -0.9, 1.6]])
    w = modal_weights(phi)
    assert w @ np.ones(3) == pytest.approx(0.0, abs=1e-12)
    assert w @ phi[0] == pytest.approx(0.0, abs=1e-12)
    assert w @ phi[1] == pytest.approx(1.0)
    with pytest.raises(ConfigError):
        modal_weights(np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0]]))


def test_filter_response_at_its_frequency():
    f = DamperFilter(40.0, 0.3, 5.0, 0.7, 0.001)
    assert f.response(40.0) == pytest.approx(5.0 * np.exp(0.7j))
    assert abs(DamperFilter(40.0, 0.3, 5.0, 0.0, 0.001).response(1e-6)) < 1e-5  # no DC at zero phase


def test_damper_alone_damps_the_targeted_mode_of_a_toy():
    """2-DOF toy (modal coordinates, modes 10 and 40 rad/s, zeta 0.005) read by three angle sensors:
    the damper tuned to mode 2 (phase -90 deg: velocity feedback) raises that mode's damping ratio
    and leaves mode 1's poles where they were (its sensor does not see mode 1)."""
    dt, om, ze = 0.001, np.array([10.0, 40.0]), 0.005
    phi = np.array([[0.2, -0.1, 0.9], [0.6, -0.9, 1.6]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.diag(om**2), -np.diag(2 * ze * om)]])
    B = np.array([0.0, 0.0, 1.0, 0.7])
    Cy = np.hstack([phi.T, np.zeros((3, 2))])
    aug = np.zeros((5, 5))
    aug[:4, :4], aug[:4, 4] = A, B
    E = expm(aug * dt)
    Phi, Gam = E[:4, :4], E[:4, 4]
    w = modal_weights(phi)
    f = DamperFilter(40.0, 0.3, 600.0, -math.pi / 2, dt)
    # plant x, filter xf: u = Cf xf, xf+ = Af xf + Bf w.Cy x
    top = np.hstack([Phi, np.outer(Gam, f.C)])
    bottom = np.hstack([np.outer(f.B, w @ Cy), f.A])
    cl = np.vstack([top, bottom])

    def modes(z):
        s = np.log(z.astype(complex)) / dt
        return s[s.imag > 1]

    ol = modes(np.linalg.eigvals(Phi))
    clm = modes(np.linalg.eigvals(cl))
    zeta = lambda s: -s.real / abs(s)  # noqa: E731
    m2_ol = max(ol, key=abs)
    m2_cl = [s for s in clm if abs(abs(s) - 40.0) < 12.0]
    assert m2_cl and min(zeta(s) for s in m2_cl) > 10 * zeta(m2_ol)
    m1_ol = min(ol, key=abs)
    assert np.min(np.abs(clm - m1_ol)) < 1e-6  # mode 1 untouched
    assert np.max(np.abs(np.linalg.eigvals(cl))) < 1.0


def test_the_damper_keys_are_the_specs():
    """The spec is the one list of the damper's keys: its group "damper", the design's keywords."""
    import inspect

    assert FlatADRCSpec(omega_o=1.0, omega_c=1.0).damper() is None
    assert FlatADRCSpec(omega_o=1.0, omega_c=1.0, damper_gain=0.0, damper_zeta=0.3).damper() is None
    assert FlatADRCSpec(omega_o=1.0, omega_c=1.0, damper_gain=3.0).damper() == {"gain": 3.0}
    spec = FlatADRCSpec(omega_o=1.0, omega_c=1.0, damper_gain=-2.0, damper_phase=0.5, damper_zeta=0.3)
    assert spec.damper() == {"gain": -2.0, "phase": 0.5, "zeta": 0.3}
    assert set(spec.damper()) <= set(inspect.signature(design_mode_damper).parameters)
    with pytest.raises(ConfigError):
        DamperFilter(40.0, 1.5, 1.0, 0.0, 0.001)


def test_a_gains_table_with_damper_keys_builds_the_damper(paper_ws):
    from flexarm.controllers.registry import table_spec

    g = {"omega_o": 11.9, "omega_c": 1.09, "order": 4, "flex_zeta": 0.7, "observer_flex_zeta": 0.19,
         "dt": 0.001, "damper_gain": 50.0, "damper_phase": -1.0, "damper_zeta": 0.3}
    c = paper_ws.controller(table_spec("adrc_tuned", g))
    assert isinstance(c, ModeDamper)
    assert c.filter.gain == 50.0 and c.filter.phase == -1.0 and c.filter.zeta == 0.3
    assert 38.0 < c.filter.omega < 46.0  # the beam stage's second hinged mode (~42 rad/s)
    g.pop("damper_gain")
    assert not isinstance(paper_ws.controller(table_spec("adrc_tuned", g)), ModeDamper)
