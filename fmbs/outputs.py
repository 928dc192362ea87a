"""Named output channels of a System: body motion, joint reactions and coordinates, force
elements, energy.

Joint reactions are the force and torque that body I exerts on body J through the joint, at
marker j's origin, in marker i axes (Adams reports them on the I marker likewise). They come
from the multipliers: the constraint force on body J is −G_Jᵀλ. Where redundant equations were
removed (assembly.py) the split of reactions between the joints of a loop is not unique; the
affected joints are listed in ``Results.info["non_unique_reactions"]``.
"""

import numpy as np

from .joints.library import JOINT_COORDINATES
from .results import ChannelSpec
from .rotations import cross, quaternion_from_rotation_vector, quaternion_multiply

XYZ = ("x", "y", "z")


class OutputRecorder:
    """Evaluates all channels at (t, q, v, λ); keeps the last joint angles to unwrap them."""

    def __init__(self, system):
        self.system = system
        model = system.model
        self.specs = []
        for b in system.body_names:
            self.specs += [ChannelSpec(f"body/{b}/position", "m", XYZ,
                                       "origin of the body frame, world axes"),
                           ChannelSpec(f"body/{b}/velocity", "m/s", XYZ,
                                       "velocity of the body frame origin, world axes"),
                           ChannelSpec(f"body/{b}/angular_velocity", "rad/s", XYZ,
                                       "world axes"),
                           ChannelSpec(f"body/{b}/quaternion", "1", ("e0", "e1", "e2", "e3"),
                                       "orientation R_WB")]
        self.joints = []
        kept = set(system.keep_rows.tolist())
        self.non_unique = []
        for name, j in model.joints.items():
            s, e = system.joint_row_ranges[name]
            rows_full = list(range(s, e))
            if any(r not in kept for r in rows_full):
                self.non_unique.append(name)
            self.joints.append((name, j, rows_full))
            self.specs += [ChannelSpec(f"joint/{name}/force", "N", XYZ,
                                       "reaction on body J at marker j, marker i axes"),
                           ChannelSpec(f"joint/{name}/torque", "N m", XYZ,
                                       "reaction on body J about marker j, marker i axes")]
            for coord in JOINT_COORDINATES.get(j.kind, {}):
                unit = "rad" if coord == "angle" else "m"
                self.specs.append(ChannelSpec(f"joint/{name}/{coord}", unit, ()))
        self.drivers = []
        for name, d in model.drivers.items():
            s, _ = system.joint_row_ranges[name]
            self.drivers.append((name, d, s))
            unit = "N m" if d.kind == "angle" else "N"
            self.specs.append(ChannelSpec(f"driver/{name}/reaction", unit, (),
                                          "torque/force of the driver on body J along the "
                                          "driven coordinate (−λ)"))
        for fam in system.families:
            for name in fam.names:
                for suffix, unit, comps in fam.channels:
                    self.specs.append(ChannelSpec(f"force/{name}/{suffix}", unit, tuple(comps)))
        self.specs += [ChannelSpec("system/energy", "J", ("kinetic", "potential", "total"),
                                   "potential of gravity only (datum: world origin)"),
                       ChannelSpec("system/constraint_residual", "m", (),
                                   "max |Φ| over the position constraints")]
        self._angles = {}
        self._spin = {int(b): (int(k), i) for i, (b, k) in
                      enumerate(zip(system.spin_body, system.spin_axis))}
        for b, (k, i) in self._spin.items():
            self.specs.append(ChannelSpec(f"body/{system.body_names[b]}/spin_angle", "rad", (),
                                          f"rotation about body axis {'xyz'[k]} relative to "
                                          f"the carrier frame"))

    def _marker_axes(self, marker_id, q):
        s = self.system
        b = s.marker_body[marker_id]
        if b < 0:
            return s.marker_s[marker_id], s.marker_R[marker_id]
        R = s._R[b]
        return s._r[b] + R @ s.marker_s[marker_id], R @ s.marker_R[marker_id]

    def evaluate(self, t, q, v, lam):
        s = self.system
        phi, _, _, _ = s.constraint_terms(t, q, v)  # also fills kinematics and full G
        G = s._G
        lam_full = s._lam_full(lam)
        s._time_functions(t)
        s._forces_kinematics_done(t, lam_full)
        out = {}
        for b, name in enumerate(s.body_names):
            R = s._R[b]
            c_W = R @ s.com[b]
            w_W = R @ s._w[b]
            out[f"body/{name}/position"] = s._r[b] - c_W
            out[f"body/{name}/velocity"] = s._vel[b] - cross(w_W, c_W)
            out[f"body/{name}/angular_velocity"] = w_W
            e = q[7 * b + 3:7 * b + 7].copy()
            if b in self._spin:  # rotor: body = carrier rotated by the spin angle
                k, i = self._spin[b]
                e = quaternion_multiply(e, quaternion_from_rotation_vector(
                    np.eye(3)[k] * q[7 * s.n_bodies + i]))
            out[f"body/{name}/quaternion"] = e
        for name, j, rows in self.joints:
            mi = s.row_mi[rows[0]]
            mj = s.row_mj[rows[0]]
            p_j, A_j = self._marker_axes(mj, q)
            p_i, A_i = self._marker_axes(mi, q)
            lam_j = lam_full[rows]
            bj = s.marker_body[mj]
            sign = 1.0
            if bj < 0:
                bj = s.marker_body[mi]
                sign = -1.0
            cols = slice(6 * bj, 6 * bj + 6)
            gen = -sign * (G[rows, cols].T @ lam_j)
            F_W = gen[:3]
            T_W = s._R[bj] @ gen[3:] - cross(p_j - s._r[bj], F_W)
            out[f"joint/{name}/force"] = A_i.T @ F_W
            out[f"joint/{name}/torque"] = A_i.T @ T_W
            coords = JOINT_COORDINATES.get(j.kind, {})
            if "angle" in coords:
                raw = np.arctan2(A_i[:, 1] @ A_j[:, 0], A_i[:, 0] @ A_j[:, 0])
                prev = self._angles.get(name)
                if prev is not None:
                    raw += 2 * np.pi * np.round((prev - raw) / (2 * np.pi))
                self._angles[name] = raw
                out[f"joint/{name}/angle"] = raw
            if "distance" in coords:
                out[f"joint/{name}/distance"] = A_i[:, 2] @ (p_j - p_i)
        for name, d, row in self.drivers:
            out[f"driver/{name}/reaction"] = -lam_full[row]
        for fam, ch in zip(s.families, s._ch):
            for e, name in enumerate(fam.names):
                k = 0
                for suffix, _, comps in fam.channels:
                    n = max(1, len(comps))
                    out[f"force/{name}/{suffix}"] = (ch[e, k] if not comps
                                                     else ch[e, k:k + n].copy())
                    k += n
        for b, (k, i) in self._spin.items():
            out[f"body/{s.body_names[b]}/spin_angle"] = q[7 * s.n_bodies + i]
        T, V = s.energy(q, v)
        out["system/energy"] = np.array([T, V, T + V])
        out["system/constraint_residual"] = np.abs(phi).max() if phi.size else 0.0
        return out

    def reset(self):
        self._angles = {}
