"""models/wheelset_on_track.py runs: the wheel-rail demo on curved, irregular track."""

import numpy as np
import pytest

import fmbs
from models import wheelset_on_track


def test_demo_runs_and_carries_the_axle_load():
    """0.5 s of the demo: finite outputs, and the two wheels carry the 110 kN axle load on
    average (10 %; irregularities make the loads vary)."""
    system = wheelset_on_track.build_model(t_end=0.5).finalize()
    res = fmbs.simulate(system, 0.5, rtol=1e-5, atol=1e-7, dt_out=0.01)
    Q = res.channel("force/contact/wheel_load").sum(axis=1)
    assert np.all(np.isfinite(Q)) and np.all(np.isfinite(res.channel("force/contact/y_over_q")))
    assert abs(Q[10:].mean() / wheelset_on_track.AXLE_LOAD - 1) < 0.1


def test_flexible_track_demo_with_rigid_contact():
    """0.3 s of models/wheelset_on_flexible_track.py: both rigid wheel contacts stay closed,
    the wheels carry the axle load on average (10 %), and each rail body sinks on its pads by
    about its wheel load / 44 kN/mm (20 %: the load varies over the irregularities)."""
    from models import wheelset_on_flexible_track as demo
    from wheelrail.track import TrackFlexibility

    system = demo.build_model(t_end=0.3).finalize()
    res = fmbs.simulate(system, 0.3, rtol=1e-5, atol=1e-7, dt_out=0.005)
    assert [d["state"] for d in res.info["switches"]] == ["closed", "closed"]
    Q = np.zeros((res.t.size, 2))
    for k, side in enumerate(("left", "right")):
        Q[:, k] = res.channel(f"force/contact_{side}/wheel_load")[:, 0]
    assert np.all(np.isfinite(Q))
    assert abs(Q[20:].sum(axis=1).mean() / wheelset_on_track.AXLE_LOAD - 1) < 0.1
    sink = -res.channel("force/pad_left/displacement")[20:, 2]
    assert sink.mean() == pytest.approx(Q[20:, 0].mean() / TrackFlexibility().k_vertical,
                                        rel=0.2)
