"""fatigue.spectral_sn: spectral damage on the S–N curve as given, against the closed forms
on a single line, the incomplete-gamma integral of the narrow band with a fatigue limit, and
rainflow on Gaussian realizations of the same PSD with a two-slope curve."""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import gamma, gammaincc

import fatigue
from fatigue.spectral_sn import SN_METHODS, amplitude_density, damage_intensity_sn
from validation import spectral_vs_time as svt

F = np.linspace(0.0, svt.F_MAX, 20001)


def _moments(name):
    S = svt.psd(name, F)
    m0, m075, m1, m15, m2, m4 = fatigue.spectral_moments(F, S, (0, 0.75, 1, 1.5, 2, 4))
    return dict(m0=m0, m2=m2, m4=m4, m1=m1, m075=m075, m15=m15)


def _closed(method, m, k, C):
    if method == "narrow_band":
        return fatigue.damage_narrow_band(m["m0"], m["m2"], k, C)
    if method == "dirlik":
        return fatigue.damage_dirlik(m["m0"], m["m1"], m["m2"], m["m4"], k, C)
    if method == "tovo_benasciutti":
        return fatigue.damage_tovo_benasciutti(m["m0"], m["m2"], m["m4"], k, C,
                                               m075=m["m075"], m15=m["m15"])
    return fatigue.damage_zhao_baker(m["m0"], m["m2"], m["m4"], k, C)


@pytest.mark.parametrize("name", ["narrow", "wide", "bimodal"])
@pytest.mark.parametrize("method", SN_METHODS)
def test_single_line_is_the_closed_form(name, method):
    # k_2 = k_1, no cut-off: Basquin continued, the curve the closed forms integrate; the
    # quadrature is at 1e-10, so 1e-8 leaves room for the closed forms' own round-off
    m = _moments(name)
    curve = fatigue.SNCurve(k_1=4.0, ND=2e6, SD=30.0, k_2=4.0, quantity="range")
    k, C = fatigue.basquin_constants(curve)
    ref = float(_closed(method, m, k, C))
    assert damage_intensity_sn(curve, method, **m) == pytest.approx(ref, rel=1e-8)


@pytest.mark.parametrize("method", SN_METHODS)
def test_knee_above_every_cycle_is_the_lower_line(method):
    # the knee at 40 σ: every cycle lies on the k_2 branch, N = ND (S/SD)^-k_2, which is the
    # Basquin line of slope k_2 through the knee (closed form with k_2, C_2 = ND SD_a^k_2)
    m = _moments("wide")
    SD = 40.0 * np.sqrt(m["m0"])
    curve = fatigue.SNCurve(k_1=3.0, ND=5e6, SD=SD, k_2=5.0)
    ref = float(_closed(method, m, 5.0, 5e6 * SD**5.0))
    assert damage_intensity_sn(curve, method, **m) == pytest.approx(ref, rel=1e-8)


def test_narrow_band_with_a_fatigue_limit_is_the_incomplete_gamma():
    # Rayleigh amplitudes above the limit S_D: d = ν0 (√(2 m0))^k Γ(1 + k/2, S_D²/(2 m0)) / C
    m = _moments("narrow")
    s0 = np.sqrt(m["m0"])
    curve = fatigue.SNCurve(k_1=5.0, ND=1e6, SD=1.5 * s0)   # k_2 = inf: a fatigue limit
    k, C = fatigue.basquin_constants(curve)
    x = curve.SD**2 / (2.0 * m["m0"])
    ref = (np.sqrt(m["m2"] / m["m0"]) / C * np.sqrt(2.0 * m["m0"]) ** k
           * gamma(1.0 + k / 2.0) * gammaincc(1.0 + k / 2.0, x))
    assert damage_intensity_sn(curve, "narrow_band", **m) == pytest.approx(ref, rel=1e-8)


def test_dirlik_on_a_two_slope_curve_matches_rainflow():
    # wide band, knee at the range 6 σ (amplitude 3 σ): most cycles lie below the knee,
    # where the Basquin continuation (k 3 instead of 5) doubles the damage; Dirlik is within about
    # ±10-15 % of rainflow (Bishop & Sherratt 1989; Mršnik et al. 2013), the realization's
    # sampling error (64 s, 8 segments) a few %: 15 %
    m = _moments("wide")
    s0 = np.sqrt(m["m0"])
    curve = fatigue.SNCurve(k_1=3.0, ND=5e6, SD=6.0 * s0, k_2=5.0, quantity="range")
    rng = np.random.default_rng(svt.SEED)
    fs, T = svt.FS, 64.0
    d = []
    for _ in range(8):
        x = svt.realization("wide", int(fs * T), fs, rng)
        rf = fatigue.rainflow(x, residue="half", workers=1)
        d.append(fatigue.miner_damage(curve, range_=rf.range, count=rf.count) / T)
    d_rf = float(np.mean(d))
    d_sn = damage_intensity_sn(curve, "dirlik", **m)
    k, C = fatigue.basquin_constants(curve)
    d_line = float(_closed("dirlik", m, k, C))
    assert d_sn == pytest.approx(d_rf, rel=0.15)
    assert d_line > 1.7 * d_rf   # the continued line is far off on this curve


def test_densities_integrate_to_one():
    # each density is a probability density (Tovo–Benasciutti: two, their weights in the rates)
    m = _moments("bimodal")
    for method in SN_METHODS:
        parts = amplitude_density(method, m["m0"], m["m2"], m["m4"], m1=m["m1"],
                                  m075=m["m075"], m15=m["m15"])
        assert len(parts) == (2 if method == "tovo_benasciutti" else 1)
        for nu, p in parts:
            assert nu > 0.0
            assert quad(p, 0.0, np.inf, limit=200)[0] == pytest.approx(1.0, abs=1e-8), method


def test_bad_input_is_refused():
    m = _moments("wide")
    curve = fatigue.SNCurve(k_1=3.0, ND=5e6, SD=50.0)
    with pytest.raises(ValueError, match="method"):
        damage_intensity_sn(curve, "rayleigh", **m)
    with pytest.raises(TypeError, match="SNCurve"):
        damage_intensity_sn((3.0, 1e12), "dirlik", **m)
    with pytest.raises(ValueError, match="m1"):
        damage_intensity_sn(curve, "dirlik", m["m0"], m["m2"], m["m4"])
    with pytest.raises(ValueError, match="m0"):
        damage_intensity_sn(curve, "narrow_band", -1.0, m["m2"], m["m4"])
