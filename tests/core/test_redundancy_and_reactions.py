"""Redundant constraints of a closed planar loop in 3-D, joint reactions, and forces that
depend on reactions."""

import numpy as np
import pytest
from numba import njit
from scipy.optimize import brentq

import fmbs
from fmbs import timefn
from fmbs.rotations import rotation_about
from fmbs.simulate import simulate

A_LEN, B_LEN, C_LEN, D_LEN = 0.1, 0.35, 0.3, 0.32  # crank, coupler, rocker, ground (m)
OMEGA, THETA0 = 6.0, 0.4  # crank rate (rad/s) and start angle (rad)


def rocker_angle(theta2, guess):
    """Loop closure |C − B| = b solved for the rocker angle (reference by root finding)."""
    B = A_LEN * np.array([np.cos(theta2), np.sin(theta2)])

    def gap(t4):
        C = np.array([D_LEN + C_LEN * np.cos(t4), C_LEN * np.sin(t4)])
        return np.linalg.norm(C - B) - B_LEN

    return brentq(gap, guess - 0.5, guess + 0.5, xtol=1e-14)


def four_bar():
    t4 = rocker_angle(THETA0, 1.9)
    B = A_LEN * np.array([np.cos(THETA0), np.sin(THETA0), 0])
    C = np.array([D_LEN + C_LEN * np.cos(t4), C_LEN * np.sin(t4), 0])
    t3 = np.arctan2(*(C - B)[1::-1])
    m = fmbs.Model("four_bar", gravity=(0, -9.81, 0))

    def bar(name, start, angle, length):
        return m.add_body(name, mass=2.0 * length, inertia=(1e-3, 0.02 * length, 0.02 * length),
                          com=(length / 2, 0, 0), position=start,
                          orientation=rotation_about("z", angle))

    crank = bar("crank", (0, 0, 0), THETA0, A_LEN)
    coupler = bar("coupler", B, t3, B_LEN)
    rocker = bar("rocker", (D_LEN, 0, 0), t4, C_LEN)
    g = m.ground
    pin_a = m.add_revolute("A", g.add_marker("A"), crank.add_marker("A"))
    m.add_revolute("B", crank.add_marker("B", (A_LEN, 0, 0)), coupler.add_marker("B"))
    m.add_revolute("D", g.add_marker("D", (D_LEN, 0, 0)), rocker.add_marker("D"))
    m.add_revolute("C", coupler.add_marker("C", (B_LEN, 0, 0)),
                   rocker.add_marker("C", (C_LEN, 0, 0)))
    m.add_joint_driver("motor", pin_a, "angle", timefn.ramp(OMEGA, THETA0))
    return m


@pytest.mark.parametrize("formulation", ["ggl", "index1"])
def test_driven_four_bar_with_redundant_loop(formulation):
    system = four_bar().finalize()
    # 4 revolutes in 3-D close a planar loop: 3 of the 20 equations are dependent
    assert len(system.removed_rows) == 3
    assert system.nv - system.n_constraints == 0
    res = simulate(system, 0.5, formulation=formulation, rtol=1e-9, atol=1e-9, dt_out=0.005)
    assert res.info["removed_constraint_equations"]
    assert res.info["non_unique_reactions"]
    crank = res.channel("joint/A/angle")
    np.testing.assert_allclose(crank, THETA0 + OMEGA * res.t, atol=1e-9)
    rocker = res.channel("joint/D/angle")
    ref = np.array([rocker_angle(th, r) for th, r in zip(THETA0 + OMEGA * res.t, rocker)])
    np.testing.assert_allclose(rocker, ref, atol=1e-7)
    # the motor's power equals the rate of change of the mechanical energy (virtual work)
    power = res.channel("driver/motor/reaction") * OMEGA
    E = res.channel("system/energy")[:, 2]
    work = np.concatenate([[0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(res.t))])
    # trapezoidal rule with 100 points per 0.5 s: error ~ dt² · max|P''| / 12 ≈ 1e-4 relative
    assert np.abs(work - (E - E[0])).max() < 2e-4 * np.abs(E - E[0]).max()


MU, V_EPS = 0.3, 1e-4


@njit
def coulomb_on_reaction(t, x, xd, lam, params):
    """Friction along the slide axis z_i from the normal force of the prismatic joint's
    reaction (rows x, y: forces along x_i, y_i) — a reaction-dependent force (seed 002 eq. 2)."""
    normal = np.sqrt(lam[2] ** 2 + lam[3] ** 2)
    w = np.zeros(6)
    w[2] = -params[0] * normal * np.tanh(xd[2] / params[1])
    return w


@pytest.mark.parametrize("formulation", ["ggl", "index1"])
def test_force_depending_on_joint_reaction(formulation):
    v0 = 2.0
    m = fmbs.Model("block", gravity=(0, 0, -9.81))
    block = m.add_body("block", mass=3.0, inertia=(0.1, 0.1, 0.1), velocity=(v0, 0, 0))
    rail = m.ground.add_marker("rail", z_axis=(1, 0, 0))
    slider = block.add_marker("slider", z_axis=(1, 0, 0))
    slide = m.add_prismatic("slide", rail, slider)
    m.add_user_force("friction", rail, slider, coulomb_on_reaction, (MU, V_EPS), joint=slide)
    t_stop = v0 / (MU * 9.81)
    res = simulate(m.finalize(), 0.5 * t_stop, formulation=formulation, rtol=1e-9, atol=1e-10,
                   dt_out=0.01)
    x = res.channel("body/block/position")[:, 0]
    exact = v0 * res.t - 0.5 * MU * 9.81 * res.t**2
    np.testing.assert_allclose(x, exact, atol=1e-7)
    np.testing.assert_allclose(res.channel("force/friction/wrench")[:, 2], -MU * 3.0 * 9.81,
                               rtol=1e-6)


@njit
def breaks_at_0p1(t, x, xd, lam, params):
    w = np.zeros(6)
    if t > 0.1:
        w[0] = np.nan
    return w


def test_failure_names_time_and_component_and_keeps_results(tmp_path):
    m = fmbs.Model("broken", gravity=(0, 0, -9.81))
    b = m.add_body("block", mass=1.0, inertia=(0.1, 0.1, 0.1))
    rail = m.ground.add_marker("rail", z_axis=(1, 0, 0))
    m.add_prismatic("slide", rail, b.add_marker("s", z_axis=(1, 0, 0)))
    m.add_user_force("bad", rail, b.marker("s"), breaks_at_0p1)
    out = tmp_path / "broken.h5"
    with pytest.raises(fmbs.SimulationError, match=r"t = 0\.1\d*.*'v\[block\.v") as err:
        simulate(m.finalize(), 1.0, out=out)
    res = err.value.results
    assert res.info["status"] == "failed"
    assert 0.09 < res.t[-1] <= 0.1 + 1e-9
    assert np.all(np.isfinite(res.q))
    assert fmbs.Results.load(out).t[-1] == res.t[-1]
