"""LAPACK and BLAS called from compiled code, and the same routines for the interpreted loop.

The routines are those of ``scipy.linalg.cython_lapack`` / ``cython_blas`` (the LAPACK behind
``scipy.linalg.lapack`` and the BLAS that numba's ``np.dot`` calls). Their addresses come
from ``get_cython_function_address``; they are registered as named symbols and declared as
external functions instead of being called through ctypes function objects, because a ctypes
object embeds its raw address in the machine code, which numba then refuses to cache on disk,
while a named symbol is resolved when cached code is loaded (after this module has registered
it again). Calling BLAS directly instead of through ``np.dot`` also saves most of the compile
time. `as_ctypes` gives the ctypes function of the same address, which the Python interpreter
calls when it runs these kernels' source (oracle.py).
"""

import ctypes

import llvmlite.binding as llvm
import numpy as np
from numba import njit, types
from numba.extending import get_cython_function_address

_vp = types.voidptr
_ORD_N = ord("N")
_ADDRESSES = {}     # symbol -> (address, restype, number of arguments)


def _external(module, name, restype, nargs):
    symbol = f"fmbs_integrate_{name}"
    address = get_cython_function_address(f"scipy.linalg.{module}", name)
    llvm.add_symbol(symbol, address)
    _ADDRESSES[symbol] = (address, restype, nargs)
    return types.ExternalFunction(symbol, restype(*(_vp,) * nargs))


dgetrf = _external("cython_lapack", "dgetrf", types.void, 6)
dgetrs = _external("cython_lapack", "dgetrs", types.void, 9)
dgemm = _external("cython_blas", "dgemm", types.void, 13)
dgemv = _external("cython_blas", "dgemv", types.void, 11)
ddot = _external("cython_blas", "ddot", types.float64, 5)


def as_ctypes(external):
    """The ctypes function at the address of the external function ``external``."""
    address, restype, nargs = _ADDRESSES[external.symbol]
    res = ctypes.c_double if restype == types.float64 else None
    return ctypes.CFUNCTYPE(res, *(ctypes.c_void_p,) * nargs)(address)


@njit(cache=True)
def matmul(A, B, C):
    """``C = A @ B`` for C-contiguous matrices (dgemm, as numba's np.dot calls it)."""
    m, k = A.shape
    n = B.shape[1]
    iw = np.empty(4, dtype=np.int32)
    iw[0] = _ORD_N
    iw[1] = n
    iw[2] = m
    iw[3] = k
    dw = np.zeros(2)
    dw[0] = 1.0
    # Column-major view: C^T = B^T A^T.
    dgemm(iw.ctypes, iw.ctypes, iw[1:].ctypes, iw[2:].ctypes, iw[3:].ctypes, dw.ctypes,
          B.ctypes, iw[1:].ctypes, A.ctypes, iw[3:].ctypes, dw[1:].ctypes, C.ctypes,
          iw[1:].ctypes)


@njit(cache=True)
def matvec_t(A, b, out):
    """``out = A.T @ b`` for a C-contiguous ``A`` (dgemv 'N' on its column-major view)."""
    k, n = A.shape
    iw = np.empty(4, dtype=np.int32)
    iw[0] = _ORD_N
    iw[1] = n
    iw[2] = k
    iw[3] = 1
    dw = np.zeros(2)
    dw[0] = 1.0
    dgemv(iw.ctypes, iw[1:].ctypes, iw[2:].ctypes, dw.ctypes, A.ctypes, iw[1:].ctypes,
          b.ctypes, iw[3:].ctypes, dw[1:].ctypes, out.ctypes, iw[3:].ctypes)


@njit(cache=True)
def sumsq(x):
    """``np.dot(x, x)`` (BLAS ddot)."""
    iw = np.empty(2, dtype=np.int32)
    iw[0] = x.size
    iw[1] = 1
    return ddot(iw.ctypes, x.ctypes, iw[1:].ctypes, x.ctypes, iw[1:].ctypes)
