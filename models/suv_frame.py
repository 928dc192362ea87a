"""The SUV ladder frame of the SUV-frame chapter (issue 17): a parametric shell FE frame tuned
to the chapter's Table 4.1, reduced by Craig–Bampton, in a vehicle on an ISO 8608 road.

Frame (FE axes: x forward, y left, z up; origin at the frame centre, mid-height of the rails).
The chapter gives the material (SAPH440, E = 210 GPa, ν = 0.3, ρ = 7850 kg/m³), the rails'
closed section (two welded channels), the shell mesh (quads of 10 mm, 126 239 elements) and
the five free–free modes of Table 4.1; no dimensions. This builder makes a flat ladder frame of
a mid-size body-on-frame SUV (assumed: LENGTH 4.8 m, rails 0.9 m apart, about the frame of a
2.85 m wheelbase SUV) from flat quad4 shells (:mod:`fmbs.fe.shell`) on one conforming grid
(the mesher of models/bogie_frame.py):

* two closed box side rails (flanges, webs) along x, the full length, centred at y = ±Y_RAIL;
* six box cross members at ``CROSS_X`` (bumper, front suspension, gearbox, mid, rear axle,
  rear end), as high as the rails, between their inner webs; diaphragms in the rails at every
  cross-member web.

Free section parameters, tuned (:func:`tune`, a scipy least-squares on the log errors of the
first four Table 4.1 frequencies on the default mesh, the result stored in ``TUNED``): rail
height 168 mm and width 72 mm, rail plate 3.9 mm, cross-member plate 2.0 mm, cross members
34 % of the rail height, and a mass factor 2.34 on the plates (brackets, welds, bolts and
coating the shells leave out): the frame weighs 407 kg, about twice a real mid-size SUV
frame's 180–250 kg (assumed range). The chapter gives no mass; with the steel's mass alone
the least squares over the five section parameters alone stalled at 6 % RMS log error
(the start section of 118 kg: torsion 31.3 Hz, +34 %, cross bending 51.8 Hz, +49 %), so the
missing mass is smeared over the plates. The local mode (52.73 Hz) is not a target: the
chapter does not say what deforms.

Measured (``free_free_modes``): default mesh 0.07 m (15 012 DOF, eigensolution 1.2 s):
first torsion 23.36 Hz (−0.1 %), first bending 29.01 (0.0 %), cross bending 34.68 (0.0 %),
second torsion 49.08 (+0.2 %), MAC 0.98, 0.99, 0.98, 0.95; the first local mode 46.64 Hz
(a panel mode, below the second torsion where the chapter has its local mode above it).
Mesh convergence, 0.035 m (47 256 DOF, 6.8 s): 22.54, 28.07, 32.95, 47.20 Hz, 3–5 % lower.

Mode types (:func:`classify`): the MAC (Allemang & Brown) of each FE mode's nodal translations
with the reference shapes of a free–free ladder: first and second torsion u_z = y cos(jπs/L)
(j = 1, 2; the free–free rod's twist), vertical bending u_z = φ(s) and cross (lateral) bending
u_y = φ(s), φ the free–free beam's first mode (β L = 4.7300), s from the rear end; a mode whose
best MAC is below MAC_LOCAL is "local deformation".

Vehicle (:func:`build`; every value assumed for a 2.1 t body-on-frame SUV, with its reasoning
at its constant): the frame a Craig–Bampton body (19 interface nodes, N_FIXED fixed-interface
modes, the first N_MODES orthogonalised modes, 2 % damping); the body (1150 kg) on eight
rubber mounts, the engine (220 kg) on two and the gearbox (80 kg) on one (bushings); the
front corners (55 kg) on vertical guides at the spring seats (the double wishbones' wheel
travel, prismatic joints) with coil-over spring–dampers; the rear rigid axle (130 kg) on one
link bushing (x, y, pitch, yaw held: the five links) with two springs and two inclined
dampers; four point-contact tyres (fmbs/forces/tyre.py) on the road inputs ``INPUTS``, each
over its own road marker, the standing tyre's tangential springs holding the vehicle (a
four-poster rig: the road moves under the wheels, the rear WHEELBASE/SPEED later).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fmbs import fe
from models.bogie_frame import PlateMesher, quad_areas, split_grid

SAPH440 = fe.IsotropicMaterial(E=210e9, nu=0.3, rho=7850.0)  # the chapter, §4.2.1
R_M = 440e6            # [Pa] tensile strength of SAPH440 (the chapter, §4.2.1)
LENGTH = 4.8           # [m] assumed (module docstring)
Y_RAIL = 0.45          # [m] rail centrelines at y = ±Y_RAIL (assumed)
#: [m] cross-member centrelines (front +x): bumper, front suspension, gearbox, mid, rear
#: axle, rear end
CROSS_X = (2.30, 1.45, 0.45, -0.55, -1.40, -2.30)
B_CROSS = 0.10         # [m] cross-member box width along x
#: the chapter's Table 4.1: (type, calculated [Hz], experimental [Hz])
PAPER_MODES = (("first torsion", 23.39, 24.37), ("first bending", 29.02, 30.19),
               ("cross bending", 34.67, 35.06), ("second torsion", 48.99, 50.75),
               ("local deformation", 52.73, 55.31))
TUNED_TYPES = tuple(t for t, _, _ in PAPER_MODES[:4])
MAC_LOCAL = 0.5
MESH_SIZE = 0.07       # [m] default mesh, the mesh of the tuning (15 012 DOF)
FINE_MESH_SIZE = 0.035  # [m] the mesh-convergence check (47 256 DOF)
#: tuned section (``tune``): rail height, rail width, rail and cross-member thicknesses [m]
TUNED = {"rail_height": 0.1681, "rail_width": 0.07164, "t_rail": 0.00394, "t_cross": 0.00204,
         "cross_ratio": 0.3442, "mass_factor": 2.343}
#: bounds of the tuning (engineering judgement: pressed-steel frames of 2–8 mm plate; cross
#: members from a fifth of the rail height to all of it)
TUNE_BOUNDS = {"rail_height": (0.08, 0.25), "rail_width": (0.035, 0.12),
               "t_rail": (0.002, 0.008), "t_cross": (0.0015, 0.008), "cross_ratio": (0.2, 1.0),
               "mass_factor": (1.0, 2.5)}
PATCH = 0.05           # [m] half-size of the RBE patches
ZETA = 0.02            # modal damping ratio of every elastic mode (welded steel, usual value)


@dataclass(frozen=True)
class LadderFrame:
    """The built frame: ``model`` (fmbs.fe.FEModel, one shell group), ``interface`` {name:
    node id}, ``points`` {name: (x, y, z)} of the interface nodes, ``mass`` [kg] and the
    parameters used."""

    model: fe.FEModel
    interface: dict
    points: dict
    mass: float
    params: dict


def _positive(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
        raise TypeError(f"suv_frame: `{name}` must be a number [m], got {type(value).__name__}.")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"suv_frame: `{name}` must be finite and > 0 [m], got {value!r}.")
    return float(value)


#: interface points (name: (x, y sign or 0, where)); "top": rail top flange at the rail
#: centre, "web_in": rail inner web at mid-height, "cross": cross member centre
INTERFACE = {
    **{f"body_{k}{s}": (x, side, "top") for k, x in enumerate((1.90, 0.85, -0.90, -1.95), 1)
       for s, side in (("l", 1), ("r", -1))},
    "spring_fl": (1.45, 1, "top"), "spring_fr": (1.45, -1, "top"),
    "spring_rl": (-1.40, 1, "bottom"), "spring_rr": (-1.40, -1, "bottom"),
    "damper_rl": (-1.15, 1, "web_in"), "damper_rr": (-1.15, -1, "web_in"),
    "axle_link": (-1.40, 0, "cross"),
    "engine_l": (1.00, 1, "web_in"), "engine_r": (1.00, -1, "web_in"),
    "gearbox": (0.45, 0, "cross"),
}
NODE_IDS = {name: 900001 + k for k, name in enumerate(INTERFACE)}


def frame_fe(*, mesh_size=MESH_SIZE, patch=PATCH, **section):
    """The shell FE ladder frame (module docstring) as a :class:`LadderFrame`; lengths [m];
    ``section`` overrides entries of ``TUNED`` (rail_height, rail_width, t_rail, t_cross [m],
    cross_ratio: cross-member box height over rail height, mass_factor: the plates' mass
    over that of their steel, for the brackets, welds, bolts and coating the shells leave
    out). Every plate has at least two elements across (the rail and cross centre lines are
    grid lines)."""
    unknown = set(section) - set(TUNED)
    if unknown:
        raise ValueError(f"suv_frame: unknown section parameters {sorted(unknown)}; "
                         f"parameters: {sorted(TUNED)}.")
    p = {k: _positive(k, v) for k, v in {**TUNED, **section}.items()}
    if p["cross_ratio"] > 1.0:
        raise ValueError(f"suv_frame: `cross_ratio` = {p['cross_ratio']} must be ≤ 1 (cross "
                         "members no higher than the rails).")
    h = _positive("mesh_size", mesh_size)
    patch = _positive("patch", patch)
    H, B = p["rail_height"], p["rail_width"]
    yo, yi = Y_RAIL + B / 2, Y_RAIL - B / 2
    zt, zb = H / 2, -H / 2
    zc = p["cross_ratio"] * H / 2
    xe = LENGTH / 2
    cx = [(x - B_CROSS / 2, x + B_CROSS / 2) for x in CROSS_X]
    keys_x = [-xe, xe] + [v for c in cx for v in c] + [x for x, _, _ in INTERFACE.values()]
    gx = split_grid([v for v in keys_x if -xe <= v <= xe], h)
    gy = split_grid([-yo, -Y_RAIL, -yi, 0.0, yi, Y_RAIL, yo], h)
    gz = split_grid([zb, -zc, 0.0, zc, zt], h)
    m = PlateMesher(gx, gy, gz)
    X, Y, Z = 0, 1, 2
    tr, tc = p["t_rail"], p["t_cross"]
    for s in (1, -1):
        ys = sorted((s * yi, s * yo))
        for z in (zt, zb):
            m.plate("rail_flange", Z, z, (-xe, xe), ys, tr)
        for y in (yi, yo):
            m.plate("rail_web", Y, s * y, (-xe, xe), (zb, zt), tr)
        for x in (-xe, xe):
            m.plate("rail_end", X, x, ys, (zb, zt), tr)
        for x0, x1 in cx:
            for x in (x0, x1):
                if abs(x) < xe - 1e-9:
                    m.plate("diaphragm", X, x, ys, (zb, zt), tc)
    for x0, x1 in cx:
        for z in (zc, -zc):
            m.plate("cross_flange", Z, z, (x0, x1), (-yi, yi), tc)
        for x in (x0, x1):
            m.plate("cross_web", X, x, (-yi, yi), (-zc, zc), tc)
    xyz = m.coordinates()
    n = len(xyz)
    sid = np.arange(1, n + 1)
    names = list(INTERFACE)
    pts, patches = {}, {}
    r = max(patch, 1.01 * h)
    for name, (x, side, where) in INTERFACE.items():
        y = side * Y_RAIL
        if where in ("top", "bottom"):
            z = zt if where == "top" else zb
            pts[name] = (x, y, z)
            sel = (np.abs(xyz[:, 2] - z) < 1e-9) & (np.abs(xyz[:, 0] - x) <= r) & \
                  (np.abs(xyz[:, 1] - y) <= B / 2 + 1e-9)
        elif where == "web_in":
            y = side * yi
            pts[name] = (x, y, 0.0)
            sel = (np.abs(xyz[:, 1] - y) < 1e-9) & (np.abs(xyz[:, 0] - x) <= r) & \
                  (np.abs(xyz[:, 2]) <= H / 2 + 1e-9)
        else:  # cross member centre: both webs near y = 0
            pts[name] = (x, 0.0, 0.0)
            x0, x1 = next(c for c in cx if c[0] - 1e-9 <= x <= c[1] + 1e-9)
            sel = ((np.abs(xyz[:, 0] - x0) < 1e-9) | (np.abs(xyz[:, 0] - x1) < 1e-9)) & \
                  (np.abs(xyz[:, 1]) <= r) & (np.abs(xyz[:, 2]) <= zc + 1e-9)
        patches[name] = sid[sel]
    nodes = np.vstack([xyz, [pts[k] for k in names]])
    ids = np.r_[sid, [NODE_IDS[k] for k in names]]
    model = fe.FEModel(fe.Mesh(nodes, ids))
    steel = fe.IsotropicMaterial(E=SAPH440.E, nu=SAPH440.nu, rho=SAPH440.rho * p["mass_factor"])
    model.add_shells(np.array(m.quads), np.array(m.thick), steel)
    for k in names:
        model.add_rbe2(NODE_IDS[k], patches[k], name=k)
    mass = float(steel.rho * np.sum(quad_areas(xyz, np.array(m.quads)) * np.array(m.thick)))
    return LadderFrame(model, dict(NODE_IDS), pts, mass, dict(p, mesh_size=h, patch=patch))


def _free_free_beam(s, L):
    """First free–free bending mode of a uniform beam at s ∈ [0, L] (β L = 4.7300)."""
    bl = 4.730040745
    b = bl / L
    sig = (np.cosh(bl) - np.cos(bl)) / (np.sinh(bl) - np.sin(bl))
    return np.cosh(b * s) + np.cos(b * s) - sig * (np.sinh(b * s) + np.sin(b * s))


def reference_shapes(xyz):
    """{type: nodal translations (n, 3)} of the ladder's reference shapes (module docstring)."""
    s = xyz[:, 0] + LENGTH / 2
    y = xyz[:, 1]
    zero = np.zeros_like(s)
    phi = _free_free_beam(s, LENGTH)
    return {"first torsion": np.column_stack([zero, zero, y * np.cos(np.pi * s / LENGTH)]),
            "first bending": np.column_stack([zero, zero, phi]),
            "cross bending": np.column_stack([zero, phi, zero]),
            "second torsion": np.column_stack([zero, zero,
                                               y * np.cos(2 * np.pi * s / LENGTH)])}


def mac(a, b):
    """Modal assurance criterion |aᵀb|² / (aᵀa bᵀb) of two real vectors."""
    return float((a @ b) ** 2 / ((a @ a) * (b @ b)))


def classify(xyz, shapes):
    """(types, MAC values) of the modes (columns of ``shapes``, full DOF vectors over the
    nodes ``xyz``, 6 DOF per node): the reference shape of the best MAC on the nodal
    translations, "local deformation" where that MAC is below MAC_LOCAL."""
    refs = {k: v.ravel() for k, v in reference_shapes(xyz).items()}
    n = len(xyz)
    types, macs = [], []
    for u in shapes.T:
        t = u.reshape(n, 6)[:, :3].ravel()
        vals = {k: mac(t, r) for k, r in refs.items()}
        best = max(vals, key=vals.get)
        types.append(best if vals[best] >= MAC_LOCAL else "local deformation")
        macs.append(vals[best])
    return types, np.array(macs)


def free_free_modes(frame=None, n=8):
    """The first ``n`` free–free elastic modes of ``frame`` (default :func:`frame_fe`):
    frequencies [Hz], types and MAC values (:func:`classify`)."""
    frame = frame_fe() if frame is None else frame
    res = frame.model.modal(n + 6)
    if res.n_rigid != 6:
        raise ValueError(f"suv_frame: the free frame has {res.n_rigid} rigid-body modes, not 6.")
    n_nodes = frame.model.mesh.nodes.shape[0]
    shapes = res.mode_shapes[:, 6:6 + n]
    types, macs = classify(frame.model.mesh.nodes, shapes[:6 * n_nodes])
    return res.frequencies[6:6 + n], types, macs


def mac_sorted(freqs, types, macs):
    """{Table 4.1 type: (frequency [Hz], MAC)}: the first mode of each type (module
    docstring), NaN where none is among the modes given."""
    out = {}
    for f, t, v in zip(freqs, types, macs):
        if t not in out:
            out[t] = (float(f), float(v))
    return {t: out.get(t, (float("nan"), 0.0)) for t, _, _ in PAPER_MODES}


def tune(mesh_size=MESH_SIZE, x0=None, max_nfev=80, verbose=0):
    """Least squares (scipy, trust region) of the log errors of TUNED_TYPES against Table 4.1
    over the section parameters of ``TUNED`` (log-scaled); returns (parameters, frequencies
    by type). The modes are tracked by type (:func:`classify`), so a mode swap is seen.
    ``x0``: start parameters (default ``TUNED``), ``verbose``: scipy's progress output."""
    import scipy.optimize

    keys = list(TUNED)
    x0 = np.log([TUNED[k] if x0 is None else x0[k] for k in keys])
    lo, hi = (np.log([TUNE_BOUNDS[k][j] for k in keys]) for j in (0, 1))
    target = np.log([f for _, f, _ in PAPER_MODES[:4]])

    def residual(x):
        fr = frame_fe(mesh_size=mesh_size, **dict(zip(keys, np.exp(x))))
        by_type = mac_sorted(*free_free_modes(fr, n=10))
        f = np.array([by_type[t][0] for t in TUNED_TYPES])
        if verbose:
            print(dict(zip(keys, np.exp(x).round(5))), f.round(2), flush=True)
        return np.where(np.isfinite(f), np.log(np.where(np.isfinite(f), f, 1.0)) - target, 1.0)

    sol = scipy.optimize.least_squares(residual, np.clip(x0, lo, hi), diff_step=0.02,
                                       max_nfev=max_nfev, bounds=(lo, hi), verbose=verbose)
    params = dict(zip(keys, np.exp(sol.x).tolist()))
    return params, mac_sorted(*free_free_modes(frame_fe(mesh_size=mesh_size, **params), n=10))


# ------------------------------------------------------------------ the vehicle
#: Craig–Bampton reduction: fixed-interface modes, and the orthogonalised modes kept
N_FIXED = 10
N_MODES = 30
Z_FRAME = 0.52         # [m] frame centre above the road at the design position (assumed)
SPEED = 10.0           # [m/s] 36 km/h, the chapter §4.3.3
WHEEL_X = {"f": 1.45, "r": -1.40}   # [m] axles (wheelbase 2.85 m, assumed)
TRACK = 1.60           # [m] wheel track (assumed, mid-size SUV)
GRAVITY = 9.81
#: masses [kg], centres (x, y, z) [m] in frame axes and principal inertias [kg m²]
#: (assumed for a 2.1 t body-on-frame SUV: body 1150 kg with occupants, inertias from radii of
#: gyration 0.6 / 1.3 / 1.35 m; engine 220 kg and gearbox 80 kg as compact blocks)
BODY = {"mass": 1150.0, "com": (0.0, 0.0, 0.55), "inertia": (415.0, 1945.0, 2095.0)}
ENGINE = {"mass": 220.0, "com": (1.00, 0.0, 0.15), "inertia": (12.0, 10.0, 11.0)}
GEARBOX = {"mass": 80.0, "com": (0.45, 0.0, 0.05), "inertia": (2.0, 3.0, 3.0)}
UNSPRUNG_FRONT = 55.0  # [kg] per corner: wheel, hub, knuckle, half the arms (assumed)
REAR_AXLE = {"mass": 130.0, "inertia": (35.0, 6.0, 35.0)}  # rigid axle with wheels (assumed)
#: mounts: (x, y, z) stiffness [N/m, N m/rad] and damping [N s/m, N m s/rad] of the bushings;
#: rubber body mounts ~1.5 kN/mm vertical, engine mounts ~0.4 kN/mm (typical catalogue values)
BODY_MOUNT = {"k": (6e5, 6e5, 1.5e6, 2e3, 2e3, 2e3), "c": (1.5e3, 1.5e3, 2.5e3, 5, 5, 5)}
ENGINE_MOUNT = {"k": (3e5, 3e5, 4e5, 3e4, 3e4, 3e4), "c": (400, 400, 600, 30, 30, 30)}
GEARBOX_MOUNT = {"k": (3e5, 3e5, 4e5, 3e4, 3e4, 3e4), "c": (400, 400, 600, 30, 30, 30)}
#: suspensions: corner ride rates 1.3 Hz front, 1.45 Hz rear for ~550 / 500 kg sprung corners,
#: dampers at ζ ≈ 0.3 (assumed)
SPRING = {"f": 3.7e4, "r": 4.2e4}       # [N/m]
DAMPER = {"f": 3.0e3, "r": 2.8e3}       # [N s/m]
#: rear axle links (five-link axle as one bushing at the axle centre): x, y, yaw and pitch held,
#: bounce and roll free
AXLE_LINK = {"k": (2e6, 2e6, 0.0, 0.0, 5e5, 5e5), "c": (2e3, 2e3, 0.0, 0.0, 500, 500)}
REAR_DAMPER_LOW = (-1.25, 0.60, -0.10)  # [m] lower damper eye on the axle (left; y mirrored)
#: tyres (SUV 265/65 R17 class, assumed): radius, radial stiffness and damping, tangential
#: stiffness and damping of the standing tyre (the road moves under it)
TYRE = {"radius": 0.38, "k": 2.5e5, "c": 150.0, "kt": (1.5e5, 1.5e5), "ct": (1e3, 1e3)}
CORNERS = ("fl", "fr", "rl", "rr")
INPUTS = tuple(f"road_{c}" for c in CORNERS)


def corner_loads(frame_mass=150.0):
    """Static loads [N] per corner by the lever rule on the axles: ``"f"``, ``"r"`` the
    sprung loads on a front and a rear spring (body, engine, gearbox and the frame of
    ``frame_mass`` [kg] at x = 0), ``"tyre"`` the mean tyre load (the springs' preloads and
    the design wheel height; the static equilibrium then settles the rest)."""
    parts = [(BODY["mass"], BODY["com"][0]), (ENGINE["mass"], ENGINE["com"][0]),
             (GEARBOX["mass"], GEARBOX["com"][0]), (frame_mass, 0.0)]
    M = sum(mm for mm, _ in parts)
    x = sum(mm * xx for mm, xx in parts) / M
    front = (x - WHEEL_X["r"]) / (WHEEL_X["f"] - WHEEL_X["r"])
    f, r = 0.5 * front * M * GRAVITY, 0.5 * (1 - front) * M * GRAVITY
    tyre = 0.25 * (2 * f + 2 * r + (2 * UNSPRUNG_FRONT + REAR_AXLE["mass"]) * GRAVITY)
    return {"f": f, "r": r, "tyre": tyre}


def _tyre(m, name, at, wheel, value):
    """A tyre on its own road marker under the wheel centre ``at`` (the standing tyre's
    tangential springs act about it)."""
    road = m.ground.add_marker(f"road_{name[-2:]}", (float(at[0]), float(at[1]), 0.0))
    m.add_tyre(name, road, wheel, radius=TYRE["radius"], stiffness=TYRE["k"],
               damping=TYRE["c"], road=m.add_input(f"road_{name[-2:]}", value),
               tangential_stiffness=TYRE["kt"], tangential_damping=TYRE["ct"])


def flexible_data(frame=None, *, stresses=True, n_modes=N_MODES):
    """Craig–Bampton body of the frame: the interface nodes ``NODE_IDS``, N_FIXED
    fixed-interface modes, the first ``n_modes`` orthogonalised modes, ZETA on every one."""
    from fmbs.flexible.data import FlexibleBodyData

    frame = frame_fe() if frame is None else frame
    data = FlexibleBodyData.from_model(frame.model, list(frame.interface.values()), N_FIXED,
                                       damping_bands=((0.0, np.inf, ZETA),), stresses=stresses)
    return data.truncated(min(int(n_modes), data.n_modes))


@dataclass(frozen=True)
class SuvVehicle:
    """The built vehicle: ``model`` (fmbs.Model), ``frame`` (LadderFrame), ``data`` (the
    frame's FlexibleBodyData), ``body`` (the frame body's name), ``inputs``."""

    model: object
    frame: LadderFrame
    data: object
    body: str = "frame"
    inputs: tuple = INPUTS


def _bushing(m, name, mi, mj, spec):
    m.add_bushing(name, mi, mj, stiffness=np.array(spec["k"], float),
                  damping=np.array(spec["c"], float))


def build(*, frame=None, data=None, inputs=None, gravity=True):
    """The :class:`SuvVehicle` (module docstring): the frame (``data``, default
    :func:`flexible_data` of ``frame``) with the body, engine and gearbox on their mounts, the
    front corners on vertical guides at the spring seats, the rear axle on its links, springs
    and dampers, four tyres on the road inputs ``INPUTS`` [m] (``inputs`` {name: value or
    table (t, z)}, default 0)."""
    import fmbs

    inputs = {} if inputs is None else dict(inputs)
    unknown = set(inputs) - set(INPUTS)
    if unknown:
        raise ValueError(f"suv_frame.build: `inputs` {sorted(unknown)} are not road inputs "
                         f"{INPUTS}.")
    frame = frame_fe() if frame is None else frame
    data = flexible_data(frame) if data is None else data
    m = fmbs.Model("suv_frame", gravity=(0.0, 0.0, -GRAVITY if gravity else 0.0))
    fr = m.add_flexible_body("frame", data, position=(0.0, 0.0, Z_FRAME))
    P = {k: np.array(v) + (0.0, 0.0, Z_FRAME) for k, v in frame.points.items()}

    def mk(name):
        return fr.add_marker(name, node=NODE_IDS[name])

    def rigid(name, spec, com):
        return m.add_body(name, mass=spec["mass"], inertia=spec["inertia"],
                          position=tuple(np.array(com) + (0.0, 0.0, Z_FRAME)))

    body = rigid("body", BODY, BODY["com"])
    for k in range(1, 5):
        for s in "lr":
            n = f"body_{k}{s}"
            _bushing(m, f"mount_{n}", mk(n), body.add_marker(n, tuple(P[n] - body.position)),
                     BODY_MOUNT)
    engine = rigid("engine", ENGINE, ENGINE["com"])
    for n in ("engine_l", "engine_r"):
        _bushing(m, f"mount_{n}", mk(n), engine.add_marker(n, tuple(P[n] - engine.position)),
                 ENGINE_MOUNT)
    gearbox = rigid("gearbox", GEARBOX, GEARBOX["com"])
    _bushing(m, "mount_gearbox", mk("gearbox"),
             gearbox.add_marker("mount", tuple(P["gearbox"] - gearbox.position)), GEARBOX_MOUNT)
    z_wheel = TYRE["radius"] - corner_loads(frame.mass)["tyre"] / TYRE["k"]
    for s, sign in (("l", 1.0), ("r", -1.0)):
        seat = P[f"spring_f{s}"]
        wheel_at = (WHEEL_X["f"], sign * TRACK / 2, z_wheel)
        w = m.add_body(f"wheel_f{s}", mass=UNSPRUNG_FRONT, inertia=(1.5, 2.5, 1.5),
                       position=wheel_at)
        # the guide marker under the seat, on the seat's vertical axis
        guide = w.add_marker("guide", (0.0, seat[1] - wheel_at[1], 0.0))
        m.add_prismatic(f"guide_f{s}", mk(f"spring_f{s}"), guide)
        m.add_spring_damper(f"spring_f{s}", f"frame.spring_f{s}", guide,
                            stiffness=SPRING["f"], damping=DAMPER["f"],
                            free_length=float(seat[2] - z_wheel), preload=-corner_loads()["f"])
        _tyre(m, f"tyre_f{s}", wheel_at, w.add_marker("centre"), inputs.get(f"road_f{s}", 0.0))
    axle = m.add_body("rear_axle", mass=REAR_AXLE["mass"], inertia=REAR_AXLE["inertia"],
                      position=(WHEEL_X["r"], 0.0, z_wheel))
    _bushing(m, "axle_link", mk("axle_link"),
             axle.add_marker("link", tuple(P["axle_link"] - axle.position)), AXLE_LINK)
    for s, sign in (("l", 1.0), ("r", -1.0)):
        seat = P[f"spring_r{s}"]
        m.add_spring_damper(f"spring_r{s}", mk(f"spring_r{s}"),
                            axle.add_marker(f"seat_{s}", (0.0, sign * Y_RAIL, 0.0)),
                            stiffness=SPRING["r"], free_length=float(seat[2] - z_wheel),
                            preload=-corner_loads()["r"])
        lo = np.array(REAR_DAMPER_LOW) * (1.0, sign, 1.0) + (0.0, 0.0, z_wheel)
        top = P[f"damper_r{s}"]
        m.add_spring_damper(f"damper_r{s}", mk(f"damper_r{s}"),
                            axle.add_marker(f"damper_{s}", tuple(lo - axle.position)),
                            damping=DAMPER["r"], free_length=float(np.linalg.norm(top - lo)))
        _tyre(m, f"tyre_r{s}", (WHEEL_X["r"], sign * TRACK / 2),
              axle.add_marker(f"wheel_{s}", (0.0, sign * TRACK / 2, 0.0)),
              inputs.get(f"road_r{s}", 0.0))
    return SuvVehicle(m, frame, data)


# ------------------------------------------------------------------ the road
ROAD_CLASS = "D"               # the chapter, §4.3.2
ROAD_BAND = (0.011, 2.83)      # [cycle/m] the band of the chapter's Table 4.2
DURATION = 20.0                # [s] the chapter's record (Table 4.4, §4.4.2)
ROAD_DT = 1.0 / 200.0          # [s] input samples (10 per period at 20 Hz)
RAMP = 1.0                     # [s] the road fades in from zero over the first second
WHEELBASE = WHEEL_X["f"] - WHEEL_X["r"]


def road_spectrum():
    """ISO 8608 class D (Gd(n0) = 1024e-6 m³, waviness 2) in the band of Table 4.2."""
    from fmbs.linear import spectra

    return spectra.iso8608(ROAD_CLASS, band=ROAD_BAND)


def road_excitation():
    """The covariance input: the road under both axles (the rear WHEELBASE behind), left and
    right tracks TRACK apart with the isotropic coherence ρ(Ω) = Ωb K₁(Ωb) of Dodds & Robson
    (fmbs.linear.excitation.road_excitation), at SPEED."""
    from fmbs.linear.excitation import road_excitation as excitation

    return excitation(road_spectrum(), [(0.0, "road_fl", "road_fr"),
                                        (WHEELBASE, "road_rl", "road_rr")], SPEED,
                      track_width=TRACK)


def road_profiles(duration, seed=0, *, dt=ROAD_DT):
    """{input: (t, z)} of one road realisation: the sum and difference halves of the left and
    right tracks (spectra S (1 ± ρ)/2, spectra.CoherentPart; z_l = z_s + z_d, z_r = z_s − z_d)
    synthesized exactly Gaussian by random Fourier coefficients on the FFT grid of a stretch
    4× the record (Shinozuka & Jan 1972), sampled at the wheels every ``dt`` [s] for
    ``duration`` + 1 s, the rear wheels WHEELBASE behind; faded in over RAMP s by a cosine."""
    from fmbs.linear import spectra

    if not (np.isfinite(duration) and duration > 0):
        raise ValueError(f"road_profiles: `duration` [s] must be > 0, got {duration!r}.")
    base = road_spectrum()
    dx = SPEED * dt
    n = int(np.ceil((duration + 1.0) / dt)) + 1
    lag = int(round(WHEELBASE / dx))
    N = 1 << int(np.ceil(np.log2(4 * (n + lag))))
    nf = np.fft.rfftfreq(N, dx)  # cycle/m
    dn = 1.0 / (N * dx)
    rng = np.random.default_rng(seed)
    halves = []
    for sign in (1.0, -1.0):
        part = spectra.CoherentPart(base=base, sign=sign, track_width=TRACK, name="half")
        X = 0.5 * N * np.sqrt(part(nf) * dn) * (rng.standard_normal(nf.size)
                                                + 1j * rng.standard_normal(nf.size))
        X[0] = 0.0
        halves.append(np.fft.irfft(X, n=N))
    left, right = halves[0] + halves[1], halves[0] - halves[1]
    t = dt * np.arange(n)
    fade = np.where(t < RAMP, 0.5 * (1 - np.cos(np.pi * np.minimum(t, RAMP) / RAMP)), 1.0)
    out = {}
    for axle, shift in (("f", lag), ("r", 0)):
        for side, z in (("l", left), ("r", right)):
            out[f"road_{axle}{side}"] = (t, fade * z[shift:shift + n])
    return out


# ------------------------------------------------------------------ script contract
def marker_nodes():
    """{marker on the frame: FE node id} (all interface nodes, for fmbs.stress.BodyStress)."""
    return dict(NODE_IDS)


#: the chapter's Table 4.3: the 16 load components (marker, component of its wrench on the
#: frame): the body mounts F_z (8), the front spring–dampers F_z (2), the rear springs F_z
#: (2), the rear dampers F_y, F_z (4)
LOAD_COMPONENTS = tuple([(f"body_{k}{s}", "fz") for k in range(1, 5) for s in "lr"]
                        + [(f"spring_f{s}", "fz") for s in "lr"]
                        + [(f"spring_r{s}", "fz") for s in "lr"]
                        + [(f"damper_r{s}", c) for s in "lr" for c in ("fy", "fz")])


def build_model(*, inputs=None, road=True, seed=0):
    """The fmbs.Model of :func:`build`; without ``inputs``, for ``road``, one class D road
    (:func:`road_profiles` of DURATION s, ``seed``), what ``fmbs run`` runs."""
    if inputs is None and road:
        inputs = road_profiles(DURATION, seed)
    return build(inputs=inputs).model


def stress_bodies():
    """{"frame": fmbs.stress.BodyStress} of :func:`build_model`, for ``fmbs durability``."""
    from fmbs.stress.recovery import BodyStress

    frame = frame_fe()
    return {"frame": BodyStress(frame.model, flexible_data(frame), marker_nodes())}


def linear_condition():
    """(LinearSystem, Excitation) of the covariance condition of ``fmbs durability``: the
    vehicle at its static equilibrium, linearized with the frame's body-load outputs
    (fmbs.stress.linear_loads.body_load_outputs), under :func:`road_excitation`."""
    import fmbs
    from fmbs.linear.linearize import linearize
    from fmbs.stress.linear_loads import body_load_outputs

    s = build().model.finalize()
    eq = fmbs.static_equilibrium(s)
    return linearize(s, eq.q, np.zeros(s.nv), outputs=body_load_outputs("frame")), \
        road_excitation()


#: ``fmbs run models/suv_frame.py``: the class D road at 36 km/h from static equilibrium
SIMULATION = {"t_end": DURATION, "dt_out": 0.005, "statics": True,
              "plot": [["force/tyre_fl/force:z", "force/tyre_rl/force:z"],
                       ["body/frame/modal_coordinates:eta1"],
                       ["force/spring_fl/force", "force/spring_rl/force"]]}
