"""validation/ice1_coach.py: the Tables 7–10 statistics, the axes mapping, the bearing ratio and
the EN 13913 programmes on synthetic channels with known answers; the EN 12082 test ratio of the
coach's masses against GEARBODIES D4.2 §6.1 (0.22); the JSON shape of the Must-show."""

import numpy as np
import pytest

import fmbs
from models import ice1_coach as coach
from validation import ice1_coach as val

WRENCH = fmbs.results.ChannelSpec("x", "N, N m", ("fx", "fy", "fz", "mx", "my", "mz"))
T = np.linspace(0.0, 4.0, 4001)          # 1 kHz, 4 s


def fake_results(wrenches, t=T):
    """Results holding ``{element: (N, 6) wrench}`` (cut to len(t)) as bushing channels."""
    ch = {f"force/{e}/wrench": (fmbs.results.ChannelSpec(f"force/{e}/wrench", WRENCH.unit,
                                                         WRENCH.components),
                                np.asarray(w)[:t.size])
          for e, w in wrenches.items()}
    n = t.size
    return fmbs.results.Results.from_arrays(t, np.zeros((n, 1)), np.zeros((n, 1)), None, ch,
                                            {"stats": {"wall_s": 40.0, "n_steps": 1234}})


def boxes_wrench(fun):
    """Wrenches of every primary spring and arm bushing: fun(element, box) -> (N, 6)."""
    return {f"{e}_{b}": fun(e, b) for e in ("primary", "arm_bushing")
            for b in val.box_names(1) + val.box_names(2)}


def test_table_statistics_of_sines():
    # m_b + a_b sin over whole periods: min of mins min(m-a), max of aves max(m), max of
    # maxs max(m+a) (exact up to the sampling of the sine peaks: 1 kHz at 2 Hz, 5e-5 relative)
    s = np.sin(2 * np.pi * 2.0 * T)
    m, a = (10.0, -3.0, 4.0, 0.0), (2.0, 5.0, 1.0, 3.0)
    st = val.table_statistics([mi + ai * s for mi, ai in zip(m, a)])
    assert st["min_of_mins"] == pytest.approx(-8.0, rel=1e-4)
    assert st["max_of_aves"] == pytest.approx(10.0, abs=1e-9)
    assert st["max_of_maxs"] == pytest.approx(12.0, rel=1e-4)
    with pytest.raises(ValueError, match="histories"):
        val.table_statistics([np.array([1.0, np.nan])])
    with pytest.raises(ValueError, match="histories"):
        val.table_statistics([])


def test_axes_mapping_and_window():
    # arm bushing: fmbs y (left) lateral -> paper -Fz, fmbs z (up) -> paper Fy; the spring's
    # static load on the arm -z -> Table 9's Fz of -52 kN; the first T_SKIP s are left out
    def w(e, b):
        out = np.zeros((T.size, 6))
        if e == "primary":
            out[:, 2] = -52250.0
        else:
            out[:, 1] = 1000.0                 # lateral, to the left
            out[:, 2] = 30.0                   # vertical, up
            out[:, 4] = 7.0                    # about the lateral axis
        out[T < val.T_SKIP, :3] = 1e6          # a start transient, not counted
        return out

    res = fake_results(boxes_wrench(w))
    bushing = val.element_table(res, "7")
    assert bushing["Fz"]["max_of_aves"] == pytest.approx(-1000.0)
    assert bushing["Fy"]["max_of_maxs"] == pytest.approx(30.0)
    assert bushing["Mz"]["min_of_mins"] == pytest.approx(-7.0)
    assert bushing["Fx"]["max_of_maxs"] == 0.0
    spring = val.element_table(res, "10")
    assert spring["Fz"]["max_of_aves"] == pytest.approx(-52250.0)
    with pytest.raises(ValueError, match="T_SKIP"):
        val.element_table(fake_results(boxes_wrench(w), t=T[:100]), "9")


def test_bearing_ratio_peak():
    # axial 0.65 F at one instant, radial hypot(3, 4) F = 5 F: peak 0.13 on that bearing
    F = 5e4
    def w(e, b):
        out = np.zeros((T.size, 6))
        out[:, 0], out[:, 2] = 3 * F, -4 * F
        if b == "12r":
            out[2500, 1] = -0.65 * F
        return out

    peaks = val.ratio_peaks(fake_results(boxes_wrench(w)), 0.22)
    assert peaks["wheelset_12"]["peak"] == pytest.approx(0.13)
    assert peaks["wheelset_12"]["box"] == "12r"
    assert peaks["wheelset_12"]["t_s"] == pytest.approx(T[2500])
    assert peaks["wheelset_11"]["peak"] == 0.0


def test_en12082_test_ratio_of_the_coach_is_the_papers():
    # GEARBODIES D4.2 §6.1: the EN 12082 test value 0.22 for the ICE-1 masses of Fig. 13;
    # printed to two digits, so ±0.005
    t = val.test_ratio()
    assert t.ratio == pytest.approx(val.PAPER_TEST_RATIO, abs=0.005)
    F0 = (33106 + 2 * 2380 + 4 * 1850) * 9.81 / 4
    assert t.F_rn == pytest.approx(0.6 * (F0 - 1850 * 9.81))


def test_en13913_of_a_sine():
    # one scenario: 52 250 N + 3000 N sin(2π 4 t + 0.3) on every spring box: F_q 52 250,
    # F_d 3000 (to the sampling), levels 1, 1.2, 1.4 × 55 250 N; in the 3.5 s after T_SKIP
    # 14 periods give 28 crossings, 27 excursions between them, all in the top block
    s = np.sin(2 * np.pi * 4.0 * T + 0.3)

    def w(e, b):
        out = np.zeros((T.size, 6))
        out[:, 2] = -(52250.0 + 3000.0 * s)
        out[:, 0] = 100.0 * s
        return out

    V = 50.0
    r = val.en13913({3: fake_results(boxes_wrench(w))}, {3: 1.0}, {3: V},
                    elements=("primary",), components=("Fz",))["primary:Fz"]
    assert r["F_q"] == pytest.approx(-52250.0, abs=5.0)
    assert r["F_d"] == pytest.approx(3000.0, rel=1e-3)
    np.testing.assert_allclose(r["levels"], np.array([1.0, 1.2, 1.4]) * 55250.0, rtol=2e-4)
    n = np.asarray(r["peaks_per_1000km"])
    assert n[:-1].sum() == 0.0
    assert n[-1] == pytest.approx(27 / (V * 3.5) * 1e6, rel=1e-3)


def test_json_shape_and_paper_data(tmp_path):
    def w(e, b):
        out = np.zeros((T.size, 6))
        out[:, 2] = -52250.0 + 500 * np.sin(9 * T)
        return out

    runs = {k: fake_results(boxes_wrench(w)) for k in val.SCENARIOS}
    tab = val.tables_json(runs)
    assert set(tab) == {"7", "8", "9", "10"}
    for table in tab:
        assert set(tab[table]) == {"scenario_1", "scenario_2", "scenario_3"}
        for comps in tab[table].values():
            assert list(comps) == list(val.COMPONENTS)
            assert all(len(v) == 2 for c in comps.values() for v in c.values())
    # Table 9, scenario 2, max of averages of Fz: −51 959 N (§6.2.2)
    fz = tab["9"]["scenario_2"]["Fz"]["max_of_aves"]
    assert fz[1] == -51959.0
    assert fz[0] == pytest.approx(-52250.0, abs=50.0)
    crit, note = val.critical_speeds(cache=tmp_path / "none.json")
    assert crit == {"critical_speed_nonlinear_kmh": None, "critical_speed_linear_kmh": None}
    assert note
    sp = val.run_speed(runs[3])
    assert sp["rtf"] == pytest.approx(10.0) and sp["steps"] == 1234


def test_plots_written(tmp_path):
    t = T[:200]
    res = fake_results(boxes_wrench(lambda e, b: np.tile([1e3, 2e3, -5e4, 0, 0, 0],
                                                         (t.size, 1))), t=t)
    paths = val.plot_runs({3: res}, {3: res}, out=tmp_path)
    assert len(paths) == 3 and all(p.stat().st_size > 1000 for p in paths)


def test_elements_of_the_model_exist():
    # the channels the script reads are those of models/ice1_coach.py
    tab = coach.contact_table()
    for a, prefixes in (("bearings", ("primary",)), ("elastomers", ("primary", "arm_bushing"))):
        m = coach.build_model(a, short=True, table=tab)
        for p in prefixes:
            for b in val.box_names(1) + val.box_names(2):
                assert m.forces[f"{p}_{b}"].family == "bushing"


def test_run_check_flags_a_derailment():
    n = T.size
    spec = fmbs.results.ChannelSpec
    ch = {}
    for w in ("11", "12", "21", "22"):
        y = 0.004 * np.sin(T) if w != "21" else np.where(T > 2.0, 0.3, 0.0)   # 300 mm off
        q = np.tile([6e4, 6e4], (n, 1))
        if w == "12":
            q[1000:1100, 1] = 0.0                                              # 100 of 3501
        ch[f"force/contact_{w}/lateral_displacement"] = (
            spec(f"force/contact_{w}/lateral_displacement", "m", ()), y)
        ch[f"force/contact_{w}/wheel_load"] = (
            spec(f"force/contact_{w}/wheel_load", "N", ("left", "right")), q)
    res = fmbs.results.Results.from_arrays(T, np.zeros((n, 1)), np.zeros((n, 1)), None, ch, {})
    c = val.run_check(res)
    assert c["max_lateral_displacement_mm"] == pytest.approx(300.0)
    assert c["wheel_lift_fraction"] == pytest.approx(100 / 3501)
    assert not c["on_track"]


def test_a_cached_run_is_keyed_by_the_model_and_settings(monkeypatch):
    """A finished case is reused only under its key: another parameter value, scenario or
    track gives another key (so a changed model reruns instead of reporting a stale run)."""
    from models import ice1_coach
    from validation import ice1_coach as v

    key = v.case_key("elastomers", 3)
    assert key == v.case_key("elastomers", 3) and len(key) == 16
    assert key != v.case_key("elastomers", 2) and key != v.case_key("bearings", 3)
    assert key != v.case_key("elastomers", 3, track="rigid")
    monkeypatch.setitem(ice1_coach.PARAMETERS, "mu", 0.3)
    assert v.case_key("elastomers", 3) != key


def test_the_key_follows_the_code_not_its_documentation(tmp_path):
    """validation/code_key.py: a changed docstring, comment or layout keeps a file's digest,
    a changed statement changes it."""
    from validation import code_key as v

    f = tmp_path / "m.py"
    f.write_text('"""Module."""\n\ndef f(x):\n    """Doc."""\n    return x + 1\n')
    d = v.code_digest(f)
    f.write_text('"""Other."""\n# a comment\ndef f(x):\n    """Changed."""\n'
                 '    return (x\n            + 1)\n')
    assert v.code_digest(f) == d
    f.write_text('"""Module."""\n\ndef f(x):\n    """Doc."""\n    return x + 2\n')
    assert v.code_digest(f) != d


def test_a_run_ended_by_the_validity_event_is_named_and_kept_out():
    """A run that stops before its scenario's end names the wheelset whose terminal event
    fired (the roll-table range of wheelrail/contact_validity.py, then the lateral table
    limit, each in WHEELSETS order) and why; a full run is not flagged."""
    t = T[:1000]
    n = t.size
    full = fmbs.results.Results.from_arrays(T, np.zeros((T.size, 1)), np.zeros((T.size, 1)),
                                            None, {}, {"events": [[], [], [], []]})
    assert val.ended_early(full, 4.0) is None
    cut = fmbs.results.Results.from_arrays(t, np.zeros((n, 1)), np.zeros((n, 1)), None, {},
                                           {"events": [[], [0.999], [], [], [], [], [], []]})
    e = val.ended_early(cut, 4.0)
    assert e["wheelset"] == "12" and e["t_s"] == pytest.approx(0.999) and e["t_end_s"] == 4.0
    assert "20 mrad" in e["reason"]
    lateral = fmbs.results.Results.from_arrays(t, np.zeros((n, 1)), np.zeros((n, 1)), None,
                                               {}, {"events": [[], [], [], [], [], [], [0.9],
                                                               []]})
    e = val.ended_early(lateral, 4.0)
    assert e["wheelset"] == "21" and "12 mm laterally" in e["reason"]


def test_available_loads_the_files_as_they_are_and_names_the_stale(tmp_path, monkeypatch):
    """--available runs nothing: a file whose key is not the current one is loaded and named
    stale, a missing case is left out, an interrupted run of the current key is loaded and
    named partial where no current finished run exists."""
    def no_run(*args, **kwargs):
        raise AssertionError("--available must not run a case")

    monkeypatch.setattr(val, "run_case", no_run)
    res = fake_results({})
    current = val.case_path("bearings", 3, out=tmp_path)
    res.save(current)
    current.with_suffix(".key").write_text(val.case_key("bearings", 3) + "\n")
    old = val.case_path("elastomers", 2, out=tmp_path)
    res.save(old)
    old.with_suffix(".key").write_text("0123456789abcdef\n")
    # an interrupted run of the current key stands in for a stale finished one
    stale_1 = val.case_path("bearings", 1, out=tmp_path)
    res.save(stale_1)
    stale_1.with_suffix(".key").write_text("0123456789abcdef\n")
    cut, cut_key = val.interrupted_path(stale_1)
    fake_results({}).save(cut)
    cut_key.write_text(val.case_key("bearings", 1) + "\n")
    # ... but not one of another key
    cut2, cut2_key = val.interrupted_path(val.case_path("elastomers", 1, out=tmp_path))
    fake_results({}).save(cut2)
    cut2_key.write_text("0123456789abcdef\n")
    runs, stale, partial = val.load_cases(out=tmp_path, available=True)
    assert sorted(runs["bearings"]) == [1, 3] and sorted(runs["elastomers"]) == [2]
    assert stale == ["elastomers_s2"] and partial == ["bearings_s1"]
