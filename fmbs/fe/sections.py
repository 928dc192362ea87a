"""Beam cross-sections: area, second moments, torsion constant and shear coefficients.

Axes follow the beam's local frame: x along the beam, y and z in the cross-section, with
the origin at the centroid. Every section is described by its width ``b`` along local y and
its height ``h`` along local z, so ``Iy = ∫ z² dA`` governs bending in the x-z plane and
``Iz = ∫ y² dA`` bending in the x-y plane. ``ky`` is the shear correction factor for shear
along y (used with ``Iz``), ``kz`` for shear along z (used with ``Iy``).

Shear correction factors depend on Poisson's ratio (Cowper 1966), so they are methods
``ky(nu)`` and ``kz(nu)`` rather than fixed numbers.

References
----------
.. [Roark] W. C. Young, R. G. Budynas, *Roark's Formulas for Stress and Strain*, 7th ed.,
   McGraw-Hill, 2002, Table 10.7 (torsion constants of solid and thin-walled sections).
.. [TG] S. P. Timoshenko, J. N. Goodier, *Theory of Elasticity*, 3rd ed., McGraw-Hill,
   1970, §109 (series solution for the torsion of a rectangular bar).
.. [Cowper] G. R. Cowper, "The shear coefficient in Timoshenko's beam theory", J. Appl.
   Mech. 33(2):335-340, 1966, Table 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

__all__ = ["BeamSection", "Box", "CChannel", "ISection", "Rectangle", "Tube"]

#: Number of odd terms n = 1, 3, 5, ... of the Saint-Venant series for a rectangle [TG].
#: The terms fall as n^-5; 50 terms give the sum to ~1e-10.
RECTANGLE_TORSION_TERMS = 50


def _check_positive(section, *names):
    for name in names:
        value = getattr(section, name)
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise TypeError(f"`{name}` must be a real number, got {value!r}.")
        if not math.isfinite(value) or value <= 0.0:
            raise ValueError(f"`{name}` must be finite and > 0, got {value!r}.")
        object.__setattr__(section, name, float(value))


def _check_nu(nu):
    if not -1.0 < nu < 0.5:
        raise ValueError(f"`nu` must satisfy -1 < nu < 0.5, got {nu!r}.")


def cowper_thin_walled(nu, m, n, flange_term):
    """Cowper's coefficient shared by the thin-walled box and I-section [Cowper, Table 1].

    k = 10 (1+nu)(1+3m)^2 / [(12 + 72m + 150m^2 + 90m^3) + nu (11 + 66m + 135m^2 + 90m^3)
    + flange_term], where ``flange_term`` is the section-specific n^2 part.
    """
    num = 10.0 * (1.0 + nu) * (1.0 + 3.0 * m) ** 2
    den = (12.0 + 72.0 * m + 150.0 * m**2 + 90.0 * m**3
           + nu * (11.0 + 66.0 * m + 135.0 * m**2 + 90.0 * m**3) + flange_term)
    return num / den


@dataclass(frozen=True)
class BeamSection:
    """Base class; subclasses define ``A``, ``Iy``, ``Iz``, ``J``, ``ky(nu)``, ``kz(nu)``."""

    @property
    def Ip(self) -> float:
        """Polar second moment about the centroid, Iy + Iz [m^4] (rotary inertia in torsion)."""
        return self.Iy + self.Iz

    def describe(self) -> str:
        args = ", ".join(f"{f.name}={getattr(self, f.name):g}" for f in fields(self))
        return f"{type(self).__name__}({args})"


@dataclass(frozen=True)
class Rectangle(BeamSection):
    """Solid rectangle, width ``b`` (local y) by height ``h`` (local z).

    The torsion constant is the Saint-Venant series for a rectangle with long side ``c`` and
    short side ``d`` [TG, §109]:

        J = (c d^3 / 3) [1 - (192 / pi^5) (d / c) Σ_{n odd} tanh(n pi c / (2 d)) / n^5].

    ``J_roark`` gives Roark's closed-form fit [Roark, Table 10.7 case 4],
    J ≈ c d^3 [1/3 - 0.21 (d/c) (1 - (d/c)^4 / 12)], accurate to about 0.1 %.
    Shear coefficient k = 10 (1+nu) / (12 + 11 nu) in both directions [Cowper].
    """

    b: float
    h: float

    def __post_init__(self):
        _check_positive(self, "b", "h")

    @property
    def A(self) -> float:
        return self.b * self.h

    @property
    def Iy(self) -> float:
        return self.b * self.h**3 / 12.0

    @property
    def Iz(self) -> float:
        return self.h * self.b**3 / 12.0

    @property
    def J(self) -> float:
        c, d = max(self.b, self.h), min(self.b, self.h)
        total = 0.0
        for i in range(RECTANGLE_TORSION_TERMS):
            n = 2 * i + 1
            total += math.tanh(n * math.pi * c / (2.0 * d)) / n**5
        return c * d**3 / 3.0 * (1.0 - 192.0 / math.pi**5 * (d / c) * total)

    @property
    def J_roark(self) -> float:
        c, d = max(self.b, self.h), min(self.b, self.h)
        r = d / c
        return c * d**3 * (1.0 / 3.0 - 0.21 * r * (1.0 - r**4 / 12.0))

    def ky(self, nu: float) -> float:
        _check_nu(nu)
        return 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)

    kz = ky


@dataclass(frozen=True)
class Tube(BeamSection):
    """Circular tube (or solid bar when ``t = d_outer / 2``), outer diameter and wall ``t``.

    J = Ip = pi (D^4 - d^4) / 32 (exact for circular sections). Shear coefficient for a hollow
    circle with m = r_i / r_o [Cowper, Table 1]:
    k = 6 (1+nu)(1+m^2)^2 / [(7 + 6 nu)(1+m^2)^2 + (20 + 12 nu) m^2].
    """

    d_outer: float
    t: float

    def __post_init__(self):
        _check_positive(self, "d_outer", "t")
        if self.t > self.d_outer / 2.0:
            raise ValueError(f"`t` must be <= d_outer / 2 = {self.d_outer / 2:g}, got {self.t!r}.")

    @property
    def d_inner(self) -> float:
        return self.d_outer - 2.0 * self.t

    @property
    def A(self) -> float:
        return math.pi / 4.0 * (self.d_outer**2 - self.d_inner**2)

    @property
    def Iy(self) -> float:
        return math.pi / 64.0 * (self.d_outer**4 - self.d_inner**4)

    Iz = Iy

    @property
    def J(self) -> float:
        return 2.0 * self.Iy

    def ky(self, nu: float) -> float:
        _check_nu(nu)
        m2 = (self.d_inner / self.d_outer) ** 2
        return 6.0 * (1.0 + nu) * (1.0 + m2) ** 2 / (
            (7.0 + 6.0 * nu) * (1.0 + m2) ** 2 + (20.0 + 12.0 * nu) * m2)

    kz = ky


@dataclass(frozen=True)
class Box(BeamSection):
    """Rectangular hollow section, outer width ``b`` (y), outer height ``h`` (z), wall ``t``.

    A, Iy, Iz are exact for the outer-minus-inner rectangle. J is Bredt's thin-walled formula
    [Roark, Table 10.7 case 16] on the wall mid-line, b_m = b - t, h_m = h - t:
    J = 4 A_m^2 / ∮ ds / t = 2 t b_m^2 h_m^2 / (b_m + h_m).
    Shear coefficient: Cowper's thin-walled box [Cowper, Table 1] with m = b t / (h t) and
    n = b / h for shear along z (and b, h swapped for shear along y):
    flange term 10 n^2 ((3 + nu) m + 3 m^2).
    """

    b: float
    h: float
    t: float

    def __post_init__(self):
        _check_positive(self, "b", "h", "t")
        if 2.0 * self.t >= min(self.b, self.h):
            raise ValueError(f"`t` must be < min(b, h) / 2 = {min(self.b, self.h) / 2:g}, "
                             f"got {self.t!r}.")

    @property
    def A(self) -> float:
        return self.b * self.h - (self.b - 2 * self.t) * (self.h - 2 * self.t)

    @property
    def Iy(self) -> float:
        return (self.b * self.h**3 - (self.b - 2 * self.t) * (self.h - 2 * self.t) ** 3) / 12.0

    @property
    def Iz(self) -> float:
        return (self.h * self.b**3 - (self.h - 2 * self.t) * (self.b - 2 * self.t) ** 3) / 12.0

    @property
    def J(self) -> float:
        bm, hm = self.b - self.t, self.h - self.t
        return 2.0 * self.t * bm**2 * hm**2 / (bm + hm)

    def _k(self, nu, web, flange):
        _check_nu(nu)
        m = flange / web
        n = flange / web
        return cowper_thin_walled(nu, m, n, 10.0 * n**2 * ((3.0 + nu) * m + 3.0 * m**2))

    def ky(self, nu: float) -> float:
        return self._k(nu, self.b, self.h)

    def kz(self, nu: float) -> float:
        return self._k(nu, self.h, self.b)


@dataclass(frozen=True)
class _FlangedSection(BeamSection):
    """Two flanges of width ``b`` (y) and thickness ``tf`` joined by a web of thickness ``tw``,
    total height ``h`` (z): what the I-section and the channel share (area, Iy, shear
    coefficients). Shear coefficient along the web (z): Cowper's I-section with
    m = 2 b tf / (h tw), n = b / h, flange term 30 n^2 (m + m^2) + 5 nu n^2 (8 m + 9 m^2)
    [Cowper, Table 1]; along the flanges (y) Cowper gives no entry, so the flanges are taken as
    two rectangles, ky = (5/6) 2 b tf / A (an approximation)."""

    b: float
    h: float
    tw: float
    tf: float

    def __post_init__(self):
        _check_positive(self, "b", "h", "tw", "tf")
        if self.tw >= self.b:
            raise ValueError(f"`tw` must be < b = {self.b:g}, got {self.tw!r}.")
        if 2.0 * self.tf >= self.h:
            raise ValueError(f"`tf` must be < h / 2 = {self.h / 2:g}, got {self.tf!r}.")

    @property
    def hw(self) -> float:
        """Clear web height between the flanges."""
        return self.h - 2.0 * self.tf

    @property
    def A(self) -> float:
        return 2.0 * self.b * self.tf + self.hw * self.tw

    @property
    def Iy(self) -> float:
        return (self.b * self.h**3 - (self.b - self.tw) * self.hw**3) / 12.0

    def ky(self, nu: float) -> float:
        _check_nu(nu)
        return 5.0 / 6.0 * 2.0 * self.b * self.tf / self.A

    def kz(self, nu: float) -> float:
        _check_nu(nu)
        m = 2.0 * self.b * self.tf / (self.h * self.tw)
        n = self.b / self.h
        flange = 30.0 * n**2 * (m + m**2) + 5.0 * nu * n**2 * (8.0 * m + 9.0 * m**2)
        return cowper_thin_walled(nu, m, n, flange)


@dataclass(frozen=True)
class ISection(_FlangedSection):
    """Doubly symmetric I-section: flange width ``b`` (y), total height ``h`` (z), web
    thickness ``tw``, flange thickness ``tf``.

    A, Iy, Iz are exact for the three rectangles (fillets ignored). J is the thin-walled open
    section sum Σ l t^3 / 3 [Roark, Table 10.7 case 26] on the mid-line: two flanges of length
    b and a web of length h - tf. Shear coefficients: see ``_FlangedSection``.
    """

    @property
    def Iz(self) -> float:
        return (2.0 * self.tf * self.b**3 + self.hw * self.tw**3) / 12.0

    @property
    def J(self) -> float:
        return (2.0 * self.b * self.tf**3 + (self.h - self.tf) * self.tw**3) / 3.0


@dataclass(frozen=True)
class CChannel(_FlangedSection):
    """Channel (C) section: flange width ``b`` (y, including the web), total height ``h`` (z),
    web thickness ``tw``, flange thickness ``tf``. The web lies at the section's back.

    Properties are about the centroid; ``y_centroid`` is its distance from the back of the
    web. The shear centre offset is not modelled (the beam axis is the centroidal axis).
    J = Σ l t^3 / 3 on the mid-line [Roark, Table 10.7 case 26]: flanges of length b - tw/2,
    web of length h - tf. Shear coefficients are approximations: those of the I-section with
    the same flange and web areas (``_FlangedSection``).
    """

    @property
    def y_centroid(self) -> float:
        return (self.b**2 * self.tf + self.hw * self.tw**2 / 2.0) / self.A

    @property
    def Iz(self) -> float:
        yc = self.y_centroid
        flanges = 2.0 * (self.tf * self.b**3 / 12.0 + self.b * self.tf * (self.b / 2 - yc) ** 2)
        web = self.hw * self.tw**3 / 12.0 + self.hw * self.tw * (self.tw / 2 - yc) ** 2
        return flanges + web

    @property
    def J(self) -> float:
        return (2.0 * (self.b - self.tw / 2) * self.tf**3 + (self.h - self.tf) * self.tw**3) / 3.0
