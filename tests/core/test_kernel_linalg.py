"""fmbs.kernel_linalg.solve against LAPACK's dgesv (scipy.linalg.lapack, the routine numba's
np.linalg.solve calls): bit-identical, since it is dgetrf + dgetrs of the same library."""

import numpy as np
import pytest
from scipy.linalg import lapack

from fmbs.kernel_linalg import solve


@pytest.mark.parametrize("n", [1, 3, 7, 40])
def test_solve_is_dgesv(n):
    rng = np.random.default_rng(n)
    J = rng.standard_normal((n, n)) + n * np.eye(n) * (n % 2)  # with and without dominance
    b = rng.standard_normal(n)
    _, _, ref, info = lapack.dgesv(J, b)
    assert info == 0
    x = solve(J, b)
    np.testing.assert_array_equal(x, ref)  # same LAPACK routines: no rounding difference
    np.testing.assert_array_equal(solve(J.T, b), lapack.dgesv(J.T, b)[2])  # transposed view
    np.testing.assert_allclose(J @ x, b, rtol=0, atol=1e-12 * n)


def test_solve_errors():
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        solve(np.ones((2, 2)), np.ones(2))
    with pytest.raises(np.linalg.LinAlgError, match="NaN"):
        solve(np.array([[1.0, np.nan], [0.0, 1.0]]), np.ones(2))
    with pytest.raises(np.linalg.LinAlgError, match="NaN"):
        solve(np.eye(2), np.array([np.inf, 0.0]))
    with pytest.raises(np.linalg.LinAlgError, match="square"):
        solve(np.eye(2), np.ones(3))
    assert solve(np.zeros((0, 0)), np.zeros(0)).size == 0
