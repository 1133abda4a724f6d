"""The flat output: its defining conditions, the input map, and the maps back to the angles."""


import control as ct
import numpy as np
import pytest
import scipy.signal as signal

from flexarm.errors import ConfigError, NotFlatError
from flexarm.flatness import flat_output
from flexarm.linear import LinearModel
from models import three_rod_model


def random_model(seed, n=3):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, n))
    Y = rng.normal(size=(n, n))
    M = X @ X.T + n * np.eye(n)
    K = Y @ Y.T + 0.5 * np.eye(n)
    B = rng.normal(size=n)
    return LinearModel(M, np.zeros((n, n)), K, B, np.eye(n))


@pytest.fixture(scope="module")
def paper_equivalent(paper_arm):
    from flexarm.equivalent import fit_equivalent

    return fit_equivalent(paper_arm).linear


def _models(paper_equivalent):
    return {
        "hand": three_rod_model()[0],
        "hand_soft": three_rod_model(k=(80.0, 40.0))[0],
        "random0": random_model(0),
        "random1": random_model(1),
        "random4dof": random_model(2, n=4),
        "paper": paper_equivalent,
    }


MODEL_NAMES = ["hand", "hand_soft", "random0", "random1", "random4dof", "paper"]


@pytest.fixture(params=MODEL_NAMES)
def model(request, paper_equivalent):
    return _models(paper_equivalent)[request.param]


def test_input_appears_only_in_the_top_derivative(model):
    f = flat_output(model)
    A = np.linalg.solve(model.M, model.K)
    b = np.linalg.solve(model.M, model.B)
    n = model.n
    for k in range(n - 1):
        Akb = np.linalg.matrix_power(A, k) @ b
        assert abs(f.c @ Akb) < 1e-12 * np.linalg.norm(f.c) * np.linalg.norm(Akb)
    top = np.linalg.matrix_power(A, n - 1) @ b
    assert abs(f.c @ top) > 1e-3 * np.linalg.norm(f.c) * np.linalg.norm(top)


def test_transfer_function_has_no_zeros_and_full_relative_degree(model):
    f = flat_output(model)
    A, Bs, Cs, _ = model.state_space()
    A = A.copy()
    A[model.n:, model.n:] = 0.0  # the flat output is of the undamped model
    num, den = signal.ss2tf(A, Bs, (f.c @ Cs[: model.n])[None, :], np.zeros((1, 1)))
    num = np.trim_zeros(np.where(np.abs(num[0]) < 1e-9 * np.max(np.abs(num[0])), 0.0, num[0]), "f")
    assert len(num) == 1  # constant numerator: no zeros
    assert len(den) - len(num) == 2 * model.n  # relative degree 2n
    # and it is 1 / (a_2n s^2n + ... + a0)
    ours = np.zeros(2 * model.n + 1)
    ours[::-2] = f.a
    np.testing.assert_allclose(den / num[0], ours, rtol=1e-7, atol=1e-9 * np.max(np.abs(ours)))
    sys = ct.ss(A, Bs, (f.c @ Cs[: model.n])[None, :], 0)
    zeros = ct.zeros(sys)  # Rosenbrock-pencil zeros (python-control, independent of ss2tf)
    # zeros at infinity come back as nan/inf or as huge round-off values: none may lie within
    # 100x the largest pole magnitude
    finite = zeros[np.isfinite(zeros)]
    assert np.all(np.abs(finite) > 100 * np.max(np.abs(sys.poles())))


def _smooth_signal(seed):
    rng = np.random.default_rng(seed)
    amp, w, ph = rng.normal(size=4) * 0.01, rng.uniform(0.3, 3.0, 4), rng.uniform(0, 2 * np.pi, 4)

    def deriv(t, k):
        # d^k/dt^k of sum amp sin(w t + ph)
        return np.sum(amp * w**k * np.sin(w * np.asarray(t)[..., None] + ph + k * np.pi / 2), axis=-1)

    return deriv


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_smooth_F_through_the_maps_satisfies_the_equations_of_motion(model, seed):
    f = flat_output(model)
    n = model.n
    d = _smooth_signal(seed)
    t = np.linspace(0.0, 5.0, 101)
    q = f.angles(np.stack([d(t, 2 * k) for k in range(n)], axis=-1))
    qdd = f.accelerations(np.stack([d(t, 2 * k + 2) for k in range(n)], axis=-1))
    u = f.input(np.stack([d(t, 2 * k) for k in range(n + 1)], axis=-1))
    res = qdd @ model.M.T + q @ model.K.T - np.outer(u, model.B)
    scale = np.abs(qdd @ model.M.T).max() + np.abs(q @ model.K.T).max()
    assert np.abs(res).max() < 1e-9 * scale
    np.testing.assert_allclose(f.value(q), d(t, 0), atol=1e-12)
    # rates from the odd derivatives agree with a finite difference of the angles
    h = 1e-5
    qp = f.angles(np.stack([d(t + h, 2 * k) for k in range(n)], -1))
    qm = f.angles(np.stack([d(t - h, 2 * k) for k in range(n)], -1))
    rates = f.rates(np.stack([d(t, 2 * k + 1) for k in range(n)], -1))
    np.testing.assert_allclose(rates, (qp - qm) / (2 * h), rtol=1e-5, atol=1e-8 * np.abs(rates).max())


@pytest.mark.parametrize("normalisation, check", [
    ("sum", lambda c: np.sum(c) - 1.0),
    ("norm", lambda c: np.linalg.norm(c) - 1.0),
    ("last", lambda c: c[-1] - 1.0),
])
def test_normalisations_scale_c_but_not_the_model_term(normalisation, check):
    model = three_rod_model()[0]
    ref = flat_output(model, "sum")
    f = flat_output(model, normalisation)
    assert abs(check(f.c)) < 1e-12
    assert f.model_term == pytest.approx(ref.model_term, rel=1e-10)
    # c and the coefficients scale together: a / c-scale is invariant
    s = f.c[0] / ref.c[0]
    np.testing.assert_allclose(f.a * s, ref.a, rtol=1e-10)
    assert f.b0 * s == pytest.approx(ref.b0, rel=1e-10) or f.b0 == pytest.approx(ref.b0 * s, rel=1e-10)
    np.testing.assert_allclose(f.c / s, ref.c, rtol=1e-10)


def test_p_is_the_tip_weight_with_unit_sum():
    f = flat_output(three_rod_model()[0], "norm")
    assert f.p == pytest.approx(f.c[2] / f.c.sum())


@pytest.mark.parametrize("M, K, B, match", [
    (np.eye(3), np.diag([1.0, 2.0, 2.0]), np.array([1.0, 1.0, 1.0]), "not controllable"),  # repeated mode
    (np.eye(3), np.diag([1.0, 2.0, 3.0]), np.array([1.0, 1.0, 0.0]), "not controllable"),   # mode 3 unreached
    (np.eye(3), np.eye(3), np.zeros(3), "does not act"),
    (np.diag([1.0, 1.0, 0.0]), np.eye(3), np.ones(3), "singular"),
])
def test_not_flat_models_raise(M, K, B, match):
    model = LinearModel(M, np.zeros((3, 3)), K, B, np.eye(3))
    with pytest.raises(NotFlatError, match=match):
        flat_output(model)


def test_bad_normalisation_is_a_config_error():
    with pytest.raises(ConfigError, match="normalisation.*one of sum, norm, last"):
        flat_output(three_rod_model()[0], "tip")
