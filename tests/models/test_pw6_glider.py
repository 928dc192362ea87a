"""models/pw6_glider.py (Arczewski & Frączek, §5.1–5.4): the parametric shell fuselage against
its own geometry and the full FE eigensolution, the in-flight trim against the lever rule, the
glider at rest on its wheels against a hand calculation, and the errors of bad input."""

import numpy as np
import pytest

from fmbs.statics import static_equilibrium
from models import pw6_glider as pw6


@pytest.fixture(scope="module")
def coarse():
    return pw6.fuselage_body(n_fixed=12, **pw6.COARSE)


def _area(x0, x1, n_x=2000, n_phi=400):
    """Area [m²] of the parametric surface (pw6_glider.section's ellipses) between x0 and x1
    by the midpoint rule on |r_x × r_φ| (r_x by central differences) over a fine grid."""
    x = np.linspace(x0, x1, n_x + 1)
    xm = 0.5 * (x[1:] + x[:-1])
    h = 1e-7
    phi = (np.arange(n_phi) + 0.5) * 2 * np.pi / n_phi
    b, a, zc = pw6.section(xm)
    db, da, dzc = [(p - q) / (2 * h) for p, q in zip(pw6.section(xm + h), pw6.section(xm - h))]
    s, c = np.sin(phi)[None, :], np.cos(phi)[None, :]
    r_x = np.stack([np.ones((xm.size, n_phi)), da[:, None] * s, dzc[:, None] - db[:, None] * c],
                   -1)
    r_p = np.stack([np.zeros((xm.size, n_phi)), a[:, None] * c, b[:, None] * s], -1)
    dA = np.linalg.norm(np.cross(r_x, r_p), axis=-1)
    return dA.sum() * (x[1] - x[0]) * 2 * np.pi / n_phi


def test_mesh_size_and_shell_mass_against_the_surface_integral():
    """The default mesh has 24 × 84 = 2016 quads (the paper: 2125); its shell mass equals
    ρ (t_pod A_pod + t_boom A_boom + t_pod π a b) with the areas of the parametric surface
    integrated on a fine grid and the nose cap's ellipse, within 1 % (flat quads under-estimate
    a curved surface's area by O(h²)); the FE mass matrix's translation mass equals the parts'
    mass (shell and point masses) to 1e-9 (element mass matrices: an independent route)."""
    fus = pw6.fuselage_fe()
    assert fus.n_quads == 2016
    b0, a0, _ = pw6.section(0.0)
    ref = pw6.DURALUMIN.rho * (pw6.THICKNESS_POD * (_area(0.0, pw6.X_POD_END) + np.pi * a0 * b0)
                               + pw6.THICKNESS_BOOM * _area(pw6.X_POD_END, pw6.LENGTH))
    assert fus.shell_mass == pytest.approx(ref, rel=0.01)
    _, M = fus.model.assemble()
    u = np.zeros((fus.model.mesh.n_nodes, 6))
    u[:, 2] = 1.0
    assert u.ravel() @ (M @ u.ravel()) == pytest.approx(fus.mass, rel=1e-9)


def test_craig_bampton_frequencies_against_the_full_fe_model(coarse):
    """The reduced body's first six elastic frequencies equal those of the free FE model (with
    its RBEs) within 1 % (measured: 0.55 % at the fourth, below 0.05 % at the others): the
    interface's static modes plus 12 fixed-interface modes span the lowest free modes
    (Rayleigh–Ritz: the reduced ones lie above)."""
    fus, data = coarse
    full = fus.model.modal(12).frequencies[6:12]
    assert np.all(data.frequencies[:6] >= full * (1 - 1e-9))
    np.testing.assert_allclose(data.frequencies[:6], full, rtol=1e-2)


def test_trim_balances_the_glider_in_flight(coarse):
    """Lift + tail load = m g, and their moment about the centre of mass vanishes (the lever
    rule): the in-flight equilibrium's hold reaction is below 1e-9 m g in force and 1e-4 m g ℓ
    in moment (measured 1.1e-5: the trim takes the undeformed lever arms, the deformation
    moves the load points by millimetres; 0.5 N m is a pitch acceleration of 3e-4 rad/s²)."""
    _, data = coarse
    L, T = pw6.trim_loads(data)
    m, cg = pw6._mass_properties(data)
    W = m * pw6.GRAVITY
    assert L + T == pytest.approx(W, rel=1e-12)
    assert L * (pw6.X_WING - cg[0]) + T * (pw6.X_TAIL - cg[0]) == pytest.approx(0.0, abs=1e-9 * W)
    _, eq = pw6.trim(data.truncated(8), *pw6.trim_loads(data.truncated(8)))
    assert np.linalg.norm(eq.channels["joint/hold/force"]) < 1e-9 * W
    assert np.linalg.norm(eq.channels["joint/hold/torque"]) < 1e-4 * W * pw6.LENGTH


def test_static_sink_on_both_wheels_against_the_hand_calculation():
    """At rest (no lift) on both wheels: the tyre loads sum to m g (1e-6) and split by the
    lever rule about the contact points (0.5 %: the contacts move by the tyre and gear
    deflections, a few cm against 1.9 m); the tyre deflections are F/k (the law, 1e-9); the
    absorber carries (F_main − m_gear g) ARM / HORN (the bellcrank's levers; 3 %: the
    bellcrank turns about 0.1 rad under the load, which changes the levers by that order)."""
    g = pw6.build(8, mesh=pw6.COARSE, n_fixed=12, lift=False)
    s = g.model.finalize()
    eq = static_equilibrium(s)
    ch = eq.channels
    Fm, Ff = -ch["force/tyre_main/force"], -ch["force/tyre_front/force"]
    W = g.mass * pw6.GRAVITY
    assert Fm + Ff == pytest.approx(W, rel=1e-6)
    x_main = pw6.X_PIVOT + pw6.ARM[0]
    assert Fm == pytest.approx(W * (g.cg[0] - pw6.X_FRONT) / (x_main - pw6.X_FRONT), rel=5e-3)
    assert ch["force/tyre_main/penetration"] == pytest.approx(Fm / pw6.K_TYRE_MAIN, rel=1e-9)
    assert ch["force/tyre_front/penetration"] == pytest.approx(Ff / pw6.K_TYRE_FRONT, rel=1e-9)
    F_abs = (Fm - pw6.GEAR_MASS * pw6.GRAVITY) * pw6.ARM[0] / pw6.HORN
    assert -ch["force/absorber/force"] == pytest.approx(F_abs, rel=0.03)


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_around=10, n_along=36), "multiple of 4"),
    (dict(n_around=12, n_along=5), "n_along"),
    (dict(n_around=12.5, n_along=36), "integer"),
    (dict(n_around=-4, n_along=36), "> 0"),
])
def test_bad_mesh_parameters_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        pw6.fuselage_fe(**kwargs)


def test_bad_build_arguments_raise(coarse):
    with pytest.raises(TypeError, match="n_around"):
        pw6.fuselage_fe(n_around="24")
    with pytest.raises(ValueError, match="unknown keys"):
        pw6.build(8, mesh={"n_rings": 10})
    with pytest.raises(ValueError, match="n_modes"):
        pw6.build(10_000, mesh=pw6.COARSE, n_fixed=12)
    with pytest.raises(ValueError, match="sink_rate"):
        pw6.build(8, mesh=pw6.COARSE, n_fixed=12, sink_rate=-1.0)


def test_reduction_cache_is_keyed_and_exact(tmp_path, monkeypatch):
    """The reduction cached on disk loads equal to the fresh one (bit for bit: HDF5 keeps
    float64), and its key changes with the mesh and with the fixed-interface modes."""
    monkeypatch.setenv("FMBS_CACHE", str(tmp_path))
    pw6._fuselage_and_data.cache_clear()
    try:
        _, fresh = pw6.fuselage_body(n_fixed=6, **pw6.COARSE)
        assert len(list(tmp_path.glob("pw6_fuselage_*.h5"))) == 1
        pw6._fuselage_and_data.cache_clear()
        _, cached = pw6.fuselage_body(n_fixed=6, **pw6.COARSE)
    finally:
        pw6._fuselage_and_data.cache_clear()
    np.testing.assert_array_equal(cached.frequencies, fresh.frequencies)
    np.testing.assert_array_equal(cached.mode_shapes, fresh.mode_shapes)
    np.testing.assert_array_equal(cached.modal_stresses[0].layers["top"],
                                  fresh.modal_stresses[0].layers["top"])
    fus = pw6.fuselage_fe(**pw6.COARSE)
    keys = {pw6.reduction_key(fus, 6), pw6.reduction_key(fus, 12),
            pw6.reduction_key(pw6.fuselage_fe(16, 36), 6)}
    assert len(keys) == 3
