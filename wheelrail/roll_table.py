"""Per-wheel contact table in lateral displacement and roll: the exact contact of each wheel for
a wheelset off its two-point pose.

The lateral contact table (wheelrail/geometry.py ``contact_table``) holds the contact of a
wheelset in two-point contact, at the height z0(y) and roll φ0(y) where both wheels touch;
the element's penetration is then a first-order distance from that pose, which at the flange
meets almost no stiffness against a roll (wheelrail/contact_validity.py). This table holds,
for each wheel on its own, the contact search at the poses (y, z = 0, φ0(y) + Δφ) on a grid
of lateral displacements y (the lateral table's) and roll offsets Δφ:

* the vertical gap G(y, Δφ) [m] of the wheel above its rail at z = 0. A vertical shift of the
  wheelset moves every wheel point by the same height, so the gap at height z is z + G
  exactly, and the element's penetration along the normal is δn = −(z − z_rail + G) cos δ;
* the contact point's rolling radius, contact angle, lateral position e and the profiles'
  transverse curvatures, hence the Hertz ellipse and Kalker's coefficients
  (wheelrail/table_columns.py), at that pose.

Every local minimum of the gap within ``window`` of the smallest is a contact point (the
search of ``geometry._Side.contacts``); the two nearest to the field side of the wheel (the
tread first, then towards the flange) fill the two slots of a wheel, so each slot follows one
local minimum of the gap and is continuous where the smallest gap passes from tread to flange.
A slot without a point holds its wheel's first point with the gap raised by
``NO_SECOND_CONTACT``.

The second point has two laws (``LAWS``, ``contact.pack``'s ``second_point``):

* "multi-hertz": each point its full depth, as the lateral table. Where the second point's
  local minimum merges with the saddle between the points it leaves with its load: on S1002
  / UIC60 1:40 the near-conformal tread holds a second point 11 mm from the first whose gap
  is 8 µm above it and its hump 1e-7 m, and the normal force jumps by tens of kN where it
  vanishes (51 kN at y = 1.64 mm in the ICE-1 coach's scenario 1).
* "continuous": the smallest gap on either side of the midpoint between the two points and
  the saddle depth shared by their prominences (``effective_depths``), so a point that
  merges takes its force with it. Where the two are apart it is the multi-Hertz law; at
  the centred wheel's tread it counts one point, not two (the static approach is 58 µm, not
  46 µm, under the coach's 61 kN).

Accuracy: the gap is exact at the grid poses (the contact search's tolerance, 1e-10 m in the
wheel coordinate); between them the element interpolates monotone cubic in y and Δφ
(Fritsch & Butland 1984). tests/wheelrail/test_roll_table.py compares the element's
penetration with the contact search off the grid.
"""

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .gap_kernels import bounded_minimum, gap_at
from .table_columns import N_WHEEL, NO_SECOND_CONTACT, point_columns, with_hertz
from .table_interpolation import grid_index, monotone4, monotone_strided

#: Roll offsets Δφ [rad] of the default table, ±20 mrad: a coach's wheelset runs within about
#: ±5 mrad of its two-point roll on irregular track (the rails' cross-level), and a wheel
#: lifted by 15 mm has rolled by 20 mrad.
ROLL_RANGE = 0.020
ROLL_POINTS = 41
#: Local minima of the gap up to this height [m] above the smallest are contact points.
WINDOW = 2e-3
#: Half-width [m] of the wheel-coordinate interval about a slot's interpolated point in which
#: the element searches the gap's minimum (the points move by up to 7 mm per mrad of roll at
#: the flange root; the interpolated point is within a fraction of a cell of the true one).
SEARCH_HALF_WIDTH = 4e-3
SEARCH_XATOL = 1e-8            # [m] wheel-coordinate tolerance of that search (the gap is
#: stationary there: its error is about g_uu Δu² / 2 < 1e-15 m)
#: Points of the scan that picks the interval of that search (about 1 mm apart).
SCAN_POINTS = 9
#: [m] prominences below this are the searches' rounding (a minimum Δu = 1e-7 m off the
#: midpoint has g_uu Δu² / 2 ≈ 1e-13 m at g_uu ≈ 20 1/m): ``effective_depths``.
PROMINENCE_RESOLUTION = 1e-13
#: [1/m] bound of the gap's curvature along the wheel: the wheel's and the rail's profile
#: curvatures add, each under 1/(5 mm) (S1002's flange root and UIC60's gauge corner have
#: radii of 13-16 mm).
GAP_CURVATURE = 400.0
N_SLOT = N_WHEEL + 2           # the columns of a point, its gap and its wheel coordinate
GAP, WHEEL_U = N_WHEEL, N_WHEEL + 1
N_ROLL_POINT = 4 * N_SLOT      # left first, right first, left second, right second
BLOCK_HEADER = 6               # roll offsets, first offset, spacing, the two profile blocks, law
#: the laws of the second point (``roll_table``'s ``law``; ``wheel_points``)
LAWS = ("multi-hertz", "continuous")
LAW_MULTI_HERTZ, LAW_CONTINUOUS = 0.0, 1.0


@dataclass(frozen=True, eq=False)
class RollTable:
    """Contact points per wheel on the grid (``y`` (n,) [m], ``droll`` (m,) [rad]) about the
    two-point roll ``roll0`` (n,) [rad]: ``points[side]`` (n, m, 2, 7) with, per slot (tread
    side first), the gap at z = 0, rolling radius, contact angle, e, wheel and rail curvature,
    wheel profile coordinate [m, m, rad, m, 1/m, 1/m, m] (NaN where a slot has no point);
    sides "left", "right"; ``profiles[side]`` the splines and placement of the contact search
    (knots and coefficients of wheel and rail, ``gap_kernels.SIDE_PARAMETERS``)."""

    y: np.ndarray
    droll: np.ndarray
    roll0: np.ndarray
    points: dict
    profiles: dict
    _blocks: dict = field(default_factory=dict, repr=False)

    def block(self, E, nu, law="multi-hertz"):
        """The element's parameter block (``contact.pack``'s ``roll_table``) at Young's
        modulus E [Pa], Poisson's ratio ν and the second point's ``law`` (``LAWS``,
        ``wheel_points``): the header (m, Δφ_0, ΔΔφ, the profile blocks' offsets, the law)
        and, per grid point (y outer, Δφ inner), the N_SLOT columns of the four slots (gap
        last); cached."""
        if law not in LAWS:
            raise ValueError(f"`second_point` must be one of {LAWS}, got {law!r}.")
        key = (float(E), float(nu), law)
        if key not in self._blocks:
            E_star = E / (2 * (1 - nu**2))
            n, m = self.y.size, self.droll.size
            data = np.empty((n, m, 4, N_SLOT))
            for side_k, side in enumerate(("left", "right")):
                pts = self.points[side]
                first = pts[:, :, 0].reshape(-1, 7)
                cols1 = with_hertz(point_columns(*first[:, 1:6].T, E=E, nu=nu, compiled=True),
                                   E_star)
                second = pts[:, :, 1].reshape(-1, 7).copy()
                absent = ~np.all(np.isfinite(second), axis=1)
                second[absent] = first[absent]
                second[absent, 0] += NO_SECOND_CONTACT
                cols2 = cols1.copy()
                if (~absent).any():
                    cols2[~absent] = with_hertz(point_columns(*second[~absent, 1:6].T, E=E,
                                                              nu=nu, compiled=True), E_star)
                for slot, cols, pt in ((side_k, cols1, first), (2 + side_k, cols2, second)):
                    data[:, :, slot, :N_WHEEL] = cols.reshape(n, m, N_WHEEL)
                    data[:, :, slot, GAP] = pt[:, 0].reshape(n, m)
                    data[:, :, slot, WHEEL_U] = pt[:, 6].reshape(n, m)
            if not np.all(np.isfinite(data)):
                raise ValueError("roll table: non-finite contact columns (a wheel without "
                                 "contact on the grid?).")
            prof = [np.concatenate([[len(tw), len(cw), len(tr), len(cr)], side_p, tw, cw, tr, cr])
                    for tw, cw, tr, cr, side_p in (self.profiles[s] for s in ("left", "right"))]
            start = BLOCK_HEADER + data.size
            self._blocks[key] = np.concatenate(
                [[m, self.droll[0], self.droll[1] - self.droll[0], start, start + prof[0].size,
                  float(LAWS.index(law))],
                 data.ravel(), *prof])
        return self._blocks[key]


def roll_table(geometry, table, *, roll_range=ROLL_RANGE, n_roll=ROLL_POINTS, window=WINDOW):
    """The roll table of ``geometry`` (a ``WheelsetGeometry``) on the lateral grid of its
    contact table ``table`` (``geometry.contact_table``) for roll offsets in ±``roll_range``
    [rad] on ``n_roll`` uniform points (module docstring)."""
    if not (np.isfinite(roll_range) and roll_range > 0):
        raise ValueError(f"`roll_range` must be a positive angle [rad], got {roll_range!r}.")
    if n_roll < 3 or n_roll % 2 == 0:
        raise ValueError(f"`n_roll` must be odd and at least 3 (Δφ = 0 on the grid), got "
                         f"{n_roll!r}.")
    y = np.asarray(table.y, float)
    roll0 = np.asarray(table.roll, float)
    droll = np.linspace(-roll_range, roll_range, n_roll)
    points, profiles = {}, {}
    for s, side in ((1, "left"), (-1, "right")):
        sd = geometry._sides[s]
        pts = np.full((y.size, n_roll, 2, 7), np.nan)
        for i, yi in enumerate(y):
            for j, dphi in enumerate(droll):
                roll = float(roll0[i] + dphi)
                g1 = sd.minimum(float(yi), roll)[1]
                found = sd.contacts(float(yi), -g1, roll, 0.0, window)
                # the tread (field side of the wheel, larger wheel coordinate) first
                for k, c in enumerate(sorted(found, key=lambda c: -c.y_wheel)):
                    pts[i, j, k] = (c.gap + g1, c.radius, c.delta, c.y_track - yi,
                                    c.curvature_wheel, c.curvature_rail, c.y_wheel)
        points[side] = pts
        profiles[side] = tuple(np.asarray(a, float) for a in (sd.tw, sd.cw, sd.tr, sd.cr, sd.p))
    return RollTable(y=y, droll=droll, roll0=roll0, points=points, profiles=profiles)


@njit(cache=True)
def roll_columns(p, o, n, y0, dy, y, dphi, slot, out):
    """The N_SLOT columns of ``slot`` (0/1 first point left/right, 2/3 second) at (y [m], Δφ
    [rad]) from the roll block at p[o] on the lateral grid (n, y0, dy) into ``out``: monotone
    cubic in y, then in Δφ (clamped to the grid)."""
    m = int(p[o])
    i, f = grid_index((y - y0) / dy, n)
    j, g = grid_index((dphi - p[o + 1]) / p[o + 2], m)
    stride = m * N_ROLL_POINT
    lo = max(j - 1, 0)
    hi = min(j + 2, m - 1)
    v = np.zeros(4)
    for k in range(N_SLOT):
        col = o + BLOCK_HEADER + slot * N_SLOT + k
        for jj in range(lo, hi + 1):
            v[jj - j + 1] = monotone_strided(p, col + jj * N_ROLL_POINT, stride, i, f, n)
        out[k] = monotone4(v[0], v[1], v[2], v[3], g, j > 0, j + 2 < m)
    return out


@njit(cache=True)
def _profiles(p, o, side):
    """(wheel knots, coefficients, side parameters, rail knots, coefficients) of wheel
    ``side`` (0 left, 1 right) in the roll block at p[o] (views)."""
    b = o + int(p[o + 3 + side])
    n_tw, n_cw, n_tr, n_cr = int(p[b]), int(p[b + 1]), int(p[b + 2]), int(p[b + 3])
    k = b + 10
    tw = p[k:k + n_tw]
    cw = p[k + n_tw:k + n_tw + n_cw]
    k += n_tw + n_cw
    return tw, cw, p[b + 4:b + 10], p[k:k + n_tr], p[k + n_tr:k + n_tr + n_cr]


@njit(cache=True)
def smallest_gap(p, o, side, lo, hi, y, roll):
    """The smallest vertical gap [m] at z = 0 of wheel ``side`` (0 left, 1 right) at lateral
    displacement y [m] and roll [rad] over the wheel coordinates [lo, hi] [m]: SCAN_POINTS
    equally spaced points, the two lowest of those below their neighbours (or at an end)
    refined by Brent's search between the neighbours (wheelrail/gap_kernels.py), the lower
    taken. So it is the interval's global minimum, a continuous function of the pose and of
    lo, hi, where at most two local minima lie in the interval, and where more differ by more
    than the scan's resolution (the second is refined only where it can be the lower,
    ``GAP_CURVATURE``); inf where the wheel is off its rail there."""
    tw, cw, ps, tr, cr = _profiles(p, o, side)
    du = (hi - lo) / (SCAN_POINTS - 1)
    g = np.empty(SCAN_POINTS)
    for k in range(SCAN_POINTS):
        g[k] = gap_at(lo + k * du, tw, cw, ps, tr, cr, y, 0.0, roll)
    best, second = -1, -1
    for k in range(SCAN_POINTS):
        if (k > 0 and g[k] > g[k - 1]) or (k < SCAN_POINTS - 1 and g[k] >= g[k + 1]):
            continue
        if best < 0 or g[k] < g[best]:
            best, second = k, best
        elif second < 0 or g[k] < g[second]:
            second = k
    if best < 0 or not g[best] < np.inf or du <= 0.0:
        return np.min(g)
    smallest = g[best]
    # a local minimum lies within du of its sample and at most GAP_CURVATURE du² / 2 below it
    if second >= 0 and g[second] - 0.5 * GAP_CURVATURE * du * du > smallest:
        second = -1
    for k in (best, second):
        if k == 0 or k == SCAN_POINTS - 1:   # at an end: the end itself where the gap rises
            inward = 2.0 * SEARCH_XATOL if k == 0 else -2.0 * SEARCH_XATOL
            if gap_at(lo + k * du + inward, tw, cw, ps, tr, cr, y, 0.0, roll) >= g[k]:
                continue
        if k >= 0:
            a = lo + max(k - 1, 0) * du
            b = lo + min(k + 1, SCAN_POINTS - 1) * du
            smallest = min(smallest, bounded_minimum(a, b, SEARCH_XATOL, tw, cw, ps, tr, cr,
                                                     y, 0.0, roll)[1])
    return smallest


@njit(cache=True)
def _brent_gap(p, o, side, lo, hi, y, roll):
    """The gap [m] at the local minimum that Brent's search finds in [lo, hi] [m] (inf off
    the rail)."""
    tw, cw, ps, tr, cr = _profiles(p, o, side)
    return bounded_minimum(lo, hi, SEARCH_XATOL, tw, cw, ps, tr, cr, y, 0.0, roll)[1]


@njit(cache=True)
def wheel_points(p, o, n, y0, dy, side, y, dphi, roll, first, second):
    """The two slots of wheel ``side`` at lateral displacement y [m], roll offset Δφ and roll
    [rad]: their N_SLOT columns into ``first`` and ``second`` (``roll_columns``), each gap
    replaced by an exact one near its interpolated point. Returns the gap hs [m] that
    ``effective_depths`` shares between the two.

    * "multi-hertz": the local minimum found by Brent's search within ± SEARCH_HALF_WIDTH of
      each point, split halfway between them where the second is present (so the slots do not
      find the same minimum); hs = inf (each point its full depth). A second point that is
      absent at the neighbouring grid points leaves with its load: the force jumps there.
    * "continuous": the smallest gap on either side of the midpoint between the two points,
      out to SEARCH_HALF_WIDTH beyond each (``smallest_gap``; a slot without a point holds the
      first's, so the two searches cover ± SEARCH_HALF_WIDTH about it); hs is the gap at the
      midpoint (inf where a search is off the rail)."""
    roll_columns(p, o, n, y0, dy, y, dphi, side, first)
    roll_columns(p, o, n, y0, dy, y, dphi, side + 2, second)
    u0, u1 = first[WHEEL_U], second[WHEEL_U]   # the tread-side point: the larger coordinate
    mid = 0.5 * (u0 + u1)
    if p[o + 5] == LAW_MULTI_HERTZ:
        lo, hi = u0 - SEARCH_HALF_WIDTH, u0 + SEARCH_HALF_WIDTH
        if second[GAP] - first[GAP] < 0.5 * NO_SECOND_CONTACT:   # present
            lo = max(lo, mid)
            g = _brent_gap(p, o, side, u1 - SEARCH_HALF_WIDTH,
                           min(u1 + SEARCH_HALF_WIDTH, mid), y, roll)
            if g < np.inf:
                second[GAP] = g
        g = _brent_gap(p, o, side, lo, hi, y, roll)
        if g < np.inf:
            first[GAP] = g
        return np.inf
    g0 = smallest_gap(p, o, side, mid, max(u0, mid) + SEARCH_HALF_WIDTH, y, roll)
    g1 = smallest_gap(p, o, side, min(u1, mid) - SEARCH_HALF_WIDTH, mid, y, roll)
    if g0 < np.inf:
        first[GAP] = g0
    if g1 < np.inf:
        second[GAP] = g1
    if not (g0 < np.inf and g1 < np.inf):
        return np.inf
    tw, cw, ps, tr, cr = _profiles(p, o, side)
    return gap_at(mid, tw, cw, ps, tr, cr, y, 0.0, roll)


@njit(cache=True)
def effective_depths(h0, h1, hs):
    """Vertical depths (d0, d1) [m] of a wheel's two contacts from the smallest gaps h0, h1
    [m] on either side of the midpoint between them and hs [m], the gap at that midpoint
    (``wheel_points``; h_i ≤ hs). Apart (hs ≥ 0) each is its gap's depth, −h. Where the
    interpenetration reaches the midpoint (hs < 0) its depth −hs is shared by the two sides'
    prominences a_i = hs − h_i: d_i = −h_i + hs w_i with w_i = a_j² / (a_i² + a_j²). A point
    that merges into the other (its smallest gap at the midpoint, a_i → 0) then has
    d_i → a_i → 0 and leaves the other its full depth, so its force goes to zero with it
    instead of vanishing under load (multi-Hertz contact is discontinuous there otherwise),
    and a shallow point in a deep connected region takes depth from the other only as the
    square of its prominence. Every input is a continuous function of the pose, so are the
    depths. An fmbs regularization, exact where the contacts are apart;
    tests/wheelrail/test_roll_table.py checks the continuity."""
    if not hs < 0.0:
        return -h0, -h1
    a0, a1 = max(hs - h0, 0.0), max(hs - h1, 0.0)
    # one minimum at the midpoint (both prominences within the searches' resolution, where
    # they are rounding): the first slot's
    w0 = a1 * a1 / (a0 * a0 + a1 * a1) if a0 + a1 > PROMINENCE_RESOLUTION else 0.0
    return -h0 + hs * w0, -h1 + hs * (1.0 - w0)


def roll_offset_range(p, o):
    """(smallest, largest) roll offset Δφ [rad] of the roll block at p[o]."""
    m = int(p[o])
    return p[o + 1], p[o + 1] + p[o + 2] * (m - 1)
