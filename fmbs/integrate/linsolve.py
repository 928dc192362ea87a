"""The linear-solver seam of the BDF: factor the iteration matrix once, solve with it often.

A solver is a pair of compiled functions of fixed first-class types, passed to the BDF loop
as function values, so another solver (sparse, Schur complement) plugs in without touching
the loop or recompiling it:

- ``factor(A, fw, iw) -> info``: factor the n × n matrix ``J`` held column-major in the
  C-ordered array ``A`` (``A[j, i] = J[i, j]``), in place; ``fw``, ``iw`` are the solver's
  float and int32 work arrays, of the sizes its ``workspace(n)`` asks for. ``info`` is 0, or
  ``k > 0`` when the pivot of column ``k - 1`` is exactly zero (singular matrix).
- ``solve(A, fw, iw, b)``: overwrite ``b`` with ``J^-1 b``, from the factors.

A solver whose ``takes_entries()`` is true (the sparse LU, sparse_lu.py) takes ``J`` instead as
the (1 × entries) list of values that the integrator's ``jac`` emits in a fixed order
(fmbs/jacobian_coo.py); ``matrix(n)`` is the storage the integrator allocates either way, and
``factor`` may also return a negative code (its own failure, e.g. storage exhausted).

`DENSE_LU` is LAPACK's LU with partial pivoting (``dgetrf``/``dgetrs``, the routines behind
``scipy.linalg.lu_factor``/``lu_solve``). `REFERENCE` keeps a copy of ``J`` and solves each
right-hand side with ``numpy.linalg.solve`` (a check of the seam; an exactly singular
matrix raises numpy's ``LinAlgError`` instead of returning ``info``).
"""

from typing import Callable, NamedTuple

import numpy as np
from numba import njit, types
from numba.core.dispatcher import Dispatcher

from .lapack import dgetrf, dgetrs

_VEC = types.float64[::1]
_MAT = types.float64[:, ::1]
_IVEC = types.int32[::1]
#: First-class function types of a solver's ``factor`` and ``solve``.
FACTOR_TYPE = types.FunctionType(types.int64(_MAT, _VEC, _IVEC))
SOLVE_TYPE = types.FunctionType(types.void(_MAT, _VEC, _IVEC, _VEC))


class LinearSolver(NamedTuple):
    """A linear solver of the seam: its name, its compiled pair and its work sizes."""

    name: str
    factor: Dispatcher
    solve: Dispatcher
    workspace: Callable  # n -> (floats, int32s) of work storage

    def compile(self):
        """Compile the pair for its first-class types (cached on disk)."""
        self.factor.compile(FACTOR_TYPE.signature)
        self.solve.compile(SOLVE_TYPE.signature)

    def takes_entries(self):
        """Whether the matrix comes as a list of entries (a sparse solver), not n × n."""
        return False

    def matrix(self, n):
        """The storage of an n × n iteration matrix (dense: itself, column-major)."""
        return np.zeros((n, n))

    def work_arrays(self, n):
        """Float and int32 work arrays for an n × n matrix."""
        n_float, n_int = self.workspace(n)
        return np.zeros(n_float), np.zeros(n_int, dtype=np.int32)


@njit(cache=True)
def lu_factor(A, fw, iw):
    """LU with partial pivoting of J (column-major in ``A``) in place, pivots in ``iw``
    (LAPACK dgetrf); LAPACK's ``info``."""
    iwk = np.empty(2, dtype=np.int32)
    iwk[0] = A.shape[0]
    iwk[1] = 0
    dgetrf(iwk.ctypes, iwk.ctypes, A.ctypes, iwk.ctypes, iw.ctypes, iwk[1:].ctypes)
    return np.int64(iwk[1])


@njit(cache=True)
def lu_solve(A, fw, iw, b):
    """``b <- J^-1 b`` from the factors of `lu_factor` (LAPACK dgetrs, ``trans = 'N'``)."""
    iwk = np.empty(4, dtype=np.int32)
    iwk[0] = A.shape[0]
    iwk[1] = 1
    iwk[2] = 0
    iwk[3] = ord("N")       # a Fortran character argument: only its first byte is read
    dgetrs(iwk[3:].ctypes, iwk.ctypes, iwk[1:].ctypes, A.ctypes, iwk.ctypes, iw.ctypes,
           b.ctypes, iwk.ctypes, iwk[2:].ctypes)


def _lu_workspace(n):
    return 0, n


DENSE_LU = LinearSolver("dense LU (LAPACK dgetrf/dgetrs)", lu_factor, lu_solve, _lu_workspace)


@njit(cache=True)
def reference_factor(A, fw, iw):
    """Keep a copy of ``A`` in ``fw`` (no factorisation)."""
    n = A.shape[0]
    for j in range(n):
        for i in range(n):
            fw[j * n + i] = A[j, i]
    return np.int64(0)


@njit(cache=True)
def reference_solve(A, fw, iw, b):
    """``b <- J^-1 b`` by ``numpy.linalg.solve`` on the copy of J."""
    n = A.shape[0]
    x = np.linalg.solve(fw.reshape((n, n)).T, b)
    for i in range(n):
        b[i] = x[i]


def _reference_workspace(n):
    return n * n, 0


REFERENCE = LinearSolver("numpy.linalg.solve (reference)", reference_factor, reference_solve,
                         _reference_workspace)


def validate_linear_solver(solver):
    """``solver`` is a `LinearSolver` (None: `DENSE_LU`)."""
    if solver is None:
        return DENSE_LU
    if not isinstance(solver, LinearSolver):
        raise ValueError(f"`linear_solver` must be a fmbs.integrate.linsolve.LinearSolver, "
                         f"got {type(solver).__name__}.")
    return solver
