"""DAE forms of the multibody equations for the general integrator (fmbs/integrate).

Both forms are residuals F(t, y, y') = 0 (Arczewski & Frączek eq. 1–4; Hairer & Wanner,
*Solving ODEs II*, §VII.1 and §VII.2):

``index1`` — acceleration-level constraints (Arczewski & Frączek eq. 4)::

    q' − H(q) v = 0,   M v' − f(t, q, v, λ) + Gᵀλ = 0,   G v' − γ = 0,

with drift removed by projecting q onto Φ = 0 (and the quaternions onto |e| = 1) and v onto
G v + Φ_t = 0 after every accepted step (Eich 1993; Hairer & Wanner §VII.2).

``ggl`` — stabilised index-2 (Gear, Gupta & Leimkuhler 1985)::

    q' − H(q)(v − Gᵀμ) − E μ_e = 0,   M v' − f + Gᵀλ = 0,
    G v + Φ_t = 0,   Φ(q, t) = 0,   ½(|e_b|² − 1) = 0,

where the quaternion-norm rows E (per body e_b μ_e,b) have their own multipliers μ_e. The
correction directions H Gᵀ and E make the position-level constraint Jacobian times the
correction nonsingular (block-triangular: Φ_q H Gᵀ = G Gᵀ and eᵀL(e) = 0), which is what the
GGL stabilisation needs; in exact arithmetic μ = 0.

With ``accelerations=True`` the accelerations a = v' are extra algebraic unknowns (v' − a = 0, M
a − f + Gᵀλ = 0), so they — and with ``multipliers=True`` the multipliers — can enter the error
test (Arczewski & Frączek, conclusion 8: careless acceleration error control corrupts recovered
stresses). In the GGL form λ, μ (and a) are index-2 variables: they are excluded from the error
test or, when included, their error is scaled by h.
"""

from dataclasses import dataclass

import numpy as np

from . import compiled, warmup

FORMULATIONS = ("ggl", "index1")

PROJECTION_MAX_ITER = 3


@dataclass
class Layout:
    nq: int
    nv: int
    m: int
    nb: int
    formulation: str
    accelerations: bool

    @property
    def sl_q(self):
        return slice(0, self.nq)

    @property
    def sl_v(self):
        return slice(self.nq, self.nq + self.nv)

    @property
    def sl_a(self):
        s = self.nq + self.nv
        return slice(s, s + (self.nv if self.accelerations else 0))

    @property
    def sl_lam(self):
        s = self.sl_a.stop
        return slice(s, s + self.m)

    @property
    def sl_mu(self):
        s = self.sl_lam.stop
        return slice(s, s + (self.m if self.formulation == "ggl" else 0))

    @property
    def sl_mue(self):
        s = self.sl_mu.stop
        return slice(s, s + (self.nb if self.formulation == "ggl" else 0))

    @property
    def n(self):
        return self.sl_mue.stop


class MultibodyDAE:
    """The residual of one formulation of a ``System`` plus what the integrator needs."""

    def __init__(self, system, formulation="ggl", *, accelerations=False, multipliers=False,
                 project_tol=1e-12, state=None):
        """``state``: the run's switch state (system.SwitchState: the constraint rows of the
        DAE and the parameters the switches change); default: the System's own."""
        if formulation not in FORMULATIONS:
            raise ValueError(f"`formulation` must be one of {FORMULATIONS}, got "
                             f"{formulation!r}.")
        if system.q0 is None:
            raise ValueError("the system was finalized with assemble=False; it has no "
                             "consistent initial state. Pass q0 and v0 explicitly.")
        self.system = system
        self.state = system.state() if state is None else state
        self.rows = self.state.rows
        self.formulation = formulation
        self.L = Layout(system.nq, system.nv, self.rows.size, system.n_bodies,
                        formulation, accelerations)
        self.accelerations = accelerations
        self.multipliers = multipliers
        self.project_tol = project_tol
        self._setup_jacobian_structure()
        self.n_jacobians = 0
        self.nfev_jacobian = 0  # residual evaluations spent in jacobian()
        self.n_projections = 0
        self.args = compiled.build_args(self)  # the fused kernels evaluate everything
        self._entries = {}

    def _kernel(self, name):
        """The compiled entry point of kernel ``name`` of compiled.py, resolved on first use
        (the compiled integrator calls the kernels itself: nothing is compiled for it here)."""
        entry = self._entries.get(name)
        if entry is None:
            warmup.join()  # the solver's kernels, if a second process compiles them

            n = self.L.n
            y0 = np.zeros(n)
            examples = {"residual_jit": (0.0, y0, y0, self.args, y0),
                        "jacobian_jit": (0.0, y0, y0, 1.0, self.args, np.zeros((n, n)).T),
                        "project_jit": (0.0, y0, y0, self.args)}[name]
            entry = compiled.entry_point(getattr(compiled, name), *examples)
            self._entries[name] = entry
        return entry

    # -------------------------------------------------------------- integrator data
    def error_scale(self):
        L = self.L
        s = np.zeros(L.n)
        s[L.sl_q] = 1.0
        s[7 * L.nb:self.system.nq_rigid] = 0.0  # cyclic spin angles of rotors (system.py)
        s[L.sl_v] = 1.0
        if self.accelerations:
            s[L.sl_a] = 1.0
        if self.multipliers:
            s[L.sl_lam] = 1.0
        return s

    def absolute_tolerances(self, atol, y0, atol_v=None):
        """atol per component: ``atol`` for q, v (m, rad, m/s, rad/s; ``atol_v`` for v if
        given, a number or one per velocity coordinate) and accelerations; for the
        multipliers (N, N m) ``atol`` times the force scale max(1, |λ0|∞), so that
        structurally zero reactions (out-of-plane rows of a planar loop) do not hold the
        error test to round-off."""
        L = self.L
        a = np.full(L.n, float(atol))
        lam0 = y0[L.sl_lam]
        force_scale = max(1.0, float(np.abs(lam0).max()) if lam0.size else 1.0)
        a[L.sl_lam] *= force_scale
        if atol_v is not None:
            a[L.sl_v] = np.asarray(atol_v, dtype=float)
        return a

    def index2_mask(self):
        L = self.L
        mask = np.zeros(L.n, dtype=bool)
        if self.formulation == "ggl":
            mask[L.sl_a] = True
            mask[L.sl_lam] = True
            mask[L.sl_mu] = True
            mask[L.sl_mue] = True
        return mask

    def component_names(self):
        names = self.system.coordinate_names(self.rows)
        out = [f"q[{n}]" for n in names["q"]] + [f"v[{n}]" for n in names["v"]]
        if self.accelerations:
            out += [f"a[{n}]" for n in names["v"]]
        out += [f"lambda[{n}]" for n in names["lam"]]
        if self.formulation == "ggl":
            out += [f"mu[{n}]" for n in names["lam"]]
            out += [f"mu_norm[{b}]" for b in self.system.body_names]
        return out

    def initial_values(self, q0=None, v0=None, t0=0.0):
        """Consistent y0, y'0 from (q0, v0) (default: the assembled state of the system)."""
        sys_ = self.system
        q0 = np.array(sys_.q0 if q0 is None else q0, dtype=float)  # writable copies: the
        v0 = np.array(sys_.v0 if v0 is None else v0, dtype=float)  # kernels' argument types
        if q0.shape != (sys_.nq,) or v0.shape != (sys_.nv,):
            raise ValueError(f"`q0` must have shape ({sys_.nq},) and `v0` ({sys_.nv},).")
        a0, lam0 = sys_.accelerations(t0, q0, v0, state=self.state)
        L = self.L
        y0 = np.zeros(L.n)
        yp0 = np.zeros(L.n)
        y0[L.sl_q] = q0
        y0[L.sl_v] = v0
        y0[L.sl_lam] = lam0
        yp0[L.sl_q] = sys_.kinematic_rates(q0, v0)
        yp0[L.sl_v] = a0
        if self.accelerations:
            y0[L.sl_a] = a0
        return y0, yp0

    def unpack(self, y):
        L = self.L
        return y[L.sl_q], y[L.sl_v], y[L.sl_lam]

    # -------------------------------------------------------------- residual
    def residual(self, t, y, yp):
        """F(t, y, y′) (compiled.residual_jit)."""
        out = np.empty(self.L.n)
        self._kernel("residual_jit")(float(t), y, yp, self.args, out)
        return out

    # -------------------------------------------------------------- Jacobian
    def _setup_jacobian_structure(self):
        """Row sets that depend on each body's (q, v) and a distance-2 colouring of the bodies
        (Curtis, Powell & Reid 1974): bodies of one colour share no residual row, so their
        columns are differenced together."""
        sys_ = self.system
        L = self.L
        nb = sys_.n_bodies
        neighbours = [{b} for b in range(nb)]
        groups = [[sys_.marker_body[sys_.row_mi[r]], sys_.marker_body[sys_.row_mj[r]]]
                  for r in range(sys_.n_rows_full)]
        for fam in sys_.families:
            ids = [getattr(fam, a) for a in ("mi", "mj", "mk") if hasattr(fam, a)]
            for e in range(fam.n):
                groups.append([sys_.marker_body[m[e]] for m in ids])
        for g in groups:
            g = [b for b in g if b >= 0]
            for a in g:
                neighbours[a].update(g)
        rows_of = [[] for _ in range(nb)]
        modal_rows = {int(b): range(sys_.nv_rigid + sys_.flex_qoff[k],
                                    sys_.nv_rigid + sys_.flex_qoff[k + 1])
                      for k, b in enumerate(sys_.flex_body)}
        for b in range(nb):
            rows_of[b] += list(range(7 * b, 7 * b + 7))
            for c in neighbours[b]:
                dyn = list(range(6 * c, 6 * c + 6)) + list(modal_rows.get(c, ()))
                rows_of[b] += [L.sl_v.start + i for i in dyn]
                if self.accelerations:
                    rows_of[b] += [L.sl_a.start + i for i in dyn]
            if self.formulation == "ggl":
                rows_of[b].append(L.sl_mue.start + b)
        for i, b in enumerate(sys_.spin_body):
            rows_of[b].append(7 * nb + i)
        for r_red, r in enumerate(self.rows):
            for b in {sys_.marker_body[sys_.row_mi[r]], sys_.marker_body[sys_.row_mj[r]]}:
                if b >= 0:
                    rows_of[b].append(L.sl_lam.start + r_red)
                    if self.formulation == "ggl":
                        rows_of[b].append(L.sl_mu.start + r_red)
        self._rows_of = [np.array(sorted(set(r)), dtype=np.int64) for r in rows_of]
        colours = []
        for b in range(nb):
            for c in colours:
                if all(np.intersect1d(self._rows_of[b], self._rows_of[o]).size == 0 for o in c):
                    c.append(b)
                    break
            else:
                colours.append([b])
        self.colours = colours
        # the user-force elements on each colour's bodies: the others are left out of its
        # columns' residuals, their forces do not change there (compiled.colour_base)
        u = next((f for f in sys_.families if f.family == "user"), None)
        self.user_colours = [[] if u is None else
                             [e for e in range(u.n) if {sys_.marker_body[u.mi[e]],
                                                        sys_.marker_body[u.mj[e]]} & set(c)]
                             for c in colours]
        self._n_user = 0 if u is None else u.n
        self._lambda_forces = any(fam.family == "user" and fam.lam_rows.size
                                  for fam in sys_.families)

    def jacobian(self, t, y, yp, cj):
        """Iteration matrix dF/dy + cj dF/dy′ (compiled.jacobian_jit): coloured finite
        differences over the body coordinates (q, v), exact columns for the multipliers,
        accelerations and y′ (differenced too for reaction-dependent forces)."""
        JT = np.empty((self.L.n, self.L.n))  # filled through its Fortran-ordered transpose,
        # the layout the compiled integrator passes (one compilation serves both)
        self._kernel("jacobian_jit")(float(t), y, yp, float(cj), self.args, JT.T)
        J = JT.T
        self.n_jacobians += 1
        self.nfev_jacobian += self.residuals_per_jacobian()
        return J

    def residuals_per_jacobian(self):
        masked = sum(len(e) < self._n_user for e in self.user_colours)  # colour_base's
        return (2 + masked + 13 * len(self.colours) + 2 * self.system.n_flex
                + (self.L.m + 2 if self._lambda_forces else 0))

    # -------------------------------------------------------------- projection (index-1)
    def project(self, t, y, yp):
        """Project q onto Φ = 0, |e| = 1 and v onto G v + Φ_t = 0 (index-1 drift removal;
        compiled.project_jit)."""
        y = np.array(y, dtype=float)
        yp = np.array(yp, dtype=float)
        self._kernel("project_jit")(float(t), y, yp, self.args)
        self.n_projections += 1
        return y, yp
