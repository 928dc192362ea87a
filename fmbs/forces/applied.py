"""Time-dependent applied forces and torques at a marker.

Each of the 3 force and 3 torque components is a time function (fmbs.timefn) evaluated in the
shared table; ``frame="world"`` keeps the direction fixed in space, ``frame="marker"`` makes the
load follow the marker's axes (a follower load).
"""

import numpy as np
from numba import njit

from ..vec3 import matvec, row3
from .base import ForceFamily, time_function_components
from .kinematics import apply_force, apply_torque, wrench_power


@njit
def applied_law(e, fidx, fvals):
    """The law of element e: its force and torque components, the values of their time
    functions or inputs (world axes, or marker axes for a follower load); linear in those."""
    F = (fvals[fidx[e, 0], 0], fvals[fidx[e, 1], 0], fvals[fidx[e, 2], 0])
    T = (fvals[fidx[e, 3], 0], fvals[fidx[e, 4], 0], fvals[fidx[e, 5], 0])
    return F, T


@njit
def apply_load(f, b, m, follower, F, T, P, A, r, R):
    """The load (F, T) at marker m's origin onto body b: rotated by the marker's axes first for
    a follower load. Returns the world force and torque."""
    if follower:
        F = matvec(A, m, F)
        T = matvec(A, m, T)
    apply_force(f, b, F, row3(P, m), r, R)
    apply_torque(f, b, T, R)
    return F, T


@njit(cache=True)
def _applied_jit(mk, fidx, follower, fvals, mb, P, A, r, R, f, ch):
    for e in range(mk.size):
        m = mk[e]
        F, T = applied_law(e, fidx, fvals)
        F, T = apply_load(f, mb[m], m, follower[e], F, T, P, A, r, R)
        for k in range(3):
            ch[e, k] = F[k]
            ch[e, 3 + k] = T[k]


@njit(cache=True)
def _applied_law_jit(fidx, fvals, W):
    for e in range(fidx.shape[0]):
        F, T = applied_law(e, fidx, fvals)
        for k in range(3):
            W[e, k] = F[k]
            W[e, 3 + k] = T[k]


@njit(cache=True)
def _applied_apply_jit(mk, follower, mb, P, A, r, R, W, f):
    for e in range(mk.size):
        m = mk[e]
        apply_load(f, mb[m], m, follower[e], (W[e, 0], W[e, 1], W[e, 2]),
                   (W[e, 3], W[e, 4], W[e, 5]), P, A, r, R)


@njit(cache=True)
def _applied_energy_jit(mk, P, V, Om, ch, out):
    """ForceFamily.energy: the power F·v + T·Ω of the load on its body is external."""
    for e in range(mk.size):
        out[e, 0] = 0.0
        out[e, 1] = 0.0
        out[e, 2] = wrench_power((ch[e, 0], ch[e, 1], ch[e, 2]), (ch[e, 3], ch[e, 4], ch[e, 5]),
                                 row3(P, mk[e]), mk[e], P, V, Om)


class Applied(ForceFamily):
    family = "applied"
    arrays = (("mk", "i8", 1), ("fidx", "i8", 2), ("follower", "b1", 1))
    law_shape = (0, 0, 6)  # no relative coordinates; w: the force and torque components
    channels = (("force", "N", ("x", "y", "z"), "applied force at the marker origin, world "
                 "axes"),
                ("torque", "N m", ("x", "y", "z"), "applied torque, world axes"))
    energy_description = "external: the work of the load on its body since the start"

    @staticmethod
    def check(name, p):
        label = f"force '{name}'"
        if p["frame"] not in ("world", "marker"):
            raise ValueError(f"{label}: `frame` must be 'world' or 'marker', got {p['frame']!r}.")
        p["force"] = time_function_components(label, "force", p["force"])
        p["torque"] = time_function_components(label, "torque", p["torque"])

    def pack(self, marker_id, register_time_function, joint_rows):
        self.mk = self.marker_ids(marker_id, 0)
        self.fidx = np.array([[register_time_function(fn) for fn in e.params["force"]
                               + e.params["torque"]] for e in self.elements],
                             dtype=np.int64).reshape(-1, 6)
        self.follower = np.array([e.params["frame"] == "marker" for e in self.elements])

    def coordinates(self, st, X, Xd):
        pass

    def law(self, st, X, Xd, W, Wx, Wxd):
        _applied_law_jit(self.fidx, st.fvals, W)

    def apply(self, st, W, f):
        _applied_apply_jit(self.mk, self.follower, st.mb, st.P, st.A, st.r, st.R, W, f)

    def input_map(self, st, X, Xd, slots):
        """∂w/∂u: 1 where a component is the input (its time function slot)."""
        return (self.fidx[:, :, None] == np.asarray(slots)[None, None, :]).astype(float)

    def energy(self, P, A, V, W, Om, ch, out):
        _applied_energy_jit(self.mk, P, V, Om, ch, out)
