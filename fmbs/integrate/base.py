"""Base classes of the DAE solvers, after ``scipy.integrate._ivp.base`` (STYLE practice 1).

A solver integrates a fully implicit DAE ``F(t, y, y') = 0`` from a consistent
initial point ``(t0, y0, yp0)`` towards ``t_bound``. The base class owns the
state, the status and the counters; a subclass writes ``_step_impl`` and
``_dense_output_impl`` only.
"""

import numpy as np

from .common import (
    validate_callable,
    validate_component_names,
    validate_int,
    validate_state,
    validate_time,
)


class DaeSolver:
    """Base class for solvers of ``F(t, y, y') = 0``.

    Parameters
    ----------
    fun : callable
        Residual ``fun(t, y, yp) -> ndarray, shape (n,)``.
    t0 : float
        Initial time.
    y0, yp0 : array_like, shape (n,)
        Consistent initial state and derivative.
    t_bound : float
        End of the integration, ``t_bound > t0``.
    max_steps : int, optional
        Maximum number of accepted steps; reaching it is a failure.
    component_names : sequence of str, optional
        Names of the ``n`` unknowns (and residual rows) used in messages.

    Attributes
    ----------
    n : int
        Number of unknowns.
    status : str
        'running', 'finished' or 'failed'.
    message : str or None
        Reason of the failure, if any.
    t, y, yp : float, ndarray, ndarray
        Current solution.
    t_old : float or None
        Previous time; None before the first step.
    nfev, njev, nlu : int
        Residual evaluations (finite-difference Jacobians included), Jacobian
        evaluations and LU factorizations.
    n_steps : int
        Accepted steps.
    n_error_test_failures, n_newton_failures : int
        Rejected step attempts by cause; ``n_rejected`` is their sum.
    """

    def __init__(self, fun, t0, y0, yp0, t_bound, *, max_steps=10**6, component_names=None):
        self._fun_user = validate_callable(fun, "fun")
        self.t = validate_time(t0, "t0")
        self.t_bound = validate_time(t_bound, "t_bound")
        if not self.t_bound > self.t:
            raise ValueError(f"`t_bound` must be greater than `t0`, got t0 = {self.t}, "
                             f"t_bound = {self.t_bound}.")
        self.y = validate_state(y0, "y0")
        self.n = self.y.size
        self.yp = validate_state(yp0, "yp0", self.n)
        self.max_steps = validate_int(max_steps, "max_steps", 1)
        self.component_names = validate_component_names(component_names, self.n)
        self.t_old = None
        self.status = "running"
        self.message = None
        self.nfev = 0
        self.njev = 0
        self.nlu = 0
        self.n_steps = 0
        self.n_error_test_failures = 0
        self.n_newton_failures = 0

        user_fun = self._fun_user

        def fun(t, y, yp):
            self.nfev += 1
            return np.asarray(user_fun(t, y, yp), dtype=float)

        self.fun = fun

    @property
    def n_rejected(self):
        """Rejected step attempts (error test and Newton failures)."""
        return self.n_error_test_failures + self.n_newton_failures

    @property
    def step_size(self):
        """Size of the last accepted step, or None before the first one."""
        return None if self.t_old is None else self.t - self.t_old

    def step(self):
        """Take one integration step.

        Returns
        -------
        message : str or None
            Reason of the failure when ``status`` became 'failed', else None.
        """
        if self.status != "running":
            raise RuntimeError(f"Attempt to step a solver whose status is '{self.status}'.")
        if self.n_steps >= self.max_steps:
            self.status = "failed"
            self.message = (f"Reached max_steps = {self.max_steps} accepted steps at "
                            f"t = {self.t:.6g} s before t_bound = {self.t_bound:.6g} s.")
            return self.message
        t = self.t
        success, message = self._step_impl()
        if success:
            self.t_old = t
            self.n_steps += 1
            if self.t >= self.t_bound:
                self.status = "finished"
        else:
            self.status = "failed"
            self.message = message
        return message

    def dense_output(self):
        """Interpolant of ``y`` and ``yp`` over the last accepted step ``[t_old, t]``."""
        if self.t_old is None:
            raise RuntimeError("Dense output is available after a successful step.")
        return self._dense_output_impl()

    def _step_impl(self):
        raise NotImplementedError

    def _dense_output_impl(self):
        raise NotImplementedError


class DenseOutput:
    """Local interpolant of ``y`` and ``yp`` over one step ``[t_old, t]``.

    Evaluation outside the step is allowed but not accurate.
    """

    def __init__(self, t_old, t):
        self.t_old = t_old
        self.t = t
        self.t_min = min(t_old, t)
        self.t_max = max(t_old, t)

    def __call__(self, t):
        """``y`` at ``t`` (scalar: shape (n,); 1-D array of m times: shape (n, m))."""
        return self._evaluate_impl(self._check_t(t), False)[0]

    def derivative(self, t):
        """``yp`` at ``t``, shaped as ``__call__``."""
        return self._evaluate_impl(self._check_t(t), True)[1]

    def evaluate(self, t):
        """``(y, yp)`` at ``t``, each shaped as ``__call__``."""
        return self._evaluate_impl(self._check_t(t), True)

    @staticmethod
    def _check_t(t):
        t = np.asarray(t, dtype=float)
        if t.ndim > 1:
            raise ValueError("`t` must be a float or a 1-D array.")
        return t

    def _evaluate_impl(self, t, with_derivative):
        """Return ``(y, yp)``; ``yp`` may be None when ``with_derivative`` is False."""
        raise NotImplementedError
