"""The accelerometer and gyro outputs of a test arm with a cylinder drive or a rocking chassis.

The chassis rocks about O and the beam's coordinates are absolute, so neither the chassis angle nor
the nut travel moves a sensor point or turns its frame: they enter the readings through the
coupled dynamics only (docs/sensors.md).  Checked on arms that are not the paper's: the chassis
example raised to 40 deg with a 0.5 kg tip mass, driven by its electric cylinder, with the nut
held, and by a torque source reacting on the chassis.
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm

from flexarm.arm import example_arm
from flexarm.plant import build_linearised_arm
from flexarm.plant.build import FORMULATIONS
from flexarm.plant.drive import drive_test_arm
from flexarm.plant.inertial import inertial_outputs, tilt_from_specific_force
from models import assert_specific_force_rows

MU = np.radians([0.5, -1.0, 2.0])


def _arm(kind):
    arm = example_arm("chassis").with_elevation_deg(40.0).with_tip_mass(0.5)
    if kind == "torque":
        arm = replace(arm, drive=replace(arm.drive, type="torque"))
    return arm


@pytest.fixture(scope="module", params=["cylinder", "locked", "torque"])
def drive_arm(request):
    arm = _arm(request.param)
    base = build_linearised_arm(arm, "torque", elements=8)
    ta = drive_test_arm(base, nut_locked=request.param == "locked")
    assert ta.drive.i_chassis is not None
    assert (ta.drive.i_nut is not None) == (request.param == "cylinder")
    return request.param, base.linear.n, ta


def _disc(ta):
    return FORMULATIONS[ta.formulation](ta.arm, ta.mesh)


def _u(kind):
    return 1e-3 if kind == "cylinder" else 20.0         # duty [-] or torque [N m]


def test_static_equilibrium_reads_the_section_angles(drive_arm):
    """A constant input holds a new equilibrium ``K dq = B u`` (the chassis tilted, the nut moved):
    no acceleration, so atan2 of the specific force turns by exactly the sections' angles."""
    kind, n0, ta = drive_arm
    lin = ta.linear
    io = inertial_outputs(ta, MU)
    u = _u(kind)
    dq = np.linalg.solve(lin.K, lin.B * u)
    phi = dq[ta.drive.i_chassis]
    assert abs(phi) > 1e-8 and abs(dq[0]) > 1e-6          # the chassis tilts (little when the torque
                                                          # is held by the stiff cylinder), rod 1 turns
    x = np.concatenate([dq, np.zeros(lin.n)])
    df = io.C @ x + io.D @ [u, 0.0]
    dphi = lin.C_out[:3] @ dq
    f0 = io.static_force
    tilt = tilt_from_specific_force(f0[:, 0] + df[0::3], f0[:, 1] + df[1::3])
    np.testing.assert_allclose(tilt - io.frame_angles, np.arctan(dphi), rtol=1e-9, atol=1e-15)
    assert dphi[0] == pytest.approx(dq[0], rel=1e-12)     # sensor 1 on rod 1: its absolute angle
    np.testing.assert_allclose(df[2::3], 0.0, atol=1e-12)
    # gravity only turns in the sensor frame: |f| = g sqrt(1 + dphi^2) to this order
    g = ta.arm.gravity
    np.testing.assert_allclose(np.hypot(f0[:, 0] + df[0::3], f0[:, 1] + df[1::3]), g * np.sqrt(1 + dphi**2),
                               rtol=1e-9)


def test_rigid_rotation_with_the_chassis(drive_arm):
    """Arm and chassis turning together at rate ``w`` (the cylinder unstretched, the nut still):
    every gyro reads ``w``, every sensor point moves at ``w k x r`` (``r`` from O, the chassis'
    pivot), and the cylinder's force does not change.  (The centripetal ``w^2 r`` is of second
    order in ``w``: not in these linear outputs; the Exudyn reader carries it.)"""
    kind, n0, ta = drive_arm
    n = ta.linear.n
    io = inertial_outputs(ta, MU)
    w = 0.37
    v = np.zeros(n)
    v[0] = v[ta.drive.i_chassis] = w                      # root angle and chassis: beam coordinates are relative to rod 1
    x = np.concatenate([np.zeros(n), v])
    np.testing.assert_allclose((io.C @ x)[2::3], w, rtol=1e-12)
    J = _disc(ta).jacobian(np.asarray(ta.static_q)[:n0], [0.0, *ta.sensor_positions])
    r = io.positions
    np.testing.assert_allclose(J @ v[:n0], w * np.column_stack([-r[:, 1], r[:, 0]]), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(np.asarray(ta.drive.rows)[0] @ x, 0.0, atol=1e-9)


def test_against_finite_difference_of_positions(drive_arm):
    """A forced response of the whole drive test arm (chassis, nut and beam excited): the
    accelerometer outputs minus the gravity terms equal the second central difference of the sensor
    points' positions ``J dq(t)``, the gyros the first difference of the sections' angles (``J`` and
    the tilt gradient taken from the beam's discretisation and checked against a central difference
    of its exact positions and angles); the chassis' and the nut's coordinates move no point."""
    kind, n0, ta = drive_arm
    lin = ta.linear
    n = lin.n
    io = inertial_outputs(ta, MU)
    disc = _disc(ta)
    q0 = np.asarray(ta.static_q)[:n0]
    s = [0.0, *ta.sensor_positions]
    J = disc.jacobian(q0, s)
    G, _ = disc.tilt(q0, s)
    rng = np.random.default_rng(5)
    dq = rng.normal(0, 1e-6, n0)
    eps = 1e-3
    fd = (disc.position(q0 + eps * dq, s) - disc.position(q0 - eps * dq, s)) / (2 * eps)
    np.testing.assert_allclose(fd, J @ dq, rtol=0, atol=1e-6 * np.max(np.abs(J @ dq)))
    fdt = (disc.tilt(q0 + eps * dq, s)[1] - disc.tilt(q0 - eps * dq, s)[1]) / (2 * eps)
    np.testing.assert_allclose(fdt, G @ dq, rtol=1e-6)

    A, B, _ = ta.state_space()
    x0 = np.concatenate([rng.normal(0, 1e-6, n), rng.normal(0, 1e-5, n)])
    x0[n + ta.drive.i_chassis] = 1e-3                     # the chassis rocking
    if ta.drive.i_nut is not None:
        x0[n + ta.drive.i_nut] = 1e-3                     # the nut running
    uf = np.array([_u(kind), 1.5])                        # a constant command and force
    h = 5e-6
    aug = np.zeros((2 * n + 2, 2 * n + 2))
    aug[:2 * n, :2 * n], aug[:2 * n, 2 * n:] = A, B
    xs = [(expm(aug * t) @ np.concatenate([x0, uf]))[:2 * n] for t in (0.02 - h, 0.02, 0.02 + h)]
    P = [J @ x[:n0] for x in xs]
    acc = (P[0] - 2 * P[1] + P[2]) / h**2
    rate = (G @ xs[2][:n0] - G @ xs[0][:n0]) / (2 * h)
    y = io.C @ xs[1] + io.D @ uf
    dphi = G @ xs[1][:n0]
    g = ta.arm.gravity
    scale = np.max(np.abs(acc))
    assert scale > 0.1
    assert_specific_force_rows(y, acc, dphi, io.frame_angles, g, 1e-3 * scale)
    np.testing.assert_allclose(y[2::3], rate, rtol=1e-4, atol=1e-6 * np.max(np.abs(rate)))
    # the drive's coordinates carry no kinematics: zero columns in the position and angle rows
    assert np.all(lin.C_out[:3, n0:] == 0.0)
    # ... yet the readings depend on them through the dynamics: the cylinder's spring couples them to
    # rod 1; an ideal torque source decouples the rocking chassis from the arm (its torque is the input)
    drive_cols = np.abs(np.concatenate([io.C[:, n0:n], io.C[:, n + n0:]], axis=1))
    if kind == "torque":
        assert np.all(drive_cols == 0.0)
    else:
        assert np.max(drive_cols) > 1e-3 * np.max(np.abs(io.C[:, :n0]))


def test_input_feedthrough(drive_arm):
    """The accelerations respond at once to the torque (torque source, nut held: it acts between
    rod 1 and the chassis) and not to the duty (it pushes the nut, which acts through the spring)."""
    kind, n0, ta = drive_arm
    io = inertial_outputs(ta, MU)
    if kind == "cylinder":
        np.testing.assert_array_equal(io.D[:, 0], 0.0)
    else:
        lin = ta.linear
        J = _disc(ta).jacobian(np.asarray(ta.static_q)[:n0], [0.0, *ta.sensor_positions])
        qdd = np.linalg.solve(lin.M, lin.B)[:n0]
        for i in range(3):
            psi = io.frame_angles[i]
            e = np.array([np.cos(psi), np.sin(psi)])
            assert io.D[3 * i, 0] == pytest.approx(e @ J[i] @ qdd, rel=1e-9)
        assert np.max(np.abs(io.D[:, 0])) > 0.0
