"""fmbs.linear.covariance against exact references: the 1-DoF oscillator under white force
(σx² = π S0/(k c), VALIDATION.md), a pitch-plane car with the wheelbase delay against the exact
delayed-white-noise covariance (matrix exponentials), rail and road excitations against
quadratures of their defining spectra, the hand-over to fatigue.spectral, and the errors."""

import numpy as np
import pytest
import scipy.linalg
from scipy import integrate

import fatigue
from fmbs.linear import spectra
from fmbs.linear.covariance import covariance
from fmbs.linear.excitation import Excitation, process, rail_excitation, road_excitation
from fmbs.linear.shaping import shaping_filter
from fmbs.linear.statespace import StateSpace
from wheelrail import irregularities as irr

M, K, C = 2.0, 800.0, 6.0


def _oscillator():
    return StateSpace([[0, 1], [-K / M, -C / M]], [[0], [1 / M]], [[1, 0], [0, 1]],
                      [[0], [0]], ["x", "v"], ["F"], ["x", "v"], ["m", "m/s"])


def _white_force(S0):
    """White force of two-sided PSD S0 per rad/s: one-sided 2 S0."""
    return Excitation((process("force", spectra.white_noise(2 * S0, unit="N", per="rad/s"),
                               {"F": 1.0}),))


@pytest.mark.parametrize("method, rtol", [("lyapunov", 1e-12), ("frequency", 1e-8)])
def test_oscillator_under_white_force_is_exact(method, rtol):
    """σx² = π S0/(k c), σv² = π S0/(m c) (VALIDATION.md, Covariance); x and v uncorrelated.
    Lyapunov: round-off; frequency: its rtol (1e-6 asked, the GK15 result is far better)."""
    S0 = 3.0
    r = covariance(_oscillator(), _white_force(S0), method, order=1, outputs=["x"])
    assert r.P[0, 0, 0] == pytest.approx(np.pi * S0 / (K * C), rel=rtol)
    assert r.P[1, 0, 0] == pytest.approx(np.pi * S0 / (M * C), rel=rtol)
    full = covariance(_oscillator(), _white_force(S0), method, order=0)
    assert abs(full.P[0, 0, 1]) < 1e-10 * np.sqrt(full.P[0, 0, 0] * full.P[0, 1, 1])
    assert full.rms[1] == pytest.approx(np.sqrt(np.pi * S0 / (M * C)), rel=rtol)


def _half_car():
    """Pitch-plane car: body heave z and pitch θ, front and rear wheels; road inputs "front"
    and "rear" (tyre springs), outputs: suspension deflections and tyre loads."""
    m, J, a, b, mu, ks, cs, kt = 1200.0, 1800.0, 1.1, 1.6, 40.0, 2.5e4, 2e3, 2e5
    Mm = np.diag([m, J, mu, mu])
    G = np.array([[1.0, -a, -1.0, 0.0], [1.0, b, 0.0, -1.0]])  # suspension deflections
    Ks = ks * G.T @ G
    Ks[2, 2] += kt
    Ks[3, 3] += kt
    Cs = cs * G.T @ G
    A = np.block([[np.zeros((4, 4)), np.eye(4)],
                  [-np.linalg.solve(Mm, Ks), -np.linalg.solve(Mm, Cs)]])
    B = np.zeros((8, 2))
    B[6, 0] = B[7, 1] = kt / mu
    Cy = np.zeros((4, 8))
    Cy[:2, :4] = G
    Cy[2, 2] = Cy[3, 3] = -kt
    D = np.zeros((4, 2))
    D[2, 0] = D[3, 1] = kt
    return StateSpace(A, B, Cy, D, ["z", "theta", "zf", "zr", "vz", "wy", "vf", "vr"],
                      ["front", "rear"], ["susp_front", "susp_rear", "tyre_front", "tyre_rear"],
                      ["m", "m", "N", "N"]), a + b


def _exact_delayed(ss, num, den, gains, delays):
    """Exact covariance of the outputs of ``ss`` when input k is g_k z(t − τ_k), z = G w (the
    shaping filter of num/den), w unit white noise: one filter copy per input driven by
    w(t − τ_k), and P = Σ_kl X_kl with X_kl = Y_kl e^(Aᵀ d) (d = τ_k − τ_l >= 0) or
    e^(A |d|) Y_kl (d < 0), A Y_kl + Y_kl Aᵀ + B_k B_lᵀ = 0 (x(t) = Σ_k ∫ e^(As) B_k
    w(t − s − τ_k) ds). No Padé, no frequency grid."""
    f = shaping_filter(num, den)
    n, nf, m = ss.n_states, f.order, len(gains)
    N = n + m * nf
    A = np.zeros((N, N))
    A[:n, :n] = ss.A
    Bk = []
    Cz = np.zeros((ss.C.shape[0], N))
    Cz[:, :n] = ss.C
    for k, g in enumerate(gains):
        i = n + k * nf
        A[i:i + nf, i:i + nf] = f.A
        A[:n, i:i + nf] = np.outer(ss.B[:, k] * g, f.C)
        Cz[:, i:i + nf] = np.outer(ss.D[:, k] * g, f.C)
        b = np.zeros(N)
        b[i:i + nf] = f.B
        Bk.append(b)
    P = np.zeros((N, N))
    for k in range(m):
        for j in range(m):
            Y = scipy.linalg.solve_sylvester(A, A.T, -np.outer(Bk[k], Bk[j]))
            d = delays[k] - delays[j]
            P += Y @ scipy.linalg.expm(A.T * d) if d >= 0 else scipy.linalg.expm(-A * d) @ Y
    return Cz @ P @ Cz.T


def test_wheelbase_delay_against_the_exact_delayed_covariance():
    """ERRI B176 'vertical' (rational, from wheelrail) under a pitch-plane car at 30 m/s: the
    rear wheel runs the same track the wheelbase L later. Frequency route (exact delay): within
    1e-7 of the matrix-exponential reference (measured 3e-13). Lyapunov (Padé order 7 for
    pade_tol 1e-3 up to the largest pole): within 1e-5 (measured 2.4e-7; the phase error of the
    delay enters only the front/rear cross terms, and mostly where the response is small)."""
    ss, L = _half_car()
    V = 30.0
    psd = spectra.rational_psd(irr.erri_b176("vertical", "high"))
    ex = Excitation((process("level", psd, [("front", 1.0, 0.0), ("rear", 1.0, L)]),), V)
    num, den = psd.rational(V)
    ref = _exact_delayed(ss, num, den, [1.0, 1.0], [0.0, L / V])
    fr = covariance(ss, ex, "frequency", order=0)
    ly = covariance(ss, ex, "lyapunov", order=0)
    np.testing.assert_allclose(np.diag(fr.P[0]), np.diag(ref), rtol=1e-7)
    np.testing.assert_allclose(fr.P[0], ref, atol=1e-7 * np.abs(ref).max())
    np.testing.assert_allclose(np.diag(ly.P[0]), np.diag(ref), rtol=1e-5)
    assert list(ly.info["pade_orders"].values())[0] >= 4
    # the delay matters (3 % of the front/rear covariance here), the Padé error is far smaller
    same = Excitation((process("level", psd, {"front": 1.0, "rear": 1.0}),), V)
    effect = abs(covariance(ss, same, "lyapunov", order=0).P[0, 0, 1] - ref[0, 1])
    assert abs(ly.P[0, 0, 1] - ref[0, 1]) < 0.05 * effect



def test_excitation_bandwidth_sets_the_pade_band():
    """The half car of the wheelbase test under a rail excitation with ``shortest_wavelength``
    λ = 3 m: its bandwidth is 2πV/λ, the Padé order is the one pade_order picks for that band
    (the default band, the largest pole, gives another), and the covariance stays within
    1e-5 of the exact delayed one (the response lies well below 2πV/λ)."""
    from fmbs.linear.shaping import pade_order

    ss, L = _half_car()
    V = 30.0
    psd = spectra.rational_psd(irr.erri_b176("vertical", "high"))
    ex = rail_excitation({"vertical": psd}, [(0.0, {"z_left": "front"}),
                                             (L, {"z_left": "rear"})], V,
                         shortest_wavelength=3.0)
    assert ex.bandwidth == pytest.approx(2 * np.pi * V / 3.0, rel=1e-15)
    ly = covariance(ss, ex, "lyapunov", order=0)
    N = list(ly.info["pade_orders"].values())[0]
    assert N == pade_order(L / V, ex.bandwidth, 1e-3)
    plain = Excitation(ex.processes, V)
    assert list(covariance(ss, plain, "lyapunov", order=0).info["pade_orders"].values())[0] != N
    num, den = psd.rational(V)
    ref = _exact_delayed(ss, num, den, [1.0, 1.0], [0.0, L / V])
    np.testing.assert_allclose(np.diag(ly.P[0]), np.diag(ref), rtol=1e-5)
    with pytest.raises(ValueError, match="shortest_wavelength"):
        rail_excitation({"vertical": psd}, [(0.0, {"z_left": "front"})], V,
                        shortest_wavelength=0.0)
    with pytest.raises(ValueError, match="bandwidth"):
        Excitation(ex.processes, V, bandwidth=-1.0)

def _low_pass(inputs, a=20.0):
    """Each input through a/(s + a); outputs: sum and difference of the first two states."""
    n = len(inputs)
    Cy = np.zeros((2, n))
    Cy[0, :2] = [1.0, 1.0]
    Cy[1, :2] = [1.0, -1.0]
    return StateSpace(-a * np.eye(n), a * np.eye(n), Cy, np.zeros((2, n)),
                      [f"x{k}" for k in range(n)], inputs, ["sum", "difference"], ["m", "m"])


def _filtered_variance(S, a=20.0, edges=(0.0, 1.0, 10.0, 100.0, 1e3, np.inf)):
    """∫ S |a/(iω + a)|² dω by QUADPACK on decades (one call over [0, ∞) stops at 5e-8)."""
    return sum(integrate.quad(lambda w: S(w) * a ** 2 / (w ** 2 + a ** 2), lo, hi,
                              epsrel=1e-13, limit=400)[0] for lo, hi in zip(edges[:-1], edges[1:]))


def test_rail_excitation_maps_components_to_the_wheels():
    """One wheelset, vertical level and cross level (ERRI B176 low): z_left + z_right = 2 z_v,
    z_left − z_right = c, so var(sum) = 4 ∫ S_v|H|² and var(difference) = ∫ S_c|H|² (quad);
    both routes to 1e-8."""
    V = 50.0
    psds = {c: spectra.rational_psd(irr.erri_b176(c, "low")) for c in ("vertical",
                                                                       "cross_level")}
    ex = rail_excitation(psds, [(0.0, {"z_left": "zl", "z_right": "zr"})], V)
    ss = _low_pass(["zl", "zr"])
    ref = [4 * _filtered_variance(lambda w: psds["vertical"].temporal(w, V)),
           _filtered_variance(lambda w: psds["cross_level"].temporal(w, V))]
    for method in ("lyapunov", "frequency"):
        np.testing.assert_allclose(np.diag(covariance(ss, ex, method, order=0).P[0]), ref,
                                   rtol=1e-8)


def test_road_coherence_and_axle_delay():
    """Left/right road tracks 1.6 m apart with the isotropic coherence ρ (Dodds & Robson):
    var(z_L + z_R) = ∫ 2 S (1 + ρ)|H|², var(z_L − z_R) = ∫ 2 S (1 − ρ)|H|² (quad of the
    defining spectra; banded ISO 8608 C so the variance is finite); frequency route to 1e-7.
    The Lyapunov route refuses it (the coherent parts are not rational)."""
    V, b = 15.0, 1.6
    base = spectra.iso8608("C", band=(0.05, 3.0))
    ex = road_excitation(base, [(0.0, "fl", "fr"), (2.7, "rl", "rr")], V, track_width=b)
    ss = _low_pass(["fl", "fr", "rl", "rr"])
    r = covariance(ss, ex, "frequency", order=0)

    def part(sign):
        def S(w):
            n = w / (2 * np.pi * V)
            rho = spectra.isotropic_coherence(2 * np.pi * n, b)
            return 2 * base(n) / (2 * np.pi * V) * (1 + sign * rho)
        return _filtered_variance(S, edges=np.geomspace(2 * np.pi * V * 0.05,
                                                        2 * np.pi * V * 3.0, 6))

    np.testing.assert_allclose(np.diag(r.P[0]), [part(1.0), part(-1.0)], rtol=1e-7)
    with pytest.raises(spectra.NotRationalError, match="road sum"):
        covariance(ss, ex, "lyapunov", order=0)


def test_handover_to_fatigue_spectral():
    """The oscillator's displacement under white force: the hand-over's PSD is the closed form
    2π · 2 S0 / |k − m ω² + i c ω|² per Hz (1e-12), so fatigue's Dirlik damage of the hand-over
    equals fatigue's Dirlik damage of the closed form on the same grid; the Lyapunov moments
    m0, m2 exceed the trapezoid moments of the grid (0..200 Hz) by its tail beyond 200 Hz,
    ∫ f² S df = 4π S0/(m² (2π)⁴ f_max) for m2 (S ≈ 4π S0/(m² ω⁴) there), to 1 % of the tail."""
    S0 = 3.0
    r = covariance(_oscillator(), _white_force(S0), "lyapunov", order=1, outputs=["x"])
    f = np.linspace(0.0, 200.0, 40001)
    h = r.spectral_handover("x", f)
    w = 2 * np.pi * f
    exact = 2 * np.pi * 2 * S0 / np.abs(K - M * w ** 2 + 1j * C * w) ** 2
    np.testing.assert_allclose(h["S"], exact, rtol=1e-12)
    k_sn, C_sn = 5.0, 1e12
    assert fatigue.damage_intensity(h["f"], h["S"], k_sn, C_sn, "dirlik") == pytest.approx(
        fatigue.damage_intensity(f, exact, k_sn, C_sn, "dirlik"), rel=1e-12)
    m0, m2 = fatigue.spectral_moments(f, h["S"], (0, 2))
    assert h["m0"] == pytest.approx(m0, rel=1e-6)
    tail = 4 * np.pi * S0 / (M ** 2 * (2 * np.pi) ** 4 * f[-1])
    assert h["m2"] - m2 == pytest.approx(tail, rel=1e-2)
    nb = fatigue.damage_narrow_band(h["m0"], h["m2"], k_sn, C_sn)
    assert nb == pytest.approx(fatigue.damage_narrow_band(m0, m2 + tail, k_sn, C_sn), rel=1e-4)


def test_errors_name_the_cause():
    ss = _oscillator()
    unstable = StateSpace([[0, 1], [-K / M, +C / M]], ss.B, ss.C, ss.D, ss.states, ss.inputs,
                          ss.outputs)
    with pytest.raises(ValueError, match=r"not asymptotically stable.*Hz\), dominated by"):
        covariance(unstable, _white_force(1.0))
    with pytest.raises(ValueError, match="first time derivative of output 'v' has a white"):
        covariance(ss, _white_force(1.0), "lyapunov", order=1)
    with pytest.raises(ValueError, match="first time derivative of output 'v'.*infinite"):
        covariance(ss, _white_force(1.0), "frequency", order=1)
    with pytest.raises(ValueError, match="zero speed with transport delays"):
        Excitation((process("z", spectra.iso8608("A"), [("F", 1.0, 0.0), ("F", 1.0, 2.0)]),),
                   0.0)
    with pytest.raises(ValueError, match="needs a positive finite speed"):
        Excitation((process("z", spectra.iso8608("A"), {"F": 1.0}),))
    with pytest.raises(TypeError, match="unit and frequency variable stated"):
        process("z", lambda w: 1.0, {"F": 1.0})
    with pytest.raises(ValueError, match="does not have"):
        covariance(ss, Excitation((process("f", spectra.white_noise(1.0, unit="N", per="Hz"),
                                           {"G": 1.0}),)))
    table = spectra.TablePSD(x=[0.0, 10.0], S=[1.0, 1.0], unit="N", per="Hz")
    with pytest.raises(spectra.NotRationalError, match="method='frequency'"):
        covariance(ss, Excitation((process("f", table, {"F": 1.0}),)), "lyapunov")


def test_an_output_that_sees_the_road_offset_has_infinite_variance():
    """A mass on a spring to the road: its absolute position follows a constant road offset,
    so under ISO 8608 (a random walk) its variance is infinite (both routes say so); the
    spring deflection does not see the offset and is finite, equal in both routes (1e-8)."""
    k, c, m = 1e4, 200.0, 10.0
    ss = StateSpace([[0, 1], [-k / m, -c / m]], [[0, 0], [k / m, c / m]], [[1, 0], [1, 0]],
                    [[0, 0], [-1, 0]], ["z", "v"], ["road", "road.rate"], ["z", "deflection"],
                    ["m", "m"])
    ex = Excitation((process("road", spectra.iso8608("B"), {"road": 1.0}),), 10.0)
    with pytest.raises(ValueError, match="output 'z' sees the integrator"):
        covariance(ss, ex, "lyapunov", order=0)
    with pytest.raises(ValueError, match="output 'z' grows like 1/ω"):
        covariance(ss, ex, "frequency", order=0)
    P = [covariance(ss, ex, mth, order=0, outputs=["deflection"]).P[0, 0, 0]
         for mth in ("lyapunov", "frequency")]
    assert P[0] == pytest.approx(P[1], rel=1e-8)
    # the round-off of a linearization (a DC gain of 1e-10 of the output's scale, as central
    # differences leave) is not an offset response: both routes give the exact variance
    noisy = StateSpace(ss.A, ss.B, ss.C[1:], ss.D[1:] + [[1e-10, 0.0]], ss.states, ss.inputs,
                       ["deflection"], ["m"])
    for mth in ("lyapunov", "frequency"):
        assert covariance(noisy, ex, mth, order=0).P[0, 0, 0] == pytest.approx(P[0], rel=1e-8)


def test_derivatives_by_both_routes_and_their_infinite_cases():
    """P(ẏ), P(ÿ) of the suspension deflections of the pitch-plane car with the wheelbase
    delay: Lyapunov (augmented system, Padé) and frequency route (ω² S, ω⁴ S, exact delays)
    within 1e-5 (measured 9e-10, 8e-8, 9e-7). The ERRI level spectrum falls as ω⁻⁴, so the
    road's second derivative is white and so is the second derivative of the tyre load k_t z:
    both routes name that output."""
    ss, L = _half_car()
    psd = spectra.rational_psd(irr.erri_b176("vertical", "high"))
    ex = Excitation((process("level", psd, [("front", 1.0, 0.0), ("rear", 1.0, L)]),), 30.0)
    sel = ["susp_front", "susp_rear"]
    ly = covariance(ss, ex, "lyapunov", order=2, outputs=sel)
    fr = covariance(ss, ex, "frequency", order=2, outputs=sel)
    for k in range(3):
        np.testing.assert_allclose(np.diag(ly.P[k]), np.diag(fr.P[k]), rtol=1e-5)
    assert ly.moments("susp_rear") == pytest.approx(tuple(fr.P[:, 1, 1]), rel=1e-5)
    for method in ("lyapunov", "frequency"):
        with pytest.raises(ValueError, match="second time derivative of output 'tyre_front'"):
            covariance(ss, ex, method, order=2)
