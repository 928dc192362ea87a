"""Derived output channels of user forces (``UserOutputs``): recorded with the others,
evaluated once per output point and never in the residual.

Case: a 2 kg slider on a prismatic joint along x, on a user spring k = 800 N/m started at
x0 = 0.1 m from rest: x(t) = x0 cos(ω t), ω = sqrt(k/m) = 20 rad/s, so the spring energy
channel must be ½ k x0² cos²(ω t); the joint's multipliers reach the output function as they
reach the force function, so a channel echoing them equals the run's λ columns."""

import numpy as np
import pytest
from numba import njit

import fmbs
from fmbs.forces.user import UserOutputs

K, MASS, X0 = 800.0, 2.0, 0.1
N_LAM = 5  # rows of a prismatic joint


@njit
def spring(t, x, xd, lam, params, w):
    w[2] = -params[0] * x[2]  # along the joint axis, z of the rail marker
    params[1] += 1.0  # counts the calls of the force function


@njit
def spring_outputs(t, x, xd, lam, params, out):
    out[0] = 0.5 * params[0] * x[2] * x[2]
    for k in range(lam.size):
        out[1 + k] = lam[k]
    params[2] += 1.0  # counts the calls of the output function
    out[1 + lam.size] = params[1]
    out[2 + lam.size] = params[2]


OUTPUTS = UserOutputs(spring_outputs, (
    ("energy", "J", (), "strain energy ½ k x² of the spring"),
    ("joint_multipliers", "", tuple(f"l{k}" for k in range(N_LAM)),
     "the multipliers of the slide joint as the force function sees them"),
    ("calls", "", ("force", "outputs"),
     "calls of the force and the output function so far, counted in the run's parameters"),
))


def slider():
    m = fmbs.Model("slider", gravity=(0, 0, -9.81))
    b = m.add_body("block", mass=MASS, inertia=(0.1, 0.1, 0.1), position=(X0, 0, 0))
    rail = m.ground.add_marker("rail", z_axis=(1, 0, 0))
    slide = m.add_prismatic("slide", rail, b.add_marker("s", z_axis=(1, 0, 0)))
    m.add_user_force("spring", rail, b.marker("s"), spring, params=(K, 0.0, 0.0), joint=slide,
                     outputs=OUTPUTS)
    return m.finalize()


def test_derived_channels_follow_the_analytic_motion_and_see_the_multipliers():
    system = slider()
    res = fmbs.simulate(system, 0.5, dt_out=0.05, rtol=1e-8, atol=1e-10)
    omega = np.sqrt(K / MASS)
    x = res.channel("force/spring/displacement")[:, 2]
    # the motion: measured within 1.2e-7 m of x0 cos(ωt) over 0.5 s at rtol 1e-8 (BDF error)
    np.testing.assert_allclose(x, X0 * np.cos(omega * res.t), rtol=0, atol=1e-6)
    # the derived channel is evaluated at the recorded state itself: equal to rounding
    np.testing.assert_allclose(res.channel("force/spring/energy"), 0.5 * K * x**2, rtol=1e-14,
                               atol=1e-300)
    np.testing.assert_allclose(res.channel("force/spring/energy"),
                               0.5 * K * (X0 * np.cos(omega * res.t)) ** 2, rtol=0,
                               atol=K * X0 * 1e-6)
    assert res.unit("force/spring/energy") == "J"
    cols = [k for k, n in enumerate(res.coordinate_names["lam"]) if n.startswith("slide.")]
    np.testing.assert_array_equal(res.channel("force/spring/joint_multipliers"),
                                  res.lam[:, cols])
    # the joint carries the weight: one multiplier is ±m g
    assert np.max(np.abs(res.lam[:, cols])) == pytest.approx(MASS * 9.81, rel=1e-8)


def test_output_function_runs_once_per_output_point_only():
    """The functions count their calls in their parameters, which are the run's copy (the
    System's stay as given) shared by the residual and the recorder."""
    system = slider()
    fam = next(f for f in system.families if f.family == "user")
    res = fmbs.simulate(system, 0.5, dt_out=0.05)
    n_force, n_out = res.channel("force/spring/calls")[-1]
    assert n_out == len(res) == 11
    assert n_force > 10 * len(res)  # the residual calls the force function, not the outputs
    assert list(fam.params[0]) == [K, 0.0, 0.0]
    res = fmbs.simulate(system, 0.5, dt_out=0.05)  # a new run counts from zero
    assert res.channel("force/spring/calls")[-1, 1] == 11


@pytest.mark.parametrize("channels, match", [
    ((("wrench", "N", (), "x"),), "taken by the user force's own channels"),
    ((("e", "J", (), ""),), "needs a description"),
    ((("e", "J", (), "a"), ("e", "J", (), "b")), "suffixes repeat"),
    ((("a//b", "J", (), "a"),), "is invalid"),
    ((), "non-empty tuple"),
])
def test_bad_declarations_are_refused(channels, match):
    with pytest.raises(ValueError, match=match):
        UserOutputs(spring_outputs, channels)


def test_python_function_and_wrong_outputs_type_are_refused():
    with pytest.raises(TypeError, match="numba.njit"):
        UserOutputs(spring_outputs.py_func, (("e", "J", (), "a"),))
    m = fmbs.Model("m", gravity=(0, 0, 0))
    b = m.add_body("b", mass=1.0, inertia=(1, 1, 1))
    with pytest.raises(TypeError, match="user force 'u': `outputs` must be a"):
        m.add_user_force("u", m.ground.add_marker("o"), b.add_marker("o"), spring,
                         params=(1.0, 0.0, 0.0), outputs=spring_outputs)
