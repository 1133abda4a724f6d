"""The damping models of the linear test arm, against closed forms."""

import numpy as np
import pytest

from flexarm.errors import ConfigError
from flexarm.plant import build_linearised_arm, calibrate_modal_damping
from flexarm.plant.damping import calibrate_damping
from flexarm.plant.damping_models import DampingModel, damping_matrix, with_damping


def _ratios(test_arm, count=3):
    lam = np.linalg.eigvals(test_arm.linear.state_space()[0])
    lam = lam[np.imag(lam) > 0]
    lam = lam[np.argsort(np.abs(lam))][:count]
    return -np.real(lam) / np.abs(lam), np.abs(lam)


def test_modal_is_the_shipped_matrix(paper_arm):
    plant = build_linearised_arm(paper_arm, "locked")
    C = damping_matrix(plant, DampingModel("modal", paper_arm.modal_damping))
    np.testing.assert_allclose(C, plant.linear.C, atol=1e-12 * np.max(np.abs(plant.linear.C)))


@pytest.mark.parametrize("formulation", ["hermite", "angle"])
def test_kelvin_voigt_is_stiffness_proportional_on_a_straight_beam(paper_arm, formulation):
    """Without sag (gravity near zero) the clamped beam's ``C = beta K``: ``zeta_n = beta omega_n / 2``."""
    arm = paper_arm.with_elevation_deg(0.0)
    arm = type(arm)(**{**arm.__dict__, "gravity": 1e-9})
    plant = build_linearised_arm(arm, "torque", formulation=formulation)
    beta = 2e-3
    K = np.asarray(plant.linear.K)[1:, 1:]
    C = damping_matrix(plant, DampingModel("kelvin_voigt", beta))
    np.testing.assert_allclose(C[1:, 1:], beta * K, rtol=1e-6, atol=1e-9 * np.max(np.abs(K)))
    assert np.all(C[0] == 0.0)


def test_rayleigh_has_the_same_ratio_on_modes_1_and_2(paper_arm):
    arm = type(paper_arm)(**{**paper_arm.__dict__, "gravity": 1e-9})
    plant = build_linearised_arm(arm, "torque")
    Kb, Mb = np.asarray(plant.linear.K)[1:, 1:], np.asarray(plant.linear.M)[1:, 1:]
    from scipy.linalg import eigh
    lam, Phi = eigh(Kb, Mb)
    C = damping_matrix(plant, DampingModel("rayleigh", 0.01))[1:, 1:]
    modal = np.diag(Phi.T @ C @ Phi) / (2.0 * np.sqrt(lam))
    np.testing.assert_allclose(modal[:2], 0.01, rtol=1e-9)
    assert modal[2] > 0.01


@pytest.mark.slow
def test_calibrations_agree_with_the_shipped_one(paper_arm):
    """The modal calibration with the impact fixed lands within 1 % of the shipped calibration (which
    resizes the impact at each ratio); kelvin_voigt damps mode 1 alike and the higher modes more."""
    shipped = calibrate_modal_damping(paper_arm).modal_ratio
    modal = calibrate_damping(paper_arm, "modal")
    kv = calibrate_damping(paper_arm, "kelvin_voigt")
    assert modal.coefficient == pytest.approx(shipped, rel=0.01)
    zm, _ = _ratios(with_damping(build_linearised_arm(paper_arm, "locked"), modal))
    zk, _ = _ratios(with_damping(build_linearised_arm(paper_arm, "locked"), kv))
    assert zk[0] == pytest.approx(zm[0], rel=0.02)
    assert zk[1] > 4 * zm[1] and zk[2] > 8 * zm[2]


def test_bad_model():
    with pytest.raises(ConfigError, match="damping.model"):
        DampingModel("coulomb", 0.1)
    with pytest.raises(ConfigError, match="damping.modal"):
        DampingModel("modal", -0.1)
