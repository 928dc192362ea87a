"""The FE model that collects element groups, point masses and boundary conditions on a mesh
(the mesh geometry and the element-group interface are in base.py, re-exported here).

Every node carries 6 DOFs in global axes, ordered (ux, uy, uz, rx, ry, rz); the global DOF
index of component c of the node at row i of ``Mesh.nodes`` is ``6 i + c``. Boundary
conditions use NASTRAN-style component strings: "123" fixes the translations, "456" the
rotations. RBE2 / RBE3 multi-point constraints (``add_rbe2``, ``add_rbe3``) are eliminated
by ``constraint_transform()``, u = T u_r (see :mod:`fmbs.fe.rbe`); ``assemble()`` returns K
and M over all DOFs, before constraints.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .base import DOF_NAMES, NODAL_DOFS, ElementBlock, ElementGroup, Mesh
from .beam import THEORIES, Beam3D, assemble, beam_rotation, beam_section_results, to_global
from .material import IsotropicMaterial
from .sections import BeamSection
from .shell import ShellGroup
from .solid import SolidGroup
from .spring import SpringGroup

__all__ = ["DOF_NAMES", "BeamGroup", "ElementBlock", "ElementGroup", "FEModel", "Mesh", "PointMass"]


@dataclass(frozen=True)
class BeamGroup(ElementGroup):
    """Beams sharing one section, material and theory; ``nodes`` are mesh row indices."""

    nodes: np.ndarray
    section: BeamSection
    material: IsotropicMaterial
    orientation: np.ndarray
    theory: str
    first_element: int

    kind = "beam"

    def _arrays(self):
        n = len(self.nodes)
        s, m = self.section, self.material
        vals = dict(E=m.E, G=m.G, rho=m.rho, A=s.A, Iy=s.Iy, Iz=s.Iz, J=s.J, ky=s.ky(m.nu),
                    kz=s.kz(m.nu), timo=self.theory == "timoshenko")
        return {k: np.full(n, v) for k, v in vals.items()}

    def check(self, x, name):
        b = self._arrays()
        for k in ("A", "Iy", "Iz", "J", "ky", "kz"):
            if not (np.isfinite(b[k][0]) and b[k][0] > 0):
                raise ValueError(f"{name(0)}: section property {k} = {b[k][0]!r} must be "
                                 "finite and > 0.")
        R, L, bad_orient = beam_rotation(x[self.nodes[:, 0]], x[self.nodes[:, 1]],
                                         self.orientation)
        tol = 1e-9 * max(np.ptp(x, axis=0).max(), np.finfo(float).tiny)
        short = L <= tol
        if np.any(short):
            e = int(np.argmax(short))
            raise ValueError(f"{name(e)} has zero length ({L[e]:.3g} m).")
        if np.any(bad_orient):
            e = int(np.argmax(bad_orient))
            raise ValueError(f"{name(e)}: orientation vector {self.orientation[e]} is "
                             "parallel to the beam axis (or zero).")

    def stresses(self, x, u):
        """Section forces and fibre stresses (fe/beam.py ``beam_section_results``)."""
        return beam_section_results(self, x, u)

    def matrices(self, x):
        b = self._arrays()
        R, L, _ = beam_rotation(x[self.nodes[:, 0]], x[self.nodes[:, 1]], self.orientation)
        Kl = Beam3D.local_stiffness(L, b["E"], b["G"], b["A"], b["Iy"], b["Iz"], b["J"],
                                    b["ky"], b["kz"], b["timo"])
        Ml = Beam3D.local_mass(L, b["E"], b["G"], b["A"], b["Iy"], b["Iz"], b["ky"],
                               b["kz"], b["rho"], b["timo"])
        return to_global(Kl, R), to_global(Ml, R), self.element_dofs()

    def geometric_stiffness(self, x, u):
        """Geometric stiffness (n_el, 12, 12) in global axes and its DOFs of the axial force
        N = EA/L (u2 - u1) . e_x (positive in tension) of the global displacements u
        (n_dofs,); convention: :class:`ElementGroup`.

        Local matrix (Przemieniecki 1968, §15; Cook et al. 2002, §18.2), N ∫ (dq/dx)^2 dx
        for each displacement component q with the element's own interpolation:

        - bending, each plane (v1, th1, v2, th2), shear parameter Phi (0 for Euler-Bernoulli;
          the Timoshenko interpolation of :mod:`fmbs.fe.beam` otherwise):
          N / (30 L (1+Phi)^2) [[36+60Phi+30Phi^2, 3L, -(36+60Phi+30Phi^2), 3L],
          [3L, (4+5Phi+5Phi^2/2) L^2, -3L, -(1+5Phi+5Phi^2/2) L^2], ...] (symmetric, the
          classical (N/30L)[[36, 3L, -36, 3L], [3L, 4L^2, -3L, -L^2], ...] at Phi = 0);
        - axial: N/L [[1, -1], [-1, 1]] on (u1, u2);
        - torsion: N Ip / (A L) [[1, -1], [-1, 1]] on (th_x1, th_x2), Ip = Iy + Iz (the
          Wagner term of a section whose shear centre is its centroid).

        Neglected: the moment-dependent terms (lateral-torsional coupling of bending
        moments and torsion pre-stress) and warping.
        """
        from .beam import _XY_PLANE, _XZ_PLANE, _XZ_SIGN

        b = self._arrays()
        R, L, _ = beam_rotation(x[self.nodes[:, 0]], x[self.nodes[:, 1]], self.orientation)
        dofs = self.element_dofs()
        du = u[dofs[:, 6:9]] - u[dofs[:, 0:3]]
        N = b["E"] * b["A"] / L * np.einsum("ij,ij->i", du, R[:, 0])
        phi_y, phi_z = Beam3D.shear_parameters(b["E"], b["G"], b["A"], b["Iy"], b["Iz"],
                                               b["ky"], b["kz"], L, b["timo"])

        def plane(phi):
            a = 36.0 + 60.0 * phi + 30.0 * phi**2
            d = (4.0 + 5.0 * phi + 2.5 * phi**2) * L**2
            o = -(1.0 + 5.0 * phi + 2.5 * phi**2) * L**2
            kg = np.zeros((len(L), 4, 4))
            kg[:, 0, 0] = kg[:, 2, 2] = a
            kg[:, 0, 2] = kg[:, 2, 0] = -a
            kg[:, 0, 1] = kg[:, 1, 0] = kg[:, 0, 3] = kg[:, 3, 0] = 3.0 * L
            kg[:, 1, 2] = kg[:, 2, 1] = kg[:, 2, 3] = kg[:, 3, 2] = -3.0 * L
            kg[:, 1, 1] = kg[:, 3, 3] = d
            kg[:, 1, 3] = kg[:, 3, 1] = o
            return kg * (N / (30.0 * L * (1.0 + phi) ** 2))[:, None, None]

        bar = np.array([[1.0, -1.0], [-1.0, 1.0]])
        Kl = np.zeros((len(L), 12, 12))
        Kl[:, 0::6, 0::6] = bar * (N / L)[:, None, None]
        Kl[:, 3::6, 3::6] = bar * (N * (b["Iy"] + b["Iz"]) / (b["A"] * L))[:, None, None]
        Kl[:, _XY_PLANE[:, None], _XY_PLANE] = plane(phi_y)
        Kl[:, _XZ_PLANE[:, None], _XZ_PLANE] = plane(phi_z) * np.outer(_XZ_SIGN, _XZ_SIGN)
        return to_global(Kl, R), dofs


@dataclass(frozen=True)
class PointMass:
    node: int
    mass: float
    inertia: np.ndarray


@dataclass
class FEModel:
    """Collects element groups, point masses and fixed DOFs on a mesh, then assembles K and M.

    Elements are numbered 0, 1, ... in the order they are added, over all groups; error
    messages use these numbers, the element kind and the node ids.
    """

    mesh: Mesh
    groups: list[ElementGroup] = field(default_factory=list)
    point_masses: list[PointMass] = field(default_factory=list)
    fixed: dict[int, set[int]] = field(default_factory=dict)
    rbes: list = field(default_factory=list)

    @property
    def n_dofs(self) -> int:
        return NODAL_DOFS * self.mesh.n_nodes

    @property
    def n_elements(self) -> int:
        return sum(g.n_elements for g in self.groups)

    @property
    def beams(self) -> list[BeamGroup]:
        return [g for g in self.groups if isinstance(g, BeamGroup)]

    def connectivity(self, nodes, k, what="connectivity"):
        """Mesh row indices (n, k) of node-id connectivity ``nodes`` or of a mesh block name."""
        if isinstance(nodes, str):
            nodes = self.mesh.block(nodes).connectivity
        conn = np.asarray(nodes)
        if conn.ndim != 2 or conn.shape[1] != k:
            raise ValueError(f"`{what}` must have shape (n, {k}), got {conn.shape}.")
        return self.mesh.index(conn)

    def add_group(self, group: ElementGroup):
        """Append an element group built with ``first_element = self.n_elements``; returns the
        range of its element numbers."""
        if group.first_element != self.n_elements:
            raise ValueError(f"group first_element {group.first_element} must be "
                             f"{self.n_elements} (the number of elements so far).")
        self.groups.append(group)
        return range(group.first_element, group.first_element + group.n_elements)

    def add_beams(self, node_pairs, section, material, orientation, *,
                  theory="euler-bernoulli"):
        """Add beams between node-id pairs (or a mesh block name); returns element numbers.

        ``orientation`` is a global vector (3,) or one per element (n, 3) in the local x-y
        plane; it fixes the local y axis.
        """
        nodes = self.connectivity(node_pairs, 2, "node_pairs")
        if not isinstance(section, BeamSection):
            raise TypeError(f"`section` must be a BeamSection, got {type(section).__name__}.")
        _check_material(material)
        if theory not in THEORIES:
            raise ValueError(f"`theory` must be one of {THEORIES}, got {theory!r}.")
        orient = np.broadcast_to(np.asarray(orientation, float), (len(nodes), 3)).copy()
        if not np.all(np.isfinite(orient)):
            raise ValueError("`orientation` must be finite.")
        return self.add_group(BeamGroup(nodes, section, material, orient, theory,
                                        self.n_elements))

    def add_shells(self, connectivity, thickness, material):
        """Flat shells on node-id rows of 3 (triangles) or 4 (quadrilaterals) nodes, or a mesh
        block name; ``thickness`` [m] is one value or one per element. See fe/shell.py."""
        conn = self._rows(connectivity)
        if conn.shape[1] not in (3, 4):
            raise ValueError(f"shell connectivity needs 3 or 4 nodes per row, got {conn.shape}.")
        _check_material(material)
        nodes = self.mesh.index(conn)
        t = np.broadcast_to(np.asarray(thickness, float), (len(nodes),)).copy()
        return self.add_group(ShellGroup(nodes, t, material, self.n_elements))

    def add_solids(self, connectivity, material):
        """Solids on node-id rows of 8 (hexahedra) or 10 (tetrahedra) nodes, or a mesh block
        name, in NASTRAN/VTK node order. See fe/solid.py."""
        conn = self._rows(connectivity)
        if conn.shape[1] not in (8, 10):
            raise ValueError(f"solid connectivity needs 8 or 10 nodes per row, got {conn.shape}.")
        _check_material(material)
        return self.add_group(SolidGroup(self.mesh.index(conn), material, self.n_elements))

    def add_springs(self, node_pairs, stiffness):
        """Springs between node-id pairs (n, 2), or from nodes (n,) to ground, with stiffness
        per component (6,) [N/m, N m/rad] in global axes. See fe/spring.py."""
        pairs = np.asarray(node_pairs)
        nodes = self.mesh.index(pairs.reshape(len(pairs), -1))
        k = np.broadcast_to(np.asarray(stiffness, float), (len(nodes), NODAL_DOFS)).copy()
        return self.add_group(SpringGroup(nodes, k, self.n_elements))

    def _rows(self, connectivity):
        if isinstance(connectivity, str):
            connectivity = self.mesh.block(connectivity).connectivity
        conn = np.asarray(connectivity)
        if conn.ndim != 2:
            raise ValueError(f"connectivity must be a 2-D array of node ids, got {conn.shape}.")
        return conn

    def add_point_mass(self, node, mass, inertia=None):
        """Lumped mass at node id ``node``; optional 3x3 rotary inertia in global axes."""
        idx = int(self.mesh.index([node])[0])
        if not np.isfinite(mass) or mass < 0:
            raise ValueError(f"`mass` at node {node} must be finite and >= 0, got {mass!r}.")
        J = np.zeros((3, 3)) if inertia is None else np.asarray(inertia, float)
        if J.shape != (3, 3) or not np.all(np.isfinite(J)) or not np.allclose(J, J.T):
            raise ValueError(f"`inertia` at node {node} must be a finite symmetric 3x3 array.")
        self.point_masses.append(PointMass(idx, float(mass), J))

    def add_rbe2(self, independent_node, dependent_nodes, components="123456", *, name=None):
        """Rigid spider (NASTRAN RBE2): ``components`` (digits 1-6) of the
        ``dependent_nodes`` follow the rigid motion of ``independent_node`` (node ids),
        u_d = u_i + theta_i x (x_d - x_i), theta_d = theta_i. ``name`` labels the RBE in
        messages (default "RBE2 k", k its number among the model's RBEs); returns k.
        See :mod:`fmbs.fe.rbe`."""
        from .rbe import RBE2, parse_components

        name = f"RBE2 {len(self.rbes)}" if name is None else str(name)
        ind, dep = self._rbe_nodes(name, independent_node, dependent_nodes, "independent",
                                   "dependent")
        comps = parse_components(components, f"{name}: components")
        self.rbes.append(RBE2(name, ind, dep, comps))
        return len(self.rbes) - 1

    def _rbe_nodes(self, name, center, others, center_role, others_role):
        """Mesh rows of an RBE's centre node and of its other nodes, checked: known ids, at
        least one other node, the centre not among them, none listed twice."""
        c = int(self.mesh.index([center], what=f"{name}: {center_role} node")[0])
        o = self.mesh.index(np.atleast_1d(others).ravel(), what=f"{name}: {others_role} node")
        if o.size == 0:
            raise ValueError(f"{name}: `{others_role}_nodes` must not be empty.")
        if c in o:
            raise ValueError(f"{name}: node {center} is both the {center_role} node and a "
                             f"{others_role} node.")
        uniq, counts = np.unique(o, return_counts=True)
        if np.any(counts > 1):
            raise ValueError(f"{name}: {others_role} node "
                             f"{self.mesh.node_ids[uniq[counts > 1][0]]} is listed twice.")
        return c, o

    def add_rbe3(self, reference_node, independent_nodes, weights=None, components="123456",
                 independent_components="123", *, name=None):
        """Weighted-average element (NASTRAN RBE3): ``components`` of ``reference_node``
        follow the weighted least-squares rigid fit of the ``independent_components`` of
        ``independent_nodes`` (node ids; one digit string for all or one per node) with
        ``weights`` (default 1 each). Returns the RBE number; see :mod:`fmbs.fe.rbe`."""
        from .rbe import RBE3, parse_components

        name = f"RBE3 {len(self.rbes)}" if name is None else str(name)
        ref, ind = self._rbe_nodes(name, reference_node, independent_nodes, "reference",
                                   "independent")
        w = np.ones(ind.size) if weights is None else np.asarray(weights, float)
        w = np.broadcast_to(w, (ind.size,)).copy() if w.ndim == 0 else w
        if w.shape != (ind.size,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
            raise ValueError(f"{name}: `weights` must be {ind.size} finite values > 0, "
                             f"got {weights!r}.")
        if isinstance(independent_components, (str, int)):
            independent_components = [independent_components] * ind.size
        if len(independent_components) != ind.size:
            raise ValueError(f"{name}: `independent_components` must be one digit string or "
                             f"{ind.size} of them.")
        icomps = tuple(parse_components(c, f"{name}: independent_components")
                       for c in independent_components)
        comps = parse_components(components, f"{name}: components")
        rbe = RBE3(name, ref, ind, w, comps, icomps)
        rbe.equations(self.mesh.nodes, self.mesh.node_ids)  # fails early on a singular fit
        self.rbes.append(rbe)
        return len(self.rbes) - 1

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
        """DOFs fixed by the user (``fix``)."""
        return np.array(sorted(NODAL_DOFS * n + c for n, cs in self.fixed.items() for c in cs),
                        dtype=int)

    def stiffened_dofs(self) -> np.ndarray:
        """Boolean (n_dofs,): DOFs that some element gives stiffness to, directly or through
        an RBE (RBE-dependent DOFs, and independent DOFs an element-stiffened dependent DOF
        depends on, such as those of an RBE2 independent node that no element uses)."""
        on = np.zeros((self.mesh.n_nodes, NODAL_DOFS), bool)
        for g in self.groups:
            on[np.ix_(np.unique(g.nodes), list(g.components))] = True
        if not self.rbes:
            return on.ravel()
        from .rbe import stiffened_through_rbes

        return stiffened_through_rbes(self, on.ravel())

    def unstiffened_dofs(self) -> np.ndarray:
        """DOFs no element stiffens (rotations of solid-only nodes), constrained automatically
        like NASTRAN's AUTOSPC; a point mass's rotary inertia on them is reported."""
        return np.flatnonzero(~self.stiffened_dofs())

    def free_dofs(self) -> np.ndarray:
        """DOFs neither fixed by the user, nor unstiffened, nor dependent in an RBE: the
        retained DOFs of :meth:`constraint_transform`."""
        out = np.union1d(self.fixed_dofs(), self.unstiffened_dofs())
        if self.rbes:
            from .rbe import mpc_map

            out = np.union1d(out, mpc_map(self)[0])
        return np.setdiff1d(np.arange(self.n_dofs), out)

    def constraint_transform(self, independent_nodes=None):
        """Sparse T (n_dofs, n_r) and the retained DOFs (n_r,) = :meth:`free_dofs`, with
        u = T u_r, K_r = T^T K T, M_r = T^T M T; combines the fixed, the unstiffened and the
        RBE-dependent DOFs. Column j is 1 at row ``retained[j]``. See :mod:`fmbs.fe.rbe`.

        ``independent_nodes`` (node ids): RBE3 reference nodes among them keep their DOFs
        independent (NASTRAN's UM): as many DOFs of that RBE3's independent nodes become
        dependent instead, so that the reference node can be an interface node."""
        from .rbe import constraint_transform

        keep = () if independent_nodes is None else self.mesh.index(
            np.atleast_1d(independent_nodes), what="independent node")
        return constraint_transform(self, keep)

    @property
    def is_constrained(self) -> bool:
        """True when the user fixed DOFs (modal analysis then expects no rigid modes)."""
        return bool(self.fixed)

    def dof_labels(self) -> list[str]:
        """Human-readable label of every global DOF, e.g. 'node 12 uz'."""
        return [f"node {nid} {name}" for nid in self.mesh.node_ids for name in DOF_NAMES]

    def element_name(self, group: ElementGroup, e: int) -> str:
        """Message label of local element e of ``group``, e.g. 'quad4 element 7 (nodes 1-2-5-4)'."""
        ids = "-".join(str(i) for i in self.mesh.node_ids[group.nodes[e]])
        return f"{group.kind} element {group.first_element + e} (nodes {ids})"

    def check(self):
        """Validate the model; raises ValueError naming the offending element or node."""
        if not self.groups:
            raise ValueError("the model has no elements; add beams, shells or solids.")
        x = self.mesh.nodes
        for g in self.groups:
            g.check(x, lambda e, g=g: self.element_name(g, e))
        if self.rbes:
            from .rbe import mpc_map

            mpc_map(self)  # dependent twice, dependent and fixed, singular RBE3 fit
        connected = np.zeros(self.mesh.n_nodes, bool)
        for g in self.groups:
            connected[g.nodes.ravel()] = True
        for rbe in self.rbes:
            connected[rbe.nodes] = True
        for i in np.flatnonzero(~connected):
            if len(self.fixed.get(int(i), ())) < NODAL_DOFS:
                raise ValueError(f"node {self.mesh.node_ids[i]} is not connected to any "
                                 "element; connect it or fix all six DOFs ('123456').")
        stiff = self.stiffened_dofs().reshape(-1, NODAL_DOFS)
        for pm in self.point_masses:
            if np.any(pm.inertia != 0) and not np.all(stiff[pm.node, 3:]):
                raise ValueError(f"point mass at node {self.mesh.node_ids[pm.node]} has rotary "
                                 "inertia but no element stiffens that node's rotations.")

    def element_matrices(self):
        """Per group: global-axes element matrices (n_el, m, m) for K and M and their DOFs."""
        self.check()
        return [g.matrices(self.mesh.nodes) for g in self.groups]

    def assemble(self):
        """Global sparse CSR stiffness K and mass M (all DOFs, before constraints)."""
        K = sp.csr_matrix((self.n_dofs, self.n_dofs))
        M = sp.csr_matrix((self.n_dofs, self.n_dofs))
        for Ke, Me, dofs in self.element_matrices():
            K = K + assemble(self.n_dofs, dofs, Ke)
            M = M + assemble(self.n_dofs, dofs, Me)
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

    def geometric_stiffness(self, u):
        """Global sparse CSR geometric (initial-stress) stiffness Kg(u) (n_dofs, n_dofs), all
        DOFs before constraints, of the pre-stress of the linear static displacements u
        (n_dofs,), summed over the element groups (springs add nothing, point masses are
        ignored; apply RBE transforms as for K: T^T Kg T).

        Convention (every element kind, see :class:`ElementGroup`): Kg is linear in u,
        symmetric, positive semi-definite for tension; the linearised buckling load factors
        of the reference load that produced u are the eigenvalues lambda of
        K phi = -lambda Kg(u) phi on the free DOFs.
        """
        u = np.asarray(u, float)
        if u.shape != (self.n_dofs,):
            raise ValueError(f"`u` must have shape ({self.n_dofs},), got {u.shape}.")
        if not np.all(np.isfinite(u)):
            raise ValueError("`u` must be finite.")
        self.check()
        Kg = sp.csr_matrix((self.n_dofs, self.n_dofs))
        for g in self.groups:
            Kge, dofs = g.geometric_stiffness(self.mesh.nodes, u)
            Kg = Kg + assemble(self.n_dofs, dofs, Kge)
        return Kg

    def modal(self, n_modes, *, shift=None):
        """Assemble and run :func:`fmbs.fe.modal.modal_analysis` with this model's BCs
        (and RBEs, through :meth:`constraint_transform`); mode shapes are full DOF vectors."""
        from .modal import modal_analysis

        K, M = self.assemble()
        if self.rbes:
            T, free = self.constraint_transform()
            return modal_analysis(K, M, n_modes, transform=T, free_dofs=free, shift=shift,
                                  dof_labels=self.dof_labels(),
                                  allow_rigid=not self.is_constrained)
        free = self.free_dofs()
        return modal_analysis(K, M, n_modes,
                              free_dofs=free if free.size < self.n_dofs else None,
                              shift=shift, dof_labels=self.dof_labels(),
                              allow_rigid=not self.is_constrained)


def _check_material(material):
    if not isinstance(material, IsotropicMaterial):
        raise TypeError("`material` must be an IsotropicMaterial, "
                        f"got {type(material).__name__}.")
