"""Beam natural frequencies against closed-form references.

References are computed first (characteristic equations solved with scipy), then compared.
Euler-Bernoulli: f = (beta L)^2 / (2 pi L^2) sqrt(E I / (rho A)) with cos(bL) cosh(bL) = -1
(clamped-free) or +1 (free-free); the tabulated values of VALIDATION.md are checked against
the roots. Timoshenko (simply supported): the frequency equation of Han, Benaroya & Wei,
J. Sound Vib. 225(5):935-988, 1999, eq. for the hinged-hinged beam.
"""

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.stats import linregress

from fmbs import fe

STEEL = fe.IsotropicMaterial(E=210e9, nu=0.3, rho=7850.0)
L = 1.0
RECT = fe.Rectangle(0.05, 0.02)  # b along local y, h along local z: x-z bending is softest

BETA_L_CLAMPED_FREE = (1.8751, 4.6941, 7.8548, 10.9955)
BETA_L_FREE_FREE = (4.7300, 7.8532, 10.9956, 14.1372)

# Global DOF components of each plane/motion for a beam along global x with local y = global y.
XZ_BENDING = (2, 4)  # uz, ry
AXIAL = (0,)
TORSION = (3,)


def beta_l_roots(sign, guesses):
    """Roots of cos(x) cosh(x) = sign, written as cos(x) - sign / cosh(x) = 0."""
    g = lambda x: np.cos(x) - sign / np.cosh(x)  # noqa: E731
    return np.array([brentq(g, x0 - 0.05, x0 + 0.05, xtol=1e-14) for x0 in guesses])


def eb_frequencies(beta_l, section, material, length):
    return beta_l**2 / (2 * np.pi * length**2) * np.sqrt(
        material.E * section.Iy / (material.rho * section.A))


def beam_model(n_el, section=RECT, theory="euler-bernoulli", length=L):
    model = fe.FEModel(fe.Mesh.line((0, 0, 0), (length, 0, 0), n_el))
    model.add_beams("beam", section, STEEL, orientation=(0, 1, 0), theory=theory)
    return model


def modes_in(model, result, components, fraction=0.99):
    """Frequencies of the modes whose kinetic energy lies (> fraction) in ``components``."""
    _, M = model.assemble()
    phi = result.mode_shapes
    energy = phi * (M @ phi)
    mask = np.zeros(phi.shape[0], bool)
    for c in components:
        mask[c::6] = True
    share = energy[mask].sum(axis=0) / energy.sum(axis=0)
    return result.frequencies[share > fraction]


def test_tabulated_beta_l_match_roots():
    """VALIDATION.md values are the roots rounded to 4 decimals (tolerance 5e-5 + rounding)."""
    np.testing.assert_allclose(beta_l_roots(-1, BETA_L_CLAMPED_FREE), BETA_L_CLAMPED_FREE,
                               atol=6e-5, rtol=0)
    np.testing.assert_allclose(beta_l_roots(+1, BETA_L_FREE_FREE), BETA_L_FREE_FREE,
                               atol=6e-5, rtol=0)


def test_cantilever_bending_converges():
    """(a) First four x-z bending frequencies; relative error falls monotonically with mesh
    refinement 4, 8, 16, 32 elements, f1 error < 1e-4 at 32 elements, and the
    log-log slope of the f1 error is -4 +- 0.2 (consistent-mass Hermite beam, h^4)."""
    f_ref = eb_frequencies(beta_l_roots(-1, BETA_L_CLAMPED_FREE), RECT, STEEL, L)
    errors = []
    for n_el in (4, 8, 16, 32):
        model = beam_model(n_el)
        model.fix(1, "123456")
        f = modes_in(model, model.modal(12), XZ_BENDING)[:4]
        assert len(f) == 4
        errors.append(np.abs(f - f_ref) / f_ref)
    errors = np.array(errors)
    assert np.all(np.diff(errors, axis=0) < 0), errors
    assert errors[-1, 0] < 1e-4
    assert np.all(errors[-1] < 1e-4)
    slope = linregress(np.log([4, 8, 16, 32]), np.log(errors[:, 0])).slope
    assert abs(slope + 4.0) < 0.2, slope


def test_free_free_rigid_modes_and_bending():
    """(b) Free-free: 6 rigid-body modes detected; first four x-z bending frequencies within
    1e-4 relative of the beta-L free-free values (32 elements)."""
    model = beam_model(32)
    res = model.modal(16)
    assert res.n_rigid == 6
    assert np.all(np.abs(res.frequencies[:6]) < 1e-3 * res.frequencies[6])
    f_ref = eb_frequencies(beta_l_roots(+1, BETA_L_FREE_FREE), RECT, STEEL, L)
    _, M = model.assemble()
    elastic = fe.ModalResult(res.frequencies[6:], res.mode_shapes[:, 6:],
                             res.eigenvalues[6:], 0, res.shift)
    f = modes_in(model, elastic, XZ_BENDING)[:4]
    np.testing.assert_allclose(f, f_ref, rtol=1e-4)
    # mass normalisation of the returned full-DOF shapes
    np.testing.assert_allclose(res.mode_shapes.T @ M @ res.mode_shapes, np.eye(16), atol=1e-8)


def timoshenko_ss_frequency(n, section, material, length):
    """Lower root of the hinged-hinged Timoshenko frequency equation for mode n.

    With w = W sin(k x), psi = Psi cos(k x), k = n pi / L, the equations
    rho A w_tt = kappa G A (w'' - psi'), rho I psi_tt = E I psi'' + kappa G A (w' - psi)
    give det [[kGA k^2 - rho A w^2, -kGA k], [-kGA k, E I k^2 + kGA - rho I w^2]] = 0,
    a quadratic in w^2.
    """
    E, G, rho = material.E, material.G, material.rho
    A, I = section.A, section.Iy
    kGA = section.kz(material.nu) * G * A
    k = n * np.pi / length
    a = rho * A * rho * I
    b = -(rho * A * (E * I * k**2 + kGA) + rho * I * kGA * k**2)
    c = kGA * k**2 * (E * I * k**2 + kGA) - (kGA * k) ** 2
    w2 = np.roots([a, b, c])
    return np.sqrt(np.min(w2.real)) / (2 * np.pi)


def test_timoshenko_simply_supported_thick_beam():
    """(c) L/h = 5 hinged-hinged beam: Timoshenko element within 0.5 % of the analytic
    Timoshenko frequency, and below the Euler-Bernoulli value."""
    section = fe.Rectangle(0.1, 0.2)
    length = 5 * section.h
    model = beam_model(40, section, "timoshenko", length)
    model.fix(1, "1234")
    model.fix(41, "23")
    f = modes_in(model, model.modal(10), XZ_BENDING)[0]
    f_timo = timoshenko_ss_frequency(1, section, STEEL, length)
    f_eb = np.pi / (2 * length**2) * np.sqrt(STEEL.E * section.Iy / (STEEL.rho * section.A))
    assert abs(f - f_timo) / f_timo < 5e-3
    assert f < f_eb
    assert f_timo < 0.95 * f_eb  # the case is thick enough for shear to matter


@pytest.mark.parametrize("kind", ["axial", "torsion"])
def test_clamped_free_bar(kind):
    """(d) First axial f = sqrt(E/rho) / 4L and torsional f = sqrt(G J / (rho Ip)) / 4L of
    a clamped-free tube (J = Ip); linear bar elements, 40 elements: error ~ (kh)^2/24 =
    6e-5, tolerance 2e-4."""
    tube = fe.Tube(0.05, 0.005)
    model = beam_model(40, tube)
    model.fix(1, "123456")
    res = model.modal(24)
    if kind == "axial":
        f = modes_in(model, res, AXIAL)[0]
        f_ref = np.sqrt(STEEL.E / STEEL.rho) / (4 * L)
    else:
        f = modes_in(model, res, TORSION)[0]
        f_ref = np.sqrt(STEEL.G * tube.J / (STEEL.rho * tube.Ip)) / (4 * L)
    assert abs(f - f_ref) / f_ref < 2e-4
