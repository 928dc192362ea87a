"""Point-contact radial tyre of a road vehicle: a unilateral radial spring–damper on a road
height, with the tangential stiffness of the standing contact patch.

Marker i is the road frame (its z axis the road normal, its x axis the direction of travel),
marker j the wheel centre. In marker i axes the wheel centre is at (x, y, z); the road height
under it is

    h = h_t(t) + h_p(x)

with h_t a time function or a model input (a road moving under a standing vehicle: the
four-poster rig) and h_p an optional profile table (x, h) [m] interpolated linearly. With a
``contact_length`` 2a [m] the profile is enveloped by the moving average over the contact
patch, h_p,env(x) = (1/2a) ∫ h_p over [x − a, x + a] (the rectangular-window enveloping
filter; its gain on a sine of wavenumber κ [rad/m] is sin(κa)/(κa), ``enveloping_gain``), exact
for the piecewise-linear table.

Radial deflection δ = R0 − (z − h) [m], rate δ̇ = ḣ − ż. The radial force on the wheel, along
z_i, is F_z = k δ + c δ̇ while δ > 0, cut to zero where it would pull (the tyre lifts off).
On a profile the force is normal to the road, F_x = −F_z ∂h/∂x (to first order in the slope:
the potential ½ k δ² then has F = −∇V for c = 0). On a time road the patch is held by the
tangential springs–dampers of the standing tyre, F_x = −(k_x x + c_x ẋ),
F_y = −(k_y y + c_y ẏ) about marker i's origin (a rig tyre, not a rolling slip law: they are
refused with a profile, where the wheel travels along x). The force acts on body J at the
contact point p_i + x x_i + y y_i + h z_i and its opposite on body I.

Energy (fmbs/energy.py): potential ½ k δ² + ½ k_x x² + ½ k_y y² (δ > 0); external: the power
F_z ḣ_t that the moving road puts in; dissipated: the rest of what the tyre absorbs (c δ̇² +
c_x ẋ² + c_y ẏ² in contact, the stored energy where the force is cut on a fast lift-off).
"""

import numpy as np
from numba import njit

from ..checks import real_array, time_value
from ..vec3 import add, col3, cross, dot, row3, scale, sub
from .base import ForceFamily, TablePack, check_number, check_table
from .kinematics import apply_force, pair_power
from .spring_damper import _antiderivative, interp_slope


@njit
def tyre_kinematics(i, j, P, A, V, W):
    """The wheel centre (x, y, z) in marker i axes and its rates, and marker i's axes."""
    d = sub(row3(P, j), row3(P, i))
    vr = sub(row3(V, j), row3(V, i))
    wi = row3(W, i)
    ax, ay, az = col3(A, i, 0), col3(A, i, 1), col3(A, i, 2)
    x = (dot(ax, d), dot(ay, d), dot(az, d))
    xd = (dot(ax, vr) + dot(cross(wi, ax), d), dot(ay, vr) + dot(cross(wi, ay), d),
          dot(az, vr) + dot(cross(wi, az), d))
    return x, xd, ax, ay, az


@njit
def road_height(e, x, xd, fidx, fvals, env, t_x, t_y, t_o):
    """Road height h = h_t(t) + h_p(x) under element e, its rate ḣ, its slope ∂h/∂x and the
    rate ḣ_t of the time part (the moving road's own velocity)."""
    h = fvals[fidx[e], 0]
    hd_t = fvals[fidx[e], 1]
    slope = 0.0
    if t_o[e + 1] > t_o[e]:
        xs, ys = t_x[t_o[e]:t_o[e + 1]], t_y[t_o[e]:t_o[e + 1]]
        a = 0.5 * env[e]
        if a > 0.0:
            h += (_antiderivative(x + a, xs, ys) - _antiderivative(x - a, xs, ys)) / (2.0 * a)
            slope = (interp_slope(x + a, xs, ys)[0] - interp_slope(x - a, xs, ys)[0]) / (2.0 * a)
        else:
            hp, slope = interp_slope(x, xs, ys)
            h += hp
    return h, hd_t + slope * xd, slope, hd_t


@njit
def tyre_law(e, x, xd, h, hd, slope, radius, k, c, kt, ct):
    """The law of element e: the force (F_x, F_y, F_z) on body J in marker i axes at the wheel
    centre (x, xd) over the road (h, ḣ, ∂h/∂x), its derivatives ∂F/∂x, ∂F/∂ẋ (3 × 3 each,
    the profile's curvature neglected: zero on a linear segment) and the deflection δ. The
    tangential stiffnesses k_x, k_y are zero on a profile (``Tyre.check``)."""
    Fx = np.zeros(3)
    Jx = np.zeros((3, 3))
    Jxd = np.zeros((3, 3))
    delta = radius[e] - (x[2] - h)
    if delta <= 0.0:
        return Fx, Jx, Jxd, delta
    Fz = k[e] * delta + c[e] * (hd - xd[2])
    if Fz <= 0.0:
        return Fx, Jx, Jxd, delta
    Fx[2] = Fz
    Jx[2, 0] = k[e] * slope
    Jx[2, 2] = -k[e]
    Jxd[2, 0] = c[e] * slope
    Jxd[2, 2] = -c[e]
    if slope != 0.0:  # the force normal to the profile
        Fx[0] = -slope * Fz
        for m in range(3):
            Jx[0, m] = -slope * Jx[2, m]
            Jxd[0, m] = -slope * Jxd[2, m]
    else:
        Fx[0] = -(kt[e, 0] * x[0] + ct[e, 0] * xd[0])
        Jx[0, 0] = -kt[e, 0]
        Jxd[0, 0] = -ct[e, 0]
    Fx[1] = -(kt[e, 1] * x[1] + ct[e, 1] * xd[1])
    Jx[1, 1] = -kt[e, 1]
    Jxd[1, 1] = -ct[e, 1]
    return Fx, Jx, Jxd, delta


@njit
def apply_tyre_force(f, bi, bj, F, ax, ay, az, p_c, r, R):
    """The force (F_x, F_y, F_z) in marker i axes on body J at the contact point, its
    opposite on body I; returns the world force."""
    F_W = add(add(scale(F[0], ax), scale(F[1], ay)), scale(F[2], az))
    apply_force(f, bj, F_W, p_c, r, R)
    apply_force(f, bi, scale(-1.0, F_W), p_c, r, R)
    return F_W


@njit
def contact_point(i, x, h, ax, ay, az, P):
    """The contact point p_i + x x_i + y y_i + h z_i (world)."""
    return add(row3(P, i), add(add(scale(x[0], ax), scale(x[1], ay)), scale(h, az)))


@njit(cache=True)
def _tyre_jit(mi, mj, fidx, radius, k, c, kt, ct, env, t_x, t_y, t_o, fvals, mb, P, A, V, W,
              r, R, f, ch):
    for e in range(mi.size):
        x, xd, ax, ay, az = tyre_kinematics(mi[e], mj[e], P, A, V, W)
        h, hd, slope, hd_t = road_height(e, x[0], xd[0], fidx, fvals, env, t_x, t_y, t_o)
        F, _, _, delta = tyre_law(e, x, xd, h, hd, slope, radius, k, c, kt, ct)
        apply_tyre_force(f, mb[mi[e]], mb[mj[e]], F, ax, ay, az,
                         contact_point(mi[e], x, h, ax, ay, az, P), r, R)
        for m in range(3):
            ch[e, m] = F[m]
        ch[e, 3] = delta
        ch[e, 4] = hd - xd[2]
        ch[e, 5] = h
        ch[e, 6] = hd_t


@njit(cache=True)
def _tyre_coordinates_jit(mi, mj, P, A, V, W, X, Xd):
    for e in range(mi.size):
        x, xd, _, _, _ = tyre_kinematics(mi[e], mj[e], P, A, V, W)
        for m in range(3):
            X[e, m] = x[m]
            Xd[e, m] = xd[m]


@njit(cache=True)
def _tyre_law_jit(fidx, radius, k, c, kt, ct, env, t_x, t_y, t_o, fvals, X, Xd, Wo, Wx, Wxd):
    for e in range(k.size):
        x = (X[e, 0], X[e, 1], X[e, 2])
        xd = (Xd[e, 0], Xd[e, 1], Xd[e, 2])
        h, hd, slope, _ = road_height(e, x[0], xd[0], fidx, fvals, env, t_x, t_y, t_o)
        F, Jx, Jxd, _ = tyre_law(e, x, xd, h, hd, slope, radius, k, c, kt, ct)
        Wo[e, :] = F
        Wx[e, :, :] = Jx
        Wxd[e, :, :] = Jxd


@njit(cache=True)
def _tyre_apply_jit(mi, mj, fidx, env, t_x, t_y, t_o, fvals, mb, P, A, V, W, r, R, Wo, f):
    for e in range(mi.size):
        x, xd, ax, ay, az = tyre_kinematics(mi[e], mj[e], P, A, V, W)
        h = road_height(e, x[0], xd[0], fidx, fvals, env, t_x, t_y, t_o)[0]
        apply_tyre_force(f, mb[mi[e]], mb[mj[e]], (Wo[e, 0], Wo[e, 1], Wo[e, 2]), ax, ay, az,
                         contact_point(mi[e], x, h, ax, ay, az, P), r, R)


@njit(cache=True)
def _tyre_energy_jit(mi, mj, radius, k, kt, P, A, V, W, Om, ch, out):
    """ForceFamily.energy (module docstring): V = ½ k δ² + ½ k_x x² + ½ k_y y² with δ > 0;
    external F_z ḣ_t; dissipated = absorbed + external − V̇."""
    for e in range(mi.size):
        x, xd, ax, ay, az = tyre_kinematics(mi[e], mj[e], P, A, V, W)
        delta, delta_d, h, hd_t = ch[e, 3], ch[e, 4], ch[e, 5], ch[e, 6]
        F = (ch[e, 0], ch[e, 1], ch[e, 2])
        F_W = add(add(scale(F[0], ax), scale(F[1], ay)), scale(F[2], az))
        p_c = contact_point(mi[e], x, h, ax, ay, az, P)
        absorbed = -pair_power(F_W, (0.0, 0.0, 0.0), p_c, mi[e], mj[e], P, V, Om)
        V_e, V_rate = 0.0, 0.0
        if delta > 0.0:
            V_e = 0.5 * (k[e] * delta * delta + kt[e, 0] * x[0] ** 2 + kt[e, 1] * x[1] ** 2)
            V_rate = (k[e] * delta * delta_d + kt[e, 0] * x[0] * xd[0]
                      + kt[e, 1] * x[1] * xd[1])
        external = F[2] * hd_t
        out[e, 0] = V_e
        out[e, 1] = absorbed + external - V_rate
        out[e, 2] = external


def enveloping_gain(wavenumber, contact_length):
    """Gain sin(κa)/(κa) of the moving-average enveloping over the contact length 2a [m] on a
    road sine of wavenumber κ [rad/m] (the transform of the rectangular window); multiply a
    road PSD by its square."""
    label = "enveloping_gain"
    kappa = real_array(label, "wavenumber", wavenumber)
    a = 0.5 * check_number(label, "contact_length", contact_length, nonnegative=True)
    return np.sinc(kappa * a / np.pi)


def envelope_samples(x, h, contact_length):
    """The road samples (x, h) [m] enveloped by the moving average over the contact length
    2a [m] (exact for their piecewise-linear interpolant, extrapolated with the end slopes,
    as the kernel does for a profile): h_env(x_k) = (1/2a) ∫ h over [x_k − a, x_k + a]."""
    label = "envelope_samples"
    xs, ys = check_table(label, "(x, h)", (x, h))
    a = 0.5 * check_number(label, "contact_length", contact_length, nonnegative=True)
    if a == 0.0:
        return ys.copy()
    return np.array([(_antiderivative(v + a, xs, ys) - _antiderivative(v - a, xs, ys))
                     / (2.0 * a) for v in xs])


class Tyre(ForceFamily):
    family = "tyre"
    arrays = (("mi", "i8", 1), ("mj", "i8", 1), ("fidx", "i8", 1), ("radius", "f8", 1),
              ("k", "f8", 1), ("c", "f8", 1), ("kt", "f8", 2), ("ct", "f8", 2),
              ("env", "f8", 1), ("t_x", "f8", 1), ("t_y", "f8", 1), ("t_offsets", "i8", 1))
    law_shape = (3, 3, 3)  # x: wheel centre in marker i axes, w: the force in marker i axes
    law_names = (("x", "y", "z"), ("xd", "yd", "zd"))
    channels = (("force", "N", ("x", "y", "z"), "tyre force on the wheel (body J) in the "
                 "road axes (marker i)"),
                ("deflection", "m", (), "radial deflection R0 - (z - h); the tyre is off the "
                 "road where it is negative"),
                ("deflection_rate", "m/s", (), "rate of the radial deflection"),
                ("road_height", "m", (), "road height h under the wheel centre (enveloped)"),
                ("road_rate", "m/s", (), "rate of the time part of the road height"))
    energy_description = ("potential ½ k δ² + ½ k_x x² + ½ k_y y² in contact; external: the "
                          "work of the moving road F_z ḣ_t; dissipated: the rest of the "
                          "absorbed work (damping, and the stored energy on a fast lift-off)")

    @staticmethod
    def check(name, p):
        label = f"tyre '{name}'"
        check_number(label, "radius", p["radius"], positive=True)
        check_number(label, "stiffness", p["stiffness"], positive=True)
        check_number(label, "damping", p["damping"], nonnegative=True)
        p["road"] = time_value(label, "road", p["road"])
        p["profile"] = check_table(label, "profile", p["profile"])
        check_number(label, "contact_length", p["contact_length"], nonnegative=True)
        if p["contact_length"] > 0.0 and p["profile"] is None:
            raise ValueError(f"{label}: `contact_length` envelopes a `profile`; a time `road` "
                             "is enveloped before (fmbs.forces.tyre.envelope_samples).")
        for key in ("tangential_stiffness", "tangential_damping"):
            v = real_array(label, key, p[key])
            if v.shape != (2,) or np.any(v < 0.0):
                raise ValueError(f"{label}: `{key}` must be 2 values ≥ 0 (x, y) [N/m, N s/m], "
                                 f"got {p[key]!r}.")
            if p["profile"] is not None and np.any(v > 0.0):
                raise ValueError(f"{label}: `{key}` holds a standing tyre on a time road; "
                                 "with a `profile` the wheel travels along x: give zeros.")
            p[key] = v

    def pack(self, marker_id, register_time_function, joint_rows):
        self.mi = self.marker_ids(marker_id, 0)
        self.mj = self.marker_ids(marker_id, 1)
        P = [e.params for e in self.elements]
        self.fidx = np.array([register_time_function(p["road"]) for p in P], dtype=np.int64)
        self.radius = np.array([float(p["radius"]) for p in P])
        self.k = np.array([float(p["stiffness"]) for p in P])
        self.c = np.array([float(p["damping"]) for p in P])
        self.kt = np.array([p["tangential_stiffness"] for p in P]).reshape(-1, 2)
        self.ct = np.array([p["tangential_damping"] for p in P]).reshape(-1, 2)
        self.env = np.array([float(p["contact_length"]) for p in P])
        table = TablePack([p["profile"] for p in P])
        self.t_x, self.t_y, self.t_offsets = table.x, table.y, table.offsets

    @property
    def in_slots(self):
        """The time-function slots the tyres read: an input among them gets its rate and
        acceleration inputs in a linearization (fmbs/linear/perturbation.py)."""
        return self.fidx

    def _road(self):
        return (self.fidx, self.radius, self.k, self.c, self.kt, self.ct, self.env, self.t_x,
                self.t_y, self.t_offsets)

    def coordinates(self, st, X, Xd):
        _tyre_coordinates_jit(self.mi, self.mj, st.P, st.A, st.V, st.W, X, Xd)

    def law(self, st, X, Xd, W, Wx, Wxd):
        _tyre_law_jit(*self._road(), st.fvals, X, Xd, W, Wx, Wxd)

    def apply(self, st, W, f):
        _tyre_apply_jit(self.mi, self.mj, self.fidx, self.env, self.t_x, self.t_y,
                        self.t_offsets, st.fvals, st.mb, st.P, st.A, st.V, st.W, st.r, st.R, W,
                        f)

    def input_map(self, st, X, Xd, slots):
        """∂w/∂u of a road input u = h_t: ∂F/∂h = −∂F/∂z (the force sees z − h)."""
        W = np.zeros((self.n, 3))
        Wx = np.zeros((self.n, 3, 3))
        self.law(st, X, Xd, W, Wx, np.zeros((self.n, 3, 3)))
        out = np.zeros((self.n, 3, len(slots)))
        for s_k, slot in enumerate(slots):
            hit = self.fidx == slot
            out[hit, :, s_k] = -Wx[hit, :, 2]
        return out

    def energy(self, P, A, V, W, Om, ch, out):
        _tyre_energy_jit(self.mi, self.mj, self.radius, self.k, self.kt, P, A, V, W, Om, ch,
                         out)
