"""The iteration matrix as a fixed list of entries, for the sparse LU (integrate/sparse_lu.py).

`jacobian_coo_jit` computes the entries of ``dF/dy + cj dF/dy'`` that `compiled.jacobian_jit`
writes into a dense n × n matrix, by the same operations (coloured finite differences of the
residual over the bodies' coordinates, the exact mass-matrix, G and quaternion blocks), but
emits them as a list of values in a fixed order, its "emission order": every call emits the
same (row, column) sequence, structurally (explicit zeros included), so the positions of the
compressed columns (CSC) of each entry are computed once per pattern (`coo_pattern`) and the
sparse LU sums the list into them (entries of one position are summed, as the dense kernel's
``+=``). `jacobian_yp_coo_jit` emits ``dF/dy'`` (`compiled.jacobian_yp_jit`) in the same
sequence, so a kept Jacobian is re-formed at a new cj entry by entry (integrate/bdf.py,
``reform``).

The work is O(entries): no loop over the dense matrix, the mass matrix emitted by blocks (6 × 6
per rigid body; a flexible body's rigid and modal coordinates as one block). Entries: 13
colours' differences over the rows each body appears in, plus O(rows) exact ones; the
columns of modal coordinates and of multipliers that forces depend on are differenced over
all rows (dense columns, as in the dense kernel).

The integrator hands the matrix over as its Fortran-ordered (entries × 1) view ``Jout``.
"""

import numpy as np
from numba import njit

from .compiled import (
    G_FLEX,
    G_JAC,
    G_LAYOUT,
    G_MODEL,
    G_SCRATCH,
    G_VARIANT,
    _g_entry,
    _group,
    _mass_at,
    all_active,
    colour_base,
    residual_jit,
)
from .rotations import quaternion_rate_matrix


@njit(cache=True)
def _put(out, rows, cols, e, i, j, value):
    """Emit entry ``e`` (row ``i``, column ``j``); ``out`` too short: only counted."""
    if e < out.shape[0]:
        out[e, 0] = value
        if rows.size > 0:
            rows[e] = i
            cols[e] = j
    return e + 1


@njit(cache=True)
def _column(t, y, yp, args, yy, r0, r1, col, row_lo, row_hi, out, rows, cols, e, yp_only):
    """Emit column ``col`` of rows [row_lo, row_hi) by a forward difference of the residual
    (r0 at y, r1 at y perturbed in ``col``; zeros with ``yp_only``); the next entry index."""
    step = 1.0
    if not yp_only:
        for i in range(y.size):
            yy[i] = y[i]
        yy[col] += np.sqrt(np.finfo(np.float64).eps) * max(1.0, abs(y[col]))
        step = yy[col] - y[col]
        residual_jit(t, yy, yp, args, r1)
    for row in range(row_lo, row_hi):
        e = _put(out, rows, cols, e, row, col, 0.0 if yp_only else (r1[row] - r0[row]) / step)
    return e


@njit(cache=True)
def _mass_blocks(nb, nv_rigid, fl_body, fl_qoff, b, flex_of):
    """Indices of the mass-matrix block of body ``b``: its 6 velocities, and its modal ones
    if it is flexible (``flex_of[b]`` its flexible index, −1 if rigid)."""
    fb = flex_of[b]
    nm = 0 if fb < 0 else fl_qoff[fb + 1] - fl_qoff[fb]
    idx = np.empty(6 + nm, dtype=np.int64)
    for c in range(6):
        idx[c] = 6 * b + c
    for c in range(nm):
        idx[6 + c] = nv_rigid + fl_qoff[fb] + c
    return idx


@njit(cache=True)
def _emit(t, y, yp, cj, args, out, rows, cols, yp_only):
    """Entries of dF/dy + cj dF/dy' (``yp_only``: of dF/dy') in emission order into
    ``out[:, 0]`` (rows/columns into ``rows``, ``cols`` unless empty); their number."""
    h = args
    model = _group(h, G_MODEL)
    scratch = _group(h, G_SCRATCH)
    layout = _group(h, G_LAYOUT).offsets
    jac = _group(h, G_JAC)
    flex = _group(h, G_FLEX)
    mass = model.mass
    keep = model.keep_rows
    G_blk, G_body, G_mod = scratch.G_blk, scratch.G_body, scratch.G_mod
    r0, r1, yy = scratch.r0, scratch.r1, scratch.yy
    (colour_ptr, colour_bodies, rows_ptr, rows_idx, M_rigid, _, _, lambda_forces,
     Mfull, _, _) = jac
    ggl, with_acc, o_v, o_a, o_lam, o_mu, o_mue = (layout[0], layout[1], layout[2], layout[3],
                                                    layout[4], layout[5], layout[6])
    dims = flex.dims
    nb = mass.size
    nq_rigid, nv_rigid, nf = dims[0], dims[1], dims[2]
    nq = nq_rigid + nf
    nv = nv_rigid + nf
    m = keep.size
    fx = 0.0 if yp_only else 1.0      # weight of the dF/dy entries
    cx = 1.0 if yp_only else cj       # weight of the dF/dy' entries
    flex_of = np.full(nb, -1, dtype=np.int64)
    for fb in range(flex.body.size):
        flex_of[flex.body[fb]] = fb
    # the mass matrix's blocks (rigid part, then the flexible bodies' M(q) added)
    for b in range(nb):
        idx = _mass_blocks(nb, nv_rigid, flex.body, flex.qoff, b, flex_of)
        for i in idx:
            for j in idx:
                Mfull[i, j] = M_rigid[i, j]
    if nf > 0:
        _mass_at(_group(h, G_VARIANT).addr[2])(y[:nq], y[nq:nq + nv], Mfull, h)
    e = 0
    eps = np.sqrt(np.finfo(np.float64).eps)
    if not yp_only:
        residual_jit(t, y, yp, args, r0)
    for c in range(colour_ptr.size - 1):
        base = r0 if yp_only else colour_base(c, t, y, yp, args, r0)
        for k in range(13):
            if not yp_only:
                for i in range(y.size):
                    yy[i] = y[i]
                for ib in range(colour_ptr[c], colour_ptr[c + 1]):
                    b = colour_bodies[ib]
                    col = 7 * b + k if k < 7 else nq + 6 * b + (k - 7)
                    yy[col] += eps * max(1.0, abs(y[col]))
                residual_jit(t, yy, yp, args, r1)
            for ib in range(colour_ptr[c], colour_ptr[c + 1]):
                b = colour_bodies[ib]
                col = 7 * b + k if k < 7 else nq + 6 * b + (k - 7)
                step = yy[col] - y[col]
                for p in range(rows_ptr[b], rows_ptr[b + 1]):
                    row = rows_idx[p]
                    e = _put(out, rows, cols, e, row, col,
                             0.0 if yp_only else (r1[row] - base[row]) / step)
    if not yp_only:
        all_active(args)
    for col0 in range(2 * nf):    # modal coordinates and velocities: over all rows
        col = nq_rigid + col0 if col0 < nf else nq + nv_rigid + col0 - nf
        e = _column(t, y, yp, args, yy, r0, r1, col, 0, r0.size, out, rows, cols, e, yp_only)
    for i in range(nq):
        e = _put(out, rows, cols, e, i, i, cx)
    dyn = o_a if with_acc == 1 else o_v
    for b in range(nb):
        idx = _mass_blocks(nb, nv_rigid, flex.body, flex.qoff, b, flex_of)
        if with_acc == 1:
            for i in idx:
                e = _put(out, rows, cols, e, o_v + i, o_v + i, cx)
                e = _put(out, rows, cols, e, o_v + i, o_a + i, -fx)
                for j in idx:
                    e = _put(out, rows, cols, e, o_a + i, o_a + j, fx * Mfull[i, j])
        else:
            for i in idx:
                for j in idx:
                    e = _put(out, rows, cols, e, o_v + i, o_v + j, cx * Mfull[i, j])
    # G at (t, q, v): the differences left the scratch arrays at a perturbed y
    residual_jit(t, y, yp, args, r1)
    for rr in range(m):
        row = keep[rr]
        for c3 in range(12 + nf):
            c2, g = _g_entry(G_blk, G_body, G_mod, row, c3, nv_rigid)
            if c2 < 0:
                continue
            if lambda_forces[0] == 0:  # else the multiplier columns are differenced below
                e = _put(out, rows, cols, e, dyn + c2, o_lam + rr, fx * g)
            if ggl == 0:
                if with_acc == 1:
                    e = _put(out, rows, cols, e, o_lam + rr, o_a + c2, fx * g)
                else:
                    e = _put(out, rows, cols, e, o_lam + rr, o_v + c2, cx * g)
    if lambda_forces[0] == 1:
        # forces that depend on reactions: the multiplier columns of the dynamic rows
        if not yp_only:
            residual_jit(t, y, yp, args, r0)
        for k in range(m):
            e = _column(t, y, yp, args, yy, r0, r1, o_lam + k, dyn, dyn + nv, out, rows, cols,
                        e, yp_only)
        if not yp_only:
            residual_jit(t, y, yp, args, r1)
    if ggl == 1:
        L = np.empty((nb, 4, 3))
        for b in range(nb):
            Lb = quaternion_rate_matrix(y[7 * b + 3:7 * b + 7])
            for k in range(4):
                for c2 in range(3):
                    L[b, k, c2] = Lb[k, c2]
            for k in range(4):
                e = _put(out, rows, cols, e, 7 * b + 3 + k, o_mue + b, -fx * y[7 * b + 3 + k])
        for rr in range(m):
            row = keep[rr]
            for side in range(2):
                b = G_body[row, side]
                if b < 0:
                    continue
                for k in range(3):
                    e = _put(out, rows, cols, e, 7 * b + k, o_mu + rr, fx * G_blk[row, side, k])
                for k in range(4):
                    acc = 0.0
                    for c2 in range(3):
                        acc += L[b, k, c2] * G_blk[row, side, 3 + c2]
                    e = _put(out, rows, cols, e, 7 * b + 3 + k, o_mu + rr, fx * 0.5 * acc)
            for k in range(nf):
                e = _put(out, rows, cols, e, nq_rigid + k, o_mu + rr, fx * G_mod[row, k])
    return e


_NO_INDEX = np.zeros(0, dtype=np.int64)


@njit(cache=True)
def jacobian_coo_jit(t, y, yp, cj, args, Jout):
    """dF/dy + cj dF/dy' in emission order into ``Jout[:, 0]`` (the integrator's ``jac``)."""
    empty = np.zeros(0, dtype=np.int64)
    _emit(t, y, yp, cj, args, Jout, empty, empty, False)


@njit(cache=True)
def jacobian_yp_coo_jit(t, y, yp, cj, args, Bout):
    """dF/dy' in emission order into ``Bout[:, 0]`` (the integrator's ``jac_yp``)."""
    empty = np.zeros(0, dtype=np.int64)
    _emit(t, y, yp, cj, args, Bout, empty, empty, True)


def coo_pattern(args, t, y, yp):
    """(rows, columns) of the emitted entries for the DAE of ``args`` at (t, y, yp)."""
    y = np.array(y, dtype=float)
    yp = np.array(yp, dtype=float)
    none = np.zeros((0, 1), order="F")
    ne = _emit(float(t), y, yp, 1.0, args, none, _NO_INDEX, _NO_INDEX, True)
    rows = np.empty(ne, dtype=np.int64)
    cols = np.empty(ne, dtype=np.int64)
    _emit(float(t), y, yp, 1.0, args, np.zeros((ne, 1), order="F"), rows, cols, True)
    return rows, cols
