"""The loads at the markers of one flexible body of a System: FEMBS⁻¹ of Dietz, Netter &
Sachau, §2 ("the forces resulting from joints, force laws or constraints at each marker are
collected and transformed in the body coordinate system").

Per marker the wrench applied TO the body: force [N] and moment about the marker's node
[N m], in the body's FE axes (frame B, R_WB = ``system._R[b]``), from

- every force family (spring-dampers, bushings, bump stops, dampers, applied loads, user
  forces and the wheel–rail contacts built on them): their law outputs re-applied into a
  fresh force array, whose pseudo-body rows f[n_bodies + k] hold the world force and the
  torque about the marker in body axes (``flexible.kernels.pseudo_bodies``,
  ``fold_marker_loads``);
- every joint, driver and user-constraint row: the force −g_P λ and the torque −g_rot λ
  about the marker (world axes), with the row's rigid coefficients (g_P, g_ω) of the body
  and g_rot = R g_ω − S × g_P the marker's own rotation coefficient
  (``flexible.kernels.constraint_columns``); the constraint force on a body is −Gᵀλ
  (fmbs/outputs.py).

Gravity and the inertia of the body are not marker loads (fmbs.stress.loads.BodyLoads carries
them as the frame's a − g).
"""

from __future__ import annotations

import numpy as np

__all__ = ["FRAME_ACCELERATION_COMPONENTS", "InterfaceLoads", "WRENCH_COMPONENTS"]

#: components of a marker wrench: force [N], then moment about the marker's node [N m]
WRENCH_COMPONENTS = ("fx", "fy", "fz", "mx", "my", "mz")
#: the frame's a − g [m/s²] and angular acceleration [rad/s²], body axes
FRAME_ACCELERATION_COMPONENTS = ("ax", "ay", "az", "alpha_x", "alpha_y", "alpha_z")


class InterfaceLoads:
    """The marker wrenches of flexible body ``body`` (name) of the finalized ``system``.

    ``markers``: the names of the body's markers that the system uses (joints, drivers,
    force elements, constraints), in the order of the model; ``node_ids``: the FE node id of
    each. ``evaluate(t, q, v, lam)`` gives their wrenches (module docstring)."""

    def __init__(self, system, body):
        names = list(system.flex_names)
        if not isinstance(body, str) or body not in names:
            raise ValueError(f"InterfaceLoads: `body` {body!r} is not a flexible body of "
                             f"system '{system.name}'; its flexible bodies: {names}.")
        self.system = s = system
        self.body = body
        self.slot = names.index(body)
        self.b = int(s.flex_body[self.slot])
        model_body = s.model.bodies[body]
        order = {m.path: i for i, m in enumerate(model_body.markers.values())}
        ks = [k for k in range(s.fm_marker.size) if s.fm_body[k] == self.slot]
        ks.sort(key=lambda k: order[s.marker_paths[s.fm_marker[k]]])
        self._k = np.array(ks, dtype=np.int64)  # flexible-marker slots
        self._m = s.fm_marker[self._k]  # system marker indices
        objs = [model_body.markers[s.marker_paths[m].split(".", 1)[1]] for m in self._m]
        self.markers = tuple(o.name for o in objs)
        self.node_ids = np.array([model_body.data.node_ids[o.node_index] for o in objs])
        # the constraint rows touching each marker: (row, marker position, side)
        rows, pos = [], []
        for p, m in enumerate(self._m):
            for row in np.flatnonzero((s.row_mi == m) | (s.row_mj == m)):
                rows.append(row)
                pos.append(p)
        self._rows = np.array(rows, dtype=np.int64)
        self._pos = np.array(pos, dtype=np.int64)
        # the force families with an element on one of these markers: the others add
        # nothing to their wrenches (a vehicle's wheel–rail contacts, say)
        paths = {s.marker_paths[m] for m in self._m}
        self._families = [fam for fam in s.families
                          if any(mk.path in paths for e in fam.elements for mk in e.markers)]

    def __len__(self):
        return len(self.markers)

    def evaluate(self, t, q, v, lam, state=None):
        """(m, 6) wrenches on the body at (t, q, v, λ) (module docstring); ``lam`` holds the
        multipliers of the rows of ``state`` (a system.SwitchState; default: the
        independent rows ``system.keep_rows``)."""
        s = self.system
        q = np.ascontiguousarray(q, dtype=float).reshape(-1)
        v = np.ascontiguousarray(v, dtype=float).reshape(-1)
        rows = s.keep_rows if state is None else state.rows
        lam = np.asarray(lam, dtype=float).reshape(-1)
        if q.size != s.nq or v.size != s.nv or lam.size != np.size(rows):
            raise ValueError(f"InterfaceLoads of body '{self.body}': `q`, `v`, `lam` need "
                             f"{s.nq}, {s.nv} and {np.size(rows)} entries, got {q.size}, "
                             f"{v.size} and {lam.size}.")
        lam_full = s._lam_full(lam, rows)
        s._evaluate(float(t), q, v, lam_full, state)
        st = s.marker_states(t, lam_full, state)._replace(fvals=s._fvals.copy())
        f = np.zeros_like(s._f)
        for fam in self._families:
            nx, nxd, nw = fam.law_shape
            X, Xd = np.zeros((fam.n, nx)), np.zeros((fam.n, nxd))
            fam.coordinates(st, X, Xd)
            W = np.zeros((fam.n, nw))
            fam.wrench(st, X, Xd, W)
            fam.apply(st, W, f)
        R = s._R[self.b]
        out = np.zeros((len(self.markers), 6))
        pseudo = f[s.n_bodies + self._k]
        out[:, :3] = pseudo[:, :3] @ R  # Rᵀ F
        out[:, 3:] = pseudo[:, 3:]
        if self._rows.size:
            rw = self._rows
            side = np.where(s._G_body[rw, 0] == self.b, 0, 1)
            blk = s._G_blk[rw, side]  # (n, 6): g_P (world), g_ω (body axes)
            lr = lam_full[rw][:, None]
            S = s._mS[self._m[self._pos]]  # world offsets of the markers from the origin
            g_rot_B = blk[:, 3:] - np.cross(S, blk[:, :3]) @ R  # Rᵀ(R g_ω − S × g_P)
            np.add.at(out, self._pos, -lr * np.hstack([blk[:, :3] @ R, g_rot_B]))
        return out
