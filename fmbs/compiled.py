"""The fused, compiled residual, iteration matrix and projection of a System.

One numba function evaluates the whole multibody residual (body kinematics, marker states,
time functions, all constraint rows, gravity and gyroscopic forces, every built-in force family
and the DAE assembly of formulations.py) from ``args``: the System's arrays behind one
handle, an int64 array (kernel_args.py, groups of `LAYOUT`), which also holds the addresses of
the C callbacks of its user forces and user constraints (callbacks.py). The type of ``args`` is
therefore the same for every model, so these kernels and the compiled integrator
(``integrate.bdf``) that calls them are compiled once per installation and cached on disk,
not once per model, and a call from Python unboxes one array. Called from Python they replace a
dozen kernel dispatches; passed to the compiled integrator the whole run stays in machine code.
"""

import functools

import numba
import numpy as np
from numba import cfunc, njit

from .bodies import body_kinematics, inertial_forces, kinematic_rates
from .callbacks import function_at
from .dae_residual import _assemble
from .flexible import kernels as flexk
from .forces import FAMILIES
from .forces.applied import _applied_jit
from .forces.bilinear_damper import _bilinear_damper_jit
from .forces.bump_stop import _bump_stop_jit
from .forces.bushing import _bushing_jit, relative_frame_coordinates
from .forces.friction import DELTA_MAX, STATE, STRIBECK_ZONE, friction_capacity, microslip
from .forces.spring_damper import _spring_damper_jit
from .forces.tyre import _tyre_jit
from .forces.user import _user_jit
from .joints.primitives import (
    dense_rows,
    evaluate_rows,
    frame_force_frames,
    frame_states,
    marker_states,
)
from .kernel_args import Layout, group_loader, pack
from .kernel_linalg import solve
from .rotations import quaternion_from_rotation_vector, quaternion_multiply, quaternion_rate_matrix
from .timefn import _eval_table

I64 = np.int64
#: codes of ``switch_watch_jit`` (the state of a switched element during a segment); a
#: Stribeck law slips above its zone (SW_FAST) or in it (SW_ZONE), see switching.py
SW_CLOSED, SW_OPEN, SW_STICK, SW_SLIP, SW_MICRO, SW_FAST, SW_ZONE = 0, 1, 2, 3, 4, 5, 6

#: the arrays of the compiled kernels, by group (``build_args`` fills them in this order)
LAYOUT = Layout([
    ("model", [("mass", "f8", 1), ("J", "f8", 3), ("gravity", "f8", 1),
               ("marker_body", "i8", 1), ("marker_s", "f8", 2), ("marker_R", "f8", 3),
               ("row_kind", "i8", 1), ("row_mi", "i8", 1), ("row_mj", "i8", 1),
               ("row_ai", "i8", 1), ("row_bj", "i8", 1), ("row_drv", "i8", 1),
               ("keep_rows", "i8", 1), ("tf_breaks", "f8", 1), ("tf_coeffs", "f8", 2),
               ("tf_first_piece", "i8", 1), ("tf_harmonics", "f8", 2), ("w_mask", "f8", 2),
               ("spin_body", "i8", 1), ("spin_axis", "i8", 1), ("row_fun", "i8", 1),
               ("uparams", "f8", 2), ("constraint_addr", "i8", 1), ("marker_frame", "i8", 1),
               ("frame_fn", "i8", 2)]),
    # the force families' arrays and channels, as each family declares them (forces/*.py)
    *[(name, list(cls.arrays)) for name, cls in FAMILIES.items()],
    ("channels", [(name, "f8", 2) for name in FAMILIES]),
    ("scratch", [("r", "f8", 2), ("R", "f8", 3), ("vel", "f8", 2), ("w", "f8", 2),
                 ("wc", "f8", 2), ("mP", "f8", 2), ("mA", "f8", 3), ("mS", "f8", 2),
                 ("mV", "f8", 2), ("mW", "f8", 2), ("phi", "f8", 1), ("G_blk", "f8", 3),
                 ("G_body", "i8", 2), ("G_mod", "f8", 2), ("phit", "f8", 1),
                 ("gamma", "f8", 1), ("fvals", "f8", 2), ("f", "f8", 2),
                 ("r0", "f8", 1), ("r1", "f8", 1), ("yy", "f8", 1), ("frames", "f8", 2),
                 ("r2", "f8", 1)]),
    ("layout", [("offsets", "i8", 1)]),
    ("jacobian", [("colour_ptr", "i8", 1), ("colour_bodies", "i8", 1), ("rows_ptr", "i8", 1),
                  ("rows_idx", "i8", 1), ("M_rigid", "f8", 2), ("inv_m", "f8", 1),
                  ("project_tol", "f8", 1), ("lambda_forces", "i8", 1), ("M_full", "f8", 2),
                  ("user_colour_ptr", "i8", 1), ("user_colour_elems", "i8", 1)]),
    ("flex", [("dims", "i8", 1), ("body", "i8", 1), ("qoff", "i8", 1), ("order", "i8", 1),
              ("inv_ptr", "i8", 1), ("inv", "f8", 1), ("kg_ptr", "i8", 1), ("kg", "f8", 1),
              ("omega2", "f8", 1), ("damping", "f8", 1), ("fm_marker", "i8", 1),
              ("fm_body", "i8", 1), ("fm_Phit", "f8", 3), ("fm_Phir", "f8", 3),
              ("marker_flex", "i8", 1), ("marker_body_force", "i8", 1), ("ms", "f8", 2),
              ("mRe", "f8", 3), ("Jl", "f8", 3), ("r_f", "f8", 2), ("R_f", "f8", 3),
              ("fq", "f8", 1), ("rates", "f8", 2), ("fgen", "f8", 1)]),
    ("switch", [("codes", "i8", 1), ("rows", "i8", 1), ("mi", "i8", 1), ("mj", "i8", 1),
                ("elem", "i8", 1), ("lam_ptr", "i8", 1), ("lam_rows", "i8", 1)]),
    # addresses of the system's `variant` (evaluate, flexible inertia, flexible mass matrix)
    ("variant", [("addr", "i8", 1)]),
], module=__name__)
globals().update(LAYOUT.records)  # ModelArrays, SpringDamperArrays, ...: numba's cache needs them
G_MODEL, G_CHANNELS, G_SCRATCH, G_LAYOUT, G_JAC, G_FLEX, G_SWITCH, G_VARIANT = (
    LAYOUT.index[g] for g in ("model", "channels", "scratch", "layout", "jacobian", "flex",
                              "switch", "variant"))
G_SPRING, G_BUSHING, G_STOP, G_DAMPER, G_APPLIED, G_USER, G_TYRE = (
    LAYOUT.index[g] for g in ("spring_damper", "bushing", "bump_stop", "bilinear_damper",
                              "applied", "user", "tyre"))
_group = group_loader(LAYOUT)


def entry_point(dispatcher, *example_args):
    """The compiled entry point of ``dispatcher`` for the types of ``example_args``.

    Calling it skips numba's per-call typing of the arguments; for ``args`` (dozens of arrays
    and a tuple of first-class functions, which numba types in Python) that saves ~1 ms per
    call from Python.
    """
    sig = tuple(numba.typeof(a) for a in example_args)
    dispatcher.compile(sig)
    return dispatcher.overloads[sig].entry_point


def family_arrays(system, state=None):
    """The arrays of every force family (``ForceFamily.kernel_arrays``; empty where the system
    has no element of it; the user forces' parameters those of ``state``, a
    system.SwitchState, if given) and the channel arrays (n_elements × the family's
    ``n_channels``), by family name in the order of `FAMILIES`."""
    present = {fam.family: (fam, ch) for fam, ch in zip(system.families, system._ch)}
    arrays, channels = {}, []
    for name, cls in FAMILIES.items():
        fam, ch = present.get(name, (None, None))
        replace = ({"params": state.user_params} if name == "user" and state is not None
                   else {})
        arrays[name] = fam.kernel_arrays(**replace) if fam else cls.empty_arrays()
        channels.append(ch if fam else np.zeros((0, cls.n_channels)))
    return arrays, tuple(channels)


def build_args(dae):
    """``args`` of the compiled functions for a MultibodyDAE: the handle of the arrays of
    `LAYOUT` (an int64 array, kernel_args.py), which also holds the addresses of the user
    functions' C callbacks and of the system's `variant`, and keeps them alive. The rows,
    the user forces' parameters, the time functions' coefficients and the switch codes are
    those of the DAE's run state (``dae.state``, a system.SwitchState), not the System's."""
    s = dae.system
    st = dae.state
    L = dae.L
    inv_m = np.empty(s.nv)
    for b in range(s.n_bodies):
        inv_m[6 * b:6 * b + 3] = 1.0 / s.mass[b]
        inv_m[6 * b + 3:6 * b + 6] = 1.0 / np.diag(s.J[b])
    colour_ptr = np.cumsum([0] + [len(c) for c in dae.colours]).astype(I64)
    colour_bodies = np.array([b for c in dae.colours for b in c], dtype=I64)
    rows_ptr = np.cumsum([0] + [r.size for r in dae._rows_of]).astype(I64)
    rows_idx = (np.concatenate(dae._rows_of) if dae._rows_of else np.zeros(0)).astype(I64)
    layout = np.array([1 if dae.formulation == "ggl" else 0, 1 if dae.accelerations else 0,
                       L.sl_v.start, L.sl_a.start, L.sl_lam.start, L.sl_mu.start,
                       L.sl_mue.start, L.n], dtype=I64)
    inv_m[s.nv_rigid:] = 1.0  # mass-normalised modes
    M_rigid = np.zeros((s.nv, s.nv))
    M_rigid[:s.nv_rigid, :s.nv_rigid] = _rigid_mass(s)
    per_colour = dae.user_colours
    user_ptr = np.cumsum([0] + [len(c) for c in per_colour]).astype(I64)
    user_elems = np.array([e for c in per_colour for e in c], dtype=I64)
    jac = (colour_ptr, colour_bodies, rows_ptr, rows_idx, M_rigid, inv_m,
           np.array([dae.project_tol]), np.array([1 if dae._lambda_forces else 0], dtype=I64),
           np.zeros((s.nv, s.nv)), user_ptr, user_elems)
    return _pack(s, L.n, layout, jac, st)


def evaluation_args(system, state, harmonics=None):
    """A handle for `evaluate_system` alone (no DAE: the iteration-matrix groups are empty),
    on the system's own scratch arrays and the run state ``state`` (a system.SwitchState);
    ``harmonics`` replaces the time functions' harmonics (a linearization holds its inputs
    at given values, fmbs/linear)."""
    z = np.zeros(0, dtype=I64)
    jac = (z, z, z, z, np.zeros((0, 0)), np.zeros(0), np.zeros(1), np.zeros(1, dtype=I64),
           np.zeros((0, 0)), z, z)
    return _pack(system, 0, np.zeros(8, dtype=I64), jac, state, harmonics)


def _pack(s, n, layout, jac, st, harmonics=None):
    """The handle of system ``s`` with ``n`` DAE unknowns, the given layout and jacobian
    groups and the run state ``st``; `evaluate_system` leaves the generalised forces in
    ``flex.fgen``."""
    fams, chans = family_arrays(s, st)
    tf = s.time_functions
    model = (s.mass, s.J, s.gravity, s.marker_body, s.marker_s, s.marker_R, s.row_kind,
             s.row_mi, s.row_mj, s.row_ai, s.row_bj, s.row_drv, st.rows, tf.breaks,
             st.tf_coeffs, tf.first_piece, tf.harmonics if harmonics is None else harmonics,
             s.w_mask, s.spin_body, s.spin_axis, s.row_fun, st.constraint_params,
             s.constraint_addr, s.marker_frame, s.frame_fn)
    scratch = (s._r, s._R, s._vel, s._w, s._wc, s._mP, s._mA, s._mS, s._mV, s._mW, s._phi,
               s._G_blk, s._G_body, s._G_mod, s._phit, s._gamma, s._fvals, s._f, np.zeros(n),
               np.zeros(n), np.zeros(n), s._frames, np.zeros(n))
    flex = (s.flex_dims(), s.flex_body, s.flex_qoff, s.flex_order, s.flex_inv_ptr, s.flex_inv,
            s.flex_kg_ptr, s.flex_kg, s.flex_omega2, s.flex_damping, s.fm_marker, s.fm_body,
            s.fm_Phit, s.fm_Phir, s.marker_flex, s.marker_body_force, s._ms, s._mRe, s._Jl,
            s._r_f, s._R_f, s._fq, s._rates, np.zeros(s.nv))
    callbacks = variant(s.flex_body.size > 0)  # a body of 0 modes still has pseudo-bodies
    u = next((f for f in s.families if f.family == "user"), None)
    return pack(LAYOUT, dict(
        model=model, **fams, channels=chans, scratch=scratch,
        layout=(layout,), jacobian=jac, flex=flex, switch=st.switch,
        variant=(np.array([c.address for c in callbacks], dtype=I64),)),
        keep=(callbacks, s.ufuns, u.funs if u else ()))


class Evaluation:
    """`evaluate_system` of one System from Python: kinematics, constraint rows, channels and
    generalised forces at (t, q, v, λ_full) into the system's scratch arrays, through the
    compiled entry point (a few µs per call). Returns the generalised forces (nv,), a view
    that the next call overwrites."""

    def __init__(self, system, state=None, harmonics=None):
        self.state = system.state() if state is None else state
        self.args = evaluation_args(system, self.state, harmonics)
        self.fgen = _group_arrays(self.args, "flex")[-1]
        self._entry = None

    def __call__(self, t, q, v, lam_full):
        # writable C arrays: a read-only one (a user's) would be another type to numba
        q, v, lam_full = (np.require(a, dtype=float, requirements=("C", "W"))
                          for a in (q, v, lam_full))
        if self._entry is None:
            self._entry = entry_point(evaluate_system, 0.0, q, v, lam_full, self.args)
        self._entry(float(t), q, v, lam_full, self.args)
        return self.fgen


def _group_arrays(handle, gname):
    """The arrays packed in group ``gname`` of a handle (kept alive by its buffer)."""
    start = sum(len(fields) for g, fields in LAYOUT.groups[:LAYOUT.index[gname]])
    return handle.base.arrays[start:start + len(dict(LAYOUT.groups)[gname])]


def _rigid_mass(s):
    M = np.zeros((s.nv_rigid, s.nv_rigid))
    for b in range(s.n_bodies):
        M[6 * b:6 * b + 3, 6 * b:6 * b + 3] = s.mass[b] * np.eye(3)
        M[6 * b + 3:6 * b + 6, 6 * b + 3:6 * b + 6] = s.J[b]
    return M


@njit(cache=True)
def _evaluate(t, q, v, lam_full, h, flex):
    """Kinematics, constraint rows and generalised forces into the scratch arrays; the
    generalised force vector (nv,) ends in the flex group's ``fgen``. ``flex`` is None for
    systems without flexible bodies: numba then prunes those branches before typing, and their
    kernels are never compiled for a rigid system."""
    (mass, J, gravity, mb, ms0, mR0, kind, mi, mj, ai, bj, drv, keep, tb, tc, tfp, th, w_mask,
     spin_body, spin_axis, row_fun, uparams, constraint_addr, marker_frame,
     frame_fn) = _group(h, G_MODEL)
    (r, R, vel, w, wc, P, A, S, V, W, phi, G_blk, G_body, G_mod, phit, gamma, fvals, f, _, _,
     _, FK, _) = _group(h, G_SCRATCH)
    (dims, fb_body, fb_qoff, fb_order, fb_inv_ptr, inv_flat, fb_kg_ptr, kg_flat, omega2, tzo,
     fm_marker, fm_body, Phit, Phir, marker_flex, mb_f, ms, mR, Jl, r_f, R_f, fq, rates,
     fgen) = _group(h, G_FLEX)
    ch_s, ch_b, ch_st, ch_d, ch_a, ch_u, ch_t = _group(h, G_CHANNELS)
    nq_rigid, nv_rigid = dims[0], dims[1]
    nb = mass.size
    body_kinematics(q, v, w_mask, r, R, vel, w, wc)
    if fvals.shape[0] > 0:
        _eval_table(tb, tc, tfp, th, t, fvals)
    if frame_fn.shape[0] > 0:
        frame_states(frame_fn, fvals, FK)
    if flex is not None and fm_marker.size > 0:
        flexk.marker_poses(q, nq_rigid, fm_marker, fm_body, fb_qoff, Phit, Phir, ms0, mR0, ms,
                           mR, Jl, rates)
    marker_states(mb, marker_frame, ms, mR, r, R, vel, wc, FK, P, A, S, V, W)
    if flex is not None and fm_marker.size > 0:
        flexk.marker_rates(v, nv_rigid, fm_marker, fm_body, fb_qoff, fb_body, Phit, Phir, Jl, R,
                           V, W, rates)
    flexk.pseudo_bodies(nb, fm_marker, fm_body, fb_body, r, R, P, r_f, R_f)
    if frame_fn.shape[0] > 0:
        frame_force_frames(nb + fm_marker.size, FK, r_f, R_f)
    evaluate_rows(kind, mi, mj, ai, bj, drv, mb, marker_frame, FK, P, A, S, V, W, R, w_mask,
                  fvals, phi, G_blk, G_body, G_mod, phit, gamma, t, constraint_addr, row_fun,
                  uparams)
    if flex is not None and fm_marker.size > 0:
        flexk.constraint_columns(kind.size, mi, mj, marker_flex, mb, fm_body, fb_qoff, Phit,
                                 Phir, Jl, R, S, W, w, rates, G_blk, G_body, G_mod, gamma)
    f[:, :] = 0.0
    inertial_forces(mass, J, gravity, w, wc, f)
    _spring_damper_jit(*_group(h, G_SPRING)[:], mb_f, P, V, r_f, R_f, f, ch_s)
    _bushing_jit(*_group(h, G_BUSHING)[:], mb_f, P, A, V, W, r_f, R_f, f, ch_b)
    _bump_stop_jit(*_group(h, G_STOP)[:], mb_f, P, A, V, W, r_f, R_f, f, ch_st)
    _bilinear_damper_jit(*_group(h, G_DAMPER)[:], mb_f, P, V, r_f, R_f, f, ch_d)
    _applied_jit(*_group(h, G_APPLIED)[:], fvals, mb_f, P, A, r_f, R_f, f, ch_a)
    _user_jit(*_group(h, G_USER)[:], t, lam_full, fvals, mb_f, P, A, V, W, r_f, R_f, w, wc, f,
              ch_u)
    _tyre_jit(*_group(h, G_TYRE)[:], fvals, mb_f, P, A, V, W, r_f, R_f, f, ch_t)
    if flex is not None and fb_body.size > 0:  # also a flexible body truncated to 0 modes
        fq[:] = 0.0
        flexk.fold_marker_loads(nb, fm_marker, fm_body, fb_body, fb_qoff, Phit, Phir, Jl, r, R,
                                P, f, fq)
        flexk.body_forces(q, v, nq_rigid, nv_rigid, fb_body, fb_qoff, fb_order, fb_inv_ptr,
                          inv_flat, fb_kg_ptr, kg_flat, omega2, tzo, mass, J, gravity, R, vel, w,
                          f, fq)
    for b in range(nb):
        for k in range(6):
            fgen[6 * b + k] = f[b, k]
    if flex is not None:
        for k in range(fq.size):
            fgen[nv_rigid + k] = fq[k]


@njit(cache=True)
def evaluate_system(t, q, v, lam_full, args):
    """Kinematics, constraint rows and generalised forces into the scratch arrays, by the
    system's variant of `_evaluate` (called through its address: its code is compiled
    once per variant and not again into every caller)."""
    _evaluate_at(_group(args, G_VARIANT).addr[0])(t, q, v, lam_full, args)


@njit(cache=True)
def switch_watch_jit(t, y, yp, args, g):
    """Event values of the switched elements (fmbs/switching.py, ``Switches.codes``) at
    (t, y), for the compiled BDF's ``watch``: a closed contact its force −λ, an open one its
    gap Φ, a sticking joint its margin μ_s N − |λ_stick|, a slipping one s·v_rel (a Stribeck
    law above its zone s·v_rel − Z v_s, in it min(s·v_rel, 2 Z v_s − s·v_rel), Z =
    STRIBECK_ZONE), a microslip element at rest Δ_max − |Δ|; every one ends the segment when
    it falls through zero."""
    h = args
    keep = _group(h, G_MODEL).keep_rows
    scratch = _group(h, G_SCRATCH)
    phi_full = scratch.phi
    P, A, V, W = scratch.mP, scratch.mA, scratch.mV, scratch.mW
    dims = _group(h, G_FLEX).dims
    nq = dims[0] + dims[2]
    nv = dims[1] + dims[2]
    o_lam = _group(h, G_LAYOUT).offsets[4]
    lam_full = np.zeros(phi_full.size)
    for k in range(keep.size):
        lam_full[keep[k]] = y[o_lam + k]
    evaluate_system(t, y[:nq], y[nq:nq + nv], lam_full, args)
    codes, rows_sw, mi, mj, elem, lam_ptr, lam_rows = _group(h, G_SWITCH)
    params = _group(h, G_USER).params
    x = np.empty(6)
    xd = np.empty(6)
    for k in range(codes.size):
        c = codes[k]
        if c == SW_CLOSED:
            g[k] = -lam_full[rows_sw[k]]
        elif c == SW_OPEN:
            g[k] = phi_full[rows_sw[k]]
        else:
            relative_frame_coordinates(mi[k], mj[k], P, A, V, W, x, xd)
            p = params[elem[k]]
            if c == SW_STICK:
                lam_j = np.empty(lam_ptr[k + 1] - lam_ptr[k])
                for i in range(lam_j.size):
                    lam_j[i] = lam_full[lam_rows[lam_ptr[k] + i]]
                g[k] = friction_capacity(lam_j, p) - abs(lam_full[rows_sw[k]])
            elif c == SW_SLIP or c == SW_FAST or c == SW_ZONE:
                g[k] = p[STATE] * (xd[5] if int(p[9]) == 1 else xd[2])
                edge = STRIBECK_ZONE * (p[4] / p[6] if int(p[9]) == 1 else p[4])
                if c == SW_FAST:
                    g[k] -= edge
                elif c == SW_ZONE:
                    g[k] = min(g[k], 2.0 * edge - g[k])
            else:
                g[k] = p[DELTA_MAX] - abs(microslip(x, p))


@njit(cache=True)
def residual_jit(t, y, yp, args, out):
    """F(t, y, y′) of the formulation described by args (see formulations.py)."""
    h = args
    model = _group(h, G_MODEL)
    mass, J = model.mass, model.J
    keep = model.keep_rows
    w_mask, spin_body, spin_axis = model.w_mask, model.spin_body, model.spin_axis
    scratch = _group(h, G_SCRATCH)
    phi, phit, gamma = scratch.phi, scratch.phit, scratch.gamma
    layout = _group(h, G_LAYOUT).offsets
    flex = _group(h, G_FLEX)
    dims = flex.dims
    fgen = flex.fgen
    ggl, with_acc, o_v, o_a, o_lam, o_mu, o_mue, n = (layout[0], layout[1], layout[2], layout[3],
                                                       layout[4], layout[5], layout[6], layout[7])
    nq = dims[0] + dims[2]
    nv = dims[1] + dims[2]
    m = keep.size
    q = y[:nq]
    v = y[nq:nq + nv]
    lam = y[o_lam:o_lam + m]
    lam_full = np.zeros(phi.size)
    for k in range(m):
        lam_full[keep[k]] = lam[k]
    evaluate_system(t, q, v, lam_full, args)
    a = y[o_a:o_a + nv] if with_acc == 1 else yp[nq:nq + nv]
    _assemble(ggl == 1, q, v, a, lam, y[o_mu:o_mue], y[o_mue:n], yp[:nq], yp[nq:nq + nv],
              with_acc == 1, keep, phi, scratch.G_blk, scratch.G_body, scratch.G_mod, phit,
              gamma, fgen, mass, J, w_mask, spin_body, spin_axis, out, o_v, o_a, o_lam, o_mu,
              o_mue)
    if dims[2] > 0:
        _inertia_at(_group(h, G_VARIANT).addr[1])(q, a, out, o_a if with_acc == 1 else o_v, h)


@njit(cache=True)
def _g_entry(G_blk, G_body, G_mod, row, c3, nv_rigid):
    """(velocity column, value) of entry ``c3`` of constraint row ``row`` of the compact G
    (6 columns per body of the row's two, then the modal columns); column −1 where the row
    has no such body."""
    if c3 < 12:
        b = G_body[row, c3 // 6]
        if b < 0:
            return -1, 0.0
        return 6 * b + c3 % 6, G_blk[row, c3 // 6, c3 % 6]
    return nv_rigid + c3 - 12, G_mod[row, c3 - 12]


@njit(cache=True)
def all_active(args):
    """Every user-force element active again (after `colour_base`)."""
    active = _group(args, G_USER).active
    for e in range(active.size):
        active[e] = 1


@njit(cache=True)
def colour_base(c, t, y, yp, args, r0):
    """The base residual of colour ``c``'s columns: ``r0`` (the residual at y) when every
    user-force element is on the colour's bodies, else the residual at y with only those
    active (``forces.user._user_jit``), in the scratch ``r2``. The elements left out do not
    change in the colour's columns, so each difference from it is the full one."""
    jac = _group(args, G_JAC)
    active = _group(args, G_USER).active
    lo, hi = jac.user_colour_ptr[c], jac.user_colour_ptr[c + 1]
    if hi - lo == active.size:
        all_active(args)  # after a colour that had a mask
        return r0
    for e in range(active.size):
        active[e] = 0
    for k in range(lo, hi):
        active[jac.user_colour_elems[k]] = 1
    r2 = _group(args, G_SCRATCH).r2
    residual_jit(t, y, yp, args, r2)
    return r2


@njit(cache=True)
def jacobian_jit(t, y, yp, cj, args, Jout):
    """dF/dy + cj dF/dy′ as formulations.MultibodyDAE.jacobian, compiled (``Jout`` is the
    integrator's Fortran-ordered view of its matrix)."""
    h = args
    model = _group(h, G_MODEL)
    scratch = _group(h, G_SCRATCH)
    layout = _group(h, G_LAYOUT).offsets
    jac = _group(h, G_JAC)
    flex = _group(h, G_FLEX)
    mass = model.mass
    keep = model.keep_rows
    G_blk, G_body, G_mod = scratch.G_blk, scratch.G_body, scratch.G_mod
    r0 = scratch.r0
    r1 = scratch.r1
    yy = scratch.yy
    (colour_ptr, colour_bodies, rows_ptr, rows_idx, M_rigid, inv_m, _, lambda_forces,
     Mfull, _, _) = jac
    ggl, with_acc, o_v, o_a, o_lam, o_mu, o_mue = (layout[0], layout[1], layout[2], layout[3],
                                                    layout[4], layout[5], layout[6])
    dims = flex.dims
    nb = mass.size
    nq_rigid, nv_rigid, nf = dims[0], dims[1], dims[2]
    nq = nq_rigid + nf
    nv = nv_rigid + nf
    m = keep.size
    # element loops: array-to-array assignments compile numba's shape checks (6.6 s)
    for i in range(Jout.shape[0]):
        for j in range(Jout.shape[1]):
            Jout[i, j] = 0.0
    for i in range(nv):
        for j in range(nv):
            Mfull[i, j] = M_rigid[i, j]
    if nf > 0:
        _mass_at(_group(h, G_VARIANT).addr[2])(y[:nq], y[nq:nq + nv], Mfull, h)
    residual_jit(t, y, yp, args, r0)
    eps = np.sqrt(np.finfo(np.float64).eps)
    for c in range(colour_ptr.size - 1):
        base = colour_base(c, t, y, yp, args, r0)
        for k in range(13):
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
                h = yy[col] - y[col]
                for p in range(rows_ptr[b], rows_ptr[b + 1]):
                    row = rows_idx[p]
                    Jout[row, col] = (r1[row] - base[row]) / h
    all_active(args)
    if nf > 0:  # modal coordinates and velocities: plain differences over all rows
        for col0 in range(2 * nf):
            col = nq_rigid + col0 if col0 < nf else nq + nv_rigid + col0 - nf
            for i in range(y.size):
                yy[i] = y[i]
            yy[col] += eps * max(1.0, abs(y[col]))
            h = yy[col] - y[col]
            residual_jit(t, yy, yp, args, r1)
            for row in range(r0.size):
                Jout[row, col] = (r1[row] - r0[row]) / h
    for i in range(nq):
        Jout[i, i] += cj
    dyn = o_a if with_acc == 1 else o_v
    if with_acc == 1:
        for i in range(nv):
            Jout[o_v + i, o_v + i] += cj
            Jout[o_v + i, o_a + i] = -1.0
        for i in range(nv):
            for j in range(nv):
                Jout[o_a + i, o_a + j] = Mfull[i, j]
    else:
        for i in range(nv):
            for j in range(nv):
                Jout[o_v + i, o_v + j] += cj * Mfull[i, j]
    # G at (t, q, v): residual_jit(t, y, ...) above left the kinematics of y in the scratch
    # arrays only before the perturbations; re-evaluate
    residual_jit(t, y, yp, args, r1)
    for rr in range(m):
        row = keep[rr]
        for c3 in range(12 + nf):
            c2, g = _g_entry(G_blk, G_body, G_mod, row, c3, nv_rigid)
            if c2 >= 0 and g != 0.0:
                Jout[dyn + c2, o_lam + rr] = g
                if ggl == 0:
                    if with_acc == 1:
                        Jout[o_lam + rr, o_a + c2] = g
                    else:
                        Jout[o_lam + rr, o_v + c2] += cj * g
    if lambda_forces[0] == 1:
        # forces that depend on reactions (user forces with a joint): difference the
        # multiplier columns of the dynamic rows too (their G^T part is exact above)
        residual_jit(t, y, yp, args, r0)
        for k in range(m):
            for i in range(y.size):
                yy[i] = y[i]
            col = o_lam + k
            yy[col] += eps * max(1.0, abs(y[col]))
            h = yy[col] - y[col]
            residual_jit(t, yy, yp, args, r1)
            for row in range(dyn, dyn + nv):
                Jout[row, col] = (r1[row] - r0[row]) / h
        residual_jit(t, y, yp, args, r1)
    if ggl == 1:
        L = np.empty((nb, 4, 3))
        for b in range(nb):
            Lb = quaternion_rate_matrix(y[7 * b + 3:7 * b + 7])
            for k in range(4):  # element loops: see the zeroing of Jout above
                for c2 in range(3):
                    L[b, k, c2] = Lb[k, c2]
            for k in range(4):
                Jout[7 * b + 3 + k, o_mue + b] = -y[7 * b + 3 + k]
        for rr in range(m):  # the row's bodies only: the other entries are zero
            row = keep[rr]
            for side in range(2):
                b = G_body[row, side]
                if b < 0:
                    continue
                for k in range(3):
                    Jout[7 * b + k, o_mu + rr] = G_blk[row, side, k]
                for k in range(4):
                    acc = 0.0
                    for c2 in range(3):
                        acc += L[b, k, c2] * G_blk[row, side, 3 + c2]
                    Jout[7 * b + 3 + k, o_mu + rr] = 0.5 * acc
            for k in range(nf):  # modal coordinates: η' = η̇ − (Gᵀμ)_η
                Jout[nq_rigid + k, o_mu + rr] = G_mod[row, k]


@njit(cache=True)
def jacobian_yp_jit(t, y, yp, cj, args, Bout):
    """dF/dy′ of the formulation described by args (``Bout``: zeroed, Fortran-ordered; ``cj``
    unused): the ``cj`` terms of `jacobian_jit` — I on the kinematic rows, the mass matrix
    M(q) on the dynamic rows (``v′ − a`` with accelerations as unknowns), G on the
    velocity-constraint rows of the index-1 form — for the integrator to re-form the
    iteration matrix at a new cj without new residuals (integrate/bdf.py, ``reform``)."""
    h = args
    keep = _group(h, G_MODEL).keep_rows
    scratch = _group(h, G_SCRATCH)
    layout = _group(h, G_LAYOUT).offsets
    jac = _group(h, G_JAC)
    flex = _group(h, G_FLEX)
    M_rigid, Mfull = jac.M_rigid, jac.M_full
    ggl, with_acc, o_v = layout[0], layout[1], layout[2]
    dims = flex.dims
    nq_rigid, nv_rigid, nf = dims[0], dims[1], dims[2]
    nq = nq_rigid + nf
    nv = nv_rigid + nf
    for i in range(nq):
        Bout[i, i] = 1.0
    if with_acc == 1:
        for i in range(nv):
            Bout[o_v + i, o_v + i] = 1.0
        return
    for i in range(nv):
        for j in range(nv):
            Mfull[i, j] = M_rigid[i, j]
    if nf > 0:
        _mass_at(_group(h, G_VARIANT).addr[2])(y[:nq], y[nq:nq + nv], Mfull, h)
    for i in range(nv):
        for j in range(nv):
            Bout[o_v + i, o_v + j] = Mfull[i, j]
    if ggl == 0:  # G v′ − γ: G at (t, q, v)
        o_lam = layout[4]
        G_blk, G_body, G_mod = scratch.G_blk, scratch.G_body, scratch.G_mod
        r1 = scratch.r1
        residual_jit(t, y, yp, args, r1)
        for rr in range(keep.size):
            row = keep[rr]
            for c3 in range(12 + nf):
                c2, g = _g_entry(G_blk, G_body, G_mod, row, c3, nv_rigid)
                if c2 >= 0:
                    Bout[o_lam + rr, o_v + c2] += g


@njit(cache=True)
def apply_increment_jit(q, dx, nb, nq_rigid, nv_rigid):
    for k in range(dx.size - nv_rigid):  # modal coordinates
        q[nq_rigid + k] += dx[nv_rigid + k]
    for b in range(nb):
        for k in range(3):
            q[7 * b + k] += dx[6 * b + k]
        e = quaternion_multiply(q[7 * b + 3:7 * b + 7],
                                quaternion_from_rotation_vector(dx[6 * b + 3:6 * b + 6]))
        nrm = np.sqrt(np.sum(e * e))
        for k in range(4):
            q[7 * b + 3 + k] = e[k] / nrm


@njit(cache=True)
def project_jit(t, y, yp, args):
    """Index-1 drift projection (formulations.MultibodyDAE.project), compiled, in place."""
    h = args
    model = _group(h, G_MODEL)
    scratch = _group(h, G_SCRATCH)
    jac = _group(h, G_JAC)
    flex = _group(h, G_FLEX)
    mass = model.mass
    keep = model.keep_rows
    w_mask, spin_body, spin_axis = model.w_mask, model.spin_body, model.spin_axis
    phi_full, phit_full = scratch.phi, scratch.phit
    G_blk, G_body, G_mod = scratch.G_blk, scratch.G_body, scratch.G_mod
    inv_m = jac.inv_m
    tol = jac.project_tol[0]
    dims = flex.dims
    nb = mass.size
    nq_rigid, nv_rigid = dims[0], dims[1]
    nq = nq_rigid + dims[2]
    nv = nv_rigid + dims[2]
    m = keep.size
    q = y[:nq]
    v = y[nq:nq + nv]
    for b in range(nb):
        nrm = np.sqrt(np.sum(q[7 * b + 3:7 * b + 7] ** 2))
        for k in range(4):
            q[7 * b + 3 + k] /= nrm
    if m > 0:
        lam_full = np.zeros(phi_full.size)
        for _ in range(3):
            evaluate_system(t, q, v, lam_full, args)
            phi = phi_full[keep]
            if np.abs(phi).max() <= tol:
                break
            G = dense_rows(G_blk, G_body, G_mod, keep, nv)
            dx = -(G.T @ solve(G @ G.T, phi))
            apply_increment_jit(q, dx, nb, nq_rigid, nv_rigid)
        evaluate_system(t, q, v, lam_full, args)
        G = dense_rows(G_blk, G_body, G_mod, keep, nv)
        res = G @ v + phit_full[keep]
        Gm = G * inv_m
        corr = inv_m * (G.T @ solve(Gm @ G.T, res))
        for i in range(nv):
            v[i] -= corr[i]
    kinematic_rates(q, v, w_mask, spin_body, spin_axis, yp[:nq])
    for k in range(dims[2]):
        yp[nq_rigid + k] = v[nv_rigid + k]


# ------------------------------------------------------------------ variants
# `_evaluate` is compiled once per kind of system (with or without flexible bodies), so that a
# rigid system never compiles the floating-frame kernels; the flexible inertia terms of the
# residual and the iteration matrix likewise. The variants are C callbacks whose addresses are
# in the handle: the residual, Jacobian, projection and event kernels above are compiled once for
# every kind of system, and call them through their address.
def _evaluate_rigid(t, q, v, lam_full, h):
    _evaluate(t, q, v, lam_full, h, None)


def _evaluate_flexible(t, q, v, lam_full, h):
    _evaluate(t, q, v, lam_full, h, True)


def _flex_inertia(q, a, out, offset, h):
    """(M(q) − diag(m, J₀)) a of the flexible bodies, added to ``out[offset:]``."""
    model = _group(h, G_MODEL)
    flex = _group(h, G_FLEX)
    dims = flex.dims
    flexk.mass_increment(q, a, dims[0], dims[1], flex.body, flex.qoff, flex.order, flex.inv_ptr,
                         flex.inv, flex.kg_ptr, flex.kg, model.mass, model.J,
                         _group(h, G_SCRATCH).R, out, offset)


def _flex_mass_matrix(q, v, M, h):
    """The flexible bodies' part of the mass matrix M(q), added to ``M``."""
    model = _group(h, G_MODEL)
    scratch = _group(h, G_SCRATCH)
    flex = _group(h, G_FLEX)
    dims = flex.dims
    body_kinematics(q, v, model.w_mask, scratch.r, scratch.R, scratch.vel, scratch.w,
                    scratch.wc)
    flexk.mass_matrix(q, dims[0], dims[1], flex.body, flex.qoff, flex.order, flex.inv_ptr,
                      flex.inv, flex.kg_ptr, flex.kg, model.mass, model.J, scratch.R, M)


def _no_flex_inertia(q, a, out, offset, h):  # pragma: no cover - compiled only
    pass


def _no_flex_mass_matrix(q, v, M, h):  # pragma: no cover - compiled only
    pass




_VEC = numba.types.float64[::1]
_HANDLE = numba.types.int64[::1]
#: signatures of the variant callbacks: evaluate, flexible inertia, flexible mass matrix
EVALUATE_SIGNATURE = numba.types.void(numba.types.float64, _VEC, _VEC, _VEC, _HANDLE)
INERTIA_SIGNATURE = numba.types.void(_VEC, _VEC, _VEC, numba.types.int64, _HANDLE)
MASS_SIGNATURE = numba.types.void(_VEC, _VEC, numba.types.float64[:, ::1], _HANDLE)
_evaluate_at = function_at(EVALUATE_SIGNATURE)
_inertia_at = function_at(INERTIA_SIGNATURE)
_mass_at = function_at(MASS_SIGNATURE)


def args_type():
    """numba's type of ``build_args(dae)``, the same for every model (an int64 array), so
    that the kernels and the integrator can be compiled without a model (fmbs/warmup.py)."""
    return _HANDLE


@functools.cache
def variant(flexible):
    """(evaluate, flexible inertia, flexible mass matrix) C callbacks for systems with or
    without flexible bodies; compiled on first use and cached on disk."""
    evaluate = cfunc(EVALUATE_SIGNATURE, cache=True)(
        _evaluate_flexible if flexible else _evaluate_rigid)
    inertia = cfunc(INERTIA_SIGNATURE, cache=True)(
        _flex_inertia if flexible else _no_flex_inertia)
    mass = cfunc(MASS_SIGNATURE, cache=True)(
        _flex_mass_matrix if flexible else _no_flex_mass_matrix)
    return evaluate, inertia, mass
