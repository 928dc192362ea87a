"""Linear springs between two nodes or from a node to ground (NASTRAN CELAS-like), per global
DOF component, evaluated in batches.

A spring acts on each global component c = 0..5 (ux, uy, uz, rx, ry, rz) separately with
stiffness k_c [N/m for translations, N m/rad for rotations]:

- node-to-node (nodes a, b): force k_c (u_bc - u_ac) on node a and its opposite on node b,
  element stiffness k_c [[1, -1], [-1, 1]] on DOFs (6 a + c, 6 b + c);
- grounded (node a): stiffness k_c on DOF 6 a + c.

The springs act in global axes between the components themselves: there are no moment-arm
terms, so a translational spring between two distinct (non-coincident) nodes does not
couple translations to rotations and a node-to-node spring is only rotation-invariant
when its nodes coincide (like NASTRAN CELAS/CBUSH without an offset). Springs have no mass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import NODAL_DOFS, ElementGroup

__all__ = ["SpringGroup"]


@dataclass(frozen=True)
class SpringGroup(ElementGroup):
    """Springs ``nodes`` (n, 2) node-to-node or (n, 1) grounded (mesh row indices) with
    stiffness ``k`` (n, 6) per global component.

    ``components`` are those with nonzero stiffness in some spring of the group (FEModel
    treats them as stiffened at every node of the group; see the module notes).
    """

    nodes: np.ndarray
    k: np.ndarray
    first_element: int

    kind = "spring"

    def __post_init__(self):
        nodes = np.asarray(self.nodes)
        if nodes.ndim != 2 or nodes.shape[1] not in (1, 2) or not np.issubdtype(
                nodes.dtype, np.integer):
            raise ValueError(f"spring `nodes` must be an integer array (n, 2) or (n, 1), got "
                             f"shape {nodes.shape} and dtype {nodes.dtype}.")
        k = np.asarray(self.k, dtype=float)
        if k.shape != (len(nodes), NODAL_DOFS):
            raise ValueError(f"spring stiffness `k` must have shape ({len(nodes)}, 6), "
                             f"got {k.shape}.")
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "k", k)

    @property
    def grounded(self) -> bool:
        return self.nodes.shape[1] == 1

    @property
    def components(self):
        on = np.any(self.k != 0, axis=0)
        return tuple(int(c) for c in np.flatnonzero(on)) if on.any() else tuple(
            range(NODAL_DOFS))

    def check(self, x, name):
        bad = ~np.all(np.isfinite(self.k), axis=1) | np.any(self.k < 0, axis=1)
        if np.any(bad):
            e = int(np.argmax(bad))
            raise ValueError(f"{name(e)}: stiffness {self.k[e].tolist()} must be finite and "
                             ">= 0.")
        zero = np.all(self.k == 0, axis=1)
        if np.any(zero):
            e = int(np.argmax(zero))
            raise ValueError(f"{name(e)}: all six stiffnesses are zero.")
        if not self.grounded:
            same = self.nodes[:, 0] == self.nodes[:, 1]
            if np.any(same):
                e = int(np.argmax(same))
                raise ValueError(f"{name(e)} connects a node to itself; use a grounded "
                                 "spring (one node) instead.")

    def matrices(self, x):
        n = len(self.nodes)
        diag = np.einsum("ec,cd->ecd", self.k, np.eye(NODAL_DOFS))  # (n, 6, 6)
        if self.grounded:
            K = diag
        else:
            K = np.einsum("ab,ecd->eacbd", np.array([[1.0, -1.0], [-1.0, 1.0]]),
                          diag).reshape(n, 2 * NODAL_DOFS, 2 * NODAL_DOFS)
        return K, np.zeros_like(K), self.element_dofs()

    def geometric_stiffness(self, x, u):
        """Zero geometric stiffness (n, m, m) and the DOFs: the springs act between global
        components without a length or direction, so their force does not rotate with the
        nodes (no initial-stress stiffness)."""
        m = NODAL_DOFS * self.nodes.shape[1]
        return np.zeros((len(self.nodes), m, m)), self.element_dofs()

    def forces(self, u):
        """Spring forces (n, 6) [N, N m] in global axes for global displacements u (n_dofs,),
        positive in tension: k_c (u_b - u_a) node-to-node (the force on node a; node b gets
        the opposite), k_c u_a grounded (the node gets the opposite)."""
        u = np.asarray(u, float).reshape(-1, NODAL_DOFS)
        if self.grounded:
            return self.k * u[self.nodes[:, 0]]
        return self.k * (u[self.nodes[:, 1]] - u[self.nodes[:, 0]])
