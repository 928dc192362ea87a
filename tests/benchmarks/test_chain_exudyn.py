"""Checks of the Exudyn reference run of the 10-bar spatial chain (benchmarks/chain_exudyn.py).

Tolerances (chosen from the measured behaviour, with margin ~2x; Exudyn 1.13.6,
Euler parameters, TrapezoidalIndex2, 1000 / 2000 / 4000 steps on [0, 2] s):

* energy: energy_error(1000 steps) = 0.27 J = 5.6e-4 * m g L N  -> require <= 1e-3 * m g L N;
  the error must fall by a factor 4 +- 1 per halving of h (2nd order).
* joints: the index-2 drift at 1000 steps is 8.9e-5 m -> require <= 2e-4 m (4e-4 L).
* tip: |tip(2000) - tip(4000)| = 5.3e-4 m -> require <= 1e-3 m (2e-3 L), with the
  2000/4000 difference at most half the 1000/2000 one; the 4000-step tip lies within
  1e-3 m of the converged reference (64000 steps, Richardson-extrapolated with 32000).
"""

import numpy as np
import pytest

pytest.importorskip("exudyn")

from benchmarks import chain_exudyn as chain  # noqa: E402  (after the importorskip)

# converged P_10(2 s): 64000 and 32000 steps, Richardson-extrapolated (their difference 2.1e-6 m)
REFERENCE_TIP = np.array([-1.951301032, -2.990168237, 0.301279916])


@pytest.fixture(scope="module")
def runs():
    return {n: chain.run_exudyn_chain(n) for n in (1000, 2000, 4000)}


def test_initial_state_matches_geometry():
    state = chain.chain_initial_state()
    pts = chain.joint_points()
    assert len(state) == chain.N_BARS == 10
    np.testing.assert_allclose(pts[0], 0.0)
    half = np.array([0.5 * chain.LENGTH, 0.0, 0.0])
    for i, (com, rot) in enumerate(state):
        a = chain.ALPHA_STEP * i
        np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-14)
        assert np.linalg.det(rot) == pytest.approx(1.0, abs=1e-14)
        np.testing.assert_allclose(rot[:, 0], [np.cos(a), np.sin(a), 0.0], atol=1e-14)
        np.testing.assert_allclose(rot[:, 2], [0.0, 0.0, 1.0], atol=1e-14)
        np.testing.assert_allclose(pts[i + 1] - pts[i], chain.LENGTH * rot[:, 0], atol=1e-14)
        # the bar's end points are the joint points: neighbours' copies coincide
        np.testing.assert_allclose(com - rot @ half, pts[i], atol=1e-14)
        np.testing.assert_allclose(com + rot @ half, pts[i + 1], atol=1e-14)
        assert com[2] == 0.0
    coms = np.array([c for c, _ in state])
    rots = np.array([r for _, r in state])
    assert np.max(chain.joint_residuals(coms, rots)) < 1e-14
    assert chain.BAR_MASS == pytest.approx(9.8125, rel=1e-14)
    m, b, length = chain.BAR_MASS, chain.WIDTH, chain.LENGTH
    np.testing.assert_allclose(
        np.diag(chain.BAR_INERTIA),
        [m * 2 * b**2 / 12, m * (length**2 + b**2) / 12, m * (length**2 + b**2) / 12],
        rtol=1e-14,
    )


def test_energy_conserved(runs):
    r = runs[1000]
    assert r["success"] and r["t_reached"] == pytest.approx(chain.T_END)
    assert r["t"][0] == 0.0 and r["t"][-1] == pytest.approx(chain.T_END)
    assert len(r["t"]) == len(r["E"]) == 201
    assert r["E0"] == 0.0
    assert r["energy_error"] <= 1e-3 * chain.ENERGY_SCALE
    ratio = runs[1000]["energy_error"] / runs[2000]["energy_error"]
    assert 3.0 <= ratio <= 5.0
    ratio = runs[2000]["energy_error"] / runs[4000]["energy_error"]
    assert 3.0 <= ratio <= 5.0


def test_constraint_residual_small(runs):
    assert runs[1000]["constraint_residual"] <= 2e-4
    assert runs[4000]["constraint_residual"] < runs[1000]["constraint_residual"] / 8


def test_tip_converges_when_step_halved(runs):
    d1 = np.linalg.norm(runs[1000]["tip_position"] - runs[2000]["tip_position"])
    d2 = np.linalg.norm(runs[2000]["tip_position"] - runs[4000]["tip_position"])
    assert d2 <= 1e-3
    assert d2 <= 0.5 * d1
    assert np.linalg.norm(runs[4000]["tip_position"] - REFERENCE_TIP) <= 1e-3


def test_result_keys(runs):
    r = runs[2000]
    for key in (
        "wall_s",
        "wall_total_s",
        "energy_error",
        "constraint_residual",
        "tip_position",
        "n_steps",
        "t",
        "E",
    ):
        assert key in r
    assert r["n_steps"] == 2000
    assert r["tip_position"].shape == (3,)
    assert 0.0 < r["wall_s"] <= r["wall_total_s"]
