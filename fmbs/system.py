"""The compiled system: flat arrays, batched kernels and the equations of motion.

Coordinates (DESIGN.md, decision 3). Per body b:

- q_b = (r, e): centre-of-mass position in world axes (3) and a unit quaternion (4);
- v_b = (v, w_B): centre-of-mass velocity in world axes (3) and body-fixed angular velocity (3).

Rotors (bodies with a ``spin_axis``, axisymmetric) use a carrier frame C that follows the body
except for the spin about the axis a (a Resal frame, as railway codes treat wheelsets): e is
the carrier's quaternion, w = (w_C + ω_a a) in carrier axes with ω_a the total spin rate and
w_C ⊥ a the carrier's angular velocity; the spin angle φ (φ̇ = ω_a) is an extra, cyclic
position coordinate stored after those of all bodies (q = [7 per body | φ per rotor]). Nothing
depends on φ, so it is left out of the error test and of linearisations; markers are fixed in
the carrier, the inertia J is constant there, and Euler's law in the carrier reads
J ẇ + w_C × (J w) = τ (Magnus, *Kreisel*, 1971, §3.3).

With these the mass matrix is constant and block-diagonal, M_b = diag(m I, J_B), the
Newton–Euler equations are M v̇ = f − Gᵀλ with f containing the gyroscopic torque −w×Jw, and
the kinematic equations are ṙ = v, ė = ½ L(e) w_B (rotations.py). Constraints Φ(q, t) = 0 have
the velocity form G(q) v + Φ_t = 0 and acceleration form G v̇ = γ (joints/primitives.py).

The ``System`` never stores state: every method takes (t, q, v, λ) explicitly, and the state
of the switched elements (the constraint rows in the equations, the friction states, the hold
values of stuck joints) in a ``SwitchState`` owned by the run (``state=``; default: a fresh
one on the System's own rows). After finalize no run, statics or assembly writes its
parameter arrays (tests/core/test_system_state.py hashes them); they are not flagged
read-only, because numba types a read-only array as another type and would compile every
kernel called from Python a second time (about 20 s of a first run). The arrays whose names
start with ``_`` are the kernels' scratch. A System pickles: the compiled
pieces (C callbacks of user functions, their addresses) are rebuilt on first use after
loading, from numba's disk cache, and user functions are pickled by reference.
"""

from __future__ import annotations

import pickle

import numpy as np

from . import timefn
from .assembly import assemble_initial_state
from .bodies import body_kinematics, kinematic_rates
from .callbacks import addresses
from .compiled import Evaluation
from .flexible import kernels as flexk
from .forces import FAMILIES
from .forces.base import MarkerStates
from .joints.library import DRIVER_KINDS, JOINT_ROWS
from .joints.primitives import (
    ANGLE,
    DOT2,
    FRAME_COORDINATES,
    FRAME_STATE,
    KIND_NAMES,
    USER,
    dense_rows,
    evaluate_rows,
    frame_force_frames,
    frame_states,
    marker_states,
)
from .joints.user import c_callback
from .pickling import dumps_by_reference, function_owners
from .rotations import rotation_matrix

EVALUATION_CACHE = 16  # compiled evaluations kept per System (one per run state)
TRIANGLE_TOL = 1e-9  # relative tolerance of the inertia triangle inequality


def _empty_switch_spec():
    z = np.zeros(0, dtype=np.int64)
    return (z, z.copy(), z.copy(), z.copy(), z.copy(), np.zeros(1, np.int64), z.copy())


class SwitchState:
    """The state of the switched elements in one run (simulate, statics, assembly), apart
    from the System, which is not written after finalize (fmbs/switching.py changes it).

    ``rows``: the constraint rows (indices of the full rows) in the equations;
    ``user_params``: the user forces' parameters (n × width), which carry the state of
    switched joint friction (forces/friction.py: STATE, ANCHOR); ``constraint_params``: the
    user constraints' parameters per row; ``tf_coeffs``: the coefficients of the time
    functions, which carry the hold values of the stick rows; ``switch``: the arrays of the
    compiled event kernel (compiled.switch_watch_jit), its codes first. The parameters are
    the run's copies: user functions get them as writable arrays. ``with_rows`` gives the
    state on other rows with the same arrays, ``with_user_params`` the state with other
    user-force parameters.
    """

    __slots__ = ("rows", "user_params", "constraint_params", "tf_coeffs", "switch")

    def __init__(self, rows, user_params, constraint_params, tf_coeffs, switch):
        self.rows = np.ascontiguousarray(rows, dtype=np.int64)
        self.user_params = user_params
        self.constraint_params = constraint_params
        self.tf_coeffs = tf_coeffs
        self.switch = switch

    def with_rows(self, rows):
        return SwitchState(rows, self.user_params, self.constraint_params, self.tf_coeffs,
                           self.switch)

    def with_user_params(self, user_params):
        return SwitchState(self.rows, user_params, self.constraint_params, self.tf_coeffs,
                           self.switch)


def _evaluation_key(state):
    """The arrays of a switch state by identity: the key of its compiled evaluation."""
    return tuple(id(a) for a in (state.rows, state.user_params, state.constraint_params,
                                 state.tf_coeffs, *state.switch))


class System:
    """A finalized model. Built by ``Model.finalize()``; see the module docstring."""

    def __init__(self, model, bodies, markers_info, rows, row_labels, drivers_fn, families,
                 joint_row_ranges):
        self.name = model.name
        self.model = model
        self.body_names = [b.name for b in bodies]
        self.n_bodies = nb = len(bodies)
        rotors = [(k, "xyz".index(b.spin_axis)) for k, b in enumerate(bodies)
                  if b.spin_axis is not None]
        self.spin_body = np.array([k for k, _ in rotors], dtype=np.int64)
        self.spin_axis = np.array([a for _, a in rotors], dtype=np.int64)
        self.w_mask = np.ones((nb, 3))
        for k, a in rotors:
            self.w_mask[k, a] = 0.0
        self.nq = 7 * nb + len(rotors)
        self.nv = 6 * nb
        self.mass = np.array([b.mass for b in bodies], dtype=float)
        self.J = np.array([b.inertia for b in bodies], dtype=float).reshape(nb, 3, 3)
        self.J_inv = np.linalg.inv(self.J) if nb else self.J.copy()
        self.com = np.array([b.com for b in bodies], dtype=float).reshape(nb, 3)
        self.gravity = model.gravity.copy()
        (self.marker_body, self.marker_frame, self.marker_s, self.marker_R,
         self.frame_fn) = markers_info
        self.frame_names = []  # moving frames (model.MovingFrame), in frame_fn's order
        (self.row_kind, self.row_mi, self.row_mj, self.row_ai, self.row_bj,
         self.row_drv) = rows
        self.row_labels_full = row_labels  # (element name, equation name) per full row
        self.time_functions = drivers_fn
        self.families = families
        self.joint_row_ranges = joint_row_ranges  # element name -> (start, stop) full rows
        self.n_rows_full = self.row_kind.size
        self.keep_rows = np.arange(self.n_rows_full)
        # user constraint rows (joints/user.py): function index per row (−1: none), params
        self.constraint_functions = ()  # their numba functions (C callbacks: ufuns)
        self.row_fun = np.full(self.n_rows_full, -1, dtype=np.int64)
        self.uparams = np.zeros((self.n_rows_full, 1))
        self._compiled = {}  # compiled pieces, built on first use (not pickled)
        self.removed_rows = []
        self._ch_offsets = {}
        # scratch arrays
        self._r = np.zeros((nb, 3))
        self._R = np.zeros((nb, 3, 3))
        self._vel = np.zeros((nb, 3))
        self._w = np.zeros((nb, 3))
        self._wc = np.zeros((nb, 3))
        self._phi = np.zeros(self.n_rows_full)
        self._phit = np.zeros(self.n_rows_full)
        self._gamma = np.zeros(self.n_rows_full)
        self._fvals = np.zeros((len(drivers_fn.first_piece) - 1, 3))
        self._f = np.zeros((nb, 6))
        nm = self.marker_body.size
        self._mP = np.zeros((nm, 3))
        self._mA = np.zeros((nm, 3, 3))
        self._mS = np.zeros((nm, 3))
        self._mV = np.zeros((nm, 3))
        self._mW = np.zeros((nm, 3))
        self._frames = np.zeros((self.frame_fn.shape[0], FRAME_STATE))
        self._ch = [np.zeros((fam.n, fam.n_channels)) for fam in families]
        self.q0 = None
        self.v0 = None
        self._setup_flexible(bodies, [])

    # ---------------------------------------------------------------- flexible bodies
    def _setup_flexible(self, bodies, marker_objects):
        """Arrays of the flexible bodies and of the markers on them (flexible/kernels.py)."""
        nb = self.n_bodies
        flex = [(k, b) for k, b in enumerate(bodies) if hasattr(b, "data")]  # FlexibleBody
        self.nq_rigid = 7 * nb + self.spin_body.size
        self.nv_rigid = 6 * nb
        self.flex_body = np.array([k for k, _ in flex], dtype=np.int64)
        self.flex_names = [b.name for _, b in flex]
        n_modes = [b.data.n_modes for _, b in flex]
        self.flex_qoff = np.cumsum([0] + n_modes).astype(np.int64)
        self.n_flex = int(self.flex_qoff[-1])
        self.nq = self.nq_rigid + self.n_flex
        self.nv = self.nv_rigid + self.n_flex
        self.flex_order = np.array([flexk.ORDERS.index(b.invariants) for _, b in flex],
                                   dtype=np.int64)
        invs = [b.data.invariants.ravel() for _, b in flex]
        self.flex_inv_ptr = np.cumsum([0] + [i.size for i in invs]).astype(np.int64)
        self.flex_inv = np.concatenate(invs) if invs else np.zeros(0)
        kgs = [b.data.geometric_stiffness.ravel() if b.geometric_stiffening else np.zeros(0)
               for _, b in flex]
        self.flex_kg_ptr = np.cumsum([0] + [k.size for k in kgs]).astype(np.int64)
        self.flex_kg = np.concatenate(kgs) if kgs else np.zeros(0)
        self.flex_omega2 = np.concatenate([b.data.omega**2 for _, b in flex] or [np.zeros(0)])
        self.flex_damping = np.concatenate([2 * b.data.damping_ratios * b.data.omega
                                            for _, b in flex] or [np.zeros(0)])
        slot = {k: i for i, (k, _) in enumerate(flex)}
        nmax = max(n_modes, default=0)
        fm = [(mk, slot[self.marker_body[mk]], m) for mk, m in enumerate(marker_objects)
              if self.marker_body[mk] in slot]
        self.fm_marker = np.array([mk for mk, _, _ in fm], dtype=np.int64)
        self.fm_body = np.array([sl for _, sl, _ in fm], dtype=np.int64)
        self.fm_Phit = np.zeros((len(fm), 3, nmax))
        self.fm_Phir = np.zeros((len(fm), 3, nmax))
        for k, (mk, sl, m) in enumerate(fm):
            modes = flex[sl][1].data.mode_shapes[m.node_index]
            self.fm_Phit[k, :, :modes.shape[1]] = modes[:3]
            self.fm_Phir[k, :, :modes.shape[1]] = modes[3:]
        self.marker_flex = np.full(self.marker_body.size, -1, dtype=np.int64)
        self.marker_flex[self.fm_marker] = np.arange(len(fm))
        self.marker_body_force = self.marker_body.copy()
        self.marker_body_force[self.fm_marker] = nb + np.arange(len(fm))
        nfm = len(fm)
        n_fr = self.frame_fn.shape[0]
        on_frame = self.marker_frame >= 0  # their loads: kept after the flexible markers'
        self.marker_body_force[on_frame] = nb + nfm + self.marker_frame[on_frame]
        self._ms = self.marker_s.copy()
        self._mRe = self.marker_R.copy()
        self._Jl = np.zeros((nfm, 3, 3))
        self._rates = np.zeros((nfm, 9))
        self._r_f = np.zeros((nb + nfm + n_fr, 3))
        self._R_f = np.zeros((nb + nfm + n_fr, 3, 3))
        self._f = np.zeros((nb + nfm + n_fr, 6))
        self._fq = np.zeros(self.n_flex)
        # G per row: two 6-column body blocks, their bodies, the modal columns (primitives.py)
        self._G_blk = np.zeros((self.n_rows_full, 2, 6))
        self._G_body = np.full((self.n_rows_full, 2), -1, dtype=np.int64)
        self._G_mod = np.zeros((self.n_rows_full, self.n_flex))
        self._qv = (np.zeros(self.nq), np.zeros(self.nv))

    # ---------------------------------------------------------------- compiled pieces, state
    @property
    def ufuns(self):
        """C callbacks of the user constraints (joints/user.py), built on first use."""
        if "ufuns" not in self._compiled:
            self._compiled["ufuns"] = tuple(c_callback(f) for f in self.constraint_functions)
        return self._compiled["ufuns"]

    @property
    def constraint_addr(self):
        """Entry addresses of ``ufuns`` (int64), built on first use."""
        if "constraint_addr" not in self._compiled:
            self._compiled["constraint_addr"] = addresses(self.ufuns)
        return self._compiled["constraint_addr"]

    def state(self, rows=None):
        """A fresh ``SwitchState`` on ``rows`` (default: the independent constraint rows
        ``keep_rows``) with copies of the System's arrays that a run changes or hands to
        user functions."""
        fam = next((f for f in self.families if f.family == "user"), None)
        return SwitchState(self.keep_rows if rows is None else rows,
                           fam.params.copy() if fam is not None else np.zeros((0, 1)),
                           self.uparams.copy(), self.time_functions.coeffs.copy(),
                           _empty_switch_spec())

    def __getstate__(self):
        """A picklable copy of the state: no compiled pieces (rebuilt on first use), user
        functions by reference (module and name), an error naming the element otherwise."""
        state = {k: v for k, v in vars(self).items() if k != "_compiled"}
        return {"system": dumps_by_reference(state, function_owners(self))}

    def __setstate__(self, data):
        vars(self).update(pickle.loads(data["system"]))
        self._compiled = {}

    def flex_dims(self):
        return np.array([self.nq_rigid, self.nv_rigid, self.n_flex, self.fm_marker.size],
                        dtype=np.int64)


    # ---------------------------------------------------------------- sizes and names
    @property
    def n_constraints(self):
        """Independent constraint equations (after removing redundant ones)."""
        return self.keep_rows.size

    @property
    def constraint_labels(self):
        return [self.row_labels_full[i] for i in self.keep_rows]

    def coordinate_names(self, rows=None):
        """Names of q, v and of the multipliers of ``rows`` (default: ``keep_rows``)."""
        q, v = [], []
        for b in self.body_names:
            q += [f"{b}.{c}" for c in ("x", "y", "z", "e0", "e1", "e2", "e3")]
            v += [f"{b}.{c}" for c in ("vx", "vy", "vz", "wx", "wy", "wz")]
        q += [f"{self.body_names[b]}.spin" for b in self.spin_body]
        for fb, name in enumerate(self.flex_names):
            n = self.flex_qoff[fb + 1] - self.flex_qoff[fb]
            q += [f"{name}.eta{k + 1}" for k in range(n)]
            v += [f"{name}.etad{k + 1}" for k in range(n)]
        rows = self.keep_rows if rows is None else rows
        lam = [f"{e}.{eq}" for e, eq in (self.row_labels_full[i] for i in rows)]
        return {"q": q, "v": v, "lam": lam}

    # ---------------------------------------------------------------- kernels
    def _kinematics(self, q, v, t=None):
        """Body and marker states at (q, v) into the scratch arrays; a system with moving
        frames needs the time ``t`` [s] (their time functions: the system's own, an input or
        a switch's value in a state's coefficients does not move a frame)."""
        self._qv = (q, v)
        body_kinematics(q, v, self.w_mask, self._r, self._R, self._vel, self._w, self._wc)
        if self.frame_fn.shape[0]:
            if t is None:
                raise RuntimeError(f"system '{self.name}' has moving frames "
                                   f"{self.frame_names}: its kinematics need the time t.")
            self.time_functions.evaluate(float(t), self._fvals)
            frame_states(self.frame_fn, self._fvals, self._frames)
        nfm = self.fm_marker.size
        if nfm:
            flexk.marker_poses(q, self.nq_rigid, self.fm_marker, self.fm_body, self.flex_qoff,
                               self.fm_Phit, self.fm_Phir, self.marker_s, self.marker_R,
                               self._ms, self._mRe, self._Jl, self._rates)
        marker_states(self.marker_body, self.marker_frame, self._ms, self._mRe, self._r,
                      self._R, self._vel, self._wc, self._frames, self._mP, self._mA, self._mS,
                      self._mV, self._mW)
        if nfm:
            flexk.marker_rates(v, self.nv_rigid, self.fm_marker, self.fm_body, self.flex_qoff,
                               self.flex_body, self.fm_Phit, self.fm_Phir, self._Jl, self._R,
                               self._mV, self._mW, self._rates)
        flexk.pseudo_bodies(self.n_bodies, self.fm_marker, self.fm_body, self.flex_body,
                            self._r, self._R, self._mP, self._r_f, self._R_f)
        frame_force_frames(self.n_bodies + nfm, self._frames, self._r_f, self._R_f)

    def _state(self, state):
        return self.state() if state is None else state

    def _time_functions(self, t, state):
        if self._fvals.shape[0]:
            self.time_functions.evaluate(t, self._fvals, state.tf_coeffs)

    def _constraints_full(self, t, state=None):
        state = self._state(state)
        self._time_functions(t, state)
        args = (self.row_kind, self.row_mi, self.row_mj, self.row_ai, self.row_bj,
                self.row_drv, self.marker_body, self.marker_frame, self._frames, self._mP,
                self._mA, self._mS, self._mV, self._mW, self._R, self.w_mask, self._fvals,
                self._phi, self._G_blk, self._G_body, self._G_mod, self._phit, self._gamma,
                float(t),
                self.constraint_addr, self.row_fun, state.constraint_params)
        evaluate_rows(*args)
        if self.fm_marker.size:
            flexk.constraint_columns(self.row_kind.size, self.row_mi, self.row_mj,
                                     self.marker_flex, self.marker_body, self.fm_body,
                                     self.flex_qoff, self.fm_Phit, self.fm_Phir, self._Jl,
                                     self._R, self._mS, self._mW, self._w, self._rates,
                                     self._G_blk, self._G_body, self._G_mod, self._gamma)

    def constraint_terms(self, t, q, v, state=None):
        """Φ, G (dense, rows × nv, expanded from the per-row blocks), Φ_t, γ of the rows of
        ``state`` (default: the independent rows) at (t, q, v); see joints/primitives.py."""
        state = self._state(state)
        self._kinematics(q, v, t)
        self._constraints_full(t, state)
        k = np.ascontiguousarray(state.rows, dtype=np.int64)
        G = dense_rows(self._G_blk, self._G_body, self._G_mod, k, self.nv)
        return self._phi[k], G, self._phit[k], self._gamma[k]

    def _lam_full(self, lam, rows=None):
        full = np.zeros(self.n_rows_full)
        full[self.keep_rows if rows is None else rows] = lam
        return full

    def _evaluate(self, t, q, v, lam_full, state=None):
        """Kinematics, constraint rows, element channels and generalised forces at
        (t, q, v, λ_full) into the scratch arrays by the compiled evaluation
        (``compiled.evaluate_system``, the residual's own path) on the arrays of ``state``
        (default: a state of the System's own, ``state()``, made once), through a handle built
        for them on first use; returns f (nv,), a view the next call overwrites."""
        if state is None:
            state = self._compiled.get("state")
            if state is None:
                state = self._compiled["state"] = self.state()
        cache = self._compiled.setdefault("evaluations", {})
        key = _evaluation_key(state)
        ev = cache.get(key)
        if ev is None:
            if len(cache) >= EVALUATION_CACHE:
                cache.clear()
            ev = cache[key] = Evaluation(self, state)  # it holds the keyed arrays alive
        return ev(t, q, v, lam_full)

    def use_evaluation(self, state, evaluation):
        """Evaluate on the arrays of ``state`` through ``evaluation`` (a compiled.Evaluation
        of them, e.g. one with held time functions: fmbs/linear)."""
        cache = self._compiled.setdefault("evaluations", {})
        if len(cache) >= EVALUATION_CACHE:
            cache.clear()
        cache[_evaluation_key(state)] = evaluation

    def _forces_kinematics_done(self, t, lam_full, state=None):
        """f(t, q, v, λ) (nv,) at the (q, v) of the last ``_kinematics``, a new array."""
        q, v = self._qv
        return self._evaluate(t, q, v, lam_full, state).copy()

    def generalized_forces(self, t, q, v, lam=None, state=None):
        """f(t, q, v, λ): applied, gravity and gyroscopic forces (nv,), per body (F_W, τ_B);
        λ of the rows of ``state`` (default: the independent rows)."""
        state = self._state(state)
        self._kinematics(q, v, t)
        lam_full = (np.zeros(self.n_rows_full) if lam is None else
                    self._lam_full(lam, state.rows))
        return self._forces_kinematics_done(t, lam_full, state)

    def marker_states(self, t, lam_full, state=None):
        """The ``forces.base.MarkerStates`` of the last evaluation (the scratch arrays), with
        the user-force parameters of ``state`` (default: a fresh ``state()``)."""
        return MarkerStates(self.marker_body_force, self._mP, self._mA, self._mV, self._mW,
                            self._r_f, self._R_f, self._w, self._wc, self._fvals, float(t),
                            lam_full, self._state(state).user_params)

    def fold_forces(self, f):
        """Generalised forces (nv,) of body forces ``f`` ((n_bodies + flexible markers) × 6,
        as the families write them) at the last kinematics: a flexible body's marker loads
        folded into its frame and modal coordinates (``flexible.kernels.fold_marker_loads``)."""
        fq = np.zeros(self.n_flex)
        if self.flex_body.size:  # also a flexible body truncated to 0 modes
            f = f.copy()
            flexk.fold_marker_loads(self.n_bodies, self.fm_marker, self.fm_body, self.flex_body,
                                    self.flex_qoff, self.fm_Phit, self.fm_Phir, self._Jl,
                                    self._r, self._R, self._mP, f, fq)
        return np.concatenate([f[:self.n_bodies].reshape(-1), fq])

    def mass_matrix(self, q=None):
        """M (nv × nv): constant block-diagonal for rigid bodies; with flexible bodies it
        depends on q (their modal coordinates and orientations), which is then required."""
        M = np.zeros((self.nv, self.nv))
        for b in range(self.n_bodies):
            M[6 * b:6 * b + 3, 6 * b:6 * b + 3] = self.mass[b] * np.eye(3)
            M[6 * b + 3:6 * b + 6, 6 * b + 3:6 * b + 6] = self.J[b]
        if self.n_flex:
            if q is None:
                raise ValueError("mass_matrix: a system with flexible bodies needs `q`.")
            body_kinematics(q, np.zeros(self.nv), self.w_mask, self._r, self._R, self._vel,
                            self._w, self._wc)
            flexk.mass_matrix(q, self.nq_rigid, self.nv_rigid, self.flex_body, self.flex_qoff,
                              self.flex_order, self.flex_inv_ptr, self.flex_inv,
                              self.flex_kg_ptr, self.flex_kg, self.mass, self.J, self._R, M)
        return M

    def mass_inverse_diag_blocks(self):
        return self.mass, self.J_inv

    def kinematic_rates(self, q, v):
        out = np.empty(self.nq)
        kinematic_rates(q, v, self.w_mask, self.spin_body, self.spin_axis, out)
        out[self.nq_rigid:] = v[self.nv_rigid:]
        return out

    def accelerations(self, t, q, v, lam_guess=None, iterations=20, state=None):
        """v̇ and λ (of the rows of ``state``, default: the independent rows) from the
        index-1 system [M Gᵀ; G 0][v̇; λ] = [f; γ] (Arczewski & Frączek, eq. 4); forces that
        depend on λ are resolved by fixed-point iteration."""
        state = self._state(state)
        M = self.mass_matrix(q)
        phi, G, phit, gamma = self.constraint_terms(t, q, v, state)
        rows = state.rows
        m = G.shape[0]
        lam = np.zeros(m) if lam_guess is None else lam_guess.copy()
        A = np.block([[M, G.T], [G, np.zeros((m, m))]])
        for _ in range(iterations):
            f = self._forces_kinematics_done(t, self._lam_full(lam, rows), state)
            sol = np.linalg.solve(A, np.concatenate([f, gamma]))
            a, lam_new = sol[:self.nv], sol[self.nv:]
            if np.allclose(lam_new, lam, rtol=1e-12, atol=1e-12):
                return a, lam_new
            lam = lam_new
        return a, lam

    # ---------------------------------------------------------------- energy and outputs
    def energy(self, q, v):
        """(kinetic, potential) [J]: potential of gravity (datum: the world origin) plus the
        strain energy of flexible bodies (``energy_terms``)."""
        T, V, U = self.energy_terms(q, v)
        return T, V + U.sum()

    def energy_terms(self, q, v):
        """(kinetic [J], potential of gravity [J] with the datum at the world origin, strain
        energy ½ Σ ω_k² η_k² of every flexible body (n_flexible,) [J]) at (q, v); the kinetic
        energy is ½ vᵀ M(q) v (flexible bodies: the mass matrix of their invariants)."""
        if self.n_flex:
            M = self.mass_matrix(q)
            T = 0.5 * v @ M @ v
        body_kinematics(q, v, self.w_mask, self._r, self._R, self._vel, self._w, self._wc)
        if not self.n_flex:
            T = 0.0
            for b in range(self.n_bodies):
                vb = self._vel[b]
                wb = self._w[b]
                T += 0.5 * self.mass[b] * vb @ vb + 0.5 * wb @ self.J[b] @ wb
        V = 0.0
        for b in range(self.n_bodies):
            V -= self.mass[b] * self.gravity @ self._r[b]
        U = np.zeros(self.flex_body.size)
        for fb, b in enumerate(self.flex_body):
            o, e = self.flex_qoff[fb], self.flex_qoff[fb + 1]
            nm = e - o
            eta = q[self.nq_rigid + o:self.nq_rigid + e]
            inv = self.flex_inv[self.flex_inv_ptr[fb]:self.flex_inv_ptr[fb + 1]].reshape(
                9 + 4 * nm, 9 + 4 * nm)
            C1 = inv[0:3, 9 + 3 * nm:9 + 4 * nm]  # first moment of the modes
            V -= self.gravity @ (self._R[b] @ (C1 @ eta))
            U[fb] = 0.5 * np.sum(self.flex_omega2[o:e] * eta**2)
        return T, V, U

    def body_frame_pose(self, q, b):
        """Position of the user's body frame origin and R_WB of body index b."""
        r = q[7 * b:7 * b + 3]
        R = rotation_matrix(q[7 * b + 3:7 * b + 7])
        return r - R @ self.com[b], R

    def describe(self):
        lines = [f"System '{self.name}': {self.n_bodies} bodies, {self.nq} position and "
                 f"{self.nv} velocity coordinates, {self.n_constraints} independent constraint "
                 f"equations ({len(self.removed_rows)} redundant removed), "
                 f"{self.nv - self.n_constraints} degrees of freedom"]
        if self.frame_names:
            lines.append(f"  moving frames (no unknowns): {', '.join(self.frame_names)}")
        for el, eq in self.removed_rows:
            lines.append(f"  removed redundant equation: {el}.{eq}")
        return "\n".join(lines)


# ==================================================================== building
def _check_body(b):
    label = f"body '{b.name}'"
    if not np.isfinite(b.mass) or b.mass <= 0:
        raise ValueError(f"{label}: mass must be positive and finite, got {b.mass}.")
    J = b.inertia
    if not np.all(np.isfinite(J)):
        raise ValueError(f"{label}: inertia has non-finite entries.")
    scale = max(np.abs(J).max(), 1e-300)
    if np.abs(J - J.T).max() > 1e-9 * scale:
        raise ValueError(f"{label}: inertia tensor is not symmetric:\n{J}")
    ev = np.linalg.eigvalsh(0.5 * (J + J.T))
    if ev[0] <= 0:
        raise ValueError(f"{label}: inertia tensor is not positive definite "
                         f"(principal moments {ev}).")
    if ev[0] + ev[1] < ev[2] * (1 - TRIANGLE_TOL):
        raise ValueError(f"{label}: principal moments of inertia {ev} violate the triangle "
                         f"inequality I1 + I2 ≥ I3: no real mass distribution has them.")


def _check_spin_axis(b):
    """A cyclic spin needs a body that looks the same at every spin angle: inertia symmetric
    about the axis through the CoM, and every marker origin on that axis."""
    k = "xyz".index(b.spin_axis)
    others = [i for i in range(3) if i != k]
    J = b.inertia
    scale = np.abs(J).max()
    off = [J[k, others[0]], J[k, others[1]], J[others[0], others[1]]]
    if (abs(J[others[0], others[0]] - J[others[1], others[1]]) > 1e-9 * scale
            or max(abs(x) for x in off) > 1e-9 * scale):
        raise ValueError(f"body '{b.name}': spin_axis '{b.spin_axis}' needs an inertia tensor "
                         f"symmetric about that axis (equal transverse moments, no products), "
                         f"got\n{J}")
    for m in b.markers.values():
        radial = (m.position - b.com)[others]
        if np.abs(radial).max() > 1e-12 * max(1.0, np.abs(m.position).max()):
            raise ValueError(f"marker '{m.path}': off the spin axis '{b.spin_axis}' of body "
                             f"'{b.name}' (radial offset {radial}); elements attached off the "
                             f"axis would make the spin angle matter.")


def _check_connected(model):
    used = set()
    elements = [("joint", j.name, (j.marker_i, j.marker_j)) for j in model.joints.values()]
    elements += [("driver", d.name, (d.marker_i, d.marker_j)) for d in model.drivers.values()]
    elements += [("force element", f.name, f.markers) for f in model.forces.values()]
    elements += [("constraint", c.name, (c.marker_i, c.marker_j))
                 for c in model.constraints.values()]
    for kind, name, markers in elements:
        used |= {m.body.name for m in markers}
        if all(m.body.is_ground or m.body.is_frame for m in markers):
            # a moving frame's motion is prescribed: such an element acts on no body
            raise ValueError(f"{kind} '{name}' has its markers on "
                             f"{', '.join(sorted({repr(m.body.name) for m in markers}))} "
                             f"only (the ground and moving frames, whose motion is given): it "
                             f"acts on no body.")
    for b in model.bodies.values():
        if b.name not in used and not b.free:
            raise ValueError(f"body '{b.name}' is connected to nothing (no joint, driver or "
                             f"force element); connect it or add it with free=True.")


def build_system(model, *, assemble=True, keep=(), tol=1e-10, move_tol=1e-6):
    """Check ``model`` and compile it; see ``Model.finalize``."""
    if not model.bodies:
        raise ValueError(f"model '{model.name}' has no bodies.")
    bodies = list(model.bodies.values())
    for b in bodies:
        _check_body(b)
        if b.spin_axis is not None:
            if hasattr(b, "data"):
                raise ValueError(f"body '{b.name}': a flexible body cannot have a spin_axis.")
            _check_spin_axis(b)
    _check_connected(model)
    index = {b.name: k for k, b in enumerate(bodies)}
    for name in keep:
        if name not in index:
            raise ValueError(f"finalize: `keep` names unknown body '{name}'.")

    # markers: index every marker referenced by a joint, driver or force element
    marker_index = {}
    m_body, m_frame, m_s, m_R, m_obj = [], [], [], [], []
    frames = list(model.frames.values())
    frame_index = {f.name: k for k, f in enumerate(frames)}

    def marker_id(m):
        key = id(m)
        if key not in marker_index:
            marker_index[key] = len(m_body)
            m_obj.append(m)
            m_frame.append(frame_index[m.body.name] if m.body.is_frame else -1)
            if m.body.is_ground or m.body.is_frame:  # a frame's: in its axes, at its origin
                m_body.append(-1)
                m_s.append(m.position.copy())
                m_R.append(m.orientation.copy())
            else:
                m_body.append(index[m.body.name])
                m_s.append(m.position - m.body.com)
                m_R.append(m.orientation.copy())
        return marker_index[key]

    # time functions: drivers first, then loads; an input (timefn.Input) has one slot, taken
    # where it is first used, the unused ones after all others
    functions = []
    input_slot = {}

    def register(fn):
        if isinstance(fn, timefn.Input):
            if model.inputs.get(fn.name) is not fn:
                raise ValueError(f"input '{fn.name}' is not an input of model '{model.name}' "
                                 f"(add it with model.add_input).")
            if fn.name in input_slot:
                return input_slot[fn.name]
            input_slot[fn.name] = len(functions)
        functions.append(fn)
        return len(functions) - 1

    kind, mi, mj, ai, bj, drv, labels = [], [], [], [], [], [], []
    joint_row_ranges = {}
    for j in model.joints.values():
        start = len(kind)
        for k, a, b_, eq in JOINT_ROWS[j.kind]:
            kind.append(k)
            mi.append(marker_id(j.marker_i))
            mj.append(marker_id(j.marker_j))
            ai.append(a)
            bj.append(b_)
            drv.append(-1)
            labels.append((j.name, eq))
        joint_row_ranges[j.name] = (start, len(kind))
    for d in model.drivers.values():
        joint_row_ranges[d.name] = (len(kind), len(kind) + 1)
        kind.append(DRIVER_KINDS[d.kind])
        mi.append(marker_id(d.marker_i))
        mj.append(marker_id(d.marker_j))
        ai.append(d.axis)
        bj.append(0)
        drv.append(register(d.function))
        labels.append((d.name, d.kind))

    # moving frames: the rows of their coordinates' time functions (−1: zero)
    frame_fn = np.full((len(frames), 6), -1, dtype=np.int64)
    for k, fr in enumerate(frames):
        for c, name in enumerate(FRAME_COORDINATES):
            if fr.functions[name] is not None:
                frame_fn[k, c] = register(fr.functions[name])

    # user constraints (joints/user.py): one USER row each; unilateral ones are switched
    ufuns, row_fun, uparams, unilateral_rows = [], {}, {}, {}
    for c in model.constraints.values():
        joint_row_ranges[c.name] = (len(kind), len(kind) + 1)
        if c.function not in ufuns:
            ufuns.append(c.function)
        row_fun[len(kind)] = ufuns.index(c.function)
        uparams[len(kind)] = c.params
        if c.unilateral:
            unilateral_rows[c.name] = len(kind)
        kind.append(USER)
        mi.append(marker_id(c.marker_i))
        mj.append(marker_id(c.marker_j))
        ai.append(0)
        bj.append(0)
        drv.append(-1)
        labels.append((c.name, "phi"))

    # stiction rows of switched joint friction (fmbs/switching.py): the held joint coordinate,
    # a constant time function whose value the switch sets; not part of the assembly
    stick_rows = {}
    for fname, (jname, constraint) in model.stiction.items():
        if not constraint:
            continue
        j = model.joints[jname]
        stick_rows[fname] = len(kind)
        kind.append(DOT2 if j.kind == "prismatic" else ANGLE)
        mi.append(marker_id(j.marker_i))
        mj.append(marker_id(j.marker_j))
        ai.append(2)
        bj.append(0)
        drv.append(register(timefn.constant(0.0)))
        labels.append((fname, "stick"))

    def joint_rows(jname, who):
        if jname not in joint_row_ranges or (jname not in model.joints
                                             and jname not in model.constraints):
            raise ValueError(f"{who}: unknown joint '{jname}' for the reaction-dependent force.")
        s, e = joint_row_ranges[jname]
        return list(range(s, e))

    # force families: all elements of a family in one kernel
    groups = {}
    for el in model.forces.values():
        groups.setdefault(el.family, []).append(el)
    families = [FAMILIES[name](els, marker_id, register, joint_rows)
                for name, els in groups.items()]

    for u in model.inputs.values():
        register(u)
    rows = (np.array(kind, dtype=np.int64), np.array(mi, dtype=np.int64),
            np.array(mj, dtype=np.int64), np.array(ai, dtype=np.int64),
            np.array(bj, dtype=np.int64), np.array(drv, dtype=np.int64))
    markers = (np.array(m_body, dtype=np.int64), np.array(m_frame, dtype=np.int64),
               np.array(m_s, dtype=float).reshape(-1, 3),
               np.array(m_R, dtype=float).reshape(-1, 3, 3), frame_fn)
    table = timefn.TimeFunctionTable.pack(functions)
    system = System(model, bodies, markers, rows, labels, table, families, joint_row_ranges)
    system.row_kind_names = [KIND_NAMES[k] for k in kind]
    system.frame_names = [f.name for f in frames]
    system.input_names = list(model.inputs)
    system.input_slots = np.array([input_slot[n] for n in model.inputs], dtype=np.int64)
    system.stick_rows = stick_rows
    system.unilateral_rows = unilateral_rows
    if ufuns:
        system.constraint_functions = tuple(ufuns)
        width = max(p.size for p in uparams.values()) or 1
        system.uparams = np.zeros((len(kind), width))
        for row, k in row_fun.items():
            system.row_fun[row] = k
            system.uparams[row, :uparams[row].size] = uparams[row]
    system.switched_friction = list(model.stiction)
    switched = list(stick_rows.values()) + list(unilateral_rows.values())
    system.permanent_rows = np.setdiff1d(np.arange(len(kind)),
                                         np.array(switched, dtype=np.int64))
    system._setup_flexible(bodies, m_obj)
    system.marker_paths = [m.path for m in m_obj]  # 'body.marker' of every marker index
    if assemble:
        assemble_initial_state(system, bodies, [index[n] for n in keep], tol=tol,
                               move_tol=move_tol)
    return system
