"""Linear elastic material data for the FE library."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["IsotropicMaterial"]


@dataclass(frozen=True)
class IsotropicMaterial:
    """Linear isotropic elastic material.

    Parameters
    ----------
    E : float
        Young's modulus [Pa], > 0.
    nu : float
        Poisson's ratio [-], -1 < nu < 0.5.
    rho : float
        Density [kg/m^3], > 0.
    """

    E: float
    nu: float
    rho: float

    def __post_init__(self):
        for name in ("E", "nu", "rho"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or isinstance(value, bool):
                raise TypeError(f"`{name}` must be a real number, got {value!r}.")
            if not math.isfinite(value):
                raise ValueError(f"`{name}` must be finite, got {value!r}.")
            object.__setattr__(self, name, float(value))
        if self.E <= 0.0:
            raise ValueError(f"`E` must be > 0, got {self.E!r}.")
        if not -1.0 < self.nu < 0.5:
            raise ValueError(f"`nu` must satisfy -1 < nu < 0.5, got {self.nu!r}.")
        if self.rho <= 0.0:
            raise ValueError(f"`rho` must be > 0, got {self.rho!r}.")

    @property
    def G(self) -> float:
        """Shear modulus G = E / (2 (1 + nu)) [Pa]."""
        return self.E / (2.0 * (1.0 + self.nu))
