"""The roll table (wheelrail/roll_table.py): the elastic contact's penetration off the two-point
pose against the exact contact search of wheelrail/geometry.py, on S1002 / UIC60 1:40."""

import numpy as np
import pytest

from wheelrail import contact, contact_validity, geometry, profiles, roll_table

ROLL = 0.010


@pytest.fixture(scope="module")
def setup():
    g = geometry.WheelsetGeometry(profiles.s1002(), profiles.uic60_1in40(), gauge=1.435)
    tab = geometry.contact_table(g, y_max=0.010, n=101)
    rt = roll_table.roll_table(g, tab, roll_range=ROLL, n_roll=21)
    p_roll = contact.pack_table(tab, mu=0.4, damping=0.0, creep="linear", roll_table=rt)
    p_first = contact.pack_table(tab, mu=0.4, damping=0.0, creep="linear")
    return g, tab, rt, p_roll, p_first


def penetration(p, y, z, roll):
    """(left, right) penetrations along the normal [m] and the contact angles of the element."""
    out = np.zeros((2, contact.N_OUT))
    contact.evaluate(np.array([0.0, y, z, roll, 0.0, 0.0]), np.zeros(9), p, np.zeros(6), out)
    return out[:, 9], out[:, 6]


def connected(sd, y, z, roll):
    """Whether the exact search of one wheel's side ``sd`` (``WheelsetGeometry._sides[s]``)
    finds two contact points whose interpenetration is connected (the gap between them below
    the rail), where the continuous law shares the depth (roll_table.effective_depths)."""
    found = sd.contacts(y, z, roll, 0.0, roll_table.WINDOW)
    if len(found) < 2:
        return False
    lo, hi = sorted(c.y_wheel for c in found)
    u = np.linspace(lo, hi, 2001)
    return np.max(sd.gap(u, y, z, roll)) < 0.0


@pytest.mark.parametrize("law", roll_table.LAWS)
def test_penetration_off_the_pose_is_the_contact_search(setup, law):
    """At 300 random poses (|y| ≤ 9 mm, |Δφ| ≤ 8 mrad), each wheel pressed 0.1 mm into its rail
    by the exact search (with the continuous law: where its contacts are apart): the
    element's vertical penetration is that 0.1 mm to 1e-8 m at 97 % of them and within 50 µm
    at all (where a slot's interpolated point is off its local minimum by more than the
    search interval: the contact jumps there within one cell)."""
    g, tab, rt, _, _ = setup
    p = contact.pack_table(tab, mu=0.4, damping=0.0, creep="linear", roll_table=rt,
                           second_point=law)
    rng = np.random.default_rng(7)
    err = []
    for _ in range(150):
        y = rng.uniform(-0.009, 0.009)
        dphi = rng.uniform(-0.8 * ROLL, 0.8 * ROLL)
        phi = np.interp(y, tab.y, tab.roll) + dphi
        for side, s in ((0, 1), (1, -1)):
            gap = g.min_gap(s, y, phi)[1]
            other = g.min_gap(-s, y, phi)[1]
            if other < gap:   # the other wheel would press deeper: lift it clear
                continue
            if law == "continuous" and connected(g._sides[s], y, -gap - 1e-4, phi):
                continue
            pen, delta = penetration(p, y, -gap - 1e-4, phi)
            err.append(pen[side] / np.cos(delta[side]) - 1e-4)
    err = np.abs(err)
    assert len(err) > 100
    assert np.mean(err < 1e-8) > 0.97
    assert err.max() < 5e-5


def test_flange_roll_against_the_first_order_distance(setup):
    """The mechanism of tests/wheelrail/test_contact_validity.py: the right wheel at its
    flange (δ = 70°, y = −6.4 mm), the wheelset rolled by 10 mrad keeping the left wheel's
    first-order distance. The contact search finds the right wheel mm deep in its rail; the
    roll table's vertical penetration is that depth to 1e-8 m, the lateral table's
    first-order one less than a fifth of it."""
    g, tab, _, p_roll, p_first = setup
    y = -0.0064
    i = {k: np.interp(y, tab.y, getattr(tab, k)) for k in ("r_left", "delta_left", "yt_left")}
    cL, sL = np.cos(i["delta_left"]), np.sin(i["delta_left"])
    dphi = 0.01
    z = np.interp(y, tab.y, tab.z) - 4e-5 - (i["yt_left"] - y - i["r_left"] * sL / cL) * dphi
    phi = np.interp(y, tab.y, tab.roll) + dphi
    exact = -(z + g.min_gap(-1, y, phi)[1])
    pen_r, d_r = penetration(p_roll, y, z, phi)
    pen_f, d_f = penetration(p_first, y, z, phi)
    assert exact > 3e-3
    assert pen_r[1] / np.cos(d_r[1]) == pytest.approx(exact, abs=1e-8)
    assert pen_f[1] / np.cos(d_f[1]) < 0.2 * exact


def test_at_the_two_point_pose_the_tables_agree(setup):
    """On the lateral grid, at the two-point pose (z0, φ0) pressed 50 µm: both elements give
    the same penetration (1e-9 m) and contact angle of the first point of each wheel."""
    _, tab, _, p_roll, p_first = setup
    for k in range(5, tab.y.size - 5, 9):
        if tab.n_left[k] > 1 or tab.n_right[k] > 1:
            continue
        y, z0, phi0 = tab.y[k], tab.z[k], tab.roll[k]
        pen_r, d_r = penetration(p_roll, y, z0 - 5e-5, phi0)
        pen_f, d_f = penetration(p_first, y, z0 - 5e-5, phi0)
        np.testing.assert_allclose(pen_r, pen_f, atol=1e-9)
        np.testing.assert_allclose(d_r, d_f, atol=1e-9)


def test_validity_event_is_the_roll_range(setup):
    """With a roll table the element holds up to its roll range: `roll_offsets` is the roll
    from each wheel's two-point roll."""
    _, tab, _, p, _ = setup
    k = 70
    x = np.array([0.0, tab.y[k], tab.z[k], tab.roll[k] + 0.004, 0.0, 0.0])
    np.testing.assert_allclose(contact_validity.roll_offsets(p, 0.0, x), [0.004, 0.004],
                               atol=1e-12)
    o = int(p[21])
    assert roll_table.roll_offset_range(p, o) == pytest.approx((-ROLL, ROLL))


def test_bad_input_is_named(setup):
    g, tab, rt, p, _ = setup
    with pytest.raises(ValueError, match="n_roll"):
        roll_table.roll_table(g, tab, n_roll=20)
    with pytest.raises(ValueError, match="roll_range"):
        roll_table.roll_table(g, tab, roll_range=-0.01)
    with pytest.raises(ValueError, match="elastic contact"):
        contact.pack_table(tab, mu=0.4, damping=0.0, wheels="left", normal="constraint",
                           roll_table=rt)
    other = geometry.contact_table(g, y_max=0.010, n=51)
    with pytest.raises(ValueError, match="lateral grid"):
        contact.pack_table(other, mu=0.4, damping=0.0, roll_table=rt)
    with pytest.raises(ValueError, match="roll table"):
        contact.pack_sections([p, p], [0.0, 1.0])
    with pytest.raises(ValueError, match="second_point"):
        contact.pack_table(tab, mu=0.4, damping=0.0, roll_table=rt, second_point="smooth")
    with pytest.raises(ValueError, match="needs a `roll_table`"):
        contact.pack_table(tab, mu=0.4, damping=0.0, second_point="continuous")


def largest_jump(g, tab, rt, law):
    """The largest step of a wheel's normal force beyond four times its neighbours plus 1 % of
    the largest force, each wheel alone pressed about 0.1 mm into its rail (a height that is
    piecewise linear in y, so the true force is continuous), scanned over |y| ≤ 9 mm in 2 µm
    steps at three roll offsets; with the message where it is."""
    y = np.arange(-0.009, 0.009, 2e-6)
    coarse = np.linspace(-0.009, 0.009, 181)
    worst = (-np.inf, "")
    for side, s, wheels in ((0, 1, "left"), (1, -1, "right")):
        p = contact.pack_table(tab, mu=0.4, damping=0.0, creep="linear", roll_table=rt,
                               wheels=wheels, second_point=law)
        for dphi in (-0.003, 0.0, 0.003):
            phi_c = np.interp(coarse, tab.y, tab.roll) + dphi
            z_c = [-g.min_gap(s, yc, ph)[1] - 1e-4 for yc, ph in zip(coarse, phi_c)]
            z = np.interp(y, coarse, z_c)
            phi = np.interp(y, tab.y, tab.roll) + dphi
            N = np.empty(y.size)
            out = np.zeros((2, contact.N_OUT))
            for k in range(y.size):
                contact.evaluate(np.array([0.0, y[k], z[k], phi[k], 0.0, 0.0]), np.zeros(9),
                                 p, np.zeros(6), out)
                N[k] = out[side, 0]
            jump = np.abs(np.diff(N))
            beside = 4 * np.maximum(np.r_[0.0, jump[:-1]], np.r_[jump[1:], 0.0])
            excess = jump - beside - 0.01 * N.max()
            k = int(np.argmax(excess))
            if excess[k] > worst[0]:
                worst = (excess[k], f"{wheels} wheel, Δφ = {dphi}: N jumps by {jump[k]:.4g} N "
                                    f"at y = {y[k]:.6g} m (largest N {N.max():.4g} N)")
    return worst


def test_multi_hertz_second_point_leaves_with_its_load(setup):
    """The default law (each point its full depth, as the lateral table): where the second
    point's local minimum merges with the saddle between the points it leaves with its load,
    a jump of tens of kN (the 51 kN of the ICE-1 coach's wheelset 11 in scenario 1, at
    y = 1.64 mm, which held its integrator to 14 steps a second)."""
    g, tab, rt, _, _ = setup
    excess, where = largest_jump(g, tab, rt, "multi-hertz")
    assert excess > 2e4, where


def test_normal_force_is_continuous_where_a_second_point_vanishes(setup):
    """The "continuous" law on the scan of `largest_jump`: where the second local minimum of
    the gap merges with the saddle between the two points its force goes to zero with its
    depth. Bound: no step changes a wheel's normal force by more than four times the larger
    of the steps beside it plus 1 % of its largest force (at the flange the force changes by
    up to 15 kN per 2 µm of a smooth path, and the height's kinks at the coarse points change
    its slope; a jump stands out of its neighbours)."""
    g, tab, rt, _, _ = setup
    excess, where = largest_jump(g, tab, rt, "continuous")
    assert excess < 0.0, where


def test_effective_depths_by_hand():
    """`effective_depths` against the formula worked by hand (gaps in µm): apart (the
    midpoint above the rail) each point its full depth; connected, h = (−100, −50), hs = −20:
    a = (80, 30), w0 = 30²/(80² + 30²) = 0.12329, d = (100 − 20 w0, 50 − 20 (1 − w0)) =
    (97.534, 32.466); a point merging with the midpoint (a1 → 0) has d1 → a1 → 0 and
    leaves the other its full depth; one minimum at the midpoint goes to the first slot."""
    um = 1e-6
    assert roll_table.effective_depths(-100 * um, -50 * um, 5 * um) == (100 * um, 50 * um)
    d0, d1 = roll_table.effective_depths(-100 * um, -50 * um, -20 * um)
    w0 = 30**2 / (80**2 + 30**2)
    assert d0 == pytest.approx((100 - 20 * w0) * um, rel=1e-12)
    assert d1 == pytest.approx((50 - 20 * (1 - w0)) * um, rel=1e-12)
    for a1 in (1e-6, 1e-8, 1e-10):
        d0, d1 = roll_table.effective_depths(-100 * um, -20 * um - a1, -20 * um)
        # d1 = a1 + |hs| w0 = a1 (1 + |hs| a1 / (a0² + a1²)) → a1
        assert d1 == pytest.approx(a1 * (1 + 20 * um * a1 / ((80 * um) ** 2 + a1**2)),
                                   rel=1e-9)
        w = a1**2 / ((80 * um) ** 2 + a1**2)   # → 0: the other keeps its full depth
        assert d0 == pytest.approx(100 * um - 20 * um * w, rel=1e-12)
    assert roll_table.effective_depths(-40 * um, -40 * um, -40 * um) == (40 * um, 0.0)
