"""Compiled kernels of the wheel-rail contact search (``wheelrail.geometry``).

The contact search evaluates the vertical gap between a wheel and its rail on a grid of the
wheel coordinate and refines its minima; for a contact table this runs some 10^5 times, so
the gap, the profile splines and the bounded minimiser are compiled here.

* ``bspline_value``: value of a cubic B-spline (knots ``t``, coefficients ``c``) by
  de Boor's recursion (de Boor, "A practical guide to splines", 1978, ch. X), outside the
  knot span extended with the end polynomial pieces (as ``scipy.interpolate.BSpline`` with
  ``extrapolate=True``).
* ``gap_value``: the gap of one wheel point, ``wheelrail.geometry`` module docstring
  (placement of wheel and rail in the track frame, rigid roll ``phi``); ``inf`` where the
  point lies laterally beyond the rail profile.
* ``bounded_minimum``: Brent's minimiser on an interval (golden section and successive
  parabolic interpolation; Brent, "Algorithms for minimization without derivatives", 1973,
  ch. 5), with the stopping rule of ``scipy.optimize.minimize_scalar(method='bounded')``
  (``|x - m| <= 2 tol - (b - a) / 2``, ``tol = sqrt(eps) |x| + xatol / 3``), so that the
  compiled search returns the same minima as the former SciPy one.

Side parameters ``p`` (float array): ``s, r0, y_taping, y_rail, v_lo, v_hi`` (see
``SIDE_PARAMETERS``).
"""

import math

from numba import njit

SIDE_PARAMETERS = ("s", "r0", "y_taping", "y_rail", "v_lo", "v_hi")
GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))
SQRT_EPS = math.sqrt(2.2e-16)
MAX_EVALUATIONS = 500


@njit(cache=True)
def knot_interval(t, n, x, l):
    """Index ``l`` in [3, n - 1] with t[l] <= x < t[l + 1] (the end pieces extended beyond
    the knots), for a cubic spline with ``n`` coefficients; the search starts at the guess
    ``l`` (a walk: O(1) for neighbouring points)."""
    if x >= t[n]:
        return n - 1
    if x < t[4]:
        return 3
    l = min(max(l, 3), n - 1)
    while t[l + 1] <= x:
        l += 1
    while t[l] > x:
        l -= 1
    return l


@njit(cache=True)
def cubic_piece(t, c, l, x):
    """Value at ``x`` of the cubic B-spline (t, c) on its knot interval ``l`` (de Boor)."""
    d0, d1, d2, d3 = c[l - 3], c[l - 2], c[l - 1], c[l]
    # r = 1, 2, 3: alpha = (x - t[i]) / (t[i + 4 - r] - t[i]) for i = l - 3 + j, j = 3 ... r
    a3 = (x - t[l]) / (t[l + 3] - t[l])
    a2 = (x - t[l - 1]) / (t[l + 2] - t[l - 1])
    a1 = (x - t[l - 2]) / (t[l + 1] - t[l - 2])
    d3 = (1.0 - a3) * d2 + a3 * d3
    d2 = (1.0 - a2) * d1 + a2 * d2
    d1 = (1.0 - a1) * d0 + a1 * d1
    a3 = (x - t[l]) / (t[l + 2] - t[l])
    a2 = (x - t[l - 1]) / (t[l + 1] - t[l - 1])
    d3 = (1.0 - a3) * d2 + a3 * d3
    d2 = (1.0 - a2) * d1 + a2 * d2
    a3 = (x - t[l]) / (t[l + 1] - t[l])
    return (1.0 - a3) * d2 + a3 * d3


@njit(cache=True)
def bspline_value(t, c, x):
    """Value at ``x`` of the cubic B-spline with knots ``t`` and coefficients ``c``; the knot
    interval found by bisection (the same interval as ``knot_interval``'s walk)."""
    n = c.shape[0]
    if x >= t[n]:
        return cubic_piece(t, c, n - 1, x)
    if x < t[4]:
        return cubic_piece(t, c, 3, x)
    lo, hi = 4, n      # t[lo] <= x < t[hi]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if t[mid] <= x:
            lo = mid
        else:
            hi = mid
    return cubic_piece(t, c, lo, x)


@njit(cache=True)
def _track_v(u, zw, p, y, z, roll):
    """Rail profile coordinate v and track height zT of the wheel point (u, zw)."""
    s, r0, y_taping, y_rail = p[0], p[1], p[2], p[3]
    c, sn = math.cos(roll), math.sin(roll)
    yw = s * (y_taping + u)
    zw_ = -r0 + zw
    yT = y + c * yw - sn * zw_
    zT = r0 + z + sn * yw + c * zw_
    return s * yT - y_rail, zT


@njit(cache=True)
def gap_value(u, zw, p, tr, cr, y, z, roll):
    """Vertical gap [m] of the wheel point (u, zw) above the rail (inf beyond the rail)."""
    v, zT = _track_v(u, zw, p, y, z, roll)
    if v < p[4] or v > p[5]:
        return math.inf
    return zT - bspline_value(tr, cr, v)


@njit(cache=True)
def gap_grid(u, zw, p, tr, cr, y, z, roll, out):
    """``gap_value`` for every point (u[i], zw[i]) into ``out`` (u ascending: the rail knot
    interval is found by a walk from the previous point's)."""
    n = cr.shape[0]
    l = 3
    for i in range(u.shape[0]):
        v, zT = _track_v(u[i], zw[i], p, y, z, roll)
        if v < p[4] or v > p[5]:
            out[i] = math.inf
        else:
            l = knot_interval(tr, n, v, l)
            out[i] = zT - cubic_piece(tr, cr, l, v)
    return out


@njit(cache=True)
def gap_at(x, tw, cw, p, tr, cr, y, z, roll):
    """Vertical gap [m] of the wheel profile point at wheel coordinate x [m] (``gap_value``)."""
    return gap_value(x, bspline_value(tw, cw, x), p, tr, cr, y, z, roll)


@njit(cache=True)
def bounded_minimum(a, b, xatol, tw, cw, p, tr, cr, y, z, roll):
    """``(x, g)``: the minimum of the gap over the wheel coordinate in [a, b] (Brent)."""
    fulc = a + GOLDEN * (b - a)
    nfc, xf = fulc, fulc
    rat = e = 0.0
    x = xf
    fx = gap_at(x, tw, cw, p, tr, cr, y, z, roll)
    num = 1
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = SQRT_EPS * abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = True
        if abs(e) > tol1:           # try a parabola through the three best points
            golden = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            pp = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                pp = -pp
            q = abs(q)
            r = e
            e = rat
            if abs(pp) < abs(0.5 * q * r) and pp > q * (a - xf) and pp < q * (b - xf):
                rat = pp / q
                x = xf + rat
                if (x - a) < tol2 or (b - x) < tol2:
                    si = 1.0 if xm - xf >= 0.0 else -1.0
                    rat = tol1 * si
            else:
                golden = True
        if golden:                  # golden-section step into the larger part
            e = a - xf if xf >= xm else b - xf
            rat = GOLDEN * e
        si = 1.0 if rat >= 0.0 else -1.0
        x = xf + si * max(abs(rat), tol1)
        fu = gap_at(x, tw, cw, p, tr, cr, y, z, roll)
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = x, fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if fu <= fnfc or nfc == xf:
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif fu <= ffulc or fulc == xf or fulc == nfc:
                fulc, ffulc = x, fu
        xm = 0.5 * (a + b)
        tol1 = SQRT_EPS * abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= MAX_EVALUATIONS:
            break
    return xf, fx


@njit(cache=True)
def grid_minimum(u, zw, tw, cw, p, tr, cr, y, z, roll, xatol, work):
    """``(x, g, i)``: the smallest gap on the grid (index ``i``, inf if the wheel is nowhere
    above the rail), refined by ``bounded_minimum`` between the neighbouring grid points."""
    gap_grid(u, zw, p, tr, cr, y, z, roll, work)
    i = 0
    for j in range(1, u.shape[0]):
        if work[j] < work[i]:
            i = j
    if not work[i] < math.inf:
        return math.nan, math.inf, i
    a = u[max(i - 1, 0)]
    b = u[min(i + 1, u.shape[0] - 1)]
    x, g = bounded_minimum(a, b, xatol, tw, cw, p, tr, cr, y, z, roll)
    return x, g, i
