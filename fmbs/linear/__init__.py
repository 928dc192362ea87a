"""Linear analysis of a System (issue 14): its linearization about an equilibrium from the
force families' law tangents."""

from .linearize import LinearSystem, force_tangents, linearize

__all__ = ["LinearSystem", "force_tangents", "linearize"]
