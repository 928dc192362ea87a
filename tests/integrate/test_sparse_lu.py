"""The sparse LU of the seam (sparse_lu.py) against LAPACK (numpy.linalg.solve) on sparse
saddle-point matrices given as entry lists with repeated positions, its fill against SuperLU's
on the same pivot sequence, and its error reports."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from fmbs.integrate import solve_dae_jit
from fmbs.integrate.sparse_lu import FACTORS, FULL, NONE, REFACTORED, _offsets, sparse_lu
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


def entries(J, seed=0):
    """J's nonzeros as an entry list, each split into two entries of one position (the sum
    is J) in a shuffled order, as jacobian_coo.py emits repeated positions."""
    r, c = np.nonzero(J)
    v = J[r, c]
    w = np.random.default_rng(seed).uniform(0.2, 0.8, v.size)
    rows, cols, vals = np.r_[r, r], np.r_[c, c], np.r_[w * v, (1 - w) * v]
    p = np.random.default_rng(seed + 1).permutation(rows.size)
    return rows[p], cols[p], vals[p]


def factor_and_solve(J, b):
    n = J.shape[0]
    rows, cols, vals = entries(J)
    solver = sparse_lu(n, rows, cols, vals)
    A = solver.matrix(n)
    A[0] = vals
    fw, iw = solver.work_arrays(n)
    info = solver.factor(A, fw, iw)
    x = b.copy()
    if info == 0:
        solver.solve(A, fw, iw, x)
    o = _offsets(iw)
    return info, x, int(iw[o[10] + n] + iw[o[11] + n] - n), iw[o[9]:o[9] + n], solver.order


@pytest.mark.parametrize("n, m", [(1, 0), (12, 3), (150, 30)])
def test_sparse_lu_against_lapack(n, m):
    # LAPACK's LU with partial pivoting (numpy.linalg.solve) on the same matrix: the relative
    # error of ours is at the rounding of the condition number (tolerance: 1e3 eps cond).
    J = saddle(n, m, n) if n > 1 else np.array([[3.0]])
    b = np.random.default_rng(1).standard_normal(n + m)
    x_ref = np.linalg.solve(J, b)
    info, x, _, _, _ = factor_and_solve(J, b)
    assert info == 0
    err = np.linalg.norm(x - x_ref) / np.linalg.norm(x_ref)
    assert err < 1e3 * np.finfo(float).eps * np.linalg.cond(J)


def test_fill_is_superlus_on_the_same_pivots():
    # SuperLU (scipy's splu) without pivoting on the rows and columns in our pivot sequence
    # has the fill of that sequence: ours (Gilbert-Peierls' symbolic reach) within 1 % of it
    # (SuperLU's supernodes may store a few more), and far from the dense inverse.
    J = saddle(150, 30, 5)
    _, _, nnz, pinv, order = factor_and_solve(J, np.ones(180))
    P = sp.csc_matrix(J)[np.argsort(pinv)][:, order]
    lu = spl.splu(sp.csc_matrix(P), permc_spec="NATURAL", diag_pivot_thresh=0.0,
                  options=dict(SymmetricMode=True))
    superlu = lu.L.nnz + lu.U.nnz - 180      # SuperLU stores L's unit diagonal
    assert abs(nnz - superlu) <= 0.01 * superlu
    assert nnz < 0.5 * np.count_nonzero(np.linalg.inv(J))


def test_singular_column_is_reported():
    J = np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]])   # rank 2
    info, _, _, _, order = factor_and_solve(J, np.ones(3))
    assert info in (1, 2)       # the second of columns 0, 1 has no nonzero pivot left
    assert list(order).index(info - 1) > list(order).index(1 - (info - 1))


def test_bad_input():
    with pytest.raises(ValueError, match="one length"):
        sparse_lu(3, [0, 1], [0])
    with pytest.raises(ValueError, match=r"lie in 0\.\.2"):
        sparse_lu(3, [0, 3], [0, 1])
    with pytest.raises(ValueError, match="made for 3 unknowns"):
        sparse_lu(3, [0, 1, 2], [0, 1, 2]).work_arrays(4)
    with pytest.raises(ValueError, match="`values` must have 3 entries"):
        sparse_lu(3, [0, 1, 2], [0, 1, 2], np.ones(2))


def test_sparse_lu_needs_a_jacobian():
    # finite differences fill an n × n matrix: the sparse LU's entry list needs `jac`
    z0, zp0 = initial_ggl()
    solver = sparse_lu(6, np.arange(6), np.arange(6))
    with pytest.raises(ValueError, match="needs `jac`"):
        solve_dae_jit(fun_ggl, (0.0, 1.0), z0, zp0, args=np.array([9.81]),
                      linear_solver=solver)


def _factors(fw, iw):
    """The pivot sequence and the factors' arrays (pinv, Lp, Up, Li, Ui, Lx, Ux)."""
    n, _, nnz, capl, _, _, _, _, _, o_pinv, o_lp, o_up, o_li, o_ui, _, _ = _offsets(iw)
    lnz, unz = iw[o_lp + n], iw[o_up + n]
    lx0 = nnz + n
    ux0 = lx0 + capl
    return (iw[o_pinv:o_pinv + n].copy(), iw[o_lp:o_lp + n + 1].copy(),
            iw[o_up:o_up + n + 1].copy(), iw[o_li:o_li + lnz].copy(),
            iw[o_ui:o_ui + unz].copy(), fw[lx0:lx0 + lnz].copy(), fw[ux0:ux0 + unz].copy())


@pytest.mark.parametrize("scale, path", [(1e-6, REFACTORED), (1e-3, FULL), (None, FULL)])
def test_second_factorization_equals_a_first_one(scale, path):
    # Reference: the factorization of the second matrix in fresh work arrays. Factored after
    # the first matrix, in its work arrays, the factors are the same bit for bit: the pivots
    # kept where threshold pivoting chooses them again (entries perturbed by 1e-6 of their
    # values: REFACTORED, the pivots of the first matrix; by 1e-3, two of the 180 pivots
    # change: near ties), a new factorization where it does
    # not (the constraint couplings scaled by random factors over four decades: FULL, other
    # pivots).
    J1 = saddle(150, 30, 7)
    rng = np.random.default_rng(3)
    if scale is None:
        J2 = J1.copy()
        J2[:150, 150:] *= 10.0 ** rng.uniform(-2, 2, (150, 30))
        J2[150:, :150] = J2[:150, 150:].T
    else:
        J2 = J1 * (1 + scale * rng.standard_normal(J1.shape))
    rows, cols, _ = entries(J1)
    solver = sparse_lu(180, rows, cols)
    position = cols * 180 + rows
    share = 1.0 / np.bincount(position)[position]   # each position listed twice

    def factor(J, fw, iw):
        A = solver.matrix(180)
        A[0] = J[rows, cols] * share
        return solver.factor(A, fw, iw), A

    fw1, iw1 = solver.work_arrays(180)
    assert factor(J1, fw1, iw1)[0] == 0 and iw1[FACTORS] == FULL
    pivots1 = _factors(fw1, iw1)[0]
    fw, iw = fw1, iw1
    info, A = factor(J2, fw, iw)
    assert info == 0 and iw[FACTORS] == path
    fw_ref, iw_ref = solver.work_arrays(180)
    assert factor(J2, fw_ref, iw_ref)[0] == 0 and iw_ref[FACTORS] == FULL
    for a, b in zip(_factors(fw, iw), _factors(fw_ref, iw_ref)):
        assert np.array_equal(a, b)
    assert np.array_equal(_factors(fw, iw)[0], pivots1) == (path == REFACTORED)
    b = np.random.default_rng(2).standard_normal(180)
    x = b.copy()
    solver.solve(A, fw, iw, x)
    assert np.linalg.norm(x - np.linalg.solve(J2, b)) < 1e-8 * np.linalg.norm(x)


def test_singular_after_a_factorization_is_reported():
    # the refactorization finds no pivot in the rank-2 matrix and the full one reports it
    J1 = np.array([[1.0, 2.0, 0.0], [2.0, 5.0, 0.0], [0.0, 0.0, 1.0]])
    J2 = np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]])
    r, c = np.nonzero(J1)
    solver = sparse_lu(3, r, c, J1[r, c])
    fw, iw = solver.work_arrays(3)
    A = solver.matrix(3)
    A[0] = J1[r, c]
    assert solver.factor(A, fw, iw) == 0
    A[0] = J2[r, c]
    assert solver.factor(A, fw, iw) in (1, 2) and iw[FACTORS] == NONE
    A[0] = J1[r, c]
    assert solver.factor(A, fw, iw) == 0 and iw[FACTORS] == FULL
