"""simulate(): options are checked before anything runs or is written, and the output times
end exactly at t_end (0.1 * 3 = 0.30000000000000004 must not leave the interval)."""

import numpy as np
import pytest

import fmbs
from fmbs.simulate import check_options, output_times, velocity_tolerances


@pytest.mark.parametrize("t_end", [0.3, 0.7, 1.2, 0.25])
def test_output_times_end_at_t_end(t_end):
    t = output_times(0.0, t_end, 0.1)
    assert t[-1] == t_end
    assert np.all(np.diff(t) > 0)
    assert np.allclose(t[:-1], 0.1 * np.arange(t.size - 1))


@pytest.mark.parametrize("t_end", [0.3, 0.7])
def test_simulate_with_dt_out_stores_t_end(t_end, pendulum):
    res = fmbs.simulate(pendulum(), t_end, dt_out=0.1)
    assert res.t[-1] == t_end
    assert len(res) == round(t_end / 0.1) + 1


@pytest.mark.parametrize("option, value, match", [
    ("rtol", 0.0, "`rtol` must be a positive"),
    ("atol", -1.0, "`atol` must be positive"),
    ("atol", [1e-6, 1e-6], "`atol` must be positive and finite, one number"),
    ("dt_out", 0.0, "`dt_out` must be a positive"),
    ("dt_out", -0.01, "`dt_out` must be a positive"),
    ("dt_out", float("nan"), "`dt_out` must be a positive"),
    ("max_step", 0.0, "`max_step` must be a positive"),
    ("max_order", 6, "`max_order` must be an integer in 1..5"),
    ("formulation", "index3", "`formulation` must be 'ggl' or 'index1'"),
    ("rtol", "1e-6", "`rtol` must be a positive"),
    ("atol_v", 0.0, "`atol_v` must be a positive"),
    ("atol_v", float("inf"), "`atol_v` must be a positive"),
    ("atol_v", {}, "`atol_v` is an empty mapping"),
    ("atol_v", {"sleeper_*": -1e-3}, "`atol_v\\['sleeper_\\*'\\]` must be a positive"),
    ("atol_v", {1: 1e-3}, "`atol_v`: the keys are body-name patterns"),
])
def test_bad_options_are_refused_by_name(option, value, match):
    with pytest.raises(ValueError, match=match):
        check_options(1.0, **{option: value})


def test_bad_t_end_is_refused():
    with pytest.raises(ValueError, match="`t_end` must be a finite number > t0"):
        check_options(0.0)
    with pytest.raises(ValueError, match="`t_end`"):
        check_options(float("inf"))


def test_keep_jacobian_conserves_energy_with_fewer_jacobians(pendulum):
    """The kept Jacobian (re-formed at each new cj from dF/dy') against the conservative
    pendulum's constant energy (the exact solution's): the drift stays at tolerance level
    (measured 2.3e-5 J without, 6.9e-6 J with, of m g d = 4.9 J at rtol 1e-7; bound 5e-5 J),
    the states of both runs agree to 1e-5 (measured 2.9e-6: tolerance-level differences of
    their step sequences) and fewer Jacobians are evaluated (measured 46 instead of 63)."""
    s = pendulum()
    runs = [fmbs.simulate(s, 2.0, rtol=1e-7, atol=1e-7, dt_out=0.01, keep_jacobian=keep)
            for keep in (False, True)]
    for r in runs:
        E = r.channel("system/energy")[:, 2]
        assert np.abs(E - E[0]).max() < 5e-5
    assert np.allclose(runs[0].q, runs[1].q, rtol=0, atol=1e-5)
    assert runs[1].info["stats"]["njev"] < runs[0].info["stats"]["njev"]


def test_a_longer_kept_jacobian_keeps_the_energy(pendulum):
    """The kept Jacobian renewed only at a contraction rate above 0.5 on the conservative
    pendulum: fewer Jacobians (measured 26 against 46, for 644 steps against 361), the energy
    drift at the tolerance level (measured 1.9e-5 J; bound 5e-5 J of m g d = 4.9 J, as
    above), the states within 1e-5 of the default renewal's run, and the run records the
    options. (With jacobian_max_age=400 as well this pendulum fails at h = 3e-16 s: the
    options are for models whose Jacobian stays good, as the ICE-1 coach's.) Bad values are
    named."""
    s = pendulum()
    base, longer = (fmbs.simulate(s, 2.0, rtol=1e-7, atol=1e-7, dt_out=0.01,
                                  keep_jacobian=True, **opts)
                    for opts in ({}, dict(jacobian_rate=0.5)))
    E = longer.channel("system/energy")[:, 2]
    assert np.abs(E - E[0]).max() < 5e-5
    assert np.allclose(base.q, longer.q, rtol=0, atol=1e-5)
    assert longer.info["stats"]["njev"] < base.info["stats"]["njev"]
    assert (longer.info["jacobian_rate"], longer.info["jacobian_max_age"]) == (0.5, None)
    with pytest.raises(ValueError, match="`jacobian_rate` must be a number in \\(0, 1\\)"):
        fmbs.simulate(s, 0.1, keep_jacobian=True, jacobian_rate=1.0)
    with pytest.raises(ValueError, match="`jacobian_max_age` must be an integer >= 1"):
        fmbs.simulate(s, 0.1, keep_jacobian=True, jacobian_max_age=2.5)


def test_keep_jacobian_must_be_a_bool(pendulum):
    with pytest.raises(TypeError, match="`keep_jacobian` must be True or False"):
        fmbs.simulate(pendulum(), 0.1, keep_jacobian="yes")
    with pytest.raises(TypeError, match="`ndf` must be True or False"):
        fmbs.simulate(pendulum(), 0.1, ndf=1)


def _stiff_oscillator():
    """(System, ω, x0): a 1 kg mass on a 300 Hz spring on a prismatic guide, from x0 = 0.1 mm
    at rest: x(t) = x0 cos ωt."""
    w = 2 * np.pi * 300.0
    x0 = 1e-4
    model = fmbs.Model("stiff_oscillator", gravity=(0, 0, 0))
    body = model.add_body("mass", mass=1.0, inertia=(1, 1, 1), position=(0, 0, x0))
    model.add_prismatic("guide", model.ground.add_marker("rail"), body.add_marker("slider"))
    model.add_spring_damper("spring", model.ground.add_marker("top", (0, 0, 1.0)),
                            body.marker("slider"), stiffness=w * w, free_length=1.0)
    return model.finalize(), w, x0


def test_ndf_reaches_the_stepper_and_keeps_the_error():
    """The 300 Hz oscillator (x0 cos ωt) at rtol 1e-6, atol 1e-9 over 6 periods with the
    numerical differentiation formulas (Shampine & Reichelt 1997) and with plain BDF: another
    step sequence (measured 386 against 368 steps; on the ICE-1 coach NDF takes 26 % fewer,
    benchmarks/coach_rtf.py), a displacement error against the closed form of the same size
    (measured 1.9e-8 against 2.9e-8 m; bound 3 times BDF's and 0.5 % of x0), and the run
    records the choice."""
    s, w, x0 = _stiff_oscillator()
    bdf, ndf = (fmbs.simulate(s, 0.02, rtol=1e-6, atol=1e-9, dt_out=2e-4, ndf=flag)
                for flag in (False, True))
    err = [np.abs(r.q[:, 2] - x0 * np.cos(w * r.t)).max() for r in (bdf, ndf)]
    assert err[1] < 3 * err[0] and err[1] < 5e-3 * x0, err
    assert ndf.info["stats"]["n_steps"] != bdf.info["stats"]["n_steps"]
    assert ndf.info["ndf"] is True and bdf.info["ndf"] is False


def test_velocity_tolerance_of_a_stiff_oscillator():
    """A 1 kg mass on a 300 Hz spring (ω = 1885 rad/s), x(t) = x0 cos ωt, x0 = 0.1 mm: its
    velocity is ω times its displacement, so atol = 1e-9 on both holds v to a 1885 times
    tighter error than x. With atol_v = ω atol the run takes fewer steps (measured 211
    against 368) and its displacement error against the closed form grows with the looser
    test (measured 1.5e-7 m against 2.9e-8 m over 6 periods) but stays below 0.5 % of x0;
    the run records atol_v."""
    s, w, x0 = _stiff_oscillator()
    runs = [fmbs.simulate(s, 0.02, rtol=1e-6, atol=1e-9, atol_v=av, dt_out=2e-4)
            for av in (None, w * 1e-9)]
    err = [np.abs(r.q[:, 2] - x0 * np.cos(w * r.t)).max() for r in runs]
    assert err[0] < err[1] < 5e-3 * x0
    assert runs[1].info["stats"]["n_steps"] < runs[0].info["stats"]["n_steps"]
    assert runs[1].info["atol_v"] == pytest.approx(w * 1e-9)
    assert runs[0].info["atol_v"] == 1e-9


def _two_oscillators():
    """A 300 Hz and a 30 Hz oscillator of 1 kg, uncoupled, x(t) = x0 cos ωt (x0 = 0.1 mm and
    1 µm)."""
    model = fmbs.Model("two_oscillators", gravity=(0, 0, 0))
    for name, f, y, x0 in (("fast", 300.0, 0.0, 1e-4), ("slow", 30.0, 1.0, 1e-6)):
        w = 2 * np.pi * f
        body = model.add_body(name, mass=1.0, inertia=(1, 1, 1), position=(0, y, x0))
        model.add_prismatic(f"guide_{name}", model.ground.add_marker(f"rail_{name}", (0, y, 0)),
                            body.add_marker("slider"))
        model.add_spring_damper(f"spring_{name}",
                                model.ground.add_marker(f"top_{name}", (0, y, 1.0)),
                                body.marker("slider"), stiffness=w * w, free_length=1.0)
    return model.finalize()


def test_velocity_tolerances_per_body():
    """A mapping gives each body's six velocities the value of its last matching pattern,
    ``atol`` to bodies matched by none; a pattern matching no body is ignored."""
    s = _two_oscillators()
    assert velocity_tolerances(s, 1e-9, None) is None
    assert velocity_tolerances(s, 1e-9, 2e-6) == 2e-6
    v = velocity_tolerances(s, 1e-9, {"*": 2e-9, "fa*": 3e-6})
    assert v.tolist() == [3e-6] * 6 + [2e-9] * 6
    assert velocity_tolerances(s, 1e-9, {"fa*": 3e-6, "*": 2e-9}).tolist() == [2e-9] * 12
    assert velocity_tolerances(s, 1e-9, {"slow": 4e-6}).tolist() == [1e-9] * 6 + [4e-6] * 6
    v = velocity_tolerances(s, 1e-9, {"*": 2e-9, "sleeper_*": 1e-3})  # no sleepers here
    assert v.tolist() == [2e-9] * 12


def test_velocity_tolerance_of_one_body(tmp_path):
    """The per-body test on the two oscillators against their closed forms: loosening the
    300 Hz body's velocities to ω atol takes the steps of loosening all (measured 201
    against 349 tight), its displacement error still below 0.5 % of x0 (measured 1.9e-7 m);
    loosening only the 30 Hz body leaves the step to the 300 Hz one (349 steps, the tight
    run's), so the tolerance reached only the body named. The run records the mapping, also
    in its result file."""
    s = _two_oscillators()
    w = 2 * np.pi * 300.0
    runs = {k: fmbs.simulate(s, 0.02, rtol=1e-6, atol=1e-9, atol_v=av, dt_out=2e-4)
            for k, av in (("tight", None), ("all", w * 1e-9), ("fast", {"fast": w * 1e-9}),
                          ("slow", {"slow": w * 1e-9}))}
    steps = {k: r.info["stats"]["n_steps"] for k, r in runs.items()}
    error = {k: np.abs(r.q[:, 2] - 1e-4 * np.cos(w * r.t)).max() for k, r in runs.items()}
    assert steps["fast"] <= 1.05 * steps["all"] < 0.7 * steps["tight"]
    assert error["fast"] < 5e-3 * 1e-4
    assert 0.95 * steps["tight"] <= steps["slow"] <= 1.05 * steps["tight"]
    assert runs["fast"].info["atol_v"] == {"fast": pytest.approx(w * 1e-9)}
    # the mapping goes into the result file's info and back
    path = tmp_path / "run.h5"
    fmbs.simulate(s, 0.002, rtol=1e-6, atol=1e-9, atol_v={"fast": w * 1e-9}, out=path)
    assert fmbs.Results.load(path).info["atol_v"] == {"fast": pytest.approx(w * 1e-9)}
