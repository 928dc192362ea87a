"""`BDF`: one run of the compiled BDF (bdf.py), its state kept in arrays between calls.

The thin Python side of the one BDF: it checks the options, builds the state arrays of the
compiled loop (`bdf.advance`), calls the loop for one step (`BDF.step`) or for many
(`BDF.advance`, used by solve.py), gives the dense output of the last step and writes the
failure messages. The residual comes in one of two forms:

- Python callables ``fun(t, y, yp) -> F`` (``jac(t, y, yp, cj) -> J``, ``project(t, y, yp)
  -> (y, yp)``), called from the loop through C callbacks (pycall.py);
- numba functions of the loop's own form (``jitted=True``): ``fun(t, y, yp, args, out)``,
  ``jac(t, y, yp, cj, args, J)``, ``project(t, y, yp, args)`` and ``watch(t, y, yp, args,
  g)``, passed to the loop as first-class function values.

The loop is compiled once per type of ``args`` (Python callables use the int64 array of the
models' kernels) and cached on disk; ``interpreted=True`` runs its source in the Python
interpreter instead (oracle.py), the test oracle of the compiled code.
"""

import functools

import numpy as np
from numba import njit, typeof, types
from numba.core import cgutils
from numba.core.dispatcher import Dispatcher
from numba.experimental.function_type import _get_wrapper_address
from numba.extending import intrinsic

from . import bdf
from .bdf import (
    COUNTER_NAMES,
    F_CJ_LU,
    F_FAIL_H,
    F_FAIL_MIN_STEP,
    F_FAIL_T,
    F_H,
    F_H_NEXT,
    F_H_USED,
    F_MAX_STEP,
    F_MIN_STEP,
    F_R_H,
    F_R_T,
    F_R_VAL,
    F_RTOL,
    F_SS,
    F_SS_CJ,
    F_T,
    F_T_BOUND,
    F_T_OLD,
    FAIL_FIXED_STEP,
    FAIL_MAX_STEPS,
    FAIL_MIN_STEP,
    FAILED,
    FINISHED,
    I_CALL_STEPS,
    I_FAIL_CODE,
    I_FAIL_COUNT,
    I_FIXED_ORDER,
    I_FIXED_STEP,
    I_MAX_ORDER,
    I_MAX_STEPS,
    I_N_ACTIVE,
    I_N_EQUAL,
    I_NFEV,
    I_NSTEPS,
    I_ORDER,
    I_ORDER_USED,
    I_R_CODE,
    I_R_COMP,
    I_STATUS,
    I_USE_TEVAL,
    MAX_ORDER,
    N_COUNTERS,
    N_FSTATE,
    N_ISTATE,
    N_WORK,
    NEWTON_SS_AFTER_SETUP,
    R_CORR_NONFINITE,
    R_DIVERGED,
    R_ERROR_TEST,
    R_JAC_NONFINITE,
    R_RES_NONFINITE,
    R_SINGULAR,
    RUNNING,
    WATCHED,
)
from .common import (
    component_label,
    nonfinite_kind,
    select_initial_step,
    validate_callable,
    validate_component_names,
    validate_error_scale,
    validate_first_step,
    validate_index2,
    validate_int,
    validate_positive,
    validate_state,
    validate_time,
    validate_tol,
)
from .linsolve import FACTOR_TYPE, SOLVE_TYPE, validate_linear_solver
from .oracle import interpreted as _interpreted
from .pycall import PythonCallables, python_fun, python_jac, python_project

_VEC = types.float64[::1]
_MAT = types.float64[:, ::1]
_STATUS = {RUNNING: "running", FINISHED: "finished", FAILED: "failed", WATCHED: "running"}


# ------------------------------------------------------------------------ compiled loop
@functools.lru_cache(maxsize=None)
def function_types(args_type):
    """First-class function types of ``fun``, ``jac``, ``project`` and ``watch`` for
    ``args_type``."""
    fun_t = types.FunctionType(types.void(types.float64, _VEC, _VEC, args_type, _VEC))
    jac_t = types.FunctionType(types.void(types.float64, _VEC, _VEC, types.float64,
                                          args_type, types.float64[::1, :]))
    project_t = types.FunctionType(types.void(types.float64, _VEC, _VEC, args_type))
    watch_t = fun_t  # watch(t, y, yp, args, g) has the residual's signature
    return fun_t, jac_t, project_t, watch_t


def driver_signature(args_type):
    """The signature the loop entry `advance_at` is compiled for with ``args`` of type
    ``args_type``."""
    return types.int64(types.int64[::1], args_type, types.boolean, types.boolean,
                       types.boolean, types.boolean, _VEC, types.int64[::1], _MAT, _VEC, _VEC,
                       _MAT, types.float64[:, :, ::1], _VEC, types.int32[::1], _MAT, _VEC,
                       _VEC, _VEC, _VEC, _VEC, _VEC, _VEC, _VEC, _MAT, _MAT,
                       types.int64[:, ::1], _VEC, _VEC, types.int64[::1])


def _function_value(kind):
    """Intrinsic ``at(address, args)``: the first-class function value of slot ``kind`` (0
    fun, 1 jac, 2 project, 3 watch, 4 factor, 5 solve) for ``args`` of its type, calling the
    C wrapper at ``address`` (as fmbs/callbacks.py does for user functions)."""
    @intrinsic
    def at(typingctx, address, args):
        ftype = (function_types(args) + (FACTOR_TYPE, SOLVE_TYPE))[kind]

        def codegen(context, builder, sig, llargs):
            value = cgutils.create_struct_proxy(ftype)(context, builder)
            null = context.get_constant_null(types.voidptr)
            value.c_addr = builder.inttoptr(llargs[0], null.type)
            value.py_addr = null  # never boxed back to Python
            value.jit_addr = null  # so calls go through c_addr
            return value._getvalue()

        return ftype(types.int64, args), codegen

    return at


_fun_at, _jac_at, _project_at, _watch_at, _factor_at, _solve_at = (
    _function_value(k) for k in range(6))
_advance = njit(cache=True)(bdf.advance)


def advance_at(fptrs, args, use_jac, use_jac_yp, use_project, use_watch, fs, st, D, y, yp,
               JT, JX, fw, iw, wk, atol, es, i2, gamma, alpha, error_const, t_eval, out_t,
               out_y, out_yp, out_c, g_old, g_new, g_dir):
    """`bdf.advance` with its seven functions given by the addresses ``fptrs`` (fun, jac,
    project, watch, factor, solve, jac_yp; jac_yp has jac's type): a call from Python unboxes
    one array instead of converting seven function objects (~0.3 ms each call)."""
    return _advance(_fun_at(fptrs[0], args), _jac_at(fptrs[1], args), _jac_at(fptrs[6], args),
                    _project_at(fptrs[2], args), _watch_at(fptrs[3], args),
                    _factor_at(fptrs[4], args), _solve_at(fptrs[5], args), args, use_jac,
                    use_jac_yp, use_project, use_watch, fs, st, D, y, yp, JT, JX, fw, iw, wk,
                    atol, es, i2, gamma, alpha, error_const, t_eval, out_t, out_y, out_yp, out_c,
                    g_old, g_new, g_dir)


def loop_dispatcher():
    """A dispatcher of the loop entry `advance_at` (to query its disk cache)."""
    return njit(cache=True)(advance_at)


_LOOPS = {}


def loop(args_type):
    """`advance_at` compiled for one type of ``args`` (and cached on disk), as its compiled
    entry point: a call from Python then skips numba's typing of its arguments."""
    entry = _LOOPS.get(args_type)
    if entry is None:
        sig = driver_signature(args_type)
        dispatcher = loop_dispatcher()
        dispatcher.compile(sig)
        dispatcher.disable_compile()
        entry = _LOOPS[args_type] = dispatcher.overloads[sig.args].entry_point
    return entry


def _address(f, function_type):
    """Address of the C wrapper of the compiled dispatcher ``f`` for ``function_type``."""
    key = (f, function_type)
    if key not in _ADDRESSES:
        _ADDRESSES[key] = _get_wrapper_address(f, function_type.signature)
    return _ADDRESSES[key]


_ADDRESSES = {}


@njit(cache=True)
def _noop_jac(t, y, yp, cj, args, J):  # pragma: no cover - compiled only
    pass


@njit(cache=True)
def _noop_project(t, y, yp, args):  # pragma: no cover - compiled only
    pass


@njit(cache=True)
def _noop_watch(t, y, yp, args, g):  # pragma: no cover - compiled only
    pass


_COMPILED = set()     # (dispatcher, function type) pairs compiled already


def _compile_for(f, function_type, name, form, args_type):
    """Compile a numba function for its first-class signature, naming it on failure."""
    if (f, function_type) in _COMPILED:
        return
    try:
        f.compile(function_type.signature)
    except Exception as exc:
        raise ValueError(f"`{name}` must be a numba function {form} for float64 arrays "
                         f"and `args` of type {args_type}: {exc}") from exc
    _COMPILED.add((f, function_type))


def _entry(f, function_type):
    """The compiled entry point of dispatcher ``f`` for ``function_type``."""
    return f.overloads[function_type.signature.args].entry_point


def precompile(args_type, fun, jac=None, project=None, watch=None, linear_solver=None,
               jac_yp=None):
    """Compile what a run with ``args`` of type ``args_type`` compiles on its first call: the
    loop, ``fun``, the given ``jac``, ``jac_yp``, ``project``, ``watch`` (the no-op ones for
    those not given) and the linear solver, so that a later run loads them from the disk
    cache (fmbs/warmup.py does this in a second process)."""
    fun_t, jac_t, project_t, watch_t = function_types(args_type)
    for f, ft, name in ((fun, fun_t, "fun"), (jac or _noop_jac, jac_t, "jac"),
                        (jac_yp or _noop_jac, jac_t, "jac_yp"),
                        (project or _noop_project, project_t, "project"),
                        (watch or _noop_watch, watch_t, "watch"),
                        (_noop_project, project_t, "project"), (_noop_watch, watch_t, "watch")):
        _compile_for(f, ft, name, "", args_type)
    validate_linear_solver(linear_solver).compile()
    loop(args_type)


_ARGS_TYPES = {}    # id(args) -> (args, numba type): typing a large tuple costs ~5 ms


def _args_type(args):
    """numba's type of ``args``, remembered for the last few argument objects (a switched
    simulation calls the solver once per segment with the same ``args``)."""
    hit = _ARGS_TYPES.get(id(args))
    if hit is not None and hit[0] is args:
        return hit[1]
    t = typeof(args)
    if len(_ARGS_TYPES) > 16:
        _ARGS_TYPES.clear()
    _ARGS_TYPES[id(args)] = (args, t)
    return t


def _check_jitted(f, name, allow_none=False):
    f = validate_callable(f, name, allow_none=allow_none)
    if f is not None and not isinstance(f, Dispatcher):
        raise ValueError(f"`{name}` must be a numba-jitted function (numba.njit), got "
                         f"{type(f).__name__}; use `solve_dae` for Python callables.")
    return f


# ------------------------------------------------------------------------ the stepper
class BDF:
    """Variable-order (1-5), variable-step BDF for ``F(t, y, y') = 0``, stepped from Python.

    Parameters
    ----------
    fun : callable
        Residual ``fun(t, y, yp) -> ndarray, shape (n,)``; with ``jitted``, a numba function
        ``fun(t, y, yp, args, out) -> None`` writing it into ``out``.
    t0 : float
        Initial time.
    y0, yp0 : array_like, shape (n,)
        Consistent initial values, ``F(t0, y0, yp0) = 0``.
    t_bound : float
        Final time, ``t_bound > t0``.
    rtol, atol : float or array_like
        Tolerances; the error weights are ``1 / (atol + rtol |y|)``.
    jac : callable, optional
        ``jac(t, y, yp, cj) -> ndarray, shape (n, n)``: ``dF/dy + cj dF/dyp`` (jitted:
        ``jac(t, y, yp, cj, args, J)`` filling the zeroed, Fortran-ordered ``J``). Finite
        differences (DASSL style, ``n`` residuals, `bdf.fd_matrix`) when None.
    jac_yp : numba function, optional
        With ``jitted``: ``jac_yp(t, y, yp, cj, args, B)`` filling the zeroed,
        Fortran-ordered ``B = dF/dyp`` (``cj`` unused). With it the matrix of a new ``cj``
        is ``J(cj') = J(cj) + (cj' - cj) B``, refactored without a new Jacobian, which is
        evaluated only when Newton fails with an old one (`bdf.reform`); without it every
        change of ``cj`` by more than 25 % evaluates a new Jacobian (IDA's rule).
    jacobian_rate : float, optional
        With ``jac_yp``: the contraction rate of Newton's iteration above which the kept
        Jacobian is evaluated anew at the next step (default `bdf.JACOBIAN_SLOW_RATE`).
    jacobian_max_age : int, optional
        With ``jac_yp``: accepted steps after which the kept Jacobian is evaluated anew
        (default `bdf.JACOBIAN_MAX_AGE`, CVODE's MSBJ).
    error_scale : array_like, shape (n,), optional
        Per-component factor of the error estimate; 0 excludes a component
        (e.g. Lagrange multipliers) from the error test. Default ones.
    index2 : array_like of bool, shape (n,), optional
        Index-2 components: their error estimate is multiplied by ``h`` (Hairer, Lubich &
        Roche).
    max_order : int, optional
        Highest order, 1..5.
    first_step, max_step, min_step : float, optional
        Step-size controls. ``min_step`` defaults to ``10 eps |t|``.
    max_steps : int, optional
        Maximum number of accepted steps; reaching it is a failure.
    component_names : sequence of str, optional
        Names of the unknowns / residual rows for messages.
    project : callable, optional
        ``project(t, y, yp) -> (y, yp)`` applied after every accepted step (jitted:
        ``project(t, y, yp, args)`` in place); the history moves with the newest value.
    fixed_step : bool, optional
        Keep ``h = first_step`` and skip the error test (for convergence studies).
    fixed_order : bool, optional
        Keep the initial order (1, or that of `history`).
    history : array_like, shape (k, n), optional
        Exact past values ``y(t0 - h), ..., y(t0 - k h)`` with ``h = first_step``;
        the integration then starts at order ``k`` (for convergence studies).
    ndf : bool, optional
        Use the NDF modification of Shampine & Reichelt instead of pure BDF.
    linear_solver : linsolve.LinearSolver, optional
        Factorisation and solves of the iteration matrix; `linsolve.DENSE_LU` by default.
    jitted : bool, optional
        ``fun``, ``jac``, ``project`` (and ``watch``) are numba functions of the loop's form.
    args : object, optional
        With ``jitted``: passed unchanged to them (any numba-typable object; None: an empty
        int64 array, the type of the models' handle, whose loop fmbs compiles anyway).
    watch, watch_directions : optional
        With ``jitted``: ``watch(t, y, yp, args, g)`` writes the values of event functions
        into ``g``; `advance` stops after a step in which one of them changed sign in its
        direction (-1, 0 or 1 each), status 'watched'.
    interpreted : bool, optional
        Run the loop's source in the Python interpreter (oracle.py): the compiled code's
        test oracle, about 100 times slower.

    Attributes
    ----------
    t, y, yp : float, ndarray, ndarray
        Current solution (``y``, ``yp`` are the loop's arrays: copy to keep).
    t_old : float or None
        Previous time; None before the first step.
    status : str
        'running', 'finished', 'failed' (or 'watched', see `watch`).
    message : str or None
        Reason of the failure.
    n_steps, nfev, njev, nlu, n_error_test_failures, n_newton_failures, n_rejected : int
        Counters (finite-difference residuals are in ``nfev``).
    """

    def __init__(self, fun, t0, y0, yp0, t_bound, *, rtol=1e-6, atol=1e-8, jac=None,
                 error_scale=None, index2=None, max_order=MAX_ORDER, first_step=None,
                 max_step=np.inf, min_step=None, max_steps=10**6, component_names=None,
                 project=None, fixed_step=False, fixed_order=False, history=None, ndf=False,
                 linear_solver=None, jitted=False, args=None, watch=None,
                 watch_directions=None, interpreted=False, jac_yp=None, jacobian_rate=None,
                 jacobian_max_age=None):
        t0 = validate_time(t0, "t0")
        t_bound = validate_time(t_bound, "t_bound")
        if not t_bound > t0:
            raise ValueError(f"`t_bound` must be greater than `t0`, got t0 = {t0}, "
                             f"t_bound = {t_bound}.")
        y = validate_state(y0, "y0")
        n = y.size
        yp = validate_state(yp0, "yp0", n)
        max_steps = validate_int(max_steps, "max_steps", 1)
        self.component_names = validate_component_names(component_names, n)
        rtol, atol = validate_tol(rtol, atol, n)
        es = validate_error_scale(error_scale, n)
        i2 = validate_index2(index2, n)
        max_order = validate_int(max_order, "max_order", 1, MAX_ORDER)
        max_step = (np.inf if max_step is None
                    else validate_positive(max_step, "max_step", allow_inf=True))
        min_step = 0.0 if min_step is None else validate_positive(min_step, "min_step")
        if min_step >= max_step:
            raise ValueError("`min_step` must be smaller than `max_step`.")
        solver = validate_linear_solver(linear_solver)
        if jac is None and solver.takes_entries():
            raise ValueError(f"`linear_solver` {solver.name!r} takes the iteration matrix as "
                             f"its list of entries: it needs `jac` giving them "
                             f"(fmbs/jacobian_coo.py), not finite differences.")
        self.n = n
        self.linear_solver = solver

        self.st = st = np.zeros(N_ISTATE, dtype=np.int64)
        if jitted:
            self._set_jitted(fun, jac, project, watch, watch_directions, args, interpreted,
                             jac_yp)
        else:
            if jac_yp is not None:
                raise ValueError("`jac_yp` needs `jitted` functions.")
            self._jac_yp, self._use_jac_yp = None, False
            if watch is not None:
                raise ValueError("`watch` needs `jitted` functions; use `events` of "
                                 "solve_dae for Python event functions.")
            self._set_python(fun, jac, project, interpreted)
        F0 = np.zeros(n)
        self._fun0(t0, y, yp, F0)
        bad = np.flatnonzero(~np.isfinite(F0))
        if bad.size:
            raise ValueError(
                f"`fun` returned a non-finite residual at t0: component "
                f"{component_label(bad[0], self.component_names)} is "
                f"{nonfinite_kind(F0[bad[0]])}.")

        self.es = np.ones(n) if es is None else es
        self.i2 = np.zeros(n) if i2 is None else i2.astype(float)
        if first_step is None:
            if fixed_step or history is not None:
                raise ValueError("`first_step` is required with `fixed_step` or `history`.")
            w0 = self.es / (atol + rtol * np.abs(y))
            h = select_initial_step(t0, t_bound, yp, w0, max_step)
            h = min(max(h, min_step), t_bound - t0)
        else:
            h = min(validate_first_step(first_step, t0, t_bound), max_step)
            if h < min_step:
                raise ValueError("`first_step` must not be smaller than `min_step`.")
        self.gamma, self.alpha, self.error_const = bdf.bdf_coefficients(bool(ndf))

        self.D = D = np.zeros((MAX_ORDER + 3, n))
        order = 1
        D[0] = y
        D[1] = h * yp
        if history is not None:
            hist = np.array(history, dtype=float)
            if hist.ndim != 2 or hist.shape[1] != n or not 1 <= hist.shape[0] <= max_order:
                raise ValueError(f"`history` must have shape (k, {n}) with 1 <= k <= "
                                 f"max_order = {max_order}, got {hist.shape}.")
            if not np.all(np.isfinite(hist)):
                raise ValueError("`history` must be finite.")
            order = hist.shape[0]
            D[:order + 1] = bdf.difference_operator.py_func(order) @ np.vstack((y, hist))
            st[I_N_EQUAL] = order
        self.fs = fs = np.zeros(N_FSTATE)
        fs[[F_T, F_T_OLD, F_H, F_H_NEXT, F_H_USED]] = t0, np.nan, h, h, h
        fs[[F_CJ_LU, F_SS, F_SS_CJ]] = np.nan, NEWTON_SS_AFTER_SETUP, np.nan
        fs[[F_T_BOUND, F_MAX_STEP, F_MIN_STEP, F_RTOL]] = t_bound, max_step, min_step, rtol
        st[[I_ORDER, I_ORDER_USED, I_NFEV, I_MAX_ORDER, I_MAX_STEPS, I_N_ACTIVE]] = (
            order, order, 1, max_order, max_steps, int(np.count_nonzero(self.es)))
        st[bdf.I_JAC_MAX_AGE] = (bdf.JACOBIAN_MAX_AGE if jacobian_max_age is None
                                 else int(jacobian_max_age))
        fs[bdf.F_SLOW_RATE] = (bdf.JACOBIAN_SLOW_RATE if jacobian_rate is None
                               else float(jacobian_rate))
        fs[bdf.F_CJ_REFORM] = bdf.REFORM_CJ_TOL
        st[I_FIXED_STEP] = bool(fixed_step)
        st[I_FIXED_ORDER] = bool(fixed_order)
        st[I_STATUS] = RUNNING
        self.y, self.yp = y, yp
        self.atol = np.full(n, atol) if np.ndim(atol) == 0 else np.array(atol, dtype=float)
        self.JT = solver.matrix(n)
        self.JX = np.zeros((2, *self.JT.shape) if self._use_jac_yp else (2, 0, 0))
        self.fw, self.iw = solver.work_arrays(n)
        self.wk = np.zeros((N_WORK, n))
        self._out1 = (np.empty(1), np.empty((1, n)), np.empty((1, n)),
                      np.empty((1, N_COUNTERS), dtype=np.int64))
        self._dense = None
        self.message = None
        jac_yp = _noop_jac if self._jac_yp is None else self._jac_yp
        if interpreted:
            self._solver_pair = (_interpreted(solver.factor), _interpreted(solver.solve))
            self._jac_yp_f = jac_yp if self._python is None else _interpreted(jac_yp)
            self._fptrs = None
        else:
            types_ = function_types(self._args_type)
            types_ = types_ + (FACTOR_TYPE, SOLVE_TYPE, types_[1])
            self._fptrs = np.array([_address(f, ft) for f, ft in zip(
                self._functions + (solver.factor, solver.solve, jac_yp), types_)],
                dtype=np.int64)
        if self._use[2]:
            self._g[0][:] = self.watch_values(t0, y, yp)

    # -------------------------------------------------------------- set-up of the functions
    def _set_python(self, fun, jac, project, interpreted):
        fun = validate_callable(fun, "fun")
        jac = validate_callable(jac, "jac", allow_none=True)
        project = validate_callable(project, "project", allow_none=True)
        calls = PythonCallables(self.n, fun, jac, project, self.st, I_NSTEPS)
        self._python = calls
        self.watch_values = None
        self._use = (jac is not None, project is not None, False)
        self._args = calls.handle
        self._g = (np.zeros(0), np.zeros(0), np.zeros(0, dtype=np.int64))

        def fun0(t, y, yp, out):
            F = np.asarray(fun(t, y, yp), dtype=float)
            if F.shape != (self.n,):
                raise ValueError(f"`fun` must return an array of shape ({self.n},), "
                                 f"got {F.shape}.")
            out[:] = F

        self._fun0 = fun0
        if interpreted:
            f, j, p = calls.interpreted()
            self._functions = (f, j, p, _interpreted(_noop_watch))
        else:
            args_t = _args_type(calls.handle)
            fun_t, jac_t, project_t, watch_t = function_types(args_t)
            for disp, ft in ((python_fun, fun_t), (python_jac, jac_t),
                             (python_project, project_t), (_noop_watch, watch_t)):
                _compile_for(disp, ft, "fun", "", args_t)
            self._functions = (python_fun, python_jac, python_project, _noop_watch)
            self._args_type = args_t
            self._loop = loop(args_t)

    def _set_jitted(self, fun, jac, project, watch, watch_directions, args, interpreted,
                    jac_yp=None):
        args = np.zeros(0, dtype=np.int64) if args is None else args
        fun = _check_jitted(fun, "fun")
        jac = _check_jitted(jac, "jac", allow_none=True)
        jac_yp = _check_jitted(jac_yp, "jac_yp", allow_none=True)
        self._jac_yp, self._use_jac_yp = jac_yp, jac_yp is not None
        project = _check_jitted(project, "project", allow_none=True)
        watch = _check_jitted(watch, "watch", allow_none=True)
        self._python = None
        self._args = args
        self._use = (jac is not None, project is not None, watch is not None)
        args_t = _args_type(args)
        fun_t, jac_t, project_t, watch_t = function_types(args_t)
        _compile_for(fun, fun_t, "fun", "fun(t, y, yp, args, out) -> None", args_t)
        if jac is not None:
            _compile_for(jac, jac_t, "jac", "jac(t, y, yp, cj, args, J) -> None", args_t)
        if jac_yp is not None:
            _compile_for(jac_yp, jac_t, "jac_yp", "jac_yp(t, y, yp, cj, args, B) -> None",
                         args_t)
        if project is not None:
            _compile_for(project, project_t, "project", "project(t, y, yp, args) -> None",
                         args_t)
        if watch is not None:
            _compile_for(watch, watch_t, "watch", "watch(t, y, yp, args, g) -> None", args_t)
            g_dir = np.asarray(watch_directions, dtype=np.int64).ravel()
            if g_dir.size == 0 or np.any(np.abs(g_dir) > 1):
                raise ValueError("`watch_directions` must be one or more of -1, 0, 1.")
            self._g = (np.zeros(g_dir.size), np.zeros(g_dir.size), g_dir)
        else:
            self._g = (np.zeros(0), np.zeros(0), np.zeros(0, dtype=np.int64))
        jac = _noop_jac if jac is None else jac
        project = _noop_project if project is None else project
        watch = _noop_watch if watch is None else watch
        fun_entry = fun if interpreted else _entry(fun, fun_t)
        self._fun0 = lambda t, y, yp, out: fun_entry(t, y, yp, args, out)
        self._functions = (fun, jac, project, watch)
        self._args_type = args_t
        if not interpreted:
            self._loop = loop(args_t)
        self.watch_values = None
        if watch is not _noop_watch:
            entry = watch if interpreted else _entry(watch, watch_t)

            def watch_values(t, y, yp):
                g = np.zeros(self._g[2].size)
                entry(t, y, yp, args, g)
                return g

            self.watch_values = watch_values

    # -------------------------------------------------------------- stepping
    def advance(self, t_eval, out_t, out_y, out_yp, out_c, max_steps=0):
        """Run the loop until the output buffers are full (``t_eval``: output times, or
        None for every step), the end, a failure, a watched sign change, or ``max_steps``
        accepted steps in this call (0: no limit); returns the number of points stored.

        A Python function that raised in the loop is re-raised here (`python_error`).
        """
        st = self.st
        st[I_USE_TEVAL] = t_eval is not None
        st[I_CALL_STEPS] = max_steps
        use_jac, use_project, use_watch = self._use
        g_old, g_new, g_dir = self._g
        self._dense = None
        rest = (self._args, use_jac, self._use_jac_yp, use_project, use_watch, self.fs, st,
                self.D, self.y, self.yp, self.JT, self.JX, self.fw, self.iw, self.wk,
                self.atol, self.es, self.i2, self.gamma, self.alpha, self.error_const,
                _NO_TIMES if t_eval is None else t_eval, out_t, out_y, out_yp, out_c, g_old,
                g_new, g_dir)
        if self._fptrs is None:
            fun, jac, project, watch = self._functions
            return _interpreted(_advance)(fun, jac, self._jac_yp_f, project, watch,
                                          *self._solver_pair, *rest)
        return self._loop(self._fptrs, *rest)

    @property
    def python_error(self):
        """(exception, accepted steps before it) of a Python function that raised in the
        loop, or None."""
        calls = self._python
        if calls is None or calls.error is None:
            return None
        return calls.error, calls.steps_before_error

    def step(self):
        """Take one integration step.

        Returns
        -------
        message : str or None
            Reason of the failure when ``status`` became 'failed', else None.
        """
        if self.status != "running":
            raise RuntimeError(f"Attempt to step a solver whose status is '{self.status}'.")
        self.advance(None, *self._out1, max_steps=1)
        error = self.python_error
        if error is not None:
            raise error[0]
        if self.st[I_STATUS] == FAILED:
            self.message = self.failure_message()
        return self.message

    def resume(self):
        """Continue after a watched sign change (status 'watched'): the values after the step
        become the old ones."""
        g_old, g_new, _ = self._g
        g_old[:] = g_new
        self.st[I_STATUS] = FINISHED if self.t >= self.t_bound else RUNNING

    def dense_output(self):
        """Interpolant of ``y`` and ``yp`` over the last accepted step ``[t_old, t]``."""
        if self.t_old is None:
            raise RuntimeError("Dense output is available after a successful step.")
        if self._dense is None:
            k = int(self.st[I_ORDER_USED])
            self._dense = BdfDenseOutput(self.t_old, self.t, self.fs[F_H_USED], k,
                                         self.D[:k + 1].copy())
        return self._dense

    # -------------------------------------------------------------- state
    @property
    def t(self):
        return float(self.fs[F_T])

    @property
    def t_bound(self):
        return float(self.fs[F_T_BOUND])

    @property
    def t_old(self):
        return None if self.st[I_NSTEPS] == 0 else float(self.fs[F_T_OLD])

    @property
    def step_size(self):
        """Size of the last accepted step, or None before the first one."""
        return None if self.t_old is None else self.t - self.t_old

    @property
    def order(self):
        return int(self.st[I_ORDER])

    @property
    def status(self):
        st = int(self.st[I_STATUS])
        return "watched" if st == WATCHED else _STATUS[st]

    @property
    def n_watched(self):
        """Number of watched functions (0 without ``watch``)."""
        return self._g[2].size

    def watched_values(self):
        """(values before the last step, after it, directions) of the watched functions."""
        return self._g

    def counters(self):
        """The counters (nfev, njev, nlu, n_steps, n_error_test_failures, n_newton_failures)
        now, as stored with every output point."""
        return self.st[I_NFEV:I_NFEV + N_COUNTERS].copy()

    def error_test_components(self):
        """{component name (or index): error-test failures it led} (the component with the
        largest weighted error of each failed test), most frequent first."""
        counts = self.wk[bdf.W_ETF]
        order = np.argsort(-counts, kind="stable")
        return {(str(i) if self.component_names is None else self.component_names[i]):
                int(counts[i]) for i in order if counts[i] > 0}

    def __getattr__(self, name):
        if name in COUNTER_NAMES:
            return int(self.st[I_NFEV + COUNTER_NAMES.index(name)])
        if name == "n_rejected":
            return self.n_error_test_failures + self.n_newton_failures
        raise AttributeError(name)

    # -------------------------------------------------------------- messages
    def _reason(self):
        """Why the last attempt of the failed step was rejected (None if it was not)."""
        code, fs = int(self.st[I_R_CODE]), self.fs
        t, h = fs[F_R_T], fs[F_R_H]
        comp = int(self.st[I_R_COMP])
        if code == R_SINGULAR and comp < 0:
            return (f"the {self.linear_solver.name}'s factors outgrew their storage at "
                    f"t = {t:.6g} s (code {comp + 1})")
        if code == R_JAC_NONFINITE and comp < 0:  # entry -1 - comp of a sparse matrix
            comp = self.linear_solver.column_of_entry(-1 - comp)
        label = component_label(comp, self.component_names)
        if code == R_ERROR_TEST:
            return f"error test failed at t = {t:.6g} s"
        if code == R_JAC_NONFINITE:
            return (f"iteration matrix dF/dy + cj*dF/dyp has a non-finite entry in the "
                    f"column of component {label} at t = {t:.6g} s")
        if code == R_SINGULAR:
            return (f"iteration matrix dF/dy + cj*dF/dyp is singular at t = {t:.6g} s "
                    f"(zero pivot in the column of component {label}); "
                    f"check that every unknown enters the residual and that the DAE "
                    f"index is at most 2")
        if code == R_RES_NONFINITE:
            return (f"residual component {label} is {nonfinite_kind(fs[F_R_VAL])} "
                    f"at t = {t:.6g} s")
        if code == R_CORR_NONFINITE:
            return (f"Newton correction is not finite at t = {t:.6g} s "
                    f"(iteration matrix singular or badly scaled)")
        if code == R_DIVERGED:
            return f"Newton iteration did not converge at t = {t:.6g} s with h = {h:.3g} s"
        return None

    def failure_message(self):
        """The message of a failed run (status 'failed')."""
        fs, st = self.fs, self.st
        code = int(st[I_FAIL_CODE])
        if code == FAIL_MAX_STEPS:
            return (f"Reached max_steps = {int(st[I_MAX_STEPS])} accepted steps at "
                    f"t = {fs[F_T]:.6g} s before t_bound = {fs[F_T_BOUND]:.6g} s.")
        reason = self._reason()
        if code == FAIL_MIN_STEP:
            return (f"Step size h = {fs[F_FAIL_H]:.3g} s fell below the minimum step "
                    f"{fs[F_FAIL_MIN_STEP]:.3g} s at t = {fs[F_FAIL_T]:.6g} s"
                    + (f": {reason}." if reason else "."))
        if code == FAIL_FIXED_STEP:
            return f"Step failed with fixed step size h = {fs[F_FAIL_H]:.3g} s: {reason}."
        return (f"{int(st[I_FAIL_COUNT])} consecutive Newton failures at "
                f"t = {fs[F_FAIL_T]:.6g} s (last h = {fs[F_FAIL_H]:.3g} s): {reason}.")


_NO_TIMES = np.zeros(0)


class BdfDenseOutput:
    """Backward-difference interpolant of ``y`` and ``yp`` over one step ``[t_old, t]``
    (`bdf.dense_eval`); evaluation outside the step is allowed but not accurate."""

    def __init__(self, t_old, t, h, order, D):
        self.t_old, self.t = t_old, t
        self.t_min, self.t_max = min(t_old, t), max(t_old, t)
        self.h, self.order, self.D = h, order, D

    def evaluate(self, t):
        """``(y, yp)`` at ``t`` (scalar: shape (n,) each; 1-D array of m times: (n, m))."""
        t = np.asarray(t, dtype=float)
        if t.ndim > 1:
            raise ValueError("`t` must be a float or a 1-D array.")
        n = self.D.shape[1]
        ts = np.atleast_1d(t)
        y, yp = np.empty((n, ts.size)), np.empty((n, ts.size))
        yb, ypb = np.empty(n), np.empty(n)
        for i, te in enumerate(ts):
            bdf.dense_eval(self.t, self.h, self.order, self.D, float(te), yb, ypb)
            y[:, i], yp[:, i] = yb, ypb
        return (y[:, 0], yp[:, 0]) if t.ndim == 0 else (y, yp)

    def __call__(self, t):
        """``y`` at ``t``, shaped as in `evaluate`."""
        return self.evaluate(t)[0]

    def derivative(self, t):
        """``yp`` at ``t``, shaped as in `evaluate`."""
        return self.evaluate(t)[1]
