"""Flat 3- and 4-node shell elements (membrane + bending + drilling), evaluated in batches.

Every element is flat: it lives in its own local frame (rows of ``R``: e1, e2 in the plane,
e3 the normal) and its 6 DOFs per node (u, v, w, theta_x, theta_y, theta_z) are rotated to
global axes with ``R``. Rotations are rotation vectors: the normal's rotations are
beta_x = theta_y, beta_y = -theta_x (u = z beta_x, v = z beta_y through the thickness).

quad4
    Membrane: bilinear isoparametric Q4, 2x2 Gauss. Bending and transverse shear: MITC4
    (Dvorkin & Bathe [1]_): Mindlin plate with bilinear w and rotations; the covariant
    transverse shear strains are sampled at the edge midpoints A (0, 1), C (0, -1)
    (e_xi_z) and B (-1, 0), D (1, 0) (e_eta_z) and interpolated linearly across the
    element ([1]_, the assumed transverse shear strain field), which removes shear
    locking; shear correction factor ``SHEAR_FACTOR`` = 5/6.
    A warped quadrilateral is projected onto its mean plane (normal = d13 x d24, the
    cross product of the diagonals) and its corners are tied to the projected ones by
    rigid links (``rigid_link``), so rigid-body motions stay stress-free; the flat element
    ignores the curvature of the warped surface, so keep warping small.
tria3
    Membrane: constant strain triangle (CST). Bending: DKT, the discrete Kirchhoff
    triangle of Batoz, Bathe & Ho [2]_ (rotations quadratic, Kirchhoff constraints at the
    corners and mid-sides; the functions Hx, Hy and the side coefficients a_k .. e_k of
    the DKT section of [2]_); Kirchhoff theory has no transverse shear, so it cannot
    shear-lock (and it neglects shear deformation of thick plates). Stiffness with the
    3-point rule, exact for DKT's linear curvatures.
Drilling
    Hughes-Brezzi [3]_ penalty on the difference between the drilling rotation theta_z
    and the membrane's infinitesimal rotation omega = (dv/dx - du/dy) / 2:
    ``0.5 gamma t int (theta_z - omega)^2 dA`` with theta_z interpolated like u, v
    (the penalty functional of [3]_; Ibrahimbegovic, Taylor & Wilson [4]_ use it for Q4).
    gamma = ``DRILLING_RATIO`` * G. It is integrated with the membrane's rule (2x2 for
    quad4, 3 points for tria3), so only rigid rotations are free; a small ratio keeps the
    penalty from stiffening in-plane bending. Its own "frequency" is about
    sqrt(12 DRILLING_RATIO G / (rho t^2)), far above the structural modes. Measured
    sensitivity (validation/cylinder_shell.py, 80 x 32 mesh): ratios 1e-4 .. 1e-1 move the
    lowest frequencies by < 0.02 %, ratio 1 (gamma = G) by +0.08 %.
Geometric stiffness
    Membrane pre-stress only (``ShellGroup.geometric_stiffness``): the membrane forces
    (Nx, Ny, Nxy) [N/m] of u at the stiffness Gauss points (2x2 for quad4, 3 points for
    tria3, where the CST forces are constant) enter
    ``Kg = int G^T [[Nx, Nxy], [Nxy, Ny]] G dA``, G = (dN/dx, dN/dy), applied to each of
    the three local translations u, v, w (Cook, Malkus, Plesha & Witt, *Concepts and
    Applications of FEA*, 4th ed., 2002, ch. 18, plate buckling; Bathe, *Finite Element
    Procedures*, 1996, §6.3, the initial-stress term of the membrane). N are the
    bilinear (quad4, as MITC4's w) or linear (tria3: the linear w of the 3 corner nodes,
    the usual choice for DKT-based buckling) shape functions. The in-plane (u, v) terms
    make the matrix S x I3, independent of the element frame. Neglected: the bending
    moments' and transverse shear forces' pre-stress, the through-thickness (t^2 / 12)
    terms on the rotations, and the drilling rotation.
Mass
    Consistent: ``rho t int N^T N dA`` for each translation and ``rho t^3 / 12 int N^T N
    dA`` for each rotation (rotary inertia; also for theta_z), with the bilinear/linear
    shape functions N (for tria3 this uses linear w, the usual choice for DKT).

References
----------
.. [1] E. N. Dvorkin, K.-J. Bathe, "A continuum mechanics based four-node shell element
   for general nonlinear analysis", Eng. Comput. 1:77-88, 1984; K.-J. Bathe, *Finite
   Element Procedures*, 1996, §5.4.2 (MITC4).
.. [2] J.-L. Batoz, K.-J. Bathe, L.-W. Ho, "A study of three-node triangular plate bending
   elements", Int. J. Numer. Meth. Eng. 15:1771-1812, 1980.
.. [3] T. J. R. Hughes, F. Brezzi, "On drilling degrees of freedom", Comput. Methods Appl.
   Mech. Eng. 72:105-121, 1989.
.. [4] A. Ibrahimbegovic, R. L. Taylor, E. L. Wilson, "A robust quadrilateral membrane
   finite element with drilling degrees of freedom", Int. J. Numer. Meth. Eng.
   30:445-457, 1990.

Equation numbers of the papers are not quoted: the formulas were checked by tests
(patch tests, exact quadratic-w reproduction of DKT, rigid-body modes), not against the
papers' pages.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import NODAL_DOFS, ElementGroup
from .material import IsotropicMaterial

__all__ = ["ShellGroup", "shell_frames"]

#: Transverse shear correction factor of MITC4 (Reissner-Mindlin), k = 5/6.
SHEAR_FACTOR = 5.0 / 6.0
#: Drilling penalty gamma = DRILLING_RATIO * G (Hughes & Brezzi [3] use gamma ~ G; a
#: smaller value avoids in-plane stiffening of coarse meshes and does not affect bending).
DRILLING_RATIO = 1e-3
#: An element is of zero area if its area <= AREA_RTOL * (longest edge or diagonal)^2.
AREA_RTOL = 1e-10
#: A quad is badly shaped (non-convex, inverted corner, collapsed node) if a corner Jacobian
#: det J_i <= CORNER_RTOL * (area / 4), i.e. an interior angle close to 0 or 180 degrees.
CORNER_RTOL = 1e-6

#: Warping offsets below WARP_RTOL * element size are round-off: no rigid links then.
WARP_RTOL = 1e-13

_G = 1.0 / np.sqrt(3.0)
#: Quad corner coordinates (xi, eta), in node order; the 2x2 Gauss points in the same order.
QUAD_CORNERS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
QUAD_GAUSS = QUAD_CORNERS * _G
QUAD_WEIGHTS = np.ones(4)
#: Triangle 3-point rule (area coordinates xi = L2, eta = L3), degree 2; weights sum to 1/2.
TRIA_GAUSS = np.array([[1 / 6, 1 / 6], [2 / 3, 1 / 6], [1 / 6, 2 / 3]])
TRIA_WEIGHTS = np.full(3, 1 / 6)

# local DOF indices of the membrane (u, v, theta_z) and plate (w, theta_x, theta_y) parts
_MEMBRANE = (0, 1, 5)
_PLATE = (2, 3, 4)


def _local_dofs(k, comps):
    return (NODAL_DOFS * np.arange(k)[:, None] + np.array(comps)).ravel()


def quad_shape(xi, eta):
    """Bilinear shape functions N (4,) and derivatives dN (2, 4) w.r.t. (xi, eta)."""
    a, b = QUAD_CORNERS[:, 0], QUAD_CORNERS[:, 1]
    N = 0.25 * (1 + a * xi) * (1 + b * eta)
    dN = np.stack([0.25 * a * (1 + b * eta), 0.25 * b * (1 + a * xi)])
    return N, dN


def tria_shape(xi, eta):
    """Linear shape functions N (3,) and derivatives dN (2, 3) in area coordinates."""
    N = np.array([1 - xi - eta, xi, eta])
    dN = np.array([[-1.0, 1.0, 0.0], [-1.0, 0.0, 1.0]])
    return N, dN


def shell_frames(X):
    """Local frames of flat elements with corner coordinates X (n, k, 3), k = 3 or 4.

    Returns ``(R, xy, area)``: R (n, 3, 3) rows e1, e2, e3 in global axes, xy (n, k, 2)
    the corners projected onto the element plane in local coordinates [m], and the area
    [m^2]. tria3: e1 along edge 1-2, e3 = d12 x d13. quad4: e3 = d13 x d24 (mean plane
    of a warped quad), e1 along the mean xi direction (x2 + x3 - x1 - x4) projected
    onto the plane; the origin is the centroid.
    """
    k = X.shape[1]
    if k == 3:
        origin = X[:, 0]
        a = X[:, 1] - X[:, 0]
        n = np.cross(a, X[:, 2] - X[:, 0])
        g = a
    else:
        origin = X.mean(axis=1)
        n = np.cross(X[:, 2] - X[:, 0], X[:, 3] - X[:, 1])
        g = X[:, 1] + X[:, 2] - X[:, 0] - X[:, 3]
    nn = np.linalg.norm(n, axis=1)
    area = 0.5 * nn
    e3 = n / np.where(nn > 0, nn, 1.0)[:, None]
    g = g - np.einsum("ni,ni->n", g, e3)[:, None] * e3
    ng = np.linalg.norm(g, axis=1)
    e1 = g / np.where(ng > 0, ng, 1.0)[:, None]
    e2 = np.cross(e3, e1)
    R = np.stack([e1, e2, e3], axis=1)
    xy = np.einsum("nki,nji->nkj", X - origin[:, None], R[:, :2])
    return R, xy, area


def warping_offsets(X, R):
    """Signed distances h (n, k) [m] of the corners X (n, k, 3) from the element plane."""
    origin = X[:, 0] if X.shape[1] == 3 else X.mean(axis=1)
    return np.einsum("nki,ni->nk", X - origin[:, None], R[:, 2])


def rigid_link(A, h):
    """W^T A W for the rigid links from the corners to their projections on the mean plane
    (offset -h e3): u_p = u - h theta_y, v_p = v + h theta_x, all else unchanged; this keeps
    rigid-body motions of warped quads stress-free (the usual rigid-link warping
    correction of flat quads, e.g. R. H. MacNeal, *Finite Elements: Their Design and
    Performance*, 1994)."""
    k = h.shape[1]
    AW = A.copy()  # A W: column theta_y -= h column u, column theta_x += h column v
    for a in range(k):
        AW[:, :, 6 * a + 4] -= h[:, a, None] * A[:, :, 6 * a]
        AW[:, :, 6 * a + 3] += h[:, a, None] * A[:, :, 6 * a + 1]
    out = AW.copy()  # W^T (A W): the same on the rows
    for a in range(k):
        out[:, 6 * a + 4] -= h[:, a, None] * AW[:, 6 * a]
        out[:, 6 * a + 3] += h[:, a, None] * AW[:, 6 * a + 1]
    return out


def _jacobian(dN, xy):
    """J (n, 2, 2) = dN @ xy, det J and inverse, at one point (dN (2, k))."""
    J = np.einsum("ak,nkb->nab", dN, xy)
    det = J[:, 0, 0] * J[:, 1, 1] - J[:, 0, 1] * J[:, 1, 0]
    inv = np.stack([np.stack([J[:, 1, 1], -J[:, 0, 1]], -1),
                    np.stack([-J[:, 1, 0], J[:, 0, 0]], -1)], -2) / det[:, None, None]
    return J, det, inv


def plane_stress(E, nu):
    """Plane-stress elasticity (3, 3) for (eps_x, eps_y, gamma_xy) [Pa]."""
    return E / (1 - nu**2) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])


def membrane_B(dNxy):
    """Membrane strain B (n, 3, 3k) over per-node (u, v, theta_z), from dN/dx (n, 2, k)."""
    n, _, k = dNxy.shape
    B = np.zeros((n, 3, 3 * k))
    B[:, 0, 0::3] = dNxy[:, 0]
    B[:, 1, 1::3] = dNxy[:, 1]
    B[:, 2, 0::3] = dNxy[:, 1]
    B[:, 2, 1::3] = dNxy[:, 0]
    return B


def drilling_B(N, dNxy):
    """theta_z - omega, omega = (dv/dx - du/dy)/2 ([3]): (n, 3k) over (u, v, theta_z)."""
    n, _, k = dNxy.shape
    B = np.zeros((n, 3 * k))
    B[:, 0::3] = 0.5 * dNxy[:, 1]
    B[:, 1::3] = -0.5 * dNxy[:, 0]
    B[:, 2::3] = N
    return B


def mindlin_bending_B(dNxy):
    """Curvatures (kxx, kyy, 2kxy) B (n, 3, 3k) over per-node (w, theta_x, theta_y) of
    bilinear rotations beta_x = theta_y, beta_y = -theta_x."""
    n, _, k = dNxy.shape
    B = np.zeros((n, 3, 3 * k))
    B[:, 0, 2::3] = dNxy[:, 0]
    B[:, 1, 1::3] = -dNxy[:, 1]
    B[:, 2, 1::3] = -dNxy[:, 0]
    B[:, 2, 2::3] = dNxy[:, 1]
    return B


def covariant_shear_B(xy, xi, eta, direction):
    """Covariant transverse shear e_r = dw/dr + beta . dx/dr (r = xi or eta) at (xi, eta):
    (n, 12) over per-node (w, theta_x, theta_y) ([1]), evaluated at a tying point."""
    N, dN = quad_shape(xi, eta)
    d = dN[direction]
    dx = np.einsum("k,nkb->nb", d, xy)  # (x_r, y_r)
    n = xy.shape[0]
    B = np.zeros((n, 12))
    B[:, 0::3] = d
    B[:, 1::3] = -N * dx[:, 1:2]
    B[:, 2::3] = N * dx[:, 0:1]
    return B


def mitc4_shear_B(xy, xi, eta, inv):
    """MITC4 assumed transverse shear (gamma_xz, gamma_yz) B (n, 2, 12) at (xi, eta):
    e_xi = (1+eta)/2 e_xi^A + (1-eta)/2 e_xi^C, e_eta = (1+xi)/2 e_eta^D + (1-xi)/2 e_eta^B
    ([1]), then Cartesian gamma = J^-1 e."""
    eA = covariant_shear_B(xy, 0.0, 1.0, 0)
    eC = covariant_shear_B(xy, 0.0, -1.0, 0)
    eB = covariant_shear_B(xy, -1.0, 0.0, 1)
    eD = covariant_shear_B(xy, 1.0, 0.0, 1)
    e = np.stack([0.5 * (1 + eta) * eA + 0.5 * (1 - eta) * eC,
                  0.5 * (1 + xi) * eD + 0.5 * (1 - xi) * eB], axis=1)
    return np.einsum("nab,nbj->naj", inv, e)


def dkt_coefficients(xy):
    """Side coefficients a, b, c, d, e (each (n, 3) for sides 23, 31, 12) of the DKT in [2]."""
    i, j = np.array([1, 2, 0]), np.array([2, 0, 1])
    xij = xy[:, i, 0] - xy[:, j, 0]
    yij = xy[:, i, 1] - xy[:, j, 1]
    l2 = xij**2 + yij**2
    a = -xij / l2
    b = 0.75 * xij * yij / l2
    c = (0.25 * xij**2 - 0.5 * yij**2) / l2
    d = -yij / l2
    e = (0.25 * yij**2 - 0.5 * xij**2) / l2
    return a, b, c, d, e


def quadratic_tria(xi, eta):
    """Six-node quadratic shape functions (N1..N6; N4 on side 23, N5 on 31, N6 on 12) and
    their (xi, eta) derivatives, stacked (3, 6): value, d/dxi, d/deta."""
    z = 1 - xi - eta
    N = [z * (2 * z - 1), xi * (2 * xi - 1), eta * (2 * eta - 1), 4 * xi * eta, 4 * eta * z,
         4 * xi * z]
    Nx = [1 - 4 * z, 4 * xi - 1, 0.0, 4 * eta, -4 * eta, 4 * (z - xi)]
    Ne = [1 - 4 * z, 0.0, 4 * eta - 1, 4 * xi, 4 * (z - eta), -4 * xi]
    return np.array([N, Nx, Ne], float)


def dkt_H(coef, P):
    """Hx, Hy (n, 9) of the DKT [2] over per-node (w, theta_x, theta_y) for the six
    quadratic functions P (6,) (values or derivatives); beta_x = Hx u, beta_y = Hy u."""
    a, b, c, d, e = coef  # column 0, 1, 2 = side 4 (23), 5 (31), 6 (12)
    N1, N2, N3, N4, N5, N6 = P
    a4, a5, a6 = a.T
    b4, b5, b6 = b.T
    c4, c5, c6 = c.T
    d4, d5, d6 = d.T
    e4, e5, e6 = e.T
    Hx = np.stack([1.5 * (a6 * N6 - a5 * N5), b5 * N5 + b6 * N6, N1 - c5 * N5 - c6 * N6,
                   1.5 * (a4 * N4 - a6 * N6), b6 * N6 + b4 * N4, N2 - c6 * N6 - c4 * N4,
                   1.5 * (a5 * N5 - a4 * N4), b4 * N4 + b5 * N5, N3 - c4 * N4 - c5 * N5], -1)
    Hy = np.stack([1.5 * (d6 * N6 - d5 * N5), -N1 + e5 * N5 + e6 * N6, -b5 * N5 - b6 * N6,
                   1.5 * (d4 * N4 - d6 * N6), -N2 + e6 * N6 + e4 * N4, -b6 * N6 - b4 * N4,
                   1.5 * (d5 * N5 - d4 * N4), -N3 + e4 * N4 + e5 * N5, -b4 * N4 - b5 * N5], -1)
    return Hx, Hy


def dkt_bending_B(coef, inv, xi, eta):
    """DKT curvatures (kxx, kyy, 2kxy) B (n, 3, 9) at (xi, eta) (derivatives of Hx, Hy [2])."""
    P = quadratic_tria(xi, eta)
    Hx_xi, Hy_xi = dkt_H(coef, P[1])
    Hx_eta, Hy_eta = dkt_H(coef, P[2])
    # d/dx = inv[0, 0] d/dxi + inv[0, 1] d/deta, d/dy likewise with row 1
    i00, i01 = inv[:, 0, 0, None], inv[:, 0, 1, None]
    i10, i11 = inv[:, 1, 0, None], inv[:, 1, 1, None]
    Hx_x = i00 * Hx_xi + i01 * Hx_eta
    Hx_y = i10 * Hx_xi + i11 * Hx_eta
    Hy_x = i00 * Hy_xi + i01 * Hy_eta
    Hy_y = i10 * Hy_xi + i11 * Hy_eta
    return np.stack([Hx_x, Hy_y, Hx_y + Hy_x], axis=1)


def rotate_matrices(A_local, R):
    """T^T A T for per-node blocks T = blockdiag(R, ..., R), A (n, 6k, 6k)."""
    n, m, _ = A_local.shape
    b = m // 3
    A5 = A_local.reshape(n, b, 3, b, 3)
    return np.einsum("nki,nakbl,nlj->naibj", R, A5, R, optimize=True).reshape(n, m, m)


def _points(shape, xi_eta):
    """Shape function values (p, k) at the points (p, 2)."""
    return np.array([shape(a, b)[0] for a, b in xi_eta])


@dataclass(frozen=True)
class ShellGroup(ElementGroup):
    """Flat shells of one node count (3: tria3, 4: quad4); ``nodes`` (n_el, k) are mesh row
    indices, ``thickness`` (n_el,) [m]. Formulations and references: module docstring."""

    nodes: np.ndarray
    thickness: np.ndarray
    material: IsotropicMaterial
    first_element: int

    def __post_init__(self):
        nodes = np.asarray(self.nodes)
        if nodes.ndim != 2 or nodes.shape[1] not in (3, 4):
            raise ValueError(f"shell `nodes` must have shape (n, 3) or (n, 4), got {nodes.shape}.")
        t = np.asarray(self.thickness, float)
        if t.shape != (len(nodes),):
            raise ValueError(f"`thickness` must have shape ({len(nodes)},), got {t.shape}.")
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "thickness", t)

    @property
    def kind(self) -> str:
        return "tria3" if self.nodes.shape[1] == 3 else "quad4"

    @property
    def n_corner(self) -> int:
        return self.nodes.shape[1]

    # ------------------------------------------------------------------------ checks
    def check(self, x, name):
        """ValueError naming the first element with bad thickness, zero area or (quad4)
        a non-convex, inverted or collapsed corner."""
        t = self.thickness
        bad = ~(np.isfinite(t) & (t > 0))
        if np.any(bad):
            e = int(np.argmax(bad))
            raise ValueError(f"{name(e)}: thickness {t[e]!r} must be finite and > 0.")
        X = x[self.nodes]
        R, xy, area = shell_frames(X)
        k = self.n_corner
        ring = np.roll(np.arange(k), -1)
        size2 = np.max(np.sum((X - X[:, ring]) ** 2, axis=2), axis=1)
        if k == 4:
            size2 = np.maximum(size2, np.sum((X[:, 2] - X[:, 0]) ** 2, axis=1))
        zero = area <= AREA_RTOL * np.maximum(size2, np.finfo(float).tiny)
        if np.any(zero):
            e = int(np.argmax(zero))
            raise ValueError(f"{name(e)} has zero area ({area[e]:.3g} m^2): coincident or "
                             "collinear nodes (or, for a quad, a bow-tie node order).")
        if k == 4:
            nxt, prv = np.roll(np.arange(4), -1), np.roll(np.arange(4), 1)
            a = xy[:, nxt] - xy
            b = xy[:, prv] - xy
            corner = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]  # 4 det J_i (n, 4)
            bad = corner <= CORNER_RTOL * area[:, None]
            if np.any(bad):
                e = int(np.argmax(np.any(bad, axis=1)))
                c = int(np.argmax(bad[e]))
                raise ValueError(
                    f"{name(e)} is badly shaped: non-convex, inverted or collapsed at its "
                    f"corner {c + 1} (Jacobian determinant {corner[e, c] / 4:.3g} m^2 there); "
                    "the 4 nodes must go round a convex quadrilateral.")

    # ----------------------------------------------------------------------- matrices
    def local_matrices(self, xy):
        """Local stiffness and consistent mass (n, 6k, 6k) of elements with plane corner
        coordinates xy (n, k, 2)."""
        mat, t = self.material, self.thickness
        E, nu, G, rho = mat.E, mat.nu, mat.G, mat.rho
        n, k = xy.shape[:2]
        C = plane_stress(E, nu)
        Cm = t[:, None, None] * C
        Db = (t**3 / 12.0)[:, None, None] * C
        gamma = DRILLING_RATIO * G * t
        Km = np.zeros((n, 3 * k, 3 * k))
        Kp = np.zeros((n, 3 * k, 3 * k))
        NN = np.zeros((n, k, k))
        if k == 4:
            pts, wts, shape = QUAD_GAUSS, QUAD_WEIGHTS, quad_shape
        else:
            pts, wts, shape = TRIA_GAUSS, TRIA_WEIGHTS, tria_shape
            coef = dkt_coefficients(xy)
        for (xi, eta), w in zip(pts, wts):  # loop over integration points, not elements
            N, dN = shape(xi, eta)
            _, det, inv = _jacobian(dN, xy)
            dNxy = np.einsum("nab,bk->nak", inv, dN)
            dA = (w * det)[:, None, None]
            Bm = membrane_B(dNxy)
            Bd = drilling_B(N, dNxy)
            Km += dA * (np.einsum("nai,nab,nbj->nij", Bm, Cm, Bm)
                        + gamma[:, None, None] * Bd[:, :, None] * Bd[:, None, :])
            if k == 4:
                Bb = mindlin_bending_B(dNxy)
                Bs = mitc4_shear_B(xy, xi, eta, inv)
                Ds = SHEAR_FACTOR * G * t
                Kp += dA * (np.einsum("nai,nab,nbj->nij", Bb, Db, Bb)
                            + Ds[:, None, None] * np.einsum("nai,naj->nij", Bs, Bs))
            else:
                Bb = dkt_bending_B(coef, inv, xi, eta)
                Kp += dA * np.einsum("nai,nab,nbj->nij", Bb, Db, Bb)
            NN += dA * np.outer(N, N)
        K = np.zeros((n, 6 * k, 6 * k))
        im, ip = _local_dofs(k, _MEMBRANE), _local_dofs(k, _PLATE)
        K[:, im[:, None], im] = Km
        K[:, ip[:, None], ip] = Kp
        M = np.zeros((n, k, 6, k, 6))
        for c in range(6):
            M[:, :, c, :, c] = (rho * (t if c < 3 else t**3 / 12.0))[:, None, None] * NN
        return 0.5 * (K + K.transpose(0, 2, 1)), M.reshape(n, 6 * k, 6 * k)

    def matrices(self, x):
        """Stiffness and consistent mass (n_el, 6k, 6k) in global axes and their DOFs."""
        X = x[self.nodes]
        R, xy, _ = shell_frames(X)
        Kl, Ml = self.local_matrices(xy)
        if self.n_corner == 4:
            h = warping_offsets(X, R)
            if np.any(np.abs(h) > WARP_RTOL * np.abs(xy).max(axis=(1, 2))[:, None]):
                Kl, Ml = rigid_link(Kl, h), rigid_link(Ml, h)
        return rotate_matrices(Kl, R), rotate_matrices(Ml, R), self.element_dofs()

    # ------------------------------------------------------------------------ stresses
    def _strains(self, xy, ul):
        """Membrane strains and curvatures (n, p, 3) at the stress points (the Gauss
        points) from local element displacements ul (n, k, 6)."""
        k = xy.shape[1]
        um = ul[:, :, list(_MEMBRANE)].reshape(len(xy), -1)
        up = ul[:, :, list(_PLATE)].reshape(len(xy), -1)
        if k == 4:
            pts, shape = QUAD_GAUSS, quad_shape
        else:
            pts, shape = TRIA_GAUSS, tria_shape
            coef = dkt_coefficients(xy)
        eps, kap = [], []
        for xi, eta in pts:
            _, dN = shape(xi, eta)
            _, _, inv = _jacobian(dN, xy)
            dNxy = np.einsum("nab,bk->nak", inv, dN)
            eps.append(np.einsum("naj,nj->na", membrane_B(dNxy), um))
            Bb = mindlin_bending_B(dNxy) if k == 4 else dkt_bending_B(coef, inv, xi, eta)
            kap.append(np.einsum("naj,nj->na", Bb, up))
        return np.stack(eps, 1), np.stack(kap, 1)

    def _local_displacements(self, x, u):
        """Frames, plane corner coordinates and local corner displacements (n, k, 6) of the
        global displacements u (6 n_nodes,), with the rigid-link projection of warped quads."""
        u = np.asarray(u, float)
        if u.shape != (NODAL_DOFS * len(x),):
            raise ValueError(f"`u` must have shape ({NODAL_DOFS * len(x)},), got {u.shape}.")
        X = x[self.nodes]
        R, xy, _ = shell_frames(X)
        n, k = self.nodes.shape
        ue = u[self.element_dofs()].reshape(n, 2 * k, 3)
        ul = np.einsum("nij,naj->nai", R, ue).reshape(n, k, 6)
        if k == 4:  # displacements of the projected corners (rigid links, see rigid_link)
            h = warping_offsets(X, R)
            ul[:, :, 0] -= h * ul[:, :, 4]
            ul[:, :, 1] += h * ul[:, :, 3]
        return X, R, xy, ul

    def local_geometric_stiffness(self, xy, Nm):
        """Local geometric stiffness (n, 6k, 6k) of plane corners xy (n, k, 2) for the
        membrane forces Nm (n, p, 3) = (Nx, Ny, Nxy) [N/m] at the stiffness Gauss points:
        int G^T [[Nx, Nxy], [Nxy, Ny]] G dA on each local translation (module docstring)."""
        n, k = xy.shape[:2]
        if k == 4:
            pts, wts, shape = QUAD_GAUSS, QUAD_WEIGHTS, quad_shape
        else:
            pts, wts, shape = TRIA_GAUSS, TRIA_WEIGHTS, tria_shape
        S = np.zeros((n, k, k))
        for g, ((xi, eta), w) in enumerate(zip(pts, wts)):
            _, dN = shape(xi, eta)
            _, det, inv = _jacobian(dN, xy)
            G = np.einsum("nab,bk->nak", inv, dN)  # (n, 2, k)
            T = np.empty((n, 2, 2))
            T[:, 0, 0], T[:, 1, 1] = Nm[:, g, 0], Nm[:, g, 1]
            T[:, 0, 1] = T[:, 1, 0] = Nm[:, g, 2]
            S += (w * det)[:, None, None] * np.einsum("nai,nab,nbj->nij", G, T, G)
        K = np.zeros((n, k, 6, k, 6))
        for c in range(3):
            K[:, :, c, :, c] = S
        K = K.reshape(n, 6 * k, 6 * k)
        return 0.5 * (K + K.transpose(0, 2, 1))

    def geometric_stiffness(self, x, u):
        """Geometric stiffness (n_el, 6k, 6k) in global axes and its DOFs of the membrane
        pre-stress of the global displacements u (6 n_nodes,) (module docstring, section
        "Geometric stiffness"; sign convention: :class:`~fmbs.fe.mesh.ElementGroup`)."""
        X, R, xy, ul = self._local_displacements(x, u)
        eps, _ = self._strains(xy, ul)
        C = plane_stress(self.material.E, self.material.nu)
        Nm = self.thickness[:, None, None] * eps @ C.T
        Kl = self.local_geometric_stiffness(xy, Nm)
        if self.n_corner == 4:
            h = warping_offsets(X, R)
            if np.any(np.abs(h) > WARP_RTOL * np.abs(xy).max(axis=(1, 2))[:, None]):
                Kl = rigid_link(Kl, h)
        return rotate_matrices(Kl, R), self.element_dofs()

    def stresses(self, x, u):
        """Surface stresses of all elements for global displacements u (6 n_nodes,).

        Returns {"top": ..., "bottom": ...} for the surfaces z = +t/2 and -t/2 (z along
        the element normal e3 = ``axes[:, 2]``), each {"points": (n_el, p, 3) global
        coordinates of the Gauss points on that surface [m], "stress": (n_el, p, 6) at
        them, "nodal": (n_el, k, 6) extrapolated to the corners (bilinear for quad4,
        linear for tria3)} in global axes, Voigt order (xx, yy, zz, xy, yz, xz) [Pa];
        plane stress sigma = C (eps_m + z kappa) in the element frame rotated to global
        (transverse shear stresses vanish at the surfaces). Also "membrane_forces"
        (Nx, Ny, Nxy) [N/m] and "moments" (Mx, My, Mxy) [N m/m] at the Gauss points in
        element axes, and "axes" (n_el, 3, 3) (rows e1, e2, e3).
        """
        X, R, xy, ul = self._local_displacements(x, u)
        k = self.n_corner
        eps, kap = self._strains(xy, ul)
        C = plane_stress(self.material.E, self.material.nu)
        t = self.thickness[:, None, None]
        pts = QUAD_GAUSS if k == 4 else TRIA_GAUSS
        shape = quad_shape if k == 4 else tria_shape
        Np = _points(shape, pts)  # (p, k)
        extrap = np.linalg.inv(Np)  # corner values from Gauss-point values
        mid = np.einsum("pk,nki->npi", Np, X)
        out = {"membrane_forces": t * eps @ C.T, "moments": t**3 / 12.0 * kap @ C.T,
               "axes": R}
        for surface, sign in (("top", 0.5), ("bottom", -0.5)):
            s_l = (eps + sign * t * kap) @ C.T  # (n, p, 3): sx, sy, txy in element axes
            S = np.zeros(s_l.shape[:2] + (3, 3))
            S[..., 0, 0], S[..., 1, 1] = s_l[..., 0], s_l[..., 1]
            S[..., 0, 1] = S[..., 1, 0] = s_l[..., 2]
            Sg = np.einsum("nai,npab,nbj->npij", R, S, R)
            voigt = np.stack([Sg[..., 0, 0], Sg[..., 1, 1], Sg[..., 2, 2], Sg[..., 0, 1],
                              Sg[..., 1, 2], Sg[..., 0, 2]], -1)
            offset = sign * self.thickness[:, None, None] * R[:, None, 2]
            out[surface] = {"points": mid + offset, "stress": voigt,
                            "nodal": np.einsum("kp,npc->nkc", extrap, voigt)}
        return out
