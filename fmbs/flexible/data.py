"""The data of a floating-frame flexible body: our counterpart of the SID file.

A :class:`FlexibleBodyData` is made once from an FE model (Craig–Bampton reduction, inertia
invariants, optional geometric-stiffening matrices) and saved to one HDF5 file.

Kinematics (Arczewski & Frączek §3, eq. 5–6; Schwertassek & Wallrapp, *Dynamik flexibler
Mehrkörpersysteme*, 1999, ch. 5). The reference frame B sits at the undeformed centre of mass
with the FE axes. Node i has the body-frame position u_i = s_i + Φt_i η and the small rotation
Φr_i η, with s_i its undeformed position relative to the centre of mass and η the modal
coordinates. With the body velocities ν = (ṙ in world axes, ω in body axes, η̇) the FE DOF
velocities in body axes are L(η) ν, where the columns of L are the rigid translations T,
the rigid rotations about the deformed configuration A(η) (translation rows ω × u_i, rotation
rows ω) and the modes Φ. The FE mass matrix M is the kinetic-energy metric of the DOFs,
T = ½ xᵀ M x with x = L(η) ν, and the equations of motion are Hamel's equations for this T
(kernels.inertia_force). Since L is linear in η, every term is a contraction of one invariant
matrix ``invariants = Vᵀ M V`` over the DOF vectors V = [T | Rrot | E_a s | E_a Φt_k | Φ_k]
(E_a the nodal cross product with the body axis e_a) with coefficients polynomial in
(η, ω, η̇): mass, first moments, inertia tensor and their modal parts, as in the SID file.
This is exact for any mass matrix (consistent beam masses, rotary inertia), unlike forms that
assume the nodal mass blocks commute with the cross product (the nodal FFRF of Zwölfer &
Gerstmayr, *Multibody Syst. Dyn.* 51, 2021, which is exact for solids). The order of the
invariants follows the SID: ``"linear"`` keeps the terms of the equations up to first order
in η (M(η) linear, the centrifugal softening −ω²Φᵀ M Φ η kept; energy is then conserved to
O(η²)), ``"constant"`` keeps M(η) = M(0) and is energy-consistent.

Geometric stiffening (Wallrapp & Schwertassek, *Int. J. Numer. Meth. Eng.* 32, 1991): the
quasi-static inertia load cases of unit translational acceleration (3), angular acceleration
(3) and products ω_a ω_b (9), applied to the FE model supported at ``support_nodes``, give
pre-stress states; the modal geometric-stiffness matrices of those states
(``FEModel.geometric_stiffness``: beams, shells, solids) scale with the body's current
accelerations and angular velocity.

Stress recovery (optional, ``stresses=``): the element-node stresses σ_k of every mode Φ_k
of the element groups that compute stresses (shells per surface "top"/"bottom", solids one
layer "nodal", beams per extreme fibre, see :func:`fmbs.fe.beam.beam_section_results`) are
kept as :class:`ModalStresses`; linear elasticity gives σ(η) = Σ_k η_k σ_k without the FE
model (:meth:`FlexibleBodyData.stress`). They are exact for the elastic deformation Φ η; the
rigid-body motion of the frame causes no stress.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from ..fe import h5format
from ..fe.craig_bampton import DEFAULT_DAMPING_BANDS, ReducedBody
from ..fe.mesh import NODAL_DOFS
from ..fe.modal import leading_entries

__all__ = ["FlexibleBodyData", "ModalStresses", "invariant_matrix", "modal_stresses"]

FILE_FORMAT = "fmbs.FlexibleBodyData"
FILE_VERSION = 1

#: Number of geometric-stiffening load cases: translation (3), angular acceleration (3),
#: angular-velocity products ω_a ω_b (9, a-major).
N_LOAD_CASES = 15


def _cross_basis():
    """E_a as 3×3 matrices: E_a x = e_a × x."""
    E = np.zeros((3, 3, 3))
    for a in range(3):
        E[a] = np.cross(np.eye(3)[a], np.eye(3))  # row k: e_a × e_k ... transposed below
    return np.transpose(E, (0, 2, 1))


def _apply_E(E, field):
    """e_a × field_i for every node i of a nodal field (n, 3)."""
    return field @ E.T


def dof_vectors(s, Phi):
    """The (9 + 4 nm) DOF vectors of the invariants, as columns of a (6 n, 9 + 4 nm) array.

    ``s`` (n, 3) are the undeformed nodal positions relative to the centre of mass, ``Phi``
    (n, 6, nm) the modes. Order (kernels.py relies on it): [T_j | Rrot_a | E_a s |
    E_a Φt_k (k-major, a minor) | Φ_k]: rigid translations, rigid rotations (rotation rows),
    the translations of rigid rotations about the centre of mass, their change with each
    mode, and the modes.
    """
    n, _, nm = Phi.shape
    E = _cross_basis()

    def tr(field):  # translation field (n, 3) as a DOF vector
        v = np.zeros((n, NODAL_DOFS))
        v[:, :3] = field
        return v.ravel()

    def rot(field):
        v = np.zeros((n, NODAL_DOFS))
        v[:, 3:] = field
        return v.ravel()

    cols = [tr(np.tile(np.eye(3)[j], (n, 1))) for j in range(3)]
    cols += [rot(np.tile(np.eye(3)[a], (n, 1))) for a in range(3)]
    cols += [tr(_apply_E(E[a], s)) for a in range(3)]
    cols += [tr(_apply_E(E[a], Phi[:, :3, k])) for k in range(nm) for a in range(3)]
    cols += [Phi[:, :, k].ravel() for k in range(nm)]
    return np.column_stack(cols)


def invariant_matrix(M, s, Phi):
    """Vᵀ M V (9 + 4 nm square) over the DOF vectors V of :func:`dof_vectors`: every inertia
    invariant of the body (mass, first moments, inertia tensor and their modal parts)."""
    V = dof_vectors(s, Phi)
    G = V.T @ (M @ V)
    return 0.5 * (G + G.T)


def geometric_stiffness_matrices(model, M, s, Phi, support_nodes):
    """Modal geometric stiffness (15, nm, nm) of the unit inertia load cases (module doc)."""
    n = model.n_dofs
    idx = model.mesh.index(np.atleast_1d(support_nodes), what="support node")
    fixed = set((NODAL_DOFS * idx[:, None] + np.arange(NODAL_DOFS)).ravel().tolist())
    free = np.array([d for d in model.free_dofs() if d not in fixed])
    K, _ = model.assemble()
    V = dof_vectors(s, Phi[:, :, :0])
    E = _cross_basis()
    fields = [V[:, j] for j in range(3)]                # unit translational acceleration
    fields += [V[:, 3 + a] + V[:, 6 + a] for a in range(3)]  # unit angular acceleration
    for a in range(3):                                  # ω_a ω_b: centripetal e_a × (e_b × s)
        for b in range(3):
            v = np.zeros((len(s), NODAL_DOFS))
            v[:, :3] = _apply_E(E[a], _apply_E(E[b], s))
            fields.append(v.ravel())
    Kff = K[free][:, free].tocsc()
    try:
        lu = spla.splu(Kff)
    except RuntimeError as exc:
        raise ValueError(f"geometric stiffening: the FE model supported at nodes "
                         f"{list(np.atleast_1d(support_nodes))} is singular ({exc}); support it "
                         f"statically (e.g. at the joint node).") from None
    Phif = Phi.reshape(n, -1)
    out = np.zeros((N_LOAD_CASES, Phif.shape[1], Phif.shape[1]))
    for j, a in enumerate(fields):
        load = -(M @ a)  # d'Alembert force of the unit acceleration field
        u = np.zeros(n)
        u[free] = lu.solve(load[free])
        KG = model.geometric_stiffness(u)
        out[j] = Phif.T @ (KG @ Phif)
        out[j] = 0.5 * (out[j] + out[j].T)
    return out


#: Layer name of the groups whose ``stresses`` give one set of nodal stresses (solids).
SINGLE_LAYER = "nodal"


@dataclass(frozen=True)
class ModalStresses:
    """Element-node stresses of every mode in one element group of the FE model.

    ``group`` is the group's index in ``FEModel.groups``, ``kind`` its element kind
    ("quad4", "hex8", "beam", ...), ``first_element`` the model-wide number of its first
    element, ``element_nodes`` (n_el, k) the element nodes as rows of
    :attr:`FlexibleBodyData.nodes`; ``layers`` maps each layer name ("nodal" for solids,
    "top"/"bottom" for shells, the fibre names of
    :func:`~fmbs.fe.beam.section_fibres` for beams) to the stresses (n_modes, n_el, k, 6)
    in FE (body) axes, Voigt order (xx, yy, zz, xy, yz, xz) [Pa] per unit modal coordinate.
    """

    group: int
    kind: str
    first_element: int
    element_nodes: np.ndarray
    layers: dict

    def __post_init__(self):
        nodes = np.asarray(self.element_nodes)
        if nodes.ndim != 2 or not np.issubdtype(nodes.dtype, np.integer):
            raise ValueError(f"`element_nodes` of group {self.group} must be a 2-D integer "
                             f"array, got shape {nodes.shape}.")
        shapes = {name: np.shape(a) for name, a in self.layers.items()}
        for name, shape in shapes.items():
            if len(shape) != 4 or shape[1:] != nodes.shape + (6,):
                raise ValueError(f"modal stresses of group {self.group} layer {name!r} must "
                                 f"have shape (n_modes, {nodes.shape[0]}, {nodes.shape[1]}, "
                                 f"6), got {shape}.")
        if len({shape[0] for shape in shapes.values()}) > 1:
            raise ValueError(f"modal stresses of group {self.group}: the layers have "
                             f"different numbers of modes {shapes}.")
        object.__setattr__(self, "element_nodes", nodes)
        object.__setattr__(self, "layers", {str(k): np.asarray(v, float)
                                            for k, v in self.layers.items()})

    @property
    def nbytes(self) -> int:
        return self.element_nodes.nbytes + sum(a.nbytes for a in self.layers.values())

    def layer(self, name=None) -> np.ndarray:
        """The (n_modes, n_el, k, 6) array of layer ``name`` (None: the group's only layer)."""
        if name is None:
            if len(self.layers) != 1:
                raise ValueError(f"group {self.group} ({self.kind}) has the layers "
                                 f"{list(self.layers)}; pass `layer`.")
            return next(iter(self.layers.values()))
        if name not in self.layers:
            raise ValueError(f"group {self.group} ({self.kind}) has no stress layer {name!r}; "
                             f"layers: {list(self.layers)}.")
        return self.layers[name]

    def truncated(self, n_modes) -> ModalStresses:
        return dataclasses.replace(self, layers={k: v[:n_modes] for k, v in self.layers.items()})


def _stress_layers(group, x, u):
    """{layer: nodal stresses (n_el, k, 6)} of one group for displacements u."""
    if not hasattr(group, "stresses"):
        return {}
    res = group.stresses(x, u)
    if SINGLE_LAYER in res:
        return {SINGLE_LAYER: res[SINGLE_LAYER]}
    return {name: v["nodal"] for name, v in res.items()
            if isinstance(v, dict) and "nodal" in v}


def modal_stresses(model, Phi, groups=True):
    """:class:`ModalStresses` (tuple) of the modes ``Phi`` (n_nodes, 6, nm) of ``model``.

    ``groups``: True for every group that computes stresses (groups without, such as
    springs or beams of a section without known fibres, are skipped), or a sequence of
    group indices into ``model.groups`` (each must compute stresses)."""
    x = model.mesh.nodes
    nm = Phi.shape[2]
    if groups is True:
        wanted, explicit = range(len(model.groups)), False
    else:
        wanted, explicit = [int(i) for i in np.atleast_1d(groups)], True
        for i in wanted:
            if not 0 <= i < len(model.groups):
                raise ValueError(f"`stresses`: group index {i} is not in [0, "
                                 f"{len(model.groups)}).")
    out = []
    zero = np.zeros(model.n_dofs)
    for i in wanted:
        g = model.groups[i]
        per_mode = [_stress_layers(g, x, Phi[:, :, k].ravel()) for k in range(nm)]
        names = list(per_mode[0] if nm else _stress_layers(g, x, zero))
        if not names:
            if explicit:
                raise ValueError(f"`stresses`: group {i} ({g.kind} elements from element "
                                 f"{g.first_element}) computes no stresses.")
            continue
        k = g.nodes.shape[1]
        layers = {name: (np.stack([pm[name] for pm in per_mode]) if nm
                         else np.zeros((0, g.n_elements, k, 6))) for name in names}
        out.append(ModalStresses(i, g.kind, int(g.first_element), np.asarray(g.nodes).copy(),
                                 layers))
    return tuple(out)


@dataclass(frozen=True)
class FlexibleBodyData:
    """Reduced flexible body: mass properties, modes, invariants, optional stiffening.

    ``nodes`` (n, 3) FE coordinates, ``center_of_mass`` and ``inertia`` (about it) in the FE
    axes; ``mode_shapes`` (n, 6, nm) mass-normalised elastic modes with ``frequencies`` [Hz] and
    ``damping_ratios``; ``invariants`` see :func:`invariant_matrix`; ``geometric_stiffness``
    (15, nm, nm) or None; ``modal_stresses`` a tuple of :class:`ModalStresses` (one per
    element group kept) or None, see :meth:`stress`.
    """

    nodes: np.ndarray
    node_ids: np.ndarray
    interface_node_ids: np.ndarray
    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray
    frequencies: np.ndarray
    damping_ratios: np.ndarray
    mode_shapes: np.ndarray
    invariants: np.ndarray
    geometric_stiffness: np.ndarray | None = None
    modal_stresses: tuple[ModalStresses, ...] | None = None

    def __post_init__(self):
        n, nm = len(self.nodes), len(self.frequencies)
        if np.shape(self.mode_shapes) != (n, NODAL_DOFS, nm):
            raise ValueError(f"`mode_shapes` must have shape ({n}, 6, {nm}), got "
                             f"{np.shape(self.mode_shapes)}.")
        if np.shape(self.invariants) != (9 + 4 * nm, 9 + 4 * nm):
            raise ValueError(f"`invariants` must have shape ({9 + 4 * nm}, {9 + 4 * nm}).")
        if self.geometric_stiffness is not None and \
                np.shape(self.geometric_stiffness) != (N_LOAD_CASES, nm, nm):
            raise ValueError(f"`geometric_stiffness` must have shape ({N_LOAD_CASES}, {nm}, "
                             f"{nm}).")
        if self.modal_stresses is not None:
            object.__setattr__(self, "modal_stresses", tuple(self.modal_stresses))
            for ms in self.modal_stresses:
                if not isinstance(ms, ModalStresses):
                    raise TypeError("`modal_stresses` must hold ModalStresses, got "
                                    f"{type(ms).__name__}.")
                if any(a.shape[0] != nm for a in ms.layers.values()):
                    raise ValueError(f"`modal_stresses` of group {ms.group} must have {nm} "
                                     "modes.")
                if ms.element_nodes.size and (ms.element_nodes.min() < 0
                                              or ms.element_nodes.max() >= n):
                    raise ValueError(f"`modal_stresses` of group {ms.group}: element nodes "
                                     f"must be rows of `nodes` (0 to {n - 1}).")

    @property
    def n_modes(self) -> int:
        return len(self.frequencies)

    @property
    def omega(self) -> np.ndarray:
        return 2.0 * np.pi * self.frequencies

    def node_index(self, node_id) -> int:
        hit = np.flatnonzero(self.node_ids == node_id)
        if hit.size == 0:
            raise ValueError(f"node {node_id} is not in the flexible body's mesh.")
        return int(hit[0])

    @classmethod
    def from_reduced(cls, model, reduced: ReducedBody, *, geometric_stiffening=False,
                     support_nodes=None, stresses=False):
        """Invariants (and stiffening matrices) of a Craig–Bampton ``reduced`` body of
        ``model``; ``support_nodes`` (default: the interface nodes) hold the FE model for
        the stiffening load cases. ``stresses``: False (default; they cost
        8 n_modes Σ n_el k 6 bytes per layer), True (every group that computes stresses) or
        group indices: keep the modal stresses, see :func:`modal_stresses`."""
        _, M = model.assemble()
        s = model.mesh.nodes - reduced.center_of_mass
        Phi = reduced.mode_shapes
        inv = invariant_matrix(M, s, Phi)
        Kg = None
        if geometric_stiffening:
            sup = reduced.boundary_node_ids if support_nodes is None else support_nodes
            Kg = geometric_stiffness_matrices(model, M, s, Phi, sup)
        return cls(model.mesh.nodes.copy(), model.mesh.node_ids.copy(),
                   np.asarray(reduced.boundary_node_ids).copy(), reduced.mass,
                   np.asarray(reduced.center_of_mass, float).copy(),
                   np.asarray(reduced.inertia, float).copy(),
                   np.asarray(reduced.frequencies, float).copy(),
                   np.asarray(reduced.damping_ratios, float).copy(), Phi.copy(), inv, Kg,
                   _modal_stresses_option(model, Phi, stresses))

    @classmethod
    def from_modes(cls, model, mode_shapes, frequencies, *, damping_ratios=None,
                   interface_nodes=(), geometric_stiffening=False, support_nodes=None,
                   stresses=False):
        """A body from given mass-normalised modes (n_nodes, 6, nm) with Φᵀ K Φ =
        diag((2π f)²), e.g. the fixed-interface modes of a model with its attachment node
        fixed: the body frame then stays attached to that node (a "cantilever frame"),
        unlike the floating frame of :meth:`from_model`'s orthogonalised modes.
        ``stresses``: see :meth:`from_reduced`."""
        K, M = model.assemble()
        Phi = np.asarray(mode_shapes, float)
        f = np.asarray(frequencies, float)
        n = model.n_dofs
        P = Phi.reshape(n, -1)
        if not np.allclose(P.T @ (M @ P), np.eye(len(f)), atol=1e-8):
            raise ValueError("`mode_shapes` must be mass-normalised (Φᵀ M Φ = I).")
        Kr = P.T @ (K @ P)
        w2 = (2 * np.pi * f) ** 2
        if not np.allclose(Kr, np.diag(w2), atol=1e-8 * max(1.0, w2.max())):
            raise ValueError("`mode_shapes` and `frequencies` must satisfy Φᵀ K Φ = "
                             "diag((2π f)²).")
        from ..fe.craig_bampton import mass_properties, rigid_body_modes

        R = rigid_body_modes(model.mesh.nodes)
        mass, c, J = mass_properties(R.T @ (M @ R))
        s = model.mesh.nodes - c
        Kg = None
        if geometric_stiffening:
            if support_nodes is None:
                raise ValueError("geometric_stiffening needs `support_nodes`.")
            Kg = geometric_stiffness_matrices(model, M, s, Phi, support_nodes)
        zeta = np.zeros(len(f)) if damping_ratios is None else np.asarray(damping_ratios, float)
        return cls(model.mesh.nodes.copy(), model.mesh.node_ids.copy(),
                   np.asarray(interface_nodes, dtype=model.mesh.node_ids.dtype), mass, c, J, f,
                   zeta, Phi.copy(), invariant_matrix(M, s, Phi), Kg,
                   _modal_stresses_option(model, Phi, stresses))

    @classmethod
    def from_model(cls, model, interface_nodes, n_modes, *, max_frequency=None,
                   damping_bands=DEFAULT_DAMPING_BANDS, geometric_stiffening=False,
                   support_nodes=None, stresses=False):
        """Craig–Bampton reduce ``model`` (interface nodes, ``n_modes`` fixed-interface modes,
        all elastic orthogonalised modes kept) and build the flexible body; ``stresses``
        see :meth:`from_reduced`."""
        red = ReducedBody.from_model(model, interface_nodes, n_modes,
                                     max_frequency=max_frequency, damping_bands=damping_bands)
        return cls.from_reduced(model, red, geometric_stiffening=geometric_stiffening,
                                support_nodes=support_nodes, stresses=stresses)

    def truncated(self, n_modes) -> FlexibleBodyData:
        """The first ``n_modes`` modes (invariants recomputed from the stored ones)."""
        if not 0 <= n_modes <= self.n_modes:
            raise ValueError(f"`n_modes` must be in [0, {self.n_modes}], got {n_modes!r}.")
        nm, k = self.n_modes, int(n_modes)
        keep = np.r_[0:9 + 3 * k, 9 + 3 * nm:9 + 3 * nm + k]
        Kg = (None if self.geometric_stiffness is None
              else self.geometric_stiffness[:, :k, :k])
        ms = (None if self.modal_stresses is None
              else tuple(m.truncated(k) for m in self.modal_stresses))
        return dataclasses.replace(self, frequencies=self.frequencies[:k],
                                   damping_ratios=self.damping_ratios[:k],
                                   mode_shapes=self.mode_shapes[:, :, :k],
                                   invariants=self.invariants[np.ix_(keep, keep)],
                                   geometric_stiffness=Kg, modal_stresses=ms)

    # ------------------------------------------------------------------ stress recovery
    @property
    def modal_stresses_nbytes(self) -> int:
        """Memory [bytes] of the modal stresses (0 without them)."""
        return 0 if self.modal_stresses is None else sum(m.nbytes for m in self.modal_stresses)

    def stress_group(self, group=0) -> ModalStresses:
        """The :class:`ModalStresses` of FE model group index ``group``."""
        if self.modal_stresses is None:
            raise ValueError("this flexible body keeps no modal stresses; build it with "
                             "`stresses=True`.")
        for m in self.modal_stresses:
            if m.group == group:
                return m
        raise ValueError(f"`group` {group!r} has no modal stresses; groups with them: "
                         f"{[m.group for m in self.modal_stresses]}.")

    def stress(self, eta, group=0, layer=None) -> np.ndarray:
        """Element-node stresses σ(η) = Σ_k η_k σ_k (..., n_el, k, 6) [Pa] of FE model group
        ``group`` and ``layer`` (None: the group's only layer; "top"/"bottom" for shells, a
        fibre name for beams) for modal coordinates ``eta`` (..., n_modes), in FE (body)
        axes, Voigt order (xx, yy, zz, xy, yz, xz); element rows and nodes as in
        :meth:`stress_group`."""
        arr = self.stress_group(group).layer(layer)
        eta = np.asarray(eta, float)
        if eta.shape[-1:] != (self.n_modes,):
            raise ValueError(f"`eta` must have shape (..., {self.n_modes}), got {eta.shape}.")
        return np.tensordot(eta, arr, axes=(-1, 0))

    def von_mises(self, eta, group=0, layer=None) -> np.ndarray:
        """Von Mises stress (..., n_el, k) [Pa] of :meth:`stress`."""
        from ..fe.stress import von_mises

        return von_mises(self.stress(eta, group, layer))

    def signature(self) -> dict:
        """What identifies these modes in a run's info (fmbs.simulate writes it, and
        fmbs.stress.loads.BodyLoads.from_results checks it): the frequencies [Hz] and, per
        mode, the DOF of its leading entry and that entry (fe.modal.leading_entries: the
        first of the largest; the sign convention of fe.modal.mode_signs makes it positive).
        A run's η read with other modes (another reduction, a changed FE model) would give
        wrong stresses without an error."""
        if self.n_modes == 0:
            return {"frequencies": [], "probe_dofs": [], "probe_values": []}
        flat = self.mode_shapes.reshape(-1, self.n_modes)
        dof = leading_entries(flat)
        return {"frequencies": self.frequencies.tolist(), "probe_dofs": dof.tolist(),
                "probe_values": flat[dof, np.arange(self.n_modes)].tolist()}

    def check_signature(self, signature, what) -> None:
        """ValueError naming ``what`` if ``signature`` (:meth:`signature` of the modes a run
        used) does not match these modes within 1e-6 (round-off of another machine's
        eigensolver, not a different reduction)."""
        mine = self.signature()
        f, f0 = np.asarray(signature["frequencies"], float), np.asarray(mine["frequencies"])
        if f.shape != f0.shape or not np.allclose(f, f0, rtol=1e-6, atol=1e-9):
            raise ValueError(f"{what}: the run used {f.size} modes at {np.round(f, 4)[:6]} Hz, "
                             f"this body has {f0.size} at {np.round(f0, 4)[:6]} Hz: not the "
                             f"same flexible body.")
        if self.n_modes == 0:
            return
        flat = self.mode_shapes.reshape(-1, self.n_modes)
        dofs = np.asarray(signature["probe_dofs"], int)
        if dofs.size and (dofs.max() >= flat.shape[0] or dofs.min() < 0):
            raise ValueError(f"{what}: the run's modes have more DOFs than this body's mesh.")
        here = flat[dofs, np.arange(self.n_modes)]
        there = np.asarray(signature["probe_values"], float)
        bad = np.abs(here - there) > 1e-6 * np.abs(there)
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            raise ValueError(f"{what}: mode {k + 1} differs from the run's (its largest entry "
                             f"{there[k]:.6g} in the run, {here[k]:.6g} here: another "
                             f"reduction or a changed FE model); the modal coordinates of "
                             f"the run do not belong to these modes.")

    # ------------------------------------------------------------------ file
    _ARRAYS = ("nodes", "node_ids", "interface_node_ids", "center_of_mass", "inertia",
               "frequencies", "damping_ratios", "mode_shapes", "invariants")

    def save(self, path):
        """Write to one HDF5 file (``format``/``version`` attributes, one dataset each)."""
        with h5format.write(path, FILE_FORMAT, FILE_VERSION,
                            {k: getattr(self, k) for k in self._ARRAYS},
                            {"mass": self.mass}) as h5:
            if self.geometric_stiffness is not None:
                h5.create_dataset("geometric_stiffness", data=self.geometric_stiffness)
            if self.modal_stresses is not None:
                root = h5.create_group("modal_stresses")
                for m in self.modal_stresses:
                    g = root.create_group(f"group_{m.group}")
                    g.attrs["group"] = m.group
                    g.attrs["kind"] = m.kind
                    g.attrs["first_element"] = m.first_element
                    g.attrs["layers"] = list(m.layers)  # their order; HDF5 sorts names
                    g.create_dataset("element_nodes", data=m.element_nodes)
                    layers = g.create_group("layers")
                    for name, arr in m.layers.items():
                        layers.create_dataset(name, data=arr)

    @classmethod
    def load(cls, path) -> FlexibleBodyData:
        """Read a file written by :meth:`save`; ValueError naming the file otherwise."""
        with h5format.open_checked(path, FILE_FORMAT, FILE_VERSION, cls._ARRAYS,
                                   "FlexibleBodyData") as h5:
            data = {k: h5[k][()] for k in cls._ARRAYS}
            Kg = h5["geometric_stiffness"][()] if "geometric_stiffness" in h5 else None
            ms = _read_modal_stresses(h5["modal_stresses"]) if "modal_stresses" in h5 else None
            return cls(mass=float(h5.attrs["mass"]), geometric_stiffness=Kg, modal_stresses=ms,
                       **data)


def _text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def _read_modal_stresses(root):
    out = []
    for g in root.values():
        names = [_text(n) for n in g.attrs["layers"]]
        out.append(ModalStresses(int(g.attrs["group"]), _text(g.attrs["kind"]),
                                 int(g.attrs["first_element"]), g["element_nodes"][()],
                                 {n: g["layers"][n][()] for n in names}))
    return tuple(sorted(out, key=lambda m: m.group))


def _modal_stresses_option(model, Phi, stresses):
    """The ``stresses`` keyword of the constructors: False/None, True or group indices."""
    if stresses is None or stresses is False:
        return None
    return modal_stresses(model, Phi, stresses)
