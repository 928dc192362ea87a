"""The wheelset contact element in the multibody core (wheelrail/contact.py)."""

import numpy as np
import pytest

import fmbs
from validation import klingel
from wheelrail import contact
from wheelrail.contact_channels import add_rigid_contact
from wheelrail.irregularities import RAIL_CHANNELS, IrregularityProfile

R0, E0 = 0.46, 0.75  # nominal rolling radius, half the contact-point distance [m]


def cone_params(lam, creep="linear", irregularities=None, **kw):
    """Conical wheels (cone angle λ) on knife-edge rails at ±e0 (wheelrail.contact.cone_params)
    with the Hertz curvatures of a 0.46 m wheel on a 0.3 m rail crown."""
    return contact.cone_params(lam, r0=R0, e0=E0, rail_crown_radius=0.3, E=2.1e11, nu=0.28,
                               mu=0.4, damping=1e5, creep=creep, irregularities=irregularities,
                               **kw)


def wheelset_model(params, V, y0):
    """A wheelset (spin cyclic) on a weak lateral/yaw suspension to a frame driven at V
    (validation/klingel.py)."""
    return klingel.wheelset(params, V, y0)


def kinematic_wavelength(system, res, V):
    y = res.q[:, 7 * system.body_names.index("wheelset") + 1]
    i = np.flatnonzero(y[:-1] * y[1:] < 0)
    tz = res.t[i] - y[i] * (res.t[i + 1] - res.t[i]) / (y[i + 1] - y[i])
    return 2 * V * np.mean(np.diff(tz)), np.abs(y).max()


@pytest.mark.parametrize("V, creep", [(3.0, "linear"), (20.0, "linear"), (20.0, "fastsim")])
def test_cone_wheelset_runs_at_the_kinematic_wavelength(V, creep):
    """Klingel: L = 2π √(r0 e0 / λ). The roll of the wheelset moves the contact points
    laterally by φ̇ r0 with φ = λ y / e0, so pure rolling gives ẏ (1 + λ r0 / e0) = V ψ and
    L = 2π √(r0 e0 / λ) √(1 + λ r0 / e0) (1.5 % longer at λ = 0.05; Klingel's formula
    neglects it). Measured: within 0.2 % of the corrected value at 3 and 20 m/s (the weak
    suspension and the wheelset's inertia hardly matter), with Kalker's linear creep and
    with FASTSIM (10 × 20); asserted 0.5 %."""
    lam = 0.05
    s = wheelset_model(cone_params(lam, creep), V, 0.003)
    res = fmbs.simulate(s, 40.0 / V, rtol=1e-6, atol=1e-8, dt_out=0.002 * 20 / V)
    L, amp = kinematic_wavelength(s, res, V)
    klingel = 2 * np.pi * np.sqrt(R0 * E0 / lam)
    assert L == pytest.approx(klingel * np.sqrt(1 + lam * R0 / E0), rel=5e-3)
    assert 0.0025 < amp < 0.0035  # a kinematic oscillation keeps its amplitude


def test_static_load_and_outputs():
    """At rest the two wheels carry the weight and the load (Q = (m g + 100 kN) / 2 each,
    1e-6), with no creep force."""
    params = cone_params(0.05)
    s = wheelset_model(params, 0.0, 0.0)
    eq = fmbs.static_equilibrium(s)
    b = s.body_names.index("wheelset")
    x = np.zeros(6)
    x[:3] = eq.q[7 * b:7 * b + 3] - (0, 0, R0)
    out = np.zeros((2, contact.N_OUT))
    w = np.zeros(6)
    contact.evaluate(x, np.zeros(9), params, w, out)
    Q = (1500.0 * 9.81 + 100e3) / 2
    np.testing.assert_allclose(out[:, 13], Q, rtol=1e-6)
    np.testing.assert_allclose(out[:, 1:3], 0.0, atol=1e-6)


def test_wheel_lift_gives_zero_force_not_nan():
    params = cone_params(0.05)
    out = np.zeros((2, contact.N_OUT))
    w = np.zeros(6)
    x = np.array([0.0, 0.0, 0.01, 0.0, 0.0, 0.0])  # 10 mm above the rails
    contact.evaluate(x, np.zeros(9), params, w, out)
    assert np.all(w == 0.0) and np.all(np.isfinite(out))
    with pytest.raises(ValueError, match="uniformly spaced"):
        contact.pack(np.array([0.0, 1.0, 3.0]), np.zeros((3, 8)), np.zeros((3, 8)),
                     np.zeros(3), np.zeros(3), E=2.1e11, nu=0.28, mu=0.4, damping=0.0)


def test_nadal_limit_and_wheel_load_channels():
    """Nadal: 1.2 at δ = 70°, μ = 0.36 (Nadal's formula, to 3 digits); the per-wheel
    channels of a run carry the static load on both wheels."""
    assert contact.nadal_limit(np.radians(70.0), 0.36) == pytest.approx(1.2, abs=5e-3)
    params = cone_params(0.05, "fastsim")
    s = wheelset_model(params, 10.0, 0.002)
    res = fmbs.simulate(s, 0.5, rtol=1e-6, atol=1e-8, dt_out=0.1)
    Q = (1500.0 * 9.81 + 100e3) / 2
    load = res.channel("force/contact/wheel_load")
    assert np.all(np.abs(load[1:].sum(axis=1) / (2 * Q) - 1) < 0.05)
    assert np.all(np.isfinite(res.channel("force/contact/y_over_q")))
    assert res.channel("force/contact/lateral_displacement")[0] == pytest.approx(0.002, abs=1e-4)


def test_rail_irregularities_move_the_contact():
    """Rails raised by h or laterally shifted by d: the wheelset moved with them (z + h;
    y + d) sees the same normal forces as on perfect track (1e-9 relative). Rails
    cross-levelled by ±c/2 and the wheelset rolled by φ = c / (2 e0): the contact points
    follow the rails vertically but the roll also moves them laterally by r φ, so each
    penetration changes by s r φ sin δ (s = +1 left; 1e-12 m). A lateral rail slope y' at
    speed V gives the lateral creepage −y' cos δ."""

    def forces(channels, x, xd=None):
        irr = IrregularityProfile(-20.0, 1.0, np.tile(channels, (40, 1)), RAIL_CHANNELS)
        p = cone_params(0.05, irregularities=irr)
        out = np.zeros((2, contact.N_OUT))
        contact.evaluate(np.asarray(x, float), np.zeros(9) if xd is None else xd, p,
                         np.zeros(6), out)
        return out

    pen = -1e-4
    ref = forces([0, 0, 0, 0], [0, 0, pen, 0, 0, 0])
    assert ref[0, 0] > 0
    for ch, x in (([0.002, 0.002, 0, 0], [0, 0, pen + 0.002, 0, 0, 0]),
                  ([0, 0, 0.003, 0.003], [0, 0.003, pen, 0, 0, 0])):
        np.testing.assert_allclose(forces(ch, x)[:, 0], ref[:, 0], rtol=1e-9)
    phi = 0.002 / (2 * E0)
    rolled = forces([0.001, -0.001, 0, 0], [0, 0, pen, phi, 0, 0])
    shift = R0 * phi * np.sin(0.05)
    np.testing.assert_allclose(rolled[:, 9] - ref[:, 9], [shift, -shift], atol=1e-12)
    # lateral slope y' = 1e-3 of both rails (alignment ramp) at V = 10 m/s
    values = np.zeros((40, 4))
    values[:, 2] = values[:, 3] = 1e-3 * (np.arange(40) - 20.0)
    irr = IrregularityProfile(-20.0, 1.0, values, RAIL_CHANNELS)
    p = cone_params(0.05, irregularities=irr)
    out = np.zeros((2, contact.N_OUT))
    xd = np.zeros(9)
    xd[0] = 10.0
    xd[7] = 10.0 / R0  # rolling
    contact.evaluate(np.array([0.0, 0.0, pen, 0, 0, 0]), xd, p, np.zeros(6), out)
    np.testing.assert_allclose(out[:, 4], -1e-3 * np.cos(0.05), rtol=1e-6)


def test_leaving_the_table_stops_the_run_with_an_event():
    """A wheelset pushed sideways by 60 kN runs off the ±20 mm table: the terminal event
    stops the run there instead of going on with clamped geometry."""
    m = fmbs.Model("push", gravity=(0, 0, -9.81))
    ws = m.add_body("wheelset", mass=1500.0, inertia=(800.0, 100.0, 800.0), spin_axis="y",
                    position=(0, 0, R0 - 1e-4), free=True)
    c = ws.add_marker("c")
    m.add_force("load", c, force=(0, 60e3, -100e3))
    m.add_user_force("contact", m.ground.add_marker("track", position=(0, 0, R0)), c,
                     contact.wheelset_contact, params=cone_params(0.05))
    s = m.finalize(keep=("wheelset",))
    ev = contact.table_limit_event(s, "contact", margin=0.001)
    res = fmbs.simulate(s, 2.0, rtol=1e-6, atol=1e-8, events=[ev])
    assert res.info["events"] and res.t[-1] < 2.0
    y = res.q[-1, 1]
    assert y == pytest.approx(0.019, abs=2e-4)


def test_the_table_limit_is_relative_to_the_rails():
    """Rails shifted 15 mm to the left (an alignment deviation): a wheelset 16 mm left of the
    track marker is 1 mm from the rails' centre, 19 mm inside the ±20 mm table (the event
    value); a wheelset on the track marker is 5 mm from the table's right end."""
    values = np.zeros((40, 4))
    values[:, 2] = values[:, 3] = 0.015
    irr = IrregularityProfile(-20.0, 1.0, values, RAIL_CHANNELS)
    m = fmbs.Model("shifted", gravity=(0, 0, -9.81))
    ws = m.add_body("wheelset", mass=1500.0, inertia=(800.0, 100.0, 800.0), spin_axis="y",
                    position=(0, 0.016, R0), free=True)
    c = ws.add_marker("c")
    m.add_user_force("contact", m.ground.add_marker("track", position=(0, 0, R0)), c,
                     contact.wheelset_contact, params=cone_params(0.05, irregularities=irr))
    s = m.finalize(keep=("wheelset",))
    ev = contact.table_limit_event(s, "contact")
    assert ev.fun(0.0, s.q0, s.v0, np.zeros(0)) == pytest.approx(0.019, abs=1e-12)
    q = s.q0.copy()
    q[1] = 0.0
    assert ev.fun(0.0, q, s.v0, np.zeros(0)) == pytest.approx(0.005, abs=1e-12)


def test_two_point_contact_on_s1002():
    """S1002 on UIC60 1:40: where the table has a second contact on the left wheel (tread and
    flange root, wheelrail/geometry.py) within 20 µm, a wheelset pressed 0.1 mm carries load on
    both; on the tread alone (y = 1 mm) the second contact carries nothing."""
    from wheelrail import geometry, profiles

    g = geometry.WheelsetGeometry(profiles.s1002(), profiles.uic60_1in40())
    tab = geometry.contact_table(g, y_max=0.008, n=81)
    params = contact.pack_table(tab, mu=0.4, damping=0.0)
    two = np.flatnonzero((tab.n_left >= 2) & (tab.gap2_left < 2e-5) & (tab.y > 0.002))
    assert two.size
    out = np.zeros((2, contact.N_OUT))
    for y, expect_second in ((tab.y[two[0]], True), (0.001, False)):
        z0 = np.interp(y, tab.y, tab.z)
        x = np.array([0.0, y, z0 - 1e-4, np.interp(y, tab.y, tab.roll), 0.0, 0.0])
        contact.evaluate(x, np.zeros(9), params, np.zeros(6), out)
        assert out[0, 0] > 0 and np.all(np.isfinite(out))
        assert (out[0, 14] > 0) == expect_second


def test_flexible_track_under_the_wheelset():
    """Track flexibility as in GEARBODIES D4.2 §5.3.3: a track body under the wheelset on springs of
    44 kN/mm vertical and 18 kN/mm lateral per rail (TrackFlexibility) carries the contact
    forces; at rest it sinks by Q_total / (2 · 44 kN/mm) (1e-6 relative)."""
    from wheelrail.track import TrackFlexibility

    tf = TrackFlexibility()
    m = fmbs.Model("flexible_track", gravity=(0, 0, -9.81))
    track = m.add_body("track", mass=1.0, inertia=(0.1, 0.1, 0.1), position=(0, 0, R0))
    ws = m.add_body("wheelset", mass=1500.0, inertia=(800.0, 100.0, 800.0), spin_axis="y",
                    position=(0, 0, R0 - 1e-4))
    c = ws.add_marker("c")
    m.add_force("load", c, force=(0, 0, -100e3))
    k_rail = (2 * tf.k_lateral, 2 * tf.k_lateral, 2 * tf.k_vertical, 1e9, 1e9, 1e9)
    c_rail = (2 * tf.c_lateral, 2 * tf.c_lateral, 2 * tf.c_vertical, 0, 0, 0)
    m.add_bushing("ballast", m.ground.add_marker("bed", position=(0, 0, R0)),
                  track.add_marker("bed"), stiffness=k_rail, damping=c_rail)
    m.add_bushing("guide", m.ground.add_marker("g", position=(0, 0, R0)), c,
                  stiffness=(1e7, 1e4, 0, 0, 0, 1e3), damping=(0, 0, 0, 0, 0, 0))
    m.add_user_force("contact", track.add_marker("top"), c, contact.wheelset_contact,
                     params=cone_params(0.05))
    s = m.finalize()
    eq = fmbs.static_equilibrium(s)
    sink = R0 - eq.q[7 * s.body_names.index("track") + 2]
    Q_total = 1500.0 * 9.81 + 100e3 + 1.0 * 9.81
    assert sink == pytest.approx(Q_total / (2 * tf.k_vertical), rel=1e-6)


def test_one_rail_body_under_each_wheel():
    """GEARBODIES D4.2 §5.3.3 per rail: a rail body under each wheel on 44 kN/mm vertical and
    18 kN/mm lateral springs, with a one-wheel element each (``wheels="left"/"right"``). A roll
    moment of 5 kN m on the wheelset unloads the left wheel; each rail sinks by its own wheel
    load / 44 kN/mm (1e-5: the stiff rotational pad springs carry a few 1e-6 of it) and the
    loads add up to the weight (1e-5: the rolled guide bushing carries a few 1e-6)."""
    from wheelrail.track import TrackFlexibility

    tf = TrackFlexibility()
    m = fmbs.Model("two_rails", gravity=(0, 0, -9.81))
    ws = m.add_body("wheelset", mass=1500.0, inertia=(800.0, 100.0, 800.0), spin_axis="y",
                    position=(0, 0, R0 - 1e-4))
    c = ws.add_marker("c")
    m.add_force("load", c, force=(0, 0, -100e3), torque=(5e3, 0, 0))
    m.add_bushing("guide", m.ground.add_marker("g", position=(0, 0, R0)), c,
                  stiffness=(1e7, 1e8, 0, 0, 0, 1e3), damping=(0, 0, 0, 0, 0, 0))
    for side in ("left", "right"):
        rail = m.add_body(f"rail_{side}", mass=1.0, inertia=(0.1, 0.1, 0.1), position=(0, 0, R0))
        m.add_bushing(f"pad_{side}", m.ground.add_marker(f"bed_{side}", position=(0, 0, R0)),
                      rail.add_marker("bed"),
                      stiffness=(1e9, tf.k_lateral, tf.k_vertical, 1e9, 1e9, 1e9),
                      damping=(0, tf.c_lateral, tf.c_vertical, 0, 0, 0))
        m.add_user_force(f"contact_{side}", rail.add_marker("top"), c, contact.wheelset_contact,
                         params=cone_params(0.05, wheels=side))
    s = m.finalize()
    eq = fmbs.static_equilibrium(s)
    Q = {}
    for side in ("left", "right"):
        sink = R0 - eq.q[7 * s.body_names.index(f"rail_{side}") + 2]
        Q[side] = eq.channels[f"force/contact_{side}/wrench"][2]  # on the wheelset, up
        assert sink * tf.k_vertical == pytest.approx(Q[side] + 9.81, rel=1e-5)
    assert Q["left"] + Q["right"] == pytest.approx(1500.0 * 9.81 + 100e3, rel=1e-5)
    assert Q["left"] < Q["right"] - 5e3


def rigid_cone_params(lam, creep="linear", mu=0.4):
    """The cone of ``cone_params`` as a rigid (constraint) contact, one element per wheel."""
    return {side: contact.cone_params(lam, r0=R0, e0=E0, rail_crown_radius=0.3, E=2.1e11,
                                      nu=0.28, mu=mu, damping=0.0, creep=creep, wheels=side,
                                      normal="constraint")
            for side in ("left", "right")}


def test_rigid_contact_runs_at_the_kinematic_wavelength_of_the_elastic_one():
    """Normal contact as a constraint (``contact_channels.add_rigid_contact``): the cone
    wheelset at 10 m/s, started on both rails at y0 = 3 mm, runs at the corrected Klingel wavelength
    (0.5 %; measured +0.12 %, the same as the elastic contact to 2e-5) with both wheels in
    contact throughout, and needs fewer steps than the stiff elastic contact."""
    lam, V, y0 = 0.05, 10.0, 0.003
    s = klingel.wheelset(rigid_cone_params(lam), V, y0, rigid=True, roll0=lam * y0 / E0)
    res = fmbs.simulate(s, 4.0, rtol=1e-6, atol=1e-8, dt_out=0.002)
    assert [d["state"] for d in res.info["switches"]] == ["closed", "closed"]
    L, amp = kinematic_wavelength(s, res, V)
    klingel_corrected = 2 * np.pi * np.sqrt(R0 * E0 / lam) * np.sqrt(1 + lam * R0 / E0)
    assert L == pytest.approx(klingel_corrected, rel=5e-3)
    se = wheelset_model(cone_params(lam), V, y0)
    re = fmbs.simulate(se, 4.0, rtol=1e-6, atol=1e-8, dt_out=0.002)
    assert L == pytest.approx(kinematic_wavelength(se, re, V)[0], rel=1e-3)
    assert res.info["stats"]["n_steps"] < re.info["stats"]["n_steps"]
    assert np.all(res.channel("force/contact_left/normal_force")[:, 0] > 0)
    assert np.all(np.isfinite(res.channel("force/contact_left/lateral_creep_force")))


def test_rigid_contact_static_load_and_wheel_lift():
    """At rest each rigid wheel carries N = (m g + 100 kN) / (2 cos λ) (the contact normal is
    tilted by λ; 1e-8). A roll torque M = c t about x then lifts the left wheel when M
    reaches W (e0 − r0 tan λ), the moment of N n about the centre with N cos λ = W on the
    right wheel (1e-4: the stiff lateral guide lets the wheelset shift by µm). Frictionless
    (μ = 0): at standstill the creep forces act as a stiff viscous damper (G a b C22 / v_min
    ≈ 7e7 N s/m) on that µm drift and would add ~1 % to the moment."""
    from fmbs import timefn

    lam = 0.05
    m = fmbs.Model("lift", gravity=(0, 0, -9.81))
    ws = m.add_body("wheelset", mass=1500.0, inertia=(800.0, 100.0, 800.0), spin_axis="y",
                    position=(0, 0, R0))
    c = ws.add_marker("c")
    m.add_bushing("guide", m.ground.add_marker("g", position=(0, 0, R0)), c,
                  stiffness=(1e9, 1e9, 0, 0, 0, 1e9), damping=(1e5, 1e5, 0, 0, 0, 1e5))
    m.add_force("load", c, force=(0, 0, -100e3), torque=(timefn.ramp(2e5), 0, 0))
    add_rigid_contact(m, "contact", m.ground.add_marker("track", position=(0, 0, R0)),
                              c, params=rigid_cone_params(lam, mu=0.0))
    s = m.finalize()
    W = 1500.0 * 9.81 + 100e3
    res = fmbs.simulate(s, 0.5, rtol=1e-8, atol=1e-10, dt_out=1e-3)
    N0 = -res.lam[0, -2:]
    np.testing.assert_allclose(N0, W / (2 * np.cos(lam)), rtol=1e-8)
    sw = res.info["switches"]
    assert [(d["element"], d["state"]) for d in sw[2:3]] == [("contact_left_normal", "open")]
    assert 2e5 * sw[2]["t"] == pytest.approx(W * (E0 - R0 * np.tan(lam)), rel=1e-4)


def test_rigid_contact_needs_one_wheel_per_element():
    with pytest.raises(ValueError, match="one wheel per element"):
        contact.cone_params(0.05, r0=R0, e0=E0, rail_crown_radius=0.3, E=2.1e11, nu=0.28,
                            mu=0.4, damping=0.0, normal="constraint")
    m = fmbs.Model("m", gravity=(0, 0, -9.81))
    ws = m.add_body("ws", mass=1.0, inertia=(1, 1, 1))
    with pytest.raises(ValueError, match="`track_marker` must be a marker or"):
        add_rigid_contact(m, "c", {"left": m.ground.add_marker("t1")}, ws.add_marker("k"),
                                  params=rigid_cone_params(0.05))
    with pytest.raises(ValueError, match="wheels='left', normal='constraint'"):
        add_rigid_contact(m, "c", m.ground.add_marker("t"), ws.add_marker("c"),
                                  params={"left": cone_params(0.05), "right": cone_params(0.05)})


def test_velocity_dependent_friction_in_the_element():
    """Polach's μ(w) = μ0 [(1 − A) e^(−B w) + A] (wheelrail/friction.py) at the slip velocity
    w = V |(ν_x, ν_y)|: a saturated lateral creepage of 0.05 at 10 m/s (w = 0.5 m/s) gives
    |F| = μ(w) N (1e-9; the linear theory is scaled to μN), and A = 1 is constant friction."""
    from wheelrail.friction import ExponentialFriction

    law = ExponentialFriction(mu0=0.4, A=0.4, B=0.6)
    x = np.array([0.0, 0.0, -1e-4, 0, 0, 0])
    xd = np.zeros(9)
    xd[0], xd[1], xd[7] = 10.0, 0.5, 10.0 / R0  # rolling at 10 m/s, sliding sideways
    for mu, expect in ((law, None), (0.4, 0.4)):
        p = contact.cone_params(0.05, r0=R0, e0=E0, rail_crown_radius=0.3, E=2.1e11, nu=0.28,
                                mu=mu, damping=0.0, creep="linear")
        out = np.zeros((2, contact.N_OUT))
        contact.evaluate(x, xd, p, np.zeros(6), out)
        w = 10.0 * np.hypot(out[:, 3], out[:, 4])
        mu_w = law(w) if expect is None else np.full(2, expect)
        np.testing.assert_allclose(np.hypot(out[:, 1], out[:, 2]), mu_w * out[:, 0], rtol=1e-9)
    assert law(0.5) == pytest.approx(0.4 * (0.6 * np.exp(-0.3) + 0.4))
    with pytest.raises(TypeError, match="`mu` must be a number"):
        contact.cone_params(0.05, r0=R0, e0=E0, rail_crown_radius=0.3, E=2.1e11, nu=0.28,
                            mu="dry", damping=0.0)


def test_irregularities_of_the_wrong_kind_name_the_argument():
    from wheelrail.irregularities import IrregularityProfile

    vertical_only = IrregularityProfile(0.0, 0.5, np.zeros((10, 2)), ("z_left", "z_right"))
    with pytest.raises(ValueError, match=r"lacks the rail channels \['y_left', 'y_right'\]"):
        cone_params(0.05, irregularities=vertical_only)
    with pytest.raises(TypeError, match="must be a wheelrail.irregularities.IrregularityProfile"):
        cone_params(0.05, irregularities=np.zeros((10, 4)))


def test_profiles_that_vary_along_the_track():
    """``pack_sections``: cones of λ = 0.05 up to s = 50 m and λ = 0.2 from s = 60 m, blended
    linearly in between. Midway every table entry is the mean (the rolling radius at
    y = 2 mm: r0 + 0.125 y; 1e-12); a wheelset running through at 20 m/s has, before and
    after, the kinematic wavelength of a run on the uniform cone (0.5 %; measured 2e-5)."""
    p1, p2 = cone_params(0.05), cone_params(0.2)
    p = contact.pack_sections([p1, p2], [50.0, 60.0])
    out = np.zeros((2, contact.N_OUT))
    contact.evaluate(np.array([55.0, 0.002, -1e-4, 0, 0, 0]), np.zeros(9), p, np.zeros(6), out)
    assert out[0, 7] == pytest.approx(R0 + 0.125 * 0.002, abs=1e-12)
    V = 20.0
    s = wheelset_model(p, V, 0.003)
    res = fmbs.simulate(s, 140.0 / V, rtol=1e-6, atol=1e-8, dt_out=0.002)
    b = s.body_names.index("wheelset")
    x, y = res.q[:, 7 * b], res.q[:, 7 * b + 1]
    i = np.flatnonzero(y[:-1] * y[1:] < 0)
    xz = np.interp(res.t[i] - y[i] * (res.t[i + 1] - res.t[i]) / (y[i + 1] - y[i]), res.t, x)
    mid = 0.5 * (xz[1:] + xz[:-1])
    for lam, part in ((0.05, mid < 45.0), (0.2, mid > 70.0)):
        su = wheelset_model(cone_params(lam), V, 0.003)
        uniform = kinematic_wavelength(su, fmbs.simulate(su, 50.0 / V, rtol=1e-6, atol=1e-8,
                                                         dt_out=0.002), V)[0]
        assert 2 * np.mean(np.diff(xz)[part]) == pytest.approx(uniform, rel=5e-3)
    with pytest.raises(ValueError, match="differs from params"):
        contact.pack_sections([p1, cone_params(0.2, creep="fastsim")], [0.0, 1.0])
    with pytest.raises(ValueError, match="strictly increasing"):
        contact.pack_sections([p1, p2], [1.0, 1.0])


def test_yaw_moves_the_contact_point_ahead():
    """At a yaw ψ the contact point of a wheel with contact angle δ leads the axle by
    s r tan δ tan ψ (wheelrail/geometry.py). Then the rigid slip of a rolling wheelset at
    the contact lies in the contact plane, and the lateral creepage is −ψ / cos δ (a steep
    contact amplifies it; without the lead it would be −ψ cos δ with a slip velocity along
    the normal). Cone δ = 0.6 rad, ψ = 1 mrad: 1e-4 (the terms left out are O(ψ²))."""
    delta, psi, V = 0.6, 1e-3, 10.0
    p = contact.cone_params(delta, r0=R0, e0=E0, rail_crown_radius=0.3, E=2.1e11, nu=0.28,
                            mu=0.4, damping=0.0, creep="linear")
    out = np.zeros((2, contact.N_OUT))
    xd = np.zeros(9)
    xd[0] = V
    xd[6:9] = (-np.sin(psi) * V / R0, np.cos(psi) * V / R0, 0.0)  # spin about the yawed axle
    contact.evaluate(np.array([0.0, 0.0, -1e-4, 0.0, 0.0, psi]), xd, p, np.zeros(6), out)
    np.testing.assert_allclose(out[:, 4], -psi / np.cos(delta), rtol=1e-4)
