"""The residual of either DAE form of formulations.py (``ggl``, stabilised index-2, Gear,
Gupta & Leimkuhler 1985; ``index1``, Arczewski & Frączek eq. 4; equations in the docstring
of formulations.py), filled from the output of the kernels by compiled.residual_jit."""

from numba import njit

from .joints.primitives import row_add, row_dot
from .rotations import quaternion_rate_matrix


@njit(cache=True)
def _assemble(ggl, q, v, a, lam, mu, mue, yp_q, yp_v, with_acc, keep, phi, G_blk, G_body,
              G_mod, phit, gamma, f, mass, J, w_mask, spin_body, spin_axis, out, o_v, o_a,
              o_lam, o_mu, o_mue):
    """Fill the residual of either form (see the module docstring) from the kernels' output
    (G as per-row blocks, joints/primitives.py: O(rows), not O(rows × nv))."""
    nb = mass.size
    nv_rigid = 6 * nb
    nv = nv_rigid + G_mod.shape[1]  # 6 per body, then the modal coordinates of flexible bodies
    nq_rigid = 7 * nb + spin_body.size
    m = keep.size
    # dynamics: M a − f + Gᵀλ  (rows o_a if accelerations are unknowns, else o_v); the
    # flexible bodies' inertia beyond diag(m, J0) is added by compiled.residual_jit
    o_dyn = o_a if with_acc else o_v
    for c in range(nv_rigid, nv):
        out[o_dyn + c] = -f[c]
    for b in range(nb):
        for k in range(3):
            out[o_dyn + 6 * b + k] = mass[b] * a[6 * b + k] - f[6 * b + k]
        for k in range(3):
            acc = 0.0
            for c in range(3):
                acc += J[b, k, c] * a[6 * b + 3 + c]
            out[o_dyn + 6 * b + 3 + k] = acc - f[6 * b + 3 + k]
    for r in range(m):
        row = keep[r]
        lr = lam[r]
        if lr != 0.0:
            row_add(G_blk, G_body, G_mod, row, lr, out, o_dyn, o_dyn + nv_rigid)
    if with_acc:
        for c in range(nv):
            out[o_v + c] = yp_v[c] - a[c]
    # kinematics: q' − H(q)(v − Gᵀμ) [− e μ_e]
    vs = v.copy()
    if ggl:
        for r in range(m):
            row = keep[r]
            mr = mu[r]
            if mr != 0.0:
                row_add(G_blk, G_body, G_mod, row, -mr, vs, 0, nv_rigid)
    for b in range(nb):
        for k in range(3):
            out[7 * b + k] = yp_q[7 * b + k] - vs[6 * b + k]
        L = quaternion_rate_matrix(q[7 * b + 3:7 * b + 7])
        w0 = vs[6 * b + 3] * w_mask[b, 0]
        w1 = vs[6 * b + 4] * w_mask[b, 1]
        w2 = vs[6 * b + 5] * w_mask[b, 2]
        for k in range(4):
            h = 0.5 * (L[k, 0] * w0 + L[k, 1] * w1 + L[k, 2] * w2)
            out[7 * b + 3 + k] = yp_q[7 * b + 3 + k] - h
            if ggl:
                out[7 * b + 3 + k] -= q[7 * b + 3 + k] * mue[b]
    for i in range(spin_body.size):  # cyclic spin angles of rotors
        out[7 * nb + i] = yp_q[7 * nb + i] - vs[6 * spin_body[i] + 3 + spin_axis[i]]
    for c in range(nv - nv_rigid):  # modal coordinates: η' = η̇
        out[nq_rigid + c] = yp_q[nq_rigid + c] - vs[nv_rigid + c]
    # constraints
    for r in range(m):
        row = keep[r]
        if ggl:
            out[o_lam + r] = row_dot(G_blk, G_body, G_mod, row, v) + phit[row]
            out[o_mu + r] = phi[row]
        else:
            out[o_lam + r] = row_dot(G_blk, G_body, G_mod, row, a) - gamma[row]
    if ggl:
        for b in range(nb):
            e2 = 0.0
            for k in range(4):
                e2 += q[7 * b + 3 + k] ** 2
            out[o_mue + b] = 0.5 * (e2 - 1.0)
