"""The wheel–rail contact force element of a wheelset, as a compiled fmbs user force.

The element acts between a track marker i (x along the track, y to the left, z up, origin at
the nominal wheelset centre) and a marker j at the wheelset centre on the wheelset body, a
rotor with ``spin_axis="y"`` (DESIGN.md decision 3: the spin is cyclic, the markers are fixed
in the carrier frame, and the user-force hook passes the spin separately, fmbs/forces/user.py).

Per wheel (left s = +1, right s = −1) and lateral displacement y of the wheelset relative to
the track, a precomputed contact table (wheelrail/geometry.py) gives the rolling radius r, the
contact angle δ, the lateral position e of the contact point relative to the wheelset centre,
the Hertz curvature sums A (rolling direction) and B, Kalker's coefficients C11, C22, C23 for
the ellipse's a/b, and, for both wheels, the vertical position z0 and roll φ0 of the wheelset
in two-point contact. Then

- normal contact (elastic, one-sided, Dietz et al. §4 / GEARBODIES D4.2 §5.2): the penetration
  along the normal, to first order in the offset from the two-point contact pose (z0, φ0),
  δn = (z0 − z) cos δ + (φ0 − φ)(e cos δ − s r sin δ) (the roll moves the contact point
  ρ = (0, e, −r) by e_x × ρ), N = K δn^{3/2} + c δ̇n if δn > 0 and N ≥ 0, else no contact
  (wheel lift); K is Hertz's stiffness of the contact ellipse (wheelrail/hertz.py, exact
  elliptic-integral solution). Or, with ``normal="constraint"``, a rigid contact: N is the
  multiplier of a unilateral fmbs constraint on the same gap (``wheel_gap``,
  ``add_rigid_contact``);
- creepages from the kinematics: the velocity of the wheel material at the contact point ρ
  (which leads the axle by s r tan δ tan ψ at a yaw ψ relative to the track,
  wheelrail/geometry.py), v + Ω × ρ with Ω the carrier angular velocity plus the spin, in
  the contact frame (rail
  longitudinal e1, lateral tangent t, normal n), divided by the forward speed V:
  ν_x = v·e1 / V, ν_y = v·t / V, spin φ = Ω·n / V (Kalker 1990, §1.4);
- creep forces by FASTSIM (wheelrail/fastsim.py, elliptic traction bound, default 10 × 20
  cells as in GEARBODIES D4.2 §5.2) or Kalker's linear theory limited to μN;
- the forces N n + F_x e1 + F_y t act at the contact point; their wrench about the wheelset
  centre is returned in track axes;
- rail irregularities (optional, wheelrail/irregularities.py) shift each rail vertically and
  laterally as functions of the wheelset's track coordinate: each wheel's table entry is taken
  at its displacement relative to its rail, the penetration adds the rail height, and the
  rail's slopes y′, z′ enter the creepages and the penetration rate (V z′);
- a roll table (optional, ``pack(..., roll_table=...)``, wheelrail/roll_table.py): each
  wheel's contact points and their vertical gaps from the contact search off the two-point
  pose, on a grid of the wheel's lateral displacement relative to its rail and the roll
  offset Δφ = φ − φ0(y); the gap of each point is refined in the run by Brent's search near
  its interpolated place, so the penetration δn = −(z − z_rail + G(y, φ)) cos δ is exact in
  height and roll, and the damping acts on the normal approach −(v_P · n). Without it, the
  first-order distance above holds only near the two-point pose
  (wheelrail/contact_validity.py);
- a moving track marker (optional, ``pack(..., track_frame=...)``, wheelrail/track_frame.py):
  on curved and canted track marker i rides on a frame that follows the centre line at speed
  V; the creepages then use the wheel velocity relative to the rails at rest in the world
  (the frame's velocity and angular velocity V w_T added to the relative ones), and the
  wheelset's track coordinate is s0 + V t + x[0].

The parameter vector packs a header and the table (``pack``), or several tables of
cross-sections along the track, interpolated linearly in the track coordinate
(``pack_sections``: worn profiles, switches); ``evaluate`` also fills per-wheel outputs
(normal and creep forces, creepages, contact position and angle, Y/Q), which
wheelrail/contact_channels.py records as output channels of a run (``add_contact``).
"""

import numpy as np
from numba import njit

from fmbs.rotations import quaternion_from_rotation_vector, rotation_matrix

from .fastsim import BOUND_ELLIPTIC, fastsim_jit, flexibilities_jit
from .friction import friction_coefficient_jit
from .irregularities import RAIL_CHANNELS, IrregularityProfile, spline_basis
from .kalker import kalker_linear_jit
from .roll_table import GAP, N_SLOT, effective_depths, wheel_points
from .table_columns import N_INPUT, N_WHEEL, NO_SECOND_CONTACT, point_columns, with_hertz
from .table_interpolation import grid_index, monotone_strided

__all__ = ["HEADER", "N_OUT", "N_WHEEL", "evaluate", "evaluate_at", "pack", "wheelset_contact"]

HEADER = 22            # header length of the parameter vector
N_SECOND = N_WHEEL + 1     # the same for a second contact of a wheel, plus its gap
N_POINT = 2 * N_WHEEL + 2 + 2 * N_SECOND   # both wheels, z0, φ0, both second contacts
N_OUT = 15             # per-wheel outputs of ``evaluate`` (see OUTPUT_NAMES)
OUTPUT_NAMES = ("N", "Fx", "Fy", "nu_x", "nu_y", "phi", "delta", "r", "e", "penetration",
                "a", "b", "Y", "Q", "N_second")
CREEP_LINEAR = 0.0
CREEP_FASTSIM = 1.0
WHEELS = {"both": 0.0, "left": 1.0, "right": 2.0}  # header p[12]: which wheels the element has
NORMAL_MODES = {"elastic": 0.0, "constraint": 1.0}  # header p[15]: the normal contact law


def pack(table_y, wheel_left, wheel_right, z0, phi0, *, E, nu, mu, damping, creep="fastsim",
         v_min=0.1, grid=(10, 20), irregularities=None, second_left=None, second_right=None,
         track_frame=None, wheels="both", normal="elastic", roll_table=None,
         second_point="multi-hertz"):
    """The parameter vector of the element.

    ``table_y`` uniform lateral displacements [m]; ``wheel_left``/``wheel_right`` (n, 8) arrays
    (r, δ, e, A, B, C11, C22, C23) per grid point [m, rad, m, 1/m, 1/m, -, -, -]; ``z0``,
    ``phi0`` (n,) wheelset height [m] and roll [rad] in two-point contact; E [Pa], ν, the
    friction coefficient ``mu`` (a number, or a ``wheelrail.friction`` law: Polach's μ(w) at
    the slip velocity w = V |(ν_x, ν_y)|), normal ``damping`` [N s/m]; ``creep`` "linear" or
    "fastsim"; ``v_min`` [m/s] speed below which creepages are formed with v_min
    (standstill); ``grid`` FASTSIM cells (nx, ny);
    ``irregularities`` an optional ``wheelrail.irregularities.IrregularityProfile`` with the
    channels z_left, z_right, y_left, y_right [m] along the track coordinate x of the
    wheelset (clamped outside its range); ``second_left``/``second_right`` (n, 9) optional
    second contacts of each wheel (tread and flange at once): the 8 columns of a wheel plus
    the vertical gap [m] at the two-point-contact position (``NO_SECOND_CONTACT`` where
    absent); ``track_frame`` an optional ``wheelrail.track_frame.FrameMotion`` when marker i
    moves along the track (``wheelrail.track_frame.add_track_frame``): the creepages then use
    the wheel velocity relative to the rails at rest in the world, and the track coordinate of
    the wheelset (irregularities) is s0 + V t + x[0]; ``wheels`` "left" or "right" makes an
    element of one wheel only, for a separate rail body under each wheel (flexible track:
    marker i on the rail body, whose displacement then shifts that rail like an
    irregularity); ``normal`` "elastic" (Hertz 3/2 law with damping) or "constraint" (rigid
    contact: the normal force is the multiplier of a unilateral ``wheel_gap`` constraint,
    one wheel per element; ``add_rigid_contact``); ``roll_table`` an optional
    ``wheelrail.roll_table.RollTable`` on the grid ``table_y``: the elastic contact then takes
    each wheel's contact points, their gap exact in height and roll, from it
    (wheelrail/roll_table.py) instead of the first-order distance from the two-point pose;
    ``second_point`` the law of a wheel's second point with a roll table ("multi-hertz":
    each point its full depth, as the lateral table; "continuous": the depth shared where the
    two interpenetrations connect, so that a vanishing point takes its force with it,
    ``roll_table.effective_depths``).
    """
    if wheels not in WHEELS:
        raise ValueError(f"`wheels` must be one of {tuple(WHEELS)}, got {wheels!r}.")
    if normal not in NORMAL_MODES:
        raise ValueError(f"`normal` must be one of {tuple(NORMAL_MODES)}, got {normal!r}.")
    if normal == "constraint" and wheels == "both":
        raise ValueError("a constraint contact has one wheel per element: pass wheels='left' "
                         "or 'right' (add_rigid_contact builds both).")
    y = np.asarray(table_y, float)
    n = y.size
    if n < 2 or not np.allclose(np.diff(y), y[1] - y[0], rtol=1e-9, atol=0):
        raise ValueError("`table_y` must be at least 2 uniformly spaced values.")
    L = np.asarray(wheel_left, float)
    R = np.asarray(wheel_right, float)
    if L.shape != (n, N_INPUT) or R.shape != (n, N_INPUT):
        raise ValueError(f"wheel tables must have shape ({n}, {N_INPUT}).")
    mu0, mu_A, mu_B = _friction_params(mu)
    for name, v in (("E", E), ("nu", nu), ("mu", mu0), ("damping", damping),
                    ("v_min", v_min)):
        if not np.isfinite(v) or v < 0 or (name in ("E", "v_min") and v <= 0):
            raise ValueError(f"`{name}` must be finite and positive, got {v!r}.")
    if creep not in ("linear", "fastsim"):
        raise ValueError(f"`creep` must be 'linear' or 'fastsim', got {creep!r}.")
    for name, arr in (("wheel_left", L), ("wheel_right", R), ("z0", z0), ("phi0", phi0)):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"`{name}` has non-finite entries (missing contact in the table?).")
    G = E / (2 * (1 + nu))
    E_star = E / (2 * (1 - nu**2))  # two bodies of the same material (Johnson 1985, §4.2)
    h = np.zeros(HEADER)
    h[:13] = (n, y[0], y[1] - y[0], E_star, G, nu, mu0, damping, v_min,
              CREEP_FASTSIM if creep == "fastsim" else CREEP_LINEAR, grid[0], grid[1],
              WHEELS[wheels])
    h[15] = NORMAL_MODES[normal]
    h[16:18] = mu_A, mu_B
    seconds = []
    for name, sec, first in (("second_left", second_left, L), ("second_right", second_right, R)):
        if sec is None:
            sec = np.column_stack([first, np.full(n, NO_SECOND_CONTACT)])
        sec = np.asarray(sec, float)
        if sec.shape != (n, N_INPUT + 1) or not np.all(np.isfinite(sec)):
            raise ValueError(f"`{name}` must be a finite ({n}, {N_INPUT + 1}) array.")
        seconds.append(np.column_stack([with_hertz(sec[:, :N_INPUT], E_star), sec[:, -1]]))
    table = np.column_stack([with_hertz(L, E_star), with_hertz(R, E_star),
                             np.asarray(z0, float), np.asarray(phi0, float), *seconds])
    parts = [h, table.ravel()]
    if irregularities is not None:
        irr = irregularities
        if not isinstance(irr, IrregularityProfile):
            raise TypeError(f"`irregularities` must be a wheelrail.irregularities."
                            f"IrregularityProfile, got {type(irr).__name__}.")
        missing = [c for c in RAIL_CHANNELS if c not in irr.channels]
        if missing:
            raise ValueError(f"`irregularities` lacks the rail channels {missing} (it has "
                             f"{list(irr.channels)}; see irregularities.rail_irregularities).")
        order = [irr.channels.index(c) for c in RAIL_CHANNELS]
        # IrregularityProfile has checked that its samples are finite
        c = np.asarray(irr.coefficients, float)[:, order]
        h[13] = HEADER + table.size
        parts.append(np.concatenate([[irr.values.shape[0], irr.s0, irr.ds], c.ravel()]))
    if track_frame is not None:
        block = _frame_block(track_frame)
        h[14] = sum(part.size for part in parts)
        parts.append(block)
    if roll_table is None and second_point != "multi-hertz":
        raise ValueError(f"`second_point` = {second_point!r} needs a `roll_table` (the lateral "
                         f"table's second point is multi-Hertz).")
    if roll_table is not None:
        if normal != "elastic":
            raise ValueError("`roll_table` is for the elastic contact; the rigid contact's gap "
                             "is the first-order one of the lateral table.")
        if roll_table.y.shape != y.shape or not np.allclose(roll_table.y, y, rtol=0,
                                                             atol=1e-12):
            raise ValueError("`roll_table` is on another lateral grid than `table_y` (build it "
                             "from the same contact table).")
        h[21] = sum(part.size for part in parts)
        parts.append(roll_table.block(E, nu, second_point))
    return np.concatenate(parts)


def _frame_block(fm):
    """The track-frame block: V, s0, height, n, s_start, ds, then (kappa, phi, phi') per grid
    point (see ``_frame_motion``)."""
    try:
        V, s0, height = float(fm.V), float(fm.s0), float(fm.height)
        s = np.asarray(fm.s, float)
        cols = np.column_stack([np.asarray(fm.kappa, float), np.asarray(fm.phi, float),
                                np.asarray(fm.dphi, float)])
    except AttributeError as exc:
        raise TypeError("`track_frame` must be a wheelrail.track_frame.FrameMotion "
                        f"(V, s0, height, s, kappa, phi, dphi): {exc}") from None
    n = s.size
    if n < 2 or not np.allclose(np.diff(s), s[1] - s[0], rtol=1e-9, atol=0) or s[1] <= s[0]:
        raise ValueError("`track_frame.s` must be at least 2 increasing, uniform values.")
    if cols.shape != (n, 3):
        raise ValueError(f"`track_frame` kappa, phi, dphi must each have {n} values.")
    if not (np.all(np.isfinite(cols)) and np.isfinite(V + s0 + height)):
        raise ValueError("`track_frame` has non-finite values.")
    return np.concatenate([[V, s0, height, n, s[0], s[1] - s[0]], cols.ravel()])


@njit(cache=True)
def _frame_motion(p, t, out):
    """Motion of marker i on a track frame at time t: out[0:3] the velocity of marker i (world
    frame, in its own axes), out[3:6] its angular velocity (in its axes), out[6] the track
    coordinate s0 + V t of the frame. Returns False (out untouched) without a frame block.

    The frame runs at speed V along the centre line; marker i sits ``height`` above it along
    the canted normal, so its velocity is V x_T + ω × (0, 0, height) with ω = V w_T(s) and
    w_T = (phi', kappa sin(phi), kappa cos(phi)) (wheelrail/track.py); kappa, phi and phi'
    are interpolated linearly in s on the block's grid (clamped).
    """
    o = int(p[14])
    if o == 0:
        return False
    V, s0, height = p[o], p[o + 1], p[o + 2]
    n = int(p[o + 3])
    s = s0 + V * t
    u = (s - p[o + 4]) / p[o + 5]
    i, f = grid_index(u, n)
    base = o + 6 + 3 * i
    kap = (1.0 - f) * p[base] + f * p[base + 3]
    phi = (1.0 - f) * p[base + 1] + f * p[base + 4]
    dphi = (1.0 - f) * p[base + 2] + f * p[base + 5]
    wx, wy, wz = V * dphi, V * kap * np.sin(phi), V * kap * np.cos(phi)
    out[0] = V + wy * height
    out[1] = -wx * height
    out[2] = 0.0
    out[3] = wx
    out[4] = wy
    out[5] = wz
    out[6] = s
    return True


def _friction_params(mu):
    """(μ0, A, B) of Polach's law (wheelrail/friction.py) from a number (constant μ) or a
    ``ConstantFriction``/``ExponentialFriction``."""
    if hasattr(mu, "params"):
        return tuple(float(v) for v in mu.params())
    if isinstance(mu, (int, float, np.floating, np.integer)):
        return float(mu), 1.0, 0.0
    raise TypeError(f"`mu` must be a number or a wheelrail.friction law, got "
                    f"{type(mu).__name__}.")


@njit(cache=True)
def _rail_offsets(p, s, out):
    """Rail irregularities at track coordinate s: out[0:4] = z_left, z_right, y_left, y_right
    [m], out[4:8] their derivatives d/ds (zero without a profile). Natural cubic spline
    through the samples, as a uniform cubic B-spline on the coefficients of
    `wheelrail.irregularities.spline_coefficients` (clamped beyond the ends): the rail, its
    slope and its curvature are continuous, so a rigid contact that follows the rail sees no
    jumps of velocity or of normal force at the sample points. With the C¹ Catmull–Rom
    interpolant used before, the normal force jumped at every sample: the flexible-track
    demo took 4847 steps (1027 error-test failures) for 1 s, now 2917 (414), 2x faster."""
    for k in range(8):
        out[k] = 0.0
    o = int(p[13])
    if o == 0:
        return
    n = int(p[o])
    s0, ds = p[o + 1], p[o + 2]
    u = (s - s0) / ds
    i, f = grid_index(u, n)
    base = o + 3 + 4 * i  # row of c_(i-1)
    b0, b1, b2, b3, d0, d1, d2, d3 = spline_basis(f)
    for k in range(4):
        c0, c1 = p[base + k], p[base + 4 + k]
        c2, c3 = p[base + 8 + k], p[base + 12 + k]
        out[k] = b0 * c0 + b1 * c1 + b2 * c2 + b3 * c3
        out[4 + k] = (d0 * c0 + d1 * c1 + d2 * c2 + d3 * c3) / ds


@njit(cache=True)
def _input_offsets(p, V, out):
    """Rail irregularities from the element's inputs when header p[20] > 0 (``with_inputs``):
    (u, u̇, ü) of z_left, z_right, y_left, y_right from p[p[20]] on, as fmbs appends a user
    force's inputs to its parameters; out[0:4] = u [m], out[4:8] = d/ds = u̇ / V [-]."""
    o = int(p[20])
    if o == 0:
        return
    for k in range(4):
        out[k] = p[o + 3 * k]
        out[4 + k] = p[o + 3 * k + 1] / V


def with_inputs(params):
    """The parameters ``params`` of an element that reads its rail irregularities (z_left,
    z_right, y_left, y_right [m]) from four inputs of the model (fmbs ``Model.add_input``)
    instead of a profile: the inputs of a linearization (their rates give the rails'
    velocities) and of a time simulation on given rails."""
    p = np.array(params, dtype=float)
    if p[13] != 0.0:
        raise ValueError("contact: the element already has an irregularity profile; give its "
                         "rails either as a profile or as inputs, not both.")
    p[20] = p.size
    return p


@njit(cache=True)
def _lookup(p, y, k_col, sec):
    """Table column k_col at y: linear in y (clamped to the table range) and, between two
    track sections ``sec = (base0, base1, f)`` (``_section``), linear in s."""
    n = int(p[0])
    u = (y - p[1]) / p[2]
    i, f = grid_index(u, n)
    b0, b1, fs = sec
    base = b0 + i * N_POINT + k_col
    v = (1.0 - f) * p[base] + f * p[base + N_POINT]
    if fs > 0.0:
        base = b1 + i * N_POINT + k_col
        v = (1.0 - fs) * v + fs * ((1.0 - f) * p[base] + f * p[base + N_POINT])
    return v


@njit(cache=True)
def _lookup_c1(p, y, k_col, sec):
    """Table column k_col at y by cubic Hermite interpolation with central-difference slopes
    (Catmull–Rom; one-sided at the table ends): continuous with its first derivative, for
    the rigid contact's gap, whose gradient is the constraint normal (a linear interpolant
    would make it jump at every grid point)."""
    n = int(p[0])
    u = (y - p[1]) / p[2]
    i, f = grid_index(u, n)
    b0, b1, fs = sec
    v = _hermite(p, b0, i, f, n, k_col)
    if fs > 0.0:
        v = (1.0 - fs) * v + fs * _hermite(p, b1, i, f, n, k_col)
    return v


@njit(cache=True)
def _lookup_monotone(p, y, k_col, sec):
    """Table column k_col at y by monotone cubic Hermite interpolation (Fritsch & Butland
    1984: node slopes the harmonic mean of the adjacent secants, zero at a local extremum;
    one-sided at the table ends): C¹ like ``_lookup_c1``, but within the range of each
    cell's end values, so a jump of the contact point between grid points (tread to flange,
    the second contact's columns where it is absent) is a steep ramp over one cell without
    overshoot. The elastic contact uses it: a linear interpolant makes the forces' slopes
    jump at every grid point, which fails BDF error tests (benchmarks/wheelrail_speed.py)."""
    n = int(p[0])
    u = (y - p[1]) / p[2]
    i, f = grid_index(u, n)
    b0, b1, fs = sec
    v = _monotone(p, b0, i, f, n, k_col)
    if fs > 0.0:
        v = (1.0 - fs) * v + fs * _monotone(p, b1, i, f, n, k_col)
    return v


@njit(cache=True)
def _monotone(p, base, i, f, n, k_col):
    return monotone_strided(p, base + k_col, N_POINT, i, f, n)


@njit(cache=True)
def _look(p, y, k_col, sec, rigid):
    """``_lookup_c1`` for the rigid contact (its gap's gradient is the constraint normal),
    else ``_lookup_monotone``."""
    if rigid:
        return _lookup_c1(p, y, k_col, sec)
    return _lookup_monotone(p, y, k_col, sec)


@njit(cache=True)
def _hermite(p, base, i, f, n, k_col):
    y0 = p[base + i * N_POINT + k_col]
    y1 = p[base + (i + 1) * N_POINT + k_col]
    ym = p[base + (i - 1) * N_POINT + k_col] if i > 0 else 2.0 * y0 - y1
    y2 = p[base + (i + 2) * N_POINT + k_col] if i + 2 < n else 2.0 * y1 - y0
    m0 = 0.5 * (y1 - ym)
    m1 = 0.5 * (y2 - y0)
    f2 = f * f
    f3 = f2 * f
    return ((2.0 * f3 - 3.0 * f2 + 1.0) * y0 + (f3 - 2.0 * f2 + f) * m0
            + (-2.0 * f3 + 3.0 * f2) * y1 + (f3 - f2) * m1)


@njit(cache=True)
def _section(p, s):
    """(base0, base1, f) of the track sections around the track coordinate s [m]: the
    tables of the sections before and after s and the fraction between them (clamped at the
    first and last section; a single table without sections: (HEADER, HEADER, 0))."""
    n_sec = int(p[18])
    if n_sec <= 1:
        return HEADER, HEADER, 0.0
    o = int(p[19])
    size = int(p[0]) * N_POINT
    if s <= p[o]:
        return HEADER, HEADER, 0.0
    for k in range(n_sec - 1):
        if s < p[o + k + 1]:
            f = (s - p[o + k]) / (p[o + k + 1] - p[o + k])
            return HEADER + k * size, HEADER + (k + 1) * size, f
    last = HEADER + (n_sec - 1) * size
    return last, last, 0.0


def pack_sections(params, s):
    """One parameter vector for profiles that vary along the track: ``params`` element
    vectors (``pack``/``pack_table``, same lateral grid and settings) of the cross-sections
    at the increasing track coordinates ``s`` [m]; between two sections every table entry is
    interpolated linearly in s (worn profiles, a switch's changing rail), outside they hold
    the end sections. The first vector's irregularities and track frame are kept."""
    params = [np.asarray(p, float) for p in params]
    s = np.asarray(s, float)
    if len(params) < 2 or s.shape != (len(params),) or np.any(np.diff(s) <= 0):
        raise ValueError("`pack_sections` needs two or more parameter vectors and as many "
                         "strictly increasing track coordinates `s`.")
    first = params[0]
    n = int(first[0])
    size = n * N_POINT
    for k, p in enumerate(params):
        if p[21] > 0:
            raise ValueError(f"params[{k}] has a roll table: profiles that vary along the "
                             f"track take the lateral tables only.")
    for k, p in enumerate(params[1:], 1):
        if int(p[18]) > 1:
            raise ValueError(f"params[{k}] already has sections.")
        if p[0] != first[0] or p[1] != first[1] or p[2] != first[2] or np.any(
                p[3:13] != first[3:13]) or np.any(p[15:18] != first[15:18]):
            raise ValueError(f"params[{k}] differs from params[0] in its lateral grid or its "
                             f"settings (material, friction, creep law, wheels); sections "
                             f"may differ in their tables only.")
    tables = [p[HEADER:HEADER + size] for p in params]
    rest = first[HEADER + size:]
    h = first[:HEADER].copy()
    extra = (len(params) - 1) * size
    for k in (13, 14):
        if h[k] > 0:
            h[k] += extra
    h[18] = len(params)
    h[19] = HEADER + len(params) * size + rest.size
    return np.concatenate([h, *tables, rest, s])


@njit(cache=True)
def _creep_linear(a, b, G, C11, C22, C23, nux, nuy, phi, N, mu):
    """Kalker's linear theory (wheelrail/kalker.py), scaled down to |F| ≤ μN."""
    Fx, Fy = kalker_linear_jit(a, b, G, C11, C22, C23, nux, nuy, phi)
    F = np.sqrt(Fx * Fx + Fy * Fy)
    lim = mu * N
    if F > lim and F > 0.0:
        Fx *= lim / F
        Fy *= lim / F
    return Fx, Fy


@njit(cache=True)
def wheelset_velocities(p, t, x, xd):
    """(velocity [m/s] and angular velocity [rad/s] of the wheelset centre, track coordinate s
    [m]) from its coordinates x, xd relative to the track marker: with a moving track frame
    (``_frame_motion``) the frame's velocity, its angular velocity × x and its s are added;
    Ω holds the spin rate xd[6:9]."""
    frame = np.empty(7)
    if _frame_motion(p, t, frame):
        vW = xd[0:3] + frame[0:3] + _cross(frame[3:6], x[0:3])
        Om = xd[3:6] + frame[3:6] + xd[6:9]
        return vW, Om, frame[6] + x[0]
    return xd[0:3].copy(), xd[3:6] + xd[6:9], x[0]


@njit(cache=True)
def _cross(a, b):
    """a × b of 3-vectors, a new array (numba's np.cross, whose general form costs 4 s of
    compilation; the same operations, so the same rounding)."""
    c = np.empty(3)
    c[0] = a[1] * b[2] - a[2] * b[1]
    c[1] = a[2] * b[0] - a[0] * b[2]
    c[2] = a[0] * b[1] - a[1] * b[0]
    return c


@njit(cache=True)
def evaluate(x, xd, p, w, out):
    """Wrench w (6, track axes, about the wheelset centre) of both wheels; ``out`` (2, N_OUT)
    per-wheel outputs (OUTPUT_NAMES). x, xd: relative coordinates of the wheelset marker in the
    track marker (fmbs/forces/user.py). With a track-frame block, this is ``evaluate_at``
    at t = 0."""
    # N_rigid given as a float, as `wheelset_contact` gives it: one compiled signature of
    # evaluate_at (an omitted argument is another type, and evaluate_at compiles for ~25 s)
    evaluate_at(0.0, x, xd, p, w, out, 0.0)


@njit(cache=True)
def evaluate_at(t, x, xd, p, w, out, N_rigid=0.0):
    """``evaluate`` at time t [s]. t matters only with a track-frame block (``pack``'s
    ``track_frame``): marker i then moves with the track, and the wheel velocities relative
    to the rails are v = xd[0:3] + v_i + ω_i × x[0:3], Ω = xd[3:6] + ω_i + xd[6:9] (v_i, ω_i of
    marker i from ``_frame_motion``); the forward speed V = v[0] normalises the creepages and
    the wheelset's track coordinate is s0 + V_frame t + x[0]. With ``normal="constraint"``
    the normal force of the (first) contact is ``N_rigid`` [N] (the constraint's −λ; it
    applies N n itself, so only the creep forces are returned) and there is no second
    contact."""
    rigid = p[15] == 1.0
    G, mu0, damping, v_min = p[4], p[6], p[7], p[8]
    mu_A, mu_B = p[16], p[17]
    fastsim_on = p[9] == CREEP_FASTSIM
    nx, ny = int(p[10]), int(p[11])
    dummy_map = np.zeros((1, 1), dtype=np.int8)
    y, z = x[1], x[2]
    R = rotation_matrix(quaternion_from_rotation_vector(x[3:6]))
    roll = x[3]
    vW, Om, s_track = wheelset_velocities(p, t, x, xd)
    V = vW[0]
    Vr = max(abs(V), v_min)
    rail = np.empty(8)
    _rail_offsets(p, s_track, rail)
    _input_offsets(p, Vr, rail)
    y_mean = y - 0.5 * (rail[2] + rail[3])
    sec = _section(p, s_track)
    z0 = _look(p, y_mean, 2 * N_WHEEL, sec, rigid)
    phi0 = _look(p, y_mean, 2 * N_WHEEL + 1, sec, rigid)
    for k in range(6):
        w[k] = 0.0
    out[:, :] = 0.0
    only = int(p[12])  # 0 both wheels, 1 left only, 2 right only
    roll_o = int(p[21])  # the roll table's block (0: none)
    n_y = int(p[0])
    slot0 = np.empty(N_SLOT)
    slot1 = np.empty(N_SLOT)
    cols = slot0
    depths = (0.0, 0.0)
    for side in range(2):
        if only != 0 and side != only - 1:
            continue
        s = 1.0 if side == 0 else -1.0
        z_rail, y_rail = rail[side], rail[2 + side]
        dz_rail, dy_rail = rail[4 + side], rail[6 + side]
        yr = y - y_rail  # the wheelset relative to this rail
        if roll_o > 0:   # the roll table: Δφ from this wheel's two-point roll
            dphi = roll - _look(p, yr, 2 * N_WHEEL + 1, sec, False)
            saddle = wheel_points(p, roll_o, n_y, p[1], p[2], side, yr, dphi, roll, slot0,
                                  slot1)
            # the gaps are exact in height: z − z_rail + G(y, φ) (roll_table.effective_depths)
            lift = z - z_rail
            depths = effective_depths(lift + slot0[GAP], lift + slot1[GAP], lift + saddle)
        for contact in range(1 if rigid else 2):
            if roll_o > 0:
                cols = slot0 if contact == 0 else slot1
                r, delta, e = cols[0], cols[1], cols[2]
                sd, cd = np.sin(delta), np.cos(delta)
                pen = depths[contact] * cd
            else:
                if contact == 0:
                    o = side * N_WHEEL
                    gap = 0.0
                else:
                    o = 2 * N_WHEEL + 2 + side * N_SECOND
                    gap = _lookup(p, yr, o + N_WHEEL, sec)
                    if gap >= 0.5 * NO_SECOND_CONTACT:
                        continue
                r = _look(p, yr, o, sec, rigid)
                delta = _look(p, yr, o + 1, sec, rigid)
                e = _look(p, yr, o + 2, sec, rigid)  # moves with the rail: relative to the centre
                sd, cd = np.sin(delta), np.cos(delta)
                # first-order distance along n from the two-point contact pose (``_gap``)
                pen = (z0 + z_rail - z - gap) * cd + (phi0 - roll) * (e * cd - s * r * sd)
            if pen <= 0.0 and contact == 1:
                continue
            # the contact point leads by s r tan δ tan ψ at a yaw ψ (wheelrail/geometry.py)
            rho = R @ np.array([s * r * np.tan(delta) * np.tan(x[5]), e, -r])
            n = np.array([0.0, -s * sd, cd])
            t = np.array([0.0, cd, s * sd])
            # wheel material relative to the rail surface, which runs along (1, y', z')
            vP = vW + _cross(Om, rho)
            vP[1] -= V * dy_rail
            vP[2] -= V * dz_rail
            if roll_o > 0:   # the approach along the normal (the rate of pen)
                pen_rate = -(vP @ n)
            else:
                pen_rate = (V * dz_rail - xd[2]) * cd - xd[3] * (e * cd - s * r * sd)
            nux = vP[0] / Vr
            nuy = (vP @ t) / Vr
            phi = (Om @ n) / Vr
            N = 0.0
            Fx = 0.0
            Fy = 0.0
            a = 0.0
            b = 0.0
            # Polach's μ(w) at the slip velocity w = V |(ν_x, ν_y)| (wheelrail/friction.py)
            mu = friction_coefficient_jit(mu0, mu_A, mu_B, Vr * np.sqrt(nux * nux + nuy * nuy))
            if rigid:
                pen = 0.0
            if pen > 0.0 or (rigid and N_rigid > 0.0):
                if roll_o > 0:
                    a1, b1, K = cols[N_INPUT], cols[N_INPUT + 1], cols[N_INPUT + 2]
                    C11, C22, C23 = cols[5], cols[6], cols[7]
                else:
                    a1 = _look(p, yr, o + N_INPUT, sec, rigid)   # the Hertz ellipse at N = 1
                    b1 = _look(p, yr, o + N_INPUT + 1, sec, rigid)
                    K = _look(p, yr, o + N_INPUT + 2, sec, rigid)
                    C11 = _look(p, yr, o + 5, sec, rigid)
                    C22 = _look(p, yr, o + 6, sec, rigid)
                    C23 = _look(p, yr, o + 7, sec, rigid)
                N = N_rigid if rigid else K * pen**1.5 + damping * pen_rate
                if N > 0.0:
                    scale = N ** (1.0 / 3.0)  # semi-axes grow as N^(1/3) (Johnson 1985, §4.2)
                    a, b = a1 * scale, b1 * scale
                    if fastsim_on:
                        L1, L2, L3 = flexibilities_jit(a, b, G, C11, C22, C23)
                        Fx, Fy = fastsim_jit(a, b, nux, nuy, phi, N, mu, L1, L2, L3, nx, ny,
                                             BOUND_ELLIPTIC, dummy_map, False)[:2]
                    else:
                        Fx, Fy = _creep_linear(a, b, G, C11, C22, C23, nux, nuy, phi, N, mu)
                else:
                    N = 0.0
            F = N * n + Fx * np.array([1.0, 0.0, 0.0]) + Fy * t
            F_applied = F - N * n if rigid else F  # a constraint applies its N n itself
            M = _cross(rho, F_applied)
            for k in range(3):
                w[k] += F_applied[k]
                w[3 + k] += M[k]
            # per-wheel outputs: forces add over the contacts; the kinematic quantities are
            # those of the contact carrying the larger normal force
            if contact == 0 or N > out[side, 0]:
                out[side, 3] = nux
                out[side, 4] = nuy
                out[side, 5] = phi
                out[side, 6] = delta
                out[side, 7] = r
                out[side, 8] = e
                out[side, 9] = pen
                out[side, 10] = a
                out[side, 11] = b
            if contact == 1:
                out[side, 14] = N
            out[side, 0] += N
            out[side, 1] += Fx
            out[side, 2] += Fy
            out[side, 12] += F[1]   # lateral force on the wheel, track axes (Y)
            out[side, 13] += F[2]   # vertical force on the wheel (Q)


@njit(cache=True)
def wheelset_contact(t, x, xd, lam, params, w):
    """The fmbs user-force function (``Model.add_user_force(..., wheelset_contact, params)``)."""
    out = np.empty((2, N_OUT))
    N_rigid = -lam[0] if params[15] == 1.0 and lam.size > 0 else 0.0
    evaluate_at(t, x, xd, params, w, out, N_rigid)


@njit(cache=True)
def _gap(t, x, p, side):
    """Normal gap [m] of the first contact of wheel ``side`` (0 left, 1 right) at the pose x:
    the first-order distance from the two-point contact pose (y, z0(y), φ0(y)) along the
    contact normal n = (0, −s sin δ, cos δ), g = cos δ (z − z0 − z_rail) + (φ − φ0)(e cos δ −
    s r sin δ), the second term being n·(e_x × ρ) for the contact point ρ = (0, e, −r). Its
    lateral slope at g = 0 is n_y = −s sin δ (from the two-point condition on z0, φ0), so ∇g
    is the contact normal and the constraint force −λ∇g is N n. The table is interpolated
    C¹ here (``_lookup_c1``), so that the normal does not jump between grid points."""
    frame = np.empty(7)
    s_track = frame[6] + x[0] if _frame_motion(p, t, frame) else x[0]
    rail = np.empty(8)
    _rail_offsets(p, s_track, rail)
    _input_offsets(p, 1.0, rail)
    y_mean = x[1] - 0.5 * (rail[2] + rail[3])
    sec = _section(p, s_track)
    z0 = _lookup_c1(p, y_mean, 2 * N_WHEEL, sec)
    phi0 = _lookup_c1(p, y_mean, 2 * N_WHEEL + 1, sec)
    s = 1.0 if side == 0 else -1.0
    yr = x[1] - rail[2 + side]
    o = side * N_WHEEL
    r = _lookup_c1(p, yr, o, sec)
    delta = _lookup_c1(p, yr, o + 1, sec)
    e = _lookup_c1(p, yr, o + 2, sec)
    sd, cd = np.sin(delta), np.cos(delta)
    return cd * (x[2] - z0 - rail[side]) + (x[3] - phi0) * (e * cd - s * r * sd)


GAP_STEP_Y = 1e-7      # [m] central difference of the gap in the lateral displacement
GAP_STEP_S = 1e-4      # [m] ... along the track (irregularities)
GAP_STEP_T = 1e-5      # [s] ... in time (a moving track frame)


@njit(cache=True)
def wheel_gap(t, x, params, out):
    """The fmbs user-constraint function of a rigid wheel contact (``add_rigid_contact``):
    out[0] the gap (``_gap``), out[1:7] its gradient (differences in the track coordinate
    and the lateral displacement, exact in height and roll), out[7] its time derivative
    (with a moving track frame)."""
    side = int(params[12]) - 1
    g0 = _gap(t, x, params, side)
    out[0] = g0
    xp = x.copy()
    xm = x.copy()
    for k, h in ((0, GAP_STEP_S), (1, GAP_STEP_Y)):
        xp[k] = x[k] + h
        xm[k] = x[k] - h
        out[1 + k] = (_gap(t, xp, params, side) - _gap(t, xm, params, side)) / (2.0 * h)
        xp[k] = x[k]
        xm[k] = x[k]
    dz = 1e-6
    xp[2] = x[2] + dz
    out[3] = (_gap(t, xp, params, side) - g0) / dz  # linear in z
    xp[2] = x[2]
    dr = 1e-6
    xp[3] = x[3] + dr
    out[4] = (_gap(t, xp, params, side) - g0) / dr  # linear in roll
    if params[14] > 0.0:
        out[7] = (_gap(t + GAP_STEP_T, x, params, side)
                  - _gap(t - GAP_STEP_T, x, params, side)) / (2.0 * GAP_STEP_T)


def nadal_limit(delta, mu):
    """Nadal's limit Y/Q = (tan δ − μ) / (1 + μ tan δ) for flange climbing (Nadal 1908;
    Nadal's limit: 1.2 at δ = 70°, μ = 0.36)."""
    t = np.tan(delta)
    return (t - mu) / (1.0 + mu * t)


def _element(system, element):
    """(user-force family, index, parameters, marker i, marker j) of the contact element
    named ``element``; an error names it if the system has no such user force."""
    fam = next((f for f in system.families if f.family == "user" and element in f.names), None)
    if fam is None:
        raise ValueError(f"system '{system.name}' has no user force '{element}'.")
    e = fam.names.index(element)
    return fam, e, fam.params[e], int(fam.mi[e]), int(fam.mj[e])


def pack_table(table, *, mu, damping, E=2.1e11, nu=0.28, creep="fastsim", v_min=0.1,
               grid=(10, 20), irregularities=None, track_frame=None, wheels="both",
               normal="elastic", roll_table=None, second_point="multi-hertz"):
    """Parameters of the element from a ``wheelrail.geometry.ContactTable``: the first contact
    of each wheel and, where the table has one, the second (tread and flange at once); the
    friction coefficient ``mu`` and the normal ``damping`` [N s/m] are required, E and ν
    default to wheel and rail steel (210 GPa, 0.28); the other arguments as for ``pack``.

    The columns of each contact point (Hertz curvatures, Kalker's coefficients) are those of
    wheelrail/table_columns.py.
    """
    def columns(side, second):
        tag = "2" if second else ""
        col = {c: np.asarray(getattr(table, f"{c}{tag}_{side}"), float)
               for c in ("r", "delta", "yt", "kw", "kr")}
        return point_columns(col["r"], col["delta"], col["yt"] - table.y, col["kw"],
                             col["kr"], E=E, nu=nu)

    first = {side: columns(side, False) for side in ("left", "right")}
    second = {}
    for side in ("left", "right"):
        sec = columns(side, True)
        gap = np.asarray(getattr(table, f"gap2_{side}"), float)
        absent = ~np.isfinite(gap) | ~np.all(np.isfinite(sec), axis=1)
        sec[absent] = first[side][absent]
        second[side] = np.column_stack([sec, np.where(absent, NO_SECOND_CONTACT, gap)])
    return pack(table.y, first["left"], first["right"], table.z, table.roll, E=E, nu=nu, mu=mu,
                damping=damping, creep=creep, v_min=v_min, grid=grid,
                irregularities=irregularities, second_left=second["left"],
                second_right=second["right"], track_frame=track_frame, wheels=wheels,
                normal=normal, roll_table=roll_table, second_point=second_point)


def table_limit_event(system, element, margin=0.0):
    """A terminal ``fmbs.Event`` for ``simulate(..., events=[...])`` that stops the run when
    a wheel of ``element`` leaves its contact table laterally (flange climbing and
    derailment lie beyond it; inside, the element clamps the table and would go on with wrong
    geometry). The event value is the smallest lateral distance [m] of a wheel's displacement
    relative to its rail (the element's irregularities shift the rails) to the table edge,
    minus ``margin`` [m]."""
    import fmbs
    from fmbs.forces.bushing import relative_frame_coordinates

    _, _, p, mi, mj = _element(system, element)
    p = np.ascontiguousarray(p, dtype=float)
    y_lo = p[1]
    y_hi = p[1] + p[2] * (p[0] - 1)
    x = np.zeros(6)
    xd = np.zeros(9)
    rail = np.zeros(8)
    only = int(p[12])

    def distance(t, q, v, lam):
        system._kinematics(q, v, t)
        relative_frame_coordinates(mi, mj, system._mP, system._mA, system._mV, system._mW, x, xd)
        _, _, s_track = wheelset_velocities(p, t, x, xd)
        _rail_offsets(p, s_track, rail)
        if p[20] > 0 and int(p[20]) + 12 <= p.size:
            _input_offsets(p, 1.0, rail)
        d = np.inf
        for side in range(2):
            if only == 0 or side == only - 1:
                yr = x[1] - rail[2 + side]
                d = min(d, yr - y_lo, y_hi - yr)
        return d - margin

    return fmbs.Event(distance, terminal=True, direction=-1)


def cone_params(lam, *, r0, e0, rail_crown_radius, E, nu, mu, damping, y_max=0.02, n=81,
                **pack_kwargs):
    """Element parameters of conical wheels (cone angle ``lam``) on rails touched at ±e0:
    rolling radii r0 ± λy, contact angle λ, contact points fixed on the rails (e = ±e0 − y),
    constraint roll λy/e0, Hertz curvatures of the wheel radius and the rail crown radius
    [m], Kalker's coefficients of that ellipse. The textbook wheelset of Klingel's formula
    (tests and examples); ``pack_kwargs`` go to :func:`pack`."""
    from .hertz import effective_modulus, hertz_ellipse
    from .kalker import creep_coefficients

    y = np.linspace(-y_max, y_max, n)
    A, B = 0.5 / r0, 0.5 / rail_crown_radius
    h = hertz_ellipse(A, B, 1.0, effective_modulus(E, nu))
    C = creep_coefficients(h.a / h.b, nu)[:3]
    const = [np.full_like(y, c) for c in (A, B, *C)]
    left = np.column_stack([r0 + lam * y, np.full_like(y, lam), e0 - y, *const])
    right = np.column_stack([r0 - lam * y, np.full_like(y, lam), -e0 - y, *const])
    return pack(y, left, right, np.zeros_like(y), lam * y / e0, E=E, nu=nu, mu=mu,
                damping=damping, **pack_kwargs)
