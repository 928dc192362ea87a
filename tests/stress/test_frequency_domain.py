"""Frequency-domain fatigue chain (fmbs.stress.frequency_domain) against closed forms."""

import numpy as np
import pytest
from scipy.special import gamma

import fatigue
from fmbs.linear import spectra
from fmbs.linear.covariance import covariance
from fmbs.linear.excitation import Excitation, process
from fmbs.linear.statespace import StateSpace
from fmbs.stress.correction import MeanStressCorrection
from fmbs.stress.frequency_domain import spectral_fatigue, stress_covariance, stress_statespace
from fmbs.stress.stress_matrix import StressMatrix

# a three-mode structure under a band-limited force: modes 1.5, 4 and 9 Hz, ζ = 3 %, and a
# stress–load matrix over its modal coordinates and the force (values of no structure in
# particular: the tests compare two routes and closed forms on the same system)
F_MODES = np.array([1.5, 4.0, 9.0])  # Hz
ZETA = 0.03
GAMMA = np.array([1.0, 0.6, 0.4])  # modal force participation [1/kg]
S0 = 2.0e-4  # N²/(rad/s) at ω → 0
OMEGA_C = 2 * np.pi * 12.0  # rad/s
COLUMNS = ["eta1", "eta2", "eta3", "F.fz"]
B_ROWS = np.array([[4.0e3, 1.5e4, -1.2e4, 0.02],   # MPa per m of η_j, MPa per N
                   [-2.0e3, 8.0e3, 2.0e4, 0.00]])
LOCATIONS = ["L1", "L2"]


def modal_model() -> StateSpace:
    """ẍ_j + 2ζω_j ẋ_j + ω_j² x_j = Γ_j F; outputs η1..η3 and F.fz = F."""
    w = 2 * np.pi * F_MODES
    n = w.size
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.diag(w**2), -np.diag(2 * ZETA * w)]])
    B = np.concatenate([np.zeros(n), GAMMA])[:, None]
    C = np.vstack([np.hstack([np.eye(n), np.zeros((n, n))]), np.zeros((1, 2 * n))])
    D = np.array([[0.0]] * n + [[1.0]])
    return StateSpace(A, B, C, D, [f"eta{k}" for k in (1, 2, 3)]
                      + [f"eta{k}.rate" for k in (1, 2, 3)], ["F"], COLUMNS,
                      ["m"] * n + ["N"])


def force_excitation() -> Excitation:
    wc = OMEGA_C
    psd = spectra.RationalPSD(num=(S0,), den=(1.0, 3 / wc**2, 3 / wc**4, 1 / wc**6), unit="N",
                              per="rad/s", name="band-limited force")
    return Excitation((process("force", psd, {"F": 1.0}),))


def stress_matrix() -> StressMatrix:
    return StressMatrix(B_ROWS, COLUMNS, LOCATIONS, ["sx"])



CURVE = fatigue.SNCurve(k_1=4.0, ND=1e6, SD=50.0, k_2=4.0, quantity="amplitude")
NONE = MeanStressCorrection("none")


def test_p_sigma_equals_stress_statespace_covariance():
    """P(σ^(k)) = B P(y^(k)) Bᵀ (Dietz et al., eq. 7) against the covariance of the outputs
    C_σ = B C_y, D_σ = B D_y, for k = 0, 1, 2 (both Lyapunov: round-off, 1e-10)."""
    ss, ex, B = modal_model(), force_excitation(), stress_matrix()
    cs = stress_covariance(covariance(ss, ex, order=2), B)
    direct = covariance(stress_statespace(ss, B), ex, order=2)
    assert cs.outputs == direct.outputs == ["L1.sx", "L2.sx"]
    for k in range(3):
        assert np.allclose(cs.P[k], direct.P[k], rtol=1e-10, atol=1e-10 * np.abs(direct.P[k]).max())


def _sdof(f_n=5.0, zeta=0.005):
    w = 2 * np.pi * f_n
    return StateSpace([[0, 1], [-w * w, -2 * zeta * w]], [[0], [1]], [[1, 0]], [[0]],
                      ["x", "v"], ["F"], ["x"], ["m"])


def test_narrow_band_limit_and_kowalewski_count():
    """A lightly damped oscillator (ζ = 0.5 %) under a force flat far past its resonance:
    α2 → 1, Dirlik and TB → the Rayleigh closed form ν0 C⁻¹ (√(2 m0))^k Γ(1 + k/2) (Miles);
    a few % (α2 = 0.99 here, not 1). The Kowalewski matrix holds N1·T cycles (eq. 11, 14)."""
    wc = 2 * np.pi * 50.0
    psd = spectra.RationalPSD(num=(1.0,), den=(1.0, 3 / wc**2, 3 / wc**4, 1 / wc**6),
                              unit="N", per="rad/s")
    ex = Excitation((process("F", psd, {"F": 1.0}),))
    B = (np.array([[2e3]]), ["x"])  # MPa per m
    cs = stress_covariance(covariance(_sdof(), ex, order=2), B)
    T = 3600.0
    r = spectral_fatigue(cs, CURVE, NONE, duration=T)["row0.s"]
    k, C = fatigue.basquin_constants(CURVE)
    m0, m2 = r.m["m0"], r.m["m2"]
    rayleigh = np.sqrt(m2 / m0) / C * np.sqrt(2 * m0) ** k * gamma(1 + k / 2) * T
    assert r.rates.i > 0.98
    assert r.damage["narrow_band"] == pytest.approx(rayleigh, rel=1e-12)
    assert r.damage["dirlik"] == pytest.approx(rayleigh, rel=0.03)
    assert r.damage["tovo_benasciutti"] == pytest.approx(rayleigh, rel=0.03)
    assert r.kowalewski.sum() == pytest.approx(float(r.rates.N1) * T, rel=1e-9)


def test_kowalewski_damage_closed_form():
    """ψ = 0: Kowalewski damage = N1 T C⁻¹ (√2 s0 i)^k Γ(1 + k/2) (Rayleigh of parameter
    s0 i, eq. 11); the class matrix gets it within 0.5 % (class centres, 200 classes)."""
    cs = stress_covariance(covariance(modal_model(), force_excitation(), order=2),
                           stress_matrix())
    r = spectral_fatigue(cs, CURVE, NONE, duration=10.0)["L1.sx"]
    k, C = fatigue.basquin_constants(CURVE)
    closed = (float(r.rates.N1) * 10.0 / C * (np.sqrt(2 * r.m["m0"]) * float(r.rates.i)) ** k
              * gamma(1 + k / 2))
    assert r.damage["kowalewski"] == pytest.approx(closed, rel=5e-3)
    # a static mean with ψ = 0.7 raises it (eq. 10)
    psi = MeanStressCorrection("psi", psi=fatigue.PSI_FREQUENCY_DOMAIN)
    r2 = spectral_fatigue(cs, CURVE, psi, duration=10.0, mean={"L1.sx": 20.0})["L1.sx"]
    assert r2.damage["kowalewski"] > 2 * r.damage["kowalewski"]


def test_closed_forms_count_on_the_curve_as_given():
    """On a curve with a lower branch (k_2 = 5 below a knee at 3 RMS amplitudes) Dirlik and
    the narrow band integrate their densities over the curve (fatigue.damage_intensity_sn),
    as the rainflow count of the time route does; with rule "elementary" (Basquin continued)
    they are the closed forms. Round-off of the quadrature: 1e-8."""
    cs = stress_covariance(covariance(modal_model(), force_excitation(), order=2),
                           stress_matrix())
    s0 = float(cs.rms[0])
    curve = fatigue.SNCurve(k_1=3.0, ND=2e6, SD=3.0 * s0, k_2=5.0)
    r = spectral_fatigue(cs, curve, NONE, duration=1.0)["L1.sx"]
    m = r.m
    for method in ("narrow_band", "dirlik"):
        ref = fatigue.damage_intensity_sn(curve, method, m["m0"], m["m2"], m["m4"], m1=m["m1"])
        assert r.intensity[method] == pytest.approx(ref, rel=1e-10)
    k, C = fatigue.basquin_constants(curve)
    line = spectral_fatigue(cs, curve, NONE, duration=1.0, rule="elementary")["L1.sx"]
    assert line.intensity["dirlik"] == pytest.approx(
        float(fatigue.damage_dirlik(m["m0"], m["m1"], m["m2"], m["m4"], k, C)), rel=1e-8)
    assert line.intensity["narrow_band"] == pytest.approx(
        float(fatigue.damage_narrow_band(m["m0"], m["m2"], k, C)), rel=1e-8)
    assert line.intensity["dirlik"] > 1.5 * r.intensity["dirlik"]   # the small cycles (1.9x)


def test_bad_input():
    ss, ex, B = modal_model(), force_excitation(), stress_matrix()
    with pytest.raises(ValueError, match="no derivative terms.*order=2"):
        spectral_fatigue(stress_covariance(covariance(ss, ex, order=0), B), CURVE, NONE,
                         duration=1.0)
    with pytest.raises(ValueError, match=r"lacks the output\(s\) \['eta3', 'F.fz'\]"):
        stress_statespace(ss.select(outputs=["eta1", "eta2"]), B)
    with pytest.raises(ValueError, match=r"lacks the output\(s\) \['eta3'\]"):
        stress_covariance(covariance(ss, ex, order=2, outputs=["eta1", "eta2", "F.fz"]), B)
    cs = stress_covariance(covariance(ss, ex, order=2), B)
    with pytest.raises(ValueError, match="finer or wider `f`"):
        spectral_fatigue(cs, CURVE, NONE, duration=1.0, f=np.linspace(0.0, 2.0, 50))
