"""Mesh geometry (nodes, element blocks) and the interface every element group offers: what
``mesh.FEModel`` and the element modules (beam via ``mesh.BeamGroup``, shell, solid, spring)
share.

Every node carries 6 DOFs in global axes, ordered (ux, uy, uz, rx, ry, rz); the global DOF
index of component c of the node at row i of ``Mesh.nodes`` is ``6 i + c``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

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


class ElementGroup:
    """Elements of one kind sharing their properties; the interface every element kind offers.

    Subclasses set ``kind`` (a short name used in messages, e.g. "beam", "quad4", "hex8"),
    ``nodes`` (n_el, k) mesh row indices, ``first_element`` (the model-wide number of the first
    element) and implement:

    - ``check(x, name)``: raise ValueError for bad elements (zero area or volume, inverted,
      bad properties); ``name(e)`` gives the message label of local element e;
    - ``matrices(x)``: element stiffness and mass (n_el, m, m) in global axes and their global
      DOFs (n_el, m), numbered 6 per node (``NODAL_DOFS * node + component``);
    - ``components``: the nodal DOF components (0-5) the elements give stiffness to; a DOF no
      element stiffens is constrained automatically (NASTRAN's AUTOSPC), e.g. the rotations
      of nodes that only solids use;
    - optionally ``stresses(x, u)``: stress results for global displacements u (n_dofs,);
    - ``geometric_stiffness(x, u)``: the geometric (initial-stress) stiffness, see below.

    Geometric stiffness, one convention for every kind: ``geometric_stiffness(x, u)`` returns
    ``(Kg_e, dofs)``, Kg_e (n_el, m, m) in global axes and its global DOFs (n_el, m), the
    initial-stress stiffness of the elements pre-stressed by the stresses of the linear static
    displacements u (n_dofs,), Kg = int G^T sigma(u) G dV (the second variation of the
    Green-Lagrange strain energy of the pre-stress; Cook, Malkus, Plesha & Witt, *Concepts and
    Applications of Finite Element Analysis*, 4th ed., 2002, ch. 18; Bathe, *Finite Element
    Procedures*, 1996, §6.2-6.3). Kg is symmetric and linear in u; tension stiffens (Kg is
    positive semi-definite when all principal pre-stresses are >= 0). The linearised buckling
    load factor of a reference load with static response u is the smallest lambda > 0 of
    (K + lambda Kg(u)) phi = 0, i.e. K phi = -lambda Kg(u) phi (a compressive u gives a
    negative Kg and lambda > 0). Rigid translations give Kg r = 0.
    """

    kind = "element"
    components = tuple(range(NODAL_DOFS))
    nodes: np.ndarray
    first_element: int

    @property
    def n_elements(self) -> int:
        return len(self.nodes)

    def check(self, x, name):
        raise NotImplementedError

    def matrices(self, x):
        raise NotImplementedError

    def geometric_stiffness(self, x, u):
        """Geometric stiffness (n_el, m, m) in global axes and its DOFs (n_el, m) for the
        pre-stress of the global displacements u (n_dofs,); convention: class docstring."""
        raise NotImplementedError(f"geometric stiffness is not implemented for {self.kind} "
                                  "elements.")

    def element_dofs(self):
        """Global DOFs (n_el, 6 k) of all six components of every element node."""
        n, k = self.nodes.shape
        return (NODAL_DOFS * self.nodes[:, :, None] + np.arange(NODAL_DOFS)).reshape(n, -1)
