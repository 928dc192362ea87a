"""The linear-solver seam (linsolve.py): dense LU against scipy.linalg.lu_factor/lu_solve, and
a second solver swapped in through the seam giving the same run."""

import numpy as np
import pytest
import scipy.linalg

from fmbs.integrate import BDF, solve_dae, solve_dae_jit
from fmbs.integrate.linsolve import DENSE_LU, REFERENCE
from tests.integrate.test_solve_dae_jit import fun_ggl

STAT_KEYS = ("nfev", "njev", "nlu", "n_steps", "n_rejected")


@pytest.mark.parametrize("n", [1, 5, 40, 130])
def test_dense_lu_against_scipy(n):
    # The same LAPACK routines (dgetrf/dgetrs) as scipy's lu_factor/lu_solve: factors,
    # pivots (LAPACK's 1-based) and solution equal to the last bit.
    rng = np.random.default_rng(n)
    J = rng.standard_normal((n, n)) + n * np.eye(n)
    b = rng.standard_normal(n)
    A = np.ascontiguousarray(J.T)       # the seam's storage: column-major J
    fw, iw = DENSE_LU.work_arrays(n)
    assert DENSE_LU.factor(A, fw, iw) == 0
    lu, piv = scipy.linalg.lu_factor(J)
    np.testing.assert_array_equal(A.T, lu)
    np.testing.assert_array_equal(iw - 1, piv)
    x = b.copy()
    DENSE_LU.solve(A, fw, iw, x)
    np.testing.assert_array_equal(x, scipy.linalg.lu_solve((lu, piv), b))
    np.testing.assert_allclose(J @ x, b, rtol=0, atol=1e-12 * n)


def test_dense_lu_reports_the_zero_pivot():
    J = np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]])   # rank 2
    A = np.ascontiguousarray(J.T)
    fw, iw = DENSE_LU.work_arrays(3)
    assert DENSE_LU.factor(A, fw, iw) == 2      # U[1, 1] = 0: column 1 (1-based 2)


def test_reference_solver_solves():
    rng = np.random.default_rng(7)
    J = rng.standard_normal((6, 6)) + 6 * np.eye(6)
    b = rng.standard_normal(6)
    A = np.ascontiguousarray(J.T)
    fw, iw = REFERENCE.work_arrays(6)
    assert REFERENCE.factor(A, fw, iw) == 0
    x = b.copy()
    REFERENCE.solve(A, fw, iw, x)
    np.testing.assert_allclose(x, np.linalg.solve(J, b), rtol=1e-14)


def initial_ggl(theta0=0.5, g=9.81):
    x, y = np.sin(theta0), -np.cos(theta0)
    lam = g * np.cos(theta0)
    return (np.array([x, y, 0.0, 0.0, lam, 0.0]),
            np.array([0.0, 0.0, -x * lam, -g - y * lam, 0.0, 0.0]))


def test_second_solver_through_the_seam_gives_the_same_run():
    # numpy.linalg.solve (LAPACK gesv: the same getrf/getrs, on a copy) in place of the LU
    # kept across steps: the same steps, Jacobians and factorisations, outputs equal to
    # rounding (measured: identical). The GGL pendulum with index-2 scaling, the most
    # step-sensitive problem of these tests (error-test failures; 1e-10 relative).
    z0, zp0 = initial_ggl()
    opts = dict(args=np.array([9.81]), rtol=1e-8, atol=1e-10,
                index2=np.array([False] * 4 + [True] * 2))
    lu = solve_dae_jit(fun_ggl, (0.0, 2.0), z0, zp0, **opts)
    ref = solve_dae_jit(fun_ggl, (0.0, 2.0), z0, zp0, linear_solver=REFERENCE, **opts)
    assert lu.success and lu.stats["n_error_test_failures"] > 0
    assert {k: lu.stats[k] for k in STAT_KEYS} == {k: ref.stats[k] for k in STAT_KEYS}
    np.testing.assert_array_equal(lu.t, ref.t)
    np.testing.assert_allclose(lu.y, ref.y, rtol=1e-10, atol=1e-12)
    # Python callables go through the same seam.
    res = solve_dae(lambda t, y, yp: yp + y, (0.0, 1.0), np.ones(2), -np.ones(2),
                    linear_solver=REFERENCE)
    np.testing.assert_allclose(res.y[-1], np.exp(-1.0), rtol=1e-5)


def test_bad_linear_solver():
    with pytest.raises(ValueError, match="`linear_solver`"):
        BDF(lambda t, y, yp: yp + y, 0.0, [1.0], [-1.0], 1.0, linear_solver="umfpack")
