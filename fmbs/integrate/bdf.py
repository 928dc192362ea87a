"""Variable-order, variable-step BDF for fully implicit DAEs ``F(t, y, y') = 0``.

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
Newton iteration with the iteration matrix ``J = dF/dy + cj dF/dyp``. The local
error estimate is ``error_const[k] * d``.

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

# LAPACK getrf/getrs directly instead of scipy.linalg.lu_factor/lu_solve (the
# routines they wrap): measured 0.5-7 us per solve instead of 9-20 us for n = 3..180,
# because the wrappers re-check finiteness and convert their arguments on every call.
from scipy.linalg.lapack import dgetrf, dgetrs

from .base import DaeSolver, DenseOutput
from .common import (
    EPS,
    component_label,
    fd_iteration_matrix,
    nonfinite_kind,
    select_initial_step,
    validate_callable,
    validate_error_scale,
    validate_first_step,
    validate_index2,
    validate_int,
    validate_positive,
    validate_tol,
)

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
#: From this many error-test failures within one step, the order drops to 1.
ERROR_FAILURES_TO_ORDER_ONE = 3
#: NDF coefficients kappa of Shampine & Reichelt [1]; pure BDF uses zeros.
NDF_KAPPA = np.array([0.0, -0.1850, -1 / 9, -0.0823, -0.0415, 0.0])

NEWTON_CONVERGED = 0
NEWTON_DIVERGED = 1
NEWTON_NONFINITE = 2


def bdf_coefficients(ndf=False):
    """Coefficients ``gamma, alpha, error_const`` of the BDF/NDF family, index 0..MAX_ORDER+1.

    ``gamma_k = sum_{j=1}^{k} 1/j``, ``alpha_k = (1 - kappa_k) gamma_k`` and the
    error constant ``kappa_k gamma_k + 1/(k+1)`` [1]_.
    """
    kappa = np.zeros(MAX_ORDER + 2)
    if ndf:
        kappa[:NDF_KAPPA.size] = NDF_KAPPA
    gamma = np.concatenate(([0.0], np.cumsum(1.0 / np.arange(1, MAX_ORDER + 2))))
    alpha = (1 - kappa) * gamma
    error_const = kappa * gamma + 1.0 / np.arange(1, MAX_ORDER + 3)
    return gamma, alpha, error_const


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


def newton_polynomial_values(order, s):
    """``b_i(s_j) = prod_{m=0}^{i-1} (s_j + m) / (m + 1)`` for i = 0..order.

    The backward-difference interpolant is ``y(t_n + s h) = sum_i b_i(s) D[i]``.
    Returns an array of shape ``(len(s), order + 1)``.
    """
    s = np.asarray(s, dtype=float)[:, None]
    m = np.arange(order)
    B = np.ones((s.shape[0], order + 1))
    B[:, 1:] = np.cumprod((s + m) / (m + 1), axis=1)
    return B


def change_D(D, order, factor, P):
    """Re-interpolate the difference table in place onto a grid of spacing ``factor * h``.

    The interpolant through the last ``order + 1`` points is evaluated at
    ``t_n - j factor h`` and differenced again: ``D <- P B(factor) D`` [1]_.
    """
    B = newton_polynomial_values(order, -factor * np.arange(order + 1))
    D[:order + 1] = (P @ B) @ D[:order + 1]


def update_D(D, order, d, S):
    """Shift the difference table after an accepted step of order ``order``.

    With ``d = nabla^{k+1} y_{n+1}`` the new differences follow from
    ``nabla^j y_{n+1} = nabla^j y_n + nabla^{j+1} y_{n+1}``, i.e. the rows
    ``0..k+1`` become suffix sums: ``D[:k+2] <- S D[:k+2]`` with the upper
    triangular matrix of ones ``S`` (one product instead of k+1 row updates).
    """
    D[order + 2] = d - D[order + 1]
    D[order + 1] = d
    D[:order + 2] = S @ D[:order + 2]


def solve_bdf_dae(fun, t_new, y_pred, yp_pred, cj, F0, lu_piv, weights, tol, ss, cj_ratio):
    """Simplified Newton iteration for ``F(t_new, y_pred + d, yp_pred + cj d) = 0``.

    The iteration matrix was factored at ``cj / cj_ratio``; as in DASSL the
    correction is then scaled by ``2 / (1 + cj_ratio)``. Convergence is declared when
    the estimated remaining error ``ss * ||delta||`` is below ``tol``, where
    ``ss = rate / (1 - rate)`` may carry over from previous steps made with the
    same matrix and ``cj`` (IDA) so that one iteration can suffice.

    Parameters
    ----------
    fun : callable
        Residual.
    t_new : float
    y_pred, yp_pred : ndarray, shape (n,)
        Predicted state and derivative (``d = 0``).
    cj : float
        ``alpha_k / h``.
    F0 : ndarray
        Residual at the prediction, already evaluated.
    lu_piv : tuple
        LAPACK ``getrf`` factors of the iteration matrix.
    weights : ndarray
        Newton norm weights.
    tol : float
        Convergence tolerance in the weighted RMS norm.
    ss : float
        Current estimate of ``rate / (1 - rate)``; NEWTON_SS_AFTER_SETUP when unknown.
    cj_ratio : float
        ``cj / cj_at_factorization``.

    Returns
    -------
    status : int
        NEWTON_CONVERGED, NEWTON_DIVERGED or NEWTON_NONFINITE.
    n_iter : int
    y, yp : ndarray
        Last iterate.
    ss : float or None
        Rate estimate measured in this call (None after a single iteration).
    F : ndarray
        Last residual (used to name a non-finite component).
    """
    lu, piv = lu_piv
    n = y_pred.size
    y = y_pred.copy()
    yp = yp_pred.copy()
    damping = 2.0 / (1.0 + cj_ratio)
    F = F0
    norm_first = 0.0
    measured = None
    for k in range(NEWTON_MAXITER):
        if k:
            F = fun(t_new, y, yp)
        delta = dgetrs(lu, piv, F)[0]
        if cj_ratio != 1.0:
            delta *= damping
        x = delta * weights
        dnorm = np.sqrt(np.dot(x, x) / n)
        if not dnorm < np.inf:
            return NEWTON_NONFINITE, k + 1, y, yp, None, F
        y -= delta
        yp -= cj * delta
        if k == 0:
            norm_first = dnorm
            if dnorm <= 1e-4 * tol:
                return NEWTON_CONVERGED, 1, y, yp, None, F
        else:
            rate = (dnorm / norm_first) ** (1.0 / k)
            if rate > NEWTON_MAX_RATE:
                return NEWTON_DIVERGED, k + 1, y, yp, None, F
            ss = measured = rate / (1.0 - rate)
        if ss * dnorm <= tol:
            return NEWTON_CONVERGED, k + 1, y, yp, measured, F
    return NEWTON_DIVERGED, NEWTON_MAXITER, y, yp, None, F


def error_test_factor(error_norm, order, safety):
    """Step-size factor after a failed error test (``error_norm > 1``)."""
    return max(MIN_FACTOR, safety * error_norm ** (-1.0 / (order + 1)))


def select_order(error_norms, order, safety):
    """Order change and step factor from the error estimates of orders k-1, k, k+1.

    As in ode15s [1]_: the order whose estimate allows the largest step wins.

    Returns
    -------
    delta_order : int
        -1, 0 or +1.
    factor : float
        Proposed step-size factor (not yet limited by MIN_INCREASE).
    """
    with np.errstate(divide="ignore"):
        factors = np.asarray(error_norms) ** (-1.0 / np.arange(order, order + 3))
    i = int(np.argmax(factors))
    return i - 1, min(MAX_FACTOR, safety * factors[i])


class BDF(DaeSolver):
    """Variable-order (1-5) variable-step BDF for ``F(t, y, y') = 0``.

    Parameters
    ----------
    fun : callable
        Residual ``fun(t, y, yp) -> ndarray, shape (n,)``.
    t0 : float
        Initial time.
    y0, yp0 : array_like, shape (n,)
        Consistent initial values, ``F(t0, y0, yp0) = 0``.
    t_bound : float
        Final time, ``t_bound > t0``.
    rtol, atol : float or array_like
        Tolerances; the error weights are ``1 / (atol + rtol |y|)``.
    jac : callable, optional
        ``jac(t, y, yp, cj) -> ndarray, shape (n, n)``: ``dF/dy + cj dF/dyp``.
        Finite differences (DASSL style, ``n`` residual evaluations) when None.
    error_scale : array_like, shape (n,), optional
        Per-component factor of the error estimate; 0 excludes a component
        (e.g. Lagrange multipliers) from the error test. Default ones.
    index2 : array_like of bool, shape (n,), optional
        Index-2 components: their error estimate is multiplied by
        ``h`` [4]_.
    max_order : int, optional
        Highest order, 1..5.
    first_step, max_step, min_step : float, optional
        Step-size controls. ``min_step`` defaults to ``10 eps |t|``.
    max_steps : int, optional
        Maximum number of accepted steps.
    component_names : sequence of str, optional
        Names of the unknowns / residual rows for messages.
    project : callable, optional
        ``project(t, y, yp) -> (y, yp)`` applied after every accepted step; the
        result replaces the newest value of the history (see `apply_projection`).
    fixed_step : bool, optional
        Keep ``h = first_step`` and skip the error test (for convergence studies).
    fixed_order : bool, optional
        Keep the initial order (1, or that of `history`).
    history : array_like, shape (k, n), optional
        Exact past values ``y(t0 - h), ..., y(t0 - k h)`` with ``h = first_step``;
        the integration then starts at order ``k`` (for convergence studies).
    ndf : bool, optional
        Use the NDF modification of Shampine & Reichelt instead of pure BDF.

    Attributes
    ----------
    order, h : int, float
        Order and spacing of the difference table ``D``.
    newton_tol : float
        Newton stopping tolerance in the weighted RMS norm (error-test unit);
        NEWTON_TOL_FACTOR = 0.33 as in IDA.

    Notes
    -----
    The residual is evaluated once per Newton iteration; a step that converges
    in one iteration (rate known from earlier steps at the same ``cj``) costs one
    evaluation. The LU of the iteration matrix is kept across steps. A new matrix
    (one ``jac`` call, or ``n`` residuals by finite differences, plus one LU) is
    formed when ``cj`` moved by more than CJ_RATIO_TOL = 25 % from the factored
    one (the matrix is the combination ``dF/dy + cj dF/dyp``, so it cannot be
    re-factored for a new ``cj`` without re-evaluating it), or when Newton fails
    to converge with a matrix from an earlier step. Otherwise the correction is
    scaled by ``2 / (1 + cj / cj_factored)`` (DASSL).

    References
    ----------
    See the module docstring.
    """

    def __init__(self, fun, t0, y0, yp0, t_bound, *, rtol=1e-6, atol=1e-8, jac=None,
                 error_scale=None, index2=None, max_order=MAX_ORDER, first_step=None,
                 max_step=np.inf, min_step=None, max_steps=10**6, component_names=None,
                 project=None, fixed_step=False, fixed_order=False, history=None, ndf=False):
        super().__init__(fun, t0, y0, yp0, t_bound, max_steps=max_steps,
                         component_names=component_names)
        n = self.n
        self.rtol, self.atol = validate_tol(rtol, atol, n)
        self.jac = validate_callable(jac, "jac", allow_none=True)
        self.project = validate_callable(project, "project", allow_none=True)
        self.error_scale = validate_error_scale(error_scale, n)
        self.index2 = validate_index2(index2, n)
        self.max_order = validate_int(max_order, "max_order", 1, MAX_ORDER)
        self.max_step = (np.inf if max_step is None
                         else validate_positive(max_step, "max_step", allow_inf=True))
        self.min_step = 0.0 if min_step is None else validate_positive(min_step, "min_step")
        if self.min_step >= self.max_step:
            raise ValueError("`min_step` must be smaller than `max_step`.")
        self.fixed_step = bool(fixed_step)
        self.fixed_order = bool(fixed_order)

        F0 = np.asarray(self.fun(self.t, self.y, self.yp), dtype=float)
        if F0.shape != (n,):
            raise ValueError(f"`fun` must return an array of shape ({n},), got {F0.shape}.")
        bad = np.flatnonzero(~np.isfinite(F0))
        if bad.size:
            raise ValueError(
                f"`fun` returned a non-finite residual at t0: component "
                f"{component_label(bad[0], self.component_names)} is "
                f"{nonfinite_kind(F0[bad[0]])}.")

        # Error-test weights: err_w = error_scale * (h if index2) / (atol + rtol |y|).
        self._es = np.ones(n) if self.error_scale is None else self.error_scale
        self._n_active = int(np.count_nonzero(self._es))
        self._i2 = None if self.index2 is None else self.index2.astype(float)

        if first_step is None:
            if self.fixed_step or history is not None:
                raise ValueError("`first_step` is required with `fixed_step` or `history`.")
            w0 = self._es / (self.atol + self.rtol * np.abs(self.y))
            h = select_initial_step(self.t, self.t_bound, self.yp, w0, self.max_step)
            h = min(max(h, self.min_step), self.t_bound - self.t)
        else:
            h = min(validate_first_step(first_step, self.t, self.t_bound), self.max_step)
            if h < self.min_step:
                raise ValueError("`first_step` must not be smaller than `min_step`.")

        self.gamma, self.alpha, self.error_const = bdf_coefficients(ndf)
        self._P = [difference_operator(k) for k in range(MAX_ORDER + 1)]
        self._S = [np.triu(np.ones((k + 2, k + 2))) for k in range(MAX_ORDER + 1)]
        # Rows: y_pred = sum D[:k+1]; psi = sum gamma_j D[j] / alpha_k.
        self._pred_coef = [None] + [
            np.vstack((np.ones(k + 1),
                       np.concatenate(([0.0], self.gamma[1:k + 1])) / self.alpha[k]))
            for k in range(1, MAX_ORDER + 1)]

        D = np.zeros((MAX_ORDER + 3, n))
        if history is None:
            D[0] = self.y
            D[1] = h * self.yp
            self.order = 1
            self.n_equal_steps = 0
        else:
            hist = np.array(history, dtype=float)
            if hist.ndim != 2 or hist.shape[1] != n or not 1 <= hist.shape[0] <= self.max_order:
                raise ValueError(f"`history` must have shape (k, {n}) with 1 <= k <= "
                                 f"max_order = {self.max_order}, got {hist.shape}.")
            if not np.all(np.isfinite(hist)):
                raise ValueError("`history` must be finite.")
            k = hist.shape[0]
            D[:k + 1] = self._P[k] @ np.vstack((self.y, hist))
            self.order = k
            self.n_equal_steps = k
        self.D = D
        self.h = h                  # spacing of the difference table
        self.h_next = h             # step size wanted for the next step
        self._h_used = h
        self._order_used = self.order
        self._lu = None
        self._cj_lu = None
        self._jac_current = False
        self._ss = NEWTON_SS_AFTER_SETUP
        self._ss_cj = None          # cj at which _ss was measured
        self.newton_tol = NEWTON_TOL_FACTOR
        self._jac_checked = False

    # ------------------------------------------------------------------ helpers

    def _label(self, i):
        return component_label(i, self.component_names)

    def _h_factor(self, h):
        """Per-component ``h`` multiplier of index-2 components, or 1.0."""
        return 1.0 if self._i2 is None else 1.0 + (h - 1.0) * self._i2

    def _setup(self, t_new, y_pred, yp_pred, cj, F0, h, scale):
        """New iteration matrix at the prediction and its LU; returns a failure reason or None."""
        self.njev += 1
        self._lu = None
        if self.jac is None:
            J = fd_iteration_matrix(self.fun, t_new, y_pred, yp_pred, cj, F0, h, scale)
        else:
            J = np.array(self.jac(t_new, y_pred, yp_pred, cj), dtype=float, order="F")
            if not self._jac_checked:
                if J.shape != (self.n, self.n):
                    raise ValueError(f"`jac` must return an array of shape "
                                     f"({self.n}, {self.n}), got {J.shape}.")
                self._jac_checked = True
        if not np.isfinite(J).all():
            col = int(np.flatnonzero(~np.isfinite(J).all(axis=0))[0])
            return (f"iteration matrix dF/dy + cj*dF/dyp has a non-finite entry in the "
                    f"column of component {self._label(col)} at t = {t_new:.6g} s")
        lu, piv, info = dgetrf(J, overwrite_a=True)
        self.nlu += 1
        if info > 0:
            return (f"iteration matrix dF/dy + cj*dF/dyp is singular at t = {t_new:.6g} s "
                    f"(zero pivot in the column of component {self._label(info - 1)}); "
                    f"check that every unknown enters the residual and that the DAE "
                    f"index is at most 2")
        self._lu = (lu, piv)
        self._cj_lu = cj
        self._jac_current = True
        self._ss_cj = None
        return None

    def _newton_failure_reason(self, status, t_new, h, F):
        if status == NEWTON_NONFINITE:
            bad = np.flatnonzero(~np.isfinite(F))
            if bad.size:
                i = bad[0]
                return (f"residual component {self._label(i)} is {nonfinite_kind(F[i])} "
                        f"at t = {t_new:.6g} s")
            return (f"Newton correction is not finite at t = {t_new:.6g} s "
                    f"(iteration matrix singular or badly scaled)")
        return f"Newton iteration did not converge at t = {t_new:.6g} s with h = {h:.3g} s"

    # ------------------------------------------------------------------ stepping

    def _step_impl(self):
        t = self.t
        D = self.D
        order = self.order
        alpha = self.alpha
        rtol, atol = self.rtol, self.atol

        remaining = self.t_bound - t
        h = min(self.h_next, self.max_step)
        # A remainder at rounding level would make a sliver last step.
        hits_bound = h >= remaining - 100 * EPS * abs(self.t_bound)
        if hits_bound:
            h = remaining
        if h != self.h:
            change_D(D, order, h / self.h, self._P[order])
            self.h = h
            self.n_equal_steps = 0
        min_step = max(self.min_step, 10 * EPS * abs(t))

        n_newton_fail = 0
        n_error_fail = 0
        reason = None
        while True:
            if h < min_step:
                return False, (f"Step size h = {h:.3g} s fell below the minimum step "
                               f"{min_step:.3g} s at t = {t:.6g} s"
                               + (f": {reason}." if reason else "."))
            t_new = self.t_bound if hits_bound else t + h
            pred = self._pred_coef[order] @ D[:order + 1]
            y_pred = pred[0]
            cj = alpha[order] / h
            yp_pred = pred[1] * cj
            scale = atol + rtol * np.abs(y_pred)
            h_fac = self._h_factor(h)
            w_newton = h_fac / scale  # index-2 components: their h-multiple

            F0 = self.fun(t_new, y_pred, yp_pred)
            status = NEWTON_NONFINITE
            F = F0
            if np.isfinite(F0.sum()):
                reason = None
                if self._lu is None or abs(cj / self._cj_lu - 1.0) > CJ_RATIO_TOL:
                    reason = self._setup(t_new, y_pred, yp_pred, cj, F0, h, scale)
                while reason is None:
                    # A rate measured with another cj says nothing about this one.
                    ss = (max(self._ss, NEWTON_MIN_CARRIED_SS) if cj == self._ss_cj
                          else NEWTON_SS_AFTER_SETUP)
                    status, n_iter, y_new, yp_new, ss, F = solve_bdf_dae(
                        self.fun, t_new, y_pred, yp_pred, cj, F0, self._lu, w_newton,
                        self.newton_tol, ss, cj / self._cj_lu)
                    if ss is not None:
                        self._ss, self._ss_cj = ss, cj
                    if status == NEWTON_CONVERGED or self._jac_current:
                        break
                    reason = self._setup(t_new, y_pred, yp_pred, cj, F0, h, scale)

            if reason is None and status != NEWTON_CONVERGED:
                reason = self._newton_failure_reason(status, t_new, h, F)
            if reason is not None:
                self.n_newton_failures += 1
                n_newton_fail += 1
                if self.fixed_step:
                    return False, f"Step failed with fixed step size h = {h:.3g} s: {reason}."
                if n_newton_fail >= MAX_NEWTON_FAILURES:
                    return False, (f"{n_newton_fail} consecutive Newton failures at "
                                   f"t = {t:.6g} s (last h = {h:.3g} s): {reason}.")
                h *= NEWTON_FAILURE_FACTOR
                change_D(D, order, NEWTON_FAILURE_FACTOR, self._P[order])
                self.h = h
                self.n_equal_steps = 0
                hits_bound = False
                continue

            d = y_new - y_pred
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            err_w = self._es * h_fac / (atol + rtol * np.abs(y_new))
            x = d * err_w
            error_norm = self.error_const[order] * np.sqrt(np.dot(x, x) / self._n_active)
            if self.fixed_step or error_norm <= 1.0:
                break
            self.n_error_test_failures += 1
            n_error_fail += 1
            factor = error_test_factor(error_norm, order, safety)
            if n_error_fail >= ERROR_FAILURES_TO_ORDER_ONE and order > 1 and not self.fixed_order:
                order = 1
                self.order = 1
            h *= factor
            change_D(D, order, factor, self._P[order])
            self.h = h
            self.n_equal_steps = 0
            hits_bound = False
            reason = f"error test failed at t = {t_new:.6g} s"

        # Accept the step.
        self.t = t_new
        self.y = y_new
        self.yp = yp_new
        update_D(D, order, d, self._S[order])
        self._h_used = h
        self._order_used = order
        self._jac_current = False
        self.n_equal_steps += 1
        self.h_next = h
        if self.n_equal_steps >= order + 1 and not (self.fixed_step and self.fixed_order):
            self._select_order_and_step(order, error_norm, err_w, safety)
        elif not self.fixed_step:
            # Between order selections only decreases are taken, as IDA does after
            # every step: waiting k + 1 steps in a region where the error grows
            # costs one rejected step after another. Measured on Andrews' squeezer
            # (27 unknowns, all in the error test, rtol 1e-6): rejected steps
            # 325 -> 157, residuals 13627 -> 10478.
            factor = safety * error_norm ** (-1.0 / (order + 1)) if error_norm > 0 else 1.0
            if factor < EARLY_DECREASE_BELOW:
                self.h_next = h * max(MIN_DECREASE, factor)
                self.n_equal_steps = 0
        if self.project is not None:
            y_p, yp_p = self.project(t_new, y_new, yp_new)
            self.apply_projection(y_p, yp_p)
        return True, None

    def _select_order_and_step(self, order, error_norm, err_w, safety):
        """Order and step size for the next step, after ``order + 1`` equal steps."""
        D = self.D
        n_active = self._n_active
        if order > 1 and not self.fixed_order:
            x = D[order] * err_w
            error_m = self.error_const[order - 1] * np.sqrt(np.dot(x, x) / n_active)
        else:
            error_m = np.inf
        if order < self.max_order and not self.fixed_order:
            x = D[order + 2] * err_w
            error_p = self.error_const[order + 1] * np.sqrt(np.dot(x, x) / n_active)
        else:
            error_p = np.inf
        delta_order, factor = select_order((error_m, error_norm, error_p), order, safety)
        if self.fixed_step:
            factor = 1.0
        elif delta_order == 0 and 1.0 <= factor < MIN_INCREASE:
            return
        self.order = order + delta_order
        self.h_next = self._h_used * factor
        self.n_equal_steps = 0

    def apply_projection(self, y_new, yp_new):
        """Replace the current solution ``(y, yp)`` by a projected one.

        The newest value of the difference table is replaced as well: every
        backward difference ``nabla^j y_n`` contains ``y_n`` with coefficient one,
        so each one moves by ``y_new - y``. Call it only right after `step`.
        """
        y_new = np.asarray(y_new, dtype=float)
        yp_new = np.asarray(yp_new, dtype=float)
        if y_new.shape != (self.n,) or yp_new.shape != (self.n,):
            raise ValueError(f"projected `y` and `yp` must have shape ({self.n},), "
                             f"got {y_new.shape} and {yp_new.shape}.")
        shift = y_new - self.y
        self.D[:self._order_used + 3] += shift
        self.y = y_new.copy()
        self.yp = yp_new.copy()

    def _dense_output_impl(self):
        k = self._order_used
        return BdfDenseOutput(self.t_old, self.t, self._h_used, k, self.D[:k + 1].copy())


class BdfDenseOutput(DenseOutput):
    """Backward-difference interpolant ``y(t_n + s h) = sum_i b_i(s) D[i]`` over one step."""

    def __init__(self, t_old, t, h, order, D):
        super().__init__(t_old, t)
        self.h = h
        self.order = order
        self.D = D

    def _evaluate_impl(self, t, with_derivative):
        k = self.order
        h = self.h
        scalar = t.ndim == 0
        s = np.atleast_1d((t - self.t) / h)
        m = np.arange(k)
        x = (s[:, None] + m) / (m + 1)              # factors of b_1..b_k, shape (m_t, k)
        b = np.cumprod(x, axis=1)
        y = self.D[0][:, None] + self.D[1:].T @ b.T
        yp = None
        if with_derivative:
            # d b_j / dt = (d b_{j-1}/dt) x_{j-1} + b_{j-1} / (j h)
            db = np.empty_like(b)
            db[:, 0] = 1.0 / h
            for j in range(1, k):
                db[:, j] = db[:, j - 1] * x[:, j] + b[:, j - 1] / ((j + 1) * h)
            yp = self.D[1:].T @ db.T
            if scalar:
                yp = yp[:, 0]
        if scalar:
            y = y[:, 0]
        return y, yp
