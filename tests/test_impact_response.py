"""The closed-form impact response's blocked evaluation against the direct one it replaced.

``reference_impact_response`` is :func:`flexarm.plant.impact_response` as it was before the
blocked evaluation (one complex exponential per eigenvalue and time), kept here verbatim.  The
two evaluate the same formula, so they agree to round-off: the sum over the modes cancels (the
modal terms are larger than the tip angle), so round-off is a few 1e-13 of the peak (both are
that far from the same formula evaluated in long double), and the tolerance is 1e-10 of the peak.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from flexarm.plant import HalfSineImpact, build_linearised_arm, impact_response, size_impact
from flexarm.plant.build import modal_arm


def reference_impact_response(test_arm, impact, t, outputs=(2,)):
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
        ta = tt[after][None, :] - T
        out[:, after] = np.real(C @ (zT[:, None] * np.exp(lam[:, None] * ta)))
    return out


ALL = (0, 1, 2, 3)


def assert_round_off(new, ref, rel=1e-10):
    assert new.shape == ref.shape
    scale = np.max(np.abs(ref), axis=1)
    assert np.all(scale > 0.0)
    err = np.max(np.abs(new - ref), axis=1)
    assert np.all(err <= rel * scale), err / scale


def sized(arm, root, ratio):
    arm = replace(modal_arm(arm), modal_damping=ratio)
    plant = build_linearised_arm(arm, root)
    impact = HalfSineImpact(1.0, arm.impact.duration, 0.0035, plant.force_position)
    return plant, size_impact(build_linearised_arm(arm, "locked"), impact, math.radians(9.0))


@pytest.mark.parametrize("arm_name", ["paper_arm", "other_arm"])
@pytest.mark.parametrize("ratio", [0.0033, 1e-4])
def test_the_calibrations_free_decay_agrees_with_the_direct_evaluation(request, arm_name, ratio):
    """The damping calibration's grid (225 s at 2 ms, the pulse's samples included), every output."""
    plant, impact = sized(request.getfixturevalue(arm_name), "locked", ratio)
    t = np.arange(0.0, 225.0, 2e-3)
    assert_round_off(impact_response(plant, impact, t, ALL), reference_impact_response(plant, impact, t, ALL))


@pytest.mark.parametrize("arm_name", ["paper_arm", "other_arm"])
def test_the_torque_driven_arm_agrees_with_the_direct_evaluation(request, arm_name):
    """The torque-driven arm (the elevated arm's unstable pole pair grows): a window late after the
    pulse, as the coefficient calibration takes it, and one from a start that is not 0."""
    plant, impact = sized(request.getfixturevalue(arm_name), "torque", 0.0033)
    assert np.max(np.linalg.eigvals(plant.state_space()[0]).real) > 0.0
    for t in (np.arange(2.0, 6.0, 2e-3), 0.7 + np.arange(0.0, 3.0, 1e-3)):
        assert_round_off(impact_response(plant, impact, t, ALL), reference_impact_response(plant, impact, t, ALL))


def test_times_off_a_uniform_grid_are_evaluated_one_by_one(other_arm):
    """Sorted random times, a grid with one time moved by 0.1 us (the blocked form would put it back on
    the grid: an error of 1e-7 w1 relative, above the tolerance), and a few times."""
    plant, impact = sized(other_arm, "locked", 0.0033)
    rng = np.random.default_rng(3)
    moved = np.arange(0.0, 20.0, 1e-3)
    moved[12345] += 1e-7
    for t in (np.sort(rng.uniform(0.0, 30.0, 5000)), moved, np.array([0.01, 0.5, 3.0])):
        assert_round_off(impact_response(plant, impact, t, ALL), reference_impact_response(plant, impact, t, ALL))
