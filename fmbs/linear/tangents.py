"""Tangents of the force elements of a System: its stiffness and damping from the families' law
tangents (forces/base.py).

``force_tangents`` assembles K = −∂Q/∂q and C = −∂Q/∂v (nv × nv, q perturbed as the
integrator's increments: positions in world axes, rotations as body-fixed rotation vectors,
modal coordinates) of the force elements' generalised forces Q = Σ_e Q_e(w_e) from each
family's law tangents (forces/base.py): with the law output w(x, ẋ) and the map Q_e(w),
linear in w,

    −∂Q/∂q = −Q_e(∂w/∂x ∂x/∂q + ∂w/∂ẋ ∂ẋ/∂q) − ∂Q_e(w̄)/∂q,   −∂Q/∂v = −Q_e(∂w/∂ẋ ∂ẋ/∂v).

∂ẋ/∂v is exact (ẋ is linear in v: ẋ at v = e_k); ∂x/∂q = ∂ẋ/∂v as the increments move q
with the velocity coordinates, with J_l(θ)⁻¹ for the rotation-vector components of x, whose
ẋ is the relative angular velocity (``bushing.rotation_vector_rate``). The kinematic terms
∂ẋ/∂q at fixed v (zero at rest) and the geometric term ∂Q_e(w̄)/∂q at the fixed law output
w̄ (F/l across a preloaded line element, the lever of a load as its body turns, a follower
load turning with its marker) are central differences of the kinematics (step
``KINEMATIC_STEP``: truncation O(h²), round-off O(ε/h), about 1e-10 relative). The spin of a
rotor is cyclic: its position column is zero.
"""

import numpy as np

from ..compiled import apply_increment_jit
from ..forces.bushing import rotation_vector_rate

#: step of the central differences of the kinematics [m, rad, modal units]
KINEMATIC_STEP = 6e-6


def _increment(system, q, k, h):
    """q ⊕ h e_k (compiled.apply_increment_jit), None for the spin column of a rotor."""
    s = system
    if k < s.nv_rigid and k % 6 >= 3 and s.w_mask[k // 6, k % 6 - 3] == 0.0:
        return None
    dx = np.zeros(s.nv)
    dx[k] = h
    qk = q.copy()
    apply_increment_jit(qk, dx, s.n_bodies, s.nq_rigid, s.nv_rigid)
    return qk


class _Families:
    """The families' law outputs and tangents at one point, and their generalised forces."""

    def __init__(self, system, st):
        self.s = system
        self.st = st
        self.parts = []
        for fam in system.families:
            nx, nxd, nw = fam.law_shape
            X, Xd = np.zeros((fam.n, nx)), np.zeros((fam.n, nxd))
            fam.coordinates(st, X, Xd)
            W = np.zeros((fam.n, nw))
            Wx, Wxd = np.zeros((fam.n, nw, nx)), np.zeros((fam.n, nw, nxd))
            fam.law(st, X, Xd, W, Wx, Wxd)
            self.parts.append((fam, X, W, Wx, Wxd))

    def rates(self):
        """ẋ of every family at the system's current kinematics."""
        out = []
        for fam, X, *_ in self.parts:
            Xd = np.zeros((fam.n, fam.law_shape[1]))
            fam.coordinates(self.st, np.zeros_like(X), Xd)
            out.append(Xd)
        return out

    def forces(self, loads):
        """Generalised forces (nv,) of the law outputs ``loads`` (one array per family) at the
        system's current kinematics."""
        s = self.s
        f = np.zeros_like(s._f)
        for (fam, *_), W in zip(self.parts, loads):
            fam.apply(self.st, np.ascontiguousarray(W), f)
        return s.fold_forces(f)


class ElementJacobians:
    """The families' law coordinates and their derivatives at (t, q, v, λ): ∂ẋ/∂v (exact),
    ∂ẋ/∂q at fixed v and ∂x/∂q (central differences of the kinematics), and the geometric
    stiffness −∂Q_e(w̄)/∂q at the fixed law outputs w̄ (module docstring); ``tangents``
    assembles K and C from law tangents (the laws' own, or describing functions)."""

    def __init__(self, system, t, q, v, lam_full, evaluation=None):
        s = self.s = system
        (evaluation or s._evaluate)(t, q, v, lam_full)
        st = s.marker_states(t, lam_full, evaluation and evaluation.state)._replace(
            fvals=s._fvals.copy())
        fams = self.fams = _Families(s, st)
        nv = s.nv
        W_bar = [W for _, _, W, _, _ in fams.parts]
        # ∂ẋ/∂v, exact: ẋ is affine in v (the motion of moving frames at v = 0)
        Xd_v = [np.zeros((fam.n, fam.law_shape[1], nv)) for fam, *_ in fams.parts]
        s._kinematics(q, np.zeros(nv), t)
        at_rest = fams.rates()
        for k in range(nv):
            e_k = np.zeros(nv)
            e_k[k] = 1.0
            s._kinematics(q, e_k, t)
            for out, Xd, Xd0 in zip(Xd_v, fams.rates(), at_rest):
                out[:, :, k] = Xd - Xd0
        # ∂ẋ/∂q at fixed v and the geometric term, central differences of the kinematics
        Xd_q = [np.zeros_like(a) for a in Xd_v]
        K = np.zeros((nv, nv))
        for k in range(nv):
            plus, minus = (_increment(s, q, k, sign * KINEMATIC_STEP) for sign in (1.0, -1.0))
            if plus is None:
                continue
            s._kinematics(plus, v, t)
            rates_p, Q_p = fams.rates(), fams.forces(W_bar)
            s._kinematics(minus, v, t)
            rates_m, Q_m = fams.rates(), fams.forces(W_bar)
            for out, a, b in zip(Xd_q, rates_p, rates_m):
                out[:, :, k] = (a - b) / (2.0 * KINEMATIC_STEP)
            K[:, k] = -(Q_p - Q_m) / (2.0 * KINEMATIC_STEP)
        s._kinematics(q, v, t)
        self.K_geometric = K
        self.Xd_v, self.Xd_q = Xd_v, Xd_q
        self.X_q = [_position_map(fam, X, a) for (fam, X, *_), a in zip(fams.parts, Xd_v)]

    def law_tangents(self):
        """([Wx], [Wxd]) of the families' own laws at the point."""
        return ([Wx for *_, Wx, _ in self.fams.parts], [Wxd for *_, Wxd in self.fams.parts])

    def tangents(self, Wx_list, Wxd_list):
        """(K, C) (nv × nv) of the law tangents ``Wx_list``, ``Wxd_list`` (one array per
        family), without the geometric term."""
        nv = self.s.nv
        K, C = np.zeros((nv, nv)), np.zeros((nv, nv))
        for k in range(nv):
            dw_q = [np.einsum("eab,eb->ea", Wx, xq[:, :, k])
                    + np.einsum("eab,eb->ea", Wxd, xdq[:, :, k])
                    for Wx, Wxd, xq, xdq in zip(Wx_list, Wxd_list, self.X_q, self.Xd_q)]
            K[:, k] = -self.fams.forces(dw_q)
            dw_v = [np.einsum("eab,eb->ea", Wxd, xdv[:, :, k])
                    for Wxd, xdv in zip(Wxd_list, self.Xd_v)]
            C[:, k] = -self.fams.forces(dw_v)
        return K, C


def force_tangents(system, t, q, v, lam=None, *, evaluation=None):
    """(K, C): the tangent stiffness −∂Q/∂q and damping −∂Q/∂v (nv × nv) of the force
    elements' generalised forces Q at (t, q, v, λ) (λ: the independent rows' multipliers, fixed;
    zero when None), from the families' law tangents (module docstring). ``evaluation``: a
    ``compiled.Evaluation`` of the system to use (a linearization's, with its inputs held)."""
    s = system
    q = np.array(q, dtype=float).ravel()
    v = np.array(v, dtype=float).ravel()
    if q.shape != (s.nq,) or v.shape != (s.nv,):
        raise ValueError(f"system '{s.name}': `q` needs {s.nq} and `v` {s.nv} entries, got "
                         f"{q.size} and {v.size}.")
    lam_full = np.zeros(s.n_rows_full) if lam is None else s._lam_full(lam)
    ej = ElementJacobians(s, t, q, v, lam_full, evaluation)
    K, C = ej.tangents(*ej.law_tangents())
    return K + ej.K_geometric, C


def _position_map(fam, X, Xd_v):
    """∂x/∂q (n, n_x, nv) from ∂ẋ/∂v: J_l(θ)⁻¹ on a family's rotation-vector components."""
    nx = fam.law_shape[0]
    X_q = Xd_v[:, :nx, :].copy()
    rot = list(fam.rotation_coordinates)
    for e in range(fam.n):
        if rot:
            theta = tuple(X[e, rot])
            T = np.array([rotation_vector_rate(theta, tuple(c)) for c in np.eye(3)]).T
            X_q[e, rot, :] = T @ Xd_v[e, rot, :]
    return X_q


def input_forces(system, t, q, v, lam, ev, slots):
    """∂Q/∂u (nv × n_u) from the families' input maps at (q, v)."""
    s = system
    lam_full = s._lam_full(lam)
    ev(t, q, v, lam_full)
    fams = _Families(s, s.marker_states(t, lam_full, ev.state)._replace(
        fvals=s._fvals.copy()))
    maps = [fam.input_map(fams.st, X, Xd, slots)
            for (fam, X, *_), Xd in zip(fams.parts, fams.rates())]
    return np.column_stack([fams.forces([m[:, :, i] for m in maps])
                            for i in range(slots.size)])


def constraint_stiffness(system, t, q, v, lam):
    """∂(Gᵀλ)/∂q at fixed λ (nv × nv), central differences of G (step KINEMATIC_STEP)."""
    s = system
    K = np.zeros((s.nv, s.nv))
    if lam.size == 0:
        return K
    for k in range(s.nv):
        plus, minus = (_increment(s, q, k, sign * KINEMATIC_STEP) for sign in (1.0, -1.0))
        if plus is None:
            continue
        Gp = s.constraint_terms(t, plus, v)[1]
        Gm = s.constraint_terms(t, minus, v)[1]
        K[:, k] = (Gp - Gm).T @ lam / (2.0 * KINEMATIC_STEP)
    s.constraint_terms(t, q, v)
    return K


