"""User force hook: a numba-compiled function of the relative frame coordinates.

``function(t, x, xd, lam, params, w)`` receives the bushing-style relative coordinates of marker
j in marker i axes (forces/bushing.py): x (6) and xd (9), where xd[6:9] is the spin of body J if
it is a rotor (``spin_axis``; the markers of a rotor are fixed in its carrier frame, so xd[3:6]
excludes the spin), in marker i axes, else zero; ``lam`` the multipliers of an optional joint
(for reaction-dependent forces such as joint friction, Arczewski & Frączek, eq. 2); and a float
array of parameters. It writes into ``w`` (6, zeroed before the call) the wrench (force, torque)
on body J in marker i axes. The function must be ``numba.njit``-compiled; finalize() compiles it
once more as a C callback of that fixed signature, so all user forces of a system are evaluated
from a tuple of function pointers inside the one compiled residual (compiled.py), with no Python
in the loop.

Energy (fmbs/energy.py): the power of a user force on the bodies is not split; its work is
external, except for joint friction (forces/friction.py), whose work is all dissipated.

An element may declare derived output channels (``UserOutputs``: wheel loads, creepages, ... of
a contact element): a second function of the same arguments fills them at the output points
only, never in the residual, so what only the results need costs nothing per step.
"""

from dataclasses import dataclass

import numpy as np
from numba import njit, types
from numba.extending import is_jitted

from .. import callbacks
from ..checks import real_array
from ..results import ChannelSpec
from ..vec3 import matvec, row3, sub
from .base import ENERGY_SUFFIX, ForceFamily
from .bushing import apply_wrench_on_j, relative_frame_coordinates
from .friction import LAWS, SWITCHED_LAWS, joint_friction
from .kinematics import pair_power

_VEC = types.float64[::1]
SIGNATURE = types.void(types.float64, _VEC, _VEC, _VEC, _VEC, _VEC)


def c_callback(function):
    """The C callback of a jitted user-force function (the first-class function value)."""
    return callbacks.c_callback(function, SIGNATURE)


_force_at = callbacks.function_at(SIGNATURE)
#: relative step of the central differences of a user law (ε^(1/3): truncation ≈ round-off)
DIFF_STEP = 6e-6


@njit(cache=True)
def user_coordinates(mi, mj, mb, nb, P, A, V, W, R, w_B, w_C, x, xd):
    """x (6) and ẋ (9) of a user force: ``relative_frame_coordinates`` and the spin of body J
    (``spin_rate_of_body_j``)."""
    relative_frame_coordinates(mi, mj, P, A, V, W, x, xd)
    spin_rate_of_body_j(mb[mj], nb, mi, A, R, w_B, w_C, xd)


@njit(cache=True)
def reactions_of(e, lam, lam_rows, lam_offsets):
    """The multipliers of element e's joint (its ``lam`` argument)."""
    lam_e = np.empty(lam_offsets[e + 1] - lam_offsets[e])
    for k in range(lam_e.size):
        lam_e[k] = lam[lam_rows[lam_offsets[e] + k]]
    return lam_e


@njit(cache=True)
def parameters_of(e, params, in_slots, in_offsets, in_at, fvals, work):
    """The ``params`` argument of element e: its row, or for an element that reads inputs a
    copy in ``work`` with (u, u̇, ü) of each of its inputs from ``in_at[e]`` on."""
    if in_offsets[e + 1] == in_offsets[e]:
        return params[e]
    for k in range(params.shape[1]):
        work[k] = params[e, k]
    for i in range(in_offsets[e + 1] - in_offsets[e]):
        for d in range(3):
            work[in_at[e] + 3 * i + d] = fvals[in_slots[in_offsets[e] + i], d]
    return work


@njit(cache=True)
def _user_jit(fun_addr, fun_idx, mi, mj, params, lam_rows, lam_offsets, in_slots, in_offsets,
              in_at, active, t, lam, fvals, mb, P, A, V, W, r, R, w_B, w_C, f, ch):
    """Add every active element's wrench to ``f`` and write its channels (``active[e]`` 0:
    element e is skipped, by the iteration matrix's columns of bodies it is not on,
    compiled.jacobian_jit)."""
    if mi.size == 0:  # no element: skip the scratch allocations (called every residual)
        return
    x = np.empty(6)
    xd = np.empty(9)
    w = np.empty(6)
    work = np.empty(params.shape[1])
    nb = w_B.shape[0]
    for e in range(mi.size):
        if active[e] == 0:
            continue
        user_coordinates(mi[e], mj[e], mb, nb, P, A, V, W, R, w_B, w_C, x, xd)
        lam_e = reactions_of(e, lam, lam_rows, lam_offsets)
        p = parameters_of(e, params, in_slots, in_offsets, in_at, fvals, work)
        w[:] = 0.0
        _force_at(fun_addr[fun_idx[e]])(t, x, xd, lam_e, p, w)
        apply_wrench_on_j(f, mb[mi[e]], mb[mj[e]], w, A, mi[e], row3(P, mj[e]), r, R)
        for k in range(6):
            ch[e, k] = x[k]
            ch[e, 6 + k] = w[k]


@njit(cache=True)
def _user_coordinates_jit(mi, mj, mb, P, A, V, W, R, w_B, w_C, X, Xd):
    nb = w_B.shape[0]
    for e in range(mi.size):
        user_coordinates(mi[e], mj[e], mb, nb, P, A, V, W, R, w_B, w_C, X[e], Xd[e])


@njit(cache=True)
def _user_law_jit(fun_addr, fun_idx, params, lam_rows, lam_offsets, in_slots, in_offsets, in_at,
                  t, lam, fvals, X, Xd, Wl, Wx, Wxd, derivatives):
    """The user functions' wrenches at (X, Xd) and, if ``derivatives``, their derivatives by
    central differences of the function at the element, steps h = DIFF_STEP·max(1, |x_k|)
    (truncation O(h²), round-off O(ε/h): about 1e-10 relative for a smooth law): 31 calls of
    the function per element against 1 without."""
    w = np.empty(6)
    wp = np.empty(6)
    xx = np.empty(6)
    xxd = np.empty(9)
    work = np.empty(params.shape[1])
    for e in range(fun_idx.size):
        fun = _force_at(fun_addr[fun_idx[e]])
        lam_e = reactions_of(e, lam, lam_rows, lam_offsets)
        p = parameters_of(e, params, in_slots, in_offsets, in_at, fvals, work)
        w[:] = 0.0
        fun(t, X[e], Xd[e], lam_e, p, w)
        for a in range(6):  # element loops: a slice assignment compiles numba's shape checks
            Wl[e, a] = w[a]
        if not derivatives:
            continue
        for c in range(15):
            for a in range(6):
                xx[a] = X[e, a]
            for a in range(9):
                xxd[a] = Xd[e, a]
            value = xx[c] if c < 6 else xxd[c - 6]
            h = DIFF_STEP * max(1.0, abs(value))
            span = (value + h) - (value - h)
            for sign in (1.0, -1.0):
                if c < 6:
                    xx[c] = value + sign * h
                else:
                    xxd[c - 6] = value + sign * h
                wp[:] = 0.0
                fun(t, xx, xxd, lam_e, p, wp)
                for a in range(6):
                    if c < 6:
                        Wx[e, a, c] += sign * wp[a] / span
                    else:
                        Wxd[e, a, c - 6] += sign * wp[a] / span


@njit(cache=True)
def _user_apply_jit(mi, mj, mb, P, A, r, R, Wl, f):
    for e in range(mi.size):
        apply_wrench_on_j(f, mb[mi[e]], mb[mj[e]], Wl[e], A, mi[e], row3(P, mj[e]), r, R)


@njit(cache=True)
def _user_outputs_jit(fun_addr, fun_idx, out_offsets, mi, mj, params, lam_rows, lam_offsets,
                      in_slots, in_offsets, in_at, t, lam, fvals, mb, P, A, V, W, R, w_B, w_C,
                      out):
    """The derived outputs of every element with ``UserOutputs`` into ``out`` (its columns
    ``out_offsets[e]:out_offsets[e + 1]``), from the same arguments as its force function."""
    x = np.empty(6)
    xd = np.empty(9)
    nb = w_B.shape[0]
    for e in range(mi.size):
        if fun_idx[e] < 0:
            continue
        user_coordinates(mi[e], mj[e], mb, nb, P, A, V, W, R, w_B, w_C, x, xd)
        lam_e = reactions_of(e, lam, lam_rows, lam_offsets)
        p = parameters_of(e, params, in_slots, in_offsets, in_at, fvals,
                          np.empty(params.shape[1]))
        values = np.zeros(out_offsets[e + 1] - out_offsets[e])
        _force_at(fun_addr[fun_idx[e]])(t, x, xd, lam_e, p, values)
        out[out_offsets[e]:out_offsets[e + 1]] = values


@njit(cache=True)
def _user_energy_jit(mi, mj, friction, P, A, V, Om, ch, out):
    """ForceFamily.energy: the power of the wrench on the bodies, external; that of joint
    friction (``friction``) dissipated instead (with the opposite sign)."""
    for e in range(mi.size):
        F_W = matvec(A, mi[e], (ch[e, 6], ch[e, 7], ch[e, 8]))  # the wrench on body J
        T_W = matvec(A, mi[e], (ch[e, 9], ch[e, 10], ch[e, 11]))
        power = pair_power(F_W, T_W, row3(P, mj[e]), mi[e], mj[e], P, V, Om)
        out[e, 0] = 0.0
        out[e, 1] = -power if friction[e] else 0.0
        out[e, 2] = 0.0 if friction[e] else power


@njit(cache=True)
def spin_rate_of_body_j(b, nb, mi, A, R, w_B, w_C, xd):
    """xd[6:9]: the spin of body J's rotor (its angular velocity beyond that of the carrier
    frame the markers are fixed in) in marker i axes; zero for other bodies."""
    for k in range(3):
        xd[6 + k] = 0.0
    if 0 <= b < nb:
        s_W = matvec(R, b, sub(row3(w_B, b), row3(w_C, b)))
        for k in range(3):
            xd[6 + k] = A[mi, 0, k] * s_W[0] + A[mi, 1, k] * s_W[1] + A[mi, 2, k] * s_W[2]


@dataclass(frozen=True)
class UserOutputs:
    """Derived output channels of a user-force element (``Model.add_user_force(...,
    outputs=)``), recorded as ``force/<element>/<suffix>`` at the output points only.

    ``function(t, x, xd, lam, params, out) -> None``, numba-compiled, gets the arguments of
    the element's force function and writes the values of ``channels`` in order, each
    channel's components in order, into ``out`` (zeroed; width ``width``). ``channels`` is
    a tuple of ``(suffix, unit, components, description)`` as the families' ``channels``.
    """

    function: object
    channels: tuple

    def __post_init__(self):
        if not is_jitted(self.function):
            raise TypeError(f"UserOutputs: `function` must be compiled with numba.njit, got "
                            f"{type(self.function).__name__}.")
        if isinstance(self.channels, str) or not self.channels:
            raise ValueError("UserOutputs: `channels` must be a non-empty tuple of (suffix, "
                             "unit, components, description).")
        checked = []
        for k, decl in enumerate(self.channels):
            if isinstance(decl, str) or len(decl) != 4:
                raise ValueError(f"UserOutputs: channels[{k}] must be (suffix, unit, "
                                 f"components, description), got {decl!r}.")
            suffix, unit, comps, description = decl
            if suffix in {c[0] for c in UserForce.channels} | {ENERGY_SUFFIX}:
                raise ValueError(f"UserOutputs: channel suffix {suffix!r} is taken by the "
                                 f"user force's own channels.")
            if not isinstance(description, str) or not description.strip():
                raise ValueError(f"UserOutputs: channel {suffix!r} needs a description "
                                 f"(what it is, its frame and sign).")
            spec = ChannelSpec(f"force/element/{suffix}", unit, comps, description)
            checked.append((suffix, spec.unit, spec.components, description))
        suffixes = [c[0] for c in checked]
        if len(set(suffixes)) != len(suffixes):
            raise ValueError(f"UserOutputs: channel suffixes repeat: {suffixes}.")
        object.__setattr__(self, "channels", tuple(checked))
        try:
            c_callback(self.function)
        except Exception as exc:
            raise TypeError(f"UserOutputs: `function` must have the form f(t, x, xd, lam, "
                            f"params, out) -> None for float64 arrays: {exc}") from exc

    @property
    def width(self) -> int:
        """Number of values the function writes."""
        return sum(max(1, len(c[2])) for c in self.channels)


class UserForce(ForceFamily):
    family = "user"
    arrays = (("fun_addr", "i8", 1), ("fun_idx", "i8", 1), ("mi", "i8", 1), ("mj", "i8", 1),
              ("params", "f8", 2), ("lam_rows", "i8", 1), ("lam_offsets", "i8", 1),
              ("in_slots", "i8", 1), ("in_offsets", "i8", 1), ("in_at", "i8", 1),
              ("active", "i8", 1))
    # x (6), ẋ (9: with the spin of body J, ``spin_rate_of_body_j``), w: the wrench on J
    law_shape = (6, 9, 6)
    law_names = (("x", "y", "z", "rx", "ry", "rz"),
                 ("vx", "vy", "vz", "wx", "wy", "wz", "spin_x", "spin_y", "spin_z"))
    rotation_coordinates = (3, 4, 5)
    channels = (("displacement", "m, rad", ("x", "y", "z", "rx", "ry", "rz"),
                 "marker j relative to marker i: translation [m] and rotation vector [rad], "
                 "marker i axes"),
                ("wrench", "N, N m", ("fx", "fy", "fz", "mx", "my", "mz"),
                 "force [N] and torque [N m] of the user function on body J at marker j, "
                 "marker i axes"))
    energy_description = ("external: the work of the wrench on the bodies since the start "
                          "(its power is not split); for joint friction it is dissipated "
                          "instead, all of it, also what a microslip stores while it sticks")

    @staticmethod
    def check(name, p):
        if not is_jitted(p["function"]):
            raise TypeError(f"user force '{name}': `function` must be compiled with numba.njit "
                            f"(got {type(p['function']).__name__}); a Python callback would "
                            f"be called 10^5–10^6 times per run.")
        p["params"] = real_array(f"user force '{name}'", "params", p["params"]).ravel()
        if p.get("outputs") is not None and not isinstance(p["outputs"], UserOutputs):
            raise TypeError(f"user force '{name}': `outputs` must be a fmbs.forces.user."
                            f"UserOutputs, got {type(p['outputs']).__name__}.")
        try:
            c_callback(p["function"])
        except Exception as exc:
            raise TypeError(f"user force '{name}': `function` must have the form "
                            f"f(t, x, xd, lam, params, w) -> None for float64 arrays (see "
                            f"fmbs.forces.user): {exc}") from exc

    def pack(self, marker_id, register_time_function, joint_rows):
        self.mi = self.marker_ids(marker_id, 0)
        self.mj = self.marker_ids(marker_id, 1)
        self.active = np.ones(self.n, dtype=np.int64)
        functions = []
        for e in self.elements:
            if e.params["function"] not in functions:
                functions.append(e.params["function"])
        self.functions = tuple(functions)  # numba functions; their C callbacks: ``funs``
        self._compiled = {}  # the callbacks and their addresses, built on first use
        self.fun_idx = np.array([functions.index(e.params["function"]) for e in self.elements],
                                dtype=np.int64)
        inputs = [e.params.get("inputs") or () for e in self.elements]
        width = max(1, max(e.params["params"].size + 3 * len(i)
                           for e, i in zip(self.elements, inputs)))
        self.params = np.zeros((self.n, width))
        for k, e in enumerate(self.elements):
            self.params[k, : e.params["params"].size] = e.params["params"]
        # inputs read by the function: (u, u̇, ü) of each after the given parameters
        self.in_slots = np.array([register_time_function(u) for i in inputs for u in i],
                                 dtype=np.int64)
        self.in_offsets = np.cumsum([0] + [len(i) for i in inputs]).astype(np.int64)
        self.in_at = np.array([e.params["params"].size for e in self.elements], dtype=np.int64)
        rows, off = [], [0]
        for e in self.elements:
            jr = (joint_rows(e.params["joint"], f"user force '{e.name}'") if e.params["joint"]
                  else [])
            rows.extend(jr)
            off.append(len(rows))
        self.lam_rows = np.array(rows, dtype=np.int64)
        self.lam_offsets = np.array(off, dtype=np.int64)
        self.friction = np.array([e.params["function"] is joint_friction
                                  for e in self.elements], dtype=np.bool_)
        self.outputs = [e.params.get("outputs") for e in self.elements]
        #: per element its describing-function hook (Model.add_user_force) or None
        self.describing = [e.params.get("describing_function") for e in self.elements]
        out_functions = []
        for o in self.outputs:
            if o is not None and o.function not in out_functions:
                out_functions.append(o.function)
        self.out_functions = tuple(out_functions)
        self.out_idx = np.array([-1 if o is None else out_functions.index(o.function)
                                 for o in self.outputs], dtype=np.int64)
        self.out_offsets = np.cumsum([0] + [0 if o is None else o.width
                                            for o in self.outputs]).astype(np.int64)

    def _callbacks(self, key, functions):
        """(C callbacks, their addresses) of ``functions``, built on first use: from numba's
        disk cache after a System is loaded from a pickle, which holds no compiled code."""
        if key not in self._compiled:
            funs = tuple(c_callback(fn) for fn in functions)
            self._compiled[key] = (funs, callbacks.addresses(funs))
        return self._compiled[key]

    @property
    def funs(self):
        return self._callbacks("force", self.functions)[0]

    @property
    def fun_addr(self):
        return self._callbacks("force", self.functions)[1]

    @property
    def out_funs(self):
        return self._callbacks("outputs", self.out_functions)[0]

    @property
    def out_addr(self):
        return self._callbacks("outputs", self.out_functions)[1]

    def __getstate__(self):
        return {k: v for k, v in vars(self).items() if k != "_compiled"}

    def __setstate__(self, state):
        vars(self).update(state)
        self._compiled = {}

    def switched_elements(self):
        """The joint friction elements with a switched law (stiction as a constraint row, the
        microslip anchor: forces/friction.py SWITCHED_LAWS), whose force follows the switch
        state set by events, not (x, ẋ)."""
        return {int(e): f"joint friction law '{LAWS[int(self.params[e, 0])]}' switches between "
                   f"stick and slip by events" for e in np.flatnonzero(self.friction)
                if LAWS[int(self.params[e, 0])] in SWITCHED_LAWS}

    def derived_channels(self, e):
        """The ``UserOutputs`` channels of element e (``()`` if it has none)."""
        return () if self.outputs[e] is None else self.outputs[e].channels

    def evaluate_outputs(self, t, mb, P, A, V, W, R, w_B, w_C, lam, fvals, out, params=None):
        """The derived outputs of all elements into ``out`` (``out_offsets[-1]`` values) from
        the marker states of a System; only at output points (fmbs/outputs.py). ``params``
        in place of the elements' own: a run's (system.SwitchState.user_params)."""
        if self.out_offsets[-1] == 0:
            return
        _user_outputs_jit(self.out_addr, self.out_idx, self.out_offsets, self.mi, self.mj,
                          self.params if params is None else params, self.lam_rows,
                          self.lam_offsets, self.in_slots, self.in_offsets, self.in_at,
                          float(t), lam, fvals, mb, P, A, V, W, R, w_B, w_C, out)

    def energy(self, P, A, V, W, Om, ch, out):
        _user_energy_jit(self.mi, self.mj, self.friction, P, A, V, Om, ch, out)

    def coordinates(self, st, X, Xd):
        _user_coordinates_jit(self.mi, self.mj, st.mb, st.P, st.A, st.V, st.W, st.R, st.w_B,
                              st.w_C, X, Xd)

    def law(self, st, X, Xd, W, Wx, Wxd):
        """The user functions' wrenches; ∂w/∂x, ∂w/∂ẋ by central differences of the function
        at the element (``_user_law_jit``), at the fixed multipliers ``st.lam``, with the run's
        parameters ``st.user_params``."""
        Wx[:] = 0.0
        Wxd[:] = 0.0
        _user_law_jit(self.fun_addr, self.fun_idx, st.user_params, self.lam_rows,
                      self.lam_offsets, self.in_slots, self.in_offsets, self.in_at,
                      float(st.t), st.lam, st.fvals, X, Xd, W, Wx, Wxd, True)

    def wrench(self, st, X, Xd, W):
        """The user functions' wrenches alone: one call of each function, not 31."""
        nx, nxd, nw = self.law_shape
        _user_law_jit(self.fun_addr, self.fun_idx, st.user_params, self.lam_rows,
                      self.lam_offsets, self.in_slots, self.in_offsets, self.in_at,
                      float(st.t), st.lam, st.fvals, X, Xd, W, np.zeros((self.n, nw, nx)),
                      np.zeros((self.n, nw, nxd)), False)

    def input_map(self, st, X, Xd, slots):
        """∂w/∂u: central differences of the law in the inputs' values u (their rates held),
        step DIFF_STEP·max(1, |u|)."""
        nw = self.law_shape[2]
        out = np.zeros((self.n, nw, len(slots)))
        for i, slot in enumerate(slots):
            if slot not in self.in_slots:
                continue
            u = st.fvals[slot, 0]
            h = DIFF_STEP * max(1.0, abs(u))
            W = []
            for value in (u + h, u - h):
                fvals = st.fvals.copy()
                fvals[slot, 0] = value
                Wl = np.zeros((self.n, nw))
                self.wrench(st._replace(fvals=fvals), X, Xd, Wl)
                W.append(Wl)
            out[:, :, i] = (W[0] - W[1]) / ((u + h) - (u - h))
        return out

    def apply(self, st, W, f):
        _user_apply_jit(self.mi, self.mj, st.mb, st.P, st.A, st.r, st.R, W, f)
