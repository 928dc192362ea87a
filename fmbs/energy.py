"""The energy balance of a run: kinetic, potential, dissipated and external energy [J].

Along every motion of the equations of motion M v̇ = f − Gᵀλ (system.py)

    d/dt (T + V_g + V_e + U) = P_ext − P_diss,

with T the kinetic energy of the rigid and flexible bodies, V_g the potential of gravity, V_e
the elastic potentials of the force elements (closed forms, ``ForceFamily.energy`` in
forces/*.py), U = ½ Σ ω_k² η_k² the strain energy of the flexible bodies, P_diss the power
the force elements absorb and do not store (dampers, the damping of bushings and bump stops,
joint friction) plus that of the modal damping, Σ 2 ζ_k ω_k η̇_k², and P_ext the power of
the applied loads, of the user forces whose power is not split, and of the constraints: their
forces −Gᵀλ deliver −λᵀ G v = λᵀ Φ_t (G v + Φ_t = 0), the work of the drivers and of other
time-dependent constraints (those on moving frames too); fixed joints do none. Moving frames
(model.MovingFrame) also work through the force elements on their markers: −(F·v + T·ω) of
the loads the elements put on them, counted with the constraints'. So the balance

    B = T + V_g + V_e + U − (W_ext − W_diss),   W = ∫ P dt from the first point,

stays constant; its drift is the integration error plus the quadrature error of W.

Quadrature. Only the stored points are known here (the compiled integrator hands over its
points, not its steps), so W is integrated over them: on [t_k, t_k+1] the cubic through the
points k−2 … k+1 (the first three intervals: through the first four points), integrated
exactly (``lagrange_weights``); fewer points where the gaps between them differ from the
interval by more than SPACING_RATIO (a point stored at a switch of friction or contact, close
to a regular output time). The rule is of order 4: for a smooth power the error of W is
about 19/720·h⁴·|Δ P‴| with h the output interval (the error constant of the Adams–Moulton
formula it becomes on even points) — it does not grow with the length of the run — and it
falls 16-fold when h halves (tests/core/test_energy_balance.py measures the
slope); measured on a damped oscillator, 16, 31 and 63 points per period of the motion give
7e-4, 4e-5 and 2e-6 of the energy exchanged. Where the power has a kink between two points
(a bilinear damper's knee, the end of a bump-stop contact) the error is O(h²)·(jump of P');
where it jumps — the damping force c δ̇ of a bump stop starts at full size when it touches —
the works miss up to ¾ h·(jump of P) (−¼ … ¾ over the three intervals whose cubics span it;
the trapezoidal rule's bound is ½): the balance then drifts in steps at the touches, by an
amount set by the output interval, not by the tolerances. The state of the quadrature (the
last three points) is carried from block to block, so W does not depend on how the points
are split into blocks, provided the first block holds four points or more
(recording.FLUSH_ROWS).

The work of an element whose power is not split is integrated as it is exchanged, also where
the element stores and returns energy: a wheel–rail contact (a user force) is elastic and
exchanges energy at the frequency of the wheel on its contact stiffness, which the output
interval must resolve (models/wheelset_on_track.py, 1 s, 1e6 J of kinetic energy, rtol 1e-7:
drift 42, 6.5 and 0.76 J at dt_out 5, 1 and 0.25 ms; 50 J at 5 ms and rtol 1e-5).

Not in the balance: the plastic impact of a closing unilateral contact (switching.py: a jump
of T with no power, a step in B) and the geometric stiffening of flexible bodies (its forces
have no potential here); a run with either shows them as steps or drift of B.
"""

import numpy as np
from numba import njit

from .forces.base import ENERGY_COMPONENTS, ENERGY_SUFFIX
from .results import ChannelSpec

#: a point joins the stencil of an interval h only across gaps between h / SPACING_RATIO and
#: SPACING_RATIO h: a point stored at a switch, close to a regular one, would otherwise turn
#: the cubic into a difference quotient across the switch's kink (measured on the microslip
#: side block, validation/friction_side_block.py: drift 0.21 J of 10 J dissipated, 8e-4 J
#: with the limit)
SPACING_RATIO = 5.0

BALANCE_COMPONENTS = ("kinetic", "gravity", "elastic", "strain", "dissipated", "external",
                      "balance")
BALANCE_DESCRIPTION = (
    "kinetic energy (rigid and flexible bodies), potential of gravity (datum: world origin), "
    "elastic potential of the force elements, strain energy of the flexible bodies, energy "
    "dissipated (dampers, bushings, bump stops, joint friction, modal damping) and external "
    "work (applied loads, user forces, drivers, time-dependent constraints) since the start, "
    "and balance = kinetic + gravity + elastic + strain - (external - dissipated), constant "
    "up to the integration and quadrature errors (fmbs/energy.py)")


def element_spec(family, name):
    """``force/<name>/energies`` of an element of ``family``."""
    return ChannelSpec(f"force/{name}/{ENERGY_SUFFIX}", "J", ENERGY_COMPONENTS,
                       f"{family.energy_description}; zero components do not apply")


def driver_spec(name):
    return ChannelSpec(f"driver/{name}/work", "J", (),
                       "work of the driver on the bodies since the start, ∫ λ Φ_t dt: the "
                       "integral of reaction × rate of the driven coordinate")


def flexible_spec(name):
    return ChannelSpec(f"body/{name}/elastic_energy", "J", ("strain", "dissipated"),
                       "strain energy ½ Σ ω_k² η_k² and the energy the modal damping "
                       "2 ζ_k ω_k η̇_k dissipated since the start")


BALANCE_SPEC = ChannelSpec("system/energy_balance", "J", BALANCE_COMPONENTS,
                           BALANCE_DESCRIPTION)


@njit(cache=True)
def lagrange_weights(nodes, a, b, w):
    """w_i = ∫_a^b L_i(t) dt for the Lagrange basis L_i of the n ≤ 4 distinct ``nodes``, so
    that Σ w_i p(nodes_i) = ∫_a^b p for every polynomial p of degree < n; in the variable
    σ = (t − a)/(b − a) for conditioning."""
    h = b - a
    n = nodes.size
    s = (nodes - a) / h
    c = np.zeros(4)
    for i in range(n):
        c[:] = 0.0
        c[0] = 1.0
        deg = 0
        den = 1.0
        for j in range(n):
            if j == i:
                continue
            for d in range(deg + 1, 0, -1):  # c ← c·(σ − s_j)
                c[d] = c[d - 1] - s[j] * c[d]
            c[0] = -s[j] * c[0]
            deg += 1
            den *= s[i] - s[j]
        acc = 0.0
        for d in range(deg + 1):
            acc += c[d] / (d + 1)
        w[i] = h * acc / den


@njit(cache=True)
def _running_integral_jit(t, P, ht, hP, state, I, out):
    """Integrals from the first point to each of the points (t, P) into ``out``, from the
    history (ht, hP: the last ≤ 3 distinct points, oldest first), ``state[0]`` the number
    of distinct points seen and the integrals ``I`` at the last of them (module docstring)."""
    n, m = P.shape
    nodes = np.zeros(4)
    w = np.zeros(4)
    rows = np.zeros(4, dtype=np.int64)  # ≥ 0: row of P; < 0: −1 − row of hP
    for j in range(n):
        count = state[0]
        nh = min(count, 3)
        if count == 0:
            I[:] = 0.0
        elif t[j] == ht[nh - 1]:  # a repeated time: its later values
            for c in range(m):  # element loops: row assignments compile numba's shape
                hP[nh - 1, c] = P[j, c]  # checks and their messages (2 s)
        else:
            h = t[j] - ht[nh - 1]
            first = nh - 1  # the history points in the stencil: back while the gaps fit
            while first > 0 and h / SPACING_RATIO <= ht[first] - ht[first - 1] \
                    <= SPACING_RATIO * h:
                first -= 1
            k = 0
            for i in range(first, nh):
                nodes[k] = ht[i]
                rows[k] = -1 - i
                k += 1
            nodes[k] = t[j]
            rows[k] = j
            k += 1
            la = j + 1  # the first intervals of the run: the points ahead in this block
            while first == 0 and count < 3 and k < 4 and la < n:
                gap = t[la] - nodes[k - 1]
                if gap > 0.0:
                    if not h / SPACING_RATIO <= gap <= SPACING_RATIO * h:
                        break
                    nodes[k] = t[la]
                    rows[k] = la
                    k += 1
                la += 1
            lagrange_weights(nodes[:k], ht[nh - 1], t[j], w)
            for i in range(k):
                r = rows[i]
                for c in range(m):
                    I[c] += w[i] * (P[r, c] if r >= 0 else hP[-1 - r, c])
        if count == 0 or t[j] != ht[nh - 1]:
            if nh == 3:
                for i in range(2):
                    ht[i] = ht[i + 1]
                    for c in range(m):
                        hP[i, c] = hP[i + 1, c]
                ht[2] = t[j]
            else:
                ht[nh] = t[j]
            for c in range(m):
                hP[min(nh, 2), c] = P[j, c]
            state[0] = count + 1
        for c in range(m):
            out[j, c] = I[c]


class RunningIntegral:
    """∫ P dt from the first point over points (t, P) that arrive in blocks (module
    docstring, "Quadrature")."""

    def __init__(self, n):
        self.n = n
        self.reset()

    def reset(self):
        self._t = np.zeros(3)
        self._P = np.zeros((3, self.n))
        self._state = np.zeros(1, dtype=np.int64)
        self._I = np.zeros(self.n)

    def integrate(self, t, P):
        """The integrals (len(t), n) at the points t (non-decreasing, after those of the
        previous blocks) of the powers P (len(t), n)."""
        t = np.ascontiguousarray(t, dtype=float)
        P = np.ascontiguousarray(P, dtype=float).reshape(t.size, self.n)
        last = self._t[min(self._state[0], 3) - 1] if self._state[0] else -np.inf
        if t.size and (np.any(np.diff(t) < 0) or t[0] < last):
            raise ValueError("energy balance: output times must not decrease (got "
                             f"t = {t[0]:.9g} s after {last:.9g} s or a decrease in the "
                             f"block).")
        out = np.empty((t.size, self.n))
        _running_integral_jit(t, P, self._t, self._P, self._state, self._I, out)
        return out


class EnergyBalance:
    """The energy channels of a System as one block of columns of the recorder's row
    (fmbs/outputs.py): ``point`` fills the values and powers of one point, ``finish`` the
    works of a block of rows, carrying the quadrature from block to block.

    Columns from ``offset``: the balance (BALANCE_COMPONENTS), ENERGY_COMPONENTS of every
    force element, the work of every driver, (strain, dissipated) of every flexible body,
    then hidden: the time and the powers to integrate (dissipated and external of every
    element, every driver, the other constraints, the modal damping of every flexible body).
    """

    def __init__(self, system, drivers, offset):
        s = self.system = system
        self.n_el = sum(fam.n for fam in s.families)
        self.n_drv = len(drivers)
        self.n_flex = len(s.flex_names)
        self._drv_rows = np.array([row for _, _, row in drivers], dtype=np.int64)
        self._other_rows = np.setdiff1d(np.arange(s.n_rows_full), self._drv_rows)
        self._fam_out = [np.zeros((fam.n, 3)) for fam in s.families]
        self._rigid_markers = np.flatnonzero(s.marker_body >= 0)
        self.o = offset
        self.o_el = offset + len(BALANCE_COMPONENTS)
        self.o_drv = self.o_el + 3 * self.n_el
        self.o_flex = self.o_drv + self.n_drv
        self.o_t = self.o_flex + 2 * self.n_flex
        self.o_pow = self.o_t + 1
        self.n_pow = 2 * self.n_el + self.n_drv + 1 + self.n_flex
        self.width = self.o_pow + self.n_pow - offset
        self.quadrature = RunningIntegral(self.n_pow)

    def columns(self):
        """Column(s) of every energy channel: name → index array."""
        s = self.system
        cols = {BALANCE_SPEC.name: np.arange(self.o, self.o + len(BALANCE_COMPONENTS))}
        e = 0
        for fam in s.families:
            for name in fam.names:
                cols[f"force/{name}/{ENERGY_SUFFIX}"] = np.arange(self.o_el + 3 * e,
                                                         self.o_el + 3 * e + 3)
                e += 1
        for d, name in enumerate(s.model.drivers):
            cols[f"driver/{name}/work"] = self.o_drv + d
        for f, name in enumerate(s.flex_names):
            cols[f"body/{name}/elastic_energy"] = np.arange(self.o_flex + 2 * f,
                                                            self.o_flex + 2 * f + 2)
        return cols

    def point(self, t, v, lam_full, kinetic, gravity, strain):
        """The energy columns at (t, v, λ) from the System's scratch arrays after its forces
        were evaluated there; kinetic and gravity [J] and strain (per flexible body) [J] as
        System.energy_terms gives them; the works are left for ``finish``."""
        s = self.system
        n, nd = self.n_el, self.n_drv
        out = np.zeros(self.width)
        Om = s._mW
        if s.spin_body.size:  # a rotor's markers are fixed in its carrier: add the spin
            Om = Om.copy()
            b = s.marker_body[self._rigid_markers]
            Om[self._rigid_markers] += np.einsum("bij,bj->bi", s._R[b], s._w[b] - s._wc[b])
        for fam, ch, fo in zip(s.families, s._ch, self._fam_out):
            fam.energy(s._mP, s._mA, s._mV, s._mW, Om, ch, fo)
        el = np.concatenate(self._fam_out) if n else np.zeros((0, 3))
        rate = lam_full * s._phit  # the power of each constraint row, λ Φ_t
        modal = s.flex_damping * v[s.nv_rigid:] ** 2
        out[:4] = kinetic, gravity, el[:, 0].sum(), np.sum(strain)
        e = self.o_el - self.o
        out[e:e + 3 * n] = el.ravel()
        out[self.o_flex - self.o:self.o_t - self.o:2] = strain
        p = self.o_pow - self.o
        out[p - 1] = t
        out[p:p + n] = el[:, 1]
        out[p + n:p + 2 * n] = el[:, 2]
        out[p + 2 * n:p + 2 * n + nd] = rate[self._drv_rows]
        out[p + 2 * n + nd] = rate[self._other_rows].sum() + self._frame_power()
        out[p + 2 * n + nd + 1:] = [modal[s.flex_qoff[f]:s.flex_qoff[f + 1]].sum()
                                    for f in range(self.n_flex)]
        return out

    def _frame_power(self):
        """The power [W] the moving frames put into the force elements on their markers:
        −(F·v + T·ω) of the loads the elements apply to each frame (kept in its force row,
        system.py; torque in the frame's axes, about its origin)."""
        s = self.system
        o = s.n_bodies + s.fm_marker.size
        P = 0.0
        for k, fk in enumerate(s._frames):
            F, T_F = s._f[o + k, :3], s._f[o + k, 3:]
            P -= F @ fk[12:15] + (fk[3:12].reshape(3, 3) @ T_F) @ fk[15:18]
        return P

    def finish(self, block, quadrature=None):
        """Fill the works and the balance of a block of rows (n × recorder width) in place,
        integrating the powers on from the previous block (or with ``quadrature``)."""
        n, nd = self.n_el, self.n_drv
        quadrature = self.quadrature if quadrature is None else quadrature
        W = quadrature.integrate(block[:, self.o_t], block[:, self.o_pow:self.o_pow + self.n_pow])
        el = self.o_el + 3 * np.arange(n)
        block[:, el + 1] = W[:, :n]
        block[:, el + 2] = W[:, n:2 * n]
        block[:, self.o_drv:self.o_flex] = W[:, 2 * n:2 * n + nd]
        modal = W[:, 2 * n + nd + 1:]
        block[:, self.o_flex + 1:self.o_t:2] = modal
        o = self.o
        block[:, o + 4] = W[:, :n].sum(axis=1) + modal.sum(axis=1)
        block[:, o + 5] = W[:, n:2 * n + nd + 1].sum(axis=1)
        block[:, o + 6] = block[:, o:o + 4].sum(axis=1) - block[:, o + 5] + block[:, o + 4]
