"""Wheelsets on curved and canted track: the contact element on a track frame
(wheelrail/track_frame.py) that follows the centre line at speed V."""

import numpy as np
import pytest

import fmbs
from tests.wheelrail.test_contact_element import (
    E0,
    R0,
    cone_params,
    kinematic_wavelength,
    wheelset_model,
)
from wheelrail import contact
from wheelrail.contact_channels import add_contact
from wheelrail.track import Curve, Straight, Track, Transition
from wheelrail.track_frame import add_track_frame, frame_motion


def recorded(res, element="contact"):
    """The channels the contact element recorded during the run, by suffix (wheel_load,
    lateral_force, ...: wheelrail/contact_channels.py)."""
    prefix = f"force/{element}/"
    return {name[len(prefix):]: res.channel(name) for name in res.names()
            if name.startswith(prefix)}


LAM = 0.05
MASS = 1500.0
LOAD = 100e3
#: weak lateral suspension of the Klingel model; a yaw stiffness to the (radial) track frame
#: does not change the pure-rolling position in a curve but damps the kinematic oscillation
SUSPENSION_K = (1e7, 1e4, 0, 0, 0, 5e6)
SUSPENSION_C = (1e4, 1e5, 0, 0, 0, 1e5)


def cone_table(lam, creep="linear", track_frame=None, irregularities=None):
    """The cone table of test_contact_element.cone_params, optionally with a track frame."""
    return cone_params(lam, creep, irregularities, track_frame=track_frame)


def track_model(track, V, t_end, *, y0=0.0, creep="linear", stiffness=(1e7, 1e4, 0, 0, 0, 1e3),
                damping=(1e4, 0, 0, 0, 0, 0), normal_load=False):
    """A wheelset on a suspension to a track frame running along ``track`` at V from s = 0.
    The 100 kN load acts vertically in the world, or (``normal_load``) along the track normal
    as a preload of the suspension (so it adds no lateral force in cant)."""
    m = fmbs.Model("wheelset_on_track", gravity=(0, 0, -9.81))
    frame, motion = add_track_frame(m, track, V, t_end=t_end, height=R0)
    tp = track(0.0)
    R = tp.R_WT[0]
    ws = m.add_body("wheelset", mass=MASS, inertia=(800.0, 100.0, 800.0), spin_axis="y",
                    position=tp.p_WT[0] + R @ (0.0, y0, R0 - 1e-4), orientation=R,
                    velocity=R @ (V, 0.0, 0.0),
                    angular_velocity=R @ (0.0, V / R0, V * tp.kappa[0]))
    c = ws.add_marker("c")
    m.add_bushing("suspension", frame.marker("contact"), c, stiffness=stiffness,
                  damping=damping, preload=(0, 0, LOAD, 0, 0, 0) if normal_load else None)
    if not normal_load:
        m.add_force("load", c, force=(0, 0, -LOAD))
    add_contact(m, "contact", frame.marker("contact"), c, cone_table(LAM, creep, motion))
    return m.finalize(keep=("wheelset",))


def test_pack_without_frame_is_unchanged_and_frame_block_is_checked():
    """No `track_frame`: the parameters are those of the existing element, bit for bit; with
    one, the header slot p[14] points at the block, the table and `evaluate` at t = 0 with the
    frame at rest on straight track give the same forces as without it."""
    np.testing.assert_array_equal(cone_table(LAM), cone_params(LAM))
    track = Track([Straight(100.0)])
    fm = frame_motion(track, 10.0, t_end=5.0, height=R0)
    p = cone_table(LAM, track_frame=fm)
    assert p[14] == cone_params(LAM).size and p[13] == 0
    np.testing.assert_array_equal(p[:int(p[14])][15:], cone_params(LAM)[15:])
    x = np.array([0.0, 0.002, -1e-4, 0.0, 0.0, 0.001])
    xd = np.zeros(9)
    xd[7] = 10.0 / R0
    ref_w, ref = np.zeros(6), np.zeros((2, contact.N_OUT))
    v_abs = xd.copy()
    v_abs[0] = 10.0  # the ground-marker element sees the forward speed in xd
    contact.evaluate(x, v_abs, cone_params(LAM), ref_w, ref)
    w, out = np.zeros(6), np.zeros((2, contact.N_OUT))
    contact.evaluate_at(1.0, x, xd, p, w, out, 0.0)  # N_rigid: see contact.evaluate
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(w, ref_w, rtol=1e-12, atol=1e-9)
    with pytest.raises(TypeError, match="FrameMotion"):
        cone_table(LAM, track_frame=(10.0, 0.0))
    with pytest.raises(ValueError, match="outside the track"):
        frame_motion(track, 10.0, t_end=20.0, height=R0)


def test_irregularities_are_looked_up_at_the_wheelset_track_coordinate():
    """With a track frame the wheelset's track coordinate is s0 + V t + x[0]: a rail-height
    ramp (z' = 1e-3 on both rails) evaluated by the frame element at t = 2 s, x[0] = 0.3 m
    (s = 5 + 10·2 + 0.3) gives the same normal forces and creepages as the ground-marker element
    at x[0] = 25.3 m moving at 10 m/s (1e-9 relative: the same lookup and the same speed)."""
    from wheelrail.irregularities import RAIL_CHANNELS, IrregularityProfile

    values = np.zeros((100, 4))
    values[:, 0] = values[:, 1] = 1e-3 * np.arange(100)
    irr = IrregularityProfile(0.0, 1.0, values, RAIL_CHANNELS)
    track = Track([Straight(100.0)])
    fm = frame_motion(track, 10.0, s0=5.0, t_end=5.0, height=R0)
    p_frame = cone_table(LAM, track_frame=fm, irregularities=irr)
    p_ground = cone_table(LAM, irregularities=irr)
    x = np.array([0.3, 0.001, 0.0253 - 1e-4, 0.0, 0.0, 0.0])
    xd = np.zeros(9)
    xd[7] = 10.0 / R0
    out, ref = np.zeros((2, contact.N_OUT)), np.zeros((2, contact.N_OUT))
    contact.evaluate_at(2.0, x, xd, p_frame, np.zeros(6), out, 0.0)
    x_ground, xd_ground = x.copy(), xd.copy()
    x_ground[0] = 25.3
    xd_ground[0] = 10.0
    contact.evaluate(x_ground, xd_ground, p_ground, np.zeros(6), ref)
    assert ref[0, 0] > 0
    np.testing.assert_allclose(out, ref, rtol=1e-9, atol=1e-12)


def test_straight_track_frame_matches_ground_track():
    """Klingel run of test_contact_element at 20 m/s (Kalker linear), once with the track
    marker on the ground and once on a track frame on straight track: the lateral motions agree
    to 1e-6 m (measured 6e-8 m: the same equations in other coordinates, to the integrator's
    tolerance) and the wavelengths to 0.5 % (measured 1e-6)."""
    V = 20.0
    t_end = 40.0 / V
    s_ref = wheelset_model(cone_params(LAM), V, 0.003)
    ref = fmbs.simulate(s_ref, t_end, rtol=1e-6, atol=1e-8, dt_out=0.002)
    # the drivers hold the end pose after the frame's t_end: give it a margin
    s = track_model(Track([Straight(200.0)]), V, t_end + 0.5, y0=0.003)
    res = fmbs.simulate(s, t_end, rtol=1e-6, atol=1e-8, dt_out=0.002)
    y_ref = ref.q[:, 7 * s_ref.body_names.index("wheelset") + 1]
    y = res.q[:, 7 * s.body_names.index("wheelset") + 1]
    assert np.abs(y - y_ref).max() < 1e-6
    L_ref, _ = kinematic_wavelength(s_ref, ref, V)
    L, amp = kinematic_wavelength(s, res, V)
    assert L == pytest.approx(L_ref, rel=5e-3)
    assert 0.0025 < amp < 0.0035


@pytest.mark.parametrize("creep", ["linear", "fastsim"])
def test_steady_curving_lateral_force_balance(creep):
    """Left curve R = 1000 m with 100 mm cant (phi = -0.0667 rad) at 30 m/s: 38 mm cant
    deficiency (a_q = V²/R cos phi + g sin phi = 0.244 m/s²). After 6 s the wheelset runs
    steadily in the track frame, so the lateral forces on it in track axes balance its
    centripetal acceleration: sum of wheel Y (creep and normal-force components,
    recorded channels) + suspension − m g sin phi = m V²/R cos phi. Measured residual
    3e-4 of m V²/R; asserted 1 %. The rails push inwards (ΣY > 0) and the wheelset sits on the
    outer side (y < 0), near its pure-rolling offset."""
    V, radius, cant = 30.0, 1000.0, 0.1
    track = Track([Curve(300.0, radius, cant=cant)])
    t_end = 6.0
    s = track_model(track, V, t_end + 0.5, creep=creep, stiffness=SUSPENSION_K,
                    damping=SUSPENSION_C, normal_load=True)
    res = fmbs.simulate(s, t_end, rtol=1e-6, atol=1e-8, dt_out=0.01)
    out = recorded(res)
    assert all(np.all(np.isfinite(v)) for v in out.values())
    y = out["lateral_displacement"]
    y_dot = np.gradient(y, res.t)
    phi = float(track(0.0).phi[0])
    sum_Y = out["lateral_force"][-1].sum()
    F_suspension = -SUSPENSION_K[1] * y[-1] - SUSPENSION_C[1] * y_dot[-1]
    F_gravity = -MASS * 9.81 * np.sin(phi)
    m_a = MASS * V**2 / radius * np.cos(phi)
    assert sum_Y > 0 and y[-1] < 0
    assert abs(sum_Y + F_suspension + F_gravity - m_a) < 0.01 * m_a
    assert abs(y_dot[-10:]).max() < 1e-4  # steady (the kinematic mode has died out)


def test_pure_rolling_offset_in_a_curve():
    """Free-wheelset curving (Wickens; e.g. Iwnicki, Handbook of Railway Vehicle Dynamics,
    ch. 'Wheel–rail contact'): on a cone λ in a curve of radius R with no lateral force, the
    wheelset shifts outwards until the rolling-radius difference 2 λ y matches the path
    difference of the two wheels, y = r0 e0 / (λ R) (here 6.90 mm; exact for this cone table,
    whose contact points stay at ±e0 on the rails: r_R/r_L = (1 + e0/R)/(1 − e0/R)).
    Left curve R = 1000 m, no cant, 5 m/s (centrifugal force 38 N against a 1e4 N/m lateral
    spring and creep coefficients of ~1e7 N): after 20 s the offset is within 1 % of it
    (measured −0.15 %: spin creep and the weak spring). The yaw stiffness acts relative to the
    radial track frame, so it does not oppose the radial position."""
    V, radius = 5.0, 1000.0
    track = Track([Curve(200.0, radius)])
    t_end = 20.0
    s = track_model(track, V, t_end + 0.5, stiffness=SUSPENSION_K, damping=SUSPENSION_C,
                    normal_load=True)
    res = fmbs.simulate(s, t_end, rtol=1e-6, atol=1e-8, dt_out=0.05)
    y = res.channel("force/contact/lateral_displacement")
    assert y[-1] == pytest.approx(-R0 * E0 / (LAM * radius), rel=0.01)
    assert np.ptp(y[-40:]) < 1e-6


def test_clothoid_into_canted_curve():
    """Straight, 100 m clothoid (curvature and cant ramps) and a 1000 m curve with 100 mm
    cant at 30 m/s: no NaN; at every accepted step the track frame's origin stays within
    1e-6 m of the Track's centre line (the frame's cubic splines every 0.25 m of track) and its
    axes within 1e-6 of R_WT (measured ~5e-7 at the cant-ramp kinks, which the C² splines
    round off over ~0.1 m); in the curve the wheelset settles near its steady offset (as in
    the steady-curving test)."""
    V = 30.0
    track = Track([Straight(30.0), Transition(100.0, radius_end=1000.0, cant_end=0.1),
                   Curve(300.0, 1000.0, cant=0.1)])
    t_end = 7.0
    s = track_model(track, V, t_end + 0.5, stiffness=SUSPENSION_K, damping=SUSPENSION_C,
                    normal_load=True)
    res = fmbs.simulate(s, t_end, rtol=1e-6, atol=1e-8)
    assert np.all(np.isfinite(res.q)) and np.all(np.isfinite(res.v))
    tp = track(V * res.t)
    assert s.frame_names == ["track_frame"]
    origin, R = [], []
    for i, t in enumerate(res.t):
        s._kinematics(res.q[i], res.v[i], t)
        origin.append(s._frames[0, :3].copy())
        R.append(s._frames[0, 3:12].reshape(3, 3).copy())
    np.testing.assert_allclose(np.array(origin), tp.p_WT, rtol=0, atol=1e-6)
    assert np.abs(np.array(R) - tp.R_WT).max() < 1e-6
    out = recorded(res)
    assert all(np.all(np.isfinite(v)) for v in out.values())
    y = out["lateral_displacement"]
    assert np.all(np.abs(y) < 0.012)
    assert y[-1] == pytest.approx(-R0 * E0 / (LAM * 1000.0), rel=0.03)


@pytest.fixture(scope="module")
def s1002_table():
    from wheelrail import geometry, profiles

    g = geometry.WheelsetGeometry(profiles.s1002(), profiles.uic60_1in40(), gauge=1.435)
    return geometry.contact_table(g, y_max=0.012, n=241)


def s1002_model(table, track, V, t_end):
    m = fmbs.Model("s1002_on_track", gravity=(0, 0, -9.81))
    frame, motion = add_track_frame(m, track, V, t_end=t_end, height=R0)
    tp = track(0.0)
    R = tp.R_WT[0]
    ws = m.add_body("wheelset", mass=MASS, inertia=(800.0, 100.0, 800.0), spin_axis="y",
                    position=tp.p_WT[0] + R @ (0.0, 0.0, R0 - 1e-4), orientation=R,
                    velocity=R @ (V, 0.0, 0.0),
                    angular_velocity=R @ (0.0, V / R0, V * tp.kappa[0]))
    c = ws.add_marker("c")
    m.add_bushing("suspension", frame.marker("contact"), c, stiffness=SUSPENSION_K,
                  damping=SUSPENSION_C, preload=(0, 0, LOAD, 0, 0, 0))
    add_contact(m, "contact", frame.marker("contact"), c,
                contact.pack_table(table, mu=0.4, damping=1e5, track_frame=motion))
    return m.finalize(keep=("wheelset",))


@pytest.mark.parametrize("V, radius, cant", [(30.0, 1000.0, 0.1), (5.0, 1000.0, 0.0)])
def test_s1002_steady_curving(s1002_table, V, radius, cant):
    """S1002 on UIC60 1:40 (FASTSIM), left curves of 1000 m after 6 s. At 30 m/s with 100 mm
    cant the lateral force balance holds as for the cone (measured 2e-5 of m V²/R; asserted
    1 %; y = −0.83 mm). At 5 m/s without cant the wheelset steers radially by its rolling-radius
    difference: r_L/r_R = (1 − y_L/R)/(1 − y_R/R) with y_L, y_R the contact points' lateral
    track positions (pure rolling at yaw rate V/R): 1 − r_L/r_R within 3 % of it (measured
    1.3 %; the rest is the ±1e-5 longitudinal creepage that carries the 13 N spring force and
    the spin), while a wheelset held straight would need |ν_x| = e0/R = 7.5e-4."""
    track = Track([Curve(300.0, radius, cant=cant)])
    s = s1002_model(s1002_table, track, V, 6.5)
    res = fmbs.simulate(s, 6.0, rtol=1e-6, atol=1e-8, dt_out=0.01)
    out = recorded(res)
    assert all(np.all(np.isfinite(v)) for v in out.values())
    y = out["lateral_displacement"]
    y_dot = np.gradient(y, res.t)
    phi = float(track(0.0).phi[0])
    F = (out["lateral_force"][-1].sum() - SUSPENSION_K[1] * y[-1] - SUSPENSION_C[1] * y_dot[-1]
         - MASS * 9.81 * np.sin(phi))
    m_a = MASS * V**2 / radius * np.cos(phi)
    assert abs(F - m_a) < 0.01 * m_a
    assert y[-1] < 0
    if cant == 0.0:
        y_L, y_R = y[-1] + out["contact_position"][-1]
        r_L, r_R = out["rolling_radius"][-1]
        pure = 1 - (1 - y_L / radius) / (1 - y_R / radius)
        assert 1 - r_L / r_R == pytest.approx(pure, rel=0.03)
        assert np.abs(out["longitudinal_creepage"][-1]).max() < 5e-5
