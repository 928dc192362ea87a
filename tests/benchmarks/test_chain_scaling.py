"""The scaling benchmark's chain on the sparse path (benchmarks/chain_scaling.py): its figures,
and the conservation of energy that the chain's runs must keep (a conservative system: no
damping, the spherical joints ideal), which a wrong iteration matrix would not spoil but a
wrong solve or pattern would (Newton converging to a wrong point fails the error test)."""

import numpy as np

from benchmarks import chain_scaling
from fmbs.simulate import simulate
from models.spatial_chain import build_model


def test_figures_of_a_short_run():
    out = chain_scaling.run_size(30, repeat=1, linear_solver="auto", t_end=0.05)
    assert out["steps"] > 0 and out["n_lu"] > 0
    assert np.isclose(out["ms_per_step"], 1e3 * out["wall_s"] / out["steps"])


def test_sparse_run_keeps_the_energy():
    # 60 bars (1 200 unknowns), 0.3 s from rest: the kinetic energy reaches 2 518 J; the
    # energy error of the GGL run at rtol = atol = 1e-6 is 7.2e-4 J on both paths (measured),
    # so 1e-2 J bounds it with room while a wrong solve gives errors of order the energy.
    system = build_model(60).finalize()
    res = simulate(system, 0.3, dt_out=0.01, rtol=1e-6, atol=1e-6, linear_solver="sparse")
    E = res.channel("system/energy")[:, 2]
    assert np.abs(E - E[0]).max() < 1e-2
