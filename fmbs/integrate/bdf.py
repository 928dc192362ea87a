"""Variable-order, variable-step BDF for fully implicit DAEs ``F(t, y, y') = 0``, compiled.

The method is the quasi-constant step-size backward-difference formulation of
Shampine and Reichelt [1]_ (also used by ``scipy.integrate.BDF``), applied to
implicit residuals in the way of DASSL/IDA [2]_, [3]_. The solution history is
kept as the backward differences ``D[j] = nabla^j y_n`` on an equally spaced
grid of spacing ``h``; a step-size change interpolates the history onto the new
grid. At ``t_{n+1} = t_n + h`` with order ``k`` (pure BDF, or NDF when asked)::

    y_{n+1}  = y_pred + d,                  y_pred = sum_{j=0}^{k} D[j]
    yp_{n+1} = (psi + d) / c,               psi = sum_{j=1}^{k} gamma_j D[j] / alpha_k,
                                            c = h / alpha_k = 1 / cj

and ``d`` solves ``F(t_{n+1}, y_pred + d, (psi + d) / c) = 0`` by a simplified
Newton iteration with the iteration matrix ``J = dF/dy + cj dF/dyp``, factored and
solved through the linear-solver seam (linsolve.py). The local error estimate is
``error_const[k] * d``; index-2 components have their estimate multiplied by ``h``
(Hairer, Lubich & Roche [4]_).

Compiled loop
-------------
`advance` steps until it has stored as many points as its output buffers hold, reached the
end, failed or seen a watched function change sign. All of the solver's state lives in
arrays that it updates in place and that the caller keeps between calls (stepper.py): the
float state ``fs`` (`F_*`), the integer state ``st`` (`I_*`), the difference table ``D``,
``y, yp``, the iteration matrix ``JT`` (column-major, then its factors) with the solver's
work arrays, and the work rows ``wk``. A later call continues exactly where the last one
stopped. ``fun``, ``jac``, ``project``, ``watch`` and the linear solver's pair enter as
first-class function values of fixed types, so the loop is compiled once per type of
``args`` and cached on disk. Its source, run by the Python interpreter (oracle.py), is the
test oracle of the compiled code.

References
----------
.. [1] L. F. Shampine, M. W. Reichelt, "The MATLAB ODE Suite", SIAM J. Sci.
       Comput. 18 (1997), 1-22.
.. [2] K. E. Brenan, S. L. Campbell, L. R. Petzold, "Numerical Solution of
       Initial-Value Problems in Differential-Algebraic Equations", SIAM 1996.
.. [3] A. C. Hindmarsh et al., "SUNDIALS: Suite of nonlinear and
       differential/algebraic equation solvers", ACM TOMS 31 (2005), 363-396.
.. [4] E. Hairer, C. Lubich, M. Roche, "The Numerical Solution of
       Differential-Algebraic Systems by Runge-Kutta Methods", LNM 1409,
       Springer 1989 (error scaling of index-2 variables).
"""

import numpy as np
from numba import njit

from .common import EPS, FD_MAX_REL_INCREMENT
from .lapack import matmul, matvec_t, sumsq

MAX_ORDER = 5
#: Newton iterations per step attempt.
NEWTON_MAXITER = 4
#: A Newton contraction rate above this is divergence.
NEWTON_MAX_RATE = 0.9
#: Estimated ``rate / (1 - rate)`` right after a new iteration matrix (IDA's value).
NEWTON_SS_AFTER_SETUP = 20.0
#: A rate carried over from earlier steps is taken as at least rate / (1 - rate) = this,
#: so one iteration suffices only if the first correction is <= NEWTON_TOL_FACTOR / 0.2.
#: Without the floor (IDA keeps the measured value), a tiny rate measured with a fresh
#: matrix let later steps stop after one iteration although the matrix had aged: the
#: accepted points violated the constraints by ~1 tolerance unit and the error test then
#: failed down to h = 1e-17 (measured on the GGL pendulum at rtol 1e-4 with 0, and on
#: Andrews' squeezer, max_order 3, rtol 1e-8 with 0.1). Residuals per step on a smooth
#: 180-unknown index-1 system: 1.13 / 1.33 / 1.89 with 0.1 / 0.2 / 0.3 (measured).
NEWTON_MIN_CARRIED_SS = 0.2
#: Newton convergence: estimated remaining error <= NEWTON_TOL_FACTOR * (error-test unit).
NEWTON_TOL_FACTOR = 0.33
#: A new iteration matrix is formed when cj moved by more than this relative amount.
CJ_RATIO_TOL = 0.25
#: Step-size factors: bounds after an error-test failure / on success, and after a
#: Newton failure.
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
#: Between order selections, an accepted step whose error estimate asks for a factor
#: below EARLY_DECREASE_BELOW shrinks the next step (by at most MIN_DECREASE). 0.9 was
#: the best of 0.7/0.8/0.9/1.0 on Andrews, the GGL pendulum and Robertson (measured).
EARLY_DECREASE_BELOW = 0.9
MIN_DECREASE = 0.5
NEWTON_FAILURE_FACTOR = 0.25
#: Proposed increases of the step size below this factor are not taken; keeping h
#: saves the re-interpolation of the history and, more often, a new Jacobian.
MIN_INCREASE = 1.2
#: Newton failures within one step after which the solver gives up.
MAX_NEWTON_FAILURES = 10
#: A kept Jacobian (``jac_yp``) is evaluated anew after this many accepted steps (CVODE's
#: MSBJ = 51), and at the next step when Newton converged with it at a contraction rate
#: above JACOBIAN_SLOW_RATE. On Andrews' squeezer (rtol 1e-5..1e-8) 0.2 kept the accuracy of
#: a Jacobian per cj change; 0.3 or no rate rule failed there at h = 1e-17 (measured).
JACOBIAN_MAX_AGE = 51
JACOBIAN_SLOW_RATE = 0.2
#: With a kept Jacobian the matrix is re-formed and refactored when cj moved by more than
#: this (Newton's correction is scaled by 2 / (1 + cj ratio) in between, as in DASSL). On the
#: ICE-1 coach (2 s, 300 km/h) 0.6 needed 4773 instead of 5970 LUs at 0.25 with the same
#: steps (17274 / 17057) and CPU 16.3 instead of 18.6 s (measured, load ~6 on 2 cores).
REFORM_CJ_TOL = 0.6
#: From this many error-test failures within one step, the order drops to 1.
ERROR_FAILURES_TO_ORDER_ONE = 3
#: NDF coefficients kappa of Shampine & Reichelt [1]; pure BDF uses zeros.
NDF_KAPPA = np.array([0.0, -0.1850, -1 / 9, -0.0823, -0.0415, 0.0])

NEWTON_CONVERGED, NEWTON_DIVERGED, NEWTON_NONFINITE = 0, 1, 2

# ------------------------------------------------------------------------ state layout
# Float state ``fs``.
F_T, F_T_OLD, F_H, F_H_NEXT, F_H_USED, F_CJ_LU, F_SS, F_SS_CJ = 0, 1, 2, 3, 4, 5, 6, 7
F_T_BOUND, F_MAX_STEP, F_MIN_STEP, F_RTOL = 8, 9, 10, 11
F_FAIL_T, F_FAIL_H, F_FAIL_MIN_STEP, F_R_T, F_R_H, F_R_VAL = 12, 13, 14, 15, 16, 17
F_CJ_JAC = 18       # cj of the kept matrix JX[0] (with ``jac_yp``)
F_SLOW_RATE = 19    # JACOBIAN_SLOW_RATE
F_CJ_REFORM = 20    # REFORM_CJ_TOL
N_FSTATE = 21
# Integer state ``st``. NFEV..NNF are consecutive: they are the counters stored per point.
I_ORDER, I_ORDER_USED, I_N_EQUAL, I_LU_OK, I_JAC_CURRENT = 0, 1, 2, 3, 4
I_NFEV, I_NJEV, I_NLU, I_NSTEPS, I_NETF, I_NNF = 5, 6, 7, 8, 9, 10
I_STATUS, I_IEVAL, I_MAX_ORDER, I_MAX_STEPS, I_N_ACTIVE, I_USE_TEVAL = 11, 12, 13, 14, 15, 16
I_FAIL_CODE, I_FAIL_COUNT, I_R_CODE, I_R_COMP, I_FIXED_STEP, I_FIXED_ORDER = (
    17, 18, 19, 20, 21, 22)
I_CALL_STEPS = 23   # accepted steps after which `advance` returns (0: no limit)
I_JX_OK = 24        # JX holds dF/dy + cj dF/dyp at F_CJ_JAC and dF/dyp (with ``jac_yp``)
I_JAC_AGE = 25      # accepted steps since the Jacobian was evaluated
I_JAC_MAX_AGE = 26  # JACOBIAN_MAX_AGE
N_ISTATE = 27
N_COUNTERS = 6
COUNTER_NAMES = ("nfev", "njev", "nlu", "n_steps", "n_error_test_failures",
                 "n_newton_failures")

RUNNING, FINISHED, FAILED = 0, 1, -1
WATCHED = 2     # a watched function changed sign in its direction: the loop stopped there
FAIL_NONE, FAIL_MIN_STEP, FAIL_NEWTON, FAIL_MAX_STEPS, FAIL_FIXED_STEP = 0, 1, 2, 3, 4
# Reasons of a rejected step attempt (messages.reason_text).
R_NONE, R_ERROR_TEST, R_JAC_NONFINITE, R_SINGULAR = 0, 1, 2, 3
R_RES_NONFINITE, R_CORR_NONFINITE, R_DIVERGED = 4, 5, 6

# Work rows of the (N_WORK, n) array ``wk``.
W_Y_PRED, W_YP_PRED, W_SCALE, W_W_NEWTON, W_F0, W_F, W_DELTA, W_X = 0, 1, 2, 3, 4, 5, 6, 7
W_Y_NEW, W_YP_NEW, W_ERR_W, W_D, W_H_FAC, W_Y_BEFORE = 8, 9, 10, 11, 12, 13
W_Y_PERT, W_YP_PERT, W_FP, W_FD_DELTA, W_FD_SMALL = 14, 15, 16, 17, 18
W_ETF = 19          # error-test failures led by each component (largest weighted error)
N_WORK = 20

#: The compiled code freezes constants and functions of this module and of common.py; the
#: disk cache of every function here is invalidated by their edits too (kernel_cache.py).
_jit = njit(cache=True)


@_jit
def copy_into(dst, src):
    """``dst[:] = src`` of 1-D arrays, by elements: a slice assignment compiles numba's
    shape-mismatch error path, which formats its message (~1.5 s per kind of site on a first
    run, benchmarks/compile_time.py)."""
    for i in range(src.size):
        dst[i] = src[i]


def bdf_coefficients(ndf=False):
    """Coefficients ``gamma, alpha, error_const`` of the BDF/NDF family, index 0..MAX_ORDER+1.

    ``gamma_k = sum_{j=1}^{k} 1/j``, ``alpha_k = (1 - kappa_k) gamma_k`` and the
    error constant ``kappa_k gamma_k + 1/(k+1)`` (Shampine & Reichelt [1]_).
    """
    kappa = np.zeros(MAX_ORDER + 2)
    if ndf:
        kappa[:NDF_KAPPA.size] = NDF_KAPPA
    gamma = np.concatenate(([0.0], np.cumsum(1.0 / np.arange(1, MAX_ORDER + 2))))
    alpha = (1 - kappa) * gamma
    error_const = kappa * gamma + 1.0 / np.arange(1, MAX_ORDER + 3)
    return gamma, alpha, error_const


@_jit
def difference_operator(order):
    """Matrix ``P`` with ``P[l, j] = (-1)^j C(l, j)``: point values to backward differences.

    ``P`` maps ``[v_0, v_1, ..., v_k]`` (newest first) to ``[nabla^l v_0]``; it is its
    own inverse and also maps differences back to point values.
    """
    P = np.zeros((order + 1, order + 1))
    for l in range(order + 1):
        c = 1.0
        for j in range(l + 1):
            P[l, j] = c
            c *= -(l - j) / (j + 1)
    return P


@_jit
def change_D(D, order, factor):
    """Re-interpolate the difference table in place onto a grid of spacing ``factor * h``.

    The interpolant through the last ``order + 1`` points is evaluated at
    ``t_n - j factor h`` and differenced again: ``D[:k+1] <- P B(factor) D[:k+1]`` with
    ``B[i, m] = prod_{l<m} (l - i factor) / (l + 1)`` (Shampine & Reichelt [1]_).
    """
    k1 = order + 1
    n = D.shape[1]
    B = np.empty((k1, k1))
    for i in range(k1):
        s = -factor * i
        B[i, 0] = 1.0
        b = 1.0
        for m in range(order):
            b *= (s + m) / (m + 1)
            B[i, m + 1] = b
    PB = np.empty((k1, k1))
    matmul(difference_operator(order), B, PB)
    out = np.empty((k1, n))
    matmul(PB, D[:k1], out)
    for i in range(k1):  # element loops: see `copy_into`
        copy_into(D[i], out[i])


@_jit
def update_D(D, order, d):
    """Shift the difference table after an accepted step of order ``order``.

    With ``d = nabla^{k+1} y_{n+1}`` the new differences follow from
    ``nabla^j y_{n+1} = nabla^j y_n + nabla^{j+1} y_{n+1}``: the rows ``0..k+1``
    become suffix sums.
    """
    for j in range(D.shape[1]):
        D[order + 2, j] = d[j] - D[order + 1, j]
        D[order + 1, j] = d[j]
        for i in range(order, -1, -1):
            D[i, j] += D[i + 1, j]


@_jit
def predict(D, order, gamma, alpha, cj, y_pred, yp_pred):
    """``y_pred = sum D[:k+1]``, ``yp_pred = cj sum_j gamma_j D[j] / alpha_k``."""
    n = D.shape[1]
    C = np.empty((2, order + 1))
    C[0, :] = 1.0
    C[1, 0] = 0.0
    for j in range(1, order + 1):
        C[1, j] = gamma[j] / alpha[order]
    pred = np.empty((2, n))
    matmul(C, D[:order + 1], pred)
    for i in range(n):
        y_pred[i] = pred[0, i]
        yp_pred[i] = pred[1, i] * cj


@_jit
def wrms(v, w, x, n_active):
    """``sqrt(sum((v w)^2) / n_active)`` (``x``: work array)."""
    for i in range(v.size):
        x[i] = v[i] * w[i]
    return np.sqrt(sumsq(x) / n_active)


@_jit
def dense_eval(t, h, k, D, te, y_out, yp_out):
    """The backward-difference interpolant ``y(t + s h) = sum_i b_i(s) D[i]`` of the last step
    (order ``k``, history ``D[:k+1]``) and its derivative at ``te``, into ``y_out, yp_out``.

    ``b_i(s) = prod_{m<i} (s + m) / (m + 1)``; ``d b_j/dt = (d b_{j-1}/dt) x_j +
    b_{j-1} / (j h)`` with ``x_j = (s + j) / (j + 1)``.
    """
    s = (te - t) / h
    x = np.empty(k)
    b = np.empty(k)
    db = np.empty(k)
    for m in range(k):
        x[m] = (s + m) / (m + 1)
    b[0] = x[0]
    for j in range(1, k):
        b[j] = b[j - 1] * x[j]
    Dk = D[1:k + 1]
    matvec_t(Dk, b, yp_out)
    for i in range(D.shape[1]):
        y_out[i] = D[0, i] + yp_out[i]
    db[0] = 1.0 / h
    for j in range(1, k):
        db[j] = db[j - 1] * x[j] + b[j - 1] / ((j + 1) * h)
    matvec_t(Dk, db, yp_out)


@_jit
def crossed_index(g_old, g_new, direction):
    """Index of the first watched function that crossed zero in its direction, or −1
    (a zero at the old point does not count again, as events.crossed)."""
    for k in range(g_new.size):
        up = g_old[k] < 0.0 <= g_new[k]
        down = g_old[k] > 0.0 >= g_new[k]
        if (direction[k] > 0 and up) or (direction[k] < 0 and down) or (
                direction[k] == 0 and (up or down)):
            return k
    return -1


@_jit
def select_order(error_m, error_norm, error_p, order, safety):
    """Order change (-1, 0, +1) and step factor from the error estimates of orders k-1, k,
    k+1: the order whose estimate allows the largest step wins (ode15s, Shampine & Reichelt
    [1]_); the factor is bounded by MAX_FACTOR."""
    best, factor = -1, -1.0
    for i, err in enumerate((error_m, error_norm, error_p)):
        f = np.inf if err == 0.0 else err ** (-1.0 / (order + i))
        if f > factor:
            best, factor = i, f
    return best - 1, min(MAX_FACTOR, safety * factor)


@_jit
def fd_matrix(fun, args, t, y, yp, cj, F0, h, scale, JT, wk, st):
    """Finite-difference iteration matrix ``dF/dy + cj dF/dyp`` into ``JT`` (row j = column
    j of the matrix).

    Column ``j`` comes from one residual with ``y_j`` moved by ``delta_j`` and ``yp_j`` by
    ``cj delta_j`` (DASSL's DDAJAC, Brenan et al. [2]_ Sec. 5.2). With ``s_j = max(|y_j|,
    |h yp_j|)`` the increment is IDA's [3]_, ``delta_j = max(sqrt(eps) s_j, scale_j)`` signed
    like ``h yp_j``. When that exceeds ``FD_MAX_REL_INCREMENT s_j`` (a component below its
    atol), the column is evaluated again with ``max(sqrt(eps) s_j, FD_MAX_REL_INCREMENT s_j)``
    and each entry of it used unless the increment was lost in rounding (zero difference).
    Measured on Robertson's problem with atol = 1e-10: DASSL's smaller floor ``sqrt(eps)
    scale_j`` is lost in ``y1 + y2 + y3 - 1`` near ``y2 = y3 = 0`` (wrong matrix, no first
    step), while IDA's increment alone exceeds ``y2 ~ 1e-11`` at t > 1e8 and spoils the entry
    of ``3e7 y2**2`` (hundreds of Newton failures).
    """
    n = y.size
    y_pert, yp_pert, Fp = wk[W_Y_PERT], wk[W_YP_PERT], wk[W_FP]
    delta, small = wk[W_FD_DELTA], wk[W_FD_SMALL]
    sqrt_eps = np.sqrt(EPS)
    for j in range(n):
        hyp = h * yp[j]
        size = max(abs(y[j]), abs(hyp))
        sign = -1.0 if hyp < 0 else 1.0
        floor = sqrt_eps * size
        delta[j] = (y[j] + sign * max(floor, scale[j])) - y[j]     # exactly representable
        small[j] = (y[j] + sign * max(floor, FD_MAX_REL_INCREMENT * size)) - y[j]
    copy_into(y_pert, y)
    copy_into(yp_pert, yp)
    for j in range(n):
        dj = delta[j]
        y_pert[j] = y[j] + dj
        yp_pert[j] = yp[j] + cj * dj
        fun(t, y_pert, yp_pert, args, Fp)
        st[I_NFEV] += 1
        for i in range(n):
            JT[j, i] = (Fp[i] - F0[i]) / dj
        y_pert[j] = y[j]
        yp_pert[j] = yp[j]
    for j in range(n):
        if small[j] != 0 and abs(small[j]) < abs(delta[j]):
            dj = small[j]
            y_pert[j] = y[j] + dj
            yp_pert[j] = yp[j] + cj * dj
            fun(t, y_pert, yp_pert, args, Fp)
            st[I_NFEV] += 1
            y_pert[j] = y[j]
            yp_pert[j] = yp[j]
            for i in range(n):
                diff = Fp[i] - F0[i]
                if diff != 0:
                    JT[j, i] = diff / dj


@_jit
def setup(fun, jac, jac_yp, use_jac, use_jac_yp, factor, args, t_new, cj, h, JT, JX, fw, iw,
          fs, st, wk):
    """New iteration matrix at the prediction in ``wk`` and its factors; with ``use_jac_yp``
    also the kept pieces ``JX[0] = dF/dy + cj dF/dyp`` (unfactored) and ``JX[1] = dF/dyp``
    (``jac_yp``), from which `reform` builds the matrix of another cj. Returns (reason
    code, component)."""
    n0, n1 = JT.shape     # n × n, or 1 × entries (a sparse solver's list, linsolve.py)
    y_pred, yp_pred = wk[W_Y_PRED], wk[W_YP_PRED]
    st[I_NJEV] += 1
    st[I_LU_OK] = 0
    st[I_JX_OK] = 0
    if use_jac:
        JT[:, :] = 0.0
        jac(t_new, y_pred, yp_pred, cj, args, JT.T)
    else:
        fd_matrix(fun, args, t_new, y_pred, yp_pred, cj, wk[W_F0], h, wk[W_SCALE], JT, wk, st)
    for j in range(n0):
        for i in range(n1):
            if not np.isfinite(JT[j, i]):
                return R_JAC_NONFINITE, j if n0 == n1 else -1 - i
    st[I_JAC_CURRENT] = 1
    st[I_JAC_AGE] = 0
    if use_jac_yp:
        K, B = JX[0], JX[1]
        B[:, :] = 0.0
        jac_yp(t_new, y_pred, yp_pred, cj, args, B.T)
        for j in range(n0):
            for i in range(n1):
                if not np.isfinite(B[j, i]):
                    return R_JAC_NONFINITE, j if n0 == n1 else -1 - i
                K[j, i] = JT[j, i]
        fs[F_CJ_JAC] = cj
        st[I_JX_OK] = 1
    return refactor(factor, cj, JT, fw, iw, fs, st)


@_jit
def refactor(factor, cj, JT, fw, iw, fs, st):
    """Factor the iteration matrix in ``JT`` (formed at ``cj``); (reason code, component)."""
    info = factor(JT, fw, iw)
    st[I_NLU] += 1
    if info != 0:   # > 0: the column's zero pivot + 1; < 0: the solver's failure code
        return R_SINGULAR, info - 1
    st[I_LU_OK] = 1
    fs[F_CJ_LU] = cj
    fs[F_SS_CJ] = np.nan
    return R_NONE, 0


@_jit
def reform(factor, cj, JT, JX, fw, iw, fs, st):
    """The iteration matrix at a new ``cj`` from the kept pieces of `setup`, ``J(cj) =
    J(cj_J) + (cj - cj_J) dF/dyp``, factored (no residual: the Jacobian is reused while
    Newton converges with it, as scipy's BDF keeps its Jacobian and refactors ``I - c J``
    at every change of h, Shampine & Reichelt [1]_); (reason code, component)."""
    st[I_LU_OK] = 0
    dc = cj - fs[F_CJ_JAC]
    K, B = JX[0], JX[1]
    for j in range(JT.shape[0]):
        for i in range(JT.shape[1]):
            JT[j, i] = K[j, i] + dc * B[j, i]
    return refactor(factor, cj, JT, fw, iw, fs, st)


@_jit
def newton(fun, solve, args, t_new, cj, JT, fw, iw, tol, ss, cj_ratio, st, wk):
    """Simplified Newton iteration for ``F(t_new, y_pred + d, yp_pred + cj d) = 0`` from the
    prediction in ``wk``; (status, iterations, measured ss or NaN).

    The iteration matrix was factored at ``cj / cj_ratio``; as in DASSL the correction is
    then scaled by ``2 / (1 + cj_ratio)``. Convergence: the estimated remaining error
    ``ss ||delta||`` is below ``tol``, where ``ss = rate / (1 - rate)`` may carry over from
    previous steps with the same matrix and ``cj`` (IDA), so that one iteration can suffice.
    The last iterate is left in the Y_NEW/YP_NEW rows of ``wk``, the last residual in F.
    """
    y_pred, yp_pred, weights, F0 = wk[W_Y_PRED], wk[W_YP_PRED], wk[W_W_NEWTON], wk[W_F0]
    y, yp, F, delta, x = wk[W_Y_NEW], wk[W_YP_NEW], wk[W_F], wk[W_DELTA], wk[W_X]
    n = y.size
    copy_into(y, y_pred)
    copy_into(yp, yp_pred)
    copy_into(F, F0)
    damping = 2.0 / (1.0 + cj_ratio)
    norm_first = 0.0
    measured = np.nan
    for k in range(NEWTON_MAXITER):
        if k:
            fun(t_new, y, yp, args, F)
            st[I_NFEV] += 1
        copy_into(delta, F)
        solve(JT, fw, iw, delta)
        if cj_ratio != 1.0:
            delta *= damping
        dnorm = wrms(delta, weights, x, n)
        if not dnorm < np.inf:
            return NEWTON_NONFINITE, k + 1, np.nan
        for i in range(n):
            y[i] -= delta[i]
            yp[i] -= cj * delta[i]
        if k == 0:
            norm_first = dnorm
            if dnorm <= 1e-4 * tol:
                return NEWTON_CONVERGED, 1, np.nan
        else:
            rate = (dnorm / norm_first) ** (1.0 / k)
            if rate > NEWTON_MAX_RATE:
                return NEWTON_DIVERGED, k + 1, np.nan
            ss = measured = rate / (1.0 - rate)
        if ss * dnorm <= tol:
            return NEWTON_CONVERGED, k + 1, measured
    return NEWTON_DIVERGED, NEWTON_MAXITER, np.nan


@_jit
def step(fun, jac, jac_yp, use_jac, use_jac_yp, factor, solve, args, fs, st, D, y, yp, JT,
         JX, fw, iw, atol, es, i2, gamma, alpha, error_const, wk):
    """One step (with its rejected attempts), without the projection; False (and the failure
    codes in ``fs``, ``st``) on failure.

    A new iteration matrix (one ``jac`` call or ``n`` residuals, plus one factorisation) is
    formed when ``cj`` moved by more than CJ_RATIO_TOL from the factored one, or when Newton
    fails with a matrix of an earlier step. With ``use_jac_yp`` a change of ``cj`` only
    re-forms and refactors the kept Jacobian (`reform`); a new one is evaluated when Newton
    fails or converges slower than JACOBIAN_SLOW_RATE with it, or after JACOBIAN_MAX_AGE
    steps. A Newton failure divides h by 4, a failed error
    test shrinks it by the error estimate (to order 1 after three); an accepted step selects
    the next order and h after ``k + 1`` equal steps, and takes only decreases in between.
    """
    n = y.size
    y_pred, yp_pred, scale, w_newton = wk[W_Y_PRED], wk[W_YP_PRED], wk[W_SCALE], wk[W_W_NEWTON]
    F0, F, x, h_fac = wk[W_F0], wk[W_F], wk[W_X], wk[W_H_FAC]
    y_new, yp_new, err_w, d = wk[W_Y_NEW], wk[W_YP_NEW], wk[W_ERR_W], wk[W_D]
    fixed_step = st[I_FIXED_STEP] != 0
    fixed_order = st[I_FIXED_ORDER] != 0
    t = fs[F_T]
    t_bound = fs[F_T_BOUND]
    order = st[I_ORDER]
    rtol = fs[F_RTOL]
    n_active = st[I_N_ACTIVE]

    remaining = t_bound - t
    h = min(fs[F_H_NEXT], fs[F_MAX_STEP])
    # A remainder at rounding level would make a sliver last step.
    hits_bound = h >= remaining - 100 * EPS * abs(t_bound)
    if hits_bound:
        h = remaining
    if h != fs[F_H]:
        change_D(D, order, h / fs[F_H])
        fs[F_H] = h
        st[I_N_EQUAL] = 0
    min_step = max(fs[F_MIN_STEP], 10 * EPS * abs(t))

    if st[I_JX_OK] != 0 and st[I_JAC_AGE] >= st[I_JAC_MAX_AGE]:
        st[I_JX_OK] = 0
        st[I_LU_OK] = 0
    n_newton_fail = 0
    n_error_fail = 0
    r_code = R_NONE         # why the last attempt was rejected, as a code and its values
    r_comp = 0
    r_t = 0.0
    r_h = 0.0
    r_val = 0.0
    n_iter = 0
    t_new = t
    error_norm = 0.0
    safety = 0.0
    failed = False
    while True:
        if h < min_step:
            st[I_FAIL_CODE] = FAIL_MIN_STEP
            fs[F_FAIL_H] = h
            fs[F_FAIL_MIN_STEP] = min_step
            fs[F_FAIL_T] = t
            failed = True
            break
        t_new = t_bound if hits_bound else t + h
        cj = alpha[order] / h
        predict(D, order, gamma, alpha, cj, y_pred, yp_pred)
        for i in range(n):
            scale[i] = atol[i] + rtol * abs(y_pred[i])
            h_fac[i] = 1.0 + (h - 1.0) * i2[i]    # index-2 components: their h-multiple
            w_newton[i] = h_fac[i] / scale[i]

        fun(t_new, y_pred, yp_pred, args, F0)
        st[I_NFEV] += 1
        status = NEWTON_NONFINITE
        copy_into(F, F0)
        if np.isfinite(np.sum(F0)):
            r_code = R_NONE
            cj_tol = fs[F_CJ_REFORM] if st[I_JX_OK] != 0 else CJ_RATIO_TOL
            if st[I_LU_OK] == 0 or abs(cj / fs[F_CJ_LU] - 1.0) > cj_tol:
                r_code = R_SINGULAR
                if st[I_JX_OK] != 0:
                    r_code, r_comp = reform(factor, cj, JT, JX, fw, iw, fs, st)
                if r_code != R_NONE:
                    r_code, r_comp = setup(fun, jac, jac_yp, use_jac, use_jac_yp, factor, args,
                                           t_new, cj, h, JT, JX, fw, iw, fs, st, wk)
                r_t = t_new
            while r_code == R_NONE:
                # A rate measured with another cj says nothing about this one, nor one measured
                # in an earlier step with a kept Jacobian (``jac_yp``), which ages: carried
                # over, it let Newton stop after one iteration at iterates ~1 tolerance unit
                # off, and Andrews' squeezer then failed at h = 1e-17 (rtol 1e-5 to 1e-8).
                if cj == fs[F_SS_CJ] and not use_jac_yp:
                    ss = max(fs[F_SS], NEWTON_MIN_CARRIED_SS)
                else:
                    ss = NEWTON_SS_AFTER_SETUP
                status, n_iter, ss_meas = newton(fun, solve, args, t_new, cj, JT, fw, iw,
                                                 NEWTON_TOL_FACTOR, ss, cj / fs[F_CJ_LU], st,
                                                 wk)
                if not np.isnan(ss_meas):
                    fs[F_SS] = ss_meas
                    fs[F_SS_CJ] = cj
                    if (use_jac_yp and st[I_JAC_CURRENT] == 0
                            and ss_meas > fs[F_SLOW_RATE] / (1.0 - fs[F_SLOW_RATE])):
                        if cj != fs[F_CJ_LU]:
                            st[I_LU_OK] = 0     # first the kept Jacobian at the new cj
                        else:
                            st[I_JAC_AGE] = st[I_JAC_MAX_AGE]   # a new Jacobian next step
                if status == NEWTON_CONVERGED or st[I_JAC_CURRENT] != 0:
                    break
                r_code, r_comp = setup(fun, jac, jac_yp, use_jac, use_jac_yp, factor, args,
                                       t_new, cj, h, JT, JX, fw, iw, fs, st, wk)
                r_t = t_new

        if r_code == R_NONE and status != NEWTON_CONVERGED:
            r_t = t_new
            r_h = h
            if status == NEWTON_NONFINITE:
                r_code = R_CORR_NONFINITE
                for i in range(n):
                    if not np.isfinite(F[i]):
                        r_code = R_RES_NONFINITE
                        r_comp = i
                        r_val = F[i]
                        break
            else:
                r_code = R_DIVERGED
        if r_code != R_NONE:
            st[I_NNF] += 1
            n_newton_fail += 1
            if fixed_step or n_newton_fail >= MAX_NEWTON_FAILURES:
                st[I_FAIL_CODE] = FAIL_FIXED_STEP if fixed_step else FAIL_NEWTON
                st[I_FAIL_COUNT] = n_newton_fail
                fs[F_FAIL_T] = t
                fs[F_FAIL_H] = h
                failed = True
                break
            h *= NEWTON_FAILURE_FACTOR
            change_D(D, order, NEWTON_FAILURE_FACTOR)
            fs[F_H] = h
            st[I_N_EQUAL] = 0
            hits_bound = False
            continue

        for i in range(n):
            d[i] = y_new[i] - y_pred[i]
            err_w[i] = es[i] * h_fac[i] / (atol[i] + rtol * abs(y_new[i]))
        safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
        error_norm = error_const[order] * wrms(d, err_w, x, n_active)
        if fixed_step or error_norm <= 1.0:
            break
        st[I_NETF] += 1
        n_error_fail += 1
        wk[W_ETF, np.argmax(np.abs(x))] += 1.0
        factor_h = max(MIN_FACTOR, safety * error_norm ** (-1.0 / (order + 1)))
        if n_error_fail >= ERROR_FAILURES_TO_ORDER_ONE and order > 1 and not fixed_order:
            order = 1
            st[I_ORDER] = 1
        h *= factor_h
        change_D(D, order, factor_h)
        fs[F_H] = h
        st[I_N_EQUAL] = 0
        hits_bound = False
        r_code = R_ERROR_TEST
        r_t = t_new

    if failed:
        st[I_R_CODE] = r_code
        st[I_R_COMP] = r_comp
        fs[F_R_T] = r_t
        fs[F_R_H] = r_h
        fs[F_R_VAL] = r_val
        return False

    # Accept the step.
    fs[F_T] = t_new
    copy_into(y, y_new)
    copy_into(yp, yp_new)
    update_D(D, order, d)
    fs[F_H_USED] = h
    st[I_ORDER_USED] = order
    st[I_JAC_CURRENT] = 0
    st[I_JAC_AGE] += 1
    st[I_N_EQUAL] += 1
    fs[F_H_NEXT] = h
    if st[I_N_EQUAL] >= order + 1 and not (fixed_step and fixed_order):
        if order > 1 and not fixed_order:
            error_m = error_const[order - 1] * wrms(D[order], err_w, x, n_active)
        else:
            error_m = np.inf
        if order < st[I_MAX_ORDER] and not fixed_order:
            error_p = error_const[order + 1] * wrms(D[order + 2], err_w, x, n_active)
        else:
            error_p = np.inf
        delta_order, factor_h = select_order(error_m, error_norm, error_p, order, safety)
        if fixed_step:
            factor_h = 1.0
        if fixed_step or not (delta_order == 0 and 1.0 <= factor_h < MIN_INCREASE):
            st[I_ORDER] = order + delta_order
            fs[F_H_NEXT] = h * factor_h
            st[I_N_EQUAL] = 0
    elif not fixed_step:
        # Between order selections only decreases are taken, as IDA does after every step:
        # waiting k + 1 steps in a region where the error grows costs one rejected step after
        # another. Measured on Andrews' squeezer (27 unknowns, all in the error test, rtol
        # 1e-6): rejected steps 325 -> 157, residuals 13627 -> 10478.
        factor_h = safety * error_norm ** (-1.0 / (order + 1)) if error_norm > 0 else 1.0
        if factor_h < EARLY_DECREASE_BELOW:
            fs[F_H_NEXT] = h * max(MIN_DECREASE, factor_h)
            st[I_N_EQUAL] = 0
    return True


@_jit
def emit(fs, st, D, y, yp, t_eval, out_t, out_y, out_yp, out_c, n_out):
    """Store the ``t_eval`` points of the last step (up to the buffer size)."""
    i = st[I_IEVAL]
    t = fs[F_T]
    while n_out < out_t.size and i < t_eval.size and t_eval[i] <= t:
        te = t_eval[i]
        out_t[n_out] = te
        if te == t:
            copy_into(out_y[n_out], y)
            copy_into(out_yp[n_out], yp)
        else:
            dense_eval(t, fs[F_H_USED], st[I_ORDER_USED], D, te, out_y[n_out], out_yp[n_out])
        copy_into(out_c[n_out], st[I_NFEV:I_NFEV + N_COUNTERS])
        n_out += 1
        i += 1
    st[I_IEVAL] = i
    return n_out


def advance(fun, jac, jac_yp, project, watch, factor, solve, args, use_jac, use_jac_yp,
            use_project, use_watch, fs, st, D, y, yp, JT, JX, fw, iw, wk, atol, es, i2, gamma,
            alpha, error_const, t_eval, out_t, out_y, out_yp, out_c, g_old, g_new, g_dir):
    """Step until ``out_t.size`` points are stored, the end is reached, a failure, or (with
    ``use_watch``) a step after which ``watch(t, y, yp, args, g)`` changed sign in one of
    the directions ``g_dir`` (status WATCHED; ``g_old`` then holds the values before the
    step, ``g_new`` after it).

    After an accepted step ``project(t, y, yp, args)`` may move ``y, yp`` in place; the
    history moves with it (every backward difference contains ``y_n`` with coefficient one).
    Returns the number of points stored in ``out_*`` (``out_c``: the counters at each
    point); it also returns after ``st[I_CALL_STEPS]`` accepted steps if that is positive.
    Compiled by stepper.loop (once per type of ``args``).
    """
    y_before = wk[W_Y_BEFORE]
    cap = out_t.size
    use_teval = st[I_USE_TEVAL] != 0
    n_out = np.int64(0)     # not a literal: `emit` is compiled once
    if use_teval and st[I_NSTEPS] > 0:
        # Points of the last step that did not fit into the previous chunk.
        n_out = emit(fs, st, D, y, yp, t_eval, out_t, out_y, out_yp, out_c, n_out)
        if n_out >= cap:
            return n_out
    n_steps = 0
    while st[I_STATUS] == RUNNING:
        if st[I_CALL_STEPS] > 0 and n_steps >= st[I_CALL_STEPS]:
            break
        n_steps += 1
        if st[I_NSTEPS] >= st[I_MAX_STEPS]:
            st[I_STATUS] = FAILED
            st[I_FAIL_CODE] = FAIL_MAX_STEPS
            break
        t = fs[F_T]
        if not step(fun, jac, jac_yp, use_jac, use_jac_yp, factor, solve, args, fs, st, D, y,
                    yp, JT, JX, fw, iw, atol, es, i2, gamma, alpha, error_const, wk):
            st[I_STATUS] = FAILED
            break
        if use_project:
            copy_into(y_before, y)
            project(fs[F_T], y, yp, args)
            for j in range(y.size):
                shift = y[j] - y_before[j]
                for i in range(st[I_ORDER_USED] + 3):
                    D[i, j] += shift
        fs[F_T_OLD] = t
        st[I_NSTEPS] += 1
        if fs[F_T] >= fs[F_T_BOUND]:
            st[I_STATUS] = FINISHED
        if use_watch:
            watch(fs[F_T], y, yp, args, g_new)
            if crossed_index(g_old, g_new, g_dir) >= 0:
                st[I_STATUS] = WATCHED
            else:
                copy_into(g_old, g_new)
        if use_teval:
            n_out = emit(fs, st, D, y, yp, t_eval, out_t, out_y, out_yp, out_c, n_out)
        else:
            out_t[n_out] = fs[F_T]
            copy_into(out_y[n_out], y)
            copy_into(out_yp[n_out], yp)
            copy_into(out_c[n_out], st[I_NFEV:I_NFEV + N_COUNTERS])
            n_out += 1
        if n_out >= cap:
            break
    return n_out
