"""Where the contact table's first-order geometry holds (wheelrail/contact_validity.py), against
the exact contact search of wheelrail/geometry.py on S1002 / UIC60 1:40."""

import numpy as np
import pytest

from validation import klingel
from wheelrail import contact, geometry, profiles
from wheelrail.contact_validity import OFFSET_LIMIT, tangential_offsets, validity_event


@pytest.fixture(scope="module")
def s1002():
    g = geometry.WheelsetGeometry(profiles.s1002(), profiles.uic60_1in40(), gauge=1.435)
    tab = geometry.contact_table(g, y_max=0.012, n=121)
    return g, tab, contact.pack_table(tab, mu=0.4, damping=0.0)


def exact_penetration(g, side, y, z, roll):
    """The normal approach of a wheel at the pose (y, z, roll) from the exact contact search:
    the largest vertical overlap of the profiles times the cosine of its contact angle."""
    s = 1 if side == 0 else -1
    _, g0 = g.min_gap(s, y, roll)
    c = g._sides[s].contacts(y, z, roll, 0.0, 1e-9)[0]
    return -(g0 + z) * np.cos(c.delta)


def element_penetrations(params, x):
    out = np.zeros((2, contact.N_OUT))
    contact.evaluate(x, np.zeros(9), params, np.zeros(6), out)
    return out[:, 9]


def pose(tab, y, dz, dphi):
    return np.array([0.0, y, np.interp(y, tab.y, tab.z) + dz,
                     np.interp(y, tab.y, tab.roll) + dphi, 0.0, 0.0])


def test_small_offsets_keep_the_first_order_penetration_exact(s1002):
    """Poses about the two-point pose at tread, flange root and flange contact of the right
    wheel: while |d_t| < 0.1 mm the element's penetration is the exact one within 2 µm (the
    contact search's tolerance is 0.1 µm; the table's linear interpolation at 0.2 mm adds
    the rest)."""
    g, tab, params = s1002
    rng = np.random.default_rng(7)
    checked = 0
    for y in (0.0, -0.0045, -0.0085):
        for _ in range(12):
            dphi = rng.uniform(-2e-4, 2e-4)
            dz = -4e-5 + rng.uniform(-1e-4, 1e-4)
            x = pose(tab, y, dz, dphi)
            d = tangential_offsets(params, 0.0, x)
            pen = element_penetrations(params, x)
            for side in (0, 1):
                if abs(d[side]) < 1e-4:
                    exact = exact_penetration(g, side, x[1], x[2], x[3])
                    assert pen[side] == pytest.approx(exact, abs=2e-6)
                    checked += 1
    assert checked > 40


def test_the_flange_mechanism_sinks_the_wheel_unseen_and_the_offset_shows_it(s1002):
    """Right wheel at its flange (δ = 70°, y = −6.4 mm): roll the wheelset by 10 mrad keeping
    the left wheel's first-order distance. The right wheel's first-order penetration grows by
    0.5 mm (the two wheels' distance gradients in (z, φ) are nearly parallel at this angle),
    the exact search finds it 10 mm deep in its rail; the tangential offsets exceed the
    event's limit."""
    g, tab, params = s1002
    y = -0.0064
    i = {k: np.interp(y, tab.y, getattr(tab, k)) for k in ("r_left", "delta_left", "yt_left")}
    assert np.degrees(np.interp(y, tab.y, tab.delta_right)) == pytest.approx(70.2, abs=0.2)
    eL = i["yt_left"] - y
    # the left wheel's first-order distance cos δ Δz + (e cos δ − r sin δ) Δφ kept at zero
    aL = np.array([np.cos(i["delta_left"]),
                   eL * np.cos(i["delta_left"]) - i["r_left"] * np.sin(i["delta_left"])])
    dphi = 0.01
    dz = -aL[1] / aL[0] * dphi
    start = pose(tab, y, -4e-5, 0.0)
    moved = pose(tab, y, -4e-5 + dz, dphi)
    pen0, pen1 = element_penetrations(params, start), element_penetrations(params, moved)
    assert np.all(np.abs(pen1 - pen0) < 1e-3)
    exact = exact_penetration(g, 1, moved[1], moved[2], moved[3])
    assert exact > 5e-3 and exact > 10 * pen1[1]
    d = tangential_offsets(params, 0.0, moved)
    assert abs(d[1]) > OFFSET_LIMIT
    assert np.all(np.abs(tangential_offsets(params, 0.0, start)) < 1e-4)


def test_the_event_is_the_margin_to_the_limit():
    """On the cone wheelset of validation/klingel.py at its start (0.1 mm into the rails) the
    offsets are the approach times sin λ, so the event value is the limit to 1e-5 m; a roll of
    0.02 rad about the axle moves both contacts by (r cos λ + e0 sin λ) Δφ ≈ 9.9 mm along the
    treads: below zero."""
    lam = 0.05
    params = contact.cone_params(lam, r0=0.46, e0=0.75, rail_crown_radius=0.3, E=2.1e11,
                                 nu=0.28, mu=0.4, damping=1e5)
    s = klingel.wheelset(params, 10.0, 0.0)
    ev = validity_event(s, "contact")
    lam0 = np.zeros(s.n_constraints)
    assert ev.fun(0.0, s.q0, s.v0, lam0) == pytest.approx(OFFSET_LIMIT, abs=1e-5)
    q = s.q0.copy()
    k = s.coordinate_names()["q"].index("wheelset.e0")
    half = 0.5 * 0.02
    q[k:k + 4] = (np.cos(half), np.sin(half), 0.0, 0.0)
    assert ev.fun(0.0, q, s.v0, lam0) == pytest.approx(
        OFFSET_LIMIT - (0.46 * np.cos(lam) + 0.75 * np.sin(lam)) * 0.02, abs=2e-5)
    with pytest.raises(ValueError, match="limit"):
        validity_event(s, "contact", limit=-1.0)


def test_run_offsets_finds_the_contacts_and_their_largest_offset():
    """`run_offsets` over a short run of the klingel cone wheelset (started 1 mm off centre):
    the one wheelset_contact element is found by its function, and its largest |d_t| is the
    largest of `tangential_offsets` at the output points, below the limit."""
    import fmbs
    from fmbs.forces.bushing import relative_frame_coordinates
    from wheelrail.contact_validity import run_offsets

    params = contact.cone_params(0.05, r0=0.46, e0=0.75, rail_crown_radius=0.3, E=2.1e11,
                                 nu=0.28, mu=0.4, damping=1e5)
    s = klingel.wheelset(params, 10.0, 0.001)
    res = fmbs.simulate(s, 0.02, rtol=1e-6, atol=1e-8, dt_out=0.005)
    found = run_offsets(s, res)
    assert list(found) == ["contact"]
    _, _, p, mi, mj = contact._element(s, "contact")
    x, xd, best = np.zeros(6), np.zeros(9), 0.0
    for i, t in enumerate(res.t):
        s._kinematics(res.q[i], res.v[i], t)
        relative_frame_coordinates(mi, mj, s._mP, s._mA, s._mV, s._mW, x, xd)
        best = max(best, np.abs(tangential_offsets(p, t, x, xd)).max())
    assert found["contact"]["max_m"] == best and 0 < best < OFFSET_LIMIT
