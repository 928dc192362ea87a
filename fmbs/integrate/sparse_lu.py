"""Sparse LU of the iteration matrix for the linear-solver seam (linsolve.py).

The multibody iteration matrix ``J = dF/dy + cj dF/dy'`` is sparse: 3 323 nonzeros of
438² = 191 844 (1.7 %) for the ICE-1 coach on its flexible track (models/ice1_coach.py), and
its LU has 6 674 with a fill-reducing column order (SuperLU's COLAMD). Dense LAPACK spends
O(n³) on the factors and O(n²) on each of the Newton iteration's solves; this solver spends
O(n²) simple operations on a factorization (a scan of the dense matrix the seam hands over)
and O(nnz(L + U)) on a solve.

The factorization is the left-looking LU of Gilbert & Peierls [1]_ (column by column: a
sparse triangular solve with the columns of L computed so far, then threshold partial
pivoting), here without the depth-first search of the reach, each column's update scanning
the earlier columns in their order. The pivot is the entry in the column's own row (its
"diagonal", which keeps the pattern and the fill of the order) when its magnitude is at
least ``DIAGONAL_PIVOT_THRESHOLD`` times the column's largest candidate, else the largest
(threshold pivoting, Duff, Erisman & Reid [2]_ §7.8; SuperLU's ``diag_pivot_thresh``).

The column order is given when the solver is made (`sparse_lu(order)`), e.g. SuperLU's COLAMD
order of the matrix's pattern (`column_order`); it only decides the fill, not the result.

References
----------
.. [1] J. R. Gilbert, T. Peierls, "Sparse partial pivoting in time proportional to
       arithmetic operations", SIAM J. Sci. Stat. Comput. 9 (1988), 862-874.
.. [2] I. S. Duff, A. M. Erisman, J. K. Reid, "Direct Methods for Sparse Matrices", 2nd ed.,
       Oxford 2017.
"""

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from numba import njit

from .linsolve import LinearSolver

#: A column's own-row entry is its pivot while |a_jj| >= this times the largest candidate.
DIAGONAL_PIVOT_THRESHOLD = 1.0

# int32 work ``iw``: the column order, the pivot rows, the row -> step map, the column
# pointers of L and U, then the row (L) and step (U) indices. float ``fw``: the work column,
# U's diagonal, then the values of L and U.
@njit(cache=True)
def _layout(n):
    """(capacity of L and of U, offsets of L's and U's column pointers and indices in iw)."""
    cap = n * (n - 1) // 2 + 1     # off-diagonal entries of a triangle, at most
    lp = 3 * n
    up = lp + n + 1
    li = up + n + 1
    return cap, lp, up, li, li + cap


@njit(cache=True)
def sparse_factor(A, fw, iw):
    """LU of J (column-major in ``A``, ``A[j, i] = J[i, j]``) into ``fw``, ``iw``: the
    seam's ``factor``; 0, or ``k + 1`` when the k-th column of the order has no nonzero
    candidate pivot (structurally or numerically singular)."""
    n = A.shape[0]
    cap, lp, up, li, ui = _layout(n)
    x = fw[0:n]
    udiag = fw[n:2 * n]
    lx0 = 3 * n
    ux0 = lx0 + cap
    order = iw[0:n]
    prow = iw[n:2 * n]
    pinv = iw[2 * n:3 * n]
    rows = np.empty(n, dtype=np.int32)      # the rows of x's pattern
    mark = np.full(n, -1, dtype=np.int32)   # mark[i] = k: row i is in column k's pattern
    for i in range(n):
        pinv[i] = -1
        x[i] = 0.0
    nl = 0
    nu = 0
    iw[lp] = 0
    iw[up] = 0
    for k in range(n):
        c = order[k]
        m = 0
        for i in range(n):
            a = A[c, i]
            if a != 0.0:
                x[i] = a
                rows[m] = i
                mark[i] = k
                m += 1
        # x <- L^-1 x over the earlier columns, in their order (a nonzero made by a column
        # lies in a row pivoted later or not yet: the sequential scan is a topological order)
        for s in range(k):
            r = prow[s]
            v = x[r]
            if v != 0.0:
                iw[ui + nu] = s
                fw[ux0 + nu] = v
                nu += 1
                for e in range(iw[lp + s], iw[lp + s + 1]):
                    i = iw[li + e]
                    if mark[i] != k:
                        rows[m] = i
                        mark[i] = k
                        m += 1
                    x[i] -= fw[lx0 + e] * v
        big = 0.0
        p = -1
        for t in range(m):
            i = rows[t]
            if pinv[i] < 0 and abs(x[i]) > big:
                big = abs(x[i])
                p = i
        if p < 0 or not big > 0.0:
            return np.int64(k + 1)
        if pinv[c] < 0 and abs(x[c]) >= DIAGONAL_PIVOT_THRESHOLD * big:
            p = c
        piv = x[p]
        udiag[k] = piv
        prow[k] = p
        pinv[p] = k
        for t in range(m):
            i = rows[t]
            if pinv[i] < 0 and x[i] != 0.0:
                iw[li + nl] = i
                fw[lx0 + nl] = x[i] / piv
                nl += 1
            x[i] = 0.0
        iw[lp + k + 1] = nl
        iw[up + k + 1] = nu
    return np.int64(0)


@njit(cache=True)
def sparse_solve(A, fw, iw, b):
    """``b <- J^-1 b`` from the factors of `sparse_factor` (the seam's ``solve``)."""
    n = A.shape[0]
    cap, lp, up, li, ui = _layout(n)
    udiag = fw[n:2 * n]
    z = fw[2 * n:3 * n]
    lx0 = 3 * n
    ux0 = lx0 + cap
    order = iw[0:n]
    prow = iw[n:2 * n]
    for k in range(n):          # L z = P b, columnwise
        zk = b[prow[k]]
        z[k] = zk
        if zk != 0.0:
            for e in range(iw[lp + k], iw[lp + k + 1]):
                b[iw[li + e]] -= fw[lx0 + e] * zk
    for k in range(n - 1, -1, -1):   # U w = z, columnwise
        wk = z[k] / udiag[k]
        z[k] = wk
        if wk != 0.0:
            for e in range(iw[up + k], iw[up + k + 1]):
                z[iw[ui + e]] -= fw[ux0 + e] * wk
    for k in range(n):
        b[order[k]] = z[k]


def _sparse_workspace(n):
    cap = n * (n - 1) // 2 + 1
    return 3 * n + 2 * cap, 5 * n + 2 + 2 * cap


def column_order(pattern):
    """SuperLU's COLAMD column order of the n × n matrix ``pattern`` (its nonzeros count)."""
    pattern = np.asarray(pattern)
    if pattern.ndim != 2 or pattern.shape[0] != pattern.shape[1]:
        raise ValueError(f"`pattern` must be a square matrix, got shape {pattern.shape}.")
    S = sp.csc_matrix((pattern != 0).astype(float) + sp.eye(pattern.shape[0]))
    # scipy's perm_c maps a column to its position (A Pc, Pc[i, perm_c[i]] = 1): the order is
    # its inverse
    return np.argsort(spl.splu(S, permc_spec="COLAMD").perm_c).astype(np.int32)


class SparseLU(LinearSolver):
    """The sparse LU as a `linsolve.LinearSolver` with its column order in the work arrays."""

    def work_arrays(self, n):
        if self.order is not None and self.order.size != n:
            raise ValueError(f"the sparse LU's column order has {self.order.size} entries, "
                             f"the matrix {n} columns.")
        fw, iw = LinearSolver.work_arrays(self, n)
        iw[:n] = np.arange(n) if self.order is None else self.order
        return fw, iw


def sparse_lu(order=None):
    """The sparse LU solver with the column ``order`` (a permutation of 0..n-1, e.g.
    `column_order`; None: the natural order)."""
    if order is not None:
        order = np.asarray(order)
        n = order.size
        if order.ndim != 1 or not np.array_equal(np.sort(order), np.arange(n)):
            raise ValueError("`order` must be a permutation of 0..n-1.")
    solver = SparseLU("sparse LU (left-looking, threshold pivoting)", sparse_factor,
                      sparse_solve, _sparse_workspace)
    solver.order = order
    return solver
