"""Location of the stick/slip switches of the switched friction laws (fmbs/switching.py)
against an independent event-driven integration of the same 1-DoF slider."""

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

import fmbs
from fmbs import timefn

G = 9.81


def pushed_slider(law="coulomb_stiction", amplitude=8.0, v0=0.0, **kw):
    """A 1 kg slider on a ground prismatic joint along x under gravity, pushed along x by
    amplitude·sin(2πt) N, with switched friction μ_s = 0.5, μ_d = 0.3, viscous 0.5 N s/m;
    ``v0`` its velocity along x at t = 0 [m/s]."""
    m = fmbs.Model("slider", gravity=(0, 0, -G))
    b = m.add_body("slider", mass=1.0, inertia=(0.1, 0.1, 0.1), velocity=(v0, 0, 0))
    m.add_prismatic("slide", m.ground.add_marker("g", z_axis=(1, 0, 0), x_axis=(0, 0, 1)),
                    b.add_marker("s", z_axis=(1, 0, 0), x_axis=(0, 0, 1)))
    m.add_joint_friction("friction", "slide", law=law, mu_d=0.3, mu_s=0.5, viscous=0.5, **kw)
    m.add_force("push", b.marker("s"), force=(timefn.harmonic(amplitude, 2 * np.pi), 0, 0))
    return m.finalize()


def event_driven_slider(t_end, m=1.0, mu_s=0.5, mu_d=0.3, c=0.5, amplitude=8.0, v0=0.0,
                        force=None, max_step=np.inf):
    """The slider above integrated phase by phase (stick: x fixed while |F| ≤ μ_s m g, the
    break-away where |F(t)| = μ_s m g by brentq; slip in direction s: m ẍ = F − s μ_d m g
    − c ẋ by DOP853 at rtol 1e-12 until ẋ = 0, then stick or reverse as |F| ≤ μ_s m g).
    ``force(t)`` [N] replaces the push amplitude·sin(2πt). Returns the switches
    [(t, state, direction)] and x(t)."""
    N = m * G
    if force is None:
        def force(t):
            return amplitude * np.sin(2 * np.pi * t)

    t, x, state, phases, switches = 0.0, 0.0, float(np.sign(v0)), [], []
    if v0 != 0.0:
        switches.append((0.0, "slip", int(state)))
    while t < t_end:
        if state == 0.0:
            grid = np.linspace(t, t_end, int((t_end - t) * 400) + 2)
            over = np.flatnonzero(np.abs(force(grid[1:])) > mu_s * N)
            if over.size == 0:
                phases.append((t, t_end, x, None))
                break
            i = over[0]
            t1 = brentq(lambda s: mu_s * N - abs(force(s)), grid[i], grid[i + 1], xtol=1e-15)
            phases.append((t, t1, x, None))
            t, state = t1, np.sign(force(t1))
            switches.append((t, "slip", int(state)))
            continue
        s = state

        def stop(tt, y):
            return y[1]
        stop.terminal, stop.direction = True, -s
        sol = solve_ivp(lambda tt, y: [y[1], (force(tt) - s * mu_d * N - c * y[1]) / m],
                        (t, t_end), [x, v0 if t == 0.0 else 0.0], method="DOP853",
                        rtol=1e-12, atol=1e-14, events=stop, dense_output=True,
                        max_step=max_step)
        phases.append((t, sol.t[-1], x, sol.sol))
        x = sol.y[0, -1]
        if sol.status != 1:
            break
        t = float(sol.t_events[0][0])
        state = 0.0 if abs(force(t)) <= mu_s * N else np.sign(force(t))
        switches.append((t, "stick" if state == 0.0 else "slip", int(state)))

    def position(tq):
        out = np.empty(len(tq))
        for k, tt in enumerate(tq):
            t0, _, x0, sol = next(p for p in phases if p[0] <= tt <= p[1])
            out[k] = x0 if sol is None else sol(tt)[0]
        return out

    return switches, position


def test_event_driven_reference_breaks_away_where_the_push_reaches_mu_s_m_g():
    """The reference's first slip is the analytic asin(μ_s m g / 8 N) / 2π = 0.105044 s."""
    switches, _ = event_driven_slider(0.5)
    assert switches[0][:2] == (pytest.approx(np.arcsin(0.5 * G / 8.0) / (2 * np.pi),
                                             rel=1e-12), "slip")


@pytest.mark.parametrize("formulation", ["ggl", "index1"])
def test_break_away_under_a_smooth_load_is_located_at_default_tolerances(formulation):
    """At the default tolerances (rtol = atol = 1e-6) the switches do not depend on t_end
    and follow the event-driven reference: the first slip within 2e-5 s of 0.105044 s, the
    same sequence of switches (slip, reversals) at times within 2e-5 s, x(t) within 5e-5 m
    (measured, ggl: 2.6e-6 s and 9.4e-6 m; index1: 3e-8 s, 5.5e-6 m). The margin's
    multipliers are in the error test while the joint sticks; without that the first slip
    was at 0.1056, 0.1075, 0.2498, 0.1072 s for t_end = 0.5, 1, 3, 10 s and x was off by
    0.30 m after a missed reversal."""
    for t_end in (0.5, 1.0, 3.0) if formulation == "ggl" else (3.0,):
        switches, position = event_driven_slider(t_end)
        res = fmbs.simulate(pushed_slider(), t_end, dt_out=0.01, formulation=formulation)
        got = [(d["t"], d["state"], d["direction"]) for d in res.info["switches"][1:]]
        assert [g[1:] for g in got] == [r[1:] for r in switches], t_end
        np.testing.assert_allclose([g[0] for g in got], [r[0] for r in switches], rtol=0,
                                   atol=2e-5)
        np.testing.assert_allclose(res.q[:, 0], position(res.t), rtol=0, atol=5e-5)


def test_a_joint_moving_at_the_start_is_logged_as_slipping():
    """Thrown at 0.5 m/s with no push, the slider slips from t = 0 (logged at 0 with its
    direction) until it stops at the reference's time (2e-6 s), then sticks for good."""
    switches, position = event_driven_slider(0.5, amplitude=0.0, v0=0.5)
    res = fmbs.simulate(pushed_slider(amplitude=0.0, v0=0.5), 0.5, dt_out=0.01)
    got = [(d["t"], d["state"], d["direction"]) for d in res.info["switches"]]
    assert got[0] == (0.0, "slip", 1)
    assert [g[1:] for g in got] == [r[1:] for r in switches] == [("slip", 1), ("stick", 0)]
    assert got[1][0] == pytest.approx(switches[1][0], abs=2e-6)
    np.testing.assert_allclose(res.q[:, 0], position(res.t), rtol=0, atol=1e-5)


@pytest.mark.parametrize("law", ["coulomb_stiction", "microslip"])
def test_a_start_rate_of_round_off_size_sticks(law):
    """A rate of round-off size at t = 0 (a block carried at 15 m/s shows 5e-27 m/s on its
    slide) is no motion: the joint starts sticking, not slipping in its sign's direction."""
    kw = {"max_stiction_deformation": 1e-4, "v_stribeck": 1e-3} if law == "microslip" else {}
    res = fmbs.simulate(pushed_slider(law, amplitude=0.0, v0=1e-20, **kw), 0.05, dt_out=0.01)
    assert res.info["switches"][0]["state"] == "stick"


def stribeck_stop(v0, v_s, mu_s=0.5, mu_d=0.3, c=0.5):
    """Stop time and distance of the slider thrown at v0 with no push under the Stribeck law
    μ(v) = μ_d + (μ_s − μ_d) exp(−(v/v_s)²): with v as the variable, t = ∫ dv / a(v) and
    x = ∫ v dv / a(v) over (0, v0), a(v) = μ(v) g + c v / m (quad, 1e-13)."""
    def decel(v):
        return (mu_d + (mu_s - mu_d) * np.exp(-(v / v_s) ** 2)) * G + c * v

    def integral(f):
        return sum(quad(f, lo, hi, epsabs=0, epsrel=1e-13, limit=200)[0]
                   for lo, hi in ((0.0, 10 * v_s), (10 * v_s, v0)))

    return integral(lambda v: 1 / decel(v)), integral(lambda v: v / decel(v))


@pytest.mark.parametrize("v0, v_s", [(0.5, 1e-3), (1.0, 1e-2)])
def test_stribeck_stiction_resolves_the_zone_where_mu_rises_as_the_joint_stops(v0, v_s):
    """Thrown at v0, the slider stops where the quadrature above says: time within 1e-6 and
    distance within 1e-7 relative at rtol 1e-9 (measured 2.6e-8 / 1.4e-7 and 2.6e-9 /
    6e-9). Before the zone had sub-states the steps strode over it and the joint stopped at
    the Coulomb instant: 8.5e-4 and 4.4e-3 relative off in time."""
    t_stop, x_stop = stribeck_stop(v0, v_s)
    res = fmbs.simulate(pushed_slider("stribeck_stiction", amplitude=0.0, v0=v0, v_stribeck=v_s),
                        0.5, rtol=1e-9, atol=1e-11, dt_out=0.01)
    sw = res.info["switches"]
    assert [(d["state"], d["direction"]) for d in sw] == [("slip", 1), ("stick", 0)]
    assert sw[1]["t"] == pytest.approx(t_stop, rel=1e-6)
    assert res.q[-1, 0] == pytest.approx(x_stop, rel=1e-7)


def test_a_short_load_pulse_during_a_long_stick_is_not_stepped_over():
    """The slider at rest for 50 s, then a pulse of two quintic steps (0 → 8 N over 50.00 to
    50.05 s, back to 0 over 50.15 to 50.20 s), run to 100 s: it breaks away, slips and
    sticks again as the event-driven reference does (switch times 1e-5 s, x within 5e-5 m;
    measured 3e-7 s, 1.6e-5 m, 107 steps). Before, the stick phase took steps of up to 78 s
    and never saw the pulse (x = 0 instead of 0.127 m); segments now end at the breaks of
    the time functions while the joint sticks."""
    def quintic(t, t0, t1, y1):
        x = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
        return y1 * x**3 * (10 - 15 * x + 6 * x**2)

    switches, position = event_driven_slider(
        100.0, force=lambda t: quintic(t, 50.0, 50.05, 8.0) + quintic(t, 50.15, 50.2, -8.0),
        max_step=0.01)
    m = fmbs.Model("slider", gravity=(0, 0, -G))
    b = m.add_body("slider", mass=1.0, inertia=(0.1, 0.1, 0.1))
    axes = dict(z_axis=(1, 0, 0), x_axis=(0, 0, 1))
    m.add_prismatic("slide", m.ground.add_marker("g", **axes), b.add_marker("s", **axes))
    m.add_joint_friction("friction", "slide", law="coulomb_stiction", mu_d=0.3, mu_s=0.5,
                         viscous=0.5)
    m.add_force("up", b.marker("s"), force=(timefn.smooth_step(50.0, 50.05, 0, 8), 0, 0))
    m.add_force("down", b.marker("s"), force=(timefn.smooth_step(50.15, 50.2, 0, -8), 0, 0))
    res = fmbs.simulate(m.finalize(), 100.0, dt_out=0.01)
    got = [(d["t"], d["state"], d["direction"]) for d in res.info["switches"][1:]]
    assert [g[1:] for g in got] == [r[1:] for r in switches] == [("slip", 1), ("stick", 0)]
    np.testing.assert_allclose([g[0] for g in got], [r[0] for r in switches], atol=1e-5)
    np.testing.assert_allclose(res.q[:, 0], position(res.t), rtol=0, atol=5e-5)
    grid = np.isclose(res.t / 0.01, np.round(res.t / 0.01), rtol=0, atol=1e-6)
    assert res.t[~grid].tolist() == [g[0] for g in got]  # the user's times and the switches
