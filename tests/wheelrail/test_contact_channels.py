"""Wheel loads Q, Y, Y/Q and the other contact quantities as output channels of a run
(wheelrail/contact_channels.py), recorded through fmbs's user-force output hook.

References: a cone wheelset (cone angle λ = 0.05, knife-edge rails at ±e0) at rest under the
weight W = m g + 100 kN: each wheel carries Q = W / 2, and the normal force, tilted by λ,
gives Y/Q = tan λ towards the track centre on both wheels (statics); rolling centred, the
contact geometry of the cone (contact points at ±e0, radius r0, angle λ, spin creepage
sin λ / r0)."""

import numpy as np
import pytest

import fmbs
from fmbs import timefn
from wheelrail import contact
from wheelrail.contact_channels import add_contact, add_rigid_contact

R0, E0, LAM = 0.46, 0.75, 0.05
W = 1500.0 * 9.81 + 100e3


def cone(**kw):
    return contact.cone_params(LAM, r0=R0, e0=E0, rail_crown_radius=0.3, E=2.1e11, nu=0.28,
                               mu=0.4, **kw)


def wheelset(add, V, y0, z0):
    """validation/klingel.py's wheelset: 1500 kg, 100 kN load, spin cyclic, on a weak
    lateral/yaw suspension to a frame driven at V; ``add(model, track, centre)`` adds the
    contact."""
    m = fmbs.Model("wheelset", gravity=(0, 0, -9.81))
    frame = m.add_body("frame", mass=1000.0, inertia=(100, 100, 100), position=(0, 0, R0),
                       velocity=(V, 0, 0))
    m.add_prismatic("guide", m.ground.add_marker("g", position=(0, 0, R0), z_axis=(1, 0, 0)),
                    frame.add_marker("g", z_axis=(1, 0, 0)))
    m.add_joint_driver("run", "guide", "distance", timefn.ramp(V))
    ws = m.add_body("wheelset", mass=1500.0, inertia=(800.0, 100.0, 800.0), spin_axis="y",
                    position=(0, y0, R0 + z0), velocity=(V, 0, 0),
                    angular_velocity=(0, V / R0, 0))
    c = ws.add_marker("c")
    m.add_bushing("suspension", frame.add_marker("c"), c, stiffness=(1e7, 1e4, 0, 0, 0, 1e3),
                  damping=(1e4, 0, 0, 0, 0, 0))
    m.add_force("load", c, force=(0, 0, -100e3))
    add(m, m.ground.add_marker("track", position=(0, 0, R0)), c)
    return m.finalize(keep=("wheelset",))


def elastic(m, track, c):
    add_contact(m, "contact", track, c, cone(damping=1e5, creep="fastsim"))


def rigid(m, track, c):
    add_rigid_contact(m, "contact", track, c, params={
        side: cone(damping=0.0, wheels=side, normal="constraint") for side in ("left", "right")})


def test_wheel_loads_at_rest_are_the_static_ones():
    s = wheelset(elastic, 0.0, 0.0, -1e-4)
    eq = fmbs.static_equilibrium(s)
    res = fmbs.simulate(s, 0.02, q0=eq.q, rtol=1e-8, atol=1e-10, dt_out=0.01)
    assert res.channels["force/contact/wheel_load"][0].components == ("left", "right")
    assert res.unit("force/contact/wheel_load") == "N"
    # 1e-6: the equilibrium's force tolerance against the 57 kN wheel load
    np.testing.assert_allclose(res.channel("force/contact/wheel_load"), W / 2, rtol=1e-6)
    np.testing.assert_allclose(res.channel("force/contact/y_over_q"), np.tan(LAM), rtol=1e-6)
    np.testing.assert_allclose(res.channel("force/contact/lateral_force")[:, 0],
                               -W / 2 * np.tan(LAM), rtol=1e-6)  # the rail pushes to the right
    np.testing.assert_allclose(res.channel("force/contact/nadal_limit"),
                               (np.tan(LAM) - 0.4) / (1 + 0.4 * np.tan(LAM)), rtol=1e-12)


def test_rigid_contact_channels_per_wheel_element():
    """Each rigid element has one wheel: Q = N cos λ = W / 2 from the multiplier."""
    s = wheelset(rigid, 0.0, 0.0, 0.0)
    res = fmbs.simulate(s, 0.02, rtol=1e-8, atol=1e-10, dt_out=0.01)
    for side in ("left", "right"):
        spec = res.channels[f"force/contact_{side}/wheel_load"][0]
        assert spec.components == (side,)
        np.testing.assert_allclose(res.channel(f"force/contact_{side}/wheel_load")[:, 0],
                                   W / 2, rtol=1e-8)
        np.testing.assert_allclose(res.channel(f"force/contact_{side}/y_over_q")[:, 0],
                                   np.tan(LAM), rtol=1e-8)


@pytest.mark.parametrize("add, name, z0", [(elastic, "contact", -1e-4), (rigid, "contact_left",
                                                                         0.0)])
def test_rolling_centred_the_channels_are_the_cone_geometry(add, name, z0):
    """Rolling centred at 10 m/s (y = 0 stays 0 by symmetry), from the static equilibrium:
    each recorded wheel has its contact on the rail at e = ±e0, the rolling radius r0, the
    contact angle ±λ and the spin creepage ∓sin λ / r0 (the spin V/r0 about the axle
    projected on the tilted contact normal, over V), no longitudinal or lateral creepage; the
    spin's lateral creep force F_t (in the contact plane, tilted by λ) and the normal force
    make the wheel load, |Q − N cos λ| = |F_t| sin λ. The geometry to 1e-9, the forces to
    1e-6 of the wheel load."""
    s = wheelset(add, 10.0, 0.0, z0)
    eq = fmbs.static_equilibrium(s)
    res = fmbs.simulate(s, 0.05, q0=eq.q, rtol=1e-8, atol=1e-10, dt_out=0.01)
    wheels = res.channels[f"force/{name}/wheel_load"][0].components
    side = np.array([1.0 if w == "left" else -1.0 for w in wheels])

    def ch(suffix):
        return res.channel(f"force/{name}/{suffix}")

    np.testing.assert_allclose(ch("lateral_displacement"), 0.0, atol=1e-9)
    np.testing.assert_allclose(ch("contact_position"), side * E0 * np.ones_like(ch("wheel_load")),
                               rtol=1e-9)
    np.testing.assert_allclose(ch("rolling_radius"), R0, rtol=1e-9)
    np.testing.assert_allclose(np.abs(ch("contact_angle")), LAM, rtol=1e-9)
    np.testing.assert_allclose(np.abs(ch("wheel_load") - ch("normal_force") * np.cos(LAM)),
                               np.abs(ch("lateral_creep_force")) * np.sin(LAM), rtol=0,
                               atol=1e-6 * W / 2)
    np.testing.assert_allclose(np.abs(ch("spin_creepage")), np.sin(LAM) / R0, rtol=1e-6)
    # creepages of 3e-9 measured: the integration error of the symmetric motion (rtol 1e-8)
    np.testing.assert_allclose(ch("longitudinal_creepage"), 0.0, atol=1e-8)
    np.testing.assert_allclose(ch("lateral_creepage"), 0.0, atol=1e-8)
