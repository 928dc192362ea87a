"""validation/pw6_landing.py, quick variant (coarse mesh, 12 modes, 0.55 s): the landing's
touchdown and energy against hand calculations, and the stress recovery methods A–E against
their definitions (Arczewski & Frączek §3, §5.5) and the paper's pattern (§5.6, conclusions
1–8). One module fixture runs the three landings (ggl, index1, rigid) once."""

import numpy as np
import pytest

from models import pw6_glider as pw6
from validation import pw6_landing as pl


@pytest.fixture(scope="module")
def quick():
    return pl.recover("quick")


def test_touchdown_at_the_steady_sink_rate(quick):
    """Lift = weight with the trimming tail load: the glider descends at 1.955 m/s unchanged,
    so the main wheel, SINK_RATE · T_TOUCH above the ground at t = 0, touches at T_TOUCH
    (to one output step); the vertical velocity at 0.18 s is still −1.955 m/s within 1e-4
    m/s (measured 2.8e-5: a residual acceleration of 1.5e-4 m/s², the trim's round-off and
    the in-flight vibration of the modes the trim with 12 modes leaves; a trim off by 1 % of
    the weight would give 0.018 m/s)."""
    _, s, res = quick["_runs"]["ggl"]
    assert quick["contact"]["t_touch_s"] == pytest.approx(pw6.T_TOUCH, abs=pl.DT_OUT + 1e-9)
    i = int(np.argmin(np.abs(res.t - 0.18)))
    vz = res.v[i, 2]  # the fuselage's centre-of-mass velocity, z
    assert vz == pytest.approx(-pw6.SINK_RATE, abs=1e-4)


def test_drop_energy_and_balance(quick):
    """The kinetic energy at the start is ½ m v² of the whole glider moving at the sink rate
    (1e-9: every body translates, η̇ = 0); the energy balance (fmbs/energy.py: kinetic +
    potential + strain − external + dissipated work) drifts by less than 1 % of it over the
    impact (the bump stops' damping force starts at full size at a touch, which the 2 ms
    output quadrature misses by up to ¾ h ΔP; measured 2.1 J of the 1030 J)."""
    g, s, res = quick["_runs"]["ggl"]
    T0 = 0.5 * g.mass * pw6.SINK_RATE**2
    E = res.channel("system/energy")
    assert E[0, 0] == pytest.approx(T0, rel=1e-9)
    B = res.channel("system/energy_balance")[:, -1]
    assert np.abs(B - B[0]).max() < 0.01 * T0
    # the impact takes it: at the first peak of the main tyre force the glider has lost most
    i = int(np.argmax(-res.channel("force/tyre_main/force")))
    assert E[i, 0] < 0.5 * T0


def test_both_formulations_agree(quick):
    """Conclusion 8: stabilised index 1 and stabilised index 2 (fmbs.formulations "index1",
    "ggl") give no significant difference: the stresses of every method within 1e-3 of their
    peak (the runs' tolerances are rtol 1e-5, atol 1e-6; measured 4.8e-5)."""
    assert quick["formulations_max_rel_diff"] < 1e-3


def test_methods_against_their_definitions(quick):
    """E (u = Φ η on the FE model) equals D (Σ η_k σ_k) to round-off: the modal stresses are
    the FE stresses of the mode shapes, and stress is linear in u. B on two support sets and
    C agree within 1e-3 of the peak (measured 3.3e-4 and 4.4e-4): BodyLoads balance the
    rigid-body inertia (Newton–Euler of the floating frame), so the reactions nearly vanish
    and a self-equilibrated load's stresses do not depend on the support (the paper's check
    for B: "force values should be numerically close to 0")."""
    h = quick["_histories"]["ggl"]
    scale = h["D"].max()
    assert np.abs(h["E"] - h["D"]).max() < 1e-8 * scale
    assert np.abs(h["B_wing_tail"] - h["B"]).max() < 1e-3 * scale
    assert np.abs(h["C"] - h["B"]).max() < 1e-3 * scale


def test_paper_pattern(quick):
    """The paper's pattern (§5.6) that the quick variant reproduces at the high-stress node:
    A differs from B and C more than they differ from each other (conclusions 1, 2); the force
    methods' maxima in 0.3–0.5 s are below D and E (conclusion 3) and so are their values at
    0.49 s; the force methods miss the modal peak by more than 5 % at some location
    (conclusions 3–5; measured 24 %, the full variant 35 %). Not reproduced (the docstring of
    validation/pw6_landing.py says why): the force methods above D, E in 0.2–0.3 s."""
    p = quick["pattern"]["high"]
    assert p["B_C_close"] and p["A_differs"]
    assert p["force_under_modal_0.3_0.5"]
    assert p["D_E_above_force_0.49"]
    assert quick["max_rel_diff_force_vs_modal"] > 0.05


def test_json_shape(quick):
    """The issue's "Must show" keys."""
    for key in ("node_high", "node_moderate"):
        assert set("ABCDE") | {"t_peak_s"} <= set(quick[key])
        assert pl.WINDOW[0] <= quick[key]["t_peak_s"] <= pl.WINDOW[1]
    assert np.isfinite(quick["max_rel_diff_force_vs_modal"])
