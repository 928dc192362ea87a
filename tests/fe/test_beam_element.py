"""Element-level properties of the batched 3D beam kernel and the sparse assembly."""

import numpy as np
import pytest

from fmbs import fe

STEEL = fe.IsotropicMaterial(E=210e9, nu=0.3, rho=7850.0)


def random_rotation(seed):
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q * np.linalg.det(q)


def single_beam(start, end, orientation, theory):
    model = fe.FEModel(fe.Mesh(np.array([start, end], float)))
    model.add_beams([[1, 2]], fe.Rectangle(0.05, 0.02), STEEL, orientation, theory=theory)
    return model


@pytest.mark.parametrize("theory", ["euler-bernoulli", "timoshenko"])
def test_element_has_six_rigid_modes_in_any_orientation(theory):
    """Global K of an arbitrarily oriented element: symmetric, PSD, null space of dim 6."""
    Q = random_rotation(1)
    K, M = single_beam((0.1, 0.2, 0.3), Q @ [0.7, 0, 0] + (0.1, 0.2, 0.3), Q[:, 1],
                       theory).assemble()
    K, M = K.toarray(), M.toarray()
    np.testing.assert_allclose(K, K.T, atol=1e-6 * abs(K).max())
    np.testing.assert_allclose(M, M.T, atol=1e-12 * abs(M).max())
    w = np.linalg.eigvalsh(K)
    assert np.sum(np.abs(w) < 1e-9 * w.max()) == 6
    assert np.all(np.linalg.eigvalsh(M) > 0)


@pytest.mark.parametrize("theory", ["euler-bernoulli", "timoshenko"])
def test_frequencies_invariant_under_rotation(theory):
    """A 10-element cantilever along a rotated axis has the same spectrum (1e-9)."""
    def freqs(Q):
        mesh = fe.Mesh.line((0, 0, 0), Q @ [1.0, 0, 0], 10)
        model = fe.FEModel(mesh)
        model.add_beams("beam", fe.Rectangle(0.05, 0.02), STEEL, Q[:, 1], theory=theory)
        model.fix(1)
        return model.modal(8).frequencies

    np.testing.assert_allclose(freqs(random_rotation(3)), freqs(np.eye(3)), rtol=1e-9)


def test_timoshenko_tends_to_euler_bernoulli_stiffness():
    """Phi -> 0 as the beam gets slender; the stiffness matrices coincide (1e-5 at L/h=500)."""
    kw = dict(start=(0, 0, 0), end=(10.0, 0, 0), orientation=(0, 1, 0))
    Ke = single_beam(theory="euler-bernoulli", **kw).assemble()[0].toarray()
    Kt = single_beam(theory="timoshenko", **kw).assemble()[0].toarray()
    np.testing.assert_allclose(Kt, Ke, rtol=1e-5, atol=1e-5 * abs(Ke).max())


def test_total_mass_and_point_mass():
    """Rigid translation picks up rho A L plus the point mass exactly."""
    model = fe.FEModel(fe.Mesh.line((0, 0, 0), (2.0, 0, 0), 5))
    sec = fe.Rectangle(0.05, 0.02)
    model.add_beams("beam", sec, STEEL, (0, 0, 1))
    model.add_point_mass(6, 3.0, np.diag([1.0, 2.0, 3.0]))
    _, M = model.assemble()
    for c in range(3):
        u = np.zeros(M.shape[0])
        u[c::6] = 1.0
        assert u @ M @ u == pytest.approx(STEEL.rho * sec.A * 2.0 + 3.0, rel=1e-12)
    assert M[6 * 5 + 4, 6 * 5 + 4] > 2.0


@pytest.mark.parametrize("n_el, theory", [(1, "euler-bernoulli"), (200, "timoshenko"),
                                          (200, "euler-bernoulli")])
def test_rigid_modes_counted_dense_and_sparse_paths(n_el, theory):
    """Free-free: 6 rigid modes are reported, by the dense (1 element) and ARPACK paths."""
    model = fe.FEModel(fe.Mesh.line((0, 0, 0), (1.0, 0, 0), n_el))
    model.add_beams("beam", fe.Rectangle(0.05, 0.02), STEEL, (0, 1, 0), theory=theory)
    res = model.modal(8)
    assert res.n_rigid == 6
    assert len(res.elastic_frequencies) == 2
    assert "6 rigid-body" in res.summary()
