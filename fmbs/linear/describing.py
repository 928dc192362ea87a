"""Describing functions: the equivalent linear tangents of a nonlinear force law at an amplitude
(harmonic balance for a sinusoidal input, statistical linearization for a Gaussian one; issue 14
§3, Dietz et al. §4).

Gelb & Vander Velde, *Multiple-Input Describing Functions and Nonlinear System Design* (1968):
the sinusoidal-input describing function is the first Fourier coefficient of the output over
the input amplitude (their §2.3), with a bias (their §6.1, the dual-input describing function);
the Gaussian-input one the gain minimising the mean square error, E[w ξ]/σ (their §7.2,
App. E), which for a Gaussian input is E[∂w/∂x] (Stein's lemma).

Two parts:

- **closed forms** of the elements' laws (references for the tests and for users): the stop
  with a clearance (one- and two-sided, with a bias), saturation, the bilinear damper
  (forces/bilinear_damper.py), Coulomb friction ideal and regularised (the tanh law of
  forces/friction.py), ideal Stribeck friction, the cubic spring;
- **the generic describing function of any force family from its own law kernel**
  (``equivalent_tangents``), which the linearizer uses, so that it has no case per element;
  ``law_coordinate_names`` and ``amplitude_arrays`` turn a user's amplitudes per element and
  coordinate into its arrays.
"""

import numpy as np
from scipy.special import dawsn, erf, erfc, erfcx, polygamma

from ..checks import real
from ..forces.bilinear_damper import describing_function as bilinear_sine

KINDS = ("sine", "gauss")
#: the quadrature's target: the sum of the panels' error estimates (``_adaptive``) at most
#: RTOL of the describing function's scale; the error stays below 0.5 RTOL for 100 random
#: biased dead zones (tests/linear/test_describing.py; measured 0.19 and 0.24 RTOL)
RTOL = 1e-8
#: the smallest scale of the relative test, as a fraction of the largest secant slope
#: |w(x̄ + a s) − w(x̄)| / (a |s|) at s = ±½, ±1 (sine) or ±1, ±2, ±4, ±8 (gauss): a describing
#: function far below the law's slopes (a stop barely touched) is converged to RTOL ×
#: SECANT_FLOOR of them
SECANT_FLOOR = 1e-3
#: the Gaussian quadrature covers |ξ| ≤ GAUSS_RANGE: the weight beyond is φ(8)·8 ≈ 4e-14
GAUSS_RANGE = 8.0
#: first panels of the adaptive quadrature, an odd number so that the point itself (ξ = 0,
#: φ = π/2, where a law is often kinked: friction at rest) is a panel's centre, not its edge
FIRST_PANELS = {"sine": 5, "gauss": 9}
#: a panel is split at this fraction, irrational so that no edge falls on the point itself
#: (a feature at an edge, narrower than the distance to the first node, would not be seen)
SPLIT = 0.5 - np.sqrt(2.0) / 20.0
#: most law calls of one coordinate's quadrature
MAX_NODES = 200_000
#: Gauss–Kronrod 7/15 points on [−1, 1] (Piessens et al., QUADPACK qk15): the Kronrod nodes
#: x_K and weights, and the weights of the 7-point Gauss rule on the odd-indexed nodes
_XK = np.array([0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                0.207784955007898467600689403773245, 0.0])
_WK = np.array([0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                0.204432940075298892414161999234649, 0.209482141084727828012999174891714])
_WG = np.array([0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                0.381830050505118944950369775488975, 0.417959183673469387755102040816327])
KRONROD_NODES = np.concatenate([-_XK[:-1], _XK[::-1]])
KRONROD_WEIGHTS = np.concatenate([_WK[:-1], _WK[::-1]])
GAUSS_WEIGHTS = np.zeros(15)
GAUSS_WEIGHTS[1::2] = np.concatenate([_WG, _WG[-2::-1]])


def _interpolatory_weights(x):
    """Weights of the interpolatory rule on the nodes x ⊂ [−1, 1]: ∫ P_n = 2 δ_n0 for the
    Legendre polynomials P_0 … P_(m−1) (well conditioned, unlike the monomials)."""
    V = np.array([np.polynomial.legendre.legval(x, row) for row in np.eye(x.size)])
    return np.linalg.solve(V, np.eye(x.size)[0] * 2.0)


#: the interpolatory rule (degree 9) on the panel's ends and the 8 Kronrod nodes that are not
#: Gauss nodes: the weight of each end and those of the 15 nodes; it sees a feature between a
#: panel's end and its outermost node, which every Gauss–Kronrod node misses
_w = _interpolatory_weights(np.concatenate([[-1.0], KRONROD_NODES[0::2], [1.0]]))
END_WEIGHT = _w[0]
LOBATTO_WEIGHTS = np.zeros(15)
LOBATTO_WEIGHTS[0::2] = _w[1:-1]


# ----------------------------------------------------------------------------- closed forms
def _positive(where, label, value):
    return real(where, label, value, positive=True)


def _ramp_sine(beta):
    """N/k of the ramp k·max(x − d, 0) at x = x̄ + A sin θ, β = (d − x̄)/A (clipped to ±1):
    (1/π)[π/2 − asin β − β √(1 − β²)] (Gelb & Vander Velde §6.1, the dual-input describing
    function of a dead zone, by the first Fourier coefficient over θ ∈ [asin β, π − asin β])."""
    beta = np.clip(beta, -1.0, 1.0)
    return (0.5 * np.pi - np.arcsin(beta) - beta * np.sqrt(1.0 - beta * beta)) / np.pi


def stop_sine(stiffness, clearance, amplitude, mean=0.0, two_sided=True):
    """Describing function [N/m] of a stop with the clearance d [m] and the stiffness k
    (bump_stop.py: k·(u − d) beyond d, and k·(u + d) below −d when two-sided) for
    u = ū + A sin θ: k [r((d − ū)/A) + r((d + ū)/A)], r = ``_ramp_sine``. At ū = 0 and two-sided:
    N/k = 1 − (2/π)(asin(d/A) + (d/A)√(1 − (d/A)²)) for A > d, else 0."""
    where = "stop_sine"
    k = real(where, "stiffness", stiffness, nonnegative=True)
    d = real(where, "clearance", clearance, nonnegative=True)
    A = _positive(where, "amplitude", amplitude)
    m = real(where, "mean", mean)
    N = k * _ramp_sine((d - m) / A)
    if two_sided:
        N += k * _ramp_sine((d + m) / A)
    return float(N)


def stop_gauss(stiffness, clearance, sigma, mean=0.0, two_sided=True):
    """Gaussian-input describing function [N/m] of the stop of ``stop_sine`` for u = ū + σ ξ:
    E[∂F/∂u] = k P(u > d) (+ k P(u < −d)) = (k/2)[erfc((d − ū)/(√2 σ)) + erfc((d + ū)/(√2 σ))];
    at ū = 0, two-sided: k erfc(d/(√2 σ)) (Gelb & Vander Velde App. E, the dead zone)."""
    where = "stop_gauss"
    k = real(where, "stiffness", stiffness, nonnegative=True)
    d = real(where, "clearance", clearance, nonnegative=True)
    s = _positive(where, "sigma", sigma)
    m = real(where, "mean", mean)
    K = 0.5 * k * erfc((d - m) / (np.sqrt(2.0) * s))
    if two_sided:
        K += 0.5 * k * erfc((d + m) / (np.sqrt(2.0) * s))
    return float(K)


def bilinear_gauss(c_low, c_high, knee, sigma):
    """Gaussian-input describing function of the bilinear law of ``bilinear_sine`` (slope c_low
    up to the knee, c_high beyond) for a rate of RMS σ: E[slope] = c_high + (c_low − c_high)
    erf(knee/(√2 σ))."""
    where = "bilinear_gauss"
    c_low, c_high, knee = (real(where, k, v, nonnegative=True) for k, v in (
        ("c_low", c_low), ("c_high", c_high), ("knee", knee)))
    s = _positive(where, "sigma", sigma)
    return float(c_high + (c_low - c_high) * erf(knee / (np.sqrt(2.0) * s)))


def saturation_sine(stiffness, limit, amplitude):
    """Describing function [N/m] of the saturation k·x limited to ±k·x_s (x_s = ``limit``):
    k (2/π)(asin ρ + ρ √(1 − ρ²)), ρ = x_s/A, and k for A ≤ x_s (Gelb & Vander Velde §2.3, the
    saturation function); the bilinear law with c_high = 0."""
    return bilinear_sine(stiffness, 0.0, limit, amplitude)


def saturation_gauss(stiffness, limit, sigma):
    """Gaussian-input describing function of the saturation: k erf(x_s/(√2 σ))."""
    return bilinear_gauss(stiffness, 0.0, limit, sigma)


def coulomb_sine(force, rate_amplitude):
    """Equivalent viscous damping [N s/m] of the ideal Coulomb force F0 sgn(v) for
    v = b cos θ (b = A ω: the displacement amplitude A at the frequency ω): 4 F0/(π b)."""
    F0 = real("coulomb_sine", "force", force, nonnegative=True)
    return 4.0 * F0 / (np.pi * _positive("coulomb_sine", "rate_amplitude", rate_amplitude))


def coulomb_gauss(force, sigma):
    """Gaussian-input equivalent damping of F0 sgn(v), v of RMS σ_v: √(2/π) F0/σ_v."""
    F0 = real("coulomb_gauss", "force", force, nonnegative=True)
    return np.sqrt(2.0 / np.pi) * F0 / _positive("coulomb_gauss", "sigma", sigma)


def _tanh_terms(where, scale):
    """The poles a_k = (2k − 1)π of tanh's partial fractions, tanh z = Σ 8z/(a_k² + 4z²)
    (DLMF §4.36), summed directly up to K = 50·scale + 100 (the rest: ``_tail``)."""
    if scale > 1e6:
        raise ValueError(f"{where}: the amplitude over the regularising speed must be ≤ 1e6 "
                         f"(the ideal Coulomb form is then exact to 1e-12), got {scale:.3g}.")
    K = int(50 * scale) + 100
    return K, (2.0 * np.arange(1, K + 1) - 1.0) * np.pi


def _tail(K, p):
    """Σ_{k>K} a_k^(−2p) = (2π)^(−2p) ψ^(2p−1)(K + ½)/(2p − 1)! (the polygamma function)."""
    fact = {1: 1.0, 2: 6.0, 3: 120.0}[p]
    return (2.0 * np.pi) ** (-2 * p) * polygamma(2 * p - 1, K + 0.5) / fact


def regularised_coulomb_sine(force, v_transition, rate_amplitude):
    """Equivalent viscous damping [N s/m] of F0 tanh(v/v_t) (the 'coulomb' law of
    forces/friction.py) for v = b cos θ, from tanh's partial fractions integrated term by term
    (∫ cos²θ/(a² + c² cos²θ) dθ = (2π/c²)(1 − a/√(a² + c²))):
    c_eq = (4 F0/(b β)) Σ_k [1 − a_k/√(a_k² + 4β²)], β = b/v_t; → 4 F0/(π b) for β → ∞ and
    F0/v_t for β → 0. The terms beyond K: their series in x = 4β²/a_k² to x³ (error < 1e-15)."""
    where = "regularised_coulomb_sine"
    F0 = real(where, "force", force, nonnegative=True)
    v_t = _positive(where, "v_transition", v_transition)
    b = _positive(where, "rate_amplitude", rate_amplitude)
    beta = b / v_t
    K, a = _tanh_terms(where, beta)
    x = 4.0 * beta * beta / (a * a)
    r = np.sqrt(1.0 + x)
    total = np.sum(x / (r * (r + 1.0)))  # 1 − 1/√(1 + x) without cancellation
    total += (0.5 * 4 * beta ** 2 * _tail(K, 1) - 3 / 8 * 16 * beta ** 4 * _tail(K, 2)
              + 5 / 16 * 64 * beta ** 6 * _tail(K, 3))
    return float(4.0 * F0 / (b * beta) * total)


def _erfcx_defect(z):
    """1 − √π z erfcx(z) (z > 0): directly up to z = 10 (cancellation: ε 2z² ≤ 5e-14), beyond
    by its asymptotic series Σ_{n≥1} (−1)^(n+1) (2n − 1)!!/(2z²)^n to 12 terms (the next one
    is 2e-15 of the first at z = 10)."""
    out = np.empty_like(z)
    near = z <= 10.0
    out[near] = 1.0 - np.sqrt(np.pi) * z[near] * erfcx(z[near])
    u = 1.0 / (2.0 * z[~near] ** 2)
    term, total = np.ones_like(u), np.zeros_like(u)
    for n in range(1, 13):
        term = term * (-(2 * n - 1) * u) if n > 1 else u.copy()
        total += term
    out[~near] = total
    return out


def regularised_coulomb_gauss(force, v_transition, sigma):
    """Gaussian-input equivalent damping of F0 tanh(v/v_t), v of RMS σ_v, term by term as
    ``regularised_coulomb_sine`` with E[1/(a² + c² ξ²)] = √(π/2) erfcx(a/(√2 c))/(a c):
    c_eq = (F0/σ_v) Σ_k (2/s)[1 − √π z_k erfcx(z_k)], s = σ_v/v_t, z_k = a_k/(2√2 s);
    → √(2/π) F0/σ_v for s → ∞ and F0/v_t for s → 0. The terms beyond K: their asymptotic
    series 1/(2z²) − 3/(4z⁴) + 15/(8z⁶)."""
    where = "regularised_coulomb_gauss"
    F0 = real(where, "force", force, nonnegative=True)
    v_t = _positive(where, "v_transition", v_transition)
    sig = _positive(where, "sigma", sigma)
    s = sig / v_t
    K, a = _tanh_terms(where, s)
    z = a / (2.0 * np.sqrt(2.0) * s)
    total = np.sum(_erfcx_defect(z))
    total += 4 * s ** 2 * _tail(K, 1) - 48 * s ** 4 * _tail(K, 2) + 960 * s ** 6 * _tail(K, 3)
    return float(F0 / sig * 2.0 / s * total)


def stribeck_sine(normal_force, mu_d, mu_s, v_stribeck, rate_amplitude, viscous=0.0):
    """Equivalent viscous damping of the ideal (unregularised) Stribeck law N [μ_d + (μ_s − μ_d)
    exp(−(v/v_s)²)] sgn(v) + c_v v for v = b cos θ: (4N/(π b)) [μ_d + (μ_s − μ_d) D(β)/β] + c_v,
    β = b/v_s, D Dawson's integral (∫₀^(π/2) exp(−β² cos²θ) cos θ dθ = D(β)/β). The
    regularised law (tanh(v/v_t) on top) has no closed form; it differs by O((v_t/b)²)."""
    where = "stribeck_sine"
    N = real(where, "normal_force", normal_force, nonnegative=True)
    mu_d, mu_s, c_v = (real(where, k, v, nonnegative=True) for k, v in (
        ("mu_d", mu_d), ("mu_s", mu_s), ("viscous", viscous)))
    b = _positive(where, "rate_amplitude", rate_amplitude)
    beta = b / _positive(where, "v_stribeck", v_stribeck)
    return float(4.0 * N / (np.pi * b) * (mu_d + (mu_s - mu_d) * dawsn(beta) / beta) + c_v)


def stribeck_gauss(normal_force, mu_d, mu_s, v_stribeck, sigma, viscous=0.0):
    """Gaussian-input equivalent damping of the ideal Stribeck law of ``stribeck_sine``, v of
    RMS σ_v: √(2/π)(N/σ_v)[μ_d + (μ_s − μ_d) v_s²/(v_s² + 2σ_v²)] + c_v (E|v| exp(−v²/v_s²)
    = σ_v √(2/π) v_s²/(v_s² + 2σ_v²))."""
    where = "stribeck_gauss"
    N = real(where, "normal_force", normal_force, nonnegative=True)
    mu_d, mu_s, c_v = (real(where, k, v, nonnegative=True) for k, v in (
        ("mu_d", mu_d), ("mu_s", mu_s), ("viscous", viscous)))
    s = _positive(where, "sigma", sigma)
    v_s = _positive(where, "v_stribeck", v_stribeck)
    return float(np.sqrt(2.0 / np.pi) * N / s
                 * (mu_d + (mu_s - mu_d) * v_s ** 2 / (v_s ** 2 + 2.0 * s ** 2)) + c_v)


def cubic_sine(k1, k3, amplitude):
    """Describing function of the cubic spring k1 x + k3 x³: k1 + ¾ k3 A²."""
    A = _positive("cubic_sine", "amplitude", amplitude)
    return real("cubic_sine", "k1", k1) + 0.75 * real("cubic_sine", "k3", k3) * A * A


def cubic_gauss(k1, k3, sigma):
    """Gaussian-input describing function of k1 x + k3 x³: k1 + 3 k3 σ²."""
    s = _positive("cubic_gauss", "sigma", sigma)
    return real("cubic_gauss", "k1", k1) + 3.0 * real("cubic_gauss", "k3", k3) * s * s


# ----------------------------------------------------------------------------- amplitudes
def _kind(kind):
    if kind not in KINDS:
        raise ValueError(f"describing function: `kind` must be one of {KINDS}, got {kind!r}.")
    return kind


def law_coordinate_names(fam):
    """(names of x, names of ẋ) of a force family's law coordinates (its ``law_names``,
    forces/base.py): x, y, z, rx, ry, rz and vx, vy, vz, wx, wy, wz of bushings and user forces
    (with spin_x, spin_y, spin_z of a rotor for user forces), "l" and "ld" of the
    point-to-point elements, "u" and "ud" of the bump stop."""
    nx, nxd, _ = fam.law_shape
    names_x, names_xd = (tuple(names) for names in fam.law_names)
    if (len(names_x), len(names_xd)) != (nx, nxd):
        raise ValueError(f"{fam.family} family: `law_names` names {len(names_x)} and "
                         f"{len(names_xd)} coordinates; its law_shape has {nx} and {nxd}.")
    return names_x, names_xd


def amplitude_arrays(fam, spec, kind, frequency=None):
    """(amp_x (n, n_x), amp_xd (n, n_xd)) of force family ``fam`` from ``spec`` = {element
    name: amplitude or {coordinate name: amplitude}} (``law_coordinate_names``): a number is the
    amplitude of the element's one position coordinate. For ``kind`` "sine" the amplitude, for
    "gauss" the RMS value [m, rad, m/s, rad/s]. With ``frequency`` [Hz] (sine only) the rate of
    a position coordinate with an amplitude a gets 2π f a unless given. Elements not named: 0
    (their law tangent at the point)."""
    _kind(kind)
    where = f"{fam.family} family"
    if frequency is not None:
        if kind != "sine":
            raise ValueError(f"{where}: `frequency` applies to sinusoidal amplitudes; the RMS "
                             f"of a Gaussian rate is not fixed by that of its coordinate (it "
                             f"is √λ2 of the spectrum): give the rate's RMS.")
        frequency = real(where, "frequency", frequency, positive=True)
    if not isinstance(spec, dict):
        raise TypeError(f"{where}: the amplitudes must be a dict {{element name: amplitude or "
                        f"{{coordinate: amplitude}}}}, got {type(spec).__name__}.")
    names_x, names_xd = law_coordinate_names(fam)
    amp_x, amp_xd = np.zeros((fam.n, len(names_x))), np.zeros((fam.n, len(names_xd)))
    unknown = [name for name in spec if name not in fam.names]
    if unknown:
        raise ValueError(f"{where}: no element {unknown}; its elements are {fam.names}.")
    for name, value in spec.items():
        e = fam.names.index(name)
        label = f"{fam.family} '{name}'"
        if isinstance(value, dict):
            bad = [c for c in value if c not in names_x + names_xd]
            if bad:
                raise ValueError(f"{label}: no law coordinate {bad}; its coordinates are "
                                 f"{list(names_x)} and their rates {list(names_xd)}.")
            given = {c: real(label, f"amplitude of '{c}'", a, nonnegative=True)
                     for c, a in value.items()}
        else:
            if len(names_x) != 1:
                raise ValueError(f"{label}: a single amplitude is that of an element's one "
                                 f"position coordinate; this one has {list(names_x)} (rates "
                                 f"{list(names_xd)}): give {{coordinate: amplitude}}.")
            given = {names_x[0]: real(label, "amplitude", value, nonnegative=True)}
        for c, a in given.items():
            if c in names_x:
                amp_x[e, names_x.index(c)] = a
            else:
                amp_xd[e, names_xd.index(c)] = a
        if frequency is not None:
            for j, c in enumerate(names_x):
                if c in given and names_xd[j] not in given:
                    amp_xd[e, j] = 2.0 * np.pi * frequency * given[c]
    return amp_x, amp_xd


def system_amplitudes(system, spec, kind, frequency=None):
    """``amplitude_arrays`` of every family of ``system`` (a list in the order of
    ``system.families``) from one ``spec`` over all its force elements."""
    if not isinstance(spec, dict):
        raise TypeError(f"system '{system.name}': the amplitudes must be a dict {{element "
                        f"name: amplitude or {{coordinate: amplitude}}}}, got "
                        f"{type(spec).__name__}.")
    known = [name for fam in system.families for name in fam.names]
    unknown = [name for name in spec if name not in known]
    if unknown:
        raise ValueError(f"system '{system.name}': no force element {unknown}; its force "
                         f"elements are {known}.")
    return [amplitude_arrays(fam, {k: v for k, v in spec.items() if k in fam.names}, kind,
                             frequency) for fam in system.families]


# ----------------------------------------------------------------------------- the quadrature
def law_point(system, t, q, v, lam=None):
    """(MarkerStates, [(X, Xd) of every family]) of ``system`` at (t, q, v) with the
    multipliers ``lam`` of its independent rows (default: those of ``System.accelerations``,
    on which reaction-driven laws such as joint friction depend)."""
    s = system
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    if lam is None:
        lam = s.accelerations(t, q, v)[1]
    lam_full = s._lam_full(lam)
    s._kinematics(q, v, t)
    s._evaluate(t, q, v, lam_full)
    st = s.marker_states(t, lam_full)._replace(fvals=s._fvals.copy())
    coords = []
    for fam in s.families:
        nx, nxd, _ = fam.law_shape
        X, Xd = np.zeros((fam.n, nx)), np.zeros((fam.n, nxd))
        fam.coordinates(st, X, Xd)
        coords.append((X, Xd))
    return st, coords


def _law(fam, st, X, Xd):
    """w, ∂w/∂x, ∂w/∂ẋ of every element of ``fam`` at (X, Xd), checked finite."""
    n, (nx, nxd, nw) = fam.n, fam.law_shape
    W, Wx, Wxd = np.zeros((n, nw)), np.zeros((n, nw, nx)), np.zeros((n, nw, nxd))
    try:
        fam.law(st, X, Xd, W, Wx, Wxd)
    except NotImplementedError:
        raise ValueError(f"{fam.family} family, elements {fam.names}: no law kernel, so no "
                         f"describing function; implement its `coordinates` and `law` "
                         f"(forces/base.py: w(x, ẋ) and its tangents), whose quadrature is "
                         f"the describing function.") from None
    bad = ~np.isfinite(W).all(axis=1)
    if bad.any():
        e = int(np.argmax(bad))
        raise ValueError(f"{fam.family} '{fam.names[e]}': the law is not finite at x = "
                         f"{X[e].tolist()}, ẋ = {Xd[e].tolist()} (w = {W[e].tolist()}).")
    return W, Wx, Wxd


def _checked(fam, label, a, shape, nonnegative=False):
    a = np.asarray(a, dtype=float)
    if a.shape != shape:
        raise ValueError(f"{fam.family} family: `{label}` must have the shape {shape}, got "
                         f"{a.shape}.")
    bad = ~np.isfinite(a) | ((a < 0.0) if nonnegative else False)
    if bad.any():
        e, j = np.argwhere(bad)[0]
        need = "finite and ≥ 0" if nonnegative else "finite"
        raise ValueError(f"{fam.family} '{fam.names[e]}': `{label}`[{e}, {j}] = {a[e, j]} "
                         f"must be {need}.")
    return np.ascontiguousarray(a)


def _variable(kind):
    """(domain of the quadrature variable t, s(t), weight(t), factor C): the describing
    function is C/a ∫ w(x̄ + a s(t)) s(t) weight(t) dt.

    sine: (1/(π a)) ∫₀^2π w(x̄ + a sin θ) sin θ dθ = (2/(π a)) ∫₀^π w(x̄ + a cos φ) cos φ dφ (the
    two halves of the cycle pass the same values; the rate's cos θ gives the same integral),
    t = φ; gauss: E[w(x̄ + a ξ) ξ]/a, t = ξ on [−GAUSS_RANGE, GAUSS_RANGE], weight φ(ξ)."""
    if kind == "sine":
        return (0.0, np.pi), np.cos, np.ones_like, 2.0 / np.pi
    return ((-GAUSS_RANGE, GAUSS_RANGE), lambda t: t,
            lambda t: np.exp(-0.5 * t * t) / np.sqrt(2.0 * np.pi), 1.0)


class _NotConverged(Exception):
    """(error estimate over tolerance, elements not converged) of ``_adaptive``."""


def _panel(integrand, lo, hi, ends):
    """(K15, error estimate) of ``integrand`` over [lo, hi] with its values ``ends`` at lo and
    hi: the Gauss–Kronrod 7/15 rule (Piessens et al., QUADPACK qk15) and, per element, the
    largest difference to the 7-point Gauss rule and to ``LOBATTO_WEIGHTS`` with the ends."""
    half = 0.5 * (hi - lo)
    values = integrand(0.5 * (lo + hi) + half * KRONROD_NODES)
    K, G, R = (np.tensordot(w, values, 1)
               for w in (KRONROD_WEIGHTS, GAUSS_WEIGHTS, LOBATTO_WEIGHTS))
    R += END_WEIGHT * (ends[0] + ends[1])
    return half * K, half * np.maximum(np.abs(K - G), np.abs(K - R)).max(axis=-1)


def _adaptive(integrand, t0, t1, first_panels, tolerance, max_nodes):
    """∫ integrand over [t0, t1] (``integrand(t)`` of the nodes t (m,): (m, n, k), n elements
    of k components): adaptive Gauss–Kronrod 7/15 (Piessens et al., QUADPACK) in which every
    panel also holds its two parts (split at SPLIT). A panel gives the sum of its parts, and
    its error estimate per element is the largest of the panel's own (``_panel``: K15 − G7,
    K15 − the rule with the ends), |K15 − Σ K15 of the parts| and the sum of the parts' own:
    a kink can make one of them vanish by chance (K15 − G7 alone underestimates the error at
    2 % of the kink positions tenfold, and misses a kink between the outermost node and the
    end), not all. The panels with the largest errors are split until the sum of the errors
    is at most ``tolerance(estimate)`` (n,) per element. Returns (estimate (n, k), nodes) or
    raises ``_NotConverged`` after ``max_nodes`` nodes."""
    ends = {}
    nodes = 0

    def end(t):
        nonlocal nodes
        if t not in ends:
            ends[t] = integrand(np.array([t]))[0]
            nodes += 1
        return ends[t]

    def record(lo, hi):
        nonlocal nodes
        mid = lo + SPLIT * (hi - lo)
        (K, e), (KL, eL), (KR, eR) = (_panel(integrand, a, b, (end(a), end(b)))
                                      for a, b in ((lo, hi), (lo, mid), (mid, hi)))
        nodes += 3 * KRONROD_NODES.size
        parts = KL + KR
        return lo, mid, hi, parts, np.maximum.reduce([e, np.abs(K - parts).max(axis=-1),
                                                      eL + eR])

    edges = np.linspace(t0, t1, first_panels + 1)
    panels = [record(lo, hi) for lo, hi in zip(edges[:-1], edges[1:])]
    while True:
        estimate = sum(p[3] for p in panels)
        errors = np.array([p[4] for p in panels])  # (panels, elements)
        total, tol = errors.sum(axis=0), tolerance(estimate)
        short = total > tol
        if not short.any():
            return estimate, nodes
        if nodes >= max_nodes:
            raise _NotConverged(float(np.max(total[short] / np.maximum(tol[short], 1e-300))),
                                np.flatnonzero(short))
        split = (errors[:, short] >= errors[:, short].max(axis=0) / 8.0).any(axis=1)
        refined = []
        for p, cut in zip(panels, split):
            refined += [record(p[0], p[1]), record(p[1], p[2])] if cut else [p]
        panels = refined


def _coordinate_quadrature(fam, st, X, Xd, which, j, amp, kind, W0, name, rtol):
    """The describing function of coordinate j of x (``which`` 0) or ẋ (1) of every element,
    its amplitude ``amp`` (n,), the others held at the point: ``_adaptive`` over
    ``_variable``, one law call per node for all elements, to ``rtol`` of each element's scale
    (the largest of its describing function and SECANT_FLOOR × its largest secant slope)."""
    n_el, nw = W0.shape
    on = amp > 0.0
    a = np.where(on, amp, 1.0)
    (t0, t1), s_of, weight_of, C = _variable(kind)
    P = [X.copy(), Xd.copy()]
    base = P[which][:, j].copy()
    Wx_s, Wxd_s = np.empty((n_el, nw, X.shape[1])), np.empty((n_el, nw, Xd.shape[1]))

    def law_at(s):
        P[which][:, j] = base + amp * s
        W = np.zeros((n_el, nw))
        fam.law(st, P[0], P[1], W, Wx_s, Wxd_s)
        if not np.isfinite(W[on]).all():
            e = int(np.flatnonzero(on & ~np.isfinite(W).all(axis=1))[0])
            raise ValueError(f"{fam.family} '{fam.names[e]}': the law is not finite at {name} "
                             f"= {P[which][e, j]:.6g} (its point {base[e]:.6g} + {s:.4g} × "
                             f"amplitude {amp[e]:.4g}).")
        return W

    def integrand(t):
        s, g = s_of(t), weight_of(t)
        values = np.array([law_at(float(sk)) * float(sk * gk) for sk, gk in zip(s, g)])
        return values * (C / a)[None, :, None]

    probes = (0.5, 1.0) if kind == "sine" else (1.0, 2.0, 4.0, 8.0)
    secant = np.max([np.abs(law_at(sg * p) - W0).max(axis=1) / (a * p) for p in probes
                     for sg in (1.0, -1.0)], axis=0)

    def tolerance(estimate):
        scale = np.maximum(np.abs(estimate).max(axis=1), SECANT_FLOOR * secant)
        return np.where(on, rtol * scale, np.inf)

    try:
        return _adaptive(integrand, t0, t1, FIRST_PANELS[kind], tolerance, MAX_NODES)[0]
    except _NotConverged as exc:
        ratio, late = exc.args
        raise ValueError(
            f"{fam.family} {[fam.names[e] for e in late]}: the describing function in "
            f"'{name}' ({kind}) is not converged after {MAX_NODES} law calls (error estimate "
            f"{ratio:.2g} × rtol = {rtol:.2g} of its scale): the law is discontinuous or "
            f"steeper than the quadrature resolves; raise `rtol` or widen the law's "
            f"transition zone.") from None


def equivalent_tangents(fam, st, X, Xd, amp_x, amp_xd, kind, *, rtol=RTOL):
    """(Wx_eq (n, n_w, n_x), Wxd_eq (n, n_w, n_xd)): the describing functions of the law of
    force family ``fam`` (an entry of ``system.families``) at its law coordinates X (n, n_x),
    Xd (n, n_xd) and the marker states ``st``, from its own law kernel (``fam.law``).

    ``kind`` "sine": x_j = x̄_j + a_j sin θ and, separately, ẋ_j = ẋ̄_j + b_j cos θ;
    Wx_eq[:, :, j] = (1/(π a_j)) ∫ w sin θ dθ, Wxd_eq[:, :, j] = (1/(π b_j)) ∫ w cos θ dθ
    (Gelb & Vander Velde §2.3, §6.1 with the bias x̄). "gauss": a_j (b_j) the RMS of an
    independent Gaussian fluctuation, Wx_eq[:, :, j] = E[w(x̄ + a_j ξ e_j) ξ]/a_j
    (= E[∂w/∂x_j], Stein's lemma; Gelb & Vander Velde §7.2). amp_x (n, n_x), amp_xd (n, n_xd):
    the amplitudes a, b ≥ 0 [m, rad, m/s, rad/s] (``amplitude_arrays``); 0 gives the law
    tangent at the point.

    Separable: one coordinate fluctuates at a time, the others stay at the point, so a law
    that couples coordinates (the Coulomb cone of a planar joint, a contact whose normal load
    follows the displacement) gets each coordinate's describing function alone, not the joint
    one of a simultaneous motion, and the phase between x and ẋ of one harmonic is not seen.
    The multipliers (the reactions of a joint friction's normal force) stay at ``st.lam``.
    The mean of w over the fluctuation (a bias, w̄ ≠ w(x̄) for an asymmetric law) is not
    returned. The law must be evaluable over x̄ ± a (sine) and x̄ ± GAUSS_RANGE a (gauss).

    Quadrature (``_adaptive``): adaptive Gauss–Kronrod 7/15 over θ (φ) or ξ, one law call
    per node for all elements of the family, to ``rtol`` of each element's scale. Measured
    (tests/linear/test_describing.py, validation/describing_functions.py): the 12.5 mm dead
    zone at 15–50 mm within 1e-10 of the closed forms with about 1500 (sine) and 2500
    (gauss) law calls per element; the tanh Coulomb law at b = 10–1000 v_t within 1e-9.

    Raises ValueError for an element whose law switches by events (``fam.switched_elements``)
    given a nonzero amplitude, a family without a law kernel, a law that is not finite at a
    node, and a quadrature that does not converge, each naming the element.
    """
    kind = _kind(kind)
    nx, nxd, _ = fam.law_shape
    names_x, names_xd = law_coordinate_names(fam)
    X = _checked(fam, "X", X, (fam.n, nx))
    Xd = _checked(fam, "Xd", Xd, (fam.n, nxd))
    amp_x = _checked(fam, "amp_x", amp_x, (fam.n, nx), nonnegative=True)
    amp_xd = _checked(fam, "amp_xd", amp_xd, (fam.n, nxd), nonnegative=True)
    rtol = real(f"{fam.family} family", "rtol", rtol, positive=True)
    W0, Wx, Wxd = _law(fam, st, X, Xd)
    switched = [(e, why) for e, why in fam.switched_elements().items()
                if amp_x[e].any() or amp_xd[e].any()]
    if switched:
        raise ValueError("; ".join(
            f"{fam.family} '{fam.names[e]}': no describing function from its law: {why}, so "
            f"its force is not a function of (x, ẋ) that an average over a cycle can take. "
            f"Supply one by modelling it for the linear analysis with a law of (x, ẋ) (a "
            f"regularised joint friction law 'coulomb', 'stribeck' or 'simplified', or a user "
            f"force), or give it amplitude 0 (its tangent at the point)"
            for e, why in switched) + ".")
    Wx_eq, Wxd_eq = Wx.copy(), Wxd.copy()
    for which, (amp, out, names) in enumerate(((amp_x, Wx_eq, names_x),
                                               (amp_xd, Wxd_eq, names_xd))):
        for j in range(amp.shape[1]):
            on = amp[:, j] > 0.0
            if on.any():
                out[on, :, j] = _coordinate_quadrature(
                    fam, st, X, Xd, which, j, amp[:, j], kind, W0, names[j], rtol)[on]
    return Wx_eq, Wxd_eq
