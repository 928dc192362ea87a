"""Integrator for fully implicit DAEs ``F(t, y, y') = 0``: one variable-order BDF.

The BDF is compiled (bdf.py) and stepped from Python by `BDF` (stepper.py). ``solve_dae``
runs it over an interval with Python callables, ``solve_dae_jit`` with numba functions; both
store the output, locate ``Event`` zero crossings and stream points to a callback. The
iteration matrix is factored and solved through the linear-solver seam (linsolve.py).
"""

from .events import Event
from .linsolve import DENSE_LU, LinearSolver
from .solve import DaeResult, solve_dae, solve_dae_jit
from .stepper import BDF, BdfDenseOutput

__all__ = ["BDF", "BdfDenseOutput", "DENSE_LU", "DaeResult", "Event", "LinearSolver",
           "solve_dae", "solve_dae_jit"]
