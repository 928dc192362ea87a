"""Force tangents K = −∂Q/∂q, C = −∂Q/∂v of every force family (fmbs/linear/linearize.py,
from the families' law kernels) against central differences of the generalised forces
(System.generalized_forces) of two free bodies in a general pose and motion."""

import numpy as np
import pytest
from numba import njit

import fmbs
from fmbs import timefn
from fmbs.compiled import apply_increment_jit
from fmbs.forces.bilinear_damper import describing_function
from fmbs.linear import force_tangents


@njit(cache=True)
def _cubic_user_force(t, x, xd, lam, params, w):
    """A smooth nonlinear coupled law: w_a = −k (x_a + x_a³) − c ẋ_a − κ x_{a+1} ẋ_{a+2}."""
    for a in range(6):
        w[a] = (-params[0] * (x[a] + x[a] ** 3) - params[1] * xd[a]
                - params[2] * x[(a + 1) % 6] * xd[(a + 2) % 6])


def _system(family):
    """Two free bodies with isotropic inertia (no gyroscopic torque) and no gravity, joined by
    one element of ``family``, in a general pose and motion."""
    m = fmbs.Model(family, gravity=(0, 0, 0))
    rng = np.random.default_rng(7)
    R1 = fmbs.rotations.rotation_matrix(np.array([0.9, 0.1, -0.3, 0.2]) / np.linalg.norm(
        [0.9, 0.1, -0.3, 0.2]))
    a = m.add_body("a", mass=3.0, inertia=(0.2, 0.2, 0.2), com=(0.1, 0.0, 0.05),
                   position=(0.0, 0.1, 0.0), orientation=R1, velocity=(0.3, -0.2, 0.1),
                   angular_velocity=(0.5, -0.4, 0.3), free=True)
    b = m.add_body("b", mass=2.0, inertia=(0.1, 0.1, 0.1), com=(0.0, 0.05, 0.0),
                   position=(0.4, 0.05, -0.02), velocity=(-0.1, 0.25, 0.2),
                   angular_velocity=(-0.3, 0.6, 0.2), free=True)
    mi = a.add_marker("i", position=(0.2, 0.05, -0.1), z_axis=(0.2, 0.3, 1.0))
    mj = b.add_marker("j", position=(-0.1, 0.02, 0.03), z_axis=(0.1, -0.2, 1.0))
    if family == "bushing":
        off = 1.0 - np.eye(6)  # coupled: every off-diagonal entry set, non-symmetric
        K = np.diag([3e4, 2e4, 4e4, 800.0, 600.0, 900.0]) + rng.uniform(-500, 500, (6, 6)) * off
        D = np.diag([30.0, 20.0, 40.0, 0.8, 0.6, 0.9]) + rng.uniform(-3, 3, (6, 6)) * off
        m.add_bushing("e", mi, mj, stiffness=K, damping=D, preload=rng.uniform(-50, 50, 6),
                      tables={"y": ([-0.1, 0.0, 0.1], [-800.0, 0.0, 2500.0]),
                              "rz": ([-1.0, 1.0], [-30.0, 30.0])})
    elif family == "spring_damper":
        m.add_spring_damper("e", mi, mj, stiffness=2e3, damping=15.0, free_length=0.2,
                            preload=40.0, force_table=([-0.5, 0.0, 0.5], [-900, 0, 1400]),
                            damping_table=([-1.0, 0.0, 1.0], [-40.0, 0.0, 90.0]))
    elif family == "bump_stop":
        m.add_bump_stop("e", mi, mj, axis="x", clearance=0.1, stiffness=5e4, damping=200.0,
                        force_table=([0.0, 0.5], [0.0, 3e4]))
    elif family == "bilinear_damper":
        m.add_bilinear_damper("e", mi, mj, damping_low=800.0, damping_high=200.0,
                              knee_velocity=0.1, rebound=(1000.0, 300.0, 0.05))
    elif family == "applied":
        m.add_force("e", mj, force=(30.0, -20.0, 50.0), torque=(2.0, -1.0, 3.0),
                    frame="marker")
        m.add_force("e2", mi, force=(10.0, timefn.ramp(5.0, 2.0), -8.0))
    elif family == "user":
        m.add_user_force("e", mi, mj, _cubic_user_force, params=(3e3, 20.0, 500.0))
    return m.finalize()


def _differences(s, t, q, v, h=1e-6):
    """K, C by central differences of the generalised forces (step h: error ~1e-8 relative)."""
    K = np.zeros((s.nv, s.nv))
    C = np.zeros((s.nv, s.nv))
    for k in range(s.nv):
        dv = np.zeros(s.nv)
        dv[k] = h
        Q = []
        for sign in (1.0, -1.0):
            qk = q.copy()
            apply_increment_jit(qk, sign * dv, s.n_bodies, s.nq_rigid, s.nv_rigid)
            Q.append((s.generalized_forces(t, qk, v), s.generalized_forces(t, q, v + sign * dv)))
        K[:, k] = -(Q[0][0] - Q[1][0]) / (2 * h)
        C[:, k] = -(Q[0][1] - Q[1][1]) / (2 * h)
    return K, C


@pytest.mark.parametrize("family", ["bushing", "spring_damper", "bump_stop",
                                    "bilinear_damper", "applied", "user"])
def test_force_tangents_match_differences_of_the_generalised_forces(family):
    """Exact law tangents (user force: central differences of its function) with the
    kinematics' geometric terms; against differences of Q: 1e-7 relative to the largest entry
    (measured 2e-8 to 3e-11: the differences' truncation and round-off)."""
    s = _system(family)
    q, v = s.q0, s.v0
    if family == "bump_stop":  # press marker j 0.12 m along x of marker i: 2 cm in contact
        s._kinematics(q, v)
        p = s._mP[0] + 0.12 * s._mA[0][:, 0]
        q = q.copy()
        q[7:10] += p - s._mP[1]
        s.generalized_forces(0.0, q, v)
        assert s._ch[0][0, 1] == pytest.approx(0.02, abs=1e-12)  # the penetration
        assert s._ch[0][0, 2] < 0.0  # pushing, not cut
    K, C = force_tangents(s, 0.3, q, v)
    K_fd, C_fd = _differences(s, 0.3, q, v)
    scale = max(np.abs(K_fd).max(), 1.0)
    assert np.abs(K_fd).max() > 0.0
    np.testing.assert_allclose(K, K_fd, rtol=0, atol=1e-7 * scale)
    np.testing.assert_allclose(C, C_fd, rtol=0, atol=1e-7 * max(np.abs(C_fd).max(), 1.0))
    if family in ("bushing", "spring_damper", "bump_stop", "bilinear_damper", "user"):
        assert np.abs(C_fd).max() > 1.0  # the damping is seen


def test_bilinear_damper_describing_function_against_quadrature():
    """c_eq = (1/(π V)) ∫ F(V sin θ) sin θ dθ over a period (the first Fourier coefficient),
    by the trapezoidal rule on 20001 points (periodic: spectral accuracy, 1e-9)."""
    c_low, c_high, knee = 800.0, 200.0, 0.1
    theta = np.linspace(0.0, 2 * np.pi, 20001)
    for V in (0.05, 0.1, 0.3, 2.0):
        rate = V * np.sin(theta)
        F = np.where(np.abs(rate) <= knee, c_low * rate,
                     np.sign(rate) * (c_low * knee + c_high * (np.abs(rate) - knee)))
        c_eq = np.trapezoid(F * np.sin(theta), theta) / (np.pi * V)
        assert describing_function(c_low, c_high, knee, V) == pytest.approx(c_eq, rel=1e-7)
    with pytest.raises(ValueError, match="amplitude"):
        describing_function(c_low, c_high, knee, 0.0)
