"""The same FE model reduces to the same modes in every run (fmbs.fe.modal.mode_signs and the
fixed ARPACK start vector): a Results file's modal coordinates are read back with a body
reduced again, in another process (fmbs durability, BodyLoads.from_results), so a flipped
mode would flip its stresses. Before the fix two reductions of the carbody beam in one
process differed by 0.047 in its mode shapes (opposite signs)."""

import numpy as np

from fmbs import fe
from fmbs.flexible.data import FlexibleBodyData


def _beam(section, n=60):
    model = fe.FEModel(fe.Mesh.line((0, 0, 0), (2.0, 0, 0), n))
    model.add_beams("beam", section, fe.IsotropicMaterial(E=210e9, nu=0.3, rho=7850.0),
                    orientation=(0, 1, 0))
    return model


def test_two_reductions_give_identical_modes_with_the_sign_convention():
    """A 60-element beam (366 DOFs: ARPACK, not the dense solver) reduced twice: identical
    shapes to the bit, and every mode's leading entry (the first of its largest-magnitude
    ones) is positive."""
    from fmbs.fe.modal import leading_entries

    model = _beam(fe.Rectangle(0.08, 0.02))
    a, b = (FlexibleBodyData.from_model(model, [1, 31, 61], 8) for _ in range(2))
    assert np.array_equal(a.mode_shapes, b.mode_shapes)
    flat = a.mode_shapes.reshape(-1, a.n_modes)
    top = flat[leading_entries(flat), np.arange(a.n_modes)]
    assert np.all(top > 0.0)
    assert np.all(np.abs(top) >= (1 - 1e-6) * np.abs(flat).max(axis=0))


def test_a_degenerate_pair_keeps_its_basis():
    """A square tube bends alike in both planes (pairs of equal frequencies, a degenerate
    eigenspace whose basis ARPACK's random start vector would rotate): two modal analyses give
    the same shapes."""
    model = _beam(fe.Tube(0.05, 0.004))
    r1, r2 = model.modal(10), model.modal(10)
    f = r1.frequencies
    assert np.any(np.isclose(f[1:], f[:-1], rtol=1e-8) & (f[1:] > 1.0))  # a pair exists
    assert np.array_equal(r1.mode_shapes, r2.mode_shapes)


def test_mirror_image_entries_do_not_flip_the_sign():
    """An antisymmetric mode of a symmetric structure has two largest entries of equal
    magnitude and opposite sign; which one argmax finds is decided by round-off (another BLAS
    thread count flipped the ICE-1 carbody's mode 4 between `fmbs run` and `fmbs
    durability`). The convention takes the first of the entries within LEADING_TOL of the
    largest, whichever is larger by 1e-15."""
    from fmbs.fe.modal import leading_entries, mode_signs

    a = np.array([[0.3], [-0.0118452], [0.5], [0.0118452]]) * np.array([[0.0], [1], [0], [1]])
    for eps in (0.0, 1e-17, -1e-17):
        x = a.copy()
        x[3, 0] += eps
        assert leading_entries(x)[0] == 1
        assert (x * mode_signs(x))[1, 0] > 0.0 and (-x * mode_signs(-x))[1, 0] > 0.0
    # a clear largest entry is still found wherever it is
    y = np.array([[0.1, -0.2], [-0.9, 0.2 + 1e-3], [0.5, 0.0]])
    assert list(leading_entries(y)) == [1, 1]
    assert list(mode_signs(y)) == [-1.0, 1.0]
