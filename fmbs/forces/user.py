"""User force hook: a numba-compiled function of the relative frame coordinates.

``function(t, x, xd, lam, params) -> w`` receives the bushing-style relative coordinates of
marker j in marker i axes (forces/bushing.py), ``lam`` the multipliers of an optional joint
(for reaction-dependent forces such as joint friction, seed 002 eq. 2) and a float array of
parameters; it returns the wrench (force, torque) on body J in marker i axes. Elements sharing
one function are evaluated in one compiled loop; the function must be ``numba.njit``-compiled
so that the loop stays in machine code.
"""

import numpy as np
from numba import njit
from numba.extending import is_jitted

from ..vec3 import row3
from .base import ForceFamily
from .bushing import apply_wrench_pair, relative_frame_coordinates


@njit(cache=False)
def _user_jit(fun, mi, mj, params, lam_rows, lam_offsets, t, lam, mb, P, A, V, W, r, R, f,
              ch):
    x = np.empty(6)
    xd = np.empty(6)
    for e in range(mi.size):
        relative_frame_coordinates(mi[e], mj[e], P, A, V, W, x, xd)
        lam_e = np.empty(lam_offsets[e + 1] - lam_offsets[e])
        for k in range(lam_e.size):
            row = lam_rows[lam_offsets[e] + k]
            lam_e[k] = lam[row] if row >= 0 else 0.0
        w = fun(t, x, xd, lam_e, params[e])
        Wr = -np.asarray(w, dtype=np.float64)  # wrench on body I
        apply_wrench_pair(f, mb[mi[e]], mb[mj[e]], Wr, A, mi[e], row3(P, mj[e]), r, R)
        for k in range(6):
            ch[e, k] = x[k]
            ch[e, 6 + k] = -Wr[k]


class UserForce(ForceFamily):
    family = "user"
    channels = (("displacement", "m, rad", ("x", "y", "z", "rx", "ry", "rz")),
                ("wrench", "N, N m", ("fx", "fy", "fz", "mx", "my", "mz")))

    @staticmethod
    def check(name, p):
        if not is_jitted(p["function"]):
            raise TypeError(f"user force '{name}': `function` must be compiled with numba.njit "
                            f"(got {type(p['function']).__name__}); a Python callback would "
                            f"be called 10^5–10^6 times per run.")
        arr = np.asarray(p["params"], dtype=float).ravel()
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"user force '{name}': `params` must be finite numbers.")
        p["params"] = arr

    def pack(self, marker_id, register_time_function, joint_rows):
        self.mi = self.marker_ids(marker_id, 0)
        self.mj = self.marker_ids(marker_id, 1)
        funs = {id(e.params["function"]) for e in self.elements}
        if len(funs) != 1:
            raise ValueError("internal: a UserForce family holds one function")
        self.function = self.elements[0].params["function"]
        width = max(1, max(e.params["params"].size for e in self.elements))
        self.params = np.zeros((self.n, width))
        for k, e in enumerate(self.elements):
            self.params[k, : e.params["params"].size] = e.params["params"]
        rows, off = [], [0]
        for e in self.elements:
            jr = (joint_rows(e.params["joint"], f"user force '{e.name}'") if e.params["joint"]
                  else [])
            rows.extend(jr)
            off.append(len(rows))
        self.lam_rows = np.array(rows, dtype=np.int64)
        self.lam_offsets = np.array(off, dtype=np.int64)

    def evaluate(self, t, mb, P, A, V, W, r, R, fvals, lam, f, ch):
        _user_jit(self.function, self.mi, self.mj, self.params, self.lam_rows,
                  self.lam_offsets, t, lam, mb, P, A, V, W, r, R, f, ch)
