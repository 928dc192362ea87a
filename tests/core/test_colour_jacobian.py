"""The coloured finite-difference iteration matrix (compiled.jacobian_jit, jacobian_coo): the
residuals of a colour's columns evaluate only the user-force elements on the colour's bodies
(compiled.colour_base); the matrix against column-by-column forward differences of the full
residual."""

import numpy as np
import pytest
from numba import njit

import fmbs
from fmbs import compiled
from fmbs.formulations import MultibodyDAE


@njit
def _spring(t, x, xd, lam, p, w):
    """A nonlinear spring-damper in all six coordinates: w = −(k x + k3 x³ + c ẋ)."""
    for k in range(6):
        w[k] = -(p[0] * x[k] + p[1] * x[k] ** 3 + p[2] * xd[k])


def _chain():
    """Four bodies in a chain of user forces (ground–1, 1–2, 2–3, 3–4, and 4 to ground), the
    first on a revolute: several colours, each with some of the elements only."""
    m = fmbs.Model("chain", gravity=(0, 0, -9.81))
    prev = m.ground.add_marker("m0")
    bodies = []
    for k in range(4):
        b = m.add_body(f"b{k}", mass=1.0 + k, inertia=(0.1, 0.2, 0.3),
                       position=(0.5 * (k + 1), 0.0, 0.0), velocity=(0.1, -0.2 * k, 0.05),
                       angular_velocity=(0.3, 0.0, -0.1 * k))
        m.add_user_force(f"f{k}", prev, b.add_marker("in", (-0.2, 0, 0)), _spring,
                         [1e3 * (k + 1), 5e4, 10.0])
        prev = b.add_marker("out", (0.2, 0, 0))
        bodies.append(b)
    m.add_user_force("f4", m.ground.add_marker("m4", (2.5, 0, 0)), prev, _spring,
                     [2e3, 1e4, 5.0])
    m.add_revolute("hinge", m.ground.add_marker("h", (0.5, 0, 0), z_axis=(0, 1, 0)),
                   bodies[0].add_marker("h", z_axis=(0, 1, 0)))
    return m.finalize()


def _carrier():
    """A carrier on a bushing to the ground and a body on a bushing to it with the one user
    force: a colour without user forces, then one with all of them (validation/klingel.py's
    frame and wheelset)."""
    m = fmbs.Model("carrier", gravity=(0, 0, -9.81))
    a = m.add_body("carrier", mass=5.0, inertia=(1, 1, 1), velocity=(1.0, 0, 0))
    b = m.add_body("rider", mass=1.0, inertia=(0.1, 0.1, 0.1), position=(0, 0, 0.3),
                   velocity=(1.0, 0.1, 0), angular_velocity=(0, 2.0, 0))
    m.add_bushing("mount", m.ground.add_marker("o"), a.add_marker("o"),
                  stiffness=(1e4,) * 6, damping=(10.0,) * 6)
    m.add_bushing("seat", a.add_marker("seat", (0, 0, 0.3)), b.add_marker("o"),
                  stiffness=(2e3,) * 6, damping=(5.0,) * 6)
    m.add_user_force("f", m.ground.add_marker("g", (0, 0, 0.3)), b.add_marker("f"), _spring,
                     [1e3, 5e4, 10.0])
    return m.finalize()


@pytest.mark.parametrize("build, counts", [(_chain, [4, 2, 2]), (_carrier, [0, 1])])
def test_colour_local_user_forces_give_the_full_differences(build, counts):
    """Entries within 1e-6 of each column's largest (forward differences, step √ε·max(1,|y|),
    of sums whose terms are summed in another order: round-off ~1e-8); the chain's colours
    hold proper subsets of the elements (masked bases), the carrier's none and then all (the
    mask is lifted for the second)."""
    dae = MultibodyDAE(build(), "ggl")
    assert [len(e) for e in dae.user_colours] == counts
    y, yp = dae.initial_values(None, None, 0.0)
    rng = np.random.default_rng(4)
    y = y + 1e-2 * rng.standard_normal(y.size)
    n, t, cj = y.size, 0.1, 50.0
    J, B = np.zeros((n, n)), np.zeros((n, n))
    compiled.jacobian_jit(t, y, yp, cj, dae.args, J.T)  # column-major: J.T is the matrix
    compiled.jacobian_yp_jit(t, y, yp, cj, dae.args, B.T)
    J, B = J.T, B.T
    F0 = dae.residual(t, y, yp).copy()
    ref = np.zeros((n, n))
    for col in range(n):
        yy = y.copy()
        yy[col] += np.sqrt(np.finfo(float).eps) * max(1.0, abs(y[col]))
        ref[:, col] = (dae.residual(t, yy, yp) - F0) / (yy[col] - y[col])
    ref += cj * B
    scale = np.maximum(np.abs(ref).max(axis=0), 1.0)
    assert np.abs((J - ref) / scale).max() < 1e-6
    # the user forces are all active again: the residual is the full one
    np.testing.assert_array_equal(dae.residual(t, y, yp), F0)
