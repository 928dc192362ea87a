"""G stored per row as two 6-column body blocks plus the modal columns (joints/primitives.py).

Reference: the dense G of the constraint values themselves, by central differences of Φ(q)
along each velocity coordinate, q ⊕ h e_c (body velocity, body-fixed rotation vector, modal
coordinate; Haug 1989, eq. 6.3.1: Φ̇ = G v + Φ_t, and t is held). With h = 1e-5 the
truncation error is ~h² |Φ'''| ≈ 1e-10 and the round-off ~eps/h ≈ 1e-11, so 1e-7 (relative to
the scale of G) cannot be met by a wrong column, a missing block or a block on the wrong body.
"""

import numpy as np
import pytest
from numba import njit

import fmbs
from fmbs import fe
from fmbs.assembly import apply_increment
from fmbs.flexible.data import FlexibleBodyData
from fmbs.joints.library import JOINT_ROWS
from fmbs.rotations import rotation_about
from models import spatial_chain

H = 1e-5


@njit
def skew_gap(t, x, p, out):
    """Φ = x_0² + x_1 + p_0 x_3 + x_2 x_5: depends on translation and rotation of marker j."""
    out[0] = x[0] ** 2 + x[1] + p[0] * x[3] + x[2] * x[5]
    out[1] = 2.0 * x[0]
    out[2] = 1.0
    out[3] = x[5]
    out[4] = p[0]
    out[6] = x[2]


def every_kind_model(rng):
    """Every joint kind between rigid bodies (some with body I after body J, some to ground),
    a user constraint and a flexible beam joined at two node markers."""
    m = fmbs.Model("blocks", gravity=(0, 0, -9.81))

    def marker(body, name):
        return body.add_marker(name, position=rng.normal(size=3),
                               orientation=rotation_about(rng.normal(size=3), 0.8))

    bodies = [m.add_body(f"b{k}", mass=1.0 + k, inertia=(0.3, 0.4, 0.5),
                         com=0.1 * rng.normal(size=3), position=rng.normal(size=3),
                         orientation=rotation_about(rng.normal(size=3), 1.0))
              for k in range(len(JOINT_ROWS))]
    for k, kind in enumerate(JOINT_ROWS):
        body_i = m.ground if k == 0 else bodies[k - 1]
        mi, mj = marker(body_i, f"i{k}"), marker(bodies[k], f"j{k}")
        if k % 2:  # body I after body J: the blocks are summed in column order
            mi, mj = mj, mi
        m.add_joint(kind, f"J{k}", mi, mj)
    m.add_joint("revolute", "to_ground", marker(bodies[3], "g_i"), marker(m.ground, "g_j"))
    m.add_user_constraint("user", marker(bodies[5], "u_i"), marker(bodies[1], "u_j"), skew_gap,
                          [0.7])
    fe_model = fe.FEModel(fe.Mesh.line((0, 0, 0), (1.0, 0, 0), 6))
    fe_model.add_beams("beam", fe.Rectangle(0.05, 0.02),
                       fe.IsotropicMaterial(E=210e9, nu=0.3, rho=7850.0), orientation=(0, 1, 0))
    data = FlexibleBodyData.from_model(fe_model, [1, 7], 3, damping_bands=((0.0, np.inf, 0.0),))
    beam = m.add_flexible_body("beam", data)
    m.add_joint("revolute", "beam_root", marker(bodies[2], "root"),
                beam.add_marker("root", node=1, z_axis=(0.0, 1.0, 0.3)))
    m.add_spherical("beam_tip", beam.add_marker("tip", node=7), marker(bodies[6], "tip"))
    return m.finalize(assemble=False)


def test_blocks_expand_to_the_central_difference_jacobian():
    rng = np.random.default_rng(7)
    s = every_kind_model(rng)
    assert s.n_flex > 0 and s._G_mod.shape == (s.n_rows_full, s.n_flex)
    q = np.concatenate([np.concatenate([rng.normal(size=3), e / np.linalg.norm(e)])
                        for e in rng.normal(size=(s.n_bodies, 4))]
                       + [1e-2 * rng.normal(size=s.n_flex)])
    v = rng.normal(size=s.nv)
    state = s.state(np.arange(s.n_rows_full))
    _, G, _, _ = s.constraint_terms(0.3, q, v, state)
    G_fd = np.empty_like(G)
    for c in range(s.nv):
        e = np.zeros(s.nv)
        e[c] = H
        plus = s.constraint_terms(0.3, apply_increment(q, e, s), v, state)[0]
        minus = s.constraint_terms(0.3, apply_increment(q, -e, s), v, state)[0]
        G_fd[:, c] = (plus - minus) / (2 * H)
    np.testing.assert_allclose(G, G_fd, rtol=0, atol=1e-7 * (1.0 + np.abs(G_fd).max()))
    # each row has its own bodies in G_body (−1 for ground) and nothing elsewhere
    body_of = s.marker_body
    for row in range(s.n_rows_full):
        touched = {body_of[s.row_mi[row]], body_of[s.row_mj[row]]} - {-1}
        assert set(s._G_body[row]) - {-1} == touched
        cols = np.flatnonzero(G_fd[row, :s.nv_rigid] != 0.0) // 6
        assert set(cols) <= touched


@pytest.mark.parametrize("n_bars", [200])
def test_memory_of_G_for_the_spatial_chain(n_bars):
    """Spatial chain, N = 200 bodies: 600 rows, nv = 1200. The dense G took rows × nv × 8 B
    = 5.76 MB; the blocks take rows × (12 × 8 + 2 × 8) B = 67.2 kB and no modal columns."""
    s = spatial_chain.build_model(n_bars).finalize(assemble=False)
    rows, nv = s.n_rows_full, s.nv
    assert (rows, nv) == (3 * n_bars, 6 * n_bars)
    dense = rows * nv * 8
    blocks = s._G_blk.nbytes + s._G_body.nbytes + s._G_mod.nbytes
    assert dense == 5_760_000
    assert blocks == rows * (12 * 8 + 2 * 8) == 67_200
    assert s._G_mod.shape == (rows, 0)
