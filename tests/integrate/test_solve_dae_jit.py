"""`solve_dae_jit`: the one BDF with numba residuals, against its interpreted source (the
oracle), the Test Set's reference solution of Andrews' squeezer, analytic event times, and
its own results for other chunk sizes; failures and bad arguments.

All problems take their parameters as one float64 array (``args``), so the compiled
loop is built once for that type (the default ``args``, an empty int64 array, uses the loop
of fmbs's models).
"""

import time

import numpy as np
import pytest
from numba import njit
from scipy.linalg import expm
from scipy.optimize import brentq

from fmbs.integrate import Event, solve_dae_jit

STAT_KEYS = ("nfev", "njev", "nlu", "n_steps", "n_rejected", "n_error_test_failures",
             "n_newton_failures")


# ----------------------------------------------------------------------- problems
@njit(cache=True)
def fun_linear(t, y, yp, a, out):
    """``F = y' - A y`` with ``A = a.reshape(n, n)``."""
    n = y.size
    for i in range(n):
        acc = yp[i]
        for j in range(n):
            acc -= a[i * n + j] * y[j]
        out[i] = acc


@njit(cache=True)
def jac_linear(t, y, yp, cj, a, J):
    n = y.size
    for i in range(n):
        for j in range(n):
            J[i, j] = -a[i * n + j]
        J[i, i] += cj


A_DECAY = np.array([[-1.0, 0.5, 0.0], [0.2, -2.0, 0.3], [0.0, 0.1, -5.0]])


@njit(cache=True)
def fun_robertson(t, y, yp, k, out):
    out[0] = yp[0] + k[0] * y[0] - k[1] * y[1] * y[2]
    out[1] = yp[1] - k[0] * y[0] + k[1] * y[1] * y[2] + k[2] * y[1] * y[1]
    out[2] = y[0] + y[1] + y[2] - 1.0


@njit(cache=True)
def jac_robertson(t, y, yp, cj, k, J):
    J[0, 0] = k[0] + cj
    J[0, 1] = -k[1] * y[2]
    J[0, 2] = -k[1] * y[1]
    J[1, 0] = -k[0]
    J[1, 1] = k[1] * y[2] + 2 * k[2] * y[1] + cj
    J[1, 2] = k[1] * y[1]
    J[2, 0] = J[2, 1] = J[2, 2] = 1.0


K_ROBERTSON = np.array([0.04, 1e4, 3e7])
Y0_ROB = np.array([1.0, 0.0, 0.0])
YP0_ROB = np.array([-0.04, 0.04, 0.0])

G = 9.81
THETA0 = 0.5
G_ARR = np.array([G])


@njit(cache=True)
def fun_ggl(t, z, zp, g, out):
    x, y, u, w, lam, mu = z[0], z[1], z[2], z[3], z[4], z[5]
    out[0] = zp[0] - u + x * mu
    out[1] = zp[1] - w + y * mu
    out[2] = zp[2] + x * lam
    out[3] = zp[3] + g[0] + y * lam
    out[4] = x * x + y * y - 1.0
    out[5] = x * u + y * w


@njit(cache=True)
def jac_ggl(t, z, zp, cj, g, J):
    x, y, u, w, lam, mu = z[0], z[1], z[2], z[3], z[4], z[5]
    J[0, 0] = cj + mu
    J[0, 2] = -1.0
    J[0, 5] = x
    J[1, 1] = cj + mu
    J[1, 3] = -1.0
    J[1, 5] = y
    J[2, 0] = lam
    J[2, 2] = cj
    J[2, 4] = x
    J[3, 1] = lam
    J[3, 3] = cj
    J[3, 4] = y
    J[4, 0] = 2 * x
    J[4, 1] = 2 * y
    J[5, 0] = u
    J[5, 1] = w
    J[5, 2] = x
    J[5, 3] = y


@njit(cache=True)
def jac_yp_ggl(t, z, zp, cj, g, B):
    """dF/dz' of `fun_ggl`: the identity on x, y, u, w."""
    for i in range(4):
        B[i, i] = 1.0


@njit(cache=True)
def jac_yp_identity(t, y, yp, cj, a, B):
    """dF/dy' of `fun_linear` (and of the first two rows of `fun_robertson`): I."""
    for i in range(y.size):
        B[i, i] = 1.0


@njit(cache=True)
def jac_yp_robertson(t, y, yp, cj, k, B):
    B[0, 0] = 1.0
    B[1, 1] = 1.0


@njit(cache=True)
def jac_yp_andrews(t, y, yp, cj, pv, B):
    """dF/dy' of Andrews' squeezer (q' - v, v' - w rows): I on the first 14 rows."""
    for i in range(14):
        B[i, i] = 1.0


def initial_ggl():
    x, y = np.sin(THETA0), -np.cos(THETA0)
    lam = G * np.cos(THETA0)
    return (np.array([x, y, 0.0, 0.0, lam, 0.0]),
            np.array([0.0, 0.0, -x * lam, -G - y * lam, 0.0, 0.0]))


@njit(cache=True)
def fun_index1(t, z, zp, g, out):
    x, y, u, w, lam = z[0], z[1], z[2], z[3], z[4]
    out[0] = zp[0] - u
    out[1] = zp[1] - w
    out[2] = zp[2] + x * lam
    out[3] = zp[3] + g[0] + y * lam
    out[4] = x * zp[2] + y * zp[3] + u * u + w * w


@njit(cache=True)
def project_index1(t, z, zp, g):
    """q onto the circle, v onto its tangent; lam and zp made consistent (in place)."""
    r = np.hypot(z[0], z[1])
    x, y = z[0] / r, z[1] / r
    radial = x * z[2] + y * z[3]
    u, w = z[2] - radial * x, z[3] - radial * y
    lam = u * u + w * w - g[0] * y
    z[0], z[1], z[2], z[3], z[4] = x, y, u, w, lam
    zp[0], zp[1], zp[2], zp[3] = u, w, -x * lam, -g[0] - y * lam


@njit(cache=True)
def fun_nan_after(t, y, yp, p, out):
    """``y0' = -y0``, ``y1 = exp(-t)``; component ``p[1]`` set to ``p[2]`` from ``t = p[0]``."""
    out[0] = yp[0] + y[0]
    out[1] = y[1] - np.exp(-t)
    if t >= p[0]:
        out[int(p[1])] = p[2]


@njit(cache=True)
def fun_decay(t, y, yp, args, out):
    for i in range(y.size):
        out[i] = yp[i] + y[i]


# ----------------------------------------------------------------------- helpers
def assert_same_run(res, ref, rtol=0.0):
    """Same status, message, statistics and steps; outputs equal to ``rtol``."""
    assert res.status == ref.status
    assert res.message == ref.message
    assert {k: res.stats[k] for k in STAT_KEYS} == {k: ref.stats[k] for k in STAT_KEYS}
    np.testing.assert_array_equal(res.t, ref.t)
    np.testing.assert_allclose(res.y, ref.y, rtol=rtol, atol=0)
    np.testing.assert_allclose(res.yp, ref.yp, rtol=rtol, atol=0)


# ----------------------------------------------------------------------- the oracle
# The compiled loop against its own source run by the Python interpreter (oracle.py), with
# the same compiled residuals: the same operations in the same order (the LAPACK and BLAS
# calls are the same routines, scalar powers the C library's pow in both), so the runs agree
# to the last bit (measured). Tolerance 1e-13 relative: what a different pow or sqrt in the
# last bit could change over a few hundred steps without changing the step sequence.
@pytest.mark.parametrize("use_jac, use_jac_yp", [(True, False), (False, False), (True, True),
                                                (False, True)],
                         ids=["jac", "fd", "jac+jac_yp", "fd+jac_yp"])
def test_compiled_loop_matches_its_interpreted_source(use_jac, use_jac_yp):
    z0, zp0 = initial_ggl()
    opts = dict(args=G_ARR, jac=jac_ggl if use_jac else None, rtol=1e-6, atol=1e-8,
                jac_yp=jac_yp_ggl if use_jac_yp else None,
                index2=np.array([False] * 4 + [True] * 2))
    res = solve_dae_jit(fun_ggl, (0.0, 1.0), z0, zp0, **opts)
    ref = solve_dae_jit(fun_ggl, (0.0, 1.0), z0, zp0, interpreted=True, **opts)
    assert res.success, res.message
    assert res.stats["n_error_test_failures"] > 0 and res.stats["njev"] > 5
    assert_same_run(res, ref, rtol=1e-13)


def test_interpreted_source_with_projection_and_t_eval():
    z0, zp0 = (v[:5] for v in initial_ggl())
    opts = dict(args=G_ARR, project=project_index1, rtol=1e-6, atol=1e-8,
                error_scale=[1, 1, 1, 1, 0], t_eval=np.linspace(0.0, 1.0, 23))
    res = solve_dae_jit(fun_index1, (0.0, 1.0), z0, zp0, **opts)
    ref = solve_dae_jit(fun_index1, (0.0, 1.0), z0, zp0, interpreted=True, **opts)
    assert res.success
    assert_same_run(res, ref, rtol=1e-13)


# ----------------------------------------------------------------------- references
def test_linear_decay_against_expm():
    # rtol 1e-8: the error in units of atol + rtol |y| stays below 40 (bound of
    # test_linear.py for the same problem through solve_dae).
    y0 = np.ones(3)
    rtol, atol = 1e-8, 1e-11
    for jac, jac_yp in ((jac_linear, None), (None, None), (jac_linear, jac_yp_identity)):
        res = solve_dae_jit(fun_linear, (0.0, 2.0), y0, A_DECAY @ y0, args=A_DECAY.ravel(),
                            jac=jac, jac_yp=jac_yp, rtol=rtol, atol=atol)
        assert res.success
        y_true = np.array([expm(t * A_DECAY) @ y0 for t in res.t])
        e = np.sqrt(np.mean(((res.y - y_true) / (atol + rtol * np.abs(y_true))) ** 2, axis=1))
        assert e.max() < 40


@pytest.mark.parametrize("t_end, y_ref, bound", [
    (40.0, [0.7158270687, 9.185534764e-6, 0.2841637457], 1e-4),
    (4e10, [5.20834518e-08, 2.08333818e-13, 9.99999948e-01], 1e-2)])
def test_robertson_against_reference(t_end, y_ref, bound):
    # References and bounds as test_robertson.py (Hairer & Wanner at t = 40; scipy's Radau
    # at rtol 1e-12 at t = 4e10).
    for jac, jac_yp in ((jac_robertson, None), (None, None), (jac_robertson, jac_yp_robertson)):
        res = solve_dae_jit(fun_robertson, (0.0, t_end), Y0_ROB, YP0_ROB, args=K_ROBERTSON,
                            jac=jac, jac_yp=jac_yp, rtol=1e-6, atol=1e-10)
        assert res.success, res.message
        assert (np.abs(res.y[-1] - y_ref) / y_ref).max() < bound


def test_andrews_minimal_against_test_set_reference():
    # Andrews' squeezer (Hairer & Wanner; Test Set for IVP solvers): significant correct
    # digits of the angles at t = 0.03 s, measured 5.82 at rtol 1e-8 (IDAS: 5.86); > 5.5.
    import validation.andrews_minimal as am
    p = am.load_parameters()
    y0, yp0 = am.initial_values(p)
    res = solve_dae_jit(am.residual_jit, (0.0, am.T_END), y0, yp0, args=am.parameter_vector(p),
                        rtol=1e-8, atol=1e-8)
    assert res.success, res.message
    assert am.scd(res.y[-1, :7], p["q_ref"]) > 5.5


def test_andrews_analytic_jacobian_matches_finite_differences():
    # The benchmark's jac_andrews against central differences of the residual
    # (dF/dy + cj dF/dyp, step 1e-6 max(1, |y_j|)) at the initial state and at four
    # random states (angles +-0.3, velocities ~50, accelerations ~1e3, multipliers ~10):
    # measured <= 5e-9 relative to each row's largest entry; bound 1e-6.
    import benchmarks.andrews_vs_idas as bench
    import validation.andrews_minimal as am
    pv = am.parameter_vector(am.load_parameters())
    y0, _ = am.initial_values()
    rng = np.random.default_rng(3)
    spread = np.r_[0.3 * np.ones(7), 50 * np.ones(7), 1e3 * np.ones(7), 10 * np.ones(6)]
    fp, fm = np.empty(27), np.empty(27)
    for trial in range(5):
        y = y0 + (trial > 0) * spread * rng.standard_normal(27)
        yp = rng.standard_normal(27)
        cj = 10.0 ** rng.uniform(1, 5)
        J = np.zeros((27, 27), order="F")
        bench.jac_andrews(0.0, y, yp, cj, pv, J)
        J_fd = np.empty((27, 27))
        for j in range(27):
            e = np.zeros(27)
            e[j] = 1e-6 * max(1.0, abs(y[j]))
            am.residual_jit(0.0, y + e, yp + cj * e, pv, fp)
            am.residual_jit(0.0, y - e, yp - cj * e, pv, fm)
            J_fd[:, j] = (fp - fm) / (2 * e[j])
        err = np.abs(J - J_fd) / np.abs(J_fd).max(axis=1, keepdims=True)
        assert err.max() < 1e-6, (trial, err.max())
    # And it drives the solver to the same accuracy (1e-8: measured scd 5.74).
    p = am.load_parameters()
    y0, yp0 = am.initial_values(p)
    res = solve_dae_jit(am.residual_jit, (0.0, am.T_END), y0, yp0, args=pv,
                        jac=bench.jac_andrews, rtol=1e-8, atol=1e-8)
    assert res.success
    assert am.scd(res.y[-1, :7], p["q_ref"]) > 5.5


def test_kept_jacobian_on_andrews_against_test_set_reference():
    # With jac_yp the Jacobian is kept over changes of h (bdf.reform) and evaluated anew only
    # when Newton fails or converges slowly with it, or after 51 steps: the same accuracy
    # (scd > 5.5, as above; measured 5.62 with, 5.59 without) from fewer Jacobians (measured
    # 69 instead of 541 at rtol 1e-8).
    import benchmarks.andrews_vs_idas as bench
    import validation.andrews_minimal as am
    p = am.load_parameters()
    y0, yp0 = am.initial_values(p)
    pv = am.parameter_vector(p)
    runs = [solve_dae_jit(am.residual_jit, (0.0, am.T_END), y0, yp0, args=pv,
                          jac=bench.jac_andrews, jac_yp=jac_yp, rtol=1e-8, atol=1e-8)
            for jac_yp in (None, jac_yp_andrews)]
    for res in runs:
        assert res.success, res.message
        assert am.scd(res.y[-1, :7], p["q_ref"]) > 5.5
    assert runs[1].stats["njev"] < 0.5 * runs[0].stats["njev"]
    assert runs[1].stats["nlu"] >= runs[1].stats["njev"]


def test_error_test_failures_are_attributed_to_the_leading_component():
    # y1' = -y1, y2' = -50 y2 from a first step of 0.1 s: the fast decay exp(-50 t) fails
    # the first error tests (its local error e^-5 against e^-0.1 for y1); every failure is
    # counted once, at the component with the largest weighted error.
    a = np.array([-1.0, 0.0, 0.0, -50.0])
    y0 = np.array([1.0, 1.0])
    res = solve_dae_jit(fun_linear, (0.0, 1.0), y0, a.reshape(2, 2) @ y0, args=a,
                        jac=jac_linear, rtol=1e-6, atol=1e-9, first_step=0.1,
                        component_names=["slow", "fast"])
    counts = res.stats["error_test_components"]
    assert res.stats["n_error_test_failures"] > 0
    assert sum(counts.values()) == res.stats["n_error_test_failures"]
    assert next(iter(counts)) == "fast"


# ----------------------------------------------------------------------- chunks, callback
def test_results_do_not_depend_on_chunk_steps():
    z0, zp0 = initial_ggl()
    runs = [solve_dae_jit(fun_ggl, (0.0, 2.0), z0, zp0, args=G_ARR, rtol=1e-6, atol=1e-8,
                          error_scale=[1, 1, 1, 1, 0, 0], chunk_steps=c)
            for c in (1, 7, 2000)]
    for r in runs[1:]:
        assert_same_run(r, runs[0])
    t_eval = np.linspace(0.0, 2.0, 101)
    runs = [solve_dae_jit(fun_ggl, (0.0, 2.0), z0, zp0, args=G_ARR, rtol=1e-6, atol=1e-8,
                          error_scale=[1, 1, 1, 1, 0, 0], t_eval=t_eval, chunk_steps=c)
            for c in (1, 7, 2000)]
    for r in runs[1:]:
        assert_same_run(r, runs[0])


@pytest.mark.parametrize("chunk_steps", [1, 7, 2000])
def test_callback_sees_every_point_and_stop_ends_the_run(chunk_steps):
    y0 = np.ones(3)
    full = solve_dae_jit(fun_linear, (0.0, 2.0), y0, A_DECAY @ y0, args=A_DECAY.ravel())
    seen = []

    def callback(t, y, yp):
        seen.append((t, y.copy(), yp.copy()))
        return "stop" if t > 1.0 else None

    res = solve_dae_jit(fun_linear, (0.0, 2.0), y0, A_DECAY @ y0, args=A_DECAY.ravel(),
                        callback=callback, chunk_steps=chunk_steps)
    assert res.status == "finished" and res.success
    assert res.message == "stopped by callback"
    m = len(seen)
    assert m == len(res.t) and res.t[-1] > 1.0 and res.t[-2] <= 1.0
    np.testing.assert_array_equal(res.t, full.t[:m])
    np.testing.assert_array_equal(res.y, full.y[:m])
    np.testing.assert_array_equal(np.array([s[1] for s in seen]), res.y)
    # Statistics as of the stopping point, whatever the chunk size.
    assert res.stats["n_steps"] == m - 1


# ----------------------------------------------------------------------- failures
def test_nan_residual_fails_naming_component():
    names = ["x", "lambda[joint3.x]"]
    start = time.perf_counter()
    res = solve_dae_jit(fun_nan_after, (0.0, 1.0), [1.0, 1.0], [-1.0, -1.0],
                        args=np.array([0.0123, 1.0, np.nan]), rtol=1e-6, atol=1e-9,
                        component_names=names)
    assert time.perf_counter() - start < 5.0
    assert res.status == "failed" and not res.success
    assert "residual component 'lambda[joint3.x]' is NaN at t = 0.0123 s" in res.message
    assert len(res.t) == res.stats["n_steps"] + 1
    assert 0.012 < res.t[-1] < 0.0123
    np.testing.assert_allclose(res.y[:, 0], np.exp(-res.t), rtol=1e-5)
    assert res.stats["n_newton_failures"] > 0


def test_inf_residual_without_names():
    res = solve_dae_jit(fun_nan_after, (0.0, 1.0), [1.0, 1.0], [-1.0, -1.0],
                        args=np.array([0.5, 0.0, -np.inf]))
    assert res.status == "failed"
    assert "residual component 0 is -inf at t = 0.5 s" in res.message


def test_max_steps_failure_and_default_args():
    y0 = np.array([1.0, 2.0])
    res = solve_dae_jit(fun_decay, (0.0, 10.0), y0, -y0, max_steps=5)
    assert res.status == "failed"
    assert res.message.startswith("Reached max_steps = 5 accepted steps at t = ")
    assert res.stats["n_steps"] == 5 and len(res.t) == 6
    ok = solve_dae_jit(fun_decay, (0.0, 10.0), y0, -y0)
    assert ok.success
    np.testing.assert_allclose(ok.y[-1], y0 * np.exp(-10.0), rtol=1e-3)


@pytest.mark.parametrize("rtol", [1e-6, 1e-2])
def test_min_step_failure_names_t_h_and_reason(rtol):
    # Steps of at least 0.05 s: at rtol 1e-6 the first error test already fails, at
    # 1e-2 the NaN from t = 0.5 s stops the run.
    p = np.array([0.5, 1.0, np.nan])
    res = solve_dae_jit(fun_nan_after, (0.0, 1.0), [1.0, 1.0], [-1.0, -1.0], args=p,
                        min_step=0.05, rtol=rtol)
    assert res.status == "failed"
    assert res.message.startswith("Step size h = ")
    assert "fell below the minimum step 0.05 s at t = " in res.message
    assert ("error test failed" if rtol == 1e-6 else "residual component 1 is NaN") in \
        res.message


@njit(cache=True)
def fun_singular(t, y, yp, p, out):
    """The second unknown never enters: dF/dy + cj dF/dyp is singular for every h."""
    out[0] = yp[0] + y[0]
    out[1] = y[0] - np.exp(-t)


def test_singular_iteration_matrix_fails_clearly():
    res = solve_dae_jit(fun_singular, (0.0, 1.0), [1.0, 0.0], [-1.0, 0.0],
                        args=np.zeros(1), component_names=["x", "z"])
    assert res.status == "failed"
    assert "singular" in res.message and "'z'" in res.message and "t = 0" in res.message


def test_bad_arguments():
    y0 = np.array([1.0, 2.0])
    with pytest.raises(ValueError, match="`events` and `watch`"):
        solve_dae_jit(fun_decay, (0.0, 1.0), y0, -y0, events=[lambda t, y, yp: y[0]],
                      watch=watch_levels, watch_directions=[-1, -1])
    with pytest.raises(ValueError, match="numba-jitted"):
        solve_dae_jit(lambda t, y, yp, a, out: None, (0.0, 1.0), y0, -y0)
    with pytest.raises(ValueError, match="`jac`"):
        solve_dae_jit(fun_decay, (0.0, 1.0), y0, -y0, jac=lambda *a: None)
    with pytest.raises(ValueError, match="`chunk_steps`"):
        solve_dae_jit(fun_decay, (0.0, 1.0), y0, -y0, chunk_steps=0)
    with pytest.raises(ValueError, match="`rtol`"):
        solve_dae_jit(fun_decay, (0.0, 1.0), y0, -y0, rtol=0.0)
    with pytest.raises(ValueError, match="`t_eval`"):
        solve_dae_jit(fun_decay, (0.0, 1.0), y0, -y0, t_eval=[0.5, 2.0])
    with pytest.raises(ValueError, match="non-finite residual at t0"):
        solve_dae_jit(fun_nan_after, (0.0, 1.0), [1.0, 1.0], [-1.0, -1.0],
                      args=np.array([0.0, 1.0, np.nan]))


@njit(cache=True)
def watch_levels(t, y, yp, a, g):
    """Two watched functions: y0 − 0.5 (falls through zero) and y0 + 10 (never)."""
    g[0] = y[0] - 0.5
    g[1] = y[0] + 10.0


def first_passage(y0, level):
    """Time at which the first component of ``expm(A_DECAY t) y0`` falls to ``level``."""
    return brentq(lambda t: (expm(t * A_DECAY) @ y0)[0] - level, 0.0, 5.0, xtol=1e-14)


def test_watch_stops_at_the_analytic_crossing():
    """``watch``: compiled terminal events. On the linear decay the first component falls
    through 0.5 at the time found by brentq on ``expm``; at rtol 1e-8 the solution error is
    ~1e-9 and |y0'| ~ 0.9, so the event time is within 1e-8 s (measured 1.3e-10)."""
    a = A_DECAY.ravel().copy()
    y0 = np.array([1.0, 0.5, 0.2])
    yp0 = A_DECAY @ y0
    got = solve_dae_jit(fun_linear, (0.0, 5.0), y0, yp0, args=a, rtol=1e-8, atol=1e-10,
                        watch=watch_levels, watch_directions=[-1, -1])
    assert got.success and got.event_index == 0
    assert got.message.startswith("Terminal event 0 occurred")
    assert abs(got.t_events[0][0] - first_passage(y0, 0.5)) < 1e-8
    assert got.t_events[1].size == 0
    assert got.t[-1] == got.t_events[0][0] and abs(got.y[-1, 0] - 0.5) < 1e-12
    with pytest.raises(ValueError, match="watch_directions"):
        solve_dae_jit(fun_linear, (0.0, 5.0), y0, yp0, args=a, watch=watch_levels,
                      watch_directions=[2])


def test_python_events_with_compiled_residual():
    """``events`` of solve_dae_jit: Python event functions after each step of the compiled
    loop. The non-terminal 0.8 crossing and the terminal 0.5 one at the analytic times (1e-8
    s, as above); the same crossing through ``watch`` gives the same time (same steps, the
    same root finder: to its 4 eps tolerance, asserted 1e-12 relative)."""
    a = A_DECAY.ravel().copy()
    y0 = np.array([1.0, 0.5, 0.2])
    yp0 = A_DECAY @ y0
    events = [Event(lambda t, y, yp: y[0] - 0.8, direction=-1),
              Event(lambda t, y, yp: y[0] - 0.5, terminal=True, direction=-1)]
    t_eval = np.linspace(0.0, 5.0, 501)
    got = solve_dae_jit(fun_linear, (0.0, 5.0), y0, yp0, args=a, rtol=1e-8, atol=1e-10,
                        events=events, t_eval=t_eval)
    assert got.success and got.event_index == 1
    assert abs(got.t_events[0][0] - first_passage(y0, 0.8)) < 1e-8
    assert abs(got.t_events[1][0] - first_passage(y0, 0.5)) < 1e-8
    np.testing.assert_array_equal(got.t, t_eval[t_eval <= got.t_events[1][0]])
    watched = solve_dae_jit(fun_linear, (0.0, 5.0), y0, yp0, args=a, rtol=1e-8, atol=1e-10,
                            watch=watch_levels, watch_directions=[-1, -1])
    assert got.t_events[1][0] == pytest.approx(watched.t_events[0][0], rel=1e-12, abs=0)


def test_poll_runs_within_return_steps_without_output_points():
    """``poll`` is called each time the loop returns to Python, at the latest after
    RETURN_STEPS accepted steps, even where no output point falls (one point at the end, a
    fixed step of 1e-6 s over 1 s: 10⁶ steps); what it raises ends the run there, so a
    SIGTERM stops a storm of short steps within RETURN_STEPS steps (fmbs/recording.py)."""
    from fmbs.integrate.solve import RETURN_STEPS

    class Stop(Exception):
        pass

    calls = []

    def poll():
        calls.append(1)
        if len(calls) == 3:
            raise Stop

    y0 = np.ones(3)
    yp0 = A_DECAY @ y0
    with pytest.raises(Stop):
        solve_dae_jit(fun_linear, (0.0, 1.0), y0, yp0, args=A_DECAY.ravel(), jac=jac_linear,
                      t_eval=np.array([1.0]), first_step=1e-6, fixed_step=True, poll=poll)
    assert len(calls) == 3
    with pytest.raises(ValueError, match="poll"):
        solve_dae_jit(fun_linear, (0.0, 1.0), y0, yp0, args=A_DECAY.ravel(), poll=3)
    assert RETURN_STEPS <= 1000
