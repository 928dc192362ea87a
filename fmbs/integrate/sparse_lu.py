"""Sparse LU of the iteration matrix for the linear-solver seam (linsolve.py), O(entries).

The matrix comes as a list of entries in a fixed order (fmbs/jacobian_coo.py): the seam's
``A`` is then (1 × entries), and ``factor`` first sums the entries into the compressed
columns (CSC) of the pattern, ``slot[e]`` being entry e's position. The pattern, the slots,
the fill-reducing column order and the storage of the factors are fixed when the solver is
made (`sparse_lu`), once per pattern.

The factorization is the left-looking LU of Gilbert & Peierls [1]_: column by column, the
pattern of ``L^-1 a`` is the reach of ``a``'s rows in the graph of the columns of L computed
so far (a depth-first search), the triangular solve runs over it in topological order, and the
pivot is chosen by threshold partial pivoting (Duff, Erisman & Reid [2]_ §7.8; SuperLU's
``diag_pivot_thresh``): the entry in the column's own row while its magnitude is at least
``DIAGONAL_PIVOT_THRESHOLD`` times the largest candidate's, else the largest. The work is
proportional to the arithmetic (Gilbert & Peierls' theorem), not to n², and a solve is
O(nnz(L + U)); the algorithm is T. Davis's ``cs_lu`` / ``cs_spsolve`` / ``cs_reach`` [3]_.
Every later matrix of the pattern is first refactored on the pivot sequence and the L and U
patterns of the last factorization (KLU's refactorization, Davis [3]_ §6.3): no searches, the
same arithmetic, accepted only where the pivoting rule picks the same pivots, so the factors
are those of a new factorization bit for bit. Measured (one core): the 200-bar chain's matrix
at rest 9.8 → 4.7 ms, the 10-car train's (4 380 unknowns) 19.0 → 8.3 ms; SuperLU factors the
latter in 7.8 ms on the same column order.

The column order is SuperLU's minimum degree on the pattern of ``A^T + A`` (scipy's
``permc_spec="MMD_AT_PLUS_A"``), which suits the nearly symmetric pattern of the multibody
matrix: measured with SuperLU on the 200-bar spatial chain's matrix at rest (4 000
unknowns, 114 927 entries), nnz(L + U) = 92 666 in this order against 138 119 in COLAMD's
and 1 435 714 in the natural one. Ours stores the structural fill (entries zero at rest
included): 183 360 there, 22 225 for 25 bars (ratio 8.3 for 8 times the bodies).

References
----------
.. [1] J. R. Gilbert, T. Peierls, "Sparse partial pivoting in time proportional to
       arithmetic operations", SIAM J. Sci. Stat. Comput. 9 (1988), 862-874.
.. [2] I. S. Duff, A. M. Erisman, J. K. Reid, "Direct Methods for Sparse Matrices", 2nd ed.,
       Oxford 2017.
.. [3] T. A. Davis, "Direct Methods for Sparse Linear Systems", SIAM 2006, §6.2-6.3.
"""

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from numba import njit

from .linsolve import LinearSolver

#: A column's own-row entry is its pivot while |a_jj| >= this times the largest candidate.
DIAGONAL_PIVOT_THRESHOLD = 0.1
#: Storage of the factors: this many times nnz(L + U) of the first matrix, plus 4 n.
CAPACITY_FACTOR = 3

# int32 ``iw``: header (n, entries, nnz(A), capacity of L, of U, FACTORS), slot[entries],
# Ap[n + 1], Ai[nnz(A)], q[n] (the column order), pinv[n] (row -> pivot step), Lp[n + 1],
# Up[n + 1], Li[cap L], Ui[cap U], work: xi[2 n], mark[n]; then ppos[n] (the place of column
# k's pivot among its candidates in the order they were searched). float ``fw``: Ax[nnz(A)],
# x[n], Lx, Ux.
H = 6
#: iw[FACTORS]: what the factors in the work arrays are (NONE: none, or a failed factorization)
FACTORS = 5
NONE, FULL, REFACTORED = 0, 1, 2


@njit(cache=True)
def _offsets(iw):
    n, ne, nnz, capl, capu = iw[0], iw[1], iw[2], iw[3], iw[4]
    o_slot = H
    o_ap = o_slot + ne
    o_ai = o_ap + n + 1
    o_q = o_ai + nnz
    o_pinv = o_q + n
    o_lp = o_pinv + n
    o_up = o_lp + n + 1
    o_li = o_up + n + 1
    o_ui = o_li + capl
    o_xi = o_ui + capu
    o_mark = o_xi + 2 * n
    return n, ne, nnz, capl, capu, o_slot, o_ap, o_ai, o_q, o_pinv, o_lp, o_up, o_li, o_ui, \
        o_xi, o_mark


@njit(cache=True)
def _reach(iw, o_ap, o_ai, col, o_lp, o_li, o_pinv, o_xi, o_mark, n, stamp):
    """Rows reachable from column ``col`` of A in the graph of L, in topological order in
    ``xi[top:n]`` (Davis [3]_, ``cs_reach`` / ``cs_dfs``, non-recursive); returns top."""
    top = n
    st = o_xi + n            # the search's positions in each stacked column
    for pa in range(iw[o_ap + col], iw[o_ap + col + 1]):
        j0 = iw[o_ai + pa]
        if iw[o_mark + j0] == stamp:
            continue
        head = 0
        iw[o_xi] = j0
        while head >= 0:
            j = iw[o_xi + head]
            jnew = iw[o_pinv + j]
            if iw[o_mark + j] != stamp:
                iw[o_mark + j] = stamp
                iw[st + head] = 0 if jnew < 0 else iw[o_lp + jnew]
            done = True
            p2 = 0 if jnew < 0 else iw[o_lp + jnew + 1]
            for p in range(iw[st + head], p2):
                i = iw[o_li + p]
                if iw[o_mark + i] == stamp:
                    continue
                iw[st + head] = p + 1
                head += 1
                iw[o_xi + head] = i
                done = False
                break
            if done:
                head -= 1
                top -= 1
                iw[o_xi + top] = j
    return top


@njit(cache=True)
def sparse_factor(A, fw, iw):
    """LU of the matrix whose entries are ``A[0, :]`` (summed into the pattern's CSC) into
    ``fw``, ``iw``: the seam's ``factor``; 0, or ``c + 1`` when column c of the matrix has no
    nonzero candidate pivot (singular), ``-1`` when the factors outgrow their storage.

    With factors of an earlier matrix in the work arrays, the pivot sequence and the patterns
    of L and U are kept (`_refactor`) as long as threshold pivoting would choose the same
    pivots; the factors are then those `_factor` computes, bit for bit, without the
    depth-first searches. Else, and the first time, `_factor`."""
    (n, ne, nnz, capl, capu, o_slot, o_ap, o_ai, o_q, o_pinv, o_lp, o_up, o_li, o_ui, o_xi,
     o_mark) = _offsets(iw)
    for p in range(nnz):
        fw[p] = 0.0
    for e in range(ne):
        fw[iw[o_slot + e]] += A[0, e]
    if iw[FACTORS] != NONE and _refactor(fw, iw):
        iw[FACTORS] = REFACTORED
        return np.int64(0)
    info = _factor(fw, iw)
    iw[FACTORS] = FULL if info == 0 else NONE
    return info


@njit(cache=True)
def _refactor(fw, iw):
    """The numerical LU of the matrix summed into ``fw``'s Ax on the pivot sequence and the
    L and U patterns of the factors in ``fw``, ``iw`` (Davis [3]_ §6.3, KLU's refactorization):
    column k's U entries are stored in the topological order of its reach, so the updates
    of `_factor` run in the same order. True if for every column the rule of `_factor`
    (its own row if it passes the threshold, else the unique largest candidate) chose the
    old pivot; else False, x zeroed and the factors to be computed anew."""
    (n, ne, nnz, capl, capu, o_slot, o_ap, o_ai, o_q, o_pinv, o_lp, o_up, o_li, o_ui, o_xi,
     o_mark) = _offsets(iw)
    o_ppos = o_mark + n
    x0 = nnz
    lx0 = x0 + n
    ux0 = lx0 + capl
    for k in range(n):
        col = iw[o_q + k]
        for pa in range(iw[o_ap + col], iw[o_ap + col + 1]):   # x in pivot steps
            fw[x0 + iw[o_pinv + iw[o_ai + pa]]] = fw[pa]
        u_end = iw[o_up + k + 1] - 1       # U's diagonal last
        for p in range(iw[o_up + k], u_end):
            j = iw[o_ui + p]
            xj = fw[x0 + j]
            for pl in range(iw[o_lp + j] + 1, iw[o_lp + j + 1]):
                fw[x0 + iw[o_li + pl]] -= fw[lx0 + pl] * xj
        # the rule of `_factor` on the candidates in its order: L's rows as stored, the old
        # pivot at its place ppos[k] among them; the first largest, then the own row
        l0, l1 = iw[o_lp + k] + 1, iw[o_lp + k + 1]
        big = 0.0
        ipiv = -1
        for t in range(l1 - l0 + 1):
            if t == iw[o_ppos + k]:
                i = k
            else:
                i = iw[o_li + l0 + t - (t > iw[o_ppos + k])]
            a = abs(fw[x0 + i])
            if a > big:
                big = a
                ipiv = i
        own = iw[o_pinv + col]             # the column's own row, if it is a candidate
        if ipiv >= 0 and own >= k and abs(fw[x0 + own]) >= DIAGONAL_PIVOT_THRESHOLD * big:
            for pl in range(l0, l1):
                if iw[o_li + pl] == own:
                    ipiv = own
            if own == k:
                ipiv = k
        if ipiv != k:
            for i in range(n):
                fw[x0 + i] = 0.0
            return False
        piv = fw[x0 + k]
        for p in range(iw[o_up + k], u_end):
            fw[ux0 + p] = fw[x0 + iw[o_ui + p]]
            fw[x0 + iw[o_ui + p]] = 0.0
        fw[ux0 + u_end] = piv
        fw[x0 + k] = 0.0
        fw[lx0 + iw[o_lp + k]] = 1.0
        for pl in range(iw[o_lp + k] + 1, iw[o_lp + k + 1]):
            i = iw[o_li + pl]
            fw[lx0 + pl] = fw[x0 + i] / piv
            fw[x0 + i] = 0.0
    return True


@njit(cache=True)
def _factor(fw, iw):
    """Gilbert & Peierls' LU (module docstring) of the matrix summed into ``fw``'s Ax; the
    return value of `sparse_factor`."""
    (n, ne, nnz, capl, capu, o_slot, o_ap, o_ai, o_q, o_pinv, o_lp, o_up, o_li, o_ui, o_xi,
     o_mark) = _offsets(iw)
    ax = 0
    x0 = nnz
    lx0 = x0 + n
    ux0 = lx0 + capl
    for i in range(n):
        iw[o_pinv + i] = -1
        iw[o_mark + i] = -1
        fw[x0 + i] = 0.0
    lnz = 0
    unz = 0
    for k in range(n):
        iw[o_lp + k] = lnz
        iw[o_up + k] = unz
        col = iw[o_q + k]
        top = _reach(iw, o_ap, o_ai, col, o_lp, o_li, o_pinv, o_xi, o_mark, n, k)
        if lnz + n - top + 1 > capl or unz + n - top + 1 > capu:
            return np.int64(-1)
        for pa in range(iw[o_ap + col], iw[o_ap + col + 1]):
            fw[x0 + iw[o_ai + pa]] = fw[ax + pa]
        for px in range(top, n):      # x <- L^-1 x over the reach, unit diagonal first
            j = iw[o_xi + px]
            jc = iw[o_pinv + j]
            if jc < 0:
                continue
            xj = fw[x0 + j]
            for p in range(iw[o_lp + jc] + 1, iw[o_lp + jc + 1]):
                fw[x0 + iw[o_li + p]] -= fw[lx0 + p] * xj
        big = 0.0
        ipiv = -1
        for px in range(top, n):
            i = iw[o_xi + px]
            if iw[o_pinv + i] < 0:
                a = abs(fw[x0 + i])
                if a > big:
                    big = a
                    ipiv = i
            else:
                iw[o_ui + unz] = iw[o_pinv + i]
                fw[ux0 + unz] = fw[x0 + i]
                unz += 1
        if ipiv < 0 or not big > 0.0:
            return np.int64(col + 1)
        if iw[o_pinv + col] < 0 and iw[o_mark + col] == k and (
                abs(fw[x0 + col]) >= DIAGONAL_PIVOT_THRESHOLD * big):
            ipiv = col
        piv = fw[x0 + ipiv]
        iw[o_ui + unz] = k          # U's diagonal last in its column
        fw[ux0 + unz] = piv
        unz += 1
        iw[o_pinv + ipiv] = k
        iw[o_li + lnz] = ipiv       # L's unit diagonal first
        fw[lx0 + lnz] = 1.0
        lnz += 1
        l_start = lnz
        for px in range(top, n):
            i = iw[o_xi + px]
            if iw[o_pinv + i] < 0:
                iw[o_li + lnz] = i
                fw[lx0 + lnz] = fw[x0 + i] / piv
                lnz += 1
            elif i == ipiv:
                iw[o_mark + n + k] = lnz - l_start     # ppos[k], for `_refactor`
            fw[x0 + i] = 0.0
    iw[o_lp + n] = lnz
    iw[o_up + n] = unz
    for p in range(lnz):            # L's rows to pivot steps
        iw[o_li + p] = iw[o_pinv + iw[o_li + p]]
    return np.int64(0)


@njit(cache=True)
def sparse_solve(A, fw, iw, b):
    """``b <- J^-1 b`` from the factors of `sparse_factor` (the seam's ``solve``)."""
    (n, ne, nnz, capl, capu, o_slot, o_ap, o_ai, o_q, o_pinv, o_lp, o_up, o_li, o_ui, o_xi,
     o_mark) = _offsets(iw)
    x0 = nnz
    lx0 = x0 + n
    ux0 = lx0 + capl
    for i in range(n):
        fw[x0 + iw[o_pinv + i]] = b[i]
    for j in range(n):              # L z = P b
        xj = fw[x0 + j]
        if xj != 0.0:
            for p in range(iw[o_lp + j] + 1, iw[o_lp + j + 1]):
                fw[x0 + iw[o_li + p]] -= fw[lx0 + p] * xj
    for j in range(n - 1, -1, -1):  # U w = z
        p_end = iw[o_up + j + 1] - 1
        xj = fw[x0 + j] / fw[ux0 + p_end]
        fw[x0 + j] = xj
        if xj != 0.0:
            for p in range(iw[o_up + j], p_end):
                fw[x0 + iw[o_ui + p]] -= fw[ux0 + p] * xj
    for k in range(n):
        b[iw[o_q + k]] = fw[x0 + k]


def _check_pattern(n, rows, cols):
    rows = np.asarray(rows)
    cols = np.asarray(cols)
    if rows.ndim != 1 or rows.shape != cols.shape:
        raise ValueError(f"`rows` and `cols` must be 1-D of one length, got shapes "
                         f"{rows.shape} and {cols.shape}.")
    if rows.size and (min(rows.min(), cols.min()) < 0 or max(rows.max(), cols.max()) >= n):
        raise ValueError(f"`rows` and `cols` must lie in 0..{n - 1}.")
    return rows.astype(np.int64), cols.astype(np.int64)


def column_order(S):
    """SuperLU's minimum-degree order on the pattern of ``S^T + S`` (a scipy sparse square
    matrix), as the column order of the factorization."""
    S = sp.csc_matrix(S, dtype=float)
    n = S.shape[0]
    P = sp.csc_matrix((np.ones(S.nnz), S.indices, S.indptr), shape=S.shape)
    P = P + sp.eye(n, format="csc")
    lu = spl.splu(P, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0)
    return np.argsort(lu.perm_c).astype(np.int32)


class SparseLU(LinearSolver):
    """The sparse LU as a `linsolve.LinearSolver`: pattern, slots, order and storage in its
    work arrays; the iteration matrix is its list of entries (1 × entries)."""

    def takes_entries(self):
        return True

    def matrix(self, n):
        self._check(n)
        return np.zeros((1, self.rows.size))

    def work_arrays(self, n):
        self._check(n)
        return self.fw.copy(), self.iw.copy()

    def _check(self, n):
        if n != self.n:
            raise ValueError(f"the sparse LU was made for {self.n} unknowns, the matrix has "
                             f"{n}.")

    def column_of_entry(self, e):
        """The matrix column of entry ``e`` (for messages)."""
        return int(self.cols[e])


def sparse_lu(n, rows, cols, values=None):
    """The sparse LU solver of the n × n matrices whose entries come in the order ``rows``,
    ``cols`` (repeated positions are summed). ``values``: a matrix of the pattern whose
    factors size the storage (`CAPACITY_FACTOR` times theirs; default, or if it is singular,
    values drawn in [1, 2])."""
    rows, cols = _check_pattern(n, rows, cols)
    ne = rows.size
    S = sp.csc_matrix((np.ones(ne), (rows, cols)), shape=(n, n))
    S.sum_duplicates()
    S.sort_indices()
    ap, ai = S.indptr, S.indices
    # slot of each entry: its position in the sorted CSC pattern
    key = cols * n + rows
    pos_key = np.repeat(np.arange(n), np.diff(ap)) * n + ai
    slot = np.searchsorted(pos_key, key)
    order = column_order(S)
    generic = np.random.default_rng(0).uniform(1.0, 2.0, ne)
    vals = generic if values is None else np.asarray(values, dtype=float)
    if vals.shape != (ne,):
        raise ValueError(f"`values` must have {ne} entries, got shape {vals.shape}.")
    cap = None
    for v in (vals, generic):      # a singular matrix: generic values on its pattern
        try:
            lu = spl.splu(sp.csc_matrix((v, (rows, cols)), shape=(n, n))[:, order],
                          permc_spec="NATURAL", diag_pivot_thresh=DIAGONAL_PIVOT_THRESHOLD)
        except RuntimeError:
            continue
        cap = CAPACITY_FACTOR * (lu.L.nnz + lu.U.nnz) + 4 * n
        break
    if cap is None:
        raise ValueError(f"the pattern of the {n} × {n} matrix is structurally singular "
                         f"(no nonsingular matrix has it).")
    iw = np.zeros(H + ne + 3 * (n + 1) + ai.size + 2 * n + 2 * cap + 4 * n, np.int32)
    iw[:H] = n, ne, ai.size, cap, cap, NONE
    o = H
    for block in (slot, ap, ai, order):
        iw[o:o + block.size] = block
        o += block.size
    fw = np.zeros(ai.size + n + 2 * cap)
    solver = SparseLU("sparse LU (Gilbert-Peierls, threshold pivoting)", sparse_factor,
                      sparse_solve, lambda m: (fw.size, iw.size))
    solver.n, solver.rows, solver.cols, solver.fw, solver.iw = n, rows, cols, fw, iw
    solver.order = order
    return solver
