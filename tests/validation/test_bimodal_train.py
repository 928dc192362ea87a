"""The bimodal train (models/bimodal_train.py, validation/bimodal_train.py; Arczewski & Frączek
§4): the cistern's shell model against Flügge's thin-cylinder frequencies and its mass against
the closed form, and the quick run of two side-block friction laws."""

import numpy as np
import pytest

from models import bimodal_train as bt
from models import y25_bogie
from validation import bimodal_train as vb
from validation.cylinder_shell import shell_matrix


def flugge(n_modes):
    """Lowest frequencies [Hz] of the cistern's tube with shear-diaphragm ends (Flügge's
    equations, Leissa ch. 2; validation/cylinder_shell.py's determinant) and their (m, n)."""
    E, nu, rho = bt.STEEL.E, bt.STEEL.nu, bt.STEEL.rho
    k = bt.WALL**2 / (12 * bt.RADIUS**2)
    scale = np.sqrt(E / (rho * (1 - nu**2))) / bt.RADIUS / (2 * np.pi)
    rows = sorted((scale * np.sqrt(np.linalg.eigvalsh(shell_matrix(
        m * np.pi * bt.RADIUS / bt.LENGTH, n, k, nu))[0]), m, n)
        for m in range(1, 5) for n in range(1, 12))
    return np.array([r[0] for r in rows[:n_modes]]), [r[1:] for r in rows[:n_modes]]


def test_cistern_tube_against_flugge():
    """The model's mesh (36 × 24 MITC4 cells) of the tube with shear-diaphragm ends: each
    of the four lowest (m, n) pairs (cos and sin modes) within 8 % of Flügge and above it
    (a coarse displacement mesh is stiff; measured +2.5 to +6.3 %, 40 × 30 cells give
    +1.6 to +2.7 %: it converges to Flügge)."""
    from fmbs.fe.modal import modal_analysis

    model, _ = bt.cistern_fe(ends="diaphragm")
    K, M = model.assemble()
    res = modal_analysis(K, M, 9, free_dofs=model.free_dofs(), allow_rigid=True,
                         shift=-(2 * np.pi * 2.0) ** 2)
    assert res.n_rigid == 1   # the axial translation these ends allow
    f = res.frequencies[1:9]
    ref, mn = flugge(4)
    pairs = f.reshape(4, 2)
    assert np.allclose(pairs[:, 0], pairs[:, 1], rtol=1e-6)   # cos and sin modes
    err = pairs[:, 0] / ref - 1
    assert np.all(err > 0) and np.all(err < 0.08), (err, mn)


def test_cistern_mass_and_reduction():
    """Mass against the closed form ρ (2π R L t + 2 π R² t_end) (the 36-gon's perimeter is
    0.13 % short of the circle's: 0.3 % tolerance), the full tank's fuel exactly added, and
    the Craig–Bampton body's first free-free modes within 0.5 % of the full FE model's
    (the static constraint modes and 4 fixed-interface modes span them)."""
    rho = bt.STEEL.rho
    shell = rho * (2 * np.pi * bt.RADIUS * bt.LENGTH * bt.WALL
                   + 2 * np.pi * bt.RADIUS**2 * bt.END_PLATE)
    empty = bt.cistern_data(4)
    assert empty.mass == pytest.approx(shell, rel=3e-3)
    full = bt.cistern_data(4, full=True)
    fuel = bt.FUEL_DENSITY * np.pi * bt.RADIUS**2 * bt.LENGTH
    assert full.mass - empty.mass == pytest.approx(fuel, rel=1e-9)
    model, _ = bt.cistern_fe()
    free = model.modal(10)
    assert free.n_rigid == 6
    assert np.allclose(empty.frequencies[:4], free.frequencies[6:10], rtol=5e-3)


def test_bad_arguments():
    with pytest.raises(ValueError, match="law"):
        bt.build_model("dry")
    with pytest.raises(ValueError, match="track"):
        bt.build_model("coulomb", track="ballast")
    with pytest.raises(ValueError, match="n_modes"):
        bt.cistern_data(95)
    with pytest.raises(ValueError, match="wavelength"):
        bt.alignment(0.0, wavelength=-1.0)
    with pytest.raises(ValueError, match="ends"):
        bt.cistern_fe(ends="open")
    with pytest.raises(ValueError, match="load"):
        y25_bogie.add_bogie(None, 1, 0.0, 1.0, load=float("nan"), friction={}, track=None,
                            t_run=1.0, table=None, rails=None)


@pytest.fixture(scope="module")
def quick():
    return vb.run(quick=True, plot=False)


def test_friction_within_capacity(quick):
    """Neither law's friction force exceeds μ N (the law's peak μ; N the slide's reaction):
    the regularised law by construction, the stiction constraint by its switch to slip at
    |λ| = μ_s N (located on the dense output: 0.1 % tolerance)."""
    for law, ratio in quick["friction_over_capacity"].items():
        assert 0 < ratio <= 1 + 1e-3, law


def test_nadal_and_stiction_counts(quick):
    """Y/Q below Nadal's limit (1.2 at the S1002 flange angle ≈ 70° and μ = 0.36, the
    paper's criterion, Fig. 12), and the stiction law switches and restarts."""
    assert quick["nadal_limit"] == pytest.approx(1.2, abs=0.02)
    assert quick["nadal_margin"] > 0
    assert quick["switches"]["coulomb_stiction"] >= 2
    assert quick["restarts"]["coulomb_stiction"] >= 1
    assert set(quick["wall_s"]) == {"coulomb", "coulomb_stiction"}


def test_law_changes_the_force(quick):
    """The paper's pattern in the quick run: the blocks of bogie 1 reach μ N with both laws
    (F/(μN) = 1 at the peaks), so the stiction law's peak exceeds the Coulomb law's by
    μ_s/μ_d = 0.4/0.3 (5 %: the blocks' normal forces differ between the runs by the roll
    load; measured 1.32)."""
    peaks = quick["side_block_force_peak_N"]
    assert peaks["coulomb_stiction"] > peaks["coulomb"]
    assert quick["ratio_max_min"] == pytest.approx(0.4 / 0.3, rel=0.05)
    for law in peaks:
        assert quick["friction_over_capacity"][law] > 0.99, law
