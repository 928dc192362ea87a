"""Static equilibrium: f(t, q, 0, λ) − G(q)ᵀλ = 0 and Φ(q, t) = 0 at rest.

The unknowns are (δ, λ), δ the tangent-space increment of the body poses (assembly.py), and the
Jacobian is by finite differences (one residual per column; the system is small at this level).
Three methods are tried in turn from the assembled state; ``result.method`` names the one that
converged and ``result.attempts`` lists all tried with their iterations:

1. ``"newton"``: Newton–Raphson with an Armijo backtracking line search on the scaled residual
   (Nocedal & Wright, *Numerical Optimization*, §3.1). It gives up early when no step
   decreases the residual: a local minimum of |r| at a singular Jacobian, e.g. a limit point of
   the moment–angle curve between the start and the equilibrium.
2. ``"continuation"``: the Newton homotopy r(x) − (1 − s) r(x₀) = 0 for s = 0 → 1 (Allgower &
   Georg, *Numerical Continuation Methods*, 1990, §1.2): the initial out-of-balance load is kept
   as an extra load and removed in adaptive steps, each solved by (1).
3. ``"dynamic relaxation"``: the model with grounded translational dampers at three points of
   every body (mass-proportional, critically damping the lowest natural frequency at the start)
   is integrated with ``fmbs.simulate`` from rest until it is at rest again, and the end state
   polished by (1) (Underwood, "Dynamic relaxation", in Belytschko & Hughes, *Computational
   Methods for Transient Analysis*, 1983, ch. 5). Not for models with switched elements.

Stability: ``result.omega2`` are the squared natural frequencies [rad²/s²] of the constrained
system linearised about the equilibrium, the eigenvalues of (Nᵀ K N, Nᵀ M N) with N a basis of
the null space of G and K = −∂(f − Gᵀλ)/∂δ (symmetric part); all > 0 is a strict minimum of
the potential for conservative loads (Lagrange–Dirichlet), ``result.stable`` says so.
"""

import copy
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import eigh, null_space

from .assembly import AssemblyWarning, apply_increment
from .forces import FAMILIES
from .forces.friction import STATE
from .model import ForceElement, Marker
from .outputs import OutputRecorder

MAX_ITERATIONS = 100
FD_STEP = 1e-7
ARMIJO = 1e-4  # sufficient decrease of ½|S r|² per unit step length
MIN_STEP = 2.0 ** -12  # smallest line-search step before Newton gives up
RELAX_ROUNDS = 10  # dynamic-relaxation runs, each continuing from the last
MIN_OMEGA2 = 1e-6  # [rad²/s²]: a period beyond 6000 s is no stiffness (a mechanism)
RELAX_TIME = 30.0  # integration time per run in units of 1/ω_min (e^-30 of the initial motion)


@dataclass
class StaticEquilibrium:
    q: np.ndarray
    lam: np.ndarray
    iterations: int  # Newton iterations of all methods tried
    force_residual: float  # max |f − Gᵀλ| [N or N m]
    constraint_residual: float  # max |Φ| [m]
    channels: dict  # output channels at the equilibrium (joint reactions, element forces)
    rows: np.ndarray = None  # the constraint rows of ``lam`` (system.keep_rows when None)
    method: str = "newton"  # "newton", "continuation" or "dynamic relaxation"
    stable: bool = None  # all omega2 > 0: a minimum of the potential
    omega2: np.ndarray = None  # squared natural frequencies about the equilibrium [rad²/s²]
    attempts: list = field(default_factory=list)  # [(method, iterations, converged)]


def _residual(system, t, q, lam, v0, state):
    phi, G, _, _ = system.constraint_terms(t, q, v0, state)
    f = system._forces_kinematics_done(t, system._lam_full(lam, state.rows), state)
    return np.concatenate([f - G.T @ lam, phi])


METHODS = ("newton", "continuation", "dynamic relaxation")


def static_equilibrium(system, *, t=0.0, q0=None, force_tol=1e-10, position_tol=1e-12,
                       methods=METHODS, require_stable=False):
    """Solve for the equilibrium configuration and reactions with the ``methods`` in turn (see
    the module docstring); raise ValueError naming the largest unbalanced coordinate if none
    converges. ``require_stable=True``: an unstable equilibrium found is pushed along its most
    unstable mode and relaxed dynamically to a stable one (an error if that fails).

    Switched elements (fmbs/switching.py): unilateral contacts whose gap is closed at the
    start carry load, and one that would pull is opened and the solve repeated (an active
    set); joints with switched stiction are held where they are, and a holding force beyond
    μ_s N is an error naming the element (the joint would slip: there is no static
    equilibrium with it stuck); a microslip element starts unstrained. ``lam`` then holds
    the multipliers of the rows in ``rows``."""
    q = (system.q0 if q0 is None else np.asarray(q0, dtype=float)).copy()
    if isinstance(methods, str) or not methods or any(m not in METHODS for m in methods):
        raise ValueError(f"static equilibrium: `methods` must be a non-empty sequence of "
                         f"{METHODS}, got {methods!r}.")
    opts = dict(methods=tuple(methods), require_stable=bool(require_stable))
    if not (system.switched_friction or system.unilateral_rows):
        return _solve(system, t, q, force_tol, position_tol, **opts)
    from .switching import GAP_TOL, Switches

    sw = Switches(system)  # the switch state of this solve (system.SwitchState)
    v0 = np.zeros(system.nv)
    for k, it in enumerate(sw.items):
        if it["type"] == "contact":
            it["closed"] = bool(sw._gap(it, t, q, v0) <= GAP_TOL)
        elif it["row"] is None:
            it["params"][STATE] = 0.0
            sw._anchor(it, t, q, v0, 0.0)
        else:
            it["params"][STATE] = 0.0
            sw._hold(it, sw._relative(it, t, q, v0)[0])
    for _ in range(len(sw.items) + 1):
        rows = sw.active_rows()
        sw.use_rows(rows)
        eq = _solve(system, t, q, force_tol, position_tol, state=sw.state, **opts)
        lam_full = sw._lam_full(eq.lam, rows)
        pulling = [(lam_full[it["row"]], k) for k, it in enumerate(sw.items)
                   if it["type"] == "contact" and it["closed"] and lam_full[it["row"]] > 0]
        if not pulling:
            break
        sw.items[max(pulling)[1]]["closed"] = False  # the contact that pulls most
    for it in sw.items:
        if it["type"] == "friction" and it["row"] is not None:
            margin = sw._margin(it, lam_full)
            if margin < 0:
                raise ValueError(
                    f"static equilibrium of '{system.name}': joint friction "
                    f"'{it['name']}' would have to hold {abs(lam_full[it['row']]):.6g} "
                    f"beyond its capacity μ_s N = {abs(lam_full[it['row']]) + margin:.6g}:"
                    f" the joint slips, there is no equilibrium with it stuck.")
    eq.rows = rows
    return eq


class _Problem:
    """The scaled equations of one solve: residual, Jacobian, tolerances."""

    def __init__(self, system, t, force_tol, position_tol, state):
        self.system, self.t, self.state = system, t, state
        self.nv, self.m = system.nv, state.rows.size
        self.v0 = np.zeros(self.nv)
        self.weight = max(1.0, float(np.sum(system.mass) * np.linalg.norm(system.gravity)))
        self.scale = np.concatenate([np.full(self.nv, 1.0 / self.weight), np.ones(self.m)])
        self.force_tol, self.position_tol = force_tol, position_tol

    def residual(self, q, lam):
        return _residual(self.system, self.t, q, lam, self.v0, self.state)

    def jacobian(self, q, lam, res):
        nv, m = self.nv, self.m
        J = np.empty((nv + m, nv + m))
        for k in range(nv):
            dx = np.zeros(nv)
            dx[k] = FD_STEP
            J[:, k] = (self.residual(apply_increment(q, dx, self.system), lam) - res) / FD_STEP
        for k in range(m):
            dl = lam.copy()
            h = FD_STEP * max(1.0, abs(lam[k]))
            dl[k] += h
            J[:, nv + k] = (self.residual(q, dl) - res) / h
        return J

    def converged(self, q, res, loose=1.0):
        fres = np.abs(res[:self.nv]).max() if self.nv else 0.0
        cres = np.abs(res[self.nv:]).max() if self.m else 0.0
        return (fres <= loose * self.force_tol * self.weight
                and cres <= loose * self.position_tol * max(1.0, np.abs(q).max()))

    def least_squares_multipliers(self, q):
        """λ minimising |f − Gᵀλ| at q (a start for Newton)."""
        res = self.residual(q, np.zeros(self.m))
        if not self.m:
            return np.zeros(0)
        G = self.system.constraint_terms(self.t, q, self.v0, self.state)[1]
        return np.linalg.lstsq(G.T, res[:self.nv], rcond=None)[0]


def _newton(pb, q, lam, shift=None, max_iterations=MAX_ITERATIONS, loose=1.0):
    """Newton with Armijo backtracking on r(q, λ) − shift; (q, λ, iterations, converged)."""
    shift = 0.0 if shift is None else shift
    res = pb.residual(q, lam) - shift
    for it in range(max_iterations + 1):
        if pb.converged(q, res, loose):
            return q, lam, it, True
        if it == max_iterations:
            break
        J = pb.jacobian(q, lam, res + shift)
        step = np.linalg.lstsq(J * pb.scale[:, None], -res * pb.scale, rcond=None)[0]
        merit = 0.5 * np.sum((res * pb.scale) ** 2)
        alpha = 1.0
        while alpha >= MIN_STEP:
            q_new = apply_increment(q, alpha * step[:pb.nv], pb.system)
            lam_new = lam + alpha * step[pb.nv:]
            res_new = pb.residual(q_new, lam_new) - shift
            if 0.5 * np.sum((res_new * pb.scale) ** 2) <= (1 - 2 * ARMIJO * alpha) * merit:
                break
            alpha *= 0.5
        else:
            return q, lam, it, False  # no descent: a local minimum of |r| (see module doc)
        q, lam, res = q_new, lam_new, res_new
    return q, lam, max_iterations, False


def _continuation(pb, q, lam):
    """Newton homotopy r(x) − (1 − s) r(x₀) from s = 0 to 1 with adaptive steps in s."""
    r0 = pb.residual(q, lam)
    s, ds, total = 0.0, 0.25, 0
    while s < 1.0:
        s_new = min(1.0, s + ds)
        final = s_new == 1.0
        q_t, lam_t, it, ok = _newton(pb, q, lam, shift=(1.0 - s_new) * r0,
                                     max_iterations=MAX_ITERATIONS if final else 12,
                                     loose=1.0 if final else 1e3)
        total += it
        if ok:
            s, q, lam = s_new, q_t, lam_t
            if it <= 4:
                ds = min(0.5, 2.0 * ds)
        else:
            ds *= 0.5
            if ds < 1e-3:
                return q, lam, total, False, s
    return q, lam, total, True, 1.0


def _reduced_eigenvalues(pb, q, lam, vectors=False):
    """ω² of the constrained system linearised at (q, λ) (module doc: stability), with the
    modes as tangent vectors (nv × n) if ``vectors``."""
    system = pb.system
    res = pb.residual(q, lam)
    K = -pb.jacobian(q, lam, res)[:pb.nv, :pb.nv]
    G = system.constraint_terms(pb.t, q, pb.v0, pb.state)[1]
    N = null_space(G) if pb.m else np.eye(pb.nv)
    if N.shape[1] == 0:
        return (np.zeros(0), np.zeros((pb.nv, 0))) if vectors else np.zeros(0)
    Kr = N.T @ (0.5 * (K + K.T)) @ N
    Mr = N.T @ system.mass_matrix(q) @ N
    if not vectors:
        return eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T), eigvals_only=True)
    w, X = eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T))
    return w, N @ X


def _stability(pb, q, lam):
    """(ω² ascending, the tangent vector of the lowest mode) at (q, λ)."""
    omega2, modes = _reduced_eigenvalues(pb, q, lam, vectors=True)
    return omega2, (modes[:, 0] / np.abs(modes[:, 0]).max() if omega2.size else None)


def _damped_model(model, gamma):
    """A shallow copy of ``model`` with grounded translational dampers c = m γ / 3 at the CoM
    and at two points a radius of gyration from it along the body x and y axes: every rigid
    motion dissipates, F·v = −c |v_p|² ≤ 0 at each point."""
    damped = copy.copy(model)
    damped.forces = dict(model.forces)
    for body in model.bodies.values():
        rho = np.sqrt(np.trace(body.inertia) / (2.0 * body.mass))
        c = body.mass * gamma / 3.0
        for k, offset in enumerate((np.zeros(3), (rho, 0.0, 0.0), (0.0, rho, 0.0))):
            name = f"__relaxation_damper_{body.name}_{k}"
            params = dict(stiffness=np.zeros(6), damping=np.array([c, c, c, 0.0, 0.0, 0.0]),
                          preload=None, tables=None)
            FAMILIES["bushing"].check(name, params)
            markers = (Marker(name, model.ground, np.zeros(3), np.eye(3)),
                       Marker(name, body, body.com + np.asarray(offset), np.eye(3)))
            damped.forces[name] = ForceElement(name, "bushing", markers, params)
    return damped


def _time_dependent(model):
    """Drivers or applied loads that vary in time: dynamic relaxation would move them."""
    from .timefn import TimeFunction

    def varies(f):
        return isinstance(f, TimeFunction) and (f.amplitude != 0.0 or f.coeffs.shape[0] > 1
                                                or np.any(f.coeffs[:, 1:] != 0.0))
    return bool(model.drivers) or any(
        varies(f) for el in model.forces.values() if el.family == "applied"
        for f in list(el.params["force"]) + list(el.params["torque"]))


def _dynamic_relaxation(pb, q, lam, mode=None):
    """Integrate the damped model from rest at q (pushed along ``mode``, a tangent vector, if
    given) until at rest, then Newton; (q, λ, iterations, converged, note)."""
    from .simulate import simulate

    system = pb.system
    if system.switched_friction or system.unilateral_rows or system.n_flex:
        return q, lam, 0, False, "not available for switched elements or flexible bodies"
    if _time_dependent(system.model):
        return q, lam, 0, False, "not available with drivers or time-varying loads"
    omega2 = np.abs(_reduced_eigenvalues(pb, q, lam))
    if not omega2.size or omega2.max() < MIN_OMEGA2:
        return q, lam, 0, False, (f"no stiffness about the start (|ω²| < {MIN_OMEGA2:g} "
                                  f"rad²/s²): nothing holds the free coordinates")
    omega = np.sqrt(max(omega2.min(), 1e-6 * omega2.max()))
    if mode is not None:
        q = apply_increment(q, mode, system)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AssemblyWarning)
        damped = _damped_model(system.model, 2.0 * omega).finalize()
    M = system.mass_matrix(q)
    energy = pb.weight * max(1.0, float(np.abs(q).max()))  # [J], a scale of the potential
    v = np.zeros(system.nv)
    total = 0
    for k in range(RELAX_ROUNDS):
        t_end = pb.t + RELAX_TIME / omega
        res = simulate(damped, t_end, t0=pb.t, q0=q, v0=v, rtol=1e-6, atol=1e-8,
                       dt_out=t_end - pb.t, raise_on_failure=False)
        q, v = res.q[-1].copy(), res.v[-1].copy()
        if res.info["status"] == "failed":
            return q, lam, total, False, f"the integration failed: {res.info.get('message')}"
        if 0.5 * v @ M @ v > 1e-12 * energy and k < RELAX_ROUNDS - 1:
            continue  # still moving
        q_n, lam_n, it, ok = _newton(pb, q, pb.least_squares_multipliers(q))
        total += it
        if ok:
            return q_n, lam_n, total, True, ""
    return q, lam, total, False, f"not at rest after {RELAX_ROUNDS} runs of {RELAX_TIME:g}/ω"


def _solve(system, t, q, force_tol, position_tol, methods=METHODS, require_stable=False,
           state=None):
    """The ``methods`` in turn on the rows of ``state`` (a system.SwitchState; default: the
    System's independent rows) from ``q`` (module doc)."""
    state = system.state() if state is None else state
    pb = _Problem(system, t, force_tol, position_tol, state)
    lam0 = pb.least_squares_multipliers(q)
    attempts, notes, ok = [], [], False
    for method in methods:
        if method == "newton":
            q1, lam, it, ok = _newton(pb, q, lam0)
        elif method == "continuation":
            q1, lam, it, ok, s = _continuation(pb, q, lam0)
            if not ok:
                notes.append(f"continuation stopped at load scale s = {s:.3g}")
        else:
            q1, lam, it, ok, note = _dynamic_relaxation(pb, q, lam0)
            if note:
                notes.append(f"dynamic relaxation: {note}")
        attempts.append((method, it, ok))
        if ok:
            break
    if not ok:
        res = pb.residual(q1, lam)
        names = system.coordinate_names()["v"] + [
            f"constraint {a}.{b}" for a, b in (system.row_labels_full[i] for i in state.rows)]
        k = int(np.argmax(np.abs(res * pb.scale)))
        raise ValueError(f"static equilibrium of '{system.name}' not found by "
                         f"{', '.join(methods)} ({'; '.join(notes) or 'no convergence'}); "
                         f"largest residual in {names[k]} ({res[k]:.3e}). Is the system "
                         f"statically determinate (every free coordinate held by a spring or "
                         f"joint)?")
    omega2, mode = _stability(pb, q1, lam)
    if require_stable and omega2.size and omega2[0] <= 0.0:
        attempts.append(("unstable", 0, False))
        for sign in (1.0, -1.0):  # either way down from the potential's saddle or maximum
            q2, lam2, it, ok, note = _dynamic_relaxation(pb, q1, lam, 1e-3 * sign * mode)
            attempts.append(("dynamic relaxation", it, ok))
            if ok and _stability(pb, q2, lam2)[0][0] > 0.0:
                q1, lam, method = q2, lam2, "dynamic relaxation"
                omega2 = _stability(pb, q1, lam)[0]
                break
        else:
            raise ValueError(f"static equilibrium of '{system.name}': the equilibrium found is "
                             f"unstable (ω² = {omega2[0]:.4g} rad²/s²) and dynamic relaxation "
                             f"found no stable one ({note or 'it returned to an unstable one'}).")
    res = pb.residual(q1, lam)  # also leaves the kinematics at the solution for the outputs
    channels = OutputRecorder(system, state).evaluate(t, q1, pb.v0, lam)
    scale = max(float(np.abs(omega2).max()), 1e-300) if omega2.size else 1.0
    nv = pb.nv
    return StaticEquilibrium(q1, lam, sum(a[1] for a in attempts),
                             float(np.abs(res[:nv]).max() if nv else 0.0),
                             float(np.abs(res[nv:]).max() if pb.m else 0.0), channels,
                             method=method, stable=bool(np.all(omega2 > 1e-9 * scale)),
                             omega2=omega2, attempts=attempts)
