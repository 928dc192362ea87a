"""Integrators for fully implicit DAEs ``F(t, y, y') = 0``.

``solve_dae`` drives a solver class (``BDF``) over an interval, stores the
output, locates ``Event`` zero crossings and streams points to a callback.
``solve_dae_jit`` runs the same BDF compiled with numba for jitted residuals.
"""

from .base import DaeSolver, DenseOutput
from .bdf import BDF
from .bdf_jit import solve_dae_jit
from .events import Event
from .solve import DaeResult, solve_dae

__all__ = ["BDF", "DaeResult", "DaeSolver", "DenseOutput", "Event", "solve_dae",
           "solve_dae_jit"]
