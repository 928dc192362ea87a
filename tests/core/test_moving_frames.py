"""Moving reference frames (``Model.add_frame``, model.MovingFrame): markers in prescribed
motion with no unknowns. Their constraint terms against the time derivatives of Φ, their
dynamics against closed forms and an independent integration, and their work in the energy
balance."""

import numpy as np
import pytest
from numba import njit
from scipy.integrate import solve_ivp

import fmbs
from fmbs import timefn


@njit
def _offset_z(t, x, p, out):
    """Φ = z + 0.1 x² − p0 t: a user row with an explicit time dependence (linear in t: the
    user rows' γ leaves out ∂²Φ/∂t², joints/user.py)."""
    out[0] = x[2] + 0.1 * x[0] ** 2 - p[0] * t
    out[1] = 0.2 * x[0]
    out[3] = 1.0
    out[7] = -p[0]


def _general_frame(m, name="f"):
    """A frame in general motion: every coordinate moves, smoothly, with nonzero rates and
    accelerations at the times probed."""
    return m.add_frame(name, x=timefn.harmonic(0.4, 1.3, 0.2, 1.0),
                       y=timefn.polynomial(0.2, -0.7, 0.3), z=timefn.harmonic(0.1, 2.1),
                       angle_z=timefn.polynomial(0.3, 0.9, -0.2),
                       angle_y=timefn.harmonic(0.25, 1.7, 0.4),
                       angle_x=timefn.harmonic(0.35, 0.8, -0.3, 0.1))


def _rows_model():
    """Every row kind with a frame marker on either side: a spherical joint (DOT2), a
    revolute with its driven angle (DOT2, DOT1, ANGLE), a prismatic (DOT1, DOT2) and a user
    row (USER), between two bodies and two moving frames."""
    m = fmbs.Model("frames", gravity=(0, 0, -9.81))
    f = _general_frame(m)
    g = m.add_frame("g", angle_x=timefn.polynomial(0.0, 0.6, 0.5), y=timefn.harmonic(0.3, 1.1))
    a = m.add_body("a", mass=2.0, inertia=(0.3, 0.4, 0.5), com=(0.05, 0.0, -0.02))
    b = m.add_body("b", mass=1.0, inertia=(0.2, 0.2, 0.1))
    m.add_spherical("ball", f.add_marker("ball", (0.3, -0.2, 0.1)), a.add_marker("ball"))
    m.add_revolute("hinge", a.add_marker("hinge", (0.1, 0.4, 0.0), z_axis=(0, 1, 1)),
                   f.add_marker("hinge", (0.0, 0.5, 0.2), z_axis=(1, 0, 1)))
    m.add_joint_driver("hinge_angle", "hinge", "angle", timefn.harmonic(0.5, 1.9))
    m.add_prismatic("slide", g.add_marker("slide", (0.2, 0.1, 0.0), z_axis=(0, 1, 0)),
                    b.add_marker("slide", (0.0, 0.1, 0.3), z_axis=(1, 0, 1)))
    m.add_user_constraint("user", f.add_marker("user", (0.0, 0.0, 0.4)), b.add_marker("user"),
                          _offset_z, [0.05])
    return m.finalize(assemble=False)


def _random_state(s, rng):
    q = np.zeros(s.nq)
    for k in range(s.n_bodies):
        q[7 * k:7 * k + 3] = rng.normal(0, 0.5, 3)
        quat = rng.normal(size=4)
        q[7 * k + 3:7 * k + 7] = quat / np.linalg.norm(quat)
    return q, rng.normal(0, 0.8, s.nv)


@pytest.mark.parametrize("t", [0.0, 0.37, 1.4])
def test_constraint_terms_are_the_time_derivatives_of_phi(t):
    """For any (q, v) (not on the constraints): Φ̇ = G v + Φ_t, and at v̇ = 0,
    γ = −d/dt (G v + Φ_t), the derivatives along q̇(q, v) and t by central differences
    (step 1e-5: truncation ~1e-10, round-off ~1e-11 of values ~1); every row, with a frame
    marker as marker i or j, in general motion (all six coordinates). Tolerance 1e-7 (measured
    1e-9); the user row's γ 1e-6, the round-off of its second difference of Φ (step 1e-4,
    joints/user.py; measured 1e-7)."""
    s = _rows_model()
    rng = np.random.default_rng(7)
    rows = s.state().rows
    assert {s.row_kind_names[r] for r in rows} == {"dot1", "dot2", "angle", "user"}
    for _ in range(3):
        q, v = _random_state(s, rng)
        qd = s.kinematic_rates(q, v)
        phi, G, phit, gamma = (a.copy() for a in s.constraint_terms(t, q, v))
        assert np.all(np.abs(phi) > 0) and np.any(np.abs(phit) > 0.1)
        h = 1e-5
        plus = [a.copy() for a in s.constraint_terms(t + h, q + h * qd, v)]
        minus = [a.copy() for a in s.constraint_terms(t - h, q - h * qd, v)]
        np.testing.assert_allclose((plus[0] - minus[0]) / (2 * h), G @ v + phit, atol=1e-7)
        rate_p = plus[1] @ v + plus[2]
        rate_m = minus[1] @ v + minus[2]
        user = np.array([s.row_kind_names[r] == "user" for r in rows])
        err = np.abs(-(rate_p - rate_m) / (2 * h) - gamma)
        assert err[~user].max() < 1e-7 and err[user].max() < 1e-6, err


def test_frame_markers_follow_the_frame():
    """A frame marker's world pose is the frame's (x, y, z) + R s and R R_m with
    R = Rz(ψ) Ry(θ) Rx(φ) from scipy's intrinsic 'ZYX' Euler angles; its velocity and
    angular velocity are the central differences of that pose (1e-8)."""
    from scipy.spatial.transform import Rotation

    s = _rows_model()
    f = s.model.frames["f"]
    k = s.marker_paths.index("f.ball")
    q, v = _random_state(s, np.random.default_rng(1))

    def pose(t):
        x, y, z, psi, th, ph = (f.functions[c](t)[0] for c in
                                ("x", "y", "z", "angle_z", "angle_y", "angle_x"))
        R = Rotation.from_euler("ZYX", [psi, th, ph]).as_matrix()
        return np.array([x, y, z]) + R @ np.array([0.3, -0.2, 0.1]), R

    p, R = pose(0.0)  # the frame's pose at t = 0 as a body's initial pose
    np.testing.assert_allclose(f.position + f.orientation @ [0.3, -0.2, 0.1], p, atol=1e-15)
    s._kinematics(q, v, 0.0)
    fk = s._frames[0]
    np.testing.assert_allclose(f.orientation, R, atol=1e-15)
    np.testing.assert_allclose(f.velocity, fk[12:15], atol=1e-15)
    np.testing.assert_allclose(f.angular_velocity, fk[15:18], atol=1e-15)
    t, h = 0.6, 1e-6
    s._kinematics(q, v, t)
    p, R = pose(t)
    np.testing.assert_allclose(s._mP[k], p, atol=1e-12)
    np.testing.assert_allclose(s._mA[k], R, atol=1e-12)
    (p1, R1), (p0, R0) = pose(t + h), pose(t - h)
    np.testing.assert_allclose(s._mV[k], (p1 - p0) / (2 * h), atol=1e-8)
    Om = (R1 - R0) / (2 * h) @ R.T
    np.testing.assert_allclose(s._mW[k], [Om[2, 1], Om[0, 2], Om[1, 0]], atol=1e-8)


def test_bead_on_a_spinning_rod_runs_out_as_cosh():
    """A bead free on a rod (a prismatic joint on a frame turning at ω about z, no gravity):
    r = r0 cosh ωt, and the rod pushes it with 2 m ω ṙ = 2 m ω² r0 sinh ωt (the Coriolis
    force); the kinetic energy ½ m (ṙ² + ω² r²) + ½ J ω² comes from the frame's work λ Φ_t,
    so the energy balance holds. Tolerances: r 1e-7 relative (rtol 1e-9), balance drift 1e-5
    of the energy gained."""
    w, r0, mass = 2.0, 0.5, 1.5
    m = fmbs.Model("bead", gravity=(0, 0, 0))
    rod = m.add_frame("rod", angle_z=timefn.polynomial(0.0, w))
    bead = m.add_body("bead", mass=mass, inertia=(0.01, 0.01, 0.02), position=(r0, 0, 0),
                      velocity=(0, w * r0, 0), angular_velocity=(0, 0, w))
    m.add_prismatic("rod", rod.add_marker("axis", z_axis=(1, 0, 0)),
                    bead.add_marker("axis", z_axis=(1, 0, 0)))
    s = m.finalize()
    assert s.nq == 7 and s.frame_names == ["rod"]
    assert "moving frames (no unknowns): rod" in s.describe()
    res = fmbs.simulate(s, 1.0, dt_out=0.01, rtol=1e-9, atol=1e-11)
    r = np.hypot(res.q[:, 0], res.q[:, 1])
    np.testing.assert_allclose(r, r0 * np.cosh(w * res.t), rtol=1e-7)
    np.testing.assert_allclose(np.arctan2(res.q[:, 1], res.q[:, 0]),
                               np.angle(np.exp(1j * w * res.t)), atol=1e-7)
    B = res.channel("system/energy_balance")
    gained = B[-1, 0] - B[0, 0]
    assert gained == pytest.approx(0.5 * mass * w**2 * r0**2 * (2 * np.sinh(w) ** 2), rel=1e-6)
    assert np.abs(B[:, -1] - B[0, -1]).max() < 1e-5 * gained


def test_base_excited_oscillator_against_the_scalar_ode():
    """A mass on a bushing (k, c along x) to a frame shaken as X sin Ωt, sliding along x on the
    ground: m ẍ + c (ẋ − Ẋ) + k (x − X) = 0, against solve_ivp (Radau, rtol 1e-11) on that
    ODE (1e-7 m of a 1e-2 m motion); the frame's work through the bushing keeps the energy
    balance (drift below 1e-4 of the energy dissipated)."""
    mass, k, c, X, Om = 2.0, 800.0, 6.0, 0.01, 15.0
    m = fmbs.Model("shaker", gravity=(0, 0, -9.81))
    table = m.add_frame("table", x=timefn.harmonic(X, Om))
    body = m.add_body("mass", mass=mass, inertia=(0.1, 0.1, 0.1))
    m.add_prismatic("guide", m.ground.add_marker("guide", z_axis=(1, 0, 0)),
                    body.add_marker("guide", z_axis=(1, 0, 0)))
    m.add_bushing("spring", table.add_marker("seat"), body.add_marker("seat"),
                  stiffness=(k, 0, 0, 0, 0, 0), damping=(c, 0, 0, 0, 0, 0))
    res = fmbs.simulate(m.finalize(), 2.0, dt_out=0.005, rtol=1e-9, atol=1e-11)

    def ode(t, y):
        return [y[1], -(c * (y[1] - X * Om * np.cos(Om * t)) + k * (y[0] - X * np.sin(Om * t)))
                / mass]

    ref = solve_ivp(ode, (0, 2.0), [0.0, 0.0], method="Radau", t_eval=res.t, rtol=1e-11,
                    atol=1e-14)
    np.testing.assert_allclose(res.q[:, 0], ref.y[0], atol=1e-7)
    B = res.channel("system/energy_balance")
    dissipated = B[-1, 4]
    assert dissipated > 0.01
    assert np.abs(B[:, -1] - B[0, -1]).max() < 1e-4 * dissipated


def test_frame_errors_are_named():
    m = fmbs.Model("bad", gravity=(0, 0, 0))
    m.add_body("a", mass=1.0, inertia=(1, 1, 1))
    with pytest.raises(ValueError, match="duplicate body name 'a'"):
        m.add_frame("a", x=1.0)
    u = m.add_input("travel", 0.0)
    with pytest.raises(TypeError, match="frame 'f': `x` is the model input 'travel'"):
        m.add_frame("f", x=u)
    with pytest.raises(TypeError, match="frame 'f': `angle_z` must be a real number"):
        m.add_frame("f", angle_z="fast")
    fr = m.add_frame("f", y=2.0)
    with pytest.raises(ValueError, match="duplicate body name 'f'"):
        m.add_body("f", mass=1.0, inertia=(1, 1, 1))
    fr.add_marker("p")
    assert m.body("f") is fr and m._marker("f.p", "here") is fr.marker("p")
    # an element between the ground and a frame, or a load on a frame, acts on no body
    m.add_revolute("hinge", m.ground.add_marker("g"), fr.add_marker("q"))
    with pytest.raises(ValueError, match="joint 'hinge' has its markers on 'f', 'ground' only"):
        m.finalize()
    m2 = fmbs.Model("bad2", gravity=(0, 0, 0))
    m2.add_body("a", mass=1.0, inertia=(1, 1, 1), free=True)
    f2 = m2.add_frame("f", x=1.0)
    m2.add_force("push", f2.add_marker("p"), force=(1.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="force element 'push' has its markers on 'f' only"):
        m2.finalize()
