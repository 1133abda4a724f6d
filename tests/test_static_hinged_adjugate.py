"""The static-hinged fit's 3 x 3 adjugate (all cofactors at once) against the cofactor loop it
replaced (the same numbers, bit for bit) and against ``det(M) inv(M)``."""

import numpy as np

from flexarm.equivalent.methods.static_hinged import _adjugate3


def adjugate_one_by_one(M):
    c = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            minor = np.delete(np.delete(M, i, 0), j, 1)
            c[i, j] = (-1) ** (i + j) * (minor[0, 0] * minor[1, 1] - minor[0, 1] * minor[1, 0])
    return c.T


def test_adjugate_is_the_cofactor_loops_and_det_times_inverse():
    rng = np.random.default_rng(7)
    for _ in range(200):
        M = rng.normal(size=(3, 3)) * 10.0 ** rng.uniform(-3, 3)
        M = M + M.T if rng.uniform() < 0.5 else M     # the fit's matrices are symmetric
        adj = _adjugate3(M)
        assert np.array_equal(adj, adjugate_one_by_one(M))
        np.testing.assert_allclose(adj @ M, np.linalg.det(M) * np.eye(3), atol=1e-12 * np.max(np.abs(M)) ** 2)
        np.testing.assert_allclose(adj, np.linalg.det(M) * np.linalg.inv(M), rtol=1e-8,
                                   atol=1e-9 * np.max(np.abs(M)) ** 2)


def test_adjugate_of_a_singular_matrix():
    M = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.5, -1.0, 2.0]])   # rank 2: adj has rank 1
    adj = _adjugate3(M)
    assert np.array_equal(adj, adjugate_one_by_one(M))
    assert np.linalg.matrix_rank(adj) == 1
    np.testing.assert_allclose(adj @ M, np.zeros((3, 3)), atol=1e-12)
