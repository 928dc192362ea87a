"""The three-unit bimodal train of Arczewski & Frączek §4 (Figs. 3–9): two rigid units and a
flexible shell cistern on four Y25-like bogies (models/y25_bogie.py), the side friction blocks
of each bogie with one of the friction laws of fmbs/forces/friction.py.

Layout (§4.3: "three units placed on four bogies"; x forward, bogie 1 leading). The units'
ends share the two intermediate bogies, as in Fig. 4 (the intermediate bogie "connects two
adjacent car bodies"), with pivots ``PIVOT_SPACING`` apart: bogie 1 at +15 m, 2 at +5 m, 3 at
−5 m, 4 at −15 m from the train centre.

- Unit A (leading, rigid): locked (fixed joints) to the adapters of bogies 1 and 2.
- Unit B, the cistern (flexible): its front support on the adapter of bogie 2 by a spherical
  joint (the articulation between two units; the paper's upper adapter, merged into the
  joint), its rear support locked to the adapter of bogie 3.
- Unit C (trailing, rigid): spherical on the adapter of bogie 3, locked to that of bogie 4.

Each adapter sits on its bolster on the spherical pivot, so a unit's roll about the line of
its two pivots and every bogie's yaw under its adapter are resisted by the side blocks only,
as in §4.2 ("side friction blocks 10 and 11 receive the load due to rolling of the car
body"). The paper's upper adapter, reaction arms and pivot friction (Fig. 11) are not
modelled.

Cistern (§4.3, Figs. 5, 7, 8): a closed steel tube, R = 1.0 m, L = 12 m, wall 6 mm, flat end
plates 10 mm (for dished ends; assumed), flat MITC4 quads (fmbs/fe/shell.py; the mesh of
validation/cylinder_shell.py, 36 × 24 cells, triangles at the end plates' centres),
E = 210 GPa, ν = 0.3, ρ = 7850 kg/m³: 4.0 t. The supports at x = ±5 m: an interface node at
the bottom (z = −R) tied by an RBE2 to its whole ring (the saddle and the bulkhead that a tank
has there). Craig–Bampton (fmbs/fe/craig_bampton.py) on the two interface nodes (12 DOF, 6
elastic constraint modes) with ``n_modes`` fixed-interface modes, all orthogonalised; modal
damping as §4.3: 1 % below 500 Hz, 10 % to 1000 Hz, 100 % above. ``full=True``: filled with
diesel fuel (840 kg/m³, 31.7 t), the liquid as translational nodal masses on the wall
weighted by the hydrostatic head, ρ g (R − z) (§4.3: "the distributed load of the pressure
was translated to node forces"; sloshing neglected).

Rigid units A, C: 22 t each (a loaded road semi-trailer body; assumed), box-like inertias of
12 × 2.5 × 2.5 m, CoG 2.0 m above rail. Cistern axis 1.0 m above the adapter CoG (its bottom
at the pivot height + 0.05 m; assumed). Axle loads: 7.7 t (end bogies), 11.3 t (intermediate,
cistern empty), 19.2 t (full): within Y25's 20–22.5 t.

Wheel–rail: S1002 on UIC60 1:40 at 1435 mm (models/ice1_coach.contact_table), FASTSIM 10 × 20,
μ = 0.36 (the μ of Nadal's 1.2 at 70°, §4.4), rigid rails, a track frame per wheelset on a
wheelrail.track.Track (or, on straight track, on the ground); a periodic lateral alignment of
both rails (:func:`alignment`) or ERRI B176 low-level irregularities
(models/ice1_coach.irregular_rails).

    fmbs run models/bimodal_train.py --t-end 1
"""

import numpy as np

import fmbs
from fmbs import fe
from fmbs.flexible.data import FlexibleBodyData
from models import y25_bogie
from models.ice1_coach import contact_table, irregular_rails
from wheelrail.irregularities import RAIL_CHANNELS, IrregularityProfile
from wheelrail.track import Curve, Straight, Track, Transition

G = 9.81
RADIUS, LENGTH, WALL, END_PLATE = 1.0, 12.0, 0.006, 0.010   # cistern [m]
STEEL = fe.IsotropicMaterial(E=210e9, nu=0.3, rho=7850.0)
FUEL_DENSITY = 840.0         # diesel [kg/m³]
MESH = (36, 24)              # (circumferential, axial) cells of the tube
SUPPORT_X = 5.0              # supports at x = ±5 m of the cistern's centre
INTERFACE = {"front": 100001, "rear": 100002}
PIVOT_SPACING = 10.0
BOGIE_X = (15.0, 5.0, -5.0, -15.0)     # from the train centre [m]
UNIT = dict(m=22000.0, I=(2.3e4, 2.75e5, 2.75e5), z=2.0)  # rigid units A, C
Z_CISTERN = y25_bogie.PARAMETERS["z_adapter"] + 1.0         # cistern axis above rail [m]
#: the run of ``build_model``: the train centre starts at START on a straight; the leading
#: bogie meets the transition TRANSITION_AT metres ahead of it
START, TRANSITION_AT = 40.0, 1.0
#: the lateral alignment of both rails (:func:`alignment`): wavelength [m], amplitude [m],
#: cycles (assumed; at 15 m/s a 1.5 Hz yaw of the bogies under their adapters)
ALIGNMENT = (10.0, 0.004, 6)
SIMULATION = dict(t_end=2.0, formulation="ggl", rtol=1e-5, atol=1e-7, atol_v=1e-5,
                  dt_out=0.005, keep_jacobian=True)
#: BDF order limit of validation/bimodal_train.py (``fmbs.simulate(max_order=...)``; not a
#: key of ``fmbs run``): the A-stable orders 1-2 pass the cistern's and the blocks' lightly
#: damped modes with larger steps
MAX_ORDER = 2


def cistern_fe(full=False, ends="closed", mesh=MESH):
    """The cistern's FE model (FE axes: x along the axis, forward; z up; origin at its centre)
    and its tube node ids (n_x + 1, n_theta). ``ends`` "closed" (end plates, the supports'
    RBE2 rings and interface nodes) or "diaphragm" (the open tube with shear-diaphragm ends,
    y, z and the rotation about x fixed: validation/cylinder_shell.py's case, for the test
    against Flügge's frequencies)."""
    if ends not in ("closed", "diaphragm"):
        raise ValueError(f"`ends` must be 'closed' or 'diaphragm', got {ends!r}.")
    nt, nx = mesh
    th = 2 * np.pi * np.arange(nt) / nt - np.pi / 2      # node 0 at the bottom
    xs = np.linspace(-LENGTH / 2, LENGTH / 2, nx + 1)
    X, TH = np.meshgrid(xs, th, indexing="ij")
    nodes = [np.column_stack([X.ravel(), RADIUS * np.cos(TH.ravel()),
                              RADIUS * np.sin(TH.ravel())])]
    ids = np.arange(1, nx * nt + nt + 1).reshape(nx + 1, nt)
    nxt = np.roll(ids, -1, axis=1)
    quads = [np.column_stack([ids[:-1].ravel(), ids[1:].ravel(), nxt[1:].ravel(),
                              nxt[:-1].ravel()])]
    trias, plate_quads = [], []
    nid = ids.max() + 1
    if ends == "closed":
        for row, x in ((0, -LENGTH / 2), (nx, LENGTH / 2)):
            prev = ids[row]
            for rho in (2 / 3, 1 / 3):       # two inner rings, then a fan to the centre
                ring = np.arange(nid, nid + nt)
                nid += nt
                nodes.append(np.column_stack([np.full(nt, x), rho * RADIUS * np.cos(th),
                                              rho * RADIUS * np.sin(th)]))
                plate_quads.append(np.column_stack([prev, np.roll(prev, -1),
                                                    np.roll(ring, -1), ring]))
                prev = ring
            nodes.append([[x, 0.0, 0.0]])
            trias.append(np.column_stack([prev, np.roll(prev, -1), np.full(nt, nid)]))
            nid += 1
        nodes.append([[s * SUPPORT_X, 0.0, -RADIUS] for s in (1, -1)])
    xyz = np.vstack(nodes)
    all_ids = np.r_[np.arange(1, nid)] if ends == "diaphragm" else \
        np.r_[np.arange(1, nid), INTERFACE["front"], INTERFACE["rear"]]
    model = fe.FEModel(fe.Mesh(xyz, all_ids))
    model.add_shells(np.vstack(quads), WALL, STEEL)
    if ends == "diaphragm":
        model.fix(np.r_[ids[0], ids[-1]], "234")
    else:
        model.add_shells(np.vstack(plate_quads), END_PLATE, STEEL)
        model.add_shells(np.vstack(trias), END_PLATE, STEEL)
        for key, s in (("front", 1), ("rear", -1)):
            row = int(np.argmin(np.abs(xs - s * SUPPORT_X)))
            model.add_rbe2(INTERFACE[key], ids[row], name=f"support_{key}")
    if full:
        z = xyz[ids.ravel() - 1, 2]
        head = RADIUS - z                     # hydrostatic head of the full tank
        fuel = FUEL_DENSITY * np.pi * RADIUS**2 * LENGTH
        for n, w in zip(ids.ravel(), head / head.sum()):
            if w > 0:
                model.add_point_mass(int(n), float(fuel * w))
    return model, ids


def cistern_data(n_modes=20, full=False):
    """FlexibleBodyData of the cistern: Craig–Bampton on the two interface nodes with
    ``n_modes`` fixed-interface modes (6 + n_modes elastic modes), §4.3's damping bands."""
    if isinstance(n_modes, bool) or int(n_modes) != n_modes or not 0 <= n_modes <= 94:
        raise ValueError(f"`n_modes` must be an integer in [0, 94] (at most 100 modes with "
                         f"the 6 constraint modes, §4.3), got {n_modes!r}.")
    model, _ = cistern_fe(full)
    return FlexibleBodyData.from_model(model, list(INTERFACE.values()), int(n_modes))


def static_eta(data, loads):
    """Modal coordinates of the cistern carried at its interface nodes by the upward
    ``loads`` {node id: N}: η₀ = Ω⁻² Φᵀ F (the floating frame's modes are mass-orthogonal to
    the rigid ones, so gravity loads none; as models/carbody_fe.static_eta)."""
    F = np.zeros(data.n_modes)
    for nid, f in loads.items():
        F += data.mode_shapes[data.node_index(nid), 2] * f
    return F / data.omega**2


def track_layout(curve, speed, t_end, radius=300.0, transition=15.0):
    """The track: straight to the leading bogie's TRANSITION_AT ahead, then (``curve``) a
    transition of ``transition`` [m] into a left curve of ``radius`` [m] without cant (a
    freight line's curve at low speed: the whole lateral acceleration uncompensated), long
    enough for the run and the track frames' margin."""
    s0 = START + BOGIE_X[0] + TRANSITION_AT
    rest = speed * (t_end + 1.0) + 40.0
    if not curve:
        return Track([Straight(s0 + rest)])
    return Track([Straight(s0), Transition(transition, radius_end=radius),
                  Curve(rest, radius)])


def alignment(start, wavelength=ALIGNMENT[0], amplitude=ALIGNMENT[1], cycles=ALIGNMENT[2],
              ds=0.1):
    """A periodic lateral alignment of both rails from ``start`` [m] along the track:
    y = A (1 − cos(2π (s − start)/λ))/2 over ``cycles`` wavelengths λ (zero with zero slope at
    both ends), as an IrregularityProfile of the contact element's rail channels."""
    if not (wavelength > 0 and amplitude >= 0 and cycles >= 1 and 0 < ds <= wavelength / 20):
        raise ValueError(f"alignment: need wavelength > 0, amplitude >= 0, cycles >= 1 and "
                         f"0 < ds <= wavelength/20, got {wavelength!r}, {amplitude!r}, "
                         f"{cycles!r}, {ds!r}.")
    s = start - 1.0 + ds * np.arange(int(np.ceil((cycles * wavelength + 2.0) / ds)) + 1)
    inside = (s > start) & (s < start + cycles * wavelength)
    y = np.where(inside, amplitude * (1 - np.cos(2 * np.pi * (s - start) / wavelength)) / 2,
                 0.0)
    zero = np.zeros_like(s)
    return IrregularityProfile(float(s[0]), ds, np.column_stack([zero, zero, y, y]),
                               RAIL_CHANNELS)


def build_model(law="coulomb", *, track="curve", speed=10.0, t_end=None, n_modes=20,
                full=True, irregularities="alignment", table=None, p=y25_bogie.PARAMETERS,
                grid=(10, 20), law_bogies=(1, 2, 3, 4), cistern=None):
    """The train at ``speed`` [m/s] with side-block friction ``law`` (a key of
    y25_bogie.LAWS) on ``track`` "curve" (:func:`track_layout`) or "straight", the cistern
    with ``n_modes`` fixed-interface modes, ``full`` or empty; ``irregularities``
    "alignment" (:func:`alignment` from 2 m ahead of the leading wheelset), "erri" (ERRI B176
    low level, seed 17, faded in from there) or None. ``t_end`` [s] lays out the track frames
    (default SIMULATION's); ``grid`` FASTSIM's (rows, columns). ``law_bogies``: the bogies
    (1–4) whose side blocks have ``law``; the others have the "coulomb" law (the switched
    laws restart the integration at every switch of every element, so validation runs them on
    the intermediate bogie 2 of Fig. 10 alone). ``cistern``: the cistern's FlexibleBodyData
    (default ``cistern_data(n_modes, full)``; pass it to reuse one reduction)."""
    if law not in y25_bogie.LAWS:
        raise ValueError(f"`law` must be one of {tuple(y25_bogie.LAWS)}, got {law!r}.")
    if track not in ("curve", "straight"):
        raise ValueError(f"`track` must be 'curve' or 'straight', got {track!r}.")
    if not set(law_bogies) <= {1, 2, 3, 4} or isinstance(law_bogies, str):
        raise ValueError(f"`law_bogies` must be bogie numbers 1-4, got {law_bogies!r}.")
    V = float(speed)
    if not (np.isfinite(V) and V > 0):
        raise ValueError(f"`speed` must be positive [m/s], got {speed!r}.")
    t_run = SIMULATION["t_end"] if t_end is None else float(t_end)
    tr = track_layout(track == "curve", V, t_run)
    ahead = START + BOGIE_X[0] + 2.0
    if irregularities not in ("alignment", "erri", None):
        raise ValueError(f"`irregularities` must be 'alignment', 'erri' or None, got "
                         f"{irregularities!r}.")
    rails = {"alignment": lambda: alignment(ahead), None: lambda: None,
             "erri": lambda: irregular_rails(tr.length, seed=17, start=ahead)}[irregularities]()
    tab = contact_table() if table is None else table
    m = fmbs.Model(f"bimodal_train_{law}", gravity=(0, 0, -G))
    data = cistern_data(n_modes, full) if cistern is None else cistern
    half_A, half_B = UNIT["m"] * G / 2, data.mass * G / 2
    loads = (half_A, half_A + half_B, half_B + half_A, half_A)
    # the cistern starts in its static deflection on the supports; its support nodes are
    # displaced by u (FE axes) from the undeformed ones, and the bogies, adapters and rigid
    # units under them are placed there (units A, bogies 1-2 with the front node; C, 3-4
    # with the rear), so that the assembly need not move them (it would leave the side
    # blocks, free along x, behind: a tie preload)
    eta = static_eta(data, {INTERFACE["front"]: half_B, INTERFACE["rear"]: half_B})
    u = {key: data.mode_shapes[data.node_index(nid), :3] @ eta for key, nid in INTERFACE.items()}
    shift = (u["front"][0], u["front"][0], u["rear"][0], u["rear"][0])
    adapters = [y25_bogie.add_bogie(m, k + 1, START + x + shift[k], V, load=w,
                                    friction=y25_bogie.LAWS[law if k + 1 in law_bogies
                                                            else "coulomb"],
                                    track=tr if track == "curve" else None, t_run=t_run,
                                    table=tab, rails=rails, p=p, grid=grid)
                for k, (x, w) in enumerate(zip(BOGIE_X, loads))]
    for key, a in (("front", adapters[1]), ("rear", adapters[2])):
        a.add_marker(f"cistern_{key}", (0, 0, Z_CISTERN - RADIUS - p["z_adapter"] + u[key][2]))
    za = p["z_adapter"]
    for name, k in (("unit_A", 0), ("unit_C", 2)):
        xc = START + (BOGIE_X[k] + BOGIE_X[k + 1]) / 2 + shift[k]
        u = m.add_body(name, mass=UNIT["m"], inertia=UNIT["I"], position=(xc, 0, UNIT["z"]),
                       velocity=(V, 0, 0))
        dz = za - UNIT["z"]
        front = u.add_marker("front", (PIVOT_SPACING / 2, 0, dz))
        rear = u.add_marker("rear", (-PIVOT_SPACING / 2, 0, dz))
        if k == 0:
            m.add_fixed("lock_1", adapters[0].marker("top"), front)
        else:
            m.add_spherical("articulation_3", adapters[2].marker("top"), front)
        m.add_fixed(f"lock_{k + 2}", adapters[k + 1].marker("top"), rear)
    cistern = m.add_flexible_body("cistern", data, position=(START, 0, Z_CISTERN),
                                  velocity=(V, 0, 0), eta=eta)
    # the supports' nodes (z = −R in FE axes) sit 1.0 − R above the adapters' CoG
    for key, k in (("front", 1), ("rear", 2)):
        top = adapters[k].marker(f"cistern_{key}")
        node = cistern.add_marker(key, node=INTERFACE[key])
        if key == "front":
            m.add_spherical("articulation_2", top, node)
        else:
            m.add_fixed("lock_3", top, node)
    return m
