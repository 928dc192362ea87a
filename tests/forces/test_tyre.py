"""fmbs/forces/tyre.py against closed forms.

- Static deflection δ = m g / k of a wheel on its tyre (fmbs.statics): 1e-9 relative (the
  equilibrium's force tolerance 1e-10).
- A quarter car on a road input: fmbs.linear.linearize (central differences) against the
  transfer function written from the parameters, 1e-6 relative; a time simulation on a sine
  road against the amplitude and phase of that transfer function after the transient (5 s,
  the body mode's envelope e^{−ζωt} < 1e-4), 1e-3 (rtol 1e-7 of the integrator).
- Lift-off: a wheel dropped from 20 mm touches down at √(2h/g) (free fall, 1 ms: the output
  step) and its force never pulls.
- A profile with enveloping: the road height under a wheel driven along x is the moving
  average A sin(κa)/(κa) sin(κx) of the sine (exact for the interpolant: 1e-4 of A from the
  piecewise-linear table of 400 points per wavelength), and the force is normal to it.
- Bad input: clear errors naming the element and the argument.
"""

import numpy as np
import pytest

import fmbs
from fmbs import timefn
from fmbs.forces.tyre import envelope_samples, enveloping_gain
from fmbs.linear import linearize
from fmbs.statics import static_equilibrium

G = 9.81
P = {"m_s": 400.0, "m_u": 40.0, "k_s": 2e4, "c_s": 1.5e3, "k_t": 2e5, "c_t": 200.0}
R0 = 0.3
H_S = 0.5  # m, free length of the suspension spring


def quarter_car(road):
    """Sprung and unsprung masses on vertical slides, the tyre on the road input "road"."""
    m = fmbs.Model("quarter_car_tyre", gravity=(0.0, 0.0, -G))
    g = m.ground
    z_u = R0 - (P["m_s"] + P["m_u"]) * G / P["k_t"]
    z_s = z_u + H_S - P["m_s"] * G / P["k_s"]
    wheel = m.add_body("wheel", mass=P["m_u"], inertia=(1.0, 1.0, 1.0), position=(0, 0, z_u))
    body = m.add_body("body", mass=P["m_s"], inertia=(1.0, 1.0, 1.0), position=(0, 0, z_s))
    m.add_prismatic("wheel_slide", g.add_marker("wg", (0, 0, z_u)), wheel.add_marker("c"))
    m.add_prismatic("body_slide", g.add_marker("bg", (0, 0, z_s)), body.add_marker("c"))
    m.add_tyre("tyre", g.add_marker("road"), "wheel.c", radius=R0, stiffness=P["k_t"],
               damping=P["c_t"], road=m.add_input("road", road))
    m.add_spring_damper("suspension", "wheel.c", "body.c", stiffness=P["k_s"],
                        damping=P["c_s"], free_length=H_S)
    return m


def transfer_by_hand(omega):
    """(Z_s/H, Z_u/H) of the quarter car with tyre damping: m_s z̈_s = −k_s(z_s − z_u) −
    c_s(ż_s − ż_u), m_u z̈_u = k_s(z_s − z_u) + c_s(ż_s − ż_u) + k_t(h − z_u) + c_t(ḣ − ż_u)."""
    s = 1j * omega
    G_su = (P["c_s"] * s + P["k_s"]) / (P["m_s"] * s ** 2 + P["c_s"] * s + P["k_s"])
    Z_u = (P["k_t"] + P["c_t"] * s) / (P["m_u"] * s ** 2 + (P["c_s"] + P["c_t"]) * s
                                       + P["k_s"] + P["k_t"] - (P["c_s"] * s + P["k_s"]) * G_su)
    return G_su * Z_u, Z_u


@pytest.fixture(scope="module")
def equilibrium():
    s = quarter_car(0.0).finalize()
    return s, static_equilibrium(s)


def test_static_deflection_is_weight_over_stiffness(equilibrium):
    s, eq = equilibrium
    sim = fmbs.simulate(s, 0.01, q0=eq.q, dt_out=0.01)
    delta = sim.channel("force/tyre/deflection")[-1]
    assert delta == pytest.approx((P["m_s"] + P["m_u"]) * G / P["k_t"], rel=1e-9)
    F = sim.channel("force/tyre/force")[-1]
    assert F[2] == pytest.approx((P["m_s"] + P["m_u"]) * G, rel=1e-9)
    assert abs(F[0]) + abs(F[1]) == 0.0


def test_linearized_quarter_car_is_the_transfer_function(equilibrium):
    s, eq = equilibrium
    lin = linearize(s, eq.q, s.v0, outputs=["body.z", "wheel.z"])
    assert lin.inputs == ["road", "road.rate", "road.acc"]
    w = np.array([0.5, 6.6, 20.0, 71.0, 300.0])
    H = lin.transfer(w)
    H = H[:, :, 0] + 1j * w[:, None] * H[:, :, 1] - w[:, None] ** 2 * H[:, :, 2]
    np.testing.assert_allclose(H, np.array(transfer_by_hand(w)).T, rtol=1e-6)


def test_sine_road_response_has_the_transfer_function_amplitude(equilibrium):
    s0, eq = equilibrium
    amp, omega = 0.005, 2 * np.pi * 1.5
    s = quarter_car(timefn.harmonic(amp, omega)).finalize()
    sim = fmbs.simulate(s, 7.0, q0=eq.q, rtol=1e-7, atol=1e-9, dt_out=0.005)
    keep = sim.t >= 5.0
    t = sim.t[keep]
    basis = np.column_stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t)])
    z_s = sim.channel("force/suspension/length")[keep]  # z_s − z_u + offsets
    d_u = -sim.channel("force/tyre/deflection")[keep]  # z_u − h − R0
    h = amp * np.sin(omega * t)
    Hs, Hu = transfer_by_hand(np.array([omega]))
    for y, ref in ((d_u + h, Hu[0]), (z_s + d_u + h, Hs[0])):
        c = np.linalg.lstsq(basis, y, rcond=None)[0]
        got = (c[0] + 1j * c[1]) / amp  # y ≈ Re(H A e^{iωt}) = A(Re H sin + Im H cos)
        assert abs(got - ref) < 1e-3 * abs(ref), (got, ref)
    assert sim.channel("force/tyre/force")[keep][:, 2].min() > 0.0


def test_a_dropped_wheel_touches_down_at_the_free_fall_time():
    m = fmbs.Model("drop", gravity=(0.0, 0.0, -G))
    h0 = 0.02
    w = m.add_body("wheel", mass=40.0, inertia=(1, 1, 1), position=(0, 0, R0 + h0))
    m.add_prismatic("slide", m.ground.add_marker("g", (0, 0, R0 + h0)), w.add_marker("c"))
    m.add_tyre("tyre", m.ground.add_marker("road"), "wheel.c", radius=R0, stiffness=2e5,
               damping=4e3)
    sim = fmbs.simulate(m.finalize(), 0.3, dt_out=0.001, max_step=1e-3)
    Fz = sim.channel("force/tyre/force")[:, 2]
    first = sim.t[np.argmax(Fz > 0.0)]
    assert first == pytest.approx(np.sqrt(2 * h0 / G), abs=1.5e-3)
    assert Fz.min() >= 0.0
    assert np.all(Fz[sim.channel("force/tyre/deflection") <= 0.0] == 0.0)


def test_enveloped_profile_is_the_moving_average_of_the_sine():
    lam, amp, length, speed = 1.0, 0.01, 0.2, 2.0
    kappa = 2 * np.pi / lam
    xs = np.linspace(-2.0, 4.0, 2401)
    m = fmbs.Model("profile", gravity=(0.0, 0.0, -G))
    w = m.add_body("wheel", mass=40.0, inertia=(1, 1, 1), position=(0, 0, R0 - 0.002))
    j = m.add_prismatic("along", m.ground.add_marker("g", (0, 0, R0 - 0.002),
                                                     z_axis=(1.0, 0.0, 0.0)),
                        w.add_marker("c", z_axis=(1.0, 0.0, 0.0)))
    m.add_joint_driver("drive", j, "distance", timefn.ramp(speed))
    m.add_tyre("tyre", m.ground.add_marker("road"), "wheel.c", radius=R0, stiffness=2e5,
               profile=(xs, amp * np.sin(kappa * xs)), contact_length=length)
    sim = fmbs.simulate(m.finalize(), 1.0, dt_out=0.01)
    x = speed * sim.t
    ref = amp * enveloping_gain(kappa, length) * np.sin(kappa * x)
    np.testing.assert_allclose(sim.channel("force/tyre/road_height"), ref, atol=1e-4 * amp)
    F = sim.channel("force/tyre/force")
    slope = amp * enveloping_gain(kappa, length) * kappa * np.cos(kappa * x)
    np.testing.assert_allclose(F[:, 0], -slope * F[:, 2], atol=1e-3 * np.abs(F[:, 2]).max())
    # envelope_samples applies the same filter to road samples
    np.testing.assert_allclose(envelope_samples(xs, amp * np.sin(kappa * xs), length)[400:2000],
                               amp * enveloping_gain(kappa, length) * np.sin(kappa * xs[400:2000]),
                               atol=1e-4 * amp)


@pytest.mark.parametrize("kwargs, error, match", [
    ({"radius": 0.0}, ValueError, r"tyre 't'.*`radius`"),
    ({"stiffness": "2e5"}, TypeError, r"tyre 't'.*`stiffness`"),
    ({"damping": -1.0}, ValueError, r"tyre 't'.*`damping`"),
    ({"road": "bumpy"}, TypeError, r"tyre 't'.*`road"),
    ({"profile": ([0.0, 0.0], [0.0, 1.0])}, ValueError, r"tyre 't'.*`profile` x values"),
    ({"contact_length": 0.2}, ValueError, r"tyre 't'.*`contact_length` envelopes a `profile`"),
    ({"tangential_stiffness": (1e5,)}, ValueError, r"tyre 't'.*`tangential_stiffness` must"),
    ({"tangential_stiffness": (1e5, 1e5), "profile": ([0.0, 1.0], [0.0, 0.0])}, ValueError,
     r"tyre 't'.*`tangential_stiffness` holds a standing tyre"),
])
def test_bad_input_names_the_element_and_argument(kwargs, error, match):
    m = fmbs.Model("bad", gravity=(0.0, 0.0, -G))
    w = m.add_body("wheel", mass=40.0, inertia=(1, 1, 1))
    args = {"radius": R0, "stiffness": 2e5} | kwargs
    with pytest.raises(error, match=match):
        m.add_tyre("t", m.ground.add_marker("road"), w.add_marker("c"), **args)


def test_enveloping_gain_refuses_a_negative_length():
    with pytest.raises(ValueError, match="contact_length"):
        enveloping_gain(1.0, -0.1)


def test_law_tangents_are_the_derivatives_of_the_law():
    """∂F/∂x, ∂F/∂ẋ of the law against central differences (step 1e-7 m: truncation zero on
    a linear profile segment, round-off ~1e-8 relative), on a sloped profile and on a time
    road with tangential springs."""
    from fmbs.forces.tyre import _tyre_law_jit

    fvals = np.array([[0.004, 0.3, 0.0]])  # h_t, ḣ_t of the one time function
    cases = [  # (profile x, h, tangential k, c)
        (np.array([-1.0, 1.0]), np.array([0.0, 0.02]), (0.0, 0.0), (0.0, 0.0)),
        (np.zeros(0), np.zeros(0), (1.5e5, 1.2e5), (900.0, 700.0)),
    ]
    for xs, hs, kt, ct in cases:
        args = (np.zeros(1, np.int64), np.array([R0]), np.array([2e5]), np.array([300.0]),
                np.array([kt]), np.array([ct]), np.zeros(1), xs, hs,
                np.array([0, xs.size], np.int64), fvals)
        X, Xd = np.array([[0.05, -0.01, R0 - 0.01]]), np.array([[2.0, 0.1, -0.2]])

        def law(X, Xd):
            W, Wx, Wxd = np.zeros((1, 3)), np.zeros((1, 3, 3)), np.zeros((1, 3, 3))
            _tyre_law_jit(*args, X, Xd, W, Wx, Wxd)
            return W[0], Wx[0], Wxd[0]

        _, Jx, Jxd = law(X, Xd)
        h = 1e-7
        for m in range(3):
            e = np.zeros((1, 3))
            e[0, m] = h
            np.testing.assert_allclose((law(X + e, Xd)[0] - law(X - e, Xd)[0]) / (2 * h),
                                       Jx[:, m], rtol=1e-6, atol=1e-3)
            np.testing.assert_allclose((law(X, Xd + e)[0] - law(X, Xd - e)[0]) / (2 * h),
                                       Jxd[:, m], rtol=1e-6, atol=1e-3)


def test_energy_balance_holds_with_the_road_doing_work():
    """An undamped wheel on a sine road, in contact throughout: the tyre's potential ½ k δ²
    and the road's work F_z ḣ_t (fmbs/energy.py) keep the balance T + V_g + V_e − W_ext
    constant to the integrator's error (rtol 1e-9: measured 1.2e-7 J against a total
    variation of 2.4 J of the road's work; asserted 1e-5 J), and the tyre dissipates
    nothing."""
    m = fmbs.Model("bounce", gravity=(0.0, 0.0, -G))
    z0 = R0 - 40.0 * G / 2e5
    w = m.add_body("wheel", mass=40.0, inertia=(1, 1, 1), position=(0, 0, z0))
    m.add_prismatic("slide", m.ground.add_marker("g", (0, 0, z0)), w.add_marker("c"))
    m.add_tyre("tyre", m.ground.add_marker("road"), "wheel.c", radius=R0, stiffness=2e5,
               road=timefn.harmonic(0.001, 2 * np.pi * 3.0))
    res = fmbs.simulate(m.finalize(), 0.5, dt_out=2.5e-4, rtol=1e-9, atol=1e-10)
    assert res.channel("force/tyre/force")[:, 2].min() > 0.0
    E = res.channel("force/tyre/energies")
    assert np.abs(E[:, 1]).max() < 1e-6  # no dissipated power
    np.testing.assert_allclose(E[:, 0], 0.5 * 2e5 * res.channel("force/tyre/deflection") ** 2,
                               rtol=1e-12)
    B = res.channel("system/energy_balance")[:, -1]
    exchanged = np.abs(np.diff(res.channel("system/energy_balance")[:, -2])).sum()
    assert exchanged > 1.0
    assert np.abs(B - B[0]).max() < 1e-5
