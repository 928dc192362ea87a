"""Mesh geometry and the FE model that collects beams, point masses and boundary conditions.

Every node carries 6 DOFs in global axes, ordered (ux, uy, uz, rx, ry, rz); the global DOF
index of component c of the node at row i of ``Mesh.nodes`` is ``6 i + c``. Boundary
conditions use NASTRAN-style component strings: "123" fixes the translations, "456" the
rotations.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .beam import THEORIES, Beam3D, assemble, beam_rotation, to_global
from .material import IsotropicMaterial
from .sections import BeamSection

__all__ = ["DOF_NAMES", "BeamGroup", "ElementBlock", "FEModel", "Mesh", "PointMass"]

NODAL_DOFS = 6
DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")


@dataclass(frozen=True)
class ElementBlock:
    """Elements of one kind; ``connectivity`` holds node ids (user labels), one row each."""

    name: str
    kind: str
    connectivity: np.ndarray

    def __post_init__(self):
        conn = np.asarray(self.connectivity)
        if conn.ndim != 2 or not np.issubdtype(conn.dtype, np.integer):
            raise ValueError(f"`connectivity` of block {self.name!r} must be a 2-D integer "
                             f"array, got shape {conn.shape} and dtype {conn.dtype}.")
        object.__setattr__(self, "connectivity", conn)


@dataclass(frozen=True)
class Mesh:
    """Nodes (n, 3) with integer labels ``node_ids`` (default 1..n) and element blocks."""

    nodes: np.ndarray
    node_ids: np.ndarray | None = None
    blocks: tuple[ElementBlock, ...] = ()

    def __post_init__(self):
        nodes = np.asarray(self.nodes, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 3:
            raise ValueError(f"`nodes` must have shape (n, 3), got {nodes.shape}.")
        ids = (np.arange(1, len(nodes) + 1) if self.node_ids is None
               else np.asarray(self.node_ids))
        if ids.shape != (len(nodes),) or not np.issubdtype(ids.dtype, np.integer):
            raise ValueError(f"`node_ids` must be {len(nodes)} integers, got shape {ids.shape}.")
        uniq, counts = np.unique(ids, return_counts=True)
        if np.any(counts > 1):
            raise ValueError(f"`node_ids` must be unique; duplicated: {uniq[counts > 1][:5]}.")
        bad = ~np.all(np.isfinite(nodes), axis=1)
        if np.any(bad):
            raise ValueError(f"`nodes`: coordinates of node {ids[bad][0]} are not finite.")
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "node_ids", ids)
        object.__setattr__(self, "blocks", tuple(self.blocks))

    @classmethod
    def line(cls, start, end, n_elements, *, first_id=1, block="beam"):
        """Straight line of ``n_elements`` equal two-node elements from ``start`` to ``end``."""
        if int(n_elements) != n_elements or n_elements < 1:
            raise ValueError(f"`n_elements` must be a positive integer, got {n_elements!r}.")
        s = np.linspace(0.0, 1.0, int(n_elements) + 1)[:, None]
        nodes = (1 - s) * np.asarray(start, float) + s * np.asarray(end, float)
        ids = np.arange(first_id, first_id + len(nodes))
        conn = np.column_stack([ids[:-1], ids[1:]])
        return cls(nodes, ids, (ElementBlock(block, "beam", conn),))

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    def block(self, name) -> ElementBlock:
        for b in self.blocks:
            if b.name == name:
                return b
        raise KeyError(f"mesh has no element block {name!r}; blocks: "
                       f"{[b.name for b in self.blocks]}.")

    def index(self, ids, *, what="node"):
        """Row indices of node ids; unknown ids raise ValueError naming the first one."""
        ids = np.asarray(ids)
        order = np.argsort(self.node_ids)
        pos = np.searchsorted(self.node_ids, ids, sorter=order)
        pos = np.clip(pos, 0, len(order) - 1)
        idx = order[pos]
        missing = self.node_ids[idx] != ids
        if np.any(missing):
            raise ValueError(f"{what} id {ids[missing].ravel()[0]} is not in the mesh.")
        return idx

    def translated(self, offset) -> Mesh:
        return dataclasses.replace(self, nodes=self.nodes + np.asarray(offset, float))


@dataclass(frozen=True)
class BeamGroup:
    """Beams sharing one section, material and theory; ``nodes`` are mesh row indices."""

    nodes: np.ndarray
    section: BeamSection
    material: IsotropicMaterial
    orientation: np.ndarray
    theory: str
    first_element: int


@dataclass(frozen=True)
class PointMass:
    node: int
    mass: float
    inertia: np.ndarray


@dataclass
class FEModel:
    """Collects beams, point masses and fixed DOFs on a mesh, then assembles K and M.

    Elements are numbered 0, 1, ... in the order they are added; error messages use these
    numbers and the node ids.
    """

    mesh: Mesh
    beams: list[BeamGroup] = field(default_factory=list)
    point_masses: list[PointMass] = field(default_factory=list)
    fixed: dict[int, set[int]] = field(default_factory=dict)

    @property
    def n_dofs(self) -> int:
        return NODAL_DOFS * self.mesh.n_nodes

    @property
    def n_beams(self) -> int:
        return sum(len(g.nodes) for g in self.beams)

    def add_beams(self, node_pairs, section, material, orientation, *,
                  theory="euler-bernoulli"):
        """Add beams between node-id pairs (or a mesh block name); returns element numbers.

        ``orientation`` is a global vector (3,) or one per element (n, 3) in the local x-y
        plane; it fixes the local y axis.
        """
        if isinstance(node_pairs, str):
            node_pairs = self.mesh.block(node_pairs).connectivity
        pairs = np.asarray(node_pairs)
        if pairs.ndim != 2 or pairs.shape[1] != 2:
            raise ValueError(f"`node_pairs` must have shape (n, 2), got {pairs.shape}.")
        if not isinstance(section, BeamSection):
            raise TypeError(f"`section` must be a BeamSection, got {type(section).__name__}.")
        if not isinstance(material, IsotropicMaterial):
            raise TypeError("`material` must be an IsotropicMaterial, "
                            f"got {type(material).__name__}.")
        if theory not in THEORIES:
            raise ValueError(f"`theory` must be one of {THEORIES}, got {theory!r}.")
        orient = np.broadcast_to(np.asarray(orientation, float), (len(pairs), 3)).copy()
        if not np.all(np.isfinite(orient)):
            raise ValueError("`orientation` must be finite.")
        first = self.n_beams
        self.beams.append(BeamGroup(self.mesh.index(pairs), section, material, orient,
                                    theory, first))
        return range(first, first + len(pairs))

    def add_point_mass(self, node, mass, inertia=None):
        """Lumped mass at node id ``node``; optional 3x3 rotary inertia in global axes."""
        idx = int(self.mesh.index([node])[0])
        if not np.isfinite(mass) or mass < 0:
            raise ValueError(f"`mass` at node {node} must be finite and >= 0, got {mass!r}.")
        J = np.zeros((3, 3)) if inertia is None else np.asarray(inertia, float)
        if J.shape != (3, 3) or not np.all(np.isfinite(J)) or not np.allclose(J, J.T):
            raise ValueError(f"`inertia` at node {node} must be a finite symmetric 3x3 array.")
        self.point_masses.append(PointMass(idx, float(mass), J))

    def fix(self, nodes, dofs="123456"):
        """Fix components ``dofs`` (NASTRAN digits 1-6) of one node id or a list of them."""
        comps = set()
        for ch in str(dofs):
            if ch not in "123456":
                raise ValueError(f"`dofs` must contain only the digits 1-6, got {dofs!r}.")
            comps.add(int(ch) - 1)
        for idx in self.mesh.index(np.atleast_1d(nodes)):
            self.fixed.setdefault(int(idx), set()).update(comps)

    def fixed_dofs(self) -> np.ndarray:
        return np.array(sorted(NODAL_DOFS * n + c for n, cs in self.fixed.items() for c in cs),
                        dtype=int)

    def free_dofs(self) -> np.ndarray:
        return np.setdiff1d(np.arange(self.n_dofs), self.fixed_dofs())

    def dof_labels(self) -> list[str]:
        """Human-readable label of every global DOF, e.g. 'node 12 uz'."""
        return [f"node {nid} {name}" for nid in self.mesh.node_ids for name in DOF_NAMES]

    def _beam_arrays(self):
        """Per-element arrays concatenated over the beam groups."""
        cols = {k: [] for k in ("nodes", "orient", "E", "G", "rho", "A", "Iy", "Iz", "J",
                                "ky", "kz", "timo")}
        for g in self.beams:
            n = len(g.nodes)
            s, m = g.section, g.material
            vals = dict(E=m.E, G=m.G, rho=m.rho, A=s.A, Iy=s.Iy, Iz=s.Iz, J=s.J,
                        ky=s.ky(m.nu), kz=s.kz(m.nu), timo=g.theory == "timoshenko")
            for k, v in vals.items():
                cols[k].append(np.full(n, v))
            cols["nodes"].append(g.nodes)
            cols["orient"].append(g.orientation)
        return {k: np.concatenate(v) for k, v in cols.items()}

    def _element_name(self, e, nodes):
        a, b = self.mesh.node_ids[nodes[e]]
        return f"beam element {e} (nodes {a}-{b})"

    def check(self):
        """Validate the model; raises ValueError naming the offending element or node."""
        if not self.beams:
            raise ValueError("the model has no elements; add beams with `add_beams`.")
        b = self._beam_arrays()
        for k in ("A", "Iy", "Iz", "J", "ky", "kz"):
            bad = ~(np.isfinite(b[k]) & (b[k] > 0))
            if np.any(bad):
                e = int(np.argmax(bad))
                raise ValueError(f"{self._element_name(e, b['nodes'])}: section property "
                                 f"{k} = {b[k][e]!r} must be finite and > 0.")
        x = self.mesh.nodes
        R, L, bad_orient = beam_rotation(x[b["nodes"][:, 0]], x[b["nodes"][:, 1]], b["orient"])
        tol = 1e-9 * max(np.ptp(x, axis=0).max(), np.finfo(float).tiny)
        short = L <= tol
        if np.any(short):
            e = int(np.argmax(short))
            raise ValueError(f"{self._element_name(e, b['nodes'])} has zero length "
                             f"({L[e]:.3g} m).")
        if np.any(bad_orient):
            e = int(np.argmax(bad_orient))
            raise ValueError(f"{self._element_name(e, b['nodes'])}: orientation vector "
                             f"{b['orient'][e]} is parallel to the beam axis (or zero).")
        connected = np.zeros(self.mesh.n_nodes, bool)
        connected[b["nodes"].ravel()] = True
        for i in np.flatnonzero(~connected):
            if len(self.fixed.get(int(i), ())) < NODAL_DOFS:
                raise ValueError(f"node {self.mesh.node_ids[i]} is not connected to any "
                                 "element; connect it or fix all six DOFs ('123456').")
        return b, R, L

    def element_matrices(self):
        """Global-axes element matrices (n_el, 12, 12) for K and M, and their DOFs (n_el, 12)."""
        b, R, L = self.check()
        Kl = Beam3D.local_stiffness(L, b["E"], b["G"], b["A"], b["Iy"], b["Iz"], b["J"],
                                    b["ky"], b["kz"], b["timo"])
        Ml = Beam3D.local_mass(L, b["E"], b["G"], b["A"], b["Iy"], b["Iz"], b["ky"],
                               b["kz"], b["rho"], b["timo"])
        dofs = (NODAL_DOFS * b["nodes"][:, :, None] + np.arange(NODAL_DOFS)).reshape(-1, 12)
        return to_global(Kl, R), to_global(Ml, R), dofs

    def assemble(self):
        """Global sparse CSR stiffness K and mass M (all DOFs, before constraints)."""
        Ke, Me, dofs = self.element_matrices()
        K = assemble(self.n_dofs, dofs, Ke)
        M = assemble(self.n_dofs, dofs, Me)
        if self.point_masses:
            rows, cols, vals = [], [], []
            for pm in self.point_masses:
                d = NODAL_DOFS * pm.node + np.arange(NODAL_DOFS)
                block = np.zeros((6, 6))
                block[:3, :3] = pm.mass * np.eye(3)
                block[3:, 3:] = pm.inertia
                rows.append(np.repeat(d, 6))
                cols.append(np.tile(d, 6))
                vals.append(block.ravel())
            M = M + sp.coo_matrix((np.concatenate(vals),
                                   (np.concatenate(rows), np.concatenate(cols))),
                                  shape=M.shape).tocsr()
        return K, M

    def modal(self, n_modes, *, shift=None):
        """Assemble and run :func:`fmbs.fe.modal.modal_analysis` with this model's BCs."""
        from .modal import modal_analysis

        K, M = self.assemble()
        constrained = bool(self.fixed)
        return modal_analysis(K, M, n_modes, free_dofs=self.free_dofs() if constrained else None,
                              shift=shift, dof_labels=self.dof_labels(),
                              allow_rigid=not constrained)
