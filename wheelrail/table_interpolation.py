"""Interpolation on the uniform grids of the contact tables (compiled): the grid cell of a
coordinate, and the monotone cubic Hermite interpolant of Fritsch & Butland (1984; node slopes
the harmonic mean of the adjacent secants, zero at a local extremum, one-sided at the ends).
It is C¹ and stays within each cell's end values, so a jump of the contact point between grid
points is a steep ramp over one cell without overshoot."""

import numpy as np
from numba import njit


@njit(cache=True)
def grid_index(u, n):
    """Cell i and fraction f of the grid coordinate u on n uniform points (clamped ends)."""
    i = int(np.floor(u))
    if i < 0:
        return 0, 0.0
    if i >= n - 1:
        return n - 2, 1.0
    return i, u - i


@njit(cache=True)
def butland_slope(d0, d1):
    """The node slope from the adjacent secants d0, d1."""
    if d0 * d1 <= 0.0:
        return 0.0
    return 2.0 * d0 * d1 / (d0 + d1)


@njit(cache=True)
def monotone4(ym, y0, y1, y2, f, has_m, has_2):
    """Value at fraction f between y0 and y1, with the neighbours ym, y2 where ``has_m`` /
    ``has_2`` (else the one-sided slope of the cell)."""
    d = y1 - y0
    m0 = butland_slope(y0 - ym, d) if has_m else d
    m1 = butland_slope(d, y2 - y1) if has_2 else d
    f2 = f * f
    f3 = f2 * f
    return ((2.0 * f3 - 3.0 * f2 + 1.0) * y0 + (f3 - 2.0 * f2 + f) * m0
            + (-2.0 * f3 + 3.0 * f2) * y1 + (f3 - f2) * m1)


@njit(cache=True)
def monotone_strided(p, base, stride, i, f, n):
    """``monotone4`` in cell (i, f) of the n values p[base + k stride]."""
    y0 = p[base + i * stride]
    y1 = p[base + (i + 1) * stride]
    ym = p[base + (i - 1) * stride] if i > 0 else y0
    y2 = p[base + (i + 2) * stride] if i + 2 < n else y1
    return monotone4(ym, y0, y1, y2, f, i > 0, i + 2 < n)
