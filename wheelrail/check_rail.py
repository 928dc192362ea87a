"""The check-rail contact: the back of a wheel against a check rail, a compiled fmbs user force.

The element acts, like wheelrail/contact.py, between a track marker i (x along the track, y to
the left, z up, origin at the nominal wheelset centre; on curved track the ``contact`` marker
of a track frame, wheelrail/track_frame.py) and the wheelset-centre marker j of a rotor with
``spin_axis="y"``. Wheel ``side`` s (+1 left, −1 right) has its back face (the inner face of
the rim) at s·b from the wheelset centre, b = back-to-back / 2 (1360 mm, EN 13260); the check
rail stands inside the running rail of that side, its working face at s·f from the centre
line (f = gauge / 2 − check-rail flangeway). Its extent [s_start, s_end] along the track has
flared ends: over ``flare_length`` at each end the face recedes linearly towards the
centre line, by ``flare_width`` at the end (the check rail's splayed entry and exit).
Outside the extent the force is zero.

Geometry (rigid bodies, first order in the contact's depth): the contact point is the point
of the back face directly below the axle at the ``contact_radius`` ρ_c from it (the middle of
the overlap of the check rail's face with the back face), in track axes ρ = R (0, s b, −ρ_c)
with R the wheelset's rotation relative to marker i; the penetration of the back face into
the check rail is δ = f − w(s_T) − s (y + ρ_y), w the flare's recess of the face (the
flangeway widens by w) at the wheelset's track coordinate s_T. The angle of attack moves the
real contact along the chord of the back face (by about ψ times the half chord, 0.16 m);
this is neglected.

- normal contact (Dietz et al. §4: "an additional wheel-rail element with elastic
  characteristic of the normal contact"), one-sided along n = (0, s, 0) (it pushes the wheel
  away from the check rail): ``normal="linear"`` N = k δ + c δ̇ (a stated stiffness: the
  back face and a straight check rail meet in a line, not a Hertz ellipse), or
  ``normal="hertz"`` N = K δ^{3/2} + c δ̇ with K Hertz's stiffness of the ellipse of the
  stated curvature sums A (along the rail), B (vertical) (wheelrail/hertz.py, Johnson 1985
  §4.2); N ≥ 0, zero while δ ≤ 0 (open flangeway);
- tangential contact on the vertical contact plane (e1 = x along the rail, t = (0, 0, −s),
  n = e1 × t): creepages from the velocity of the wheel material at ρ relative to the check
  rail at rest in the world, divided by the forward speed V (as wheelrail/contact.py: ν_x,
  ν_t, spin φ = Ω·n / V); the back face slides (ν_x ≈ (r0 − ρ_c)/r0, φ = s/r0), so the creep
  forces are near saturation. Creep forces by FASTSIM (wheelrail/fastsim.py, elliptic
  traction bound) or Kalker's linear theory limited to μN, on the Hertz ellipse of A, B at
  the force N (semi-axes ∝ N^{1/3}; with the linear normal law too: the patch shape is an
  input, and a saturated creep force depends little on it);
- the forces N n + F_x e1 + F_t t act at ρ; their wrench about the wheelset centre is
  returned in track axes. With a track frame (``pack(..., track_frame=...)``) the wheel
  velocities are taken relative to the rails at rest in the world and s_T = s0 + V t + x[0]
  (contact.py's frame block, read by its ``_frame_motion``).

``add_check_rail`` adds the element with its output channels (normal force, penetration,
creep forces, lateral force, active) through the user-output hook (fmbs/forces/user.py).
``switch_check_rail_params`` places it at the check rail of ``wheelrail.switch.layout()``.
"""

import numpy as np
from numba import njit

from fmbs.forces.user import UserOutputs
from fmbs.rotations import quaternion_from_rotation_vector, rotation_matrix

from .contact import _frame_block, wheelset_velocities
from .fastsim import BOUND_ELLIPTIC, fastsim_jit, flexibilities_jit
from .kalker import kalker_linear_jit

__all__ = ["pack", "switch_check_rail_params", "evaluate_at", "check_rail_force",
           "add_check_rail", "OUTPUT_NAMES", "BACK_TO_BACK"]

BACK_TO_BACK = 1.360   # distance between the back faces of the wheels [m] (EN 13260)
HEADER = 27
# header: 0 side, 1 b, 2 f, 3 s_start, 4 s_end, 5 flare length, 6 flare width, 7 rho_c,
# 8 law, 9 stiffness, 10 damping, 11 E*, 12 G, 13 mu, 14 frame-block offset (the index that
# contact._frame_motion reads), 15 creep law, 16 nx, 17 ny, 18 v_min, 19-21 C11 C22 C23,
# 22 a1, 23 b1 (Hertz semi-axes at N = 1 N), 24 A, 25 B, 26 reserved (0)
LAWS = {"linear": 0.0, "hertz": 1.0}
CREEP = {"linear": 0.0, "fastsim": 1.0}
SIDES = {"left": 1.0, "right": -1.0}
OUTPUT_NAMES = ("N", "penetration", "Fx", "Ft", "nu_x", "nu_t", "phi", "Y", "active")
N_OUT = len(OUTPUT_NAMES)


def _positive(name, value, allow_zero=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"check rail: `{name}` must be a number, got "
                        f"{type(value).__name__}.") from None
    if not np.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise ValueError(f"check rail: `{name}` must be finite and "
                         f"{'>= 0' if allow_zero else 'positive'}, got {value!r}.")
    return v


def pack(*, side, face, s_start, s_end, flare_length, flare_width, contact_radius, normal,
         stiffness, damping, curvatures, mu, back_to_back=BACK_TO_BACK, E=2.1e11, nu=0.28,
         creep="fastsim", grid=(10, 20), v_min=0.1, track_frame=None):
    """The parameter vector of the element (module docstring).

    ``side`` "left"/"right" (the wheel whose back meets the check rail); ``face`` [m] the
    distance of the check rail's working face from the centre line; ``s_start``/``s_end``
    [m] its extent along the track, ``flare_length`` [m] and ``flare_width`` [m] its flared
    ends; ``contact_radius`` [m] the distance of the contact point below the axle on the
    back face; ``normal`` "linear" (``stiffness`` k [N/m]) or "hertz" (``stiffness=None``:
    K [N/m^1.5] from ``curvatures``); ``damping`` [N s/m]; ``curvatures`` (A, B) [1/m] of the
    contact ellipse, along the rail and vertical; ``mu`` friction coefficient;
    ``back_to_back`` [m]; E [Pa], ν (wheel and rail steel); ``creep`` "fastsim" or "linear"
    (Kalker, limited to μN); ``grid`` FASTSIM cells; ``v_min`` [m/s] the least speed that
    divides the creepages; ``track_frame`` an optional ``wheelrail.track_frame.FrameMotion``.
    """
    from .hertz import effective_modulus, hertz_ellipse, hertz_stiffness
    from .kalker import creep_coefficients

    if side not in SIDES:
        raise ValueError(f"check rail: `side` must be one of {tuple(SIDES)}, got {side!r}.")
    if normal not in LAWS:
        raise ValueError(f"check rail: `normal` must be one of {tuple(LAWS)}, got {normal!r}.")
    if creep not in CREEP:
        raise ValueError(f"check rail: `creep` must be one of {tuple(CREEP)}, got {creep!r}.")
    b = 0.5 * _positive("back_to_back", back_to_back)
    f = _positive("face", face)
    if f >= b + 0.05:
        raise ValueError(f"check rail: the face at {f} m lies beyond the wheel's back face "
                         f"({b} m) by more than a flange: check `face` and `back_to_back`.")
    for name, v in (("s_start", s_start), ("s_end", s_end)):
        if not np.isfinite(v):
            raise ValueError(f"check rail: `{name}` must be finite, got {v!r}.")
    L = _positive("flare_length", flare_length)
    if not s_end - s_start >= 2.0 * L:
        raise ValueError(f"check rail: the extent [{s_start}, {s_end}] m is shorter than its "
                         f"two flares of `flare_length` {L} m.")
    wf = _positive("flare_width", flare_width, allow_zero=True)
    rho = _positive("contact_radius", contact_radius)
    try:
        A, B = (float(c) for c in curvatures)
    except (TypeError, ValueError):
        raise TypeError("check rail: `curvatures` must be (A, B) in 1/m.") from None
    A, B = _positive("curvatures[0]", A), _positive("curvatures[1]", B)
    c = _positive("damping", damping, allow_zero=True)
    mu = _positive("mu", mu)
    E, nu = _positive("E", E), float(nu)
    if not 0.0 <= nu < 0.5:
        raise ValueError(f"check rail: `nu` must lie in [0, 0.5), got {nu!r}.")
    E_star = effective_modulus(E, nu)
    if normal == "hertz":
        if stiffness is not None:
            raise ValueError("check rail: with normal='hertz' the stiffness follows from "
                             "`curvatures`; pass stiffness=None.")
        k = hertz_stiffness(A, B, E_star)
    else:
        k = _positive("stiffness", stiffness)
    nx, ny = (int(g) for g in grid)
    if nx < 1 or ny < 1:
        raise ValueError(f"check rail: `grid` must be two positive cell counts, got {grid!r}.")
    h1 = hertz_ellipse(A, B, 1.0, E_star)
    C11, C22, C23 = creep_coefficients(h1.a / h1.b, nu)[:3]
    p = np.zeros(HEADER)
    p[:14] = (SIDES[side], b, f, s_start, s_end, L, wf, rho, LAWS[normal], k, c, E_star,
              E / (2.0 * (1.0 + nu)), mu)
    p[15:26] = (CREEP[creep], nx, ny, _positive("v_min", v_min), C11, C22, C23, h1.a, h1.b,
                A, B)
    if track_frame is None:
        return p
    p[14] = HEADER
    return np.concatenate([p, _frame_block(track_frame)])


def switch_check_rail_params(*, normal, stiffness, damping, curvatures, mu, contact_radius,
                             **kwargs):
    """``pack`` for the check rail of the diverging route of wheelrail/switch.py: the right
    wheel, the face at gauge/2 − ``switch.CHECK_FLANGEWAY`` (676.5 mm), the extent and flares
    of ``switch.layout()``; the other arguments as for ``pack``."""
    from . import switch

    lay = switch.layout()
    return pack(side="right", face=0.5 * switch.GAUGE - switch.CHECK_FLANGEWAY,
                s_start=lay.check_start, s_end=lay.check_end, flare_length=switch.CHECK_FLARE,
                flare_width=switch.CHECK_FLARE_WIDTH, contact_radius=contact_radius,
                normal=normal, stiffness=stiffness, damping=damping, curvatures=curvatures,
                mu=mu, **kwargs)


@njit(cache=True)
def _recess(p, s):
    """(active, w, dw/ds): whether s [m] lies on the check rail, the flare's recess of its
    face [m] and its slope."""
    s0, s1, L, wf = p[3], p[4], p[5], p[6]
    if s < s0 or s > s1:
        return False, 0.0, 0.0
    if s < s0 + L:
        return True, wf * (s0 + L - s) / L, -wf / L
    if s > s1 - L:
        return True, wf * (s - (s1 - L)) / L, wf / L
    return True, 0.0, 0.0


@njit(cache=True)
def evaluate_at(t, x, xd, p, w, out):
    """Wrench w (6, track axes, about the wheelset centre) of the check rail on the wheelset at
    time t [s] and ``out`` (N_OUT) the outputs OUTPUT_NAMES (module docstring); x, xd the
    relative coordinates of the wheelset marker in the track marker (fmbs/forces/user.py)."""
    for k in range(6):
        w[k] = 0.0
    for k in range(N_OUT):
        out[k] = 0.0
    vW, Om, s_track = wheelset_velocities(p, t, x, xd)
    active, recess, drecess = _recess(p, s_track)
    if not active:
        return
    out[8] = 1.0
    s, b, f, rho_c = p[0], p[1], p[2], p[7]
    R = rotation_matrix(quaternion_from_rotation_vector(x[3:6]))
    rho = R @ np.array([0.0, s * b, -rho_c])
    pen = f - recess - s * (x[1] + rho[1])
    if pen <= 0.0:
        return
    V = vW[0]
    Vr = max(abs(V), p[18])
    # the carrier's point at rho relative to the track marker; the face moves by the flare
    pen_rate = -drecess * V - s * (xd[1] + (np.cross(xd[3:6], rho))[1])
    k, c = p[9], p[10]
    N = (k * pen if p[8] == 0.0 else k * pen**1.5) + c * pen_rate
    out[1] = pen
    if N <= 0.0:
        return
    n = np.array([0.0, s, 0.0])
    tt = np.array([0.0, 0.0, -s])
    vP = vW + np.cross(Om, rho)   # wheel material relative to the check rail at rest
    nux = vP[0] / Vr
    nut = (vP @ tt) / Vr
    phi = (Om @ n) / Vr
    scale = N ** (1.0 / 3.0)      # Hertz semi-axes grow as N^(1/3) (Johnson 1985, §4.2)
    a, bb = p[22] * scale, p[23] * scale
    G, mu = p[12], p[13]
    C11, C22, C23 = p[19], p[20], p[21]
    if p[15] == 1.0:
        L1, L2, L3 = flexibilities_jit(a, bb, G, C11, C22, C23)
        dummy = np.zeros((1, 1), dtype=np.int8)
        Fx, Ft = fastsim_jit(a, bb, nux, nut, phi, N, mu, L1, L2, L3, int(p[16]), int(p[17]),
                             BOUND_ELLIPTIC, dummy, False)[:2]
    else:
        Fx, Ft = kalker_linear_jit(a, bb, G, C11, C22, C23, nux, nut, phi)
        F = np.sqrt(Fx * Fx + Ft * Ft)
        if F > mu * N:
            Fx *= mu * N / F
            Ft *= mu * N / F
    F = N * n + Fx * np.array([1.0, 0.0, 0.0]) + Ft * tt
    M = np.cross(rho, F)
    for k in range(3):
        w[k] = F[k]
        w[3 + k] = M[k]
    out[0] = N
    out[2] = Fx
    out[3] = Ft
    out[4] = nux
    out[5] = nut
    out[6] = phi
    out[7] = F[1]


@njit(cache=True)
def check_rail_force(t, x, xd, lam, params, w):
    """The fmbs user-force function (``Model.add_user_force(..., check_rail_force, params)``)."""
    out = np.empty(N_OUT)
    evaluate_at(t, x, xd, params, w, out)


#: output channels: (suffix, unit, index into OUTPUT_NAMES, description)
CHANNELS = (
    ("normal_force", "N", 0, "normal force N of the check rail on the back of the wheel"),
    ("penetration", "m", 1, "penetration of the wheel's back face into the check rail's "
     "face (0 with the flangeway open or off the check rail)"),
    ("longitudinal_creep_force", "N", 2, "creep force on the wheel along the rail"),
    ("vertical_creep_force", "N", 3, "creep force on the wheel along t = (0, 0, -s), "
     "the vertical tangent of the contact plane"),
    ("longitudinal_creepage", "1", 4, "creepage ν_x of the back face on the check rail"),
    ("vertical_creepage", "1", 5, "creepage ν_t along t"),
    ("spin_creepage", "1/m", 6, "spin creepage φ about the contact normal"),
    ("lateral_force", "N", 7, "force of the check rail on the wheelset along the track's y "
     "axis"),
    ("active", "1", 8, "1 while the wheelset is over the check rail's extent, else 0"),
)
_INDEX = np.array([c[2] for c in CHANNELS], dtype=np.int64)


@njit(cache=True)
def check_rail_channels(t, x, xd, lam, params, out):
    """The fmbs output function of the element (``UserOutputs``): CHANNELS in order."""
    o = np.empty(N_OUT)
    w = np.empty(6)
    evaluate_at(t, x, xd, params, w, o)
    for k in range(_INDEX.size):
        out[k] = o[_INDEX[k]]


def add_check_rail(model, name, track_marker, wheelset_marker, params):
    """The check-rail element ``name`` between the track marker and the wheelset-centre marker
    with its output channels ``force/<name>/...`` (CHANNELS); returns the force element."""
    p = np.asarray(params, float)
    if p.ndim != 1 or p.size < HEADER or p[0] not in SIDES.values():
        raise ValueError(f"check rail '{name}': `params` is not a check_rail.pack vector.")
    outputs = UserOutputs(check_rail_channels, tuple(
        (suffix, unit, (), text) for suffix, unit, _, text in CHANNELS))
    return model.add_user_force(name, track_marker, wheelset_marker, check_rail_force,
                                params=p, outputs=outputs)
