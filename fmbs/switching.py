"""Switched joint friction: stiction as constraints (Arczewski & Frączek §2, eq. 3–4, Fig. 1b)
and the microslip law (Fig. 2).

A joint friction element with a switched law (forces/friction.py: ``coulomb_stiction``,
``stribeck_stiction``) owns one extra constraint row (system.py): the joint coordinate held at
the value it had when the joint stuck, Φ = z_i·d − h (prismatic) or sin(θ − h) (revolute).
While the joint sticks, the row is among the DAE's constraints and its multiplier is the
friction force (torque); while it slips, the row is left out and the friction element applies
−s μ N in the sliding direction s = ±1 fixed at the switch. The DAE therefore changes size at
a switch, as in Arczewski & Frączek eq. 3: ``simulate`` integrates segment by segment and
restarts from a consistent state after each switch.

Switches are terminal events located on the dense output (integrate/events.py):

- stick → slip when the holding force reaches the capacity, |λ_stick| = μ_s N(λ);
- slip → stick when the relative velocity s·v_rel falls to zero. The joint then sticks if
  the holding force it would need is within the capacity; otherwise it slips on in the
  direction that force points (a reversal).

The Stribeck laws (``stribeck_stiction``, the slip phase of ``microslip``) rise from μ_d to
μ_s within a few v_s of rest, a zone the steps of the slip phase would stride over (an
implicit step sees the forces at its end only). A slipping element of such a law has two
sub-states: above the zone its event is s·v_rel = Z v_s (Z = ``STRIBECK_ZONE``), which starts
a new segment in the zone with steps of at most (Z v_s / |s·a_rel|) / ``ZONE_STEPS``; in the
zone its event is the stop, or s·v_rel = 2 Z v_s on the way out. These segment boundaries
change no state and are not logged.

A ``microslip`` element adds no row: its events move the anchor of the microslip Δ
(forces/friction.py) — slip when |Δ| reaches Δ_max, back to the elastic regime at Δ = ±Δ_max
when the sliding velocity falls to zero.

Chattering is bounded: an element that switches more than ``MAX_SWITCHES_AT_ONE_TIME`` times
without the time advancing by more than ``ZENO_WINDOW`` (relative) stops the run with an error
naming the element.
"""

import numpy as np

from .assembly import assemble_positions, project_velocities
from .compiled import SW_CLOSED, SW_FAST, SW_MICRO, SW_OPEN, SW_SLIP, SW_STICK, SW_ZONE
from .forces.bushing import relative_frame_coordinates
from .forces.friction import (
    ANCHOR,
    DELTA_MAX,
    LAW_CODES,
    STATE,
    STRIBECK_ZONE,
    friction_capacity,
    microslip,
)
from .integrate import Event

STICK, SLIP = "stick", "slip"
CLOSED, OPEN = "closed", "open"
GAP_TOL = 1e-9  # [m] a contact whose gap is at most this at the start is closed
#: a friction joint whose rate at the start is at most this times max(1, |v|∞) sticks
START_RATE_ROUNDOFF = 64.0 * np.finfo(float).eps
MAX_SWITCHES_AT_ONE_TIME = 8
ZENO_WINDOW = 1e-9
ZONE_STEPS = 20  # least number of steps across the Stribeck zone (docstring)
STRIBECK_LAWS = (LAW_CODES["stribeck_stiction"], LAW_CODES["microslip"])


class Switches:
    """The switched elements of a System (friction, unilateral contacts) and their states.

    The states are data of the run, ``state`` (a system.SwitchState: the active rows, the
    friction states and microslip anchors in its copy of the user forces' parameters, the
    hold values in its copy of the time functions' coefficients, the event codes); the
    System is never written. Everything evaluated here is evaluated with ``state``."""

    def __init__(self, system):
        self.system = system
        self.state = system.state()
        fam = next((f for f in system.families if f.family == "user"), None)
        names = fam.names if fam is not None else []
        tf = system.time_functions
        stick = set(system.stick_rows.values()) | set(system.unilateral_rows.values())
        self.base_rows = np.array([r for r in system.keep_rows if r not in stick],
                                  dtype=np.int64)
        self.items = []
        for name in system.switched_friction:
            e = names.index(name)
            lo, hi = fam.lam_offsets[e], fam.lam_offsets[e + 1]
            row = system.stick_rows.get(name)
            self.items.append(dict(
                name=name, type="friction", row=row, params=self.state.user_params[e],
                mi=fam.mi[e], mj=fam.mj[e], revolute=int(fam.params[e][9]) == 1,
                lam_rows=fam.lam_rows[lo:hi],
                hold=None if row is None else tf.hold_row(system.row_drv[row]),
                stribeck=int(fam.params[e][0]) in STRIBECK_LAWS, zone=False))
        for name, row in system.unilateral_rows.items():
            self.items.append(dict(name=name, type="contact", row=row, closed=False))
        self.constrained = [it for it in self.items if it["row"] is not None]
        #: the multiplier layout of the results: the permanent rows, then one per element
        self.layout = np.concatenate([self.base_rows,
                                      [it["row"] for it in self.constrained]]).astype(np.int64)
        self.log = []  # (t, element, new state, direction)
        self._recent = {}
        self._set_spec(fam)

    def _set_spec(self, fam):
        """The elements for the compiled event kernel (``compiled.switch_watch_jit``),
        in the run's state so that the DAE's arguments carry them; ``codes`` is updated in
        place by ``update_codes``."""
        n = len(self.items)
        rows = np.array([-1 if it["row"] is None else it["row"] for it in self.items],
                        dtype=np.int64)
        mi = np.array([it.get("mi", 0) for it in self.items], dtype=np.int64)
        mj = np.array([it.get("mj", 0) for it in self.items], dtype=np.int64)
        names = fam.names if fam is not None else []
        elem = np.array([names.index(it["name"]) if it["type"] == "friction" else 0
                         for it in self.items], dtype=np.int64)
        lam = [it.get("lam_rows", np.zeros(0, np.int64)) for it in self.items]
        ptr = np.cumsum([0] + [r.size for r in lam]).astype(np.int64)
        lam_rows = np.concatenate(lam).astype(np.int64) if n else np.zeros(0, np.int64)
        self.codes = np.zeros(n, dtype=np.int64)
        self.state.switch = (self.codes, rows, mi, mj, elem, ptr, lam_rows)

    def update_codes(self):
        """``codes`` of the current states (see ``compiled.switch_watch_jit``)."""
        for k, it in enumerate(self.items):
            if it["type"] == "contact":
                self.codes[k] = SW_CLOSED if it["closed"] else SW_OPEN
            elif not self.sticking(k) and it["stribeck"]:
                self.codes[k] = SW_ZONE if it["zone"] else SW_FAST
            elif not self.sticking(k):
                self.codes[k] = SW_SLIP
            else:
                self.codes[k] = SW_MICRO if it["row"] is None else SW_STICK

    # ------------------------------------------------------------ states
    def sticking(self, k):
        """Friction: sticking (or elastic microslip); contact: closed."""
        it = self.items[k]
        if it["type"] == "contact":
            return it["closed"]
        return it["params"][STATE] == 0.0

    def holding(self):
        """Whether a friction element sticks (or is elastic, microslip): its margin then
        depends on the loads alone, which a step can stride over (``simulate`` ends the
        segments at the breaks of the time functions meanwhile)."""
        return any(it["type"] == "friction" and self.sticking(k)
                   for k, it in enumerate(self.items))

    def active_rows(self):
        """The constraint rows of the DAE in the current states: permanent, then sticking."""
        rows = [it["row"] for k, it in enumerate(self.items)
                if it["row"] is not None and self.sticking(k)]
        return np.concatenate([self.base_rows, rows]).astype(np.int64)

    def margin_multipliers(self, rows):
        """Positions, among the multipliers of the DAE rows ``rows``, of those the margins of
        the sticking elements depend on (the holding row and the joint rows of N): the
        segment's error test includes them, so that the margin is as accurate between the
        steps, where its root is located, as at them."""
        pos = {r: k for k, r in enumerate(rows.tolist())}
        out = set()
        for k, it in enumerate(self.items):
            if it["type"] == "friction" and it["row"] is not None and self.sticking(k):
                out.update(pos[r] for r in (it["row"], *it["lam_rows"].tolist()) if r in pos)
        return np.array(sorted(out), dtype=np.int64)

    def use_rows(self, rows):
        """Make ``rows`` the constraint rows of ``state``."""
        self.state = self.state.with_rows(rows)

    def to_layout(self, lam, rows):
        """Multipliers of the DAE rows ``rows`` in the results' layout (slipping rows 0)."""
        full = np.zeros(self.system.n_rows_full)
        full[rows] = lam
        return full[self.layout]

    # ------------------------------------------------------------ kinematics
    def _frame(self, it, t, q, v):
        """x, ẋ of the element's marker j relative to marker i (forces/bushing.py)."""
        s = self.system
        s._kinematics(q, v, t)
        x = np.empty(6)
        xd = np.empty(6)
        relative_frame_coordinates(it["mi"], it["mj"], s._mP, s._mA, s._mV, s._mW, x, xd)
        return x, xd

    def _relative(self, it, t, q, v):
        """(coordinate, rate) of the joint: the sliding distance along z_i [m] or the rotation
        about z_i [rad], with its rate."""
        x, xd = self._frame(it, t, q, v)
        if it["revolute"]:
            A = self.system._mA
            xi, yi, xj = A[it["mi"], :, 0], A[it["mi"], :, 1], A[it["mj"], :, 0]
            return np.arctan2(yi @ xj, xi @ xj), xd[5]
        return x[2], xd[2]

    def _zone_edge(self, it):
        """Z v_s: the edge of the Stribeck zone in the joint's rate [m/s or rad/s]."""
        p = it["params"]
        return STRIBECK_ZONE * (p[4] / p[6] if it["revolute"] else p[4])

    def _set_zone(self, it, t, q, v):
        """Whether a slipping Stribeck element starts in its zone."""
        it["zone"] = bool(it["stribeck"] and it["params"][STATE] * self._relative(
            it, t, q, v)[1] < self._zone_edge(it))

    def zone_max_step(self, t, q, v):
        """The largest step [s] of a segment from (t, q, v) in the current rows: the time to
        cross the Stribeck zone at the present relative deceleration over ``ZONE_STEPS`` for
        every element in its zone (inf if none)."""
        zone = [it for k, it in enumerate(self.items) if it["type"] == "friction"
                and it["zone"] and not self.sticking(k)]
        if not zone:
            return np.inf
        s = self.system
        a, _ = s.accelerations(t, q, v, state=self.state)
        eps = 1e-6  # [s]: the relative acceleration as a difference of the rate along (q̇, a)
        q2, v2 = q + eps * s.kinematic_rates(q, v), v + eps * a
        h = np.inf
        for it in zone:
            rate = (self._relative(it, t, q2, v2)[1] - self._relative(it, t, q, v)[1]) / eps
            if rate != 0.0:
                h = min(h, self._zone_edge(it) / abs(rate) / ZONE_STEPS)
        return h

    def _microslip(self, it, t, q, v):
        return microslip(self._frame(it, t, q, v)[0], it["params"])

    def _anchor(self, it, t, q, v, delta):
        """Move the microslip anchor so that Δ = delta now."""
        x, _ = self._frame(it, t, q, v)
        p = it["params"]
        p[ANCHOR] = x[5] - delta / p[6] if it["revolute"] else x[2] - delta

    def _hold(self, it, value):
        self.state.tf_coeffs[it["hold"], 0] = value

    def _margin(self, it, lam_full):
        """Capacity − |holding force| of a sticking element."""
        return friction_capacity(lam_full[it["lam_rows"]], it["params"]) - abs(
            lam_full[it["row"]])

    def _lam_full(self, lam, rows):
        full = np.zeros(self.system.n_rows_full)
        full[rows] = lam
        return full

    # ------------------------------------------------------------ events
    def events(self, rows):
        """Terminal events of the current states (for ``simulate``'s fun(t, q, v, λ))."""
        out = []
        for k, it in enumerate(self.items):
            if it["type"] == "contact" and it["closed"]:  # the contact force −λ falls to 0
                def g(t, q, v, lam, it=it):
                    return -self._lam_full(lam, rows)[it["row"]]
            elif it["type"] == "contact":  # the gap closes
                def g(t, q, v, lam, it=it):
                    return self._gap(it, t, q, v)
            elif self.sticking(k) and it["row"] is None:  # microslip: |Δ| reaches Δ_max
                def g(t, q, v, lam, it=it):
                    return it["params"][DELTA_MAX] - abs(self._microslip(it, t, q, v))
            elif self.sticking(k):
                def g(t, q, v, lam, it=it):
                    return self._margin(it, self._lam_full(lam, rows))
            elif it["stribeck"] and it["zone"]:  # in the zone: stops, or leaves it
                def g(t, q, v, lam, it=it):
                    r = it["params"][STATE] * self._relative(it, t, q, v)[1]
                    return min(r, 2.0 * self._zone_edge(it) - r)
            elif it["stribeck"]:  # above the zone: enters it
                def g(t, q, v, lam, it=it):
                    return (it["params"][STATE] * self._relative(it, t, q, v)[1]
                            - self._zone_edge(it))
            else:
                def g(t, q, v, lam, it=it):
                    return it["params"][STATE] * self._relative(it, t, q, v)[1]
            out.append(Event(g, terminal=True, direction=-1))
        return out

    # ------------------------------------------------------------ switching
    def initial_states(self, t, q, v):
        """States at the start. Friction: sliding where the joint moves, else the stick
        test. Contacts: closed where the gap is ≤ GAP_TOL (a penetration is assembled away),
        with a plastic impact, then opened again where they would pull."""
        q, v = np.array(q, dtype=float), np.array(v, dtype=float)  # not the System's arrays
        contacts = [k for k, it in enumerate(self.items) if it["type"] == "contact"]
        for k in contacts:
            it = self.items[k]
            it["closed"] = bool(self._gap(it, t, q, v) <= GAP_TOL)
        if any(self.items[k]["closed"] for k in contacts):
            rows = self.active_rows()
            self.use_rows(rows)
            q = assemble_positions(self.system, q, (), 1e-12, t=t, rows=rows, state=self.state)
            v = self._impact(t, q, v)
            for k in contacts:
                if self.items[k]["closed"]:
                    self._test_contact(k, t, q, v)
        # a relative rate of round-off size of the bodies' velocities is no motion (a block
        # carried at 15 m/s shows 5e-27 m/s on its slide, which would start it slipping)
        still = START_RATE_ROUNDOFF * max(1.0, float(np.abs(v).max(initial=0.0)))
        for it in self.items:
            if it["type"] == "friction":
                _, rate = self._relative(it, t, q, v)
                it["params"][STATE] = np.sign(rate) if abs(rate) > still else 0.0
        for k, it in enumerate(self.items):
            if it["type"] == "contact":
                self.log.append((t, it["name"], CLOSED if it["closed"] else OPEN, 0))
            elif self.sticking(k) and it["row"] is None:
                self._anchor(it, t, q, v, 0.0)
                self.log.append((t, it["name"], STICK, 0))
            elif self.sticking(k):
                self._try_stick(k, t, q, v)
            else:  # moving at the start: slipping from t0 on
                self._set_zone(it, t, q, v)
                self.log.append((t, it["name"], SLIP, int(it["params"][STATE])))
        return self._consistent(t, q, v)

    def switch(self, k, t, q, v):
        """Apply the switch of element k at t (its event fired); returns the consistent
        (q, v) of the new states."""
        it = self.items[k]
        key = it["name"]
        if it["type"] == "friction" and it["stribeck"] and not self.sticking(k):
            r = it["params"][STATE] * self._relative(it, t, q, v)[1]
            if not it["zone"] or r > self._zone_edge(it):  # into or out of the zone
                it["zone"] = not it["zone"]
                return self._consistent(t, q, v)
        t_last, count = self._recent.get(key, (None, 0))
        count = count + 1 if t_last is not None and t - t_last <= ZENO_WINDOW * max(
            1.0, abs(t)) else 1
        self._recent[key] = (t, count)
        if count > MAX_SWITCHES_AT_ONE_TIME:
            what = "contact" if it["type"] == "contact" else "joint friction"
            raise RuntimeError(
                f"{what} '{key}': {count} switches at t = {t:.9g} s without progress "
                f"(chattering); the forces on the element balance at its switching limit "
                f"there. Add damping (viscous friction) or use a regularised law.")
        if it["type"] == "contact":
            if it["closed"]:
                it["closed"] = False
                self.log.append((t, key, OPEN, 0))
            else:
                it["closed"] = True
                rows = self.active_rows()
                self.use_rows(rows)
                v = self._impact(t, q, v)
                self.log.append((t, key, CLOSED, 0))
                if not self._test_contact(k, t, q, v):  # touched and left at once
                    self.log.append((t, key, OPEN, 0))
        elif it["row"] is None:  # microslip
            p = it["params"]
            if self.sticking(k):  # |Δ| = Δ_max: slide on in the direction of Δ
                p[STATE] = 1.0 if self._microslip(it, t, q, v) > 0.0 else -1.0
                self._set_zone(it, t, q, v)
                self.log.append((t, it["name"], SLIP, int(p[STATE])))
            else:  # at rest again: elastic, with the force μ_s N it slid with
                self._anchor(it, t, q, v, p[STATE] * p[DELTA_MAX])
                p[STATE] = 0.0
                self.log.append((t, it["name"], STICK, 0))
        elif self.sticking(k):
            self._release(k, t, q, v)
        else:
            self._try_stick(k, t, q, v)
        return self._consistent(t, q, v)

    def _gap(self, it, t, q, v):
        """Φ of a contact row at (t, q, v) (evaluated with all rows, in the DAE or not)."""
        s = self.system
        s._kinematics(q, v, t)
        s._constraints_full(t, self.state)
        return float(s._phi[it["row"]])

    def _impact(self, t, q, v):
        """Plastic impact onto the active rows: v⁺ = v − M⁻¹Gᵀ (G M⁻¹ Gᵀ)⁻¹ (G v + Φ_t), the
        velocity jump of an impulse along the constraint normals that leaves no separating
        velocity (Pfeiffer & Glocker, *Multibody Dynamics with Unilateral Contacts*, 1996)."""
        s = self.system
        _, G, phit, _ = s.constraint_terms(t, q, v, self.state)
        if G.shape[0] == 0:
            return v
        MiGt = np.linalg.solve(s.mass_matrix(q), G.T)
        y, *_ = np.linalg.lstsq(G @ MiGt, G @ v + phit, rcond=None)
        return v - MiGt @ y

    def _test_contact(self, k, t, q, v):
        """Open contact k again if holding it closed needs a pulling force (−λ < 0); returns
        whether it stays closed."""
        it = self.items[k]
        rows = self.active_rows()
        self.use_rows(rows)
        _, lam = self.system.accelerations(t, q, v, state=self.state)
        if -self._lam_full(lam, rows)[it["row"]] < 0.0:
            it["closed"] = False
            return False
        return True

    def _consistent(self, t, q, v):
        rows = self.active_rows()
        self.use_rows(rows)
        v = project_velocities(self.system, t, q, v, state=self.state)
        return q, v, rows

    def _try_stick(self, k, t, q, v):
        """Stick element k if the holding force stays within the capacity, else slip on in
        the direction of its acceleration."""
        it = self.items[k]
        value, _ = self._relative(it, t, q, v)
        self._hold(it, value)
        it["params"][STATE] = 0.0
        rows = self.active_rows()
        self.use_rows(rows)
        v = project_velocities(self.system, t, q, v, state=self.state)
        _, lam = self.system.accelerations(t, q, v, state=self.state)
        if self._margin(it, self._lam_full(lam, rows)) >= 0.0:
            self.log.append((t, it["name"], STICK, 0))
            return
        self._release(k, t, q, v)  # the joint reverses (the force exceeds the capacity)

    def _release(self, k, t, q, v):
        """Slip element k (sticking, its row in the DAE) from rest. The row adds −G_rowᵀ λ to
        the dynamics, which drives v_rel towards −sign(λ): the joint tends to move towards
        sign(λ), so it slips that way."""
        it = self.items[k]
        rows = self.active_rows()
        self.use_rows(rows)
        _, lam = self.system.accelerations(t, q, v, state=self.state)
        s = 1.0 if self._lam_full(lam, rows)[it["row"]] >= 0.0 else -1.0
        it["params"][STATE] = s
        self._set_zone(it, t, q, v)
        self.log.append((t, it["name"], SLIP, int(s)))
