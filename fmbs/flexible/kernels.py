"""Numba kernels of floating-frame flexible bodies (see data.py for the equations).

Coordinates: a flexible body is a body of the system (reference frame at the undeformed centre
of mass, r in world axes, quaternion, v = ṙ, body-fixed ω) plus its modal coordinates η,
stored after all other position coordinates (q = [7 per body | spins | η]) and velocities
(v = [6 per body | η̇]).

Markers sit on FE nodes: the body-frame offset is s = s0 + Φt η, the orientation
exp((Φr η)~) R_BM0, the angular velocity relative to the body J_l(θ) Φr η̇ with J_l the left
Jacobian of SO(3), so positions, velocities and the constraint Jacobian stay consistent for
finite nodal rotations. Forces on such markers act on "pseudo-bodies" (one per flexible marker,
placed at the marker with the body's axes) in the force kernels; ``fold_marker_loads`` moves
them to the body and projects them on the modes (virtual power: Q_η = Φtᵀ Rᵀ F + (J_l Φr)ᵀ τ).

Invariant index layout (data.dof_vectors), nm modes: 0–2 T, 3–5 Rrot, 6–8 E_a s,
9 + 3k + a E_a Φt_k, 9 + 3 nm + k Φ_k.
"""

import numpy as np
from numba import njit

ORDERS = ("full", "linear", "constant")


@njit(cache=True)
def _rotation_projections(y, nm, eta, etad, a):
    """A0ᵀ, (Σ η_k A_k)ᵀ and (Σ η̇_k A_k)ᵀ applied to M z, from y = Vᵀ M z (component a)."""
    p0 = y[3 + a] + y[6 + a]
    p1 = 0.0
    pd = 0.0
    for k in range(nm):
        p1 += eta[k] * y[9 + 3 * k + a]
        pd += etad[k] * y[9 + 3 * k + a]
    return p0, p1, pd


@njit(cache=True)
def inertia_force(inv, nm, order, eta, vB, w, etad, aB, wd, etadd, out):
    """Generalised inertia force of one body into out (6 + nm): body-axes force, body-axes
    torque, modal forces, from Hamel's equations for T = ½ xᵀ M x, x = L(η) ν:

        Q_v = ṗ_v + ω × p_v,  Q_ω = ṗ_ω + ω × p_ω + v_B × p_v,  Q_η = ṗ_η − ∂T/∂η,

    with p = Lᵀ M x (Hamel 1904; Schwertassek & Wallrapp 1999, §5.3). ``vB`` is the velocity
    of the reference origin and ``aB`` = Rᵀ r̈ in body axes. ``order`` 0 keeps T exact
    (full invariants); 1 keeps the terms of the equations up to first order in η (as the
    SID's order 1: M(η) linear, the centrifugal softening kept), 2 makes M(η) = M(0)."""
    n = 9 + 4 * nm
    x0 = np.zeros(n)
    x1 = np.zeros(n)
    d0 = np.zeros(n)
    d1 = np.zeros(n)
    wxv = np.empty(3)
    wxv[0] = w[1] * vB[2] - w[2] * vB[1]
    wxv[1] = w[2] * vB[0] - w[0] * vB[2]
    wxv[2] = w[0] * vB[1] - w[1] * vB[0]
    for a in range(3):
        x0[a] = vB[a]
        x0[3 + a] = w[a]
        x0[6 + a] = w[a]
        d0[a] = aB[a] - wxv[a]
        d0[3 + a] = wd[a]
        d0[6 + a] = wd[a]
    for k in range(nm):
        x0[9 + 3 * nm + k] = etad[k]
        d0[9 + 3 * nm + k] = etadd[k]
        if order < 2:
            for a in range(3):
                x1[9 + 3 * k + a] = eta[k] * w[a]
                d1[9 + 3 * k + a] = eta[k] * wd[a] + etad[k] * w[a]
    yx0 = inv @ x0
    yd0 = inv @ d0
    if order < 2:
        yx = yx0 + inv @ x1
        yd = yd0 + inv @ d1
    else:
        yx = yx0
        yd = yd0
    yx1 = yx - yx0
    yd1 = yd - yd0
    pw = np.empty(3)
    pdw = np.empty(3)
    for a in range(3):
        p0, _, _ = _rotation_projections(yx, nm, eta, etad, a)
        d0a, _, _ = _rotation_projections(yd, nm, eta, etad, a)
        pw[a] = p0
        pdw[a] = d0a
        if order < 2:
            _, p1, _ = _rotation_projections(yx0, nm, eta, etad, a)
            _, d1a, dd = _rotation_projections(yd0, nm, eta, etad, a)
            _, _, pd0 = _rotation_projections(yx0, nm, eta, etad, a)
            pw[a] += p1
            pdw[a] += d1a + pd0
            if order == 0:
                _, p11, pd1 = _rotation_projections(yx1, nm, eta, etad, a)
                _, d11, _ = _rotation_projections(yd1, nm, eta, etad, a)
                pw[a] += p11
                pdw[a] += d11 + pd1
    pv = yx[0:3]
    for a in range(3):
        b = (a + 1) % 3
        c = (a + 2) % 3
        out[a] = yd[a] + w[b] * pv[c] - w[c] * pv[b]
        out[3 + a] = (pdw[a] + w[b] * pw[c] - w[c] * pw[b] + vB[b] * pv[c] - vB[c] * pv[b])
    for k in range(nm):
        q = yd[9 + 3 * nm + k]
        if order < 2:  # the centrifugal softening −ω² Φᵀ M Φ η is linear in η: kept
            for a in range(3):
                q -= w[a] * yx[9 + 3 * k + a]
        out[6 + k] = q


@njit(cache=True)
def left_jacobian(theta):
    """J_l(θ) of SO(3): the angular velocity of exp(θ~) is J_l θ̇; and exp(θ~) itself."""
    phi2 = theta[0] ** 2 + theta[1] ** 2 + theta[2] ** 2
    X = np.array([[0.0, -theta[2], theta[1]], [theta[2], 0.0, -theta[0]],
                  [-theta[1], theta[0], 0.0]])
    X2 = X @ X
    if phi2 < 1e-12:
        a = 1.0 - phi2 / 6.0
        b = 0.5 - phi2 / 24.0
        c = 1.0 / 6.0 - phi2 / 120.0
    else:
        phi = np.sqrt(phi2)
        a = np.sin(phi) / phi
        b = (1.0 - np.cos(phi)) / phi2
        c = (phi - np.sin(phi)) / (phi2 * phi)
    I3 = np.eye(3)
    return I3 + b * X + c * X2, I3 + a * X + b * X2


@njit(cache=True)
def marker_poses(q, nq_rigid, fm_marker, fm_body, fb_qoff, Phit, Phir, ms0, mR0, ms, mR, Jl,
                 rates):
    """Deformed offsets ms and orientations mR of the flexible markers (module docstring);
    the nodal rotation vectors θ go to rates[:, 6:9] for ``marker_rates``."""
    for k in range(fm_marker.size):
        m = fm_marker[k]
        fb = fm_body[k]
        o = nq_rigid + fb_qoff[fb]
        nm = fb_qoff[fb + 1] - fb_qoff[fb]
        theta = np.zeros(3)
        for c in range(3):
            acc = ms0[m, c]
            th = 0.0
            for j in range(nm):
                acc += Phit[k, c, j] * q[o + j]
                th += Phir[k, c, j] * q[o + j]
            ms[m, c] = acc
            theta[c] = th
        J, Rth = left_jacobian(theta)
        Jl[k] = J
        mR[m] = Rth @ mR0[m]
        for c in range(3):
            rates[k, 6 + c] = theta[c]


@njit(cache=True)
def marker_rates(v, nv_rigid, fm_marker, fm_body, fb_qoff, fb_body, Phit, Phir, Jl, R, V, W,
                 rates):
    """Add the deformation rates R Φt η̇ and R J_l Φr η̇ to marker velocities V, W, and keep
    them in ``rates`` (nfm, 9) with R J̇_l θ̇ for the acceleration terms of
    ``constraint_columns`` (θ̇ = Φr η̇; J̇_l θ̇ = b′φ̇ θ×θ̇ + c′φ̇ θ×(θ×θ̇) + c θ̇×(θ×θ̇) for
    J_l = I + b θ~ + c θ~², φ = |θ|)."""
    for k in range(fm_marker.size):
        m = fm_marker[k]
        fb = fm_body[k]
        b = fb_body[fb]
        o = nv_rigid + fb_qoff[fb]
        nm = fb_qoff[fb + 1] - fb_qoff[fb]
        dt = np.zeros(3)
        dr = np.zeros(3)
        for c in range(3):
            for j in range(nm):
                dt[c] += Phit[k, c, j] * v[o + j]
                dr[c] += Phir[k, c, j] * v[o + j]
        jd = _left_jacobian_rate(rates[k, 6:9].copy(), dr)
        dr = Jl[k] @ dr
        for c in range(3):
            acc = 0.0
            for d in range(3):
                acc += R[b, c, d] * jd[d]
            rates[k, 6 + c] = acc
        for c in range(3):
            acc_t = 0.0
            acc_r = 0.0
            for d in range(3):
                acc_t += R[b, c, d] * dt[d]
                acc_r += R[b, c, d] * dr[d]
            V[m, c] += acc_t
            W[m, c] += acc_r
            rates[k, c] = acc_t
            rates[k, 3 + c] = acc_r


@njit(cache=True)
def pseudo_bodies(nb, fm_marker, fm_body, fb_body, r, R, P, r_f, R_f):
    """Frames of the force kernels: the bodies, then one per flexible marker at its origin."""
    for b in range(nb):  # element loops: array assignments compile numba's shape checks
        for i in range(3):
            r_f[b, i] = r[b, i]
            for j in range(3):
                R_f[b, i, j] = R[b, i, j]
    for k in range(fm_marker.size):
        b = fb_body[fm_body[k]]
        for i in range(3):
            r_f[nb + k, i] = P[fm_marker[k], i]
            for j in range(3):
                R_f[nb + k, i, j] = R[b, i, j]


@njit(cache=True)
def constraint_columns(kind_size, mi, mj, marker_flex, marker_body, fm_body, fb_qoff, Phit,
                       Phir, Jl, R, S, W, w_B, rates, G_blk, G_body, G_mod, gamma):
    """Modal columns ``G_mod`` of the constraint Jacobian (its rigid blocks ``G_blk``, bodies
    ``G_body``: joints/primitives.py), and the acceleration terms γ, for rows with markers on
    flexible bodies.

    The rigid kernel gives the row's coefficients of body b, g_P (velocity) and g_ω (body
    angular velocity); the marker's own rotation coefficient is g_rot = R g_ω − S × g_P, so
    ∂row/∂η̇ = g_P·R Φt + g_rot·R J_l Φr. The kernel's γ took the marker as rigid on a body
    turning with the marker's angular velocity W; the marker's true acceleration bias is
    ω×(ω×S) + 2 ω×u̇ (point) and ω×ṙ (axes), with ω = R w_B, u̇ = R Φt η̇ and ṙ = R J_l Φr η̇,
    so γ −= g_P·(ω×(ω×S) − W×(W×S) + 2 ω×u̇) + g_rot·(ω×ṙ + R J̇_l θ̇).
    """
    for row in range(kind_size):
        for side in range(2):
            m = mi[row] if side == 0 else mj[row]
            k = marker_flex[m]
            if k < 0:
                continue
            b = marker_body[m]
            blk = 0 if G_body[row, 0] == b else 1
            fb = fm_body[k]
            o = fb_qoff[fb]
            nm = fb_qoff[fb + 1] - fb_qoff[fb]
            gP = G_blk[row, blk, :3].copy()
            gw = R[b] @ G_blk[row, blk, 3:]
            s = S[m]
            grot = np.empty(3)
            grot[0] = gw[0] - (s[1] * gP[2] - s[2] * gP[1])
            grot[1] = gw[1] - (s[2] * gP[0] - s[0] * gP[2])
            grot[2] = gw[2] - (s[0] * gP[1] - s[1] * gP[0])
            gPB = R[b].T @ gP
            grB = Jl[k].T @ (R[b].T @ grot)
            for j in range(nm):
                acc = 0.0
                for c in range(3):
                    acc += gPB[c] * Phit[k, c, j] + grB[c] * Phir[k, c, j]
                G_mod[row, o + j] += acc
            om = R[b] @ w_B[b]
            Wm = W[m].copy()
            bias_p = (_cross(om, _cross(om, s)) - _cross(Wm, _cross(Wm, s))
                      + 2.0 * _cross(om, rates[k, :3]))
            bias_r = _cross(om, rates[k, 3:6]) + rates[k, 6:9]
            gamma[row] -= gP @ bias_p + grot @ bias_r


@njit(cache=True)
def _left_jacobian_rate(theta, thd):
    """J̇_l(θ) θ̇ (see ``marker_rates``)."""
    phi2 = theta @ theta
    if phi2 < 1e-8:
        phi = np.sqrt(phi2)
        c = 1.0 / 6.0 - phi2 / 120.0
        db_over = -1.0 / 12.0   # b′/φ
        dc_over = -1.0 / 60.0   # c′/φ
    else:
        phi = np.sqrt(phi2)
        sn, cs = np.sin(phi), np.cos(phi)
        c = (phi - sn) / (phi2 * phi)
        db_over = (sn / phi2 - 2.0 * (1.0 - cs) / (phi2 * phi)) / phi
        dc_over = ((1.0 - cs) / (phi2 * phi) - 3.0 * (phi - sn) / (phi2 * phi2)) / phi
    tdot = theta @ thd  # φ φ̇
    txd = _cross(theta, thd)
    return (db_over * tdot) * txd + (dc_over * tdot) * _cross(theta, txd) + c * _cross(thd, txd)


@njit
def _cross(a, b):
    # rotations.cross, inlined: calling that one costs 5-8 % of the flexible residual
    # (benchmarks/ffrf_invariant_orders.py: 39/44/77 against 36/42/71 µs at 8/18/46 modes)
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@njit(cache=True)
def fold_marker_loads(nb, fm_marker, fm_body, fb_body, fb_qoff, Phit, Phir, Jl, r, R, P, f, fq):
    """Move the pseudo-body loads f[nb + k] (world force, body-axes torque about the marker)
    to their bodies and onto the modes (fq)."""
    for k in range(fm_marker.size):
        m = fm_marker[k]
        fb = fm_body[k]
        b = fb_body[fb]
        o = fb_qoff[fb]
        nm = fb_qoff[fb + 1] - fb_qoff[fb]
        F = f[nb + k, :3].copy()
        tau = f[nb + k, 3:].copy()
        d = P[m] - r[b]
        lever = np.empty(3)
        lever[0] = d[1] * F[2] - d[2] * F[1]
        lever[1] = d[2] * F[0] - d[0] * F[2]
        lever[2] = d[0] * F[1] - d[1] * F[0]
        lever_B = R[b].T @ lever
        F_B = R[b].T @ F
        for c in range(3):
            f[b, c] += F[c]
            f[b, 3 + c] += tau[c] + lever_B[c]
        tJ = Jl[k].T @ tau
        for j in range(nm):
            acc = 0.0
            for c in range(3):
                acc += Phit[k, c, j] * F_B[c] + Phir[k, c, j] * tJ[c]
            fq[o + j] += acc
        f[nb + k, :] = 0.0


@njit(cache=True)
def body_forces(q, v, nq_rigid, nv_rigid, fb_body, fb_qoff, fb_order, fb_inv_ptr, inv_flat,
                fb_kg_ptr, kg_flat, omega2, two_zeta_omega, mass, J, gravity, R, vel, w, f,
                fq):
    """Velocity-dependent and elastic forces of every flexible body, beyond the rigid-body
    terms the rigid kernels already put in f (m g, −ω × J0 ω): −(h(η, ω, η̇) − h_rigid),
    −K η − D η̇, and the centrifugal/gravity part of geometric stiffening."""
    for fb in range(fb_body.size):
        b = fb_body[fb]
        o = fb_qoff[fb]
        nm = fb_qoff[fb + 1] - o
        eta = q[nq_rigid + o:nq_rigid + o + nm]
        etad = v[nv_rigid + o:nv_rigid + o + nm]
        inv = inv_flat[fb_inv_ptr[fb]:fb_inv_ptr[fb + 1]].reshape(9 + 4 * nm, 9 + 4 * nm)
        wb = w[b].copy()
        gB = R[b].T @ gravity
        vB = R[b].T @ vel[b]
        out = np.empty(6 + nm)
        inertia_force(inv, nm, fb_order[fb], eta, vB, wb, etad, -gB, np.zeros(3), np.zeros(nm),
                      out)
        Jw = J[b] @ wb
        wJw = np.empty(3)
        wJw[0] = wb[1] * Jw[2] - wb[2] * Jw[1]
        wJw[1] = wb[2] * Jw[0] - wb[0] * Jw[2]
        wJw[2] = wb[0] * Jw[1] - wb[1] * Jw[0]
        dF = np.empty(3)
        for c in range(3):
            dF[c] = out[c] + mass[b] * gB[c]
        dF_W = R[b] @ dF
        for c in range(3):
            f[b, c] -= dF_W[c]
            f[b, 3 + c] -= out[3 + c] - wJw[c]
        for j in range(nm):
            fq[o + j] -= out[6 + j] + omega2[o + j] * eta[j] + two_zeta_omega[o + j] * etad[j]
        if fb_kg_ptr[fb + 1] > fb_kg_ptr[fb]:
            kg = kg_flat[fb_kg_ptr[fb]:fb_kg_ptr[fb + 1]].reshape(15, nm, nm)
            coef = np.zeros(15)
            for c in range(3):
                coef[c] = -gB[c]
            for a in range(3):
                for c in range(3):
                    coef[6 + 3 * a + c] = wb[a] * wb[c]
            for jc in range(15):
                if coef[jc] != 0.0:
                    kq = kg[jc] @ eta
                    for j in range(nm):
                        fq[o + j] -= coef[jc] * kq[j]


@njit(cache=True)
def mass_increment(q, a, nq_rigid, nv_rigid, fb_body, fb_qoff, fb_order, fb_inv_ptr, inv_flat,
                   fb_kg_ptr, kg_flat, mass, J, R, out, o_dyn):
    """out[o_dyn + ...] += (M(q) − M_rigid) a for every flexible body (M_rigid = diag(m, J0),
    which dae_residual._assemble applies), plus the acceleration part of geometric
    stiffening."""
    for fb in range(fb_body.size):
        b = fb_body[fb]
        o = fb_qoff[fb]
        nm = fb_qoff[fb + 1] - o
        eta = q[nq_rigid + o:nq_rigid + o + nm]
        inv = inv_flat[fb_inv_ptr[fb]:fb_inv_ptr[fb + 1]].reshape(9 + 4 * nm, 9 + 4 * nm)
        acc_W = a[6 * b:6 * b + 3].copy()
        aB = R[b].T @ acc_W
        wd = a[6 * b + 3:6 * b + 6].copy()
        etadd = a[nv_rigid + o:nv_rigid + o + nm].copy()
        res = np.empty(6 + nm)
        z3 = np.zeros(3)
        inertia_force(inv, nm, fb_order[fb], eta, z3, z3, np.zeros(nm), aB, wd, etadd, res)
        dF = np.empty(3)
        for c in range(3):
            dF[c] = res[c] - mass[b] * aB[c]
        dF_W = R[b] @ dF
        Jwd = J[b] @ wd
        for c in range(3):
            out[o_dyn + 6 * b + c] += dF_W[c]
            out[o_dyn + 6 * b + 3 + c] += res[3 + c] - Jwd[c]
        for j in range(nm):
            out[o_dyn + nv_rigid + o + j] += res[6 + j]
        if fb_kg_ptr[fb + 1] > fb_kg_ptr[fb]:
            kg = kg_flat[fb_kg_ptr[fb]:fb_kg_ptr[fb + 1]].reshape(15, nm, nm)
            for jc in range(6):
                cj = aB[jc] if jc < 3 else wd[jc - 3]
                if cj != 0.0:
                    kq = kg[jc] @ eta
                    for j in range(nm):
                        out[o_dyn + nv_rigid + o + j] += cj * kq[j]


@njit(cache=True)
def mass_matrix(q, nq_rigid, nv_rigid, fb_body, fb_qoff, fb_order, fb_inv_ptr, inv_flat,
                fb_kg_ptr, kg_flat, mass, J, R, M):
    """Add (M(q) − M_rigid) of every flexible body to M (nv × nv), column by column."""
    nv = M.shape[0]
    a = np.zeros(nv)
    col = np.zeros(nv)
    for fb in range(fb_body.size):
        b = fb_body[fb]
        o = fb_qoff[fb]
        nm = fb_qoff[fb + 1] - o
        for c in range(6 + nm):
            j = 6 * b + c if c < 6 else nv_rigid + o + c - 6
            a[:] = 0.0
            a[j] = 1.0
            col[:] = 0.0
            mass_increment(q, a, nq_rigid, nv_rigid, fb_body[fb:fb + 1], fb_qoff[fb:fb + 2],
                           fb_order[fb:fb + 1], fb_inv_ptr[fb:fb + 2], inv_flat,
                           fb_kg_ptr[fb:fb + 2], kg_flat, mass, J, R, col, 0)
            for i in range(nv):
                M[i, j] += col[i]
