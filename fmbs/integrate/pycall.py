"""Python residuals, Jacobians and projections called from the compiled BDF loop.

The loop takes ``fun(t, y, yp, args, out)`` and friends as first-class function values of
fixed types, compiled for ``args`` of one type. For Python callables, `python_fun`,
`python_jac` and `python_project` are compiled kernels of those types whose ``args`` is an
int64 array, the type every model's kernels use (compiled.args_type), so no second build of
the loop is needed: the array holds the addresses of ctypes C callbacks that call the Python
functions on NumPy views of the loop's arrays.

A C callback cannot raise into compiled code. An exception in a Python function is kept, the
callback writes NaN (a residual that makes the step fail, ten halvings later the run), and
the caller re-raises it after the loop returned (`PythonCallables.error`), with
`PythonCallables.steps_before_error` accepted steps whose points are kept.
"""

import ctypes

import numpy as np
from numba import njit, types

from ..callbacks import function_at

H_FUN, H_JAC, H_PROJECT = 0, 1, 2

_i64, _f64, _ptr = types.int64, types.float64, types.uintp
_FUN_SIG = types.void(_f64, _ptr, _ptr, _ptr, _i64)
_JAC_SIG = types.void(_f64, _ptr, _ptr, _f64, _ptr, _i64)
_PROJECT_SIG = types.void(_f64, _ptr, _ptr, _i64)
_c_f64, _c_ptr, _c_i64 = ctypes.c_double, ctypes.c_size_t, ctypes.c_int64
_FUN_C = ctypes.CFUNCTYPE(None, _c_f64, _c_ptr, _c_ptr, _c_ptr, _c_i64)
_JAC_C = ctypes.CFUNCTYPE(None, _c_f64, _c_ptr, _c_ptr, _c_f64, _c_ptr, _c_i64)
_PROJECT_C = ctypes.CFUNCTYPE(None, _c_f64, _c_ptr, _c_ptr, _c_i64)


_fun_at = function_at(_FUN_SIG)
_jac_at = function_at(_JAC_SIG)
_project_at = function_at(_PROJECT_SIG)


@njit(cache=True)
def python_fun(t, y, yp, handle, out):
    """The residual of the Python callback at ``handle[H_FUN]``."""
    _fun_at(handle[H_FUN])(t, y.ctypes.data, yp.ctypes.data, out.ctypes.data, y.size)


@njit(cache=True)
def python_jac(t, y, yp, cj, handle, J):
    """The iteration matrix of the Python callback at ``handle[H_JAC]``."""
    _jac_at(handle[H_JAC])(t, y.ctypes.data, yp.ctypes.data, cj, J.ctypes.data, y.size)


@njit(cache=True)
def python_project(t, y, yp, handle):
    """The projection of the Python callback at ``handle[H_PROJECT]``."""
    _project_at(handle[H_PROJECT])(t, y.ctypes.data, yp.ctypes.data, y.size)


class PythonCallables:
    """C callbacks of ``fun(t, y, yp) -> F``, ``jac(t, y, yp, cj) -> J`` and
    ``project(t, y, yp) -> (y, yp)`` for the compiled loop; ``handle`` is its ``args``.

    ``steps`` is the loop's integer state (read for the number of accepted steps when a
    function raises) and ``i_steps`` the index of that count in it.
    """

    def __init__(self, n, fun, jac, project, steps, i_steps):
        self.n = n
        self.fun, self.jac, self.project = fun, jac, project
        self.error = None
        self.steps_before_error = 0
        self._steps, self._i_steps = steps, i_steps
        self._views = {}
        self._callbacks = (_FUN_C(self._fun), _JAC_C(self._jac), _PROJECT_C(self._project))
        self.handle = np.array([ctypes.cast(c, ctypes.c_void_p).value for c in self._callbacks],
                               dtype=np.int64)

    def _view(self, address, size):
        """The float64 array of ``size`` at ``address`` (the loop's arrays live as long as the
        run, so the views are kept)."""
        a = self._views.get((address, size))
        if a is None:
            a = np.ctypeslib.as_array((ctypes.c_double * size).from_address(address))
            self._views[(address, size)] = a
        return a

    def _failed(self, exc):
        self.error = exc
        self.steps_before_error = int(self._steps[self._i_steps])

    def _fun(self, t, py, pyp, pout, n):
        out = self._view(pout, n)
        if self.error is not None:
            out[:] = np.nan
            return
        try:
            F = np.asarray(self.fun(t, self._view(py, n), self._view(pyp, n)), dtype=float)
            if F.shape != (n,):
                raise ValueError(f"`fun` must return an array of shape ({n},), got {F.shape}.")
            out[:] = F
        except BaseException as exc:  # noqa: BLE001 - re-raised by the caller
            self._failed(exc)
            out[:] = np.nan

    def _jac(self, t, py, pyp, cj, pJ, n):
        JT = self._view(pJ, n * n).reshape(n, n)    # row j = column j of J
        if self.error is not None:
            JT[:] = np.nan
            return
        try:
            J = np.asarray(self.jac(t, self._view(py, n), self._view(pyp, n), cj), dtype=float)
            if J.shape != (n, n):
                raise ValueError(f"`jac` must return an array of shape ({n}, {n}), "
                                 f"got {J.shape}.")
            JT[:] = J.T
        except BaseException as exc:  # noqa: BLE001 - re-raised by the caller
            self._failed(exc)
            JT[:] = np.nan

    def _project(self, t, py, pyp, n):
        if self.error is not None:
            return
        y, yp = self._view(py, n), self._view(pyp, n)
        try:
            y_new, yp_new = self.project(t, y.copy(), yp.copy())
            y_new = np.asarray(y_new, dtype=float)
            yp_new = np.asarray(yp_new, dtype=float)
            if y_new.shape != (n,) or yp_new.shape != (n,):
                raise ValueError(f"`project` must return `y` and `yp` of shape ({n},), "
                                 f"got {y_new.shape} and {yp_new.shape}.")
            y[:] = y_new
            yp[:] = yp_new
        except BaseException as exc:  # noqa: BLE001 - re-raised by the caller
            self._failed(exc)

    def interpreted(self):
        """The three functions in the loop's form, for the interpreted loop (oracle.py)."""
        def fun(t, y, yp, args, out):
            out[:] = np.asarray(self.fun(t, y, yp), dtype=float)

        def jac(t, y, yp, cj, args, J):
            J[:] = np.asarray(self.jac(t, y, yp, cj), dtype=float)

        def project(t, y, yp, args):
            y_new, yp_new = self.project(t, y.copy(), yp.copy())
            y[:] = y_new
            yp[:] = yp_new

        return fun, jac, project
