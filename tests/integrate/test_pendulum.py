"""Planar pendulum in Cartesian coordinates (m = 1, l = 1, g = 9.81).

Reference: the angle ODE theta'' = -g sin(theta) integrated with scipy's DOP853
at rtol = atol = 1e-12. Two DAE forms:

* stabilised index 2 (Gear-Gupta-Leimkuhler): unknowns (x, y, u, w, lam, mu),
  ``q' = v - G^T mu``, ``v' = f - G^T lam``, ``g(q) = 0``, ``G v = 0``;
* index 1 (acceleration-level constraint), which drifts off ``g(q) = 0`` unless
  projected after every step (the ``project`` hook).
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fmbs.integrate import BDF, solve_dae

G = 9.81
THETA0 = 0.5
T_END = 5.0


@pytest.fixture(scope="module")
def theta_ref():
    sol = solve_ivp(lambda t, s: [s[1], -G * np.sin(s[0])], (0.0, T_END), [THETA0, 0.0],
                    method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    return sol.sol


def fun_ggl(t, z, zp):
    x, y, u, w, lam, mu = z
    return np.array([zp[0] - u + x * mu, zp[1] - w + y * mu, zp[2] + x * lam,
                     zp[3] + G + y * lam, x * x + y * y - 1.0, x * u + y * w])


def jac_ggl(t, z, zp, cj):
    x, y, u, w, lam, mu = z
    return np.array([[cj + mu, 0, -1, 0, 0, x], [0, cj + mu, 0, -1, 0, y],
                     [lam, 0, cj, 0, x, 0], [0, lam, 0, cj, y, 0],
                     [2 * x, 2 * y, 0, 0, 0, 0], [u, w, x, y, 0, 0]], dtype=float)


def initial_ggl():
    x, y = np.sin(THETA0), -np.cos(THETA0)
    lam = G * np.cos(THETA0)
    z0 = np.array([x, y, 0.0, 0.0, lam, 0.0])
    zp0 = np.array([0.0, 0.0, -x * lam, -G - y * lam, 0.0, 0.0])
    return z0, zp0


def fun_index1(t, z, zp):
    x, y, u, w, lam = z
    return np.array([zp[0] - u, zp[1] - w, zp[2] + x * lam, zp[3] + G + y * lam,
                     x * zp[2] + y * zp[3] + u * u + w * w])


def project_index1(t, z, zp):
    """Project q onto the circle, v onto its tangent; lam and zp made consistent."""
    x, y, u, w, _ = z
    r = np.hypot(x, y)
    x, y = x / r, y / r
    radial = x * u + y * w
    u, w = u - radial * x, w - radial * y
    lam = u * u + w * w - G * y
    return (np.array([x, y, u, w, lam]),
            np.array([u, w, -x * lam, -G - y * lam, zp[4]]))


def energy(y, u, w):
    return 0.5 * (u * u + w * w) + G * y


@pytest.mark.parametrize("use_jac", [True, False], ids=["jac", "fd"])
def test_ggl_pendulum_multipliers_excluded(theta_ref, use_jac):
    # rtol 1e-8, atol 1e-10, lam and mu excluded from the error test. Measured
    # (jac and fd alike): angle error 1.2e-8 at t = 5 s, energy drift 6.8e-8,
    # |g(q)| 8.7e-12, |G v| 4.2e-11, |mu| 4.7e-7 (exactly 0; mu has no error control).
    z0, zp0 = initial_ggl()
    res = solve_dae(fun_ggl, (0.0, T_END), z0, zp0, rtol=1e-8, atol=1e-10,
                    error_scale=[1, 1, 1, 1, 0, 0], jac=jac_ggl if use_jac else None,
                    component_names=["x", "y", "u", "w", "lam", "mu"])
    assert res.success, res.message
    x, y, u, w, lam, mu = res.y.T
    theta = np.arctan2(x[-1], -y[-1])
    assert abs(theta - theta_ref(T_END)[0]) < 1e-7
    e = energy(y, u, w)
    assert np.abs(e - e[0]).max() < 1e-6
    assert np.abs(x * x + y * y - 1.0).max() < 1e-9
    assert np.abs(x * u + y * w).max() < 1e-8
    assert np.abs(mu).max() < 1e-5
    # Cost measured 664 steps, 1758 (jac) / 2758 (fd) residuals, 158 Jacobians.
    assert res.stats["n_steps"] < 1300
    assert res.stats["nfev"] < 5000


def test_ggl_pendulum_index2_scaling(theta_ref):
    # lam and mu kept in the error test but their error multiplied by h
    # (Hairer-Lubich-Roche). Without the scaling this configuration fails (error
    # test on mu ~ 1/h noise, h below 1e-23 s at t = 3e-9 s); with it the angle
    # error is 1.9e-8 (measured; 1353 steps, 73 error-test failures).
    z0, zp0 = initial_ggl()
    index2 = np.array([False, False, False, False, True, True])
    res = solve_dae(fun_ggl, (0.0, T_END), z0, zp0, rtol=1e-8, atol=1e-10, jac=jac_ggl,
                    index2=index2)
    assert res.success, res.message
    x, y = res.y[-1, :2]
    assert abs(np.arctan2(x, -y) - theta_ref(T_END)[0]) < 1e-7
    unscaled = solve_dae(fun_ggl, (0.0, T_END), z0, zp0, rtol=1e-8, atol=1e-10, jac=jac_ggl)
    assert not unscaled.success


def initial_index1():
    z0, zp0 = initial_ggl()
    return z0[:5], zp0[:5]


def test_index1_pendulum_projection_hook(theta_ref):
    # Without projection the index-1 form drifts off the circle (measured 1.0e-5 at
    # rtol 1e-6 over 5 s). With the hook: it is called once per accepted step with
    # the solver's (t, y, yp), its result is what the solver holds and outputs
    # (|q| = 1 to rounding), and the history stays consistent (D[0] == y).
    z0, zp0 = initial_index1()
    opts = dict(rtol=1e-6, atol=1e-8, error_scale=[1, 1, 1, 1, 0])
    free = solve_dae(fun_index1, (0.0, T_END), z0, zp0, **opts)
    assert free.success, free.message
    drift_free = np.abs(np.hypot(free.y[:, 0], free.y[:, 1]) - 1.0).max()
    assert drift_free > 1e-6

    calls = []

    def project(t, z, zp):
        calls.append(t)
        return project_index1(t, z, zp)

    solver = BDF(fun_index1, 0.0, z0, zp0, T_END, project=project, **opts)
    while solver.status == "running":
        solver.step()
        assert calls[-1] == solver.t
        assert abs(np.hypot(solver.y[0], solver.y[1]) - 1.0) < 1e-14
        np.testing.assert_allclose(solver.D[0], solver.y, rtol=4e-16, atol=1e-15)  # rounding
    assert solver.status == "finished"
    assert len(calls) == solver.n_steps
    theta = np.arctan2(solver.y[0], -solver.y[1])
    assert abs(theta - theta_ref(T_END)[0]) < 1e-4        # measured 8.3e-7

    res = solve_dae(fun_index1, (0.0, T_END), z0, zp0, project=project_index1, **opts)
    assert res.success
    assert np.abs(np.hypot(res.y[:, 0], res.y[:, 1]) - 1.0).max() < 1e-14
    assert np.abs(res.y[:, 0] * res.y[:, 2] + res.y[:, 1] * res.y[:, 3]).max() < 1e-13
