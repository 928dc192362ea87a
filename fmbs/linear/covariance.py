"""Covariance analysis of a StateSpace under stationary random excitation (Dietz et al.,
eq. 6–7): the covariance matrices P(y), P(ẏ), P(ÿ) of its outputs, their RMS values and the
spectral moments λ0, λ2, λ4 (Dietz et al., eq. 12: λ_2j = σ² of the j-th time derivative), by
two independent routes.

Frequency route: P^(k) = ∫₀^∞ ω^(2k) Re Σ_p S_p(ω) h_p(iω) h_p(iω)ᴴ dω, with S_p the
one-sided temporal PSD of process p (per rad/s) and h_p(iω) = Σ_j H_j(iω) g_j e^(−iωτ_j) (iω)^o_j
the response of the outputs to it (H = C (iωI − A)⁻¹ B + D; o_j = 0, 1, 2 for an input, its
".rate" and ".acc"; the delays exact). The integral is adaptive Gauss–Kronrod (7/15 points,
Piessens et al., *QUADPACK*, 1983) on panels that start at the poles' resonances (ω_d ± a few
half-power bandwidths |Re λ|), the spectra's band edges and a log grid, and end with the tail
[ω_hi, ∞) mapped to t = ω_hi/ω ∈ (0, 1]; panels are bisected until the sum of |K15 − G7| is
below ``rtol`` of every variance (the estimate is reported: it bounds the G7 error, the K15
result is far better). An integrand that decays no faster than 1/ω at high frequency, or rises
as 1/ω towards zero, has an infinite integral: ValueError naming the output.

Lyapunov route: each rational spectrum gets its shaping filter and each delay chain its Padé
all-pass cascade (shaping.py), driven by unit white noise w; with the StateSpace they form
ẋ_a = A_a x_a + B_a w, y = C_a x_a + D_a w, and ẏ = C_a A_a x_a + C_a B_a w (needs D_a = 0),
ÿ likewise; P_a solves A_a P_a + P_a A_aᵀ + B_a B_aᵀ = 0 and P^(k) = C_k P_a C_kᵀ. A_a is block
triangular (the generators drive the StateSpace, each process its own generator), so P_a is
solved by blocks: one Lyapunov equation per generator, one Sylvester equation per generator
and one Lyapunov equation of the StateSpace, all Bartels–Stewart on one real Schur form of
A (LAPACK dtrsyl; 3.5× fewer operations than the full equation at 150 + 226 states).
A white part of an output or of a derivative (D ≠ 0) has an infinite variance: ValueError
naming the output. A shaping filter with a pole at zero frequency (ISO 8608 waviness 2, FRA
level: an integrator) is split off by a sorted real Schur form and a
Sylvester equation (Golub & Van Loan, *Matrix Computations*, 4th ed., §7.6.3); the outputs must
not see it (a constant offset of the road), else their variance is infinite (ValueError).

The StateSpace itself must be asymptotically stable, else ValueError naming the poles and the
states that dominate their modes.
"""

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .excitation import Excitation
from .shaping import pade, pade_order, shaping_filter
from .spectra import NotRationalError
from .statespace import StateSpace

#: a pole with Re λ >= −STABILITY_TOL max(|λ|, 1) counts as unstable (or marginal)
STABILITY_TOL = 1e-9
#: default relative accuracy of the frequency route and phase tolerance of the Padé delays
RTOL = 1e-6
PADE_TOL = 1e-3
#: Gauss–Kronrod 7/15 nodes on [−1, 1] and weights (Piessens et al., QUADPACK, qk15)
_XGK = np.array([0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                 0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                 0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                 0.207784955007898467600689403773245, 0.0])
_WGK = np.array([0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                 0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                 0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                 0.204432940075298892414161999234649, 0.209482141084727828012999174891714])
_WG = np.array([0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                0.381830050505118944950369775488975, 0.417959183673469387755102040816327])
GK_NODES = np.concatenate([-_XGK[:-1], _XGK[::-1]])
GK_WEIGHTS = np.concatenate([_WGK[:-1], _WGK[::-1]])
G_WEIGHTS = np.zeros(15)
G_WEIGHTS[[1, 3, 5, 7, 9, 11, 13]] = np.concatenate([_WG[:-1], _WG[::-1]])
#: initial log grid of the frequency route [points per decade] and its reach beyond the poles
PER_DECADE = 8
REACH = 100.0
MAX_ROUNDS = 40
DERIVATIVE = ("", "first time derivative", "second time derivative")


@dataclass
class Covariance:
    """Result of ``covariance``: ``P[k]`` the covariance matrix (outputs × outputs) of the k-th
    time derivative of the outputs (k = 0..order), SI units of ``units`` (per s^k)."""

    outputs: list
    units: list
    P: np.ndarray
    method: str
    info: dict
    _psd: object = field(repr=False, default=None)

    @property
    def rms(self):
        """RMS values [units] of the outputs."""
        return np.sqrt(np.diag(self.P[0]))

    def moments(self, output):
        """(λ0, λ2, λ4, ...) of ``output``: the variances of it and its derivatives (Dietz
        et al., eq. 12; angular convention λ_n = ∫ ω^n S dω)."""
        k = self._index(output)
        return tuple(float(self.P[j, k, k]) for j in range(self.P.shape[0]))

    def _index(self, output):
        if output not in self.outputs:
            raise KeyError(f"covariance: no output '{output}' (outputs: {self.outputs}).")
        return self.outputs.index(output)

    def output_psd(self, omega):
        """One-sided output PSD matrices S_yy(ω) [units²/(rad/s)], complex Hermitian
        (n_ω, outputs, outputs), at circular frequencies ``omega`` [rad/s] (exact: H S Hᴴ)."""
        return self._psd(np.atleast_1d(np.asarray(omega, float)))

    def spectral_handover(self, output, f=None):
        """Plain arrays for ``fatigue.spectral``: ``m0, m2, m4`` in its Hz convention
        (m_n = λ_n/(2π)^n, from the covariances: narrow band, Kowalewski) and, with ``f`` [Hz]
        (an increasing grid), ``f`` and the one-sided PSD ``S`` [unit²/Hz] of ``output``
        there (S(f) = 2π S_ω(2πf): Dirlik, Tovo–Benasciutti)."""
        k = self._index(output)
        lam = self.moments(output)
        out = {f"m{2 * j}": lam[j] / (2.0 * np.pi) ** (2 * j) for j in range(len(lam))}
        if f is not None:
            f = np.asarray(f, float)
            if f.ndim != 1 or f.size < 2 or f[0] < 0.0 or np.any(np.diff(f) <= 0.0):
                raise ValueError("spectral_handover: `f` [Hz] must be 1-D, >= 0 and strictly "
                                 "increasing.")
            out["f"] = f
            out["S"] = 2.0 * np.pi * self.output_psd(2.0 * np.pi * f)[:, k, k].real
        return out


def covariance(ss, excitation, method="lyapunov", *, order=2, outputs=None, rtol=RTOL,
               pade_tol=PADE_TOL, delay_bandwidth=None):
    """Covariances of the outputs of ``ss`` (a StateSpace) and of their first ``order`` time
    derivatives under ``excitation`` (excitation.Excitation), by ``method`` "lyapunov" or
    "frequency" (module docstring); ``outputs`` selects outputs (all when None).

    ``rtol``: relative accuracy of the frequency route. ``pade_tol``: largest
    |P_N(iω) − e^(−iωτ)| of each Padé delay up to ``delay_bandwidth`` [rad/s] (default: the
    excitation's ``bandwidth``, else the largest |λ| of the poles of ``ss``); the orders chosen
    are in ``info["pade_orders"]``."""
    if not isinstance(ss, StateSpace):
        raise TypeError(f"covariance: `ss` must be a StateSpace, got {type(ss).__name__}.")
    if not isinstance(excitation, Excitation):
        raise TypeError(f"covariance: `excitation` must be an Excitation (excitation.py), got "
                        f"{type(excitation).__name__}.")
    if order not in (0, 1, 2):
        raise ValueError(f"covariance: `order` must be 0, 1 or 2, got {order!r}.")
    if outputs is not None:
        ss = ss.select(outputs=outputs)
    # inputs whose B and D columns are zero do not enter (a road rate without tyre damping)
    bound = [(p, [r for r in rows if np.any(ss.B[:, r[0]]) or np.any(ss.D[:, r[0]])])
             for p, rows in excitation.bind(ss)]
    poles = check_stable(ss)
    psd = _psd_function(ss, bound, excitation.speed)
    if method == "frequency":
        P, info = _frequency(ss, bound, excitation.speed, order, rtol, poles, psd)
    elif method == "lyapunov":
        if delay_bandwidth is None:
            delay_bandwidth = excitation.bandwidth
        if delay_bandwidth is None:
            delay_bandwidth = float(np.abs(poles).max(initial=0.0))
        P, info = _lyapunov(ss, bound, excitation.speed, order, pade_tol, delay_bandwidth)
    else:
        raise ValueError(f"covariance: `method` must be 'lyapunov' or 'frequency', got "
                         f"{method!r}.")
    return Covariance(list(ss.outputs), list(ss.output_units), P, method, info, psd)


def check_stable(ss):
    """The poles of ``ss``; ValueError naming the unstable or marginal ones, with the three
    states that dominate each mode, if any."""
    lam, V = np.linalg.eig(ss.A)
    bad = np.flatnonzero(lam.real >= -STABILITY_TOL * np.maximum(np.abs(lam), 1.0))
    if bad.size:
        lines = []
        for k in bad[np.argsort(-lam[bad].real)][:6]:
            if lam[k].imag < 0.0:
                continue
            v = np.abs(V[:, k])
            top = np.argsort(-v)[:3]
            lines.append(f"λ = {lam[k]:.4g} ({abs(lam[k].imag) / (2 * np.pi):.3g} Hz), "
                         f"dominated by " + ", ".join(f"{ss.states[i]} ({v[i] / v.max():.2f})"
                                                      for i in top))
        raise ValueError("covariance: the state space is not asymptotically stable (a "
                         "stationary response does not exist); unstable or marginal poles: "
                         + "; ".join(lines) + ".")
    return lam


# --------------------------------------------------------------------------- frequency route

def _modal(ss):
    """H(iω) evaluator of ``ss``: modal (A = V Λ V⁻¹) when V is well conditioned, else solves."""
    lam, V = np.linalg.eig(ss.A)
    if np.linalg.cond(V) < 1e8:
        CV = ss.C @ V
        WB = np.linalg.solve(V, ss.B)

        def H(omega):
            r = 1.0 / (1j * omega[:, None] - lam[None, :])
            return np.einsum("pn,wn,nm->wpm", CV, r, WB, optimize=True) + ss.D
        return H
    return ss.transfer


def _psd_function(ss, bound, speed):
    """S_yy(ω) = Σ_p S_p(ω) h_p hᴴ_p, one-sided per rad/s (module docstring)."""
    H = []

    def psd(omega):
        if not H:  # built on the first call: the Lyapunov route may never need it
            H.append(_modal(ss))
        Hw = H[0](omega)
        S = np.zeros((omega.size, ss.C.shape[0], ss.C.shape[0]), complex)
        for p, rows in bound:
            h = np.zeros((omega.size, ss.C.shape[0]), complex)
            for j, g, tau, o in rows:
                h += Hw[:, :, j] * (g * np.exp(-1j * omega * tau) * (1j * omega) ** o)[:, None]
            Sp = p.spectrum.temporal(omega, speed)
            S += Sp[:, None, None] * h[:, :, None] * h.conj()[:, None, :]
        return S
    return psd


def _breakpoints(ss, bound, speed, poles):
    """Initial panel edges [rad/s]: resonances ± bandwidths, band edges, a log grid."""
    pts = []
    mags = list(np.abs(poles[poles != 0.0]))
    for p, _ in bound:
        a = p.spectrum.scale(speed)
        edges = p.spectrum.breakpoints() * a
        pts += list(edges[edges > 0.0])
        mags += list(edges[edges > 0.0])
        try:
            _, den = p.spectrum.rational(speed)
            r = np.polynomial.polynomial.polyroots(den) if len(den) > 1 else np.zeros(0)
            mags += list(np.sqrt(np.abs(r[r != 0.0])))
        except NotRationalError:
            pass
    mags = np.array(mags) if mags else np.array([1.0])
    lo, hi = mags.min() / REACH, mags.max() * REACH
    pts += list(np.geomspace(lo, hi, int(PER_DECADE * np.log10(hi / lo)) + 2))
    for lam in poles[poles.imag >= 0.0]:
        sigma = max(-lam.real, 1e-12)
        pts += list(abs(lam.imag) + sigma * np.array([-3.0, -1.0, -0.3, 0.0, 0.3, 1.0, 3.0]))
    pts = np.unique(np.clip(pts, lo, hi))
    return np.concatenate([[0.0], pts]), hi


def _frequency(ss, bound, speed, order, rtol, poles, psd):
    edges, w_hi = _breakpoints(ss, bound, speed, poles)
    _check_ends(ss, psd, edges[1], w_hi, order)
    # panels in u: [0, w_hi] is ω itself, (w_hi, w_hi + 1] maps t = w_hi + 1 − u to ω = w_hi/t
    a = np.concatenate([edges[:-1], [w_hi]])
    b = np.concatenate([edges[1:], [w_hi + 1.0]])
    n_out = ss.C.shape[0]
    done_sum = np.zeros((order + 1, n_out, n_out))
    done_err = np.zeros((order + 1, n_out))
    n_eval = 0
    for _ in range(MAX_ROUNDS):
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        u = mid[:, None] + half[:, None] * GK_NODES[None, :]
        tail = u > w_hi
        t = np.where(tail, w_hi + 1.0 - u, 1.0)
        w = np.where(tail, w_hi / t, u)
        jac = np.where(tail, w_hi / t ** 2, 1.0) * half[:, None]
        S = psd(w.ravel()).real.reshape(w.shape + (n_out, n_out))
        n_eval += w.size
        powers = jac[None] * w[None] ** (2 * np.arange(order + 1))[:, None, None]
        K = np.einsum("kpq,pqij->kpij", powers * GK_WEIGHTS, S, optimize=True)
        G = np.einsum("kpq,pqij->kpij", powers * G_WEIGHTS, S, optimize=True)
        err = np.abs(np.diagonal(K - G, axis1=2, axis2=3))  # (order+1, panels, outputs)
        var = np.abs(np.diagonal(done_sum + K.sum(axis=1), axis1=1, axis2=2))
        target = rtol * var + 1e-14 * var.max(axis=1, keepdims=True)  # (order+1, outputs)
        if np.all(done_err + err.sum(axis=1) <= target):
            done_sum, done_err = done_sum + K.sum(axis=1), done_err + err.sum(axis=1)
            break
        # keep the panels whose share of the remaining error budget is small, bisect the others
        budget = np.maximum(target - done_err, 0.5 * target)
        score = (err / budget[:, None, :]).max(axis=(0, 2))
        split = score * a.size > 0.5
        keep = ~split
        done_sum = done_sum + K[:, keep].sum(axis=1)
        done_err = done_err + err[:, keep].sum(axis=1)
        a, b = a[split], b[split]
        m = 0.5 * (a + b)
        a, b = np.concatenate([a, m]), np.concatenate([m, b])
    else:
        raise ValueError(f"covariance (frequency): the quadrature did not reach rtol = {rtol:g} "
                         f"in {MAX_ROUNDS} rounds ({n_eval} frequencies); raise `rtol`.")
    done_sum = 0.5 * (done_sum + np.swapaxes(done_sum, 1, 2))
    var = np.diagonal(done_sum, axis1=1, axis2=2)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(var > 0.0, done_err / var, 0.0)
    return done_sum, {"n_frequencies": int(n_eval), "omega_hi": float(w_hi),
                      "error_estimate": rel.max(axis=0).tolist()}


#: level of ω S(ω) at the ends of the band, relative to its in-band peak, below which a PSD
#: that does not decay is taken as round-off (_check_ends)
ROUNDOFF_LEVEL = 1e-12


def _check_ends(ss, psd, w_lo, w_hi, order):
    """ValueError if an output's (derivative's) PSD decays no faster than 1/ω at high
    frequency or grows as fast as 1/ω towards zero: its variance is infinite."""
    def level(w0):
        w = w0 * np.geomspace(1.0, 2.0, 9)
        d = np.diagonal(psd(w).real, axis1=1, axis2=2)
        return w, d

    w_band = np.geomspace(w_lo, w_hi, 400)
    d_band = np.diagonal(psd(w_band).real, axis1=1, axis2=2)
    for label, w1, w2 in (("high", w_hi * 1e2, w_hi * 1e4), ("low", w_lo * 1e-4, w_lo * 1e-6)):
        wa, da = level(w1)
        wb, db = level(w2)
        for k in range(order + 1):
            fa = (da * (wa[:, None] ** (2 * k + 1))).mean(axis=0)  # ω S ω^2k
            fb = (db * (wb[:, None] ** (2 * k + 1))).mean(axis=0)
            peak = (d_band * w_band[:, None] ** (2 * k + 1)).max(axis=0)
            # a level below ROUNDOFF_LEVEL of the output's in-band peak is the round-off of a
            # linearization (a DC gain of 1e-14 relative to a road offset), not a response:
            # its share of the quadrature, which never reaches ω = 0, is of that order too
            bad = (fa > 0.0) & (fb >= 0.5 * fa) & (fb > ROUNDOFF_LEVEL * peak)
            if np.any(bad):
                j = int(np.argmax(bad))
                what = (f"the {DERIVATIVE[k]} of output" if k else "output")
                why = ("decays no faster than 1/ω at high frequency (white noise reaches it: a "
                       "feedthrough of a white or too rough input)" if label == "high" else
                       "grows like 1/ω or faster towards zero frequency (it sees the constant "
                       "offset of an input whose spectrum has a pole at zero frequency)")
                raise ValueError(f"covariance (frequency): the PSD of {what} "
                                 f"'{ss.outputs[j]}' {why}: its variance is infinite"
                                 + (f"; ask for order={k - 1}." if k else "."))


# --------------------------------------------------------------------------- Lyapunov route

@dataclass
class _Generator:
    """Shaping filters and Padé chains: ξ̇ = F ξ + G w, signals c ξ + d w."""

    F: list = field(default_factory=list)
    G: list = field(default_factory=list)
    n: int = 0


def _block(gen, filt, n_w, drive_c, drive_d):
    """Add ``filt`` driven by the signal (drive_c, drive_d) to ``gen``; its output signal."""
    k = filt.order
    i0 = gen.n
    gen.F.append((i0, filt.A, np.outer(filt.B, drive_c)))
    gen.G.append((i0, np.outer(filt.B, drive_d)))
    gen.n += k
    c = np.zeros(gen.n)
    c[:drive_c.size] = filt.D * drive_c
    c[i0:i0 + k] += filt.C
    return c, filt.D * drive_d


def _assemble(gen, n_w):
    F = np.zeros((gen.n, gen.n))
    G = np.zeros((gen.n, n_w))
    for i0, A, coupling in gen.F:
        k = A.shape[0]
        F[i0:i0 + k, i0:i0 + k] = A
        F[i0:i0 + k, :coupling.shape[1]] += coupling
    for i0, Gb in gen.G:
        G[i0:i0 + Gb.shape[0]] += Gb
    return F, G


def _pad(c, n):
    out = np.zeros(n)
    out[:c.size] = c
    return out


def _lyapunov(ss, bound, speed, order, pade_tol, bandwidth):
    n_w = len(bound)
    gen = _Generator()
    signals = []  # per process: {delay: (c, d)}
    ranges = []  # per process: its generator states
    pade_orders = {}
    marginal = False  # a shaping filter with a pole at zero frequency (the Padé cascades are
    for w_index, (p, rows) in enumerate(bound):  # stable)
        try:
            num, den = p.spectrum.rational(speed)
        except NotRationalError as exc:
            raise NotRationalError(f"covariance (lyapunov), process '{p.name}': {exc}") from None
        e = np.zeros(n_w)
        e[w_index] = 1.0
        shaping = shaping_filter(num, den)
        marginal = marginal or _has_marginal(shaping.A)
        start = gen.n
        sig = {0.0: _block(gen, shaping, n_w, np.zeros(0), e)}
        taus = sorted({tau for _, _, tau, _ in rows if tau > 0.0})
        last = 0.0
        for tau in taus:
            step = tau - last
            N = pade_order(step, bandwidth, pade_tol / max(len(taus), 1))
            pade_orders[f"{p.name}: {last:.6g} → {tau:.6g} s"] = N
            sig[tau] = _block(gen, pade(step, N), n_w, *sig[last])
            last = tau
        signals.append(sig)
        ranges.append((start, gen.n))
    F, G = _assemble(gen, n_w)
    m = ss.B.shape[1]
    Cu, Du = np.zeros((m, gen.n)), np.zeros((m, n_w))
    for (p, rows), sig in zip(bound, signals):
        for j, g, tau, o in rows:
            c, d = _pad(sig[tau][0], gen.n), sig[tau][1]
            for k in range(o):
                if np.any(d != 0.0):
                    raise ValueError(f"covariance (lyapunov): input '{ss.inputs[j]}' would be "
                                     f"a derivative of white noise: the spectrum of process "
                                     f"'{p.name}' falls off too slowly for it (its shaping "
                                     f"filter has too low a relative degree); an input that "
                                     f"should not enter needs zero B and D columns "
                                     f"(StateSpace.select).")
                c, d = c @ F, c @ G
            Cu[j] += g * c
            Du[j] += g * d
    n = ss.n_states
    Aa = np.block([[ss.A, ss.B @ Cu], [np.zeros((gen.n, n)), F]])
    Ba = np.vstack([ss.B @ Du, G])
    Cs, Ds = [np.hstack([ss.C, ss.D @ Cu])], [ss.D @ Du]
    for _ in range(order):
        Cs.append(Cs[-1] @ Aa)
        Ds.append(Cs[-2] @ Ba)
    scale = max(np.abs(Ba).max(initial=0.0), 1e-300)
    for k, (C, D) in enumerate(zip(Cs, Ds)):
        norm = np.abs(C).max(axis=1) * scale
        white = np.abs(D).max(axis=1) > 1e-12 * np.maximum(norm, 1e-300)
        if np.any(white):
            j = int(np.argmax(white))
            what = f"the {DERIVATIVE[k]} of output" if k else "output"
            raise ValueError(f"covariance (lyapunov): {what} '{ss.outputs[j]}' has a white-noise "
                             f"part (a direct feedthrough of white noise from process "
                             f"'{bound[int(np.argmax(np.abs(D[j])))][0].name}'): its variance "
                             f"is infinite" + (f"; ask for order={k - 1}." if k else "."))
    Cy = np.vstack(Cs)
    if marginal:
        Cy, Aa, Ba = _split_marginal(Aa, Ba, Cy, ss, order)
        Pa = scipy.linalg.solve_continuous_lyapunov(Aa, -Ba @ Ba.T)
    else:
        Pa = _block_lyapunov(ss.A, ss.B @ Cu, F, ss.B @ Du, G, ranges)
    Py = Cy @ Pa @ Cy.T
    p = ss.C.shape[0]
    P = np.array([Py[k * p:(k + 1) * p, k * p:(k + 1) * p] for k in range(order + 1)])
    return P, {"n_augmented": int(n + gen.n), "pade_orders": pade_orders,
               "delay_bandwidth": float(bandwidth), "integrators_split": bool(marginal)}


def _schur(A):
    return scipy.linalg.schur(A, output="real")


def _sylvester(SA, SF, C):
    """X of A X + X Fᵀ = C from the real Schur forms SA = (T_A, U_A), SF = (T_F, U_F) of A and F
    (Bartels–Stewart: LAPACK dtrsyl on the quasi-triangular factors)."""
    (TA, UA), (TF, UF) = SA, SF
    Y, scale, info = scipy.linalg.lapack.dtrsyl(TA, TF, UA.T @ C @ UF, tranb="T")
    if info < 0:
        raise ValueError(f"covariance (lyapunov): dtrsyl failed (info {info}).")
    return UA @ (Y / scale) @ UF.T


def _block_lyapunov(A, E, F, Bx, G, ranges):
    """P_a of A_a P_a + P_a A_aᵀ + B_a B_aᵀ = 0 for A_a = [[A, E], [0, F]], B_a = [Bx; G] with
    F block diagonal over the independent processes (``ranges``; process p driven by noise p
    only): P22 block diagonal, then P12 and P11 by Sylvester and Lyapunov equations with one
    Schur form of A (the blocks of the triangular equation, Golub & Van Loan §7.6.3)."""
    n, ng = A.shape[0], F.shape[0]
    SA = _schur(A)
    P22 = np.zeros((ng, ng))
    P12 = np.zeros((n, ng))
    for p, (i, j) in enumerate(ranges):
        if i == j:  # white noise: no generator states
            continue
        Fp, Gp = F[i:j, i:j], G[i:j, p]
        SF = _schur(Fp)
        P22[i:j, i:j] = _sylvester(SF, SF, -np.outer(Gp, Gp))
        P12[:, i:j] = _sylvester(SA, SF, -(E[:, i:j] @ P22[i:j, i:j] + np.outer(Bx[:, p], Gp)))
    R = E @ P12.T
    P11 = _sylvester(SA, SA, -(R + R.T + Bx @ Bx.T))
    return np.block([[0.5 * (P11 + P11.T), P12], [P12.T, 0.5 * (P22 + P22.T)]])


def _has_marginal(F):
    if F.size == 0:
        return False
    lam = np.linalg.eigvals(F)
    return bool(np.any(lam.real >= -STABILITY_TOL * np.maximum(np.abs(lam), 1.0)))


def _split_marginal(Aa, Ba, Cy, ss, order):
    """Block-diagonalize Aa into its stable and marginal parts (sorted real Schur form, then
    the Sylvester equation T11 X − X T22 = −T12); ValueError if an output sees the marginal
    part. Returns the stable part's (C, A, B)."""
    scale = max(np.abs(Aa).max(), 1.0)

    def stable(re, im):
        return re < -STABILITY_TOL * max(np.hypot(re, im), 1.0) * min(scale, 1.0)

    T, U, k = scipy.linalg.schur(Aa, output="real", sort=stable)
    X = scipy.linalg.solve_sylvester(T[:k, :k], -T[k:, k:], -T[:k, k:])
    Bt = U.T @ Ba
    Bs = Bt[:k] - X @ Bt[k:]
    Ct = Cy @ U
    Cs = Ct[:, :k]
    Cm = Cs @ X + Ct[:, k:]
    seen = np.abs(Cm).max(axis=1) > 1e-7 * np.maximum(np.abs(Cy).max(axis=1), 1e-300)
    if np.any(seen):
        j = int(np.argmax(seen))
        p = ss.C.shape[0]
        name, deriv = ss.outputs[j % p], j // p
        what = f"the {DERIVATIVE[deriv]} of output" if deriv else "output"
        raise ValueError(f"covariance (lyapunov): {what} '{name}' sees the integrator of a "
                         f"spectrum with a pole at zero frequency (ISO 8608 waviness 2, FRA "
                         f"level: a random walk of infinite variance), i.e. it responds to a "
                         f"constant offset of that input: its variance is infinite.")
    return Cs, T[:k, :k], Bs

