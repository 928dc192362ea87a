"""``np.linalg.solve`` for compiled kernels, at a fraction of its compile time.

numba's ``np.linalg.solve`` compiles for ~6 s per signature on first use (its copies, checks
and error paths); the kernels only need a dense solve of one right-hand side. `solve` does
what numba's does — copy J column-major, LAPACK's LU with partial pivoting and the
triangular solves of ``dgesv`` = ``dgetrf`` + ``dgetrs`` (the routines of
``scipy.linalg.cython_lapack`` that numba calls too), fmbs/integrate/linsolve.py's `lu_factor`
/ `lu_solve` — so the result is bit-identical, with numba's errors for a matrix with infs or
NaNs and for a singular one (``LinAlgError``).
"""

import numpy as np
from numba import njit

from .integrate.linsolve import lu_factor, lu_solve


@njit(cache=True)
def solve(J, b):
    """x = J⁻¹ b for a square J (n × n, any layout) and b (n,), a new array."""
    n = J.shape[0]
    if J.shape[1] != n or b.shape[0] != n:
        raise np.linalg.LinAlgError("solve: J must be square and b of its size.")
    A = np.empty((n, n))  # column-major J: A[j, i] = J[i, j]
    x = np.empty(n)
    for i in range(n):
        x[i] = b[i]
        if not np.isfinite(b[i]):
            raise np.linalg.LinAlgError("Array must not contain infs or NaNs.")
        for j in range(n):
            A[j, i] = J[i, j]
            if not np.isfinite(J[i, j]):
                raise np.linalg.LinAlgError("Array must not contain infs or NaNs.")
    if n == 0:
        return x
    piv = np.empty(n, dtype=np.int32)
    work = np.empty(0)  # lu_factor / lu_solve use no float work array
    if lu_factor(A, work, piv) > 0:
        raise np.linalg.LinAlgError("Matrix is singular to machine precision.")
    lu_solve(A, work, piv, x)
    return x
