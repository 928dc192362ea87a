"""validation/ice1_routes.py: its statistics (the coach runs are the script's, not the suite's)."""

import numpy as np
import pytest

from validation import ice1_routes


def test_segment_rms_and_its_error_on_white_noise():
    # Gaussian white noise: the RMS estimate's standard error is σ/√(2n) (the variance of a
    # sample variance is 2σ⁴/n); from 4 segments the estimate of it is good to about a factor 2
    rng = np.random.default_rng(7)
    sigma, n = 2.0, 40_000
    rms, err = ice1_routes.segment_rms(3.0 + sigma * rng.standard_normal(n))
    se = sigma / np.sqrt(2 * n)
    assert rms == pytest.approx(sigma, abs=4 * se)     # the mean is removed
    assert 0.3 * se < err < 3.0 * se


def test_band_psd_integrates_a_known_covariance():
    # a first-order process (low-pass 1/(1 + s/a) of white noise G): its one-sided PSD in Hz
    # is 2π G a²/(a² + ω²) and the variance over [f1, f2] is G a (atan(ω2/a) − atan(ω1/a))
    from fmbs.linear.covariance import covariance
    from fmbs.linear.excitation import Excitation, process
    from fmbs.linear.spectra import RationalPSD
    from fmbs.linear.statespace import StateSpace

    a, G = 20.0, 1e-2
    ss = StateSpace([[-a]], [[a]], [[1.0]], [[0.0]], ["x"], ["u"], ["x"], ["m"])
    ex = Excitation((process("u", RationalPSD(num=(G,), den=(1.0,), unit="m", per="rad/s"),
                             {"u": 1.0}),))
    cov = covariance(ss, ex, order=0)
    f, S = ice1_routes.band_psd(cov, "x", 0.5, 8.0)
    w1, w2 = 2 * np.pi * 0.5, 2 * np.pi * 8.0
    ref = G * a * (np.arctan(w2 / a) - np.arctan(w1 / a))
    assert np.trapezoid(S, f) == pytest.approx(ref, rel=1e-5)
