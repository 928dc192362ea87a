"""Undamped modal analysis K phi = omega^2 M phi by shift-invert Lanczos (ARPACK)."""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = ["ModalResult", "modal_analysis"]

logger = logging.getLogger(__name__)

#: Default shift sigma = -DEFAULT_SHIFT_RTOL * omega_ref^2, omega_ref^2 the median of
#: diag(K)/diag(M): slightly below zero so K - sigma M is regular even with rigid modes.
DEFAULT_SHIFT_RTOL = 1e-10
#: A mode is rigid if |f| < RIGID_RTOL * f of the first elastic mode (a spectral gap).
RIGID_RTOL = 1e-2
#: With no gap found, all computed modes are rigid if |omega^2| < RIGID_ABS_RTOL omega_max^2,
#: omega_max^2 = max diag(K)/diag(M), a round-off level: an elastic eigenvalue that small
#: cannot be resolved in double precision anyway.
RIGID_ABS_RTOL = 1e-13
#: When the default shift finds rigid modes, the problem is solved once more at
#: sigma = -RIGID_REFINE_SHIFT * omega_1^2 (omega_1 the first elastic mode): the near-zero
#: default makes K - sigma M nearly singular and its LU solves lose digits. Measured on a
#: free-free beam wheelset with RBE3 bearings: run-to-run spread of the first elastic
#: frequencies 2e-4 relative at the default shift, 5e-12 at -0.1 omega_1^2.
RIGID_REFINE_SHIFT = 0.1
#: Problems this small (or asking for nearly all modes) are solved densely.
DENSE_MAX_DOFS = 12
#: seed of the fixed ARPACK start vector (_shift_invert)
ARPACK_SEED = 20260421


@dataclass(frozen=True)
class ModalResult:
    """Frequencies [Hz] ascending (negative for negative eigenvalues), mass-normalised mode
    shapes as full DOF vectors (n_dofs, n_modes), eigenvalues omega^2 and rigid-mode count."""

    frequencies: np.ndarray
    mode_shapes: np.ndarray
    eigenvalues: np.ndarray
    n_rigid: int
    shift: float

    @property
    def elastic_frequencies(self) -> np.ndarray:
        return self.frequencies[self.n_rigid:]

    def summary(self) -> str:
        f = ", ".join(f"{x:.6g}" for x in self.elastic_frequencies[:6])
        return (f"{len(self.frequencies)} modes, {self.n_rigid} rigid-body; "
                f"first elastic frequencies [Hz]: {f}")


def symmetric_lu(A):
    """Sparse LU of a symmetric matrix with SuperLU's symmetric mode (minimum degree on
    A + Aᵀ, diagonal pivots): 3-4x faster with a third of the fill of the default column
    ordering on shell models (measured on benchmarks/cb_shell_50k.py)."""
    return spla.splu(sp.csc_matrix(A), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                     options=dict(SymmetricMode=True))


def _label(labels, dof):
    return labels[dof] if labels is not None else f"DOF {dof}"


def count_rigid_modes(lam, omega_max2):
    """Number of leading (near-)zero eigenvalues, found as a spectral gap in |f|."""
    f = np.sqrt(np.abs(lam))
    for j in range(len(f) - 1, 0, -1):
        if f[j - 1] < RIGID_RTOL * f[j]:
            return j
    if np.all(np.abs(lam) < RIGID_ABS_RTOL * omega_max2):
        return len(lam)
    return 0


def modal_analysis(K, M, n_modes, *, free_dofs=None, shift=None, dof_labels=None,
                   allow_rigid=None, transform=None, factor=None):
    """Lowest ``n_modes`` modes of K phi = omega^2 M phi.

    Parameters
    ----------
    K, M : sparse or dense (n, n) symmetric arrays
        Stiffness and mass over all DOFs.
    n_modes : int
        Number of modes wanted.
    free_dofs : array of int, optional
        Unconstrained DOFs; the others are fixed to zero. Default: all DOFs (free-free).
        With ``transform``: the DOF each column of T stands for (the second result of
        ``FEModel.constraint_transform()``), used only to name DOFs in messages.
    shift : float, optional
        Shift sigma [(rad/s)^2] of the shift-invert transform. Default slightly below zero:
        ``-DEFAULT_SHIFT_RTOL * median(diag(K) / diag(M))``.
    dof_labels : sequence of str, optional
        Name of each DOF, used in error messages (``FEModel.dof_labels()``).
    allow_rigid : bool, optional
        Whether zero-frequency modes are accepted. Default: only when ``free_dofs`` is None.
        When not allowed, a zero mode means the constrained stiffness is singular (a
        mechanism) and a ValueError names the DOF moving most in it.
    factor : object with ``solve(b)``, optional
        A factorisation of K_f − shift·M_f over the free DOFs (e.g. :func:`symmetric_lu`),
        reused instead of factorising again; needs ``shift``.
    transform : sparse or dense (n, r) array, optional
        Constraint transformation u = T u_r (``FEModel.constraint_transform()``, e.g. with
        RBEs): the problem T^T K T, T^T M T is solved and the mode shapes are expanded to
        full DOF vectors T phi (still M-orthonormal). ``allow_rigid`` then defaults to
        True only when ``free_dofs`` is None, as without it.

    Returns
    -------
    ModalResult

    Notes
    -----
    Uses ``scipy.sparse.linalg.eigsh`` in shift-invert mode with a SuperLU factor of
    K - sigma M [1]_ (dense ``scipy.linalg.eigh`` for tiny problems). Mode shapes are
    re-normalised so that phi^T M phi = I. One mode more than asked is computed so that the
    gap after the last rigid mode is visible: the leading modes with
    |f| < RIGID_RTOL * f_next are counted as rigid. Round-off sets a floor on how well rigid
    and elastic modes separate: very fine Euler-Bernoulli meshes (element length much shorter
    than the section height) lose the gap.

    References
    ----------
    .. [1] R. B. Lehoucq, D. C. Sorensen, C. Yang, *ARPACK Users' Guide*, SIAM, 1998, §4.1.
    """
    K = sp.csr_matrix(K, dtype=float)
    M = sp.csr_matrix(M, dtype=float)
    n = K.shape[0]
    if K.shape != (n, n) or M.shape != (n, n):
        raise ValueError(f"`K` and `M` must be square with equal shapes, got {K.shape} "
                         f"and {M.shape}.")
    if transform is not None:
        return _modal_transformed(K, M, n_modes, sp.csc_matrix(transform, dtype=float),
                                  free_dofs, shift, dof_labels, allow_rigid)
    for name, A in (("K", K), ("M", M)):
        if not np.all(np.isfinite(A.data)):
            r = np.repeat(np.arange(n), np.diff(A.indptr))[~np.isfinite(A.data)][0]
            raise ValueError(f"`{name}` has non-finite entries (first at {_label(dof_labels, r)}).")
    free = np.arange(n) if free_dofs is None else np.unique(np.asarray(free_dofs, int))
    if free.size and (free[0] < 0 or free[-1] >= n):
        raise ValueError(f"`free_dofs` must lie in [0, {n}).")
    nf = free.size
    if int(n_modes) != n_modes or not 1 <= n_modes <= nf:
        raise ValueError(f"`n_modes` must be an integer in [1, {nf}], got {n_modes!r}.")
    n_modes = int(n_modes)
    if allow_rigid is None:
        allow_rigid = free_dofs is None
    Kf = K[free][:, free].tocsc()
    Mf = M[free][:, free].tocsc()
    kd, md = Kf.diagonal(), Mf.diagonal()
    if np.any(md < 0):
        raise ValueError(f"`M` has a negative diagonal at {_label(dof_labels, free[md < 0][0])}.")
    empty = (abs(Kf).sum(axis=0).A1 == 0) & (abs(Mf).sum(axis=0).A1 == 0)
    if np.any(empty):
        raise ValueError("singular problem: no stiffness and no mass at "
                         f"{_label(dof_labels, free[empty][0])}.")
    ratio = kd[md > 0] / md[md > 0]
    ratio = ratio[ratio > 0]
    omega_ref2 = float(np.median(ratio)) if ratio.size else 1.0
    omega_max2 = float(np.max(ratio)) if ratio.size else 1.0
    sigma = -DEFAULT_SHIFT_RTOL * omega_ref2 if shift is None else float(shift)
    if not np.isfinite(sigma):
        raise ValueError(f"`shift` must be finite, got {shift!r}.")

    # one mode more than asked, so that a gap after the last rigid mode can be seen
    k = min(n_modes + 1, nf)
    if nf <= DENSE_MAX_DOFS or k >= nf - 1:
        lam, phi = sla.eigh(Kf.toarray(), Mf.toarray(), subset_by_index=[0, k - 1])
    else:
        if factor is not None and shift is None:
            raise ValueError("`factor` needs the `shift` it was made with.")
        lam, phi = _shift_invert(Kf, Mf, k, sigma, factor)
        if shift is None and allow_rigid:
            # rigid modes at the near-zero default shift: K - sigma M is nearly singular and
            # its LU solves lose digits; solve again well away from zero (see the constant)
            order = np.argsort(lam)
            n_r = count_rigid_modes(lam[order], omega_max2)
            if 0 < n_r < len(lam) and lam[order][n_r] > 0:
                sigma2 = -RIGID_REFINE_SHIFT * lam[order][n_r]
                if abs(sigma2) > abs(sigma):
                    try:
                        lam, phi = _shift_invert(Kf, Mf, k, sigma2)
                        sigma = sigma2
                    except ValueError:
                        pass
    order = np.argsort(lam)
    lam, phi = lam[order], phi[:, order]
    if not np.all(np.isfinite(lam)):
        raise ValueError("eigensolver returned non-finite eigenvalues.")
    phi = phi / np.sqrt(np.einsum("ij,ij->j", phi, Mf @ phi))
    phi = phi * mode_signs(phi)

    n_rigid = min(count_rigid_modes(lam, omega_max2), n_modes)
    lam, phi = lam[:n_modes], phi[:, :n_modes]
    if n_rigid and not allow_rigid:
        energy = np.abs(phi[:, 0] * (Mf @ phi[:, 0]))  # kinetic share, unit-independent
        j = int(np.argmax(energy))
        raise ValueError(
            f"the constrained stiffness is singular (a mechanism): {n_rigid} zero-frequency "
            f"mode(s); the first moves {_label(dof_labels, free[j])} most (kinetic energy). "
            "Add constraints or pass allow_rigid=True.")
    shapes = np.zeros((n, n_modes))
    shapes[free] = phi
    freqs = np.sign(lam) * np.sqrt(np.abs(lam)) / (2.0 * np.pi)
    result = ModalResult(freqs, shapes, lam, n_rigid, sigma)
    logger.info("modal_analysis: %s", result.summary())
    return result


def _shift_invert(Kf, Mf, k, sigma, lu=None):
    """k eigenpairs of (Kf, Mf) nearest sigma by ARPACK shift-invert with a SuperLU factor
    (``lu`` if given)."""
    n = Kf.shape[0]
    try:
        lu = symmetric_lu(Kf - sigma * Mf) if lu is None else lu
    except RuntimeError as exc:
        raise ValueError(f"K - shift*M is exactly singular at shift {sigma:g} ({exc}); "
                         "the constrained stiffness is singular where there is no mass "
                         "(a massless mechanism).") from exc
    op = spla.LinearOperator((n, n), matvec=lu.solve, dtype=float)
    # a fixed start vector: ARPACK's random one makes a degenerate eigenspace's basis (and,
    # with it, a reduced body's modal coordinates) differ from run to run
    v0 = np.random.default_rng(ARPACK_SEED).standard_normal(n)
    return spla.eigsh(Kf, k=k, M=Mf, sigma=sigma, which="LM", OPinv=op, v0=v0)


#: relative band within which entries of a mode count as its largest (a symmetric structure's
#: antisymmetric modes have pairs of equal magnitude and opposite sign, equal to round-off)
LEADING_TOL = 1e-6


def leading_entries(shapes):
    """Row index per column of ``shapes`` (n, k): the first entry whose magnitude is within
    LEADING_TOL of the column's largest. Unlike argmax it does not depend on round-off when
    two entries are equal (mirror-image nodes of a symmetric model)."""
    a = np.abs(np.asarray(shapes))
    return np.argmax(a >= (1.0 - LEADING_TOL) * a.max(axis=0), axis=0)


def mode_signs(shapes):
    """±1 per column of ``shapes`` (n, k) that makes its leading entry (:func:`leading_entries`,
    the first of the largest-magnitude ones) positive: the sign convention of every mode fmbs
    computes, so that the same model gives the same modal coordinates in every run (an
    eigensolver's sign is arbitrary, and so is the order of equal entries by round-off)."""
    shapes = np.asarray(shapes)
    if shapes.size == 0:
        return np.ones(shapes.shape[-1])
    top = shapes[leading_entries(shapes), np.arange(shapes.shape[1])]
    return np.where(top < 0.0, -1.0, 1.0)


def _modal_transformed(K, M, n_modes, T, retained, shift, dof_labels, allow_rigid):
    """modal_analysis on T^T K T, T^T M T; mode shapes expanded with T."""
    r = T.shape[1]
    if T.shape[0] != K.shape[0]:
        raise ValueError(f"`transform` must have {K.shape[0]} rows, got shape {T.shape}.")
    labels = None
    if retained is not None:
        retained = np.asarray(retained, int).ravel()
        if retained.shape != (r,):
            raise ValueError(f"with `transform`, `free_dofs` must name the {r} DOFs of its "
                             f"columns, got {retained.shape[0]}.")
        if dof_labels is not None:
            labels = [dof_labels[d] for d in retained]
    K_r = (T.T @ K @ T).tocsr()
    M_r = (T.T @ M @ T).tocsr()
    K_r = 0.5 * (K_r + K_r.T)
    M_r = 0.5 * (M_r + M_r.T)
    res = modal_analysis(K_r, M_r, n_modes, shift=shift, dof_labels=labels,
                         allow_rigid=retained is None if allow_rigid is None else allow_rigid)
    shapes = np.asarray(T @ res.mode_shapes)
    return ModalResult(res.frequencies, shapes, res.eigenvalues, res.n_rigid, res.shift)
