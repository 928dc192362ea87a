"""models/suv_frame.py and validation/suv_frame.py against the SUV-frame chapter.

- Modes on the default (tuning) mesh, 0.07 m: the four tuned Table 4.1 types are found with
  MAC ≥ 0.9 against their reference shapes, within 1 % of the chapter's calculated
  frequencies (the tuning reached 0.2 %; the parameters are rounded to 4 digits), in the
  chapter's order of torsion before cross bending before second torsion.
- The MAC classifier returns the type of a reference shape given as a mode (MAC 1 to
  round-off).
- The road: over 24 realisations, the mean variance of a record about its own mean equals
  its expectation Σ S(n_k) Δn (1 − sinc²(π n_k L)) on the FFT grid (a line of wavenumber n
  and random phase has E[mean over L]² = its variance × sinc²(π n L)) within 4 standard
  errors, the left/right covariance likewise with ρ S (Dodds & Robson's coherence); the
  grid's sum Σ S Δn is the band variance Gd n0² (1/n1 − 1/n2) (Table 4.2's σ_q = 30.45 mm,
  the band 0.011–2.83 cycle/m) within Δn/n1 (5.5 %: the grid's first line lies up to Δn
  above n1, where S ∝ n⁻²).
- The vehicle at its static equilibrium: the tyre loads add up to the total weight (1e-6).
- The S–N curve against its closed form: S_1000 = 0.9 R_m, S_e = 0.38 R_m at 10⁶ (Juvinall),
  k = 3 / log10(S_1000/S_e), the knee at 99 % survival moved by 10^(z(0.01) 0.1) (1e-12).
- Eq. 4.7 read as D_i = v t / damage: Table 4.4's rows 1 and 2 (8.40e-6 → 2.38e4 km,
  5.64e-6 → 3.55e4 km; the table's rounding, 0.5 %).
- The critical-plane weights give dᵀσd of a random tensor (1e-12).
- Bad input: clear errors.
"""

import numpy as np
import pytest

import fmbs
from fmbs.linear import spectra
from models import suv_frame as sf
from validation import suv_frame as vsf


@pytest.fixture(scope="module")
def coarse():
    return sf.frame_fe(mesh_size=sf.MESH_SIZE)


def test_coarse_modes_are_the_tuned_types_near_table_4_1(coarse):
    f, types, macs = sf.free_free_modes(coarse, n=10)
    by_type = sf.mac_sorted(f, types, macs)
    for name, paper, _ in sf.PAPER_MODES[:4]:
        got, m = by_type[name]
        assert m >= 0.9, (name, m)
        assert got == pytest.approx(paper, rel=0.01), (name, got, paper)
    order = [by_type[t][0] for t in ("first torsion", "cross bending", "second torsion")]
    assert order == sorted(order)


def test_classify_returns_the_type_of_a_reference_shape(coarse):
    xyz = coarse.model.mesh.nodes
    refs = sf.reference_shapes(xyz)
    shapes = np.zeros((6 * len(xyz), len(refs)))
    for k, r in enumerate(refs.values()):
        shapes[:, k] = np.column_stack([r, np.zeros_like(r)]).ravel()
    types, macs = sf.classify(xyz, shapes)
    assert types == list(refs)
    np.testing.assert_allclose(macs, 1.0, rtol=1e-12)


def test_road_variance_and_coherence_are_those_of_the_spectrum():
    dur = 20.0
    var, cov = [], []
    for seed in range(24):
        prof = sf.road_profiles(dur, seed)
        t, zl = prof["road_fl"]
        zr = prof["road_fr"][1]
        keep = t >= sf.RAMP
        zl, zr = zl[keep] - zl[keep].mean(), zr[keep] - zr[keep].mean()
        var.append(0.5 * (zl.var() + zr.var()))
        cov.append(np.mean(zl * zr))
    var, cov = np.array(var), np.array(cov)
    L = sf.SPEED * (t[keep][-1] - t[keep][0] + sf.ROAD_DT)
    dx = sf.SPEED * sf.ROAD_DT
    n = t.size
    lag = int(round(sf.WHEELBASE / dx))
    N = 1 << int(np.ceil(np.log2(4 * (n + lag))))
    nf = np.fft.rfftfreq(N, dx)[1:]
    dn = 1.0 / (N * dx)
    S = sf.road_spectrum()(nf)
    rho = spectra.isotropic_coherence(2 * np.pi * nf, sf.TRACK)
    seen = 1.0 - np.sinc(nf * L) ** 2  # np.sinc(x) = sin(πx)/(πx)
    for got, weight in ((var, 1.0), (cov, rho)):
        expected = float(np.sum(weight * S * seen) * dn)
        assert abs(got.mean() - expected) < 4 * got.std(ddof=1) / np.sqrt(got.size), \
            (got.mean(), expected)
    n1, n2 = sf.ROAD_BAND
    closed = spectra.ISO8608_CLASSES["D"] * spectra.ISO8608_N0 ** 2 * (1 / n1 - 1 / n2)
    assert np.sqrt(closed) == pytest.approx(30.45e-3, rel=1e-3)  # Table 4.2, class D
    # the grid's lines start up to Δn above n1, where S ∝ n⁻²: the sum misses at most
    # S(n1) Δn of the variance ∫ S ≈ S(n1) n1, i.e. Δn/n1 relative
    assert float(np.sum(S) * dn) == pytest.approx(closed, rel=dn / n1)


def test_static_tyre_loads_carry_the_weight(coarse):
    data = sf.flexible_data(coarse, stresses=False, n_modes=12)
    system = sf.build(frame=coarse, data=data).model.finalize()
    eq = fmbs.static_equilibrium(system)
    sim = fmbs.simulate(system, 1e-3, q0=eq.q, dt_out=1e-3)
    Fz = sum(sim.channel(f"force/tyre_{c}/force")[-1, 2] for c in sf.CORNERS)
    mass = (coarse.mass + sum(p["mass"] for p in (sf.BODY, sf.ENGINE, sf.GEARBOX, sf.REAR_AXLE))
            + 2 * sf.UNSPRUNG_FRONT)
    assert Fz == pytest.approx(mass * sf.GRAVITY, rel=1e-6)


@pytest.mark.parametrize("kwargs, error, match", [
    ({"rail_height": -0.1}, ValueError, "`rail_height` must be finite and > 0"),
    ({"t_rail": "3 mm"}, TypeError, "`t_rail` must be a number"),
    ({"cross_ratio": 1.5}, ValueError, "`cross_ratio` = 1.5 must be ≤ 1"),
    ({"flange": 0.01}, ValueError, "unknown section parameters"),
])
def test_bad_frame_input(kwargs, error, match):
    with pytest.raises(error, match=match):
        sf.frame_fe(mesh_size=sf.MESH_SIZE, **kwargs)


def test_bad_road_input():
    with pytest.raises(ValueError, match="`duration`"):
        sf.road_profiles(-1.0)
    with pytest.raises(ValueError, match="not road inputs"):
        sf.build(frame=None, data=None, inputs={"road_xx": 0.0})


def test_sn_curve_is_juvinall_at_99_percent_survival():
    c = vsf.sn_curve()
    s1000, se = 0.9 * 440.0, 0.38 * 440.0
    assert c.k_1 == pytest.approx(3.0 / np.log10(s1000 / se), rel=1e-12)
    assert c.k_2 == c.k_1
    assert c.SD == pytest.approx(se, rel=1e-12)
    from scipy.stats import norm
    assert c.ND == pytest.approx(1e6 * 10 ** (norm.ppf(0.01) * 0.1), rel=1e-12)


def test_mileage_is_equation_4_7_of_table_4_4():
    np.testing.assert_allclose(vsf.mileage_1e4km([8.40e-6, 5.64e-6], 20.0), [2.38, 3.55],
                               rtol=5e-3)
    assert vsf.mileage_1e4km([0.0], 20.0)[0] == np.inf


def test_critical_plane_weights_give_the_normal_stress():
    rng = np.random.default_rng(3)
    d = vsf.directions()
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, rtol=1e-12)
    xx, yy, zz, xy, yz, xz = rng.standard_normal(6)
    T = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    np.testing.assert_allclose(vsf.normal_weights(d) @ [xx, yy, zz, xy, yz, xz],
                               np.einsum("di,ij,dj->d", d, T, d), rtol=1e-12, atol=1e-12)
