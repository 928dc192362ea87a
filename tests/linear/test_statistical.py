"""fmbs.linear.statistical against the closed form of the Gaussian equivalent linearization of
the Duffing oscillator under white force (Roberts & Spanos, *Random Vibration and Statistical
Linearization*, §5.3): m z̈ + c ż + k1 z + k3 z³ = f(t), f white of two-sided PSD S0 per rad/s.
The equivalent stiffness is k_eq = k1 + 3 k3 σ² and the linear response σ² = π S0/(c k_eq),
so the self-consistent σ² solves 3 k3 σ⁴ + k1 σ² − π S0/c = 0:

    σ² = σ0² (√(1 + 12 ε σ0²) − 1)/(6 ε σ0²),   σ0² = π S0/(c k1), ε = k3/k1.

The cubic spring is a user force with a describing-function hook (Model.add_user_force), so
the iteration runs through linearize's harmonic balance as the wheel–rail contact does."""

import numpy as np
import pytest
from numba import njit
from scipy import optimize, special

import fmbs
from fmbs.linear import spectra
from fmbs.linear.excitation import Excitation, process
from fmbs.linear.statespace import StateSpace
from fmbs.linear.statistical import _with_amplitudes, statistical_linearization

MASS, K1, DAMPING = 1.0, 100.0, 2.0  # kg, N/m, N s/m
S0 = 0.5  # two-sided force PSD [N²/(rad/s)]
SIGMA0_SQ = np.pi * S0 / (DAMPING * K1)  # variance of the linear oscillator [m²]
AMPLITUDE = {"cubic": "force/cubic/displacement[z]"}


@njit(cache=True)
def cubic_spring(t, x, xd, lam, p, w):
    """Tension −(F0 + k1 z + k3 z³ + c ż) along z on body J; p = (k1, k3, c, F0)."""
    z = x[2]
    w[2] = -(p[3] + p[0] * z + p[1] * z ** 3 + p[2] * xd[2])


def cubic_describing(params, x, amplitude, kind):
    """The spring quasi-linearized about z̄ = x[2]: slope N = k1 + 3 k3 (z̄² + σ²) (gauss) or
    k1 + 3 k3 (z̄² + A²/4) (sine), and the offset that keeps F(z̄) (Gelb & Vander Velde, ch. 2)."""
    k1, k3, c, f0 = params
    z = x[2]
    spread = amplitude ** 2 if kind == "gauss" else 0.25 * amplitude ** 2
    slope = k1 + 3.0 * k3 * (z * z + spread)
    return np.array([slope, 0.0, c, f0 + k1 * z + k3 * z ** 3 - slope * z])


def duffing(k3):
    m = fmbs.Model("duffing", gravity=(0.0, 0.0, 0.0))
    body = m.add_body("body", mass=MASS, inertia=(1.0, 1.0, 1.0))
    m.add_prismatic("slide", m.ground.add_marker("guide"), body.add_marker("c"))
    m.add_user_force("cubic", "ground.guide", "body.c", cubic_spring,
                     params=(K1, k3, DAMPING, 0.0), describing_function=cubic_describing)
    m.add_force("noise", "body.c", force=(0.0, 0.0, m.add_input("f", 0.0)))
    return m.finalize()


def white_force():
    return Excitation((process("force", spectra.white_noise(2 * S0, unit="N", per="rad/s"),
                               {"f": 1.0}),))


def closed_form(eps_sigma0_sq):
    """σ²/σ0² of the self-consistent Gaussian linearization (module docstring)."""
    a = eps_sigma0_sq
    return (np.sqrt(1.0 + 12.0 * a) - 1.0) / (6.0 * a)


@pytest.mark.parametrize("method", ["lyapunov", "frequency"])
def test_duffing_reaches_the_closed_form(method):
    """ε σ0² = 1 (k3 z³ = k1 z at z = σ0): σ²/σ0² = (√13 − 1)/6 = 0.4343. The linear
    systems are exact (the quasi-linear law is linear, so its central differences have
    round-off error only), the Lyapunov route is exact and the frequency route reaches its
    rtol; the fixed point stops at tol = 1e-10, so σ² agrees to 1e-8 (lyapunov) and 1e-6
    (frequency, rtol 1e-8 on variances). The start is the plain linearization (σ0)."""
    s = duffing(K1 / SIGMA0_SQ)
    r = statistical_linearization(s, s.q0, s.v0, white_force(), AMPLITUDE, outputs=["body.vz"],
                                  method=method, tol=1e-10,
                                  covariance_options={"rtol": 1e-8})
    rel = 1e-8 if method == "lyapunov" else 1e-6
    assert r.sigma["cubic"] ** 2 == pytest.approx(closed_form(1.0) * SIGMA0_SQ, rel=rel)
    assert r.history[0]["cubic"] ** 2 == pytest.approx(SIGMA0_SQ, rel=rel)
    assert r.plain.rms[-1] ** 2 == pytest.approx(SIGMA0_SQ, rel=rel)
    # the velocity: σ_v² = π S0/(m c) whatever the stiffness (Roberts & Spanos, eq. 5.3.9)
    assert r.rms["body.vz"] ** 2 == pytest.approx(np.pi * S0 / (MASS * DAMPING), rel=rel)
    k_eq = K1 + 3 * (K1 / SIGMA0_SQ) * r.sigma["cubic"] ** 2
    assert -r.linear.A[1, 0] == pytest.approx(k_eq / MASS, rel=1e-6)
    assert r.residual <= 1e-10 and r.iterations == len(r.history) == len(r.responses)
    assert r.iterations < 40


@pytest.mark.parametrize("eps_sigma0_sq, relaxation", [(0.1, 1.0), (10.0, 0.5), (10.0, 0.3)])
def test_duffing_from_a_given_start(eps_sigma0_sq, relaxation):
    """From σ = 2 σ0 with the plain (β = 1) and damped iteration: the same closed form to
    1e-7 (tol 1e-9). At ε σ0² = 10 the map's slope at the fixed point is −3εσ²/(1 + 3εσ²) =
    −5/6, so the damped iteration's error contracts by |1 + β(slope − 1)| per step: 0.08 at
    β = 0.5, 0.45 at β = 0.3, 0.83 at β = 1 (12 steps at β = 0.5 against 130 at β = 1
    without the Anderson mixing; with it, a secant step for one σ: 7, 8 and 9 steps)."""
    s = duffing(eps_sigma0_sq * K1 / SIGMA0_SQ)
    r = statistical_linearization(s, s.q0, s.v0, white_force(), AMPLITUDE, tol=1e-9,
                                  sigma0={"cubic": 2.0 * np.sqrt(SIGMA0_SQ)},
                                  relaxation=relaxation, max_iterations=200)
    assert r.sigma["cubic"] ** 2 == pytest.approx(closed_form(eps_sigma0_sq) * SIGMA0_SQ,
                                                  rel=1e-7)
    assert r.history[0]["cubic"] == pytest.approx(2.0 * np.sqrt(SIGMA0_SQ))
    assert r.plain is None
    assert r.iterations <= 10


C_LOW, C_HIGH, KNEE = 2.0, 0.5, 0.8  # N s/m, N s/m, m/s


def test_a_family_law_by_its_coordinate_the_bilinear_damper():
    """A mass on a linear spring (k1) and a bilinear damper (describing.py: the force family's
    own law, keyed by ("damper", "ld")) under white force. The Gaussian equivalent damping is
    c_eq = c_high + (c_low − c_high) erf(v_k/(σ_v √2)) (E[F'(v)], Gelb & Vander Velde §7.2),
    and σ_v² = π S0/(m c_eq) whatever the stiffness (Roberts & Spanos, eq. 5.3.9): the
    self-consistent σ_v by a scalar root (brentq, 1e-14). describing.py's quadrature is good to
    1e-8, the fixed point stops at 1e-10: σ_v to 1e-7."""
    m = fmbs.Model("bilinear", gravity=(0.0, 0.0, 0.0))
    body = m.add_body("body", mass=MASS, inertia=(1.0, 1.0, 1.0), position=(0.0, 0.0, 1.0))
    m.add_prismatic("slide", m.ground.add_marker("guide", (0.0, 0.0, 1.0)), body.add_marker("c"))
    base = m.ground.add_marker("base")
    m.add_spring_damper("spring", base, "body.c", stiffness=K1, free_length=1.0)
    m.add_bilinear_damper("damper", base, "body.c", damping_low=C_LOW, damping_high=C_HIGH,
                          knee_velocity=KNEE)
    m.add_force("noise", "body.c", force=(0.0, 0.0, m.add_input("f", 0.0)))
    s = m.finalize()

    def c_eq(sv):
        return C_HIGH + (C_LOW - C_HIGH) * special.erf(KNEE / (sv * np.sqrt(2.0)))

    exact = optimize.brentq(lambda sv: sv ** 2 * c_eq(sv) - np.pi * S0 / MASS, 0.1, 10.0,
                            xtol=1e-14)
    key = ("damper", "ld")
    r = statistical_linearization(s, s.q0, s.v0, white_force(), {key: "force/damper/velocity"},
                                  tol=1e-10)
    assert r.sigma[key] == pytest.approx(exact, rel=1e-7)
    assert r.history[0][key] ** 2 == pytest.approx(np.pi * S0 / (MASS * C_LOW), rel=1e-8)
    assert "amplitude/damper/ld" in r.covariance.outputs
    assert exact > 1.1 * r.history[0][key]  # the knee is passed: a softer damper


def test_a_softening_spring_turns_unstable_and_is_named():
    """ε σ0² = −0.5: k_eq = k1 (1 − 1.5) < 0 at the plain σ0, so the first quasi-linear system
    is unstable (no self-consistent σ exists for ε σ0² < −1/12): the error names the mode."""
    s = duffing(-0.5 * K1 / SIGMA0_SQ)
    with pytest.raises(ValueError, match=r"iteration 1 .*unstable.*body\.z"):
        statistical_linearization(s, s.q0, s.v0, white_force(), AMPLITUDE)


def test_no_convergence_is_an_error_with_the_history():
    s = duffing(K1 / SIGMA0_SQ)
    with pytest.raises(ValueError, match=r"no self-consistent σ .* in 2 iterations.*cubic = "):
        statistical_linearization(s, s.q0, s.v0, white_force(), AMPLITUDE, max_iterations=2)


def test_bad_input():
    s = duffing(K1 / SIGMA0_SQ)
    args = (s, s.q0, s.v0, white_force())
    with pytest.raises(ValueError, match="relaxation"):
        statistical_linearization(*args, AMPLITUDE, relaxation=0.0)
    with pytest.raises(ValueError, match="sigma0"):
        statistical_linearization(*args, AMPLITUDE, sigma0={"other": 0.1})
    with pytest.raises(ValueError, match="sigma0.*positive"):
        statistical_linearization(*args, AMPLITUDE, sigma0={"cubic": -0.1})
    with pytest.raises(ValueError, match=r"a channel with components needs one"):
        statistical_linearization(*args, {"cubic": "force/cubic/displacement"})
    with pytest.raises(ValueError, match="no output 'force/nothing'"):
        statistical_linearization(*args, {"cubic": "force/nothing"})
    with pytest.raises(ValueError, match=r"no force element \['spring'\]"):
        statistical_linearization(*args, {"spring": "body.z"})
    with pytest.raises(TypeError, match="amplitudes"):
        statistical_linearization(*args, "cubic")
    with pytest.raises(ValueError, match="not excited"):  # the input does not reach z
        statistical_linearization(*args, {"cubic": {"body.z": 0.0}})


def test_an_amplitude_output_combines_outputs_and_inputs():
    """C and D rows of {output a: 2, input u2: −0.5}: 2 C_a and 2 D_a − 0.5 e_u2."""
    rng = np.random.default_rng(1)
    A, B, C, D = (rng.standard_normal(sh) for sh in ((3, 3), (3, 2), (2, 3), (2, 2)))
    ss = StateSpace(A, B, C, D, ["x1", "x2", "x3"], ["u1", "u2"], ["a", "b"], ["m", "N"])
    out = _with_amplitudes(ss, {"e": {"a": 2.0, "u2": -0.5}}, 1)
    assert out.outputs == ["a", "amplitude/e"] and out.output_units == ["m", "m"]
    np.testing.assert_array_equal(out.C, [C[0], 2 * C[0]])
    np.testing.assert_array_equal(out.D, [D[0], 2 * D[0] - [0.0, 0.5]])
