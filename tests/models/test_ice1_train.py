"""The ICE-1 train (models/ice1_train.py): its make-up, names and couplers, its start in the
single coach's static balance (models/ice1_coach.py, the reference), and a short run of two cars
on the sparse linear algebra."""

import numpy as np
import pytest

import fmbs
from fmbs.outputs import OutputRecorder
from models import ice1_coach as coach
from models import ice1_train as train
from wheelrail.track import Straight, Track

T_END = 0.05


@pytest.fixture(scope="module")
def table():
    return coach.contact_table()


@pytest.fixture(scope="module")
def two_cars(table):
    return train.build_model(2, t_end=T_END, table=table).finalize()


def start_channels(system):
    """All output channels at t = 0 (the multipliers of the consistent accelerations)."""
    _, lam = system.accelerations(0.0, system.q0, system.v0)
    return OutputRecorder(system).evaluate(0.0, system.q0, system.v0, lam)


def test_ten_cars_make_up(table):
    """10 cars × (carbody, 2 bolsters, 2 frames, 4 wheelsets, 4 sleepers) = 130 bodies (and 4
    moving track frames per car, no bodies), names prefixed c01_ … c10_ and unique, 9
    couplers."""
    m = train.build_model(10, t_end=T_END, table=table)
    names = list(m.bodies)
    vehicle = [b for b in names if "_track_" not in b]
    assert len(vehicle) == 130 and len(names) == 130
    assert len(m.frames) == 40 and all(f.startswith("c") and "_track_" in f for f in m.frames)
    assert len(set(names)) == len(names)
    for k in range(1, 11):
        mine = [b for b in vehicle if b.startswith(train.car_prefix(k))]
        kinds = sorted({b[4:].rstrip("0123456789_") for b in mine})
        assert len(mine) == 13 and kinds == ["bolster", "car_body", "frame", "sleeper",
                                             "wheelset"], k
    assert all(b[:4] in {train.car_prefix(k) for k in range(1, 11)} for b in names)
    couplers = [f for f in m.forces if f.startswith("coupler_")]
    assert couplers == [train.coupler_name(k) for k in range(1, 10)]


def test_one_car_is_the_coach(table):
    """A one-car train is ice1_coach.build_model with the same track: the same bodies and
    elements with the prefix, and the same initial state exactly (the prefixing view changes
    nothing else); the coach's default model keeps its names (no prefix)."""
    V = train.SPEED
    t1 = train.build_model(1, t_end=T_END, table=table, irregular=False)
    x = train.car_centres(1)[0]
    p = coach.PARAMETERS
    L = x + p["bogie_half_distance"] + p["wheelbase_half"] + V * (T_END + 0.5) + 15.0
    c = coach.build_model("bearings", t_end=T_END, speed=V, rails=None, table=table,
                          track_geometry=Track([Straight(L)]), start=float(x))
    assert [train.car_prefix(1) + b for b in c.bodies] == list(t1.bodies)
    assert [train.car_prefix(1) + f for f in c.forces] == list(t1.forces)
    assert [train.car_prefix(1) + j for j in c.joints] == list(t1.joints)
    s1, sc = t1.finalize(), c.finalize()
    assert np.array_equal(s1.q0, sc.q0) and np.array_equal(s1.v0, sc.v0)
    assert "car_body" in coach.build_model(short=True, table=table).bodies


def test_couplers_start_unloaded_and_wheel_loads_are_the_coachs(two_cars, table):
    """The cars start at the buffers' contact: the coupler carries no force at t = 0 (1e-9 N:
    round-off of the 26.4 m spacing). Each car's static wheel loads (the normal forces of its
    eight wheels, Hertz on S1002/UIC60 1:40) equal the single coach's to 1e-6 relative."""
    ch = start_channels(two_cars)
    w = ch[f"force/{train.coupler_name(1)}/wrench"]
    assert np.abs(w).max() < 1e-9
    single = coach.build_model("bearings", short=True, table=table).finalize()
    ref = start_channels(single)
    for k in (1, 2):
        for ws in ("11", "12", "21", "22"):
            got = ch[f"force/{train.car_prefix(k)}contact_{ws}/normal_force"]
            want = ref[f"force/contact_{ws}/normal_force"]
            assert got == pytest.approx(want, rel=1e-6), (k, ws)
    assert want.min() > 5e4   # a wheel load of the 52 t coach, 61 kN: not a vacuous check


def test_two_cars_run_on_the_sparse_path(two_cars):
    """20 ms of two cars at 200 km/h with the coach's integrator options and the sparse LU:
    finished, finite, the cars still at their spacing (coupler stretch below 0.1 mm: no
    surge in 20 ms from a balanced start) and the wheelsets rolling at speed."""
    opts = {k: v for k, v in coach.SIMULATION.items() if k not in ("t_end", "plot")}
    r = fmbs.simulate(two_cars, 0.02, **opts, linear_solver="sparse")
    assert r.info["status"] == "finished" and np.isfinite(r.q).all()
    assert np.abs(r.channel(f"force/{train.coupler_name(1)}/displacement")).max() < 1e-4
    v = r.channel("body/c02_wheelset_22/velocity")[-1]
    assert v[0] == pytest.approx(train.SPEED, rel=1e-3)


def test_bad_input():
    with pytest.raises(ValueError, match="`cars`"):
        train.build_model(0)
    with pytest.raises(ValueError, match="`speed`"):
        train.build_model(2, speed=-1.0)
    with pytest.raises(AttributeError, match="add_tyre"):
        train.PrefixedModel(fmbs.Model("m", gravity=(0, 0, -9.81)), "a_").add_tyre
