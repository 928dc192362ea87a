"""The ICE-1 coach model script (models/ice1_coach.py): its data against GEARBODIES D4.2 and its
static balance at the start of a run, without running it (the runs are validation scripts)."""

import numpy as np
import pytest

from models import ice1_coach as coach
from wheelrail import hertz, table_columns


@pytest.fixture(scope="module")
def systems():
    return {a: coach.build_model(a, short=True, track="rigid").finalize()
            for a in coach.ADAPTATIONS}


def body_acc(system, vd, name):
    b = system.body_names.index(name)
    return vd[6 * b:6 * b + 6]


@pytest.mark.parametrize("adaptation", coach.ADAPTATIONS)
def test_sprung_bodies_start_in_static_balance(systems, adaptation):
    """The preloads carry the weights exactly: carbody, bolsters and frames have no
    acceleration at t = 0 (1e-9 m/s², round-off); the wheelsets start pressed by the Hertz
    approach of both contact points of S1002/UIC60 1:40, so their vertical acceleration is
    small (0.1 m/s² of 9.81: the table's linear interpolation of the second gap)."""
    s = systems[adaptation]
    vd, _ = s.accelerations(0.0, s.q0, s.v0)
    for name in ("car_body", "bolster_1", "bolster_2", "frame_1", "frame_2"):
        assert np.abs(body_acc(s, vd, name)).max() < 1e-9, name
    for k in ("11", "12", "21", "22"):
        assert abs(body_acc(s, vd, f"wheelset_{k}")[2]) < 0.2


def test_flexible_track_starts_in_static_balance():
    """The sleepers start on their beds deflected by the axle load: their accelerations and
    the wheelsets' vertical ones are small (0.7 and 0.2 m/s²: the contact's second point
    carries its share through the table's interpolated gap), the sprung bodies' nil."""
    s = coach.build_model("bearings", short=True).finalize()
    vd, _ = s.accelerations(0.0, s.q0, s.v0)
    assert coach.degrees_of_freedom(s) == 44 + 4 * 3
    for k in ("11", "12", "21", "22"):
        assert abs(body_acc(s, vd, f"sleeper_{k}")[2]) < 1.0
        assert abs(body_acc(s, vd, f"wheelset_{k}")[2]) < 0.2
    assert np.abs(body_acc(s, vd, "car_body")).max() < 1e-9


def test_degrees_of_freedom(systems):
    """Bodies' coordinates less constraints: the bearing model 9 bodies × 6 − 10 (pivots),
    the elastomer model adds 8 trailing arms of one DoF each (GEARBODIES D4.2 counts 70 with
    its track)."""
    assert coach.degrees_of_freedom(systems["bearings"]) == 44
    assert coach.degrees_of_freedom(systems["elastomers"]) == 52


def test_static_primary_load_is_the_papers():
    """The bolster mass is chosen so that the elastomeric primary spring carries the
    52 250 N of GEARBODIES D4.2 §6.2.3 (within 10 N: the mass is rounded to 10 kg)."""
    _, primary, _ = coach._static_loads(coach.PARAMETERS, "elastomers")
    assert primary == pytest.approx(52250.0, abs=10.0)


def test_carbody_roll_inertia_choice():
    """I_xx read as 71 823 kg m² (a misplaced decimal point of Fig. 13's 718 234): a radius
    of gyration between 1 and 2 m for a 3.02 m wide body."""
    p = coach.PARAMETERS
    k = np.sqrt(p["I_body"][0] / p["m_body"])
    assert 1.0 < k < 2.0
    assert np.sqrt(718234.0 / p["m_body"]) > 3.02


@pytest.mark.parametrize("k", [1, 2, 3])
def test_scenarios_cant_for_the_lateral_acceleration(k):
    """Each scenario's curves leave 0.654 m/s² uncompensated (cant deficiency 100 mm, EN
    13803) unless the cant is at its limits 0 or 160 mm; speed and share as Table 6."""
    sc = coach.scenario(k)
    assert sc.speed == pytest.approx({1: 80, 2: 200, 3: 300}[k] / 3.6)
    assert sc.share == {1: 0.0081, 2: 0.2387, 3: 0.7532}[k]
    for R in sc.radii:
        s = np.linspace(0.0, sc.track.length, 4001)
        tp = sc.track(s)
        inside = np.isclose(tp.kappa, 1.0 / R, rtol=1e-9)
        assert inside.any()
        u = -1.5 * np.sin(tp.phi[inside][0])
        a_q = sc.speed**2 / abs(R) - 9.81 * abs(u) / 1.5
        if 0.0 < abs(u) < coach.MAX_CANT:
            assert a_q == pytest.approx(coach.LATERAL_ACCELERATION, abs=1e-3)
        else:
            assert a_q <= coach.LATERAL_ACCELERATION + 1e-9 or abs(u) == coach.MAX_CANT


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="adaptation"):
        coach.build_model("springs")
    with pytest.raises(ValueError, match="track"):
        coach.build_model("bearings", track="soft")
    with pytest.raises(ValueError, match="scenario"):
        coach.scenario(4)
    with pytest.raises(ValueError, match="speed"):
        coach.build_model("bearings", speed=-1.0)


def test_bushing_damping_from_the_loss_factor():
    """The trailing-arm bushing's viscous damping dissipates per cycle at
    ARM_DAMPING_FREQUENCY what a hysteretic elastomer of loss factor ARM_LOSS_FACTOR does:
    c ω = η k (the definition of the loss factor), for Fig. 19's 5e6 N/m and 1e5 N m/rad;
    about the pivot axis Fig. 19's 10 N m s/rad."""
    p = coach.PARAMETERS
    w = 2 * np.pi * coach.ARM_DAMPING_FREQUENCY
    for c, k in zip(p["arm_d"], p["arm_c"]):
        if k > 0:
            assert c * w == pytest.approx(coach.ARM_LOSS_FACTOR * k, rel=1e-12)
    assert p["arm_d"][4] == 10.0
    assert p["elastomer_d"] == (0.0, 0.0, 0.0)


def test_continuous_contact_starts_in_static_balance():
    """The "roll-continuous" contact (wheelrail/roll_table.py, one point at the centred
    wheel's near-conformal tread) starts pressed by its own static approach: the wheelsets'
    vertical accelerations are as small as the two-point start's (0.2 m/s²). That approach
    is Hertz's for the first point alone, W = K (d cos δ)^1.5 cos δ with the point's
    curvatures (wheelrail.hertz), to 1e-6 relative (the second point's share is zero at
    y = 0), where the two points of `static_contact` give 21 % less."""
    s = coach.build_model("bearings", short=True, track="rigid",
                          contact_model="roll-continuous").finalize()
    vd, _ = s.accelerations(0.0, s.q0, s.v0)
    for k in ("11", "12", "21", "22"):
        assert abs(body_acc(s, vd, f"wheelset_{k}")[2]) < 0.2
    tab = coach.contact_table()
    W = 6.1e4
    i = int(np.argmin(np.abs(tab.y)))
    B = 0.5 * max(tab.kw_left[i] - tab.kr_left[i], table_columns.MIN_TRANSVERSE_CURVATURE)
    K = hertz.hertz_stiffness(0.5 / tab.r_left[i], B, hertz.effective_modulus(2.1e11, 0.28))
    c = np.cos(tab.delta_left[i])
    one_point = (W / (K * c)) ** (2 / 3) / c
    d = coach.static_approach(tab, coach.contact_roll_table(tab), "continuous", W)
    assert d == pytest.approx(one_point, rel=1e-6)
    assert coach.static_contact(tab, W)[0] < 0.85 * d
