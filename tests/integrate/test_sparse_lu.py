"""The sparse LU of the seam (sparse_lu.py) against LAPACK (numpy.linalg.solve) on sparse
saddle-point matrices, its fill against SuperLU's in the same column order, and a BDF run
through it as accurate as through the dense LU."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from fmbs.integrate import solve_dae_jit
from fmbs.integrate.sparse_lu import _layout, column_order, sparse_lu
from tests.integrate.test_linsolve import initial_ggl
from tests.integrate.test_solve_dae_jit import fun_ggl


def saddle(n, m, seed):
    """A sparse (n + m)² matrix [[K, C^T], [C, 0]] of a constrained mechanism: K banded
    (a chain of springs and masses) with entries over six decades, C a few constraint rows;
    the zero diagonal block forces off-diagonal pivots."""
    rng = np.random.default_rng(seed)
    K = np.diag(10.0 ** rng.uniform(0, 6, n))
    for k in (1, 3):
        off = rng.standard_normal(n - k) * 10.0 ** rng.uniform(0, 4, n - k)
        K += np.diag(off, k) + np.diag(0.5 * off, -k)
    C = np.zeros((m, n))
    for i in range(m):
        C[i, rng.choice(n, 3, replace=False)] = rng.standard_normal(3)
    return np.block([[K, C.T], [C, np.zeros((m, m))]])


def factor_and_solve(J, order, b):
    n = J.shape[0]
    solver = sparse_lu(order)
    A = np.ascontiguousarray(J.T)       # the seam's storage: column-major J
    fw, iw = solver.work_arrays(n)
    info = solver.factor(A, fw, iw)
    x = b.copy()
    if info == 0:
        solver.solve(A, fw, iw, x)
    _, lp, up, _, _ = _layout(n)
    return info, x, int(iw[lp + n] + iw[up + n] + n)


@pytest.mark.parametrize("n, m", [(1, 0), (12, 3), (150, 30)])
def test_sparse_lu_against_lapack(n, m):
    # LAPACK's LU with partial pivoting (numpy.linalg.solve) on the same matrix: the relative
    # residual of both is at the rounding of the condition number (tolerance: 1e3 eps cond).
    J = saddle(n, m, n) if n > 1 else np.array([[3.0]])
    b = np.random.default_rng(1).standard_normal(n + m)
    x_ref = np.linalg.solve(J, b)
    cond = np.linalg.cond(J)
    for order in (None, column_order(J)):
        info, x, _ = factor_and_solve(J, order, b)
        assert info == 0
        err = np.linalg.norm(x - x_ref) / np.linalg.norm(x_ref)
        assert err < 1e3 * np.finfo(float).eps * cond


def test_fill_is_superlus_in_the_colamd_order():
    # SuperLU (scipy's splu, COLAMD, partial pivoting with diagonal preference) keeps the fill
    # of the order; ours in the same order within 20 % of its nonzeros (the pivots may differ).
    J = saddle(150, 30, 5)
    lu = spl.splu(sp.csc_matrix(J), permc_spec="COLAMD", diag_pivot_thresh=0.1)
    _, _, nnz = factor_and_solve(J, column_order(J), np.ones(180))
    superlu = lu.L.nnz + lu.U.nnz - 180      # SuperLU stores L's unit diagonal
    assert nnz < 1.2 * superlu
    assert nnz < 0.5 * np.count_nonzero(np.linalg.inv(J))   # far from dense


def test_singular_column_is_reported():
    J = np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]])   # rank 2
    info, _, _ = factor_and_solve(J, None, np.ones(3))
    assert info == 2        # the second column has no nonzero pivot left


def test_bad_order():
    with pytest.raises(ValueError, match="permutation"):
        sparse_lu([0, 0, 1])
    with pytest.raises(ValueError, match="column order has 3 entries"):
        sparse_lu([0, 2, 1]).work_arrays(4)


def test_bdf_run_through_the_sparse_lu_is_as_accurate_as_the_dense_one():
    # The GGL pendulum (index-2 scaling, error-test failures) against a run at rtol 1e-12:
    # the solves differ from LAPACK's in the last bits, which moves the step sequence after
    # ~15 steps (measured), so not the steps but the accuracy is compared: the error at t = 2 s
    # within 10 rtol for both (measured 3.3 / 2.8 rtol at 1e-6, 1.8 / 3.0 rtol at 1e-7).
    z0, zp0 = initial_ggl()
    opts = dict(args=np.array([9.81]), index2=np.array([False] * 4 + [True] * 2))
    ref = solve_dae_jit(fun_ggl, (0.0, 2.0), z0, zp0, rtol=1e-12, atol=1e-14, **opts)
    for rtol in (1e-6, 1e-7):
        for solver in (None, sparse_lu()):
            r = solve_dae_jit(fun_ggl, (0.0, 2.0), z0, zp0, rtol=rtol, atol=1e-2 * rtol,
                              linear_solver=solver, **opts)
            assert r.success and r.stats["n_error_test_failures"] > 0
            assert np.abs(r.y[-1, :4] - ref.y[-1, :4]).max() < 10 * rtol
