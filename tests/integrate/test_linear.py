"""BDF on linear ODEs written as DAEs ``F = y' - A y``, against ``expm(A t) y0``.

Errors are measured in units of the tolerance as in scipy's ``test_ivp``
(``compute_error``); the order test fits the slope of log(error) over log(h)
as in diffrax's ``test_ode_order``.
"""

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.stats import linregress

from fmbs.integrate import BDF, solve_dae
from fmbs.integrate.bdf import change_D, difference_operator, update_D

# A stable, mildly stiff system (eigenvalues about -1, -2, -5), integrated on [0, 2].
A_DECAY = np.array([[-1.0, 0.5, 0.0], [0.2, -2.0, 0.3], [0.0, 0.1, -5.0]])
# An oscillating system (eigenvalues -0.75 +- 2.4i), used for order and dense output.
A_OSC = np.array([[-1.0, 2.0], [-3.0, -0.5]])


def fun_linear(A):
    return lambda t, y, yp: yp - A @ y


def jac_linear(A):
    identity = np.eye(A.shape[0])
    return lambda t, y, yp, cj: cj * identity - A


def sol_linear(A, y0):
    """Exact solution ``expm(A t) y0`` through the eigendecomposition (fast for many t).

    Checked against ``scipy.linalg.expm`` at one time point.
    """
    lam, V = np.linalg.eig(A)
    c = np.linalg.solve(V, y0)

    def sol(t):
        t = np.asarray(t, dtype=float)
        y = np.real((V * np.exp(np.multiply.outer(t, lam))[..., None, :]) @ c)
        return y

    np.testing.assert_allclose(sol(0.7), expm(0.7 * A) @ y0, rtol=1e-12, atol=1e-14)
    return sol


def compute_error(y, y_true, rtol, atol):
    """RMS over components of the error in units of ``atol + rtol |y_true|``, per time."""
    e = (y - y_true) / (atol + rtol * np.abs(y_true))
    return np.sqrt(np.sum(e**2, axis=-1) / e.shape[-1])


@pytest.mark.parametrize("use_jac", [True, False], ids=["jac", "fd"])
@pytest.mark.parametrize("rtol", [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8])
def test_linear_error_in_tolerance_units(rtol, use_jac):
    # This is a global error, so tolerance proportionality is not exact. Down to
    # rtol 1e-5 it stays below 5 tolerance units (scipy's bound; measured <= 3.7).
    # Tighter, the accumulation over 100-190 steps (and Newton's stopping error,
    # <= 0.33 units per step as in IDA) raises it: measured 5.5 / 10.4 / 15.9 at
    # 1e-6 / 1e-7 / 1e-8; scipy's BDF on the same problem: 5.9 at 1e-6, 12.2 at 1e-8.
    # Bounds 10 (1e-6) and 40.
    atol = 1e-3 * rtol
    y0 = np.ones(3)
    res = solve_dae(fun_linear(A_DECAY), (0.0, 2.0), y0, A_DECAY @ y0, rtol=rtol, atol=atol,
                    jac=jac_linear(A_DECAY) if use_jac else None)
    assert res.success, res.message
    sol = sol_linear(A_DECAY, y0)
    y_true = np.array([sol(t) for t in res.t])
    e = compute_error(res.y, y_true, rtol, atol)
    bound = 5 if rtol >= 1e-5 else 10 if rtol >= 1e-6 else 40
    assert e.max() < bound
    # yp is only O(h^k)-accurate relative to |yp| ~ |A| |y|; 10 x the y bound.
    yp_err = compute_error(res.yp, y_true @ A_DECAY.T, rtol, atol)
    assert yp_err.max() < 10 * bound
    # Cost: measured 57..240 (jac) / 75..285 (fd) residuals, 6..15 Jacobians.
    assert res.stats["nfev"] < (400 if use_jac else 500)
    assert 0 < res.stats["njev"] < 30


@pytest.mark.parametrize("ndf", [False, True], ids=["bdf", "ndf"])
def test_stiff_linear_cost_and_accuracy(ndf):
    # Eigenvalues down to about -500: a stiff problem must not take 1/500-sized steps.
    A = np.array([[-1.0, 0.5, 0.0], [0.2, -20.0, 0.3], [0.0, 10.0, -500.0]])
    y0 = np.ones(3)
    rtol, atol = 1e-5, 1e-8
    res = solve_dae(fun_linear(A), (0.0, 20.0), y0, A @ y0, rtol=rtol, atol=atol,
                    jac=jac_linear(A), ndf=ndf)
    assert res.success, res.message
    sol = sol_linear(A, y0)
    e = compute_error(res.y, np.array([sol(t) for t in res.t]), rtol, atol)
    assert e.max() < 10         # measured 3.1 (BDF) and 5.0 (NDF) over 20 s
    assert res.stats["n_steps"] < 400      # measured 231 / 220


@pytest.mark.parametrize("order", [1, 2, 3, 4, 5])
def test_order_of_convergence(order):
    # Fixed step h and fixed order k, started from exact past values (the
    # `history` argument), so that the global error is C h^k from the first step.
    # Slope of log(error) over log(h) must equal k within 0.3.
    y0 = np.array([1.0, 0.5])
    sol = sol_linear(A_OSC, y0)
    t_end = 2.0
    hs, errors = [], []
    for n_steps in (40, 57, 80, 113, 160, 226, 320):
        h = t_end / n_steps
        history = np.array([sol(-j * h) for j in range(1, order + 1)])
        solver = BDF(fun_linear(A_OSC), 0.0, y0, A_OSC @ y0, t_end, rtol=1e-13, atol=1e-13,
                     jac=jac_linear(A_OSC), max_order=order, first_step=h, max_step=h,
                     fixed_step=True, fixed_order=True, history=history)
        while solver.status == "running":
            solver.step()
        assert solver.status == "finished"
        assert solver.n_steps == n_steps
        hs.append(h)
        errors.append(np.max(np.abs(solver.y - sol(t_end))))
    slope = linregress(np.log(hs), np.log(errors)).slope
    assert abs(slope - order) < 0.3, (slope, errors)


def test_dense_output_inside_steps():
    # The interpolant over a step must be about as accurate as the step's end
    # points. Error unit: atol + rtol * max|y| (the solution crosses zero, so a
    # pointwise relative unit is meaningless here). At 9 interior points of every
    # step the y error must be <= 2 x the larger end-point error + 1 unit; the
    # interpolant's yp (one order lower) <= 10 x that + 10 units (relative to max|yp|).
    y0 = np.array([1.0, 0.5])
    sol = sol_linear(A_OSC, y0)
    rtol, atol = 1e-6, 1e-9
    unit = atol + rtol * np.abs(np.array([sol(t) for t in np.linspace(0, 3, 301)])).max()
    unit_yp = unit * np.abs(A_OSC).sum(axis=1).max()
    solver = BDF(fun_linear(A_OSC), 0.0, y0, A_OSC @ y0, 3.0, rtol=rtol, atol=atol)
    err_old = 0.0
    worst_ratio, worst_ratio_yp = 0.0, 0.0
    while solver.status == "running":
        solver.step()
        dense = solver.dense_output()
        err_new = np.abs(solver.y - sol(solver.t)).max() / unit
        ts = np.linspace(solver.t_old, solver.t, 11)[1:-1]
        y, yp = dense.evaluate(ts)
        assert y.shape == (2, 9) and yp.shape == (2, 9)
        y_true = np.array([sol(t) for t in ts]).T
        err_dense = np.abs(y - y_true).max() / unit
        err_dense_yp = np.abs(yp - A_OSC @ y_true).max() / unit_yp
        worst_ratio = max(worst_ratio, err_dense / (2 * max(err_old, err_new) + 1))
        worst_ratio_yp = max(worst_ratio_yp, err_dense_yp / (10 * max(err_old, err_new) + 10))
        err_old = err_new
        # Scalar evaluation: the end point is reproduced up to rounding, and for pure
        # BDF the interpolant's slope there is the method's yp (rounding / h).
        np.testing.assert_allclose(dense(solver.t), solver.y, rtol=1e-12, atol=1e-14)
        slope_rounding = 1e3 * np.finfo(float).eps * np.abs(solver.y).max() / solver.step_size
        np.testing.assert_allclose(dense.derivative(solver.t), solver.yp, rtol=1e-9,
                                   atol=slope_rounding)
    assert worst_ratio <= 1.0
    assert worst_ratio_yp <= 1.0


def test_statistics_are_consistent():
    y0 = np.array([1.0, 0.5])
    res = solve_dae(fun_linear(A_OSC), (0.0, 5.0), y0, A_OSC @ y0, rtol=1e-6, atol=1e-9)
    st = res.stats
    assert res.success
    assert st["nfev"] > 0 and 0 < st["nlu"] <= st["nfev"]
    assert 0 < st["njev"] <= st["nlu"]
    assert st["n_steps"] == len(res.t) - 1          # t_eval None: t0 and every step
    assert st["n_rejected"] == st["n_error_test_failures"] + st["n_newton_failures"]
    assert st["wall_s"] > 0
    assert res.t[0] == 0.0 and res.t[-1] == 5.0
    assert np.all(np.diff(res.t) > 0)
    assert res.y.shape == res.yp.shape == (len(res.t), 2)
    # The finite-difference Jacobian costs n residuals per evaluation.
    assert st["nfev"] >= 2 * st["njev"] + st["n_steps"]


def test_method_by_name_and_max_step():
    y0 = np.array([1.0, 0.5])
    res = solve_dae(fun_linear(A_OSC), (0.0, 2.0), y0, A_OSC @ y0, method="BDF",
                    max_step=0.05)
    assert res.success
    assert np.diff(res.t).max() <= 0.05 * (1 + 1e-12)


def test_t_eval_output_matches_exact_solution():
    # Interpolated output must be as accurate as stepped output (same bound as the
    # tolerance test at rtol 1e-5: 5 units).
    y0 = np.ones(3)
    sol = sol_linear(A_DECAY, y0)
    t_eval = np.linspace(0.0, 2.0, 37)
    rtol, atol = 1e-5, 1e-8
    res = solve_dae(fun_linear(A_DECAY), (0.0, 2.0), y0, A_DECAY @ y0, t_eval=t_eval,
                    rtol=rtol, atol=atol)
    assert res.success
    np.testing.assert_array_equal(res.t, t_eval)
    e = compute_error(res.y, np.array([sol(t) for t in t_eval]), rtol, atol)
    assert e.max() < 5


@pytest.mark.parametrize("order", [1, 2, 3, 4, 5])
def test_difference_table_operations_are_exact_for_polynomials(order):
    # change_D re-interpolates the history; update_D appends a point. Both must
    # be exact for a polynomial of degree `order` (values at equally spaced points).
    rng = np.random.default_rng(order)
    coef = rng.standard_normal((order + 1, 2))

    def poly(t):
        return np.polynomial.polynomial.polyval(t, coef).T

    h, factor = 0.3, 0.55
    P = difference_operator(order)
    D = np.zeros((8, 2))
    D[:order + 1] = P @ np.array([poly(-j * h) for j in range(order + 1)])
    change_D(D, order, factor)
    values = P @ D[:order + 1]          # P is its own inverse
    expected = np.array([poly(-j * factor * h) for j in range(order + 1)])
    np.testing.assert_allclose(values, expected, rtol=1e-12, atol=1e-12)

    # New point y(h') with h' = factor * h: d = nabla^{k+1} y_{n+1} from the predictor.
    h_new = factor * h
    y_new = poly(h_new)
    d = y_new - D[:order + 1].sum(axis=0)
    update_D(D, order, d)
    values = difference_operator(order) @ D[:order + 1]
    expected = np.array([poly(h_new - j * h_new) for j in range(order + 1)])
    np.testing.assert_allclose(values, expected, rtol=1e-12, atol=1e-12)
