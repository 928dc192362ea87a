"""fmbs — flexible multibody simulation with built-in fatigue.

Build a ``Model``, ``finalize()`` it into a ``System``, ``simulate()`` it into ``Results``.
"""

from . import timefn
from .model import Model

__all__ = ["Model", "timefn"]
