"""The sparse path of the iteration matrix: the entry list of fmbs/jacobian_coo.py against the
dense matrix of compiled.jacobian_jit (the same operations: equal entries), the BDF run through
it against the dense run, and the growth of the sparse factors with the number of bodies."""

import numpy as np
import pytest
import scipy.sparse as sp

from fmbs import compiled as kernels
from fmbs.formulations import MultibodyDAE
from fmbs.integrate.sparse_lu import _offsets
from fmbs.jacobian_coo import coo_pattern, jacobian_coo_jit, jacobian_yp_coo_jit
from fmbs.simulate import SPARSE_FROM, linear_algebra, simulate
from models import carbody_beam, spatial_chain, wheelset_on_flexible_track


def dense_and_sparse(dae, t, y, yp, cj):
    """(J, B) of the dense kernels and of the entry lists, as n × n arrays."""
    n = y.size
    J, B = np.zeros((n, n)), np.zeros((n, n))
    kernels.jacobian_jit(t, y, yp, cj, dae.args, J.T)     # column-major: J.T is the matrix
    kernels.jacobian_yp_jit(t, y, yp, cj, dae.args, B.T)
    rows, cols = coo_pattern(dae.args, t, y, yp)
    V = np.zeros((rows.size, 1), order="F")
    jacobian_coo_jit(t, y, yp, cj, dae.args, V)
    Js = sp.coo_matrix((V[:, 0], (rows, cols)), shape=(n, n)).toarray()
    jacobian_yp_coo_jit(t, y, yp, cj, dae.args, V)
    Bs = sp.coo_matrix((V[:, 0], (rows, cols)), shape=(n, n)).toarray()
    return J.T, B.T, Js, Bs


def moving_state(dae, seed):
    """A consistent start moved off rest: velocities and rates of a random size, so the
    velocity-dependent (gyroscopic, damping, creep) entries are not zero."""
    y, yp = dae.initial_values(None, None, 0.0)
    rng = np.random.default_rng(seed)
    return y + 1e-2 * rng.standard_normal(y.size), yp + 1e-2 * rng.standard_normal(y.size)


@pytest.mark.parametrize("build, formulation", [
    (lambda: spatial_chain.build_model(6), "ggl"),
    (lambda: spatial_chain.build_model(6), "index1"),
    (lambda: carbody_beam.build_model(4), "ggl"),                 # a flexible body
    (lambda: wheelset_on_flexible_track.build_model(0.2), "ggl"),  # wheel-rail contact
])
def test_entry_list_equals_the_dense_matrix(build, formulation):
    # The same finite differences and exact blocks as the dense kernel, only stored as a
    # list: entries equal to 1e-12 relative to the matrix's largest (summation order of
    # repeated positions is the only difference), the pattern covering every nonzero.
    system = build().finalize()
    dae = MultibodyDAE(system, formulation)
    y, yp = moving_state(dae, 3)
    for cj in (1.0, 437.0):
        J, B, Js, Bs = dense_and_sparse(dae, 0.01, y, yp, cj)
        assert np.count_nonzero(J) > 0
        np.testing.assert_allclose(Js, J, rtol=0, atol=1e-12 * np.abs(J).max())
        np.testing.assert_allclose(Bs, B, rtol=0, atol=1e-12 * np.abs(B).max())


def test_sparse_run_equals_dense_run():
    # The 25-bar chain, 1 s (the scaling benchmark's case): the same matrices, factored by
    # two LUs, so the runs agree to the error test's tolerance (rtol = atol = 1e-6;
    # tolerance 1e-5 m on the positions, ten times the tolerance on ~1 m coordinates).
    system = spatial_chain.build_model(25).finalize()
    runs = [simulate(system, 1.0, dt_out=0.05, rtol=1e-6, atol=1e-6, linear_solver=kind)
            for kind in ("dense", "sparse")]
    dense, sparse = runs
    assert dense.t.size == sparse.t.size == 21
    assert np.abs(sparse.q - dense.q).max() < 1e-5
    assert abs(sparse.info["stats"]["n_steps"] - dense.info["stats"]["n_steps"]) < 0.1 * (
        dense.info["stats"]["n_steps"])


def test_keep_jacobian_on_the_sparse_path():
    # jac_yp in the same entry order: the re-formed matrix J + (cj' - cj) dF/dy' of a kept
    # Jacobian, so a run with keep_jacobian agrees with the dense one (as above).
    system = spatial_chain.build_model(8).finalize()
    runs = [simulate(system, 0.5, dt_out=0.05, keep_jacobian=True, linear_solver=kind)
            for kind in ("dense", "sparse")]
    assert np.abs(runs[1].q - runs[0].q).max() < 1e-5


def factors(n_bars):
    system = spatial_chain.build_model(n_bars).finalize()
    dae = MultibodyDAE(system, "ggl")
    y, yp = moving_state(dae, 1)
    solver, jac, _ = linear_algebra("sparse", dae, 0.0, y, yp, False)
    A = np.zeros((1, solver.rows.size))
    jac(0.0, y, yp, 300.0, dae.args, A.T)
    fw, iw = solver.work_arrays(y.size)
    assert solver.factor(A, fw, iw) == 0
    o = _offsets(iw)
    b = np.arange(y.size, dtype=float)
    x = b.copy()
    solver.solve(A, fw, iw, x)
    Jm = sp.coo_matrix((A[0], (solver.rows, solver.cols)), shape=(y.size,) * 2).tocsr()
    assert np.linalg.norm(Jm @ x - b) < 1e-10 * np.linalg.norm(b)
    return A.size, iw[o[10] + y.size] + iw[o[11] + y.size]


def test_sparse_factors_grow_linearly():
    # The chain's matrix is banded in the minimum-degree order: entries and nnz(L + U) grow
    # like N (ratio 8 from 25 to 200 bars); a dense or quadratic fill would give 64.
    e25, f25 = factors(25)
    e200, f200 = factors(200)
    assert e200 / e25 < 8.5
    assert f200 / f25 < 12


def test_auto_selects_by_size():
    for n_bars, kind in ((10, "dense"), (25, "sparse")):
        dae = MultibodyDAE(spatial_chain.build_model(n_bars).finalize(), "ggl")
        y, yp = dae.initial_values(None, None, 0.0)
        assert (y.size >= SPARSE_FROM) == (kind == "sparse")
        solver, jac, _ = linear_algebra("auto", dae, 0.0, y, yp, False)
        assert (solver is None) == (kind == "dense")
        assert jac is (kernels.jacobian_jit if kind == "dense" else jacobian_coo_jit)
