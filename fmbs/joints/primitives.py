"""Primitive constraint equations and their batched kernel.

Every joint is a set of primitive scalar equations between a marker i (on body I) and a marker j
(on body J), after Haug, *Computer-Aided Kinematics and Dynamics of Mechanical Systems* (1989),
§9.2 (dot-1, dot-2 and coincidence constraints):

- ``DOT1``: a_i · b_j = 0, an axis of marker i perpendicular to an axis of marker j;
- ``DOT2``: a_i · d − f(t) = 0 with d = p_j − p_i, marker j's origin in a plane of marker i
  (three of them with a = x_i, y_i, z_i make the point coincidence, so the multipliers of a
  spherical joint are the reaction force components in marker i axes);
- ``ANGLE``: sin(θ − f(t)) = 0 with θ the rotation of x_j about z_i measured from x_i;
- ``USER``: Φ(t, x) = 0 from a compiled user function of marker j's coordinates relative to
  marker i (joints/user.py).

For each row the kernel returns Φ, the velocity Jacobian G (Φ̇ = G v + Φ_t with v the body
velocities: centre-of-mass velocity in world axes and body-fixed angular velocity), Φ_t, and
γ with G v̇ = γ (the acceleration-level right-hand side, Haug eq. 6.3.1).

A marker on a moving frame (model.MovingFrame, ``frame_states``) is a ground marker in
prescribed motion: its frame's velocity and acceleration are known, so the row's coefficients
of the frame go into Φ_t and γ, not into G.

A row touches at most two bodies, so G is stored per row as two blocks of 6 columns,
``G_blk[row, s]`` (n_rows × 2 × 6), with their bodies ``G_body[row, s]`` (−1: ground or
unused; a row whose two markers are on one body has it in block 0 only), plus the modal
columns ``G_mod`` (n_rows × n_modal, 0 columns for a rigid system) that flexible/kernels.py
adds; `dense_rows` expands them.

One kernel evaluates all rows of a system; joint types (joints/library.py) only list rows.
"""

import numpy as np
from numba import njit

from ..vec3 import add, col3, cross, dot, matTvec, matvec, row3, scale, sub
from .user import constraint_at, user_row_terms

DOT1 = 0
DOT2 = 1
ANGLE = 2
USER = 3  # Φ(t, x) of the relative frame coordinates from a compiled function (joints/user.py)
KIND_NAMES = ("dot1", "dot2", "angle", "user")


FRAME_COORDINATES = ("x", "y", "z", "angle_z", "angle_y", "angle_x")
"""The coordinates of a moving frame (model.MovingFrame), in the order of ``frame_fn``'s
columns."""
FRAME_STATE = 24
"""Columns of a moving frame's state (``frame_states``): origin p (0:3) [m], axes R_WF row by
row (3:12), origin velocity v (12:15) [m/s], angular velocity ω (15:18) [rad/s], origin
acceleration a (18:21) [m/s²] and angular acceleration α (21:24) [rad/s²], all in world
axes."""


@njit
def _frame_value(frame_fn, fvals, f, c, k):
    """Derivative k (0, 1, 2) of coordinate c of frame f (0 where it has no function)."""
    i = frame_fn[f, c]
    return fvals[i, k] if i >= 0 else 0.0


@njit(cache=True)
def frame_states(frame_fn, fvals, out):
    """The state (``FRAME_STATE``) of every moving frame (model.MovingFrame) from the values
    and derivatives ``fvals`` of its time functions: origin (x, y, z) and axes
    R_WF = Rz(ψ) Ry(θ) Rx(φ) (``frame_fn[f]``: the rows of x, y, z, ψ, θ, φ in ``fvals``, −1
    for 0). With the axes u_z = e_z, u_y = Rz e_y, u_x = Rz Ry e_x the rotations turn about,
    ω = ψ' u_z + θ' u_y + φ' u_x and α = ψ'' u_z + θ'' u_y + φ'' u_x + θ' (ψ' u_z × u_y)
    + φ' ((ψ' u_z + θ' u_y) × u_x) (Haug 1989, §6.1, differentiated)."""
    for f in range(frame_fn.shape[0]):
        for k in range(3):
            out[f, k] = _frame_value(frame_fn, fvals, f, k, 0)
            out[f, 12 + k] = _frame_value(frame_fn, fvals, f, k, 1)
            out[f, 18 + k] = _frame_value(frame_fn, fvals, f, k, 2)
        psi, dpsi, ddpsi = (_frame_value(frame_fn, fvals, f, 3, 0),
                            _frame_value(frame_fn, fvals, f, 3, 1),
                            _frame_value(frame_fn, fvals, f, 3, 2))
        th, dth, ddth = (_frame_value(frame_fn, fvals, f, 4, 0),
                         _frame_value(frame_fn, fvals, f, 4, 1),
                         _frame_value(frame_fn, fvals, f, 4, 2))
        ph, dph, ddph = (_frame_value(frame_fn, fvals, f, 5, 0),
                         _frame_value(frame_fn, fvals, f, 5, 1),
                         _frame_value(frame_fn, fvals, f, 5, 2))
        cz, sz = np.cos(psi), np.sin(psi)
        cy, sy = np.cos(th), np.sin(th)
        cx, sx = np.cos(ph), np.sin(ph)
        R = ((cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx),
             (sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx),
             (-sy, cy * sx, cy * cx))
        for i in range(3):
            for j in range(3):
                out[f, 3 + 3 * i + j] = R[i][j]
        u_z = (0.0, 0.0, 1.0)
        u_y = (-sz, cz, 0.0)
        u_x = (cz * cy, sz * cy, -sy)
        w = add(add(scale(dpsi, u_z), scale(dth, u_y)), scale(dph, u_x))
        w_zy = add(scale(dpsi, u_z), scale(dth, u_y))
        al = add(add(scale(ddpsi, u_z), scale(ddth, u_y)), scale(ddph, u_x))
        al = add(al, add(scale(dth, cross(scale(dpsi, u_z), u_y)), scale(dph, cross(w_zy, u_x))))
        for k in range(3):
            out[f, 15 + k] = w[k]
            out[f, 21 + k] = al[k]


@njit
def _frame_vec(FK, f, o):
    return (FK[f, o], FK[f, o + 1], FK[f, o + 2])


@njit(cache=True)
def marker_states(marker_body, marker_frame, marker_s, marker_R, r, R, vel, w_B, FK, P, A, S, V,
                  W):
    """World position P, axes A (R_WM), lever arm S = R s_B, velocity V and angular velocity W
    of every marker. Ground markers are fixed world frames; a marker on moving frame f
    (``marker_frame``, −1 for none; its state ``FK[f]``, ``frame_states``) has its lever arm
    from the frame's origin."""
    for m in range(marker_body.size):
        b = marker_body[m]
        if b < 0:
            fr = marker_frame[m]
            if fr < 0:
                for k in range(3):
                    P[m, k] = marker_s[m, k]
                    S[m, k] = 0.0
                    V[m, k] = 0.0
                    W[m, k] = 0.0
                    for c in range(3):
                        A[m, k, c] = marker_R[m, k, c]
                continue
            s_W = (FK[fr, 3] * marker_s[m, 0] + FK[fr, 4] * marker_s[m, 1]
                   + FK[fr, 5] * marker_s[m, 2],
                   FK[fr, 6] * marker_s[m, 0] + FK[fr, 7] * marker_s[m, 1]
                   + FK[fr, 8] * marker_s[m, 2],
                   FK[fr, 9] * marker_s[m, 0] + FK[fr, 10] * marker_s[m, 1]
                   + FK[fr, 11] * marker_s[m, 2])
            w_W = _frame_vec(FK, fr, 15)
            v_p = add(_frame_vec(FK, fr, 12), cross(w_W, s_W))
            for k in range(3):
                P[m, k] = FK[fr, k] + s_W[k]
                S[m, k] = s_W[k]
                V[m, k] = v_p[k]
                W[m, k] = w_W[k]
                for c in range(3):
                    A[m, k, c] = (FK[fr, 3 + 3 * k] * marker_R[m, 0, c]
                                  + FK[fr, 4 + 3 * k] * marker_R[m, 1, c]
                                  + FK[fr, 5 + 3 * k] * marker_R[m, 2, c])
            continue
        s_W = matvec(R, b, row3(marker_s, m))
        w_W = matvec(R, b, row3(w_B, b))
        v_p = add(row3(vel, b), cross(w_W, s_W))
        for k in range(3):
            P[m, k] = r[b, k] + s_W[k]
            S[m, k] = s_W[k]
            V[m, k] = v_p[k]
            W[m, k] = w_W[k]
            for c in range(3):
                A[m, k, c] = (R[b, k, 0] * marker_R[m, 0, c] + R[b, k, 1] * marker_R[m, 1, c]
                              + R[b, k, 2] * marker_R[m, 2, c])


@njit(cache=True)
def frame_force_frames(o, FK, r_f, R_f):
    """The force kernels' frames of the moving frames, from row ``o`` of ``r_f``, ``R_f``
    (after the bodies and flexible markers): the loads of the elements on them are kept there
    for the energy balance and act on nothing."""
    for f in range(FK.shape[0]):
        for i in range(3):
            r_f[o + f, i] = FK[f, i]
            for j in range(3):
                R_f[o + f, i, j] = FK[f, 3 + 3 * i + j]


@njit
def _add_row(G_blk, row, side, b, cv, cw_W, R, w_mask, fr, FK, phit, gamma):
    """Add the row's coefficients of body b (block ``side``): cv for its velocity, cw_W
    (world) for its angular velocity, mapped to body axes; a rotor's spin (w_mask 0) moves no
    marker. On moving frame ``fr`` (b < 0) the frame's velocity enters Φ_t, cv·v + cw·ω, and
    its acceleration γ, −(cv·a + cw·α): they are known, not unknowns (set Φ_t and γ first)."""
    if b >= 0:
        cw_B = matTvec(R, b, cw_W)
        for k in range(3):
            G_blk[row, side, k] += cv[k]
            G_blk[row, side, 3 + k] += cw_B[k] * w_mask[b, k]
    elif fr >= 0:
        phit[row] += dot(cv, _frame_vec(FK, fr, 12)) + dot(cw_W, _frame_vec(FK, fr, 15))
        gamma[row] -= dot(cv, _frame_vec(FK, fr, 18)) + dot(cw_W, _frame_vec(FK, fr, 21))


@njit
def row_dot(G_blk, G_body, G_mod, row, x):
    """(G x)[row] for x (nv,), summed in the column order of the dense G (bodies by index,
    then the modal columns), so that it rounds as the dense product."""
    acc = 0.0
    b0 = G_body[row, 0]
    b1 = G_body[row, 1]
    first = 1 if (b1 >= 0 and b0 > b1) else 0
    for k in range(2):
        s = first if k == 0 else 1 - first
        b = G_body[row, s]
        if b >= 0:
            for c in range(6):
                acc += G_blk[row, s, c] * x[6 * b + c]
    o = x.size - G_mod.shape[1]
    for c in range(G_mod.shape[1]):
        acc += G_mod[row, c] * x[o + c]
    return acc


@njit
def row_add(G_blk, G_body, G_mod, row, s, out, o, o_mod):
    """out[o + c] += G[row, c] s for the body columns c of the row and out[o_mod + c] +=
    G_mod[row, c] s for its modal ones."""
    for k in range(2):
        b = G_body[row, k]
        if b >= 0:
            for c in range(6):
                out[o + 6 * b + c] += G_blk[row, k, c] * s
    for c in range(G_mod.shape[1]):
        out[o_mod + c] += G_mod[row, c] * s


@njit(cache=True)
def dense_rows(G_blk, G_body, G_mod, rows, nv):
    """The dense G of ``rows`` (len(rows) × nv): a row's body b in columns 6 b … 6 b + 5,
    then the modal columns from nv − n_modal (the one place G is expanded)."""
    G = np.zeros((rows.size, nv))
    o = nv - G_mod.shape[1]
    for r in range(rows.size):
        row = rows[r]
        for k in range(2):
            b = G_body[row, k]
            if b >= 0:
                for c in range(6):
                    G[r, 6 * b + c] = G_blk[row, k, c]
        for c in range(G_mod.shape[1]):
            G[r, o + c] = G_mod[row, c]
    return G


@njit(cache=True)
def _user_row(G, phi, phit, gamma, row, fun, t, i, j, b_i, b_j, sj, params, P, A, S, V, W,
              w_i, w_j, R, w_mask, f_i, f_j, FK):
    """Φ, G, Φ_t, γ of one user row (joints/user.py)."""
    zero = (0.0, 0.0, 0.0)
    val, val_t, u_, c_, gamma_h = user_row_terms(fun, t, i, j, params, P, A, V, W)
    u = (u_[0], u_[1], u_[2])
    c = (c_[0], c_[1], c_[2])
    s_i = row3(S, i)
    s_j = row3(S, j)
    d = sub(row3(P, j), row3(P, i))
    phi[row] = val
    phit[row] = val_t
    wa = cross(w_i, u)
    dd = sub(row3(V, j), row3(V, i))
    acc_d = sub(cross(w_j, cross(w_j, s_j)), cross(w_i, cross(w_i, s_i)))
    gamma[row] = (-(dot(cross(w_i, wa), d) + 2.0 * dot(wa, dd) + dot(u, acc_d))
                  - dot(cross(w_i, c), sub(w_j, w_i)) + gamma_h)
    _add_row(G, row, 0, b_i, scale(-1.0, u), cross(u, add(d, s_i)), R, w_mask, f_i, FK, phit,
             gamma)
    _add_row(G, row, sj, b_j, u, cross(s_j, u), R, w_mask, f_j, FK, phit, gamma)
    _add_row(G, row, sj, b_j, zero, c, R, w_mask, f_j, FK, phit, gamma)
    _add_row(G, row, 0, b_i, zero, scale(-1.0, c), R, w_mask, f_i, FK, phit, gamma)


@njit(cache=True)
def evaluate_rows(kind, mi, mj, ai, bj, drv, marker_body, marker_frame, FK, P, A, S, V, W, R,
                  w_mask, fvals, phi, G, G_body, G_mod, phit, gamma, t, constraint_addr,
                  row_fun, uparams):
    """Fill Φ, G (blocks ``G``, their bodies ``G_body``; the modal columns ``G_mod`` zeroed
    for flexible/kernels.constraint_columns), Φ_t, γ for every primitive row from the marker
    states.

    ``kind, mi, mj, ai, bj, drv`` are per-row arrays (marker indices, axis numbers 0/1/2 of
    marker i and j, driver index into ``fvals`` (n_drv × 3: f, f', f'') or −1); USER rows
    call the user constraint at ``constraint_addr[row_fun[row]]`` (callbacks.addresses) with
    their parameters ``uparams[row]`` at time t. A marker on a moving frame
    (``marker_frame``, states ``FK``) adds the frame's motion to Φ_t and γ (`_add_row`).
    """
    for row in range(G_mod.shape[0]):
        for c in range(G_mod.shape[1]):
            G_mod[row, c] = 0.0
    zero = (0.0, 0.0, 0.0)
    for row in range(kind.size):
        i = mi[row]
        j = mj[row]
        b_i = marker_body[i]
        b_j = marker_body[j]
        f_i = marker_frame[i]
        f_j = marker_frame[j]
        sj = 0 if b_j == b_i else 1  # one body: one block, as the dense sum
        G_body[row, 0] = b_i
        G_body[row, 1] = b_j if sj == 1 else -1
        for s_ in range(2):
            for c in range(6):
                G[row, s_, c] = 0.0
        w_i = row3(W, i)
        w_j = row3(W, j)
        f = 0.0
        fd = 0.0
        fdd = 0.0
        if drv[row] >= 0:
            f = fvals[drv[row], 0]
            fd = fvals[drv[row], 1]
            fdd = fvals[drv[row], 2]
        k = kind[row]
        if k == DOT1:
            a = col3(A, i, ai[row])
            b = col3(A, j, bj[row])
            axb = cross(a, b)
            phi[row] = dot(a, b)
            wa = cross(w_i, a)
            wb = cross(w_j, b)
            phit[row] = 0.0
            gamma[row] = -(dot(cross(w_i, wa), b) + 2.0 * dot(wa, wb) + dot(a, cross(w_j, wb)))
            _add_row(G, row, 0, b_i, zero, axb, R, w_mask, f_i, FK, phit, gamma)
            _add_row(G, row, sj, b_j, zero, scale(-1.0, axb), R, w_mask, f_j, FK, phit, gamma)
        elif k == DOT2:
            a = col3(A, i, ai[row])
            s_i = row3(S, i)
            s_j = row3(S, j)
            d = sub(row3(P, j), row3(P, i))
            phi[row] = dot(a, d) - f
            phit[row] = -fd
            wa = cross(w_i, a)
            dd = sub(row3(V, j), row3(V, i))
            acc_d = sub(cross(w_j, cross(w_j, s_j)), cross(w_i, cross(w_i, s_i)))
            gamma[row] = -(dot(cross(w_i, wa), d) + 2.0 * dot(wa, dd) + dot(a, acc_d)) + fdd
            _add_row(G, row, 0, b_i, scale(-1.0, a), cross(a, add(d, s_i)), R, w_mask, f_i, FK,
                     phit, gamma)
            _add_row(G, row, sj, b_j, a, cross(s_j, a), R, w_mask, f_j, FK, phit, gamma)
        elif k == USER:
            fun = constraint_at(constraint_addr[row_fun[row]])
            _user_row(G, phi, phit, gamma, row, fun, t, i, j, b_i, b_j, sj, uparams[row], P, A,
                      S, V, W, w_i, w_j, R, w_mask, f_i, f_j, FK)
        else:  # ANGLE about z_i: sin(θ − f) = s cos f − c sin f, s = y_i·x_j, c = x_i·x_j
            xi = col3(A, i, 0)
            yi = col3(A, i, 1)
            xj = col3(A, j, 0)
            s = dot(yi, xj)
            c = dot(xi, xj)
            cf = np.cos(f)
            sf = np.sin(f)
            phi[row] = s * cf - c * sf
            ys = cross(yi, xj)  # ds/dw_i (world); ds/dw_j = −ys
            xs = cross(xi, xj)
            cw = sub(scale(cf, ys), scale(sf, xs))
            wij = sub(w_i, w_j)
            s_dot = dot(wij, ys)
            c_dot = dot(wij, xs)
            wy = cross(w_i, yi)
            wx = cross(w_i, xi)
            wxj = cross(w_j, xj)
            quad_s = dot(cross(w_i, wy), xj) + 2.0 * dot(wy, wxj) + dot(yi, cross(w_j, wxj))
            quad_c = dot(cross(w_i, wx), xj) + 2.0 * dot(wx, wxj) + dot(xi, cross(w_j, wxj))
            cos_err = s * sf + c * cf
            phit[row] = -fd * cos_err
            gamma[row] = (-(cf * quad_s - sf * quad_c) + 2.0 * fd * (s_dot * sf + c_dot * cf)
                          + fdd * cos_err + fd * fd * phi[row])
            _add_row(G, row, 0, b_i, zero, cw, R, w_mask, f_i, FK, phit, gamma)
            _add_row(G, row, sj, b_j, zero, scale(-1.0, cw), R, w_mask, f_j, FK, phit, gamma)
