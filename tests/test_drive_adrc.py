"""The paper's ADRC structure on a cylinder drive: the drive's damping as a known term of the reduced model."""

import numpy as np
import pytest

from flexarm.arm import example_arm
from flexarm.controllers.adrc import ADRCOptions, design_adrc, reduced_damping, reduced_model_terms
from flexarm.errors import ConfigError
from flexarm.experiments.workspace import Workspace


@pytest.fixture(scope="module")
def dm():
    return Workspace(example_arm("cylinder").with_tip_mass(0.2)).design_model(None, None)


def test_reduced_damping_is_the_drive_line_over_the_rotation(dm):
    """``b0 (1^T C 1) / (1^T B)``: the speed-load line's ``r^2 F0 / v0`` dominates ``C``, and for the
    rigid rotation ``F'' = b0 u`` is ``(1^T M 1) F'' = (1^T B) u`` within the flat output's inertia."""
    d = dm.arm.drive
    r = d.moment_arm(dm.arm.elevation, dm.arm.root.length)
    one = np.ones(dm.linear.n)
    c_drive = r * r * d.stall_force / d.no_load_speed
    assert one @ dm.linear.C @ one == pytest.approx(c_drive, rel=0.02)
    m1 = reduced_damping(dm.linear, dm.flat)
    assert m1 == pytest.approx(dm.flat.b0 * c_drive / (one @ dm.linear.B), rel=0.02)
    # the flat output's b0 against the rotation's input gain over its inertia
    assert dm.flat.b0 == pytest.approx((one @ dm.linear.B) / (one @ dm.linear.M @ one), rel=0.2)


def test_the_damped_reduced_model_loop_has_the_designed_poles(dm):
    """On the order-2 reduced model with the damping term, ``F'' = -m0 F - m1 F' + b0 u``, the
    continuous loop has the law's poles ``-wc, -m1`` and the observer's ``-wo`` three times."""
    import control as ct

    b0, m = reduced_model_terms(dm.flat, 2)
    m1 = reduced_damping(dm.linear, dm.flat)
    wo, wc = 7.0, 2.0
    c = design_adrc(dm.flat, wo, wc, 1e-3, options=ADRCOptions(damping=m1))
    plant = ct.ss([[0.0, 1.0], [-m[0], -m1]], [[0.0], [b0]], np.outer(np.ones(3), [1.0, 0.0]), 0)
    loop = ct.feedback(plant, c.continuous_system(), sign=1)
    got = np.sort_complex(np.linalg.eigvals(loop.A))
    want = np.sort_complex(np.array([-wc, -m1, -wo, -wo, -wo], dtype=complex))
    assert np.allclose(got.real, want.real, rtol=1e-3, atol=1e-2 * wo)
    assert np.max(np.abs(got.imag)) < 0.05 * wo
    with pytest.raises(ConfigError, match="damping"):
        ADRCOptions(order=4, damping=m1)


def test_the_paper_case_on_a_cylinder_carries_the_drive_damping():
    ws = Workspace(example_arm("cylinder"))
    c = ws.controller("adrc_paper")
    dm = ws.design_model(None, None)
    assert c.damping == pytest.approx(reduced_damping(dm.linear, dm.flat))
    assert c.damping > 50.0                  # 1/s: the drive is mostly damping
    assert Workspace(example_arm("cylinder").with_tip_mass(0.0)).arm.drive.is_cylinder
    from flexarm.arm import default_arm

    assert Workspace(default_arm()).controller("adrc_paper").damping == 0.0   # the torque source: none
