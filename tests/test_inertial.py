"""The accelerometer and gyro outputs of the test arm against closed forms and finite differences."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import eigh, expm

from flexarm.arm import default_arm
from flexarm.plant import build_linearised_arm
from flexarm.plant.build import FORMULATIONS, beam_jacobian
from flexarm.plant.inertial import inertial_outputs, tilt_from_specific_force
from models import assert_specific_force_rows


@pytest.fixture(scope="module")
def paper():
    return build_linearised_arm(default_arm(), "torque", elements=12)


@pytest.fixture(scope="module")
def other():
    """Not the paper's arm: elevated, with a tip mass, motor locked."""
    arm = default_arm().with_elevation_deg(25.0).with_tip_mass(3.0)
    return build_linearised_arm(arm, "locked", elements=12)


def _positions(test_arm, q):
    disc = FORMULATIONS[test_arm.formulation](test_arm.arm, test_arm.mesh)
    return disc.position(q, [0.0, *test_arm.sensor_positions])


def test_static_reading_is_the_angle(other):
    """At rest atan2 gives the frame angle exactly; a static deflection moves it by the section angle."""
    io = inertial_outputs(other, misalignment=np.radians([0.5, -1.0, 2.0]))
    f0 = io.static_force
    np.testing.assert_allclose(tilt_from_specific_force(f0[:, 0], f0[:, 1]),
                               other.static_angles + np.radians([0.5, -1.0, 2.0]), atol=1e-14)
    # a constant torque on the locked arm: a new equilibrium dq = K^-1 B u, no acceleration
    lin = other.linear
    u = 30.0
    dq = np.linalg.solve(lin.K, lin.B * u)
    x = np.concatenate([dq, np.zeros(lin.n)])
    df = io.C @ x + io.D @ [u, 0.0]
    dphi = lin.C_out[:3] @ dq
    tilt = tilt_from_specific_force(f0[:, 0] + df[0::3], f0[:, 1] + df[1::3])
    # the frame turned linearly by dphi: (sin, cos)(psi) + dphi (cos, -sin)(psi), whose atan2 is psi + atan(dphi)
    np.testing.assert_allclose(tilt - io.frame_angles, np.arctan(dphi), rtol=1e-9, atol=1e-15)
    assert np.all(np.abs(dphi) > 1e-4)
    np.testing.assert_allclose(df[2::3], 0.0, atol=1e-12)         # no rate at rest
    # gravity only turns in the sensor frame: |f| = g sqrt(1 + dphi^2) to this order
    np.testing.assert_allclose(np.hypot(f0[:, 0] + df[0::3], f0[:, 1] + df[1::3]),
                               other.arm.gravity * np.sqrt(1 + dphi**2), rtol=1e-11)


def test_rigid_rotation_rate_and_tangential_acceleration(paper):
    """A rigid rotation of the sagged arm at rate w: every gyro reads w; at low frequency (rigid
    motion of a very stiff arm) the specific force is alpha k x r plus gravity turned by the angle."""
    lin = paper.linear
    n = lin.n
    io = inertial_outputs(paper)
    w = 0.37
    x = np.concatenate([np.zeros(n), np.eye(n)[0] * w])
    np.testing.assert_allclose((io.C @ x)[2::3], w, rtol=1e-12)
    # a stiff arm driven slowly moves as a rigid body: d f / d phi = -W^2 (k x r) . axis + gravity term
    arm = default_arm().with_elevation_deg(30.0)
    beam = replace(arm.beam, youngs_modulus=arm.beam.youngs_modulus * 1e4)
    stiff = build_linearised_arm(replace(arm, beam=beam), "locked", elements=6)
    io = inertial_outputs(stiff)
    A, B, _ = stiff.state_space()
    W = 0.02 * np.sqrt(np.min(np.abs(eigh(stiff.linear.K, stiff.linear.M, eigvals_only=True))))
    X = np.linalg.solve(1j * W * np.eye(A.shape[0]) - A, B[:, 0])
    Y = io.C @ X + io.D[:, 0]
    phi = stiff.linear.C_out[:3] @ X[:stiff.n]
    r = io.positions
    g = stiff.arm.gravity
    for i in range(3):
        psi = io.frame_angles[i]
        e, nrm = np.array([np.cos(psi), np.sin(psi)]), np.array([-np.sin(psi), np.cos(psi)])
        kxr = np.array([-r[i, 1], r[i, 0]])
        expect_x = (-W**2 * e @ kxr + g * np.cos(psi)) * phi[i]
        expect_y = (-W**2 * nrm @ kxr - g * np.sin(psi)) * phi[i]
        np.testing.assert_allclose(Y[3 * i], expect_x, rtol=1e-3)
        np.testing.assert_allclose(Y[3 * i + 1], expect_y, rtol=1e-3)
        np.testing.assert_allclose(Y[3 * i + 2], 1j * W * phi[i], rtol=1e-6)
    # the tangential part is really there: |W^2 r| against g for the tip is not negligible at 1e-3
    assert W**2 * np.hypot(*r[2]) > 1e-3 * g * 1e-3


@pytest.mark.parametrize("name", ["paper", "other"])
def test_first_mode_tip_acceleration(name, request):
    """In the first mode (no velocity, undamped part) the tip accelerates by -omega1^2 times its
    displacement, the displacement taken from the exact positions (a finite difference)."""
    ta = request.getfixturevalue(name)
    lin = ta.linear
    io = inertial_outputs(ta)
    lam, Phi = eigh(lin.K, lin.M)
    k = 1 if ta.root == "torque" else 0           # torque root: mode 0 is the rigid pendulum
    mode, om2 = Phi[:, k], lam[k]
    eps = 1e-6 / np.max(np.abs(mode))
    x = np.concatenate([mode * eps, np.zeros(lin.n)])
    y = io.C @ x
    dphi = lin.C_out[:3] @ (mode * eps)
    q0 = np.asarray(ta.static_q)
    disp = (_positions(ta, q0 + mode * eps) - _positions(ta, q0 - mode * eps)) / 2.0
    g = ta.arm.gravity
    for i in range(3):
        psi = io.frame_angles[i]
        e, nrm = np.array([np.cos(psi), np.sin(psi)]), np.array([-np.sin(psi), np.cos(psi)])
        a = -om2 * disp[i]
        np.testing.assert_allclose(y[3 * i] - g * np.cos(psi) * dphi[i], e @ a, rtol=1e-6, atol=1e-9 * abs(om2) * eps)
        np.testing.assert_allclose(y[3 * i + 1] + g * np.sin(psi) * dphi[i], nrm @ a, rtol=1e-6,
                                   atol=1e-9 * abs(om2) * eps)


def test_against_finite_difference_of_positions(other):
    """A free and a forced response: the accelerometer outputs minus the gravity terms equal the
    second central difference of the model's position outputs ``J dq(t)`` of the sensor points
    (``J`` itself checked against a central difference of the exact positions)."""
    lin = other.linear
    n = lin.n
    io = inertial_outputs(other)
    q0 = np.asarray(other.static_q)
    s = [0.0, *other.sensor_positions]
    J = beam_jacobian(other, s)
    rng = np.random.default_rng(3)
    dq = rng.normal(0, 1e-6, n)
    eps = 1e-3
    fd = (_positions(other, q0 + eps * dq) - _positions(other, q0 - eps * dq)) / (2 * eps)
    np.testing.assert_allclose(fd, J @ dq, rtol=0, atol=1e-6 * np.max(np.abs(J @ dq)))

    A, B, _ = other.state_space()
    x0 = np.concatenate([rng.normal(0, 1e-6, n), rng.normal(0, 1e-5, n)])
    uf = np.array([2.0, 1.5])                      # constant torque and force
    h = 5e-6                                       # resolves the highest element modes
    aug = np.zeros((2 * n + 2, 2 * n + 2))
    aug[:2 * n, :2 * n], aug[:2 * n, 2 * n:] = A, B
    xs = [(expm(aug * t) @ np.concatenate([x0, uf]))[:2 * n] for t in (0.05 - h, 0.05, 0.05 + h)]
    P = [J @ x[:n] for x in xs]
    acc = (P[0] - 2 * P[1] + P[2]) / h**2
    y = io.C @ xs[1] + io.D @ uf
    dphi = lin.C_out[:3] @ xs[1][:n]
    g = other.arm.gravity
    scale = np.max(np.abs(acc))
    assert scale > 0.1
    assert_specific_force_rows(y, acc, dphi, io.frame_angles, g, 1e-3 * scale)
