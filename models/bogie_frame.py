"""A parametric shell FE bogie frame of the freight locomotive (issue 16; Dietz et al., §4).

The paper's frame: welded, about 5.5 m long, 2.4 m wide, 2200 kg, an ANSYS model of 9200
shells (~50 000 DOF), first free modes torsion 42 Hz, lateral bending 48 Hz, vertical bending
about 52 Hz. The paper gives no drawing; this builder makes a frame of that size, mass and
modal pattern from flat quad4 shells (:mod:`fmbs.fe.shell`, MITC4), steel E = 210 GPa,
ν = 0.3, ρ = 7850 kg/m³.

Layout (FE axes: x longitudinal, y lateral (left +), z up; origin at the frame centre, at
mid-height of the side beams). The issue's locomotive has 4 wheelsets and 4 motors under two
frames, i.e. Bo-Bo: each frame carries two axles, so it is an H-frame with a closed box at
each end:

* two box side beams (top/bottom flanges, inner/outer webs) along x, the full length, at
  y = ±(width − b_side)/2;
* a central transom pair: two box cross members at x = ±X_TRANSOM carrying the traction pin
  (between them) and the motors' nose suspensions (on their outer webs);
* two end beams (box cross members at the ends; the end plate at x = ±length/2 spans the
  full width and closes the side beams);
* diaphragms inside the side beams at every cross-member web (as welded frames have them to
  carry the webs' shear into the side beam).

All boxes share the side beams' top and bottom flange planes (a flat frame: the paper shows
no cranked side beams), so the mesh is one conforming axis-aligned grid (``mesh_size`` the
largest edge, every key line a grid line).

Interface nodes (their own ids, ``NODE_IDS``; in the shell plane at the stated point) tied to
a patch of shell nodes (``patch`` half-size, at least one element):

* ``primary_{1,2}{l,r}``: primary spring seats over the axle boxes, bottom flange of the side
  beam at x = ±wheelbase/2 (axle 1 at +x), RBE2 (a welded spring cup is stiff);
* ``secondary_{l,r}``: secondary spring seats, top flange at x = 0, RBE3 (the flexicoil
  spring spreads its load over its seat; RBE3 adds no stiffness);
* ``traction``: traction pin between the transoms at the frame centre, RBE2 to both transoms'
  inner webs near y = 0;
* ``motor_{1,2}``: motor nose suspensions on the transoms' outer webs (towards axle 1, 2)
  near y = 0, RBE2.

Free parameters (defaults) and their reasoning. The paper fixes the outline (5.5 m × 2.4 m),
the mass and three frequencies; four section parameters were tuned (a Nelder–Mead search on
the log errors of the three frequencies and the mass, on the 0.055 m mesh, then rounded to
whole millimetres):

* wheelbase 3.0 m: assumed, typical of a Bo-Bo freight locomotive (the paper gives none); it
  places the primary seats (their stiff RBE2 patches) only;
* side beam box height 0.34 m: sets the vertical bending mode (both side beams in phase);
* side beam box width 0.16 m: sets the lateral bending mode (the frame bending in its plane,
  the side beams' lateral bending coupled through the cross members), which moves from
  44 to 48 Hz between 0.145 and 0.16 m;
* thicknesses ``THICKNESSES``: side beam flanges 28 mm (most of the mass and the vertical
  bending stiffness), webs, diaphragms and end plates 8 mm, cross members 12 mm (their
  torsion sets the frame torsion mode; their mass loads the side beams, so thicker cross
  members lower the bending modes: 15 mm gives torsion 41.9 Hz but 2370 kg). All within an
  assumed 8–30 mm range of welded frame plates (engineering judgement: no public source
  with numbers was found); the paper's 2200 kg for a 5.5 m × 2.4 m frame is light, hence
  the narrow side beam and the thin webs;
* transoms 0.30 m wide at x = ±0.45 m, end beams 0.25 m wide, all boxes as high as the side
  beams: fixed, not tuned.

No bracket point masses: the mass is the shells' alone.

Measured (``free_free_modes``, the first 8 free–free elastic modes [Hz] with their types; the
first three are within ±10 % of the paper's and in its order; kinetic-energy share of the
class ≥ 0.95 for the first five):

* default mesh 0.057 m (7960 quads, 46 638 DOF; the paper's ANSYS model has 9200 shells,
  ~50 000 DOF), 2217.7 kg (+0.8 %): torsion 39.84 (−5.1 %), lateral bending 48.07 (+0.1 %),
  vertical bending 53.45 (+2.8 %), rhomboid 60.38, anti-phase vertical bending 93.47,
  rhomboid 142.70, anti-phase lateral bending 144.01, longitudinal 147.92; eigensolution
  11 s, Craig–Bampton body with modal stresses (9 interface nodes, 12 fixed-interface
  modes, 60 elastic modes, 184 MB of stresses) 13.5 s, build 0.03 s;
* coarse mesh 0.17 m (``COARSE_MESH_SIZE``, the tests: 1088 quads, 6198 DOF), same mass:
  torsion 43.86, lateral bending 51.91, vertical bending 55.34, rhomboid 69.76, anti-phase
  vertical bending 95.33, antisymmetric vertical bending 158.35, anti-phase lateral bending
  160.01, longitudinal 163.04; eigensolution 0.7 s, CB body 1.7 s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fmbs import fe
from fmbs.flexible.data import FlexibleBodyData

STEEL = fe.IsotropicMaterial(E=210e9, nu=0.3, rho=7850.0)
LENGTH = 5.5           # [m] the paper's frame length
WIDTH = 2.4            # [m] the paper's frame width
WHEELBASE = 3.0        # [m] assumed (Bo-Bo freight locomotive)
B_SIDE = 0.16          # [m] side beam box width (along y)
HEIGHT = 0.34          # [m] box height of all beams (flush flanges)
B_TRANSOM = 0.30       # [m] transom box width (along x)
X_TRANSOM = 0.45       # [m] transom centrelines at x = ±X_TRANSOM
B_END = 0.25           # [m] end beam box width (along x)
#: [m] plate thicknesses: side beam flanges and webs, cross members (transoms and end beams),
#: diaphragms and end plates
THICKNESSES = {"side_flange": 0.028, "side_web": 0.008, "cross": 0.012, "plate": 0.008}
MESH_SIZE = 0.057      # [m] default: 7960 quads, 46 638 DOF (the paper: 9200, ~50 000)
COARSE_MESH_SIZE = 0.17  # [m] of the tests
PATCH = 0.10           # [m] half-size of the RBE patches
ZETA = 0.02            # modal damping ratio of every elastic mode
N_FIXED = 12           # fixed-interface modes of frame_body's Craig–Bampton reduction
MASS_TARGET = 2200.0   # [kg] the paper's frame mass
#: the first three elastic modes of the paper: (type, frequency [Hz])
PAPER_MODES = (("torsion", 42.0), ("lateral bending", 48.0), ("vertical bending", 52.0))
#: interface node ids (fixed: independent of the mesh)
NODE_IDS = {"primary_1l": 900001, "primary_1r": 900002, "primary_2l": 900003,
            "primary_2r": 900004, "secondary_l": 900011, "secondary_r": 900012,
            "traction": 900021, "motor_1": 900031, "motor_2": 900032}


@dataclass(frozen=True)
class BogieFrame:
    """The built frame: ``model`` (fmbs.fe.FEModel, one shell group), ``interface`` {name: node
    id}, ``mass`` [kg] and the parameters used."""

    model: fe.FEModel
    interface: dict
    mass: float
    params: dict

    @property
    def n_dofs(self) -> int:
        return self.model.n_dofs


def _positive(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
        raise TypeError(f"`{name}` must be a number [m], got {type(value).__name__}.")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"`{name}` must be finite and > 0 [m], got {value!r}.")
    return float(value)


def split_grid(keys, h):
    """Sorted key coordinates with every interval split into equal parts no longer than h."""
    keys = np.unique(np.round(np.asarray(keys, float), 12))
    out = [keys[:1]]
    for a, b in zip(keys[:-1], keys[1:]):
        n = max(1, math.ceil((b - a) / h - 1e-9))
        out.append(np.linspace(a, b, n + 1)[1:])
    return np.concatenate(out)


class PlateMesher:
    """Axis-aligned rectangular plates on a shared grid; nodes keyed by grid indices."""

    def __init__(self, gx, gy, gz):
        self.g = (gx, gy, gz)
        self.ids = {}
        self.quads, self.thick, self.plate_names = [], [], []

    def _at(self, axis, v):
        i = int(np.argmin(np.abs(self.g[axis] - v)))
        if abs(self.g[axis][i] - v) > 1e-9:
            raise AssertionError(f"{v} is not a grid line of axis {axis}")
        return i

    def node(self, ijk):
        return self.ids.setdefault(ijk, len(self.ids) + 1)

    def plate(self, name, normal, c, r1, r2, t):
        """Plate normal to axis ``normal`` at coordinate c over ranges r1, r2 of the other two
        axes (in x, y, z order), thickness t."""
        a1, a2 = [a for a in range(3) if a != normal]
        i1 = range(self._at(a1, r1[0]), self._at(a1, r1[1]) + 1)
        i2 = range(self._at(a2, r2[0]), self._at(a2, r2[1]) + 1)
        ic = self._at(normal, c)

        def nid(p, q):
            ijk = [0, 0, 0]
            ijk[normal], ijk[a1], ijk[a2] = ic, p, q
            return self.node(tuple(ijk))

        for p0, p1 in zip(i1[:-1], i1[1:]):
            for q0, q1 in zip(i2[:-1], i2[1:]):
                self.quads.append((nid(p0, q0), nid(p1, q0), nid(p1, q1), nid(p0, q1)))
                self.thick.append(t)
                self.plate_names.append(name)

    def coordinates(self):
        ijk = np.array(list(self.ids.keys()))
        return np.column_stack([self.g[a][ijk[:, a]] for a in range(3)])


def frame_fe(length=LENGTH, width=WIDTH, *, mesh_size=MESH_SIZE, thicknesses=None,
             height=HEIGHT, b_side=B_SIDE, wheelbase=WHEELBASE, patch=PATCH):
    """The shell FE frame (module docstring) as a :class:`BogieFrame`; lengths [m];
    ``thicknesses`` {plate family: [m]} overrides entries of ``THICKNESSES``."""
    length, width = _positive("length", length), _positive("width", width)
    mesh_size, height = _positive("mesh_size", mesh_size), _positive("height", height)
    b_side, wheelbase = _positive("b_side", b_side), _positive("wheelbase", wheelbase)
    patch = _positive("patch", patch)
    t = dict(THICKNESSES)
    for k, v in ({} if thicknesses is None else dict(thicknesses)).items():
        if k not in THICKNESSES:
            raise ValueError(f"`thicknesses`: unknown plate family {k!r}; families: "
                             f"{sorted(THICKNESSES)}.")
        t[k] = _positive(f"thicknesses[{k!r}]", v)
    if mesh_size > height / 2:
        raise ValueError(f"`mesh_size` = {mesh_size} m must be at most height/2 = "
                         f"{height / 2} m (two elements over the box height).")
    yo = width / 2
    yi = yo - b_side
    if yi <= b_side / 2:
        raise ValueError(f"`width` = {width} m leaves no room between the side beams of "
                         f"`b_side` = {b_side} m.")
    xe = length / 2
    xei = xe - B_END                                  # end beam inner web
    xt0, xt1 = X_TRANSOM - B_TRANSOM / 2, X_TRANSOM + B_TRANSOM / 2
    xa = wheelbase / 2
    if not (xt1 + patch < xa - patch and xa + patch < xei):
        raise ValueError(f"`wheelbase` = {wheelbase} m puts the primary seats (x = ±{xa} m) "
                         f"outside the side beam between the transoms (x ≤ {xt1} m) and the "
                         f"end beams (x ≥ {xei} m), or `length` = {length} m is too short.")
    zt, zb = height / 2, -height / 2
    yc = (yo + yi) / 2
    gx = split_grid([-xe, -xei, -xa, -xt1, -xt0, 0.0, xt0, xt1, xa, xei, xe], mesh_size)
    gy = split_grid([-yo, -yc, -yi, 0.0, yi, yc, yo], mesh_size)
    gz = split_grid([zb, 0.0, zt], mesh_size)
    m = PlateMesher(gx, gy, gz)
    X, Y, Z = 0, 1, 2
    for s in (1, -1):
        ys = sorted((s * yi, s * yo))
        for z in (zt, zb):
            m.plate("side_flange", Z, z, (-xe, xe), ys, t["side_flange"])
        for y in (yi, yo):
            m.plate("side_web", Y, s * y, (-xe, xe), (zb, zt), t["side_web"])
        for x in (-xe, xe):
            m.plate("plate", X, x, ys, (zb, zt), t["plate"])          # end plates
        for x in (-xei, -xt1, -xt0, xt0, xt1, xei):
            m.plate("plate", X, x, ys, (zb, zt), t["plate"])          # diaphragms
    for x0, x1 in ((-xe, -xei), (xei, xe), (-xt1, -xt0), (xt0, xt1)):
        for z in (zt, zb):
            m.plate("cross", Z, z, (x0, x1), (-yi, yi), t["cross"])
        for x in (x0, x1):
            if abs(x) < xe:
                m.plate("cross", X, x, (-yi, yi), (zb, zt), t["cross"])
            else:
                m.plate("plate", X, x, (-yi, yi), (zb, zt), t["plate"])
    xyz = m.coordinates()
    n = len(xyz)
    names = list(NODE_IDS)
    pts = {"primary_1l": (xa, yc, zb), "primary_1r": (xa, -yc, zb),
           "primary_2l": (-xa, yc, zb), "primary_2r": (-xa, -yc, zb),
           "secondary_l": (0.0, yc, zt), "secondary_r": (0.0, -yc, zt),
           "traction": (0.0, 0.0, 0.0), "motor_1": (xt1, 0.0, 0.0),
           "motor_2": (-xt1, 0.0, 0.0)}
    nodes = np.vstack([xyz, [pts[k] for k in names]])
    ids = np.r_[np.arange(1, n + 1), [NODE_IDS[k] for k in names]]
    model = fe.FEModel(fe.Mesh(nodes, ids))
    model.add_shells(np.array(m.quads), np.array(m.thick), STEEL)
    r = max(patch, mesh_size * 1.01)
    sid = np.arange(1, n + 1)

    def near(cx, cy, cz, plane, rx, ry):
        d = np.abs(xyz - (cx, cy, cz))
        sel = (d[:, plane] < 1e-9) & (d[:, [a for a in range(3) if a != plane][0]] <= rx) & \
              (d[:, [a for a in range(3) if a != plane][1]] <= ry)
        return sid[sel]

    for k in ("primary_1l", "primary_1r", "primary_2l", "primary_2r"):
        x, y, z = pts[k]
        model.add_rbe2(NODE_IDS[k], near(x, y, z, Z, r, b_side / 2 + 1e-9), name=k)
    for k in ("secondary_l", "secondary_r"):
        x, y, z = pts[k]
        model.add_rbe3(NODE_IDS[k], near(x, y, z, Z, r, b_side / 2 + 1e-9), name=k)
    trac = np.r_[near(xt0, 0, 0, X, r, r), near(-xt0, 0, 0, X, r, r)]
    model.add_rbe2(NODE_IDS["traction"], trac, name="traction")
    model.add_rbe2(NODE_IDS["motor_1"], near(xt1, 0, 0, X, r, r), name="motor_1")
    model.add_rbe2(NODE_IDS["motor_2"], near(-xt1, 0, 0, X, r, r), name="motor_2")
    area = quad_areas(xyz, np.array(m.quads))
    mass = float(STEEL.rho * np.sum(area * np.array(m.thick)))
    params = dict(length=length, width=width, mesh_size=mesh_size, thicknesses=t,
                  height=height, b_side=b_side, wheelbase=wheelbase, patch=patch)
    return BogieFrame(model, dict(NODE_IDS), mass, params)


def quad_areas(xyz, quads):
    """Areas [m²] of the quads (1-based node rows of ``xyz``): half the cross product of
    the diagonals (exact for plane quads)."""
    p = xyz[quads - 1]
    return 0.5 * np.linalg.norm(np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]), axis=1)


def _mirror(xyz, axis):
    """Row index of each node's mirror image in the plane ``axis`` = 0."""
    key = {tuple(np.round(p, 9)): i for i, p in enumerate(xyz)}
    q = xyz.copy()
    q[:, axis] *= -1
    try:
        return np.array([key[tuple(np.round(p, 9))] for p in q])
    except KeyError as err:
        raise ValueError(f"the mesh is not symmetric about the plane {'xyz'[axis]} = 0") from err


#: the type of each symmetry class (out-of-plane?, even in y-mirror?, even in x-mirror?)
TYPES = {(True, True, True): "vertical bending", (True, False, False): "torsion",
         (True, True, False): "antisymmetric vertical bending",
         (True, False, True): "anti-phase vertical bending",
         (False, False, True): "lateral bending", (False, False, False): "rhomboid",
         (False, True, True): "anti-phase lateral bending",
         (False, True, False): "longitudinal"}


def classify(xyz, M, shapes):
    """Type of each mode (columns of ``shapes``, full DOF vectors) by its kinetic energy: the
    share out of the frame's plane (uz, rx, ry) or in it, and the parity under the mirrors
    y → −y and x → −x (a polar vector flips its normal component, a rotation the other two);
    the class with the largest u^T M u of its projection names the mode (``TYPES``).
    Returns the types and the winning share of each mode."""
    n = len(xyz)
    types, shares = [], []
    sign = {1: np.array([1, -1, 1, -1, 1, -1.0]), 0: np.array([-1, 1, 1, 1, -1, -1.0])}
    perm = {a: _mirror(xyz, a) for a in (0, 1)}
    out = np.zeros(6, bool)
    out[[2, 3, 4]] = True
    for u in shapes.T:
        U = u.reshape(n, 6)
        best, key = -1.0, None
        total = u @ (M @ u)
        for ey in (True, False):
            Py = U[perm[1]] * sign[1]
            Uy = (U + Py) / 2 if ey else (U - Py) / 2
            for ex in (True, False):
                Px = Uy[perm[0]] * sign[0]
                Uxy = (Uy + Px) / 2 if ex else (Uy - Px) / 2
                for o in (True, False):
                    v = np.where(out == o, Uxy, 0.0).ravel()
                    e = v @ (M @ v) / total
                    if e > best:
                        best, key = e, (o, ey, ex)
        types.append(TYPES[key])
        shares.append(best)
    return types, np.array(shares)


def free_free_modes(frame=None, n=8):
    """The first ``n`` free–free elastic modes of ``frame`` (default :func:`frame_fe`):
    frequencies [Hz], types (:func:`classify`) and energy shares."""
    frame = frame_fe() if frame is None else frame
    res = frame.model.modal(n + 6)
    if res.n_rigid != 6:
        raise ValueError(f"the free frame has {res.n_rigid} rigid-body modes, not 6.")
    _, M = frame.model.assemble()
    shapes = res.mode_shapes[:, 6:6 + n]
    types, shares = classify(frame.model.mesh.nodes, M, shapes)
    return res.frequencies[6:6 + n], types, shares


def frame_body(n_modes=N_FIXED, *, mesh_size=MESH_SIZE, stresses=True, frame=None):
    """Craig–Bampton flexible body of the frame: the interface nodes (``NODE_IDS``, static
    modes), ``n_modes`` fixed-interface modes, all orthogonalised elastic modes kept,
    ZETA = 2 % modal damping on every one (a usual value for welded steel structures)."""
    frame = frame_fe(mesh_size=mesh_size) if frame is None else frame
    if isinstance(n_modes, bool) or int(n_modes) != n_modes or n_modes < 0:
        raise ValueError(f"`n_modes` must be an integer >= 0, got {n_modes!r}.")
    return FlexibleBodyData.from_model(frame.model, list(frame.interface.values()),
                                       int(n_modes), damping_bands=((0.0, np.inf, ZETA),),
                                       stresses=stresses)
