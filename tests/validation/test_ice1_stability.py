"""models/ice1_coach.stability_build and validation/ice1_stability.py: the coach's steady running
on straight track, its linearization and its hunting mode against Klingel's kinematics (the
long half-sine runs and bisections are in the validation script, not here)."""

import numpy as np
import pytest

from fmbs.linear.modes import modes
from models import ice1_coach
from validation import ice1_stability
from wheelrail.stability import steady_linearization

#: the speed of the check [m/s]: the adapted coach's least damped oscillation there is its
#: bogie hunting (below about 95 m/s a 34 Hz longitudinal wheelset mode is less damped)
SPEED = 110.0


@pytest.fixture(scope="module")
def adapted():
    return steady_linearization(ice1_coach.stability_build("bearings"), SPEED)


def test_linearization_has_the_coach_degrees_of_freedom(adapted):
    """Adaptation 1: 9 bodies (carbody, 2 bolsters, 2 frames, 4 wheelsets) × 6 less the 2
    centre pivots (revolutes, 5 rows each) = 44 degrees of freedom, the track frames fully
    driven; the 4 wheelset spin angles are cyclic and dropped from the positions (their rates
    stay): 40 position and 44 velocity states. The steady motion is found (the drawbar holds
    the speed) and the operating point accelerates by less than the linearization's 1e-6."""
    assert adapted.n_position == 44 - 4
    assert adapted.n_states == 2 * 44 - 4
    assert np.all(np.isfinite(adapted.A))


def test_hunting_mode_near_klingel_of_the_rigid_bogie(adapted):
    """The least damped oscillatory mode at 110 m/s is the bogies' lateral hunting (frames and
    wheelsets carry most of its kinetic energy). Its frequency against Klingel's kinematic
    frequency V/L of the rigid bogie, L = 2π √(r0 e0 (1 + (a/e0)²) / λ) (Wickens; the
    primary suspension of 5.2e7 N/m is stiff against the creep forces), with the local
    equivalent conicity λ0 = 0.111 of the S1002/UIC60 1:40 table at y = 0 and e0 = 0.753 m,
    a = 1.25 m: 5.11 Hz; the wheelset alone would hunt at V/L_w = 9.90 Hz. Measured 5.02 Hz
    (−2 %; ζ = −0.015: just above the linear critical speed), 97 % of its kinetic energy in
    the frames and wheelsets. Asserted within 10 % of the bogie's value (Klingel leaves out
    the inertia and the finite suspension stiffness), below 0.7 of the wheelset's, and > 60 %
    of the energy in the bogies."""
    md = modes(adapted)
    osc = np.flatnonzero(md.frequency > ice1_stability.MIN_FREQUENCY)
    k = osc[np.argmin(md.damping[osc])]
    ref = ice1_stability.kinematic_reference(SPEED)
    assert abs(ref["conicity_local"] - 0.111) < 0.005
    assert abs(md.frequency[k] / ref["bogie_hz"] - 1) < 0.10
    assert md.frequency[k] < 0.7 * ref["wheelset_hz"]
    shares = dict(zip(md.bodies, md.energy[:, k]))
    bogie = sum(v for b, v in shares.items() if b.startswith(("frame_", "wheelset_")))
    assert bogie > 0.6


def test_linearizations_in_common_states_keep_the_eigenvalues(adapted):
    """``in_states_of``: the linearization at another speed mapped to the states of this one
    (a similarity transform) has the same eigenvalues (to 1e-8 of the largest) and the
    states of the reference, so the root locus can track its modes by MAC."""
    other = steady_linearization(ice1_coach.stability_build("bearings"), 60.0)
    mapped = ice1_stability.in_states_of(other, adapted)
    assert list(mapped.states) == list(adapted.states)
    a = np.sort_complex(np.linalg.eigvals(other.A))
    b = np.sort_complex(np.linalg.eigvals(mapped.A))
    assert np.abs(a - b).max() < 1e-8 * np.abs(a).max()


def _hunting_damping(parameters, speed):
    """Damping ratio of the least damped oscillatory mode of adaptation 2 at ``speed``."""
    build = ice1_coach.stability_build("elastomers", parameters)
    return ice1_stability._margin(build, speed)[0]


def test_elastomer_coach_is_stable_at_the_papers_stable_speed():
    """GEARBODIES D4.2 §5.3.4: the elastomer coach is stable at 100 m/s (360 km/h). The
    default reading of Fig. 19 (bushing damping from the elastomer's loss factor, the
    primary spring undamped but vertically, §6.2.3; the §5.2 yaw damping) has its least
    damped oscillation damped at 100 m/s (measured ζ = +0.05); Fig. 19 as printed (1e6 N s/m
    viscous bushing, 500 N s/m secondary dampers) hunts there (ζ = −0.23; linear critical
    speed 160 km/h). Asserted: ζ > +0.01 and ζ < −0.05 (the signs with a margin of the
    linearization's accuracy, ~1e-3)."""
    p = ice1_coach.PARAMETERS
    assert _hunting_damping(p, 100.0) > 0.01
    assert _hunting_damping(dict(p, **ice1_coach.FIG19_AS_PRINTED), 100.0) < -0.05


def test_flange_climb_is_past_the_flanges_steepest_point():
    """A half-sine run counts as a flange climb when a wheelset is more than FLANGE_CLIMB off
    the track centre after the deviation: the end of the coach's contact table, past the
    steepest point of the S1002 flange (its flank is 70°, EN 13715): the table's contact
    angle peaks above 65° within 9 mm and has fallen below 45° at FLANGE_CLIMB."""
    tab = ice1_coach.contact_table()
    assert tab.y[-1] == pytest.approx(ice1_stability.FLANGE_CLIMB)
    angle = np.degrees(tab.delta_left)
    assert angle[tab.y <= 0.009].max() > 65.0
    assert angle[-1] < 45.0


def test_cache_is_keyed_by_the_model(monkeypatch, tmp_path):
    """A cached result is reused only for the same case, parameters and model code: the
    fingerprint changes with a parameter of ice1_coach.PARAMETERS and with the code of a
    module, not with its docstrings or comments."""
    fp = ice1_stability.fingerprint("elastomers")
    assert fp != ice1_stability.fingerprint("elastomers_fig19")
    monkeypatch.setitem(ice1_coach.PARAMETERS, "arm_length", 0.5)
    assert ice1_stability.fingerprint("elastomers") != fp
    monkeypatch.undo()
    assert ice1_stability.fingerprint("elastomers") == fp

    from validation.code_key import code_digest

    def digest(name, text):
        path = tmp_path / f"{name}.py"
        path.write_text(text)
        return code_digest(path)

    a = digest("m_a", '"""doc"""\nK = 1.0\n\n\ndef f():\n    """f."""\n    return K\n')
    b = digest("m_b", '"""other"""\nK = 1.0  # note\n\n\ndef f():\n    return K\n')
    c = digest("m_c", '"""doc"""\nK = 2.0\n\n\ndef f():\n    """f."""\n    return K\n')
    assert a == b != c


def test_bad_adaptation_and_speed_are_refused():
    with pytest.raises(ValueError, match="adaptation"):
        ice1_coach.stability_build("springs")
    with pytest.raises(ValueError, match="speed"):
        ice1_coach.stability_build("bearings")(-1.0, None, 1.0)


def test_a_run_beyond_the_table_contact_gives_no_critical_speed(monkeypatch):
    """The bisection interpolates σ between the stable and unstable runs (σ = v − 80 m/s here:
    80 m/s to NONLINEAR_TOL); a run that leaves the roll table (stable None,
    wheelrail/contact_validity.py) ends it without a speed and says where; with unstable runs
    that climbed the flange (no σ) the speed is the middle of the final bracket."""
    def fake(limit):
        def half_sine(case, V, runs, rerun=False, distance=None, keep_trace=False):
            if V >= limit:
                return {"speed_m_s": V, "stable": None, "wheelset_contact": "contact_11",
                        "ended_at_s": 0.13}
            return {"speed_m_s": V, "stable": V < 80.0, "rate": V - 80.0, "channel": "c",
                    "frequency_hz": 5.0}
        return half_sine

    monkeypatch.setattr(ice1_stability, "half_sine", fake(np.inf))
    r = ice1_stability.nonlinear_critical("elastomers", 70.0, 85.0, {})
    assert r["critical_speed_kmh"] == pytest.approx(3.6 * 80.0, rel=1e-9)
    monkeypatch.setattr(ice1_stability, "half_sine", fake(75.0))
    r = ice1_stability.nonlinear_critical("elastomers", 70.0, 85.0, {})
    assert r["critical_speed_kmh"] is None
    assert "contact_11" in r["note"] and "validity" in r["note"]

    def climbs(case, V, runs, rerun=False, distance=None, keep_trace=False):
        # above 80 m/s the leading wheelset runs off the lateral table: unstable, no σ
        if V >= 80.0:
            return {"speed_m_s": V, "stable": False, "rate": None, "channel": None,
                    "frequency_hz": None}
        return {"speed_m_s": V, "stable": True, "rate": V - 80.0, "channel": "c",
                "frequency_hz": 5.0}

    monkeypatch.setattr(ice1_stability, "half_sine", climbs)
    r = ice1_stability.nonlinear_critical("elastomers", 70.0, 85.0, {})
    lo, hi = r["bracket_kmh"]
    assert hi - lo <= 3.6 * ice1_stability.NONLINEAR_TOL + 1e-9
    assert r["critical_speed_kmh"] == pytest.approx(0.5 * (lo + hi), rel=1e-12)
    assert lo < 3.6 * 80.0 <= hi
