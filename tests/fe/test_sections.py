"""(e) Section properties against hand-computed values and published coefficients."""

import math

import numpy as np
import pytest

from fmbs import fe

NU = 0.3


def test_rectangle_hand_values():
    r = fe.Rectangle(0.05, 0.02)
    assert r.A == pytest.approx(1e-3, rel=1e-14)
    assert r.Iy == pytest.approx(0.05 * 0.02**3 / 12, rel=1e-14)
    assert r.Iz == pytest.approx(0.02 * 0.05**3 / 12, rel=1e-14)
    assert r.Ip == pytest.approx(r.Iy + r.Iz)


@pytest.mark.parametrize("ratio, beta", [(1.0, 0.1406), (2.0, 0.229), (4.0, 0.281),
                                         (10.0, 0.312)])
def test_rectangle_torsion_table(ratio, beta):
    """J = beta c d^3, Timoshenko & Goodier §109 table (3 significant digits): 0.3 %."""
    r = fe.Rectangle(ratio * 0.01, 0.01)
    assert r.J / (ratio * 0.01 * 0.01**3) == pytest.approx(beta, rel=3e-3)
    # Roark's closed-form fit agrees with the series to 0.2 %, and b/h symmetric
    assert r.J_roark == pytest.approx(r.J, rel=2e-3)
    assert fe.Rectangle(0.01, ratio * 0.01).J == pytest.approx(r.J, rel=1e-14)


def test_thin_strip_torsion_limit():
    r = fe.Rectangle(1.0, 0.001)
    assert r.J == pytest.approx(1.0 * 0.001**3 / 3 * (1 - 0.630 * 0.001), rel=1e-6)


def test_tube_hand_values():
    t = fe.Tube(0.05, 0.005)
    assert t.d_inner == pytest.approx(0.04)
    assert t.A == pytest.approx(math.pi / 4 * (0.05**2 - 0.04**2), rel=1e-14)
    assert t.Iy == pytest.approx(math.pi / 64 * (0.05**4 - 0.04**4), rel=1e-14)
    assert t.J == pytest.approx(t.Ip, rel=1e-14)


def test_box_bredt_hand_values():
    b = fe.Box(0.10, 0.20, 0.01)
    assert b.A == pytest.approx(0.10 * 0.20 - 0.08 * 0.18, rel=1e-14)
    assert b.Iy == pytest.approx((0.10 * 0.20**3 - 0.08 * 0.18**3) / 12, rel=1e-14)
    assert b.Iz == pytest.approx((0.20 * 0.10**3 - 0.18 * 0.08**3) / 12, rel=1e-14)
    # Bredt: 4 Am^2 t / perimeter, mid-line 0.09 x 0.19
    assert b.J == pytest.approx(4 * (0.09 * 0.19) ** 2 * 0.01 / (2 * (0.09 + 0.19)), rel=1e-14)


def test_isection_hand_values():
    s = fe.ISection(b=0.10, h=0.20, tw=0.006, tf=0.01)
    assert s.A == pytest.approx(2 * 0.10 * 0.01 + 0.18 * 0.006, rel=1e-14)
    # strong axis by parallel axes: flanges at +-0.095, web 0.18 high
    iy = 2 * (0.10 * 0.01**3 / 12 + 0.10 * 0.01 * 0.095**2) + 0.006 * 0.18**3 / 12
    assert s.Iy == pytest.approx(iy, rel=1e-12)
    assert s.Iz == pytest.approx(2 * 0.01 * 0.10**3 / 12 + 0.18 * 0.006**3 / 12, rel=1e-14)
    assert s.J == pytest.approx((2 * 0.10 * 0.01**3 + 0.19 * 0.006**3) / 3, rel=1e-14)


def test_channel_hand_values():
    s = fe.CChannel(b=0.08, h=0.20, tw=0.008, tf=0.01)
    areas = np.array([0.08 * 0.01, 0.08 * 0.01, 0.18 * 0.008])
    yc = np.array([0.04, 0.04, 0.004])
    y_bar = areas @ yc / areas.sum()
    assert s.A == pytest.approx(areas.sum(), rel=1e-14)
    assert s.y_centroid == pytest.approx(y_bar, rel=1e-12)
    iz = (2 * 0.01 * 0.08**3 / 12 + 0.18 * 0.008**3 / 12 + areas @ (yc - y_bar) ** 2)
    assert s.Iz == pytest.approx(iz, rel=1e-12)
    iy = 2 * (0.08 * 0.01**3 / 12 + 0.08 * 0.01 * 0.095**2) + 0.008 * 0.18**3 / 12
    assert s.Iy == pytest.approx(iy, rel=1e-12)
    assert s.J == pytest.approx((2 * 0.076 * 0.01**3 + 0.19 * 0.008**3) / 3, rel=1e-14)


def test_cowper_shear_coefficients():
    """Cowper (1966) Table 1 closed forms, exact to round-off."""
    assert fe.Rectangle(1, 2).kz(NU) == pytest.approx(10 * 1.3 / (12 + 11 * NU))
    assert fe.Tube(1.0, 0.5).ky(NU) == pytest.approx(6 * 1.3 / (7 + 6 * NU))  # solid circle
    # thin-walled round tube limit 2(1+nu)/(4+3nu)
    assert fe.Tube(1.0, 1e-5).ky(NU) == pytest.approx(2 * 1.3 / (4 + 3 * NU), rel=1e-4)
    # thin-walled square tube 20(1+nu)/(48+39nu)
    assert fe.Box(1.0, 1.0, 0.01).kz(NU) == pytest.approx(20 * 1.3 / (48 + 39 * NU))
    i = fe.ISection(b=0.10, h=0.20, tw=0.006, tf=0.01)
    m, n = 2 * 0.10 * 0.01 / (0.20 * 0.006), 0.10 / 0.20  # Cowper's I-section, by hand
    k_i = 10 * 1.3 * (1 + 3 * m) ** 2 / (
        (12 + 72 * m + 150 * m**2 + 90 * m**3) + NU * (11 + 66 * m + 135 * m**2 + 90 * m**3)
        + 30 * n**2 * (m + m**2) + 5 * NU * n**2 * (8 * m + 9 * m**2))
    assert i.kz(NU) == pytest.approx(k_i, rel=1e-14)
    assert 0.2 < i.kz(NU) < 0.6  # web-dominated: about A_web / A = 0.35
    with pytest.raises(ValueError, match="`nu`"):
        fe.Rectangle(1, 1).ky(0.5)


@pytest.mark.parametrize("make, field", [
    (lambda: fe.Rectangle(0.0, 1.0), "`b`"),
    (lambda: fe.Tube(0.1, 0.06), "`t`"),
    (lambda: fe.Box(0.1, 0.2, 0.05), "`t`"),
    (lambda: fe.ISection(0.1, 0.2, 0.006, 0.1), "`tf`"),
    (lambda: fe.CChannel(0.1, 0.2, float("nan"), 0.01), "`tw`"),
])
def test_section_validation_names_field(make, field):
    with pytest.raises(ValueError, match=field):
        make()


@pytest.mark.parametrize("kwargs, field", [
    (dict(E=-1.0, nu=0.3, rho=1.0), "`E`"),
    (dict(E=1.0, nu=0.5, rho=1.0), "`nu`"),
    (dict(E=1.0, nu=-1.0, rho=1.0), "`nu`"),
    (dict(E=1.0, nu=0.3, rho=0.0), "`rho`"),
    (dict(E=float("inf"), nu=0.3, rho=1.0), "`E`"),
])
def test_material_validation_names_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        fe.IsotropicMaterial(**kwargs)


def test_material_shear_modulus():
    assert fe.IsotropicMaterial(E=260.0, nu=0.3, rho=1.0).G == pytest.approx(100.0)
