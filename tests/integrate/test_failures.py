"""Failures are a status plus a message (never a hang); bad arguments raise ValueError."""

import time

import numpy as np
import pytest

from fmbs.integrate import BDF, Event, solve_dae


def fun_decay(t, y, yp):
    return yp + y


Y0 = np.array([1.0, 2.0])
YP0 = -Y0


def nan_after(t_bad, component, value=np.nan):
    def fun(t, y, yp):
        r = np.array([yp[0] + y[0], y[1] - np.exp(-t)])
        if t >= t_bad:
            r[component] = value
        return r
    return fun


@pytest.fixture(scope="module")
def compiled():
    """One short run first, so that the timed runs below time the failure, not numba's
    first compilation of the integrator (which a cold cache puts in whichever test is first)."""
    solve_dae(fun_decay, (0.0, 0.01), Y0, YP0)


def test_nan_residual_fails_with_time_and_component_name(compiled):
    names = ["x", "lambda[joint3.x]"]
    start = time.perf_counter()
    res = solve_dae(nan_after(0.0123, 1), (0.0, 1.0), [1.0, 1.0], [-1.0, -1.0], rtol=1e-6,
                    atol=1e-9, component_names=names)
    assert time.perf_counter() - start < 5.0
    assert res.status == "failed" and not res.success
    assert "residual component 'lambda[joint3.x]' is NaN at t = 0.0123 s" in res.message
    # Everything computed before the failure is returned.
    assert len(res.t) == res.stats["n_steps"] + 1
    assert 0.012 < res.t[-1] < 0.0123
    np.testing.assert_allclose(res.y[:, 0], np.exp(-res.t), rtol=1e-5)
    assert res.stats["n_newton_failures"] > 0


def test_inf_residual_without_names():
    res = solve_dae(nan_after(0.5, 0, np.inf), (0.0, 1.0), [1.0, 1.0], [-1.0, -1.0])
    assert res.status == "failed"
    assert "residual component 0 is inf at t = 0.5 s" in res.message


def test_singular_iteration_matrix_fails_clearly(compiled):
    # The second unknown never enters the residual: dF/dy + cj dF/dyp is singular
    # for every h, so step reductions cannot help.
    def fun(t, y, yp):
        return np.array([yp[0] + y[0], y[0] - np.exp(-t)])

    start = time.perf_counter()
    res = solve_dae(fun, (0.0, 1.0), [1.0, 0.0], [-1.0, 0.0], component_names=["x", "z"])
    assert time.perf_counter() - start < 5.0
    assert res.status == "failed"
    assert "singular" in res.message
    assert "'z'" in res.message
    assert "t = 0" in res.message


def test_max_steps_is_a_failure():
    res = solve_dae(fun_decay, (0.0, 10.0), Y0, YP0, max_steps=5)
    assert res.status == "failed"
    assert "max_steps = 5" in res.message and "t = " in res.message
    assert res.stats["n_steps"] == 5 and len(res.t) == 6


def test_step_below_min_step_names_t_and_h():
    # A step-size floor far above what the fast transient needs.
    def fun(t, y, yp):
        return yp + 1e4 * (y - np.cos(t))

    res = solve_dae(fun, (0.0, 1.0), [0.0], [1e4], min_step=0.05, rtol=1e-8, atol=1e-10)
    assert res.status == "failed"
    assert "Step size h = " in res.message and "minimum step" in res.message
    assert "at t = " in res.message


def test_stepping_finished_solver_raises():
    solver = BDF(fun_decay, 0.0, Y0, YP0, 0.1)
    while solver.status == "running":
        solver.step()
    assert solver.status == "finished"
    with pytest.raises(RuntimeError):
        solver.step()


def test_dense_output_before_step_raises():
    with pytest.raises(RuntimeError):
        BDF(fun_decay, 0.0, Y0, YP0, 1.0).dense_output()


def test_jac_with_wrong_shape():
    with pytest.raises(ValueError, match="`jac`"):
        solve_dae(fun_decay, (0.0, 1.0), Y0, YP0, jac=lambda t, y, yp, cj: np.eye(3))


@pytest.mark.parametrize("kwargs, name", [
    (dict(y0=[[1.0, 2.0]]), "`y0`"),
    (dict(y0=[]), "`y0`"),
    (dict(y0=[1.0, np.nan]), "`y0`"),
    (dict(yp0=[1.0]), "`yp0`"),
    (dict(yp0=[1.0, np.inf]), "`yp0`"),
    (dict(t_span=(1.0, 0.0)), "`t_span`"),
    (dict(t_span=(0.0, np.nan)), "`t_span[1]`"),
    (dict(t_span=(0.0, 1.0, 2.0)), "`t_span`"),
    (dict(rtol=0.0), "`rtol`"),
    (dict(rtol=-1e-3), "`rtol`"),
    (dict(rtol=1e-20), "`rtol`"),
    (dict(atol=-1.0), "`atol`"),
    (dict(atol=0.0), "`atol`"),
    (dict(atol=[1e-6, 1e-6, 1e-6]), "`atol`"),
    (dict(max_order=0), "`max_order`"),
    (dict(max_order=6), "`max_order`"),
    (dict(first_step=-1.0), "`first_step`"),
    (dict(first_step=2.0), "`first_step`"),
    (dict(max_step=0.0), "`max_step`"),
    (dict(min_step=-1.0), "`min_step`"),
    (dict(max_steps=0), "`max_steps`"),
    (dict(error_scale=[1.0]), "`error_scale`"),
    (dict(error_scale=[1.0, -1.0]), "`error_scale`"),
    (dict(error_scale=[0.0, 0.0]), "`error_scale`"),
    (dict(index2=[1, 0]), "`index2`"),
    (dict(component_names=["a"]), "`component_names`"),
    (dict(fun=None), "`fun`"),
    (dict(fun=lambda t, y, yp: np.zeros(3)), "`fun`"),
    (dict(fun=lambda t, y, yp: np.array([np.nan, 0.0])), "`fun`"),
    (dict(jac="analytic"), "`jac`"),
    (dict(project=1.0), "`project`"),
    (dict(t_eval=[0.5, 2.0]), "`t_eval`"),
    (dict(t_eval=[0.5, 0.2]), "`t_eval`"),
    (dict(method="RK45"), "`method`"),
    (dict(callback=3), "`callback`"),
    (dict(history=[[1.0, 2.0]]), "`first_step`"),
    (dict(history=[[1.0, 2.0, 3.0]], first_step=0.1), "`history`"),
])
def test_bad_arguments_name_the_argument(kwargs, name):
    args = dict(fun=fun_decay, t_span=(0.0, 1.0), y0=Y0, yp0=YP0)
    args.update(kwargs)
    with pytest.raises(ValueError) as info:
        solve_dae(args.pop("fun"), args.pop("t_span"), args.pop("y0"), args.pop("yp0"), **args)
    assert name in str(info.value)


@pytest.mark.parametrize("kwargs, name", [
    (dict(direction=2), "`direction`"),
    (dict(terminal=-1), "`terminal`"),
    (dict(fun=None), "`fun`"),
])
def test_bad_event_arguments(kwargs, name):
    args = dict(fun=lambda t, y, yp: y[0])
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        Event(**args)
