"""The PW-6 glider landing on its main wheel (issue 17; Arczewski & Frączek, §5): a parametric
duralumin shell fuselage reduced by Craig–Bampton, the gear, two rigid pilots, tyre–ground
contact, lift = weight, a sink rate of 1.955 m/s (the paper's; JAR-22 asks 1.5 m/s).

FE axes = world axes at the start: x from the nose aft, y to the left, z up; the fuselage's top
line at z = +HEIGHT/2.

Fuselage (``fuselage_fe``): a closed ring of ``n_around`` flat quad4 shells (fmbs.fe.shell,
MITC4) at each of ``n_along`` + 1 stations from the nose (x = 0) to the tail (x = LENGTH =
7.85 m, the paper's fuselage length): the pod (x ≤ X_POD_END) an ellipse of half-height
``HEIGHT``/2 = 0.32 m (the paper's 0.64 m height) and half-width HALF_WIDTH = 0.32 m (a
two-seat tandem cabin; the paper gives no width) centred on z = 0, rounded over the first
X_NOSE along a quarter ellipse from NOSE_SCALE of those radii at the nose, which a flat cap of
``n_around`` triangles (DKT) closes; the boom tapers linearly to TAIL_RADIUS at the tail, its
top line level with the pod's, its end open (the empennage's RBE2 ties the last rings).
Default 24 × 84 = 2016 quads (the paper: 2125 quad shells). Duralumin 2024-T3 (E = 73.1 GPa,
ν = 0.33, ρ = 2780 kg/m³, handbook values; the paper: "the material of the fuselage is
duralumin"), skin thickness THICKNESS_POD in the pod and THICKNESS_BOOM in the boom: the
smeared skin, frames and stringers of a metal fuselage of this size (engineering judgement;
the paper gives none); the shell weighs 73.4 kg.

Interface nodes (own ids ``NODE_IDS``, each an RBE2 independent node tied to a patch of shell
nodes, or an RBE3 reference node for the seats; the paper: "rigid-body elements (RBE) to model
external fixing points"):

* ``wing``: both wings as one rigid point mass 2 WING_MASS at (X_WING, 0, Z_WING) with the
  inertia of two half wings whose centres of mass are at y = ±Y_WING (``wing_inertia``: the
  16 m span places their mass), RBE2 to the root fittings (the shell nodes of the upper side
  quarters of both sides, |x − X_WING| ≤ WING_PATCH_DX). One rigid wing, because a glider's
  spars are joined across the fuselage (the carry-through takes the wings' root bending
  moment; two wings on the unframed shell alone flap at 0.7 Hz); the paper models the
  fuselage only. The lift acts at this node;
* ``front_wheel``: the front wheel's axle, RBE2 to the bottom patch at X_FRONT; the wheel is
  fixed to the fuselage (the paper: "directly fixed to the glider's fuselage"), its mass a
  point mass FRONT_WHEEL_MASS at the axle;
* ``pivot``: the bellcrank's pivot at X_PIVOT, ``absorber``: the shock absorber's upper mount,
  both RBE2 to bottom patches;
* ``seat_front``, ``seat_rear``: the pilots' seats, RBE3 (a seat pan spreads its load) over
  the bottom patch;
* ``tail``: the empennage, a point mass TAIL_MASS, RBE2 to the last two rings; the tail load
  that trims the pitch moment acts there.

Masses (the paper gives none; PW-6U: empty 360 kg, maximum take-off 546 kg, public type data):
shell 73.4 kg, wings 2 × WING_MASS = 190 kg (about half the empty mass, a usual share of
two-seat gliders: judgement), empennage TAIL_MASS 20 kg, front wheel 3 kg, cabin equipment 2 ×
31 kg at the seats (canopy, instruments, controls), main gear 12 kg: empty 360.4 kg; with two
pilots of PILOT_MASS = 90 kg (with parachutes, assumed) 540.4 kg, below the 546 kg MTOW.

Gear and pilots (the paper, §5.3):

* front wheel fixed to the fuselage (its axle the ``front_wheel`` node);
* main wheel on a bellcrank ``main_gear`` (rigid body, revolute joint about y at the ``pivot``
  node): the axle ARM = (0.28, −0.03) m aft of the pivot, the absorber eye HORN = 0.14 m above
  it, the shock absorber a linear spring–damper F = k (l − l0) + c l̇ (K_ABSORBER = 360 kN/m,
  C_ABSORBER = 20 kN s/m, l0 = 0.40 m: unloaded in flight) forward to the ``absorber`` node:
  the lever ratio ½ gives the wheel rate k/4 = 90 kN/m and 5 kN s/m (judgement: a soft gear,
  5 cm under the static wheel load, ζ ≈ 0.4 on the glider's mass);
* two rigid pilots (90 kg, inertia PILOT_INERTIA) on fixed joints at the seat nodes, 0.25 m
  above them: fixed, not on springs, because the paper assumes "the pilots are not in
  motion" during the landing.

Tyres: a radial law between each wheel centre and flat ground, fmbs's bump stop without
clearance along the ground's downward normal (force k δ + c δ̇, never pulling, δ the tyre's
compression): 5.00-5 main tyre R_MAIN = 0.18 m, 200 kN/m, 500 N s/m; 4.00-4 front tyre
R_FRONT = 0.13 m, 150 kN/m, 300 N s/m (judgement: 23 mm under the static main wheel load).
No ground friction: without it the horizontal motion is uniform and leaves the vertical one
unchanged, so the run is made in a frame moving with the glider (no forward speed).

Landing (the paper, §5.4): level attitude, the front wheel FRONT_GAP = 3 cm higher than the
main wheel; lift = weight at the wing node with the tail load that trims the pitch moment
(:func:`trim_loads`: L = 5512 N, tail −211 N), so that the glider descends steadily at
SINK_RATE = 1.955 m/s from the in-flight equilibrium (:func:`trim`: η and the hanging gear)
until the main wheel touches at T_TOUCH = 0.19 s; from then the lift falls to ⅔ of the weight
in 50 ms (LIFT_GROUND: with lift = weight held the glider bounces off for good after the
first impact, measured: airborne from 0.40 s on). 2 s simulated.

Measured (default mesh, N_FIXED = 24, 60 elastic modes of which the landing keeps N_MODES =
30, 12.1–157 Hz; validation/pw6_landing.py): first elastic modes 12.11, 17.53, 29.21, 40.18,
43.31 Hz (boom vertical and lateral bending, then the pod's shell modes); main tyre peak
9.0 kN at 0.252 s (1.7 m g), front tyre 8.9 kN (the nose drops onto it at 0.25 s), a bounce
from 0.42 to 0.8 s, the main wheel on the ground 1.41 s of the 1.81 s after touchdown (the
paper: about 1.8 s). At rest without lift (:func:`rest_pose`, coarse mesh): main tyre
4556 N, front 732 N (the lever rule about the contacts), absorber 9072 N. Times: FE build
0.02 s, reduction with modal stresses 9 s (0.1 s from the disk cache), trim 1 s, the 2 s
landing 7–12 s (GGL, rtol 1e-5).
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

import fmbs
from fmbs import fe, timefn
from fmbs.fe.craig_bampton import DEFAULT_DAMPING_BANDS
from fmbs.flexible.data import FILE_VERSION, FlexibleBodyData

DURALUMIN = fe.IsotropicMaterial(E=73.1e9, nu=0.33, rho=2780.0)
LENGTH = 7.85          # [m] fuselage length (the paper, §5.1)
HEIGHT = 0.64          # [m] fuselage height (the paper, §5.1)
SPAN = 16.0            # [m] wing span (the paper, §5.1)
HALF_WIDTH = 0.32      # [m] pod half-width (assumed: a 0.64 m wide tandem cabin)
X_NOSE = 0.8           # [m] the nose rounding ends here
NOSE_SCALE = 0.4       # the nose ring's radii / the pod's (a blunt nose closed by a flat cap)
X_POD_END = 3.8        # [m] the pod ends, the boom begins
TAIL_RADIUS = 0.09     # [m] boom radius at the tail
THICKNESS_POD = 0.0024   # [m] smeared skin of the pod (judgement, module docstring)
THICKNESS_BOOM = 0.0016  # [m] smeared skin of the boom
N_AROUND = 24          # quads around a ring
N_ALONG = 84           # rings of quads along the fuselage (24 × 84 = 2016 quads)
COARSE = {"n_around": 12, "n_along": 36}   # the tests' mesh (432 quads)
#: points of the interface nodes (x, y, z) [m] (module docstring); the wings' y: root at the
#: pod side, centre of mass at 40 % of the rest of the semi-span (a tapered wing)
X_WING = 2.75          # [m] main-spar station of the shoulder wing (judgement)
Y_WING = HALF_WIDTH + 0.4 * (SPAN / 2 - HALF_WIDTH)
Z_WING = 0.25          # [m] shoulder wing
X_FRONT = 0.9          # [m] front wheel axle
Z_FRONT = -HEIGHT / 2  # [m] front wheel axle, at the bottom skin (the wheel half recessed)
X_PIVOT = 2.55         # [m] bellcrank pivot
Z_PIVOT = -0.27        # [m]
ARM = (0.28, -0.03)    # [m] pivot → main wheel axle (x, z): a trailing arm
HORN = 0.14            # [m] pivot → absorber eye, straight up
ABSORBER_LENGTH = 0.40  # [m] absorber eye → upper mount, straight forward (free length)
X_ABSORBER = X_PIVOT - ABSORBER_LENGTH  # [m] the absorber's upper mount
X_SEATS = (1.35, 2.35)   # [m] front and rear seat (tandem)
Z_SEAT = -0.22         # [m] seat pans
X_TAIL = 7.6           # [m] empennage
NODE_IDS = {"wing": 900001, "front_wheel": 900011, "pivot": 900012,
            "absorber": 900013, "seat_front": 900021, "seat_rear": 900022, "tail": 900031}
NOSE_ID = 900041       # the nose cap's centre node
WING_PATCH_DX = 0.35   # [m] root fitting patch half-length along x
GEAR_PATCH_DX = 0.15   # [m] gear and seat patch half-length along x
WING_MASS = 95.0       # [kg] each half wing (judgement: about half the empty mass in wings)
#: [kg m²] a half wing about its centre of mass, FE axes: a 7.7 m tapered panel, m ℓ²/14
#: about x and z, the chord (1.1 m) about y
WING_INERTIA = np.diag([400.0, 10.0, 400.0])


def wing_inertia():
    """[kg m²] both half wings about their common centre of mass (X_WING, 0, Z_WING), FE
    axes: WING_INERTIA each plus WING_MASS Y_WING² about x and z (parallel axes)."""
    return 2 * (WING_INERTIA + WING_MASS * Y_WING**2 * np.diag([1.0, 0.0, 1.0]))
TAIL_MASS = 20.0       # [kg] fin, stabiliser, rudder and elevator
FRONT_WHEEL_MASS = 3.0   # [kg] 4.00-4 wheel and tyre
EQUIPMENT_MASS = 31.0  # [kg] at each seat node: canopy, instruments, controls (judgement)


def _positive(name, value, kind=float):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"pw6_glider: `{name}` must be a number, got {type(value).__name__}.")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"pw6_glider: `{name}` must be finite and > 0, got {value!r}.")
    if kind is int and int(value) != value:
        raise ValueError(f"pw6_glider: `{name}` must be an integer, got {value!r}.")
    return kind(value)


def section(x):
    """Half-height b, half-width a and centre height z_c [m] of the fuselage ring at x [m]."""
    x = np.asarray(x, float)
    b0, a0 = HEIGHT / 2, HALF_WIDTH
    s = np.clip(np.clip(x, 0, None) / X_NOSE, 0.0, 1.0)
    nose = NOSE_SCALE + (1 - NOSE_SCALE) * np.sqrt(1 - (1 - s) ** 2)
    boom = np.clip((x - X_POD_END) / (LENGTH - X_POD_END), 0.0, 1.0)
    b = np.where(x < X_POD_END, b0 * nose, b0 + (TAIL_RADIUS - b0) * boom)
    a = np.where(x < X_POD_END, a0 * nose, a0 + (TAIL_RADIUS - a0) * boom)
    return b, a, np.where(x < X_POD_END, 0.0, b0 - b)


@dataclass(frozen=True)
class Fuselage:
    """The built fuselage: ``model`` (fmbs.fe.FEModel: one shell group, RBEs, point masses),
    ``interface`` {name: node id}, ``shell_mass`` and ``mass`` [kg] (with the point masses),
    ``n_around``, ``n_along`` and the ring node ids ``rings`` (n_along + 1, n_around)."""

    model: fe.FEModel
    interface: dict
    shell_mass: float
    mass: float
    n_around: int
    n_along: int
    rings: np.ndarray

    @property
    def n_quads(self) -> int:
        return self.n_around * self.n_along


def fuselage_fe(n_around=N_AROUND, n_along=N_ALONG):
    """The shell FE fuselage of the module docstring on an ``n_around`` × ``n_along`` mesh."""
    n_around = _positive("n_around", n_around, int)
    n_along = _positive("n_along", n_along, int)
    if n_around < 8 or n_around % 4:
        raise ValueError(f"pw6_glider: `n_around` must be a multiple of 4 and >= 8 (nodes on "
                         f"the top, bottom and sides), got {n_around}.")
    if n_along < 12:
        raise ValueError(f"pw6_glider: `n_along` must be >= 12, got {n_along}.")
    xs = np.linspace(0.0, LENGTH, n_along + 1)
    b, a, zc = section(xs)
    phi = 2 * np.pi * np.arange(n_around) / n_around      # 0 at the bottom, y > 0 first
    y = a[:, None] * np.sin(phi)[None, :]
    z = zc[:, None] - b[:, None] * np.cos(phi)[None, :]
    xyz = np.column_stack([np.repeat(xs, n_around), y.ravel(), z.ravel()])
    rings = np.arange(1, xyz.shape[0] + 1).reshape(n_along + 1, n_around)
    nxt = np.roll(rings, -1, axis=1)
    quads = np.stack([rings[:-1], rings[1:], nxt[1:], nxt[:-1]], axis=-1).reshape(-1, 4)
    x_mid = 0.5 * (xs[:-1] + xs[1:])
    t = np.repeat(np.where(x_mid < X_POD_END, THICKNESS_POD, THICKNESS_BOOM), n_around)
    pts = {"wing": (X_WING, 0.0, Z_WING),
           "front_wheel": (X_FRONT, 0.0, Z_FRONT), "pivot": (X_PIVOT, 0.0, Z_PIVOT),
           "absorber": (X_ABSORBER, 0.0, Z_PIVOT + HORN),
           "seat_front": (X_SEATS[0], 0.0, Z_SEAT), "seat_rear": (X_SEATS[1], 0.0, Z_SEAT),
           "tail": (X_TAIL, 0.0, float(section(X_TAIL)[2]))}
    names = list(NODE_IDS)
    nodes = np.vstack([xyz, [pts[k] for k in names], [(0.0, 0.0, 0.0)]])
    ids = np.r_[rings.ravel(), [NODE_IDS[k] for k in names], NOSE_ID]
    model = fe.FEModel(fe.Mesh(nodes, ids))
    model.add_shells(quads, t, DURALUMIN)
    model.add_shells(np.column_stack([np.full(n_around, NOSE_ID), rings[0], nxt[0]]),
                     THICKNESS_POD, DURALUMIN)
    sid = rings.ravel()
    X, Y, Z = xyz.T
    dx = LENGTH / n_along

    def band(x0, half):
        return np.abs(X - x0) <= max(half, 0.51 * dx) + 1e-9

    bottom = Z - np.interp(X, xs, zc) < -0.7 * np.interp(X, xs, b)
    upper = (np.abs(Y) > 0.2 * HALF_WIDTH) & (Z - np.interp(X, xs, zc) > 0.2 * HEIGHT / 2)
    model.add_rbe2(NODE_IDS["wing"], sid[band(X_WING, WING_PATCH_DX) & upper], name="wing")
    for k, x0 in (("front_wheel", X_FRONT), ("pivot", X_PIVOT), ("absorber", X_ABSORBER)):
        model.add_rbe2(NODE_IDS[k], sid[band(x0, GEAR_PATCH_DX) & bottom], name=k)
    for k, x0 in (("seat_front", X_SEATS[0]), ("seat_rear", X_SEATS[1])):
        model.add_rbe3(NODE_IDS[k], sid[band(x0, GEAR_PATCH_DX) & bottom], name=k)
    model.add_rbe2(NODE_IDS["tail"], rings[-2:].ravel(), name="tail")
    model.add_point_mass(NODE_IDS["wing"], 2 * WING_MASS, wing_inertia())
    model.add_point_mass(NODE_IDS["tail"], TAIL_MASS)
    model.add_point_mass(NODE_IDS["front_wheel"], FRONT_WHEEL_MASS)
    for k in ("seat_front", "seat_rear"):
        model.add_point_mass(NODE_IDS[k], EQUIPMENT_MASS)
    p = xyz[quads - 1]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]), axis=1)
    p0, p1 = xyz[rings[0] - 1], xyz[nxt[0] - 1]
    cap = 0.5 * np.abs(p0[:, 1] * p1[:, 2] - p0[:, 2] * p1[:, 1]).sum()  # the fan's triangles
    shell_mass = float(DURALUMIN.rho * (np.sum(area * t) + cap * THICKNESS_POD))
    mass = shell_mass + 2 * WING_MASS + TAIL_MASS + FRONT_WHEEL_MASS + 2 * EQUIPMENT_MASS
    return Fuselage(model, dict(NODE_IDS), shell_mass, mass, n_around, n_along, rings)


# ---------------------------------------------------------------------------- the glider
GRAVITY = 9.81         # [m/s²]
SINK_RATE = 1.955      # [m/s] the paper's rate of descent (§5.4; JAR-22: 1.5 m/s)
T_TOUCH = 0.19         # [s] the main wheel touches the ground (the paper's window starts)
T_END = 2.0            # [s] the paper's simulated time
#: lift and tail load after touchdown: from the weight down to LIFT_GROUND of it within
#: LIFT_DROP [s] (smooth step): the wing lift of the landing-load cases of the airworthiness
#: codes, "not exceeding two-thirds of the weight ... throughout the landing impact" (FAR
#: 23.473(e)); with lift = weight held the glider bounces off for good after the first impact
LIFT_GROUND = 2.0 / 3.0
LIFT_DROP = 0.05
PILOT_MASS = 90.0      # [kg] each pilot with parachute (assumed)
PILOT_INERTIA = (10.0, 12.0, 6.0)  # [kg m²] a seated pilot about its centre of mass
PILOT_HEIGHT = 0.25    # [m] a pilot's centre of mass above the seat node
GEAR_MASS = 12.0       # [kg] bellcrank (4 kg) and 5.00-5 main wheel (8 kg)
GEAR_INERTIA = (0.3, 0.5, 0.3)  # [kg m²] about its centre of mass (at the axle)
R_MAIN, R_FRONT = 0.18, 0.13  # [m] tyre radii: 5.00-5 main, 4.00-4 front wheel
#: [m] both tyres' compression in the rest pose (the start of the static solve: an open
#: contact has no stiffness, so Newton needs both closed)
REST_COMPRESSION = 0.01
FRONT_GAP = Z_FRONT - R_FRONT - (Z_PIVOT + ARM[1] - R_MAIN)  # [m] front wheel above ground
#: [N/m], [N s/m] radial tyre laws: linear, never pulling (fmbs bump stop without clearance);
#: 5.00-5 at 2.5 bar about 23 mm under the static main wheel load (judgement)
K_TYRE_MAIN, C_TYRE_MAIN = 2.0e5, 500.0
K_TYRE_FRONT, C_TYRE_FRONT = 1.5e5, 300.0
#: [N/m], [N s/m] the shock absorber along its axis: F = k (l − l0) + c l̇ (linear spring and
#: damper, l0 = ABSORBER_LENGTH: unloaded in the air). With the lever ratio HORN / ARM[0] = ½
#: the wheel rate is k/4 = 90 kN/m and the damping c/4 = 5 kN s/m, ζ ≈ 0.4 on the glider's
#: mass (judgement: a soft main gear, about 5 cm under the static wheel load)
K_ABSORBER, C_ABSORBER = 3.6e5, 2.0e4
N_FIXED = 24           # fixed-interface modes of the Craig–Bampton reduction
N_MODES = 30           # elastic modes kept in the landing (the lowest orthogonalised ones)
BODY = "fuselage"


def axle_position():
    """Main wheel axle [m] in the undeformed FE axes."""
    return np.array([X_PIVOT + ARM[0], 0.0, Z_PIVOT + ARM[1]])


def cache_dir():
    """The folder of the cached reductions: ``$FMBS_CACHE`` or ``out/cache`` (working dir)."""
    return Path(os.environ.get("FMBS_CACHE", Path("out") / "cache"))


def reduction_key(fus, n_fixed):
    """Hash (16 hex digits) of everything the reduction depends on: the nodes, the shells'
    connectivity and thicknesses, the material, the point masses, the RBEs, the interface,
    ``n_fixed`` and the damping bands."""
    h = hashlib.sha256()
    m = fus.model
    for a in (m.mesh.nodes, m.mesh.node_ids, np.asarray(list(fus.interface.values())),
              np.asarray(DEFAULT_DAMPING_BANDS, float), np.array([n_fixed, FILE_VERSION])):
        h.update(np.ascontiguousarray(a).tobytes())
    for g in m.groups:
        h.update(np.ascontiguousarray(g.nodes).tobytes())
        h.update(np.ascontiguousarray(g.thickness).tobytes())
        h.update(repr(g.material).encode())
    for pm in m.point_masses:
        h.update(repr((pm.node, pm.mass, pm.inertia.tolist())).encode())
    for r in m.rbes:
        for v in vars(r).values():
            h.update(np.ascontiguousarray(v).tobytes() if isinstance(v, np.ndarray)
                     else repr(v).encode())
    return h.hexdigest()[:16]


@lru_cache(maxsize=4)
def _fuselage_and_data(n_around, n_along, n_fixed):
    fus = fuselage_fe(n_around, n_along)
    path = cache_dir() / f"pw6_fuselage_{reduction_key(fus, n_fixed)}.h5"
    if path.is_file():
        return fus, FlexibleBodyData.load(path)
    data = FlexibleBodyData.from_model(fus.model, list(fus.interface.values()), n_fixed,
                                       stresses=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    data.save(tmp)
    tmp.replace(path)  # atomic: a parallel run never reads a half-written file
    return fus, data


def fuselage_body(n_around=N_AROUND, n_along=N_ALONG, n_fixed=N_FIXED):
    """(Fuselage, FlexibleBodyData) of the Craig–Bampton reduction: the interface nodes
    NODE_IDS, ``n_fixed`` fixed-interface modes, every orthogonalised elastic mode, modal
    stresses, and the paper's damping bands (Arczewski & Frączek §4.3: 1 % below 500 Hz, 10 %
    to 1000 Hz, 100 % above; fmbs.fe.craig_bampton.DEFAULT_DAMPING_BANDS) on eq. 6's modal
    coordinates; kept in memory per mesh and on disk (``cache_dir``, keyed by
    :func:`reduction_key`): 9 s to reduce the default mesh, 0.3 s to load it."""
    return _fuselage_and_data(_positive("n_around", n_around, int),
                              _positive("n_along", n_along, int),
                              _positive("n_fixed", n_fixed, int))


@dataclass(frozen=True)
class Glider:
    """The built landing: ``model`` (fmbs.Model), ``fuselage`` (:class:`Fuselage`), ``data``
    (the FlexibleBodyData used: ``n_modes`` modes, 0 for the rigid body of method A),
    ``lift`` and ``tail_load`` [N] (upward, world), ``mass`` [kg] and ``cg`` [m] of the whole
    glider, ``ground_z`` [m] the ground's height (None: no ground), ``trim`` the in-flight
    static equilibrium the run starts from."""

    model: fmbs.Model
    fuselage: Fuselage
    data: FlexibleBodyData
    lift: float
    tail_load: float
    mass: float
    cg: np.ndarray
    ground_z: float | None
    trim: object = None
    body: str = BODY


def _mass_properties(data):
    """Mass [kg] and centre of mass [m] of the glider: the fuselage body (wings, empennage,
    front wheel and equipment included), the pilots and the main gear."""
    parts = [(data.mass, np.asarray(data.center_of_mass, float)),
             (GEAR_MASS, axle_position())]
    for x in X_SEATS:
        parts.append((PILOT_MASS, np.array([x, 0.0, Z_SEAT + PILOT_HEIGHT])))
    m = sum(p[0] for p in parts)
    return m, sum(p[0] * p[1] for p in parts) / m


def trim_loads(data):
    """Lift at the wing node and tail load at the tail node [N] that balance the weight in
    flight: L + T = m g and L (x_wing − x_cg) + T (x_tail − x_cg) = 0 (forces vertical)."""
    m, cg = _mass_properties(data)
    W = m * GRAVITY
    T = W * (cg[0] - X_WING) / (X_TAIL - X_WING)
    return W - T, T


def _add_glider(m, data, poses, velocity, lift, tail_load, t_touch=None):
    """The bodies, joints and force elements of the glider in model ``m``; ``poses`` {body:
    (position, R)} of the body frames (None: the undeformed design pose); the lift and tail
    load constant, or from ``t_touch`` [s] on falling to LIFT_GROUND of it in LIFT_DROP."""
    poses = poses or {}
    vel = (0.0, 0.0, -velocity)

    def pose(name, default):
        return poses.get(name, (default, np.eye(3)))

    r, R = pose(BODY, np.zeros(3))
    eta = poses.get("eta")
    fus = m.add_flexible_body(BODY, data, position=r, orientation=R, velocity=vel,
                              eta=None if eta is None or data.n_modes == 0 else eta)
    mk = {k: fus.add_marker(k, node=NODE_IDS[k]) for k in NODE_IDS if k != "pivot"}
    piv = fus.add_marker("pivot", node=NODE_IDS["pivot"], z_axis=(0.0, 1.0, 0.0))
    for i, x in enumerate(X_SEATS):
        name = ("pilot_front", "pilot_rear")[i]
        r, R = pose(name, np.array([x, 0.0, Z_SEAT + PILOT_HEIGHT]))
        p = m.add_body(name, mass=PILOT_MASS, inertia=PILOT_INERTIA, position=r,
                       orientation=R, velocity=vel)
        m.add_fixed(f"seat_{name[6:]}", mk[("seat_front", "seat_rear")[i]],
                    p.add_marker("seat", (0.0, 0.0, -PILOT_HEIGHT)))
    pivot = np.array([X_PIVOT, 0.0, Z_PIVOT])
    r, R = pose("main_gear", pivot)
    arm = np.array([ARM[0], 0.0, ARM[1]])
    g = m.add_body("main_gear", mass=GEAR_MASS, inertia=GEAR_INERTIA, com=arm, position=r,
                   orientation=R, velocity=vel)
    m.add_revolute("bellcrank", piv, g.add_marker("pivot", z_axis=(0.0, 1.0, 0.0)))
    m.add_spring_damper("absorber", mk["absorber"], g.add_marker("eye", (0.0, 0.0, HORN)),
                        stiffness=K_ABSORBER, damping=C_ABSORBER,
                        free_length=ABSORBER_LENGTH)
    g.add_marker("axle", arm)
    for name, marker, F in (("lift", "wing", lift), ("tail_load", "tail", tail_load)):
        f = (F if t_touch is None else
             timefn.smooth_step(t_touch, t_touch + LIFT_DROP, F, LIFT_GROUND * F))
        m.add_force(name, mk[marker], force=(0.0, 0.0, f))


def _add_ground(m, ground_z):
    """The tyres: bump stops along the downward z of ground markers at the axles' height in
    contact (ground_z + R) on the body's wheel-centre markers."""
    down = np.diag([1.0, -1.0, -1.0])
    for name, x, R, marker, k, c in (
            ("tyre_main", X_PIVOT + ARM[0], R_MAIN, "main_gear.axle", K_TYRE_MAIN,
             C_TYRE_MAIN),
            ("tyre_front", X_FRONT, R_FRONT, f"{BODY}.front_wheel", K_TYRE_FRONT,
             C_TYRE_FRONT)):
        gm = m.ground.add_marker(name, (x, 0.0, ground_z + R), down)
        m.add_bump_stop(name, gm, marker, axis="z", clearance=0.0, stiffness=k, damping=c,
                        two_sided=False)


def _poses(system, q, data):
    """{body: (frame origin, R)} and "eta" of the state q of ``system``."""
    out = {b: system.body_frame_pose(q, i) for i, b in enumerate(system.body_names)}
    names = system.coordinate_names()["q"]
    if data.n_modes:
        k = names.index(f"{BODY}.eta1")
        out["eta"] = np.array(q[k:k + data.n_modes])
    return out


def trim(data, lift, tail_load):
    """The glider in balanced flight: the model held at the wing node by a fixed joint to
    the ground, lift and tail load on, no ground; its static equilibrium (fmbs.statics) is the
    deformed state (η, the gear hanging on its absorber) whose hold reaction is zero to the
    round-off of the trim (a free glider in steady descent). Returns (system, equilibrium)."""
    from fmbs.statics import static_equilibrium

    m = fmbs.Model("pw6_trim", gravity=(0.0, 0.0, -GRAVITY))
    _add_glider(m, data, None, 0.0, lift, tail_load)
    m.add_fixed("hold", m.ground.add_marker("hold", (X_WING, 0.0, Z_WING)), f"{BODY}.wing")
    s = m.finalize()
    return s, static_equilibrium(s)


def rest_pose():
    """{body: (frame origin, R)} of the glider at rest on both wheels: the design pose pitched
    nose down about the main wheel's contact point until the front tyre touches too (both
    tyres unloaded; the front wheel is FRONT_GAP above the ground in the level pose). On
    frictionless ground nothing holds x, y, roll and yaw (a glider at rest leans on a wing
    tip), so :func:`build` with ``lift=False`` holds the fuselage in its plane of symmetry
    (a planar joint) at its x (a motion), which carry no load under vertical forces."""
    main = axle_position() - np.array([0.0, 0.0, R_MAIN])
    d = np.array([X_FRONT - main[0], 0.0, FRONT_GAP])  # main contact → front contact
    phi = math.atan(d[2] / d[0])           # about +y; (Ry d)_z = cos φ (d_z − tan φ d_x) = 0
    c, s_ = math.cos(phi), math.sin(phi)
    Ry = np.array([[c, 0.0, s_], [0.0, 1.0, 0.0], [-s_, 0.0, c]])
    out = {}
    for name, r in ((BODY, np.zeros(3)), ("main_gear", np.array([X_PIVOT, 0.0, Z_PIVOT])),
                    ("pilot_front", np.array([X_SEATS[0], 0.0, Z_SEAT + PILOT_HEIGHT])),
                    ("pilot_rear", np.array([X_SEATS[1], 0.0, Z_SEAT + PILOT_HEIGHT]))):
        out[name] = (main + Ry @ (r - main), Ry)
    return out


def build(n_modes=N_MODES, *, mesh=None, rigid=False, lift=True, ground=True,
          sink_rate=SINK_RATE, t_touch=T_TOUCH, n_fixed=N_FIXED):
    """The :class:`Glider` landing: ``n_modes`` elastic modes (``rigid=True``: the body of
    method A, the data truncated to 0 modes, the same markers and mass properties), ``mesh``
    {"n_around", "n_along"} (default the 24 × 84 mesh; ``COARSE`` the tests'); ``lift``:
    lift = weight at the wing with the trimming tail load, held for the whole run (the
    glider descends at a steady ``sink_rate`` [m/s] until the main wheel touches at
    ``t_touch`` [s]; the run starts from the in-flight equilibrium :func:`trim`), or none
    (the glider at rest on both wheels, held in its plane: :func:`rest_pose`); ``ground``:
    the tyres on flat ground."""
    mesh = {} if mesh is None else dict(mesh)
    unknown = set(mesh) - {"n_around", "n_along"}
    if unknown:
        raise ValueError(f"pw6_glider: `mesh` has unknown keys {sorted(unknown)}; keys: "
                         "n_around, n_along.")
    fus, full = fuselage_body(n_fixed=n_fixed, **mesh)
    if isinstance(n_modes, bool) or int(n_modes) != n_modes or not 0 <= n_modes <= full.n_modes:
        raise ValueError(f"pw6_glider: `n_modes` must be an integer in [0, {full.n_modes}], "
                         f"got {n_modes!r}.")
    sink_rate = float(_positive("sink_rate", sink_rate)) if lift else 0.0
    t_touch = _positive("t_touch", t_touch) if lift else 0.0
    data = full.truncated(0 if rigid else int(n_modes))
    mass, cg = _mass_properties(data)
    L, T = trim_loads(data) if lift else (0.0, 0.0)
    poses, eq = None, None
    if lift:
        s_trim, eq = trim(data, L, T)
        poses = _poses(s_trim, eq.q, data)
    else:
        poses = rest_pose()
    m = fmbs.Model("pw6_glider", gravity=(0.0, 0.0, -GRAVITY))
    _add_glider(m, data, poses, sink_rate, L, T, t_touch if lift else None)
    ground_z = None
    if ground:
        r, R = poses["main_gear"]
        axle = r + R @ np.array([ARM[0], 0.0, ARM[1]])
        ground_z = float(axle[2] - R_MAIN - sink_rate * t_touch
                         + (0.0 if lift else REST_COMPRESSION))
        _add_ground(m, ground_z)
    if not lift:  # held in its plane of symmetry (the docstring of rest_pose)
        fus_b = m.bodies[BODY]
        c = fus_b.add_marker("rest", node=NODE_IDS["wing"], z_axis=(0.0, 1.0, 0.0))
        r, R = poses[BODY]
        p = r + R @ np.array([X_WING, 0.0, Z_WING])
        gm = m.ground.add_marker("rest", p, R @ np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]]))
        m.add_planar("rest_plane", gm, c)
        m.add_motion("rest_x", m.ground.add_marker("rest_x", p), fus_b.marker("wing"), x=0.0)
    return Glider(m, fus, data, float(L), float(T), float(mass), cg, ground_z, eq)


#: 3-2-1 supports of the force-based methods A and B {node id: NASTRAN components}: at the
#: gear (pivot: x, y, z; front wheel: y, z; wing node: y, for the roll) and, for B, a second
#: set at the wing and the tail (Arczewski & Frączek §5.6: "in method B several variants of
#: statically determined supports have always been investigated")
SUPPORTS = {"gear": {NODE_IDS["pivot"]: "123", NODE_IDS["front_wheel"]: "23",
                     NODE_IDS["wing"]: "2"},
            "wing_tail": {NODE_IDS["wing"]: "123", NODE_IDS["tail"]: "23",
                          NODE_IDS["pivot"]: "2"}}


def marker_nodes():
    """{marker on the fuselage: FE node id} of :func:`build` (for fmbs.stress.BodyStress)."""
    return dict(NODE_IDS)


def build_model(n_modes=N_MODES, *, mesh=None, rigid=False):
    """The fmbs.Model of :func:`build` (what ``fmbs run models/pw6_glider.py`` runs)."""
    return build(n_modes, mesh=mesh, rigid=rigid).model


def stress_bodies():
    """{body name: fmbs.stress.BodyStress} of :func:`build_model` for ``fmbs durability``:
    the fuselage with its FE model, N_MODES modes and every marker at its node."""
    from fmbs.stress.recovery import BodyStress

    fus, full = fuselage_body()
    return {BODY: BodyStress(fus.model, full.truncated(N_MODES), marker_nodes(),
                             supports=SUPPORTS["gear"])}


#: ``fmbs run models/pw6_glider.py``: the landing from the in-flight trim
SIMULATION = {"t_end": T_END, "dt_out": 0.002, "statics": False,
              "plot": [["force/tyre_main/force", "force/tyre_front/force"],
                       ["force/absorber/force"], ["body/fuselage/position:z"]]}
