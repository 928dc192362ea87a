"""A covariance case's script for tests/campaign: a mass m on a spring k and damper c under
a white force of one-sided PSD ``level`` [N²/(rad/s)]; output the displacement.
Analytic variance σ² = π level / (2 c k) (Crandall & Mark, *Random Vibration in Mechanical
Systems*, 1963, §2.3: ∫₀^∞ |H|² dω = π / (2 c k) for H = 1/(k − m ω² + i c ω))."""

from fmbs.linear.excitation import Excitation, process
from fmbs.linear.spectra import white_noise
from fmbs.linear.statespace import StateSpace


def build_model():
    raise NotImplementedError("sdof_script: a covariance case only (linear_condition).")


def linear_condition(m=1.0, k=100.0, c=2.0, level=1e-2):
    ss = StateSpace([[0.0, 1.0], [-k / m, -c / m]], [[0.0], [1.0 / m]], [[1.0, 0.0]], [[0.0]],
                    ["x", "v"], ["f"], ["x"], ["m"])
    force = white_noise(level, unit="N", per="rad/s", name="force")
    return ss, Excitation((process("force", force, {"f": 1.0}),))
