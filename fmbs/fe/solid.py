"""Solid elements: 8-node hexahedron (hex8) and 10-node tetrahedron (tet10), evaluated in batches.

Nodes carry the three translations (ux, uy, uz) only; ``components = (0, 1, 2)``, so
:class:`~fmbs.fe.mesh.FEModel` constrains the rotations of nodes that only solids use.

Node order
----------
NASTRAN CHEXA / CTETRA order, which is also VTK's (VTK_HEXAHEDRON = 12,
VTK_QUADRATIC_TETRA = 24):

- hex8: G1-G4 one face, G5-G8 the opposite face with G(i+4) opposite G(i). In the parent
  cube [-1, 1]^3 the nodes are at ``HEX8_NODES``: (-1,-1,-1), (1,-1,-1), (1,1,-1), (-1,1,-1),
  then the same at zeta = +1. Positive volume needs G1-G2-G3-G4 counter-clockwise seen
  from G5 (right-handed).
- tet10: corners G1-G4 (G1-G2-G3 counter-clockwise seen from G4), then the mid-side nodes
  of edges 1-2, 2-3, 3-1, 1-4, 2-4, 3-4 (VTK: 0-1, 1-2, 2-0, 0-3, 1-3, 2-3).

Formulations
------------
- ``hex8`` / ``"incompatible"`` (default): trilinear isoparametric hexahedron with the three
  Wilson incompatible bubble modes 1 - xi^2, 1 - eta^2, 1 - zeta^2 per displacement
  component [1]_, their derivatives taken with the Jacobian at the element centre and scaled
  by det J0 / det J (Taylor, Beresford & Wilson [2]_), so that they integrate to zero strain
  and the element passes the patch test on distorted meshes. The 9 internal DOFs are
  condensed statically per element. Bending of rectangular elements is exact, without the
  shear locking of the plain trilinear element.
- ``hex8`` / ``"full"``: plain trilinear hexahedron, 2x2x2 Gauss (locks in bending).
- ``tet10``: quadratic tetrahedron, 4-point rule for the stiffness (degree 2, exact for
  straight-sided elements) [3]_.

Stiffness integration: 2x2x2 Gauss (hex8), 4-point (tet10). The consistent mass uses 3x3x3
Gauss (hex8; exact for any trilinear geometry) and a 27-point Stroud conical-product rule
(tet10; degree 5, positive weights [4]_; exact for straight-sided elements).

Geometric stiffness (``SolidGroup.geometric_stiffness``): the Cauchy stress sigma (3 x 3)
of u at the stiffness Gauss points (for incompatible-mode hex8 including the recovered
internal modes, as in ``stresses``) gives ``Kg = int G^T sigma G dV`` with G = dN/dx (3, k)
the gradients of the nodal shape functions, the same matrix for each displacement component
(Bathe, *Finite Element Procedures*, 1996, §6.3.2, the initial-stress matrix K_NL; Cook,
Malkus, Plesha & Witt, 2002, §18.6). The incompatible modes themselves do not enter Kg
(only the nodal, compatible displacements are varied). Same rule as the stiffness.

Stresses are evaluated at the stiffness Gauss points and extrapolated to the element nodes:
trilinear extrapolation from the 2x2x2 points (hex8), linear from the 4 points to the corners
and mid-side values as the mean of the edge's corners (tet10). Voigt order
(xx, yy, zz, xy, yz, xz), engineering shear strains, global axes, Pa.

References
----------
.. [1] E. L. Wilson, R. L. Taylor, W. P. Doherty, J. Ghaboussi, "Incompatible displacement
   models", in *Numerical and Computer Methods in Structural Mechanics*, Academic Press,
   1973, pp. 43-57.
.. [2] R. L. Taylor, P. J. Beresford, E. L. Wilson, "A non-conforming element for stress
   analysis", Int. J. Numer. Meth. Engng 10, 1211-1219, 1976.
.. [3] O. C. Zienkiewicz, R. L. Taylor, J. Z. Zhu, *The Finite Element Method: Its Basis and
   Fundamentals*, 7th ed., Elsevier, 2013, §6.3 and §6.9 (Table 6.3).
.. [4] A. H. Stroud, *Approximate Calculation of Multiple Integrals*, Prentice-Hall, 1971,
   §2.4 (conical product rules with Gauss-Jacobi points).
"""

from __future__ import annotations

import itertools
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.special import roots_jacobi

from .base import NODAL_DOFS, ElementBlock, ElementGroup, Mesh
from .material import IsotropicMaterial

__all__ = ["FORMULATIONS", "HEX8_NODES", "SolidGroup", "box_mesh", "elasticity_matrix",
           "hex8_shape", "tet10_shape"]

FORMULATIONS = ("incompatible", "full")

#: Two nodes of one element closer than this times the element size count as coincident;
#: a volume below this times size^3 counts as zero.
DEGENERATE_RTOL = 1e-8
#: Largest allowed distance of a tet10 mid-side node from the midpoint of its straight edge,
#: relative to the edge length (0.25 admits quarter-point crack-tip elements).
MIDSIDE_MAX_OFFSET = 0.3

HEX8_NODES = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                       [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], dtype=float)
#: tet10 mid-side nodes 5-10: corner pairs (0-based).
TET10_EDGES = np.array([[0, 1], [1, 2], [2, 0], [0, 3], [1, 3], [2, 3]])
#: tet10 corners in the parent coordinates (xi, eta, zeta) = (L2, L3, L4).
TET_CORNERS = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)


# ------------------------------------------------------------------------ shape functions
def hex8_shape(xi):
    """Trilinear shape functions N (g, 8) and parent derivatives dN/dxi (g, 8, 3) at xi (g, 3)."""
    xi = np.atleast_2d(xi)
    f = 1.0 + xi[:, None, :] * HEX8_NODES[None]  # (g, 8, 3) factors (1 + xi_i xi_ai)
    N = 0.125 * f.prod(axis=2)
    dN = np.empty(f.shape)
    dN[..., 0] = 0.125 * HEX8_NODES[:, 0] * f[..., 1] * f[..., 2]
    dN[..., 1] = 0.125 * HEX8_NODES[:, 1] * f[..., 0] * f[..., 2]
    dN[..., 2] = 0.125 * HEX8_NODES[:, 2] * f[..., 0] * f[..., 1]
    return N, dN


def tet10_shape(xi):
    """Quadratic tetrahedron shape functions N (g, 10) and dN/dxi (g, 10, 3) at xi (g, 3),
    xi = (L2, L3, L4) the volume coordinates of corners 2-4, L1 = 1 - xi - eta - zeta."""
    xi = np.atleast_2d(xi)
    g = len(xi)
    L = np.column_stack([1.0 - xi.sum(axis=1), xi])  # (g, 4)
    dL = np.vstack([-np.ones(3), np.eye(3)])  # (4, 3): dL_i / dxi_j
    N = np.empty((g, 10))
    dN = np.empty((g, 10, 3))
    N[:, :4] = L * (2.0 * L - 1.0)
    dN[:, :4] = (4.0 * L - 1.0)[:, :, None] * dL[None]
    a, b = TET10_EDGES[:, 0], TET10_EDGES[:, 1]
    N[:, 4:] = 4.0 * L[:, a] * L[:, b]
    dN[:, 4:] = 4.0 * (L[:, a, None] * dL[b][None] + L[:, b, None] * dL[a][None])
    return N, dN


# ------------------------------------------------------------------------ quadrature rules
def gauss_hex(n):
    """n x n x n Gauss-Legendre points (g, 3) and weights (g,) on [-1, 1]^3.

    For n = 2 the points are ordered like the hex8 nodes (point g next to node g).
    """
    if n == 2:
        return HEX8_NODES / np.sqrt(3.0), np.ones(8)
    x, w = np.polynomial.legendre.leggauss(n)
    pts = np.array(list(itertools.product(x, x, x)))[:, ::-1]
    wts = np.array([a * b * c for a, b, c in itertools.product(w, w, w)])
    return pts, wts


#: Degree-2 4-point rule on the unit tetrahedron (volume 1/6), Zienkiewicz et al. Table 6.3.
_TET4_A, _TET4_B = 0.5854101966249685, 0.1381966011250105


def gauss_tet4():
    """4-point degree-2 rule: points (4, 3) in (L2, L3, L4), weights summing to 1/6.

    Point g lies nearest corner g (its volume coordinate L_g = a)."""
    L = np.full((4, 4), _TET4_B)
    np.fill_diagonal(L, _TET4_A)
    return L[:, 1:].copy(), np.full(4, 1.0 / 24.0)


def conical_tet(n):
    """Stroud conical-product rule on the unit tetrahedron, n^3 points, degree 2n - 1,
    positive weights: Gauss-Jacobi points (weights (1-u)^2, (1-v)) and Gauss-Legendre (w)
    under xi = u, eta = (1 - u) v, zeta = (1 - u)(1 - v) w."""
    def on01(alpha):
        x, w = roots_jacobi(n, alpha, 0.0)
        return 0.5 * (x + 1.0), w / 2.0 ** (alpha + 1)

    u, wu = on01(2.0)
    v, wv = on01(1.0)
    s, ws = on01(0.0)
    U, V, S = (a.ravel() for a in np.meshgrid(u, v, s, indexing="ij"))
    W = np.einsum("i,j,k->ijk", wu, wv, ws).ravel()
    pts = np.column_stack([U, (1 - U) * V, (1 - U) * (1 - V) * S])
    return pts, W


# ------------------------------------------------------------------------ material, kinematics
def elasticity_matrix(E, nu):
    """Isotropic 6x6 elasticity matrix for Voigt stresses (xx, yy, zz, xy, yz, xz) and
    engineering strains (gamma_xy = 2 eps_xy, ...)."""
    lam = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    G = E / (2.0 * (1.0 + nu))
    D = np.zeros((6, 6))
    D[:3, :3] = lam
    D[:3, :3] += 2.0 * G * np.eye(3)
    D[3:, 3:] = G * np.eye(3)
    return D


def jacobians(dN, X):
    """J[e, g, i, j] = d x_j / d xi_i (n_el, g, 3, 3) from dN/dxi (g, k, 3) and the element
    coordinates X (n_el, k, 3)."""
    return np.einsum("gai,eaj->egij", dN, X)


def strain_displacement(dNdx):
    """B (..., 6, 3k) from shape-function gradients dN/dx (..., k, 3); DOFs node-major (3a + c)."""
    shape = dNdx.shape[:-2]
    k = dNdx.shape[-2]
    B = np.zeros(shape + (6, k, 3))
    gx, gy, gz = dNdx[..., 0], dNdx[..., 1], dNdx[..., 2]
    B[..., 0, :, 0] = gx
    B[..., 1, :, 1] = gy
    B[..., 2, :, 2] = gz
    B[..., 3, :, 0] = gy
    B[..., 3, :, 1] = gx
    B[..., 4, :, 1] = gz
    B[..., 4, :, 2] = gy
    B[..., 5, :, 0] = gz
    B[..., 5, :, 2] = gx
    return B.reshape(shape + (6, 3 * k))


def integrate_btdb(wdet, B1, D, B2):
    """sum_g wdet[e, g] B1[e, g]^T D B2[e, g] (n_el, m1, m2), as one batched matmul (an
    einsum over e, g, i, j is ~5x slower here)."""
    n, g, _, m1 = B1.shape
    DB2 = (D @ B2).reshape(n, 6 * g, -1)
    W = (B1 * wdet[:, :, None, None]).reshape(n, 6 * g, m1)
    return W.transpose(0, 2, 1) @ DB2


def _extrapolation_hex8():
    """(8, 8): nodal values from the 2x2x2 Gauss values by the trilinear fit through them."""
    N, _ = hex8_shape(HEX8_NODES * np.sqrt(3.0))
    return N


def _extrapolation_tet10():
    """(10, 4): corner values from the linear fit through the 4 Gauss points; mid-side
    values the mean of their corners."""
    pts, _ = gauss_tet4()
    L = np.column_stack([1.0 - pts.sum(axis=1), pts])  # (gp, corner)
    C = np.linalg.inv(L)  # corner values = C @ gauss values
    return np.vstack([C, 0.5 * (C[TET10_EDGES[:, 0]] + C[TET10_EDGES[:, 1]])])


# ------------------------------------------------------------------------ the element group
@dataclass(frozen=True)
class SolidGroup(ElementGroup):
    """Hex8 or tet10 solids sharing one material; ``nodes`` (n_el, 8 | 10) mesh row indices.

    ``formulation`` applies to hex8: "incompatible" (default, Taylor-Beresford-Wilson
    incompatible modes) or "full" (plain 2x2x2 Gauss); tet10 ignores it. See the module
    docstring for the node order and the integration rules.
    """

    nodes: np.ndarray
    material: IsotropicMaterial
    first_element: int
    formulation: str = "incompatible"

    components = (0, 1, 2)

    def __post_init__(self):
        nodes = np.asarray(self.nodes)
        if nodes.ndim != 2 or nodes.shape[1] not in (8, 10) or not np.issubdtype(
                nodes.dtype, np.integer):
            raise ValueError(f"`nodes` must be an integer array (n, 8) or (n, 10), got shape "
                             f"{nodes.shape} and dtype {nodes.dtype}.")
        if not isinstance(self.material, IsotropicMaterial):
            raise TypeError("`material` must be an IsotropicMaterial, "
                            f"got {type(self.material).__name__}.")
        if self.formulation not in FORMULATIONS:
            raise ValueError(f"`formulation` must be one of {FORMULATIONS}, "
                             f"got {self.formulation!r}.")
        if nodes.shape[1] == 10 and self.formulation != "incompatible":
            warnings.warn(f"`formulation` {self.formulation!r} applies to hex8 only; "
                          "ignored for tet10.", stacklevel=3)
        object.__setattr__(self, "nodes", nodes)

    @property
    def kind(self) -> str:
        return "hex8" if self.nodes.shape[1] == 8 else "tet10"

    @property
    def incompatible(self) -> bool:
        return self.kind == "hex8" and self.formulation == "incompatible"

    def dofs(self):
        """Translational global DOFs (n_el, 3 k): ``6 node + c``, node-major, c = 0, 1, 2."""
        n, k = self.nodes.shape
        return (NODAL_DOFS * self.nodes[:, :, None] + np.arange(3)).reshape(n, 3 * k)

    # -- rules
    def _stiffness_rule(self):
        return gauss_hex(2) if self.kind == "hex8" else gauss_tet4()

    def _mass_rule(self):
        return gauss_hex(3) if self.kind == "hex8" else conical_tet(3)

    def _shape(self, xi):
        return hex8_shape(xi) if self.kind == "hex8" else tet10_shape(xi)

    # -- kernel
    def _kinematics(self, x):
        """Gauss-point data of the stiffness rule for all elements: weights * det J (n_el, g),
        B (n_el, g, 6, 3k), the incompatible-mode B (n_el, g, 6, 9) or None, and the
        physical Gauss points (n_el, g, 3)."""
        X = x[self.nodes]
        pts, w = self._stiffness_rule()
        N, dN = self._shape(pts)
        J = jacobians(dN, X)
        detJ = np.linalg.det(J)
        dNdx = np.einsum("egji,gai->egaj", np.linalg.inv(J), dN)
        B = strain_displacement(dNdx)
        Ba = None
        if self.incompatible:
            _, dN0 = hex8_shape(np.zeros((1, 3)))
            J0 = jacobians(dN0, X)[:, 0]
            detJ0 = np.linalg.det(J0)
            dP = np.zeros((len(pts), 3, 3))  # d(1 - xi_m^2)/dxi_i = -2 xi_m delta_mi
            dP[:, [0, 1, 2], [0, 1, 2]] = -2.0 * pts
            dPdx = np.einsum("eji,gai,eg->egaj", np.linalg.inv(J0), dP,
                             detJ0[:, None] / detJ)
            Ba = strain_displacement(dPdx)
        return w * detJ, B, Ba, np.einsum("ga,eaj->egj", N, X)

    def _stiffness_blocks(self, wdet, B, Ba):
        D = elasticity_matrix(self.material.E, self.material.nu)
        K = integrate_btdb(wdet, B, D, B)
        if Ba is None:
            return K, None, None
        return K, integrate_btdb(wdet, B, D, Ba), integrate_btdb(wdet, Ba, D, Ba)

    def stiffness(self, x):
        """Element stiffness (n_el, 3k, 3k) in global axes (internal modes condensed)."""
        K, Kua, Kaa = self._stiffness_blocks(*self._kinematics(x)[:3])
        if Kua is not None:
            K = K - Kua @ np.linalg.solve(Kaa, Kua.transpose(0, 2, 1))
            K = 0.5 * (K + K.transpose(0, 2, 1))
        return K

    def mass(self, x):
        """Consistent element mass (n_el, 3k, 3k)."""
        X = x[self.nodes]
        pts, w = self._mass_rule()
        N, dN = self._shape(pts)
        detJ = np.linalg.det(jacobians(dN, X))
        Mn = self.material.rho * np.einsum("eg,ga,gb->eab", w * detJ, N, N)
        n, k, _ = Mn.shape
        return np.einsum("eab,ij->eaibj", Mn, np.eye(3)).reshape(n, 3 * k, 3 * k)

    def volumes(self, x):
        """Element volumes (n_el,) [m^3], negative for inverted elements (stiffness rule:
        exact for trilinear hexahedra and straight-sided tetrahedra)."""
        pts, w = self._stiffness_rule()
        return np.einsum("g,eg->e", w, self._det_jacobian(x[self.nodes], pts))

    def matrices(self, x):
        return self.stiffness(x), self.mass(x), self.dofs()

    # -- checks
    def check(self, x, name):
        X = x[self.nodes]
        n, k, _ = X.shape
        dist = np.linalg.norm(X[:, :, None] - X[:, None], axis=-1)  # (n, k, k)
        h = dist.max(axis=(1, 2))
        iu = np.triu_indices(k, 1)
        close = dist[:, iu[0], iu[1]] <= DEGENERATE_RTOL * h[:, None]
        if np.any(close):
            e = int(np.argmax(close.any(axis=1)))
            j = int(np.argmax(close[e]))
            raise ValueError(f"{name(e)} is degenerate: its nodes {iu[0][j] + 1} and "
                             f"{iu[1][j] + 1} (connectivity positions) coincide.")
        if self.kind == "tet10":
            a, b = X[:, TET10_EDGES[:, 0]], X[:, TET10_EDGES[:, 1]]
            length = np.linalg.norm(b - a, axis=-1)
            off = np.linalg.norm(X[:, 4:] - 0.5 * (a + b), axis=-1) / length
            bad = off > MIDSIDE_MAX_OFFSET
            if np.any(bad):
                e = int(np.argmax(bad.any(axis=1)))
                j = int(np.argmax(bad[e]))
                raise ValueError(f"{name(e)}: mid-side node {j + 5} lies {off[e, j]:.2f} edge "
                                 f"lengths from the midpoint of edge {TET10_EDGES[j, 0] + 1}-"
                                 f"{TET10_EDGES[j, 1] + 1} (limit {MIDSIDE_MAX_OFFSET}).")
        vol = self.volumes(x)
        small = np.abs(vol) <= DEGENERATE_RTOL * h**3
        if np.any(small):
            e = int(np.argmax(small))
            raise ValueError(f"{name(e)} is degenerate: zero volume ({vol[e]:.3g} m^3).")
        if np.any(vol < 0):
            e = int(np.argmax(vol < 0))
            raise ValueError(f"{name(e)} is inverted: negative volume ({vol[e]:.3g} m^3); "
                             "check the node order (NASTRAN/VTK).")
        corners = HEX8_NODES if self.kind == "hex8" else TET_CORNERS
        for where, xi in (("Gauss point", self._stiffness_rule()[0]), ("corner node", corners)):
            detJ = self._det_jacobian(X, xi)
            bad = detJ <= DEGENERATE_RTOL * h[:, None] ** 3
            if np.any(bad):
                e = int(np.argmax(bad.any(axis=1)))
                g = int(np.argmax(bad[e]))
                raise ValueError(f"{name(e)} is inverted or too distorted: Jacobian "
                                 f"determinant {detJ[e, g]:.3g} <= 0 at {where} {g + 1}.")

    def _det_jacobian(self, X, xi):
        return np.linalg.det(jacobians(self._shape(xi)[1], X))

    def _gauss_stresses(self, kin, u):
        """Voigt stresses (n_el, g, 6) at the stiffness Gauss points from the kinematics
        ``kin`` of :meth:`_kinematics` and global displacements u, internal modes recovered."""
        u = np.asarray(u, float)
        if u.ndim != 1 or u.size % NODAL_DOFS or u.size < NODAL_DOFS * (self.nodes.max() + 1):
            raise ValueError(f"`u` must be a global displacement vector (6 n_nodes,), "
                             f"got shape {u.shape}.")
        wdet, B, Ba, _ = kin
        ue = u[self.dofs()]
        strain = np.einsum("egia,ea->egi", B, ue)
        if Ba is not None:
            _, Kua, Kaa = self._stiffness_blocks(wdet, B, Ba)
            alpha = -np.linalg.solve(Kaa, np.einsum("eab,ea->eb", Kua, ue)[..., None])[..., 0]
            strain = strain + np.einsum("egia,ea->egi", Ba, alpha)
        return strain @ elasticity_matrix(self.material.E, self.material.nu).T

    def geometric_stiffness(self, x, u):
        """Geometric stiffness (n_el, 3k, 3k) in global axes and the translational DOFs
        (n_el, 3k) of the stresses of the global displacements u (6 n_nodes,):
        int G^T sigma G dV per component (module docstring; sign convention:
        :class:`~fmbs.fe.mesh.ElementGroup`)."""
        kin = self._kinematics(x)
        sv = self._gauss_stresses(kin, u)
        wdet, B = kin[0], kin[1]
        # the shape-function gradients dN/dx (n_el, g, k, 3) are the diagonal rows of B
        G = np.stack([B[..., 0, 0::3], B[..., 1, 1::3], B[..., 2, 2::3]], axis=-1)
        sigma = sv[..., [[0, 3, 5], [3, 1, 4], [5, 4, 2]]]  # (n_el, g, 3, 3)
        S = np.einsum("eg,egai,egij,egbj->eab", wdet, G, sigma, G, optimize=True)
        S = 0.5 * (S + S.transpose(0, 2, 1))
        n, k, _ = S.shape
        Kg = np.einsum("eab,ij->eaibj", S, np.eye(3)).reshape(n, 3 * k, 3 * k)
        return Kg, self.dofs()

    # -- results
    def stresses(self, x, u):
        """Stresses for global displacements u (6 n_nodes,).

        Returns a dict: "points" (n_el, g, 3) Gauss points, "stress" (n_el, g, 6) there,
        "nodal" (n_el, k, 6) extrapolated to the element nodes (see the module docstring),
        in global axes, Voigt order (xx, yy, zz, xy, yz, xz), Pa. For incompatible-mode
        hex8 the condensed internal modes are recovered and included in the strain.
        """
        kin = self._kinematics(x)
        points = kin[3]
        stress = self._gauss_stresses(kin, u)
        E = _extrapolation_hex8() if self.kind == "hex8" else _extrapolation_tet10()
        return {"points": points, "stress": stress,
                "nodal": np.einsum("ag,egi->eai", E, stress)}


# ------------------------------------------------------------------------ structured meshes
def _kuhn_tets():
    """Six positively oriented tetrahedra of the unit cube sharing the diagonal 000-111
    (Kuhn/Freudenthal split; conforming between translated cubes); corners as bit vectors."""
    tets = []
    for perm in itertools.permutations(range(3)):
        v = [np.zeros(3, int)]
        for axis in perm:
            v.append(v[-1] + np.eye(3, dtype=int)[axis])
        if np.linalg.det(np.array([v[1] - v[0], v[2] - v[0], v[3] - v[0]])) < 0:
            v[1], v[2] = v[2], v[1]
        tets.append(np.array(v))
    return np.array(tets)  # (6, 4, 3)


def box_mesh(lx, ly, lz, nx, ny, nz, kind="hex8", *, origin=(0.0, 0.0, 0.0), first_id=1):
    """Structured solid mesh of the box [0, lx] x [0, ly] x [0, lz] (+ ``origin``).

    ``kind="hex8"``: nx ny nz hexahedra on the (nx+1)(ny+1)(nz+1) grid of nodes.
    ``kind="tet10"``: each grid cell split into 6 tetrahedra around its diagonal from the
    low to the high corner (Kuhn split, conforming); the nodes are the (2nx+1)(2ny+1)(2nz+1)
    half-step grid (corners, edge, face and cell midpoints, all used).

    Node ids run from ``first_id`` with the x index fastest, then y, then z; the grid index
    (i, j, k) of node id n follows from ``np.unravel_index(n - first_id, shape, order="F")``.
    Returns a :class:`~fmbs.fe.mesh.Mesh` with one ElementBlock "solid" of that kind.
    """
    for nm, v in (("nx", nx), ("ny", ny), ("nz", nz)):
        if int(v) != v or v < 1:
            raise ValueError(f"`{nm}` must be a positive integer, got {v!r}.")
    for nm, v in (("lx", lx), ("ly", ly), ("lz", lz)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"`{nm}` must be finite and > 0, got {v!r}.")
    if kind not in ("hex8", "tet10"):
        raise ValueError(f"`kind` must be 'hex8' or 'tet10', got {kind!r}.")
    nx, ny, nz = int(nx), int(ny), int(nz)
    r = 1 if kind == "hex8" else 2  # grid points per cell edge
    shape = (r * nx + 1, r * ny + 1, r * nz + 1)
    axes = [np.linspace(0.0, length, m) for length, m in zip((lx, ly, lz), shape)]
    gx, gy, gz = np.meshgrid(*axes, indexing="ij")
    nodes = np.column_stack([a.ravel(order="F") for a in (gx, gy, gz)])
    nodes = nodes + np.asarray(origin, float)
    ids = np.arange(first_id, first_id + len(nodes))

    def nid(ijk):
        return np.ravel_multi_index(tuple(np.moveaxis(ijk, -1, 0)), shape, order="F") + first_id

    cells = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"),
                     axis=-1).transpose(2, 1, 0, 3).reshape(-1, 3) * r  # low corners, x fastest
    if kind == "hex8":
        local = ((HEX8_NODES + 1) / 2).astype(int)
        conn = nid(cells[:, None, :] + local[None])
    else:
        corners = 2 * _kuhn_tets()  # (6, 4, 3) in half-steps
        mids = (corners[:, TET10_EDGES[:, 0]] + corners[:, TET10_EDGES[:, 1]]) // 2
        local = np.concatenate([corners, mids], axis=1)  # (6, 10, 3)
        conn = nid(cells[:, None, None, :] + local[None]).reshape(-1, 10)
    return Mesh(nodes, ids, (ElementBlock("solid", kind, conn),))
