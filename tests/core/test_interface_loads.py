"""InterfaceLoads (fmbs/interface_loads.py): the marker wrenches of a flexible body against
the element channels and the balance of the body's frame (Newton–Euler)."""

import numpy as np
import pytest

import fmbs
from fmbs import fe
from fmbs.flexible.data import FlexibleBodyData
from fmbs.flexible.kernels import inertia_force
from fmbs.interface_loads import InterfaceLoads
from fmbs.statics import static_equilibrium

G = np.array([0.0, 0.0, -9.81])
K_SPRING, C_SPRING = 2.0e4, 50.0


@pytest.fixture(scope="module")
def beam_data():
    """Steel beam 1 m, 50 × 20 mm, 10 elements (7.85 kg), Craig–Bampton on nodes 1, 6, 11."""
    model = fe.FEModel(fe.Mesh.line((0, 0, 0), (1.0, 0, 0), 10))
    model.add_beams("beam", fe.Rectangle(0.05, 0.02),
                    fe.IsotropicMaterial(E=210e9, nu=0.3, rho=7850.0), orientation=(0, 1, 0))
    return FlexibleBodyData.from_model(model, [1, 6, 11], 4,
                                       damping_bands=((0.0, np.inf, 0.02),))


def hung_beam(data, *, tilt=0.0):
    """The beam held by a spherical joint at node 1 (beam marker i, its axes turned) and hung
    on two vertical spring-dampers at nodes 6 and 11 (ground marker i, beam marker j);
    ``tilt`` [m] moves the spring tops sideways so the beam swings in a run."""
    model = fmbs.Model("hung", gravity=tuple(G))
    beam = model.add_flexible_body("beam", data)
    model.add_spherical("pin", beam.add_marker("pin", node=1, z_axis=(0, 1, 1)),
                        model.ground.add_marker("pin"))
    for name, node, x in (("mid", 6, 0.5), ("end", 11, 1.0)):
        top = model.ground.add_marker(f"top_{name}", (x, tilt, 1.0))
        model.add_spring_damper(f"spring_{name}", top, beam.add_marker(name, node=node),
                                stiffness=K_SPRING, damping=C_SPRING, free_length=0.999)
    beam.add_marker("unused", node=3)
    return model.finalize()


def first_moment(system, slot=0):
    """∫ u dm = C1 η per mode (3, nm): the invariants' T–Φ block (flexible/kernels.py)."""
    nm = system.flex_qoff[slot + 1] - system.flex_qoff[slot]
    inv = system.flex_inv[system.flex_inv_ptr[slot]:system.flex_inv_ptr[slot + 1]]
    return inv.reshape(9 + 4 * nm, 9 + 4 * nm)[0:3, 9 + 3 * nm:]


def frame_balance(system, il, q, wrench):
    """(Σ F_B, Σ (s × F + M)_B about the frame origin) of the marker wrenches at q."""
    s = system
    R = s._R[il.b]
    lever = (s._mS[il._m]) @ R  # deformed offsets of the markers, body axes
    return wrench[:, :3].sum(0), (np.cross(lever, wrench[:, :3]) + wrench[:, 3:]).sum(0)


def test_static_wrenches_match_channels_and_balance(beam_data):
    """Static equilibrium: each spring marker's wrench is the spring channel's tension along
    its line (analytic: F u toward the ground marker, no moment about the node, where the
    line force acts); the pin's is −(the joint channel, marker i axes) in body axes (the beam
    is body I); Σ F + m g_B = 0 and Σ (s × F + M) + (C1 η) × g_B = 0 about the frame origin
    (gravity on the deformed body). Tolerance 1e-9 of the weight (m g and m g L): the
    statics converge to a force residual of 1e-10 (scaled), the rest is round-off."""
    s = hung_beam(beam_data)
    eq = static_equilibrium(s)
    il = InterfaceLoads(s, "beam")
    assert il.markers == ("pin", "mid", "end")  # 'unused' is in no element: no loads
    np.testing.assert_array_equal(il.node_ids, [1, 6, 11])
    w = il.evaluate(0.0, eq.q, np.zeros(s.nv), eq.lam)
    R = s._R[il.b].copy()
    weight = beam_data.mass * 9.81
    tol = 1e-9 * weight
    for k, name in ((1, "mid"), (2, "end")):
        F = eq.channels[f"force/spring_{name}/force"]
        m = il._m[k]
        top = s.marker_paths.index(f"ground.top_{name}")
        u = s._mP[top] - s._mP[m]
        np.testing.assert_allclose(w[k, :3], F * R.T @ (u / np.linalg.norm(u)), atol=tol)
        np.testing.assert_allclose(w[k, 3:], 0.0, atol=tol)
        assert F > 0.3 * weight  # the springs carry the beam
    A_i = s._mA[il._m[0]]  # axes of the beam's pin marker (deformed), world
    np.testing.assert_allclose(w[0, :3], -R.T @ A_i @ eq.channels["joint/pin/force"], atol=tol)
    np.testing.assert_allclose(w[0, 3:], 0.0, atol=tol)
    F, M = frame_balance(s, il, eq.q, w)
    eta = eq.q[s.nq_rigid:]
    g_B = R.T @ G
    np.testing.assert_allclose(F + beam_data.mass * g_B, 0.0, atol=tol)
    np.testing.assert_allclose(M + np.cross(first_moment(s) @ eta, g_B), 0.0, atol=tol)


def test_errors(beam_data):
    s = hung_beam(beam_data)
    with pytest.raises(ValueError, match=r"'ground'.*flexible bodies: \['beam'\]"):
        InterfaceLoads(s, "ground")
    il = InterfaceLoads(s, "beam")
    with pytest.raises(ValueError, match="`lam` need"):
        il.evaluate(0.0, s.q0, s.v0, np.zeros(1))


def test_newton_euler_in_a_run_rigid_truncation(beam_data):
    """The beam with its modes truncated to 0 (a rigid body with the same markers), swinging
    for 0.2 s: Σ F_B + m g_B = m a_B and Σ (s × F + M) = J ω̇ + ω × J ω (Newton–Euler about
    the centre of mass, body axes) at every stored point, with v̇ and λ of
    ``system.accelerations``: exact up to round-off (asserted 1e-9 of m g, m g L). With the
    run's own multipliers (integrated, GGL, rtol 1e-8) the same balance holds to the
    integrator's error: measured 6e-8 of m g, asserted 1e-6."""
    s = hung_beam(beam_data.truncated(0), tilt=0.1)
    assert s.n_flex == 0 and s.fm_marker.size == 3
    res = fmbs.simulate(s, 0.2, dt_out=0.01, rtol=1e-8, atol=1e-10)
    il = InterfaceLoads(s, "beam")
    m, J = s.mass[il.b], s.J[il.b]
    weight = m * 9.81
    for t, q, v, lam in zip(res.t, res.q, res.v, res.lam):
        a, lam_a = s.accelerations(t, q, v, lam_guess=lam)
        for lam_used, tol in ((lam_a, 1e-9), (lam, 1e-6)):
            w = il.evaluate(t, q, v, lam_used)
            R = s._R[il.b].copy()
            F, M = frame_balance(s, il, q, w)
            om, om_d = v[3:6], a[3:6]
            np.testing.assert_allclose(F + m * R.T @ G, m * R.T @ a[:3], atol=tol * weight)
            np.testing.assert_allclose(M, J @ om_d + np.cross(om, J @ om), atol=tol * weight)
    assert np.abs(res.v[:, :6]).max() > 0.05  # it moves


def test_newton_euler_of_the_flexible_frame(beam_data):
    """With 4 modes ("full" invariants), swinging for 20 ms, at every stored point with v̇, λ
    of ``system.accelerations``: Σ F_B + m g_B equals the frame's inertia force Q_v of
    Hamel's equations (``flexible.kernels.inertia_force`` at the state and its
    accelerations: the equations of motion's own frame row) to round-off, asserted 1e-9 of
    m g. Against m a_B alone (the first moment of these modes, C1 η, is 1e-15 kg m) it
    differs by the invariants' rotation–deformation coupling T_aᵀ M E_b Φ_k η_k (the
    consistent beam mass couples translations and nodal rotations): measured 1.1e-5 of m g,
    asserted 5e-5."""
    s = hung_beam(beam_data.truncated(4), tilt=0.1)
    res = fmbs.simulate(s, 0.02, dt_out=1e-3, rtol=1e-7, atol=1e-9)
    il = InterfaceLoads(s, "beam")
    m, nm = s.mass[il.b], 4
    inv = s.flex_inv[s.flex_inv_ptr[0]:s.flex_inv_ptr[1]].reshape(9 + 4 * nm, 9 + 4 * nm)
    state = s.state()
    for t, q, v, lam in zip(res.t, res.q, res.v, res.lam):
        a, lam_a = s.accelerations(t, q, v, lam_guess=lam, state=state)
        w = il.evaluate(t, q, v, lam_a, state)
        R = s._R[il.b].copy()
        Q = np.empty(6 + nm)
        inertia_force(inv, nm, 0, q[s.nq_rigid:], R.T @ v[:3], v[3:6], v[s.nv_rigid:],
                      R.T @ a[:3], a[3:6], a[s.nv_rigid:], Q)
        F = w[:, :3].sum(0) + m * R.T @ G
        np.testing.assert_allclose(F, Q[:3], atol=1e-9 * m * 9.81)
        np.testing.assert_allclose(F, m * R.T @ a[:3], atol=5e-5 * m * 9.81)
    assert np.abs(res.q[:, s.nq_rigid:]).max() > 0


def test_families_off_the_body_are_skipped_and_change_nothing(beam_data):
    """A second body on a bushing to the ground (a family with no element on the beam) and a
    spring-damper of the beam's family from it to the beam's 'unused' marker: the bushing's
    family is skipped, the spring's kept, and the wrenches equal those of evaluating every
    family, bit for bit (the skipped ones add nothing to the beam's markers)."""
    model = fmbs.Model("hung_plus", gravity=tuple(G))
    beam = model.add_flexible_body("beam", beam_data)
    model.add_spherical("pin", beam.add_marker("pin", node=1), model.ground.add_marker("pin"))
    box = model.add_body("box", mass=2.0, inertia=(0.1, 0.1, 0.1), position=(0.5, 0.0, -0.5))
    model.add_bushing("mount", model.ground.add_marker("mount", (0.5, 0.0, -0.5)),
                      box.add_marker("c"), stiffness=(1e4,) * 6, damping=(10.0,) * 6)
    model.add_spring_damper("link", box.add_marker("top"), beam.add_marker("mid", node=6),
                            stiffness=K_SPRING, damping=C_SPRING, free_length=0.4)
    s = model.finalize()
    il = InterfaceLoads(s, "beam")
    kept = {type(f).__name__ for f in il._families}
    every = {type(f).__name__ for f in s.families}
    assert len(il._families) == len(s.families) - 1 and len(kept) == len(every) - 1
    rng = np.random.default_rng(4)
    q = s.q0 + 1e-3 * rng.standard_normal(s.nq)
    v = 0.1 * rng.standard_normal(s.nv)
    lam = rng.standard_normal(s.keep_rows.size)
    w = il.evaluate(0.0, q, v, lam)
    il._families = list(s.families)
    np.testing.assert_array_equal(w, il.evaluate(0.0, q, v, lam))
    assert np.abs(w[il.markers.index("mid")]).max() > 0.0
