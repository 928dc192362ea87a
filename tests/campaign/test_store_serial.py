"""Serial campaigns of fmbs.simulate cases (models/spatial_chain.py, 2 bars, 0.2 s): one file
per case, resume, failures recorded, and the serial runner when dask is missing.

Reference for the results: fmbs.simulate run directly on the same model and options (the
campaign must add nothing to the numbers: bit-identical arrays)."""

import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from fmbs.campaign import Campaign, run_campaign
from fmbs.campaign.store import CaseStore
from fmbs.results import Results
from validation.campaign_faults import arrays_sha256, file_sha256

ROOT = Path(__file__).resolve().parents[2]
FAULTS = str(ROOT / "validation" / "campaign_faults.py")


def _campaign(folder, cases, seed=1):
    base = {"script": FAULTS, "analysis": "simulate", "params": {"n_bars": 2},
            "simulation": {"t_end": 0.2}}
    return Campaign.from_cases(cases, base=base, folder=folder, seed=seed)


CASES = [{"name": "short", "params": {"length": 0.3}},
         {"name": "raises", "params": {"fail": True}}]


def test_serial_results_resume_and_failure(tmp_path):
    c = _campaign(tmp_path / "a", CASES)
    s = run_campaign(c, scheduler="serial", progress=False)
    assert (s.cases, s.finished, s.failed, s.lost, s.skipped) == (2, 1, 1, 0, 0)
    assert 0 < s.case_wall_s <= s.wall_s  # the cases' own time, within the run's
    store = CaseStore(c.folder)
    short, raises = c.by_name("short"), c.by_name("raises")
    rec = store.failure(raises.key)
    assert rec["exception"] == "ValueError" and "raises on purpose" in rec["message"]
    assert "build_model" in rec["traceback"] and rec["attempts"] == 1
    assert "raises on purpose" in s.failures["raises"]
    # the result is simulate's on the same model, rng and options, bit for bit
    from validation.campaign_faults import build_model

    system = build_model(length=0.3, n_bars=2,
                         rng=np.random.default_rng(short.seed_sequence())).finalize()
    from fmbs.simulate import simulate

    direct = simulate(system, 0.2)
    res = Results.load(store.result_path(short.key))
    np.testing.assert_array_equal(res.q, direct.q)
    np.testing.assert_array_equal(res.t, direct.t)
    with h5py.File(store.result_path(short.key)) as f:
        assert f.attrs["campaign_key"] == short.key
        peak = f["campaign/figures/peak"][()]
        names = [n.decode() for n in f["campaign/figures/names"][()]]
    spec, y = res.select(names[0])
    assert peak[0] == np.max(np.abs(y))
    # resume: nothing runs again (not the failure either), every file byte-identical
    before = {p.name: file_sha256(p) for p in c.folder.iterdir() if p.is_file()}
    again = run_campaign(c, scheduler="serial", progress=False)
    assert (again.finished, again.failed, again.skipped, again.retried) == (1, 1, 1, 0)
    assert before == {p.name: file_sha256(p) for p in c.folder.iterdir() if p.is_file()}
    assert not list(c.folder.glob(".*.tmp"))
    # a fresh run elsewhere gives the same arrays
    other = Campaign(**{**c.__dict__, "folder": tmp_path / "b"})
    run_campaign(other, scheduler="serial", progress=False)
    assert arrays_sha256(store.result_path(short.key)) == arrays_sha256(
        CaseStore(other.folder).result_path(short.key))


def test_damaged_or_stale_results_run_again(tmp_path):
    c = _campaign(tmp_path / "c", CASES[:1])
    case = c.cases[0]
    store = CaseStore(c.folder)
    store.folder.mkdir()
    store.result_path(case.key).write_bytes(b"half a file")  # not HDF5
    assert store.status(case) == "pending"
    run_campaign(c, scheduler="serial", progress=False)
    assert store.status(case) == "finished"
    reseeded = _campaign(tmp_path / "c", CASES[:1], seed=2)  # same key, another seed: stale
    assert reseeded.cases[0].key == case.key
    assert store.status(reseeded.cases[0]) == "pending"


def test_serial_without_dask(tmp_path, monkeypatch, capsys):
    """The default scheduler falls back to the serial runner when distributed is missing."""
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed: ImportError
    c = _campaign(tmp_path, CASES[:1])
    s = run_campaign(c, progress=False)
    assert s.scheduler == "serial" and s.finished == 1
    assert "dask.distributed is not installed" in capsys.readouterr().out


def test_runner_arguments(tmp_path):
    c = _campaign(tmp_path, CASES[:1])
    with pytest.raises(ValueError, match="`workers` must be an integer >= 1"):
        run_campaign(c, workers=0)
    with pytest.raises(ValueError, match="`retries`"):
        run_campaign(c, retries=-1)


def test_covariance_case_against_the_analytic_variance(tmp_path):
    """σ² = π S0 / (2 c k) of a white-noise-driven oscillator (sdof_script.py); the Lyapunov
    route is exact up to round-off: rtol 1e-10."""
    c = Campaign.from_cases(
        [{"name": f"c={damping}", "params": {"c": damping}} for damping in (1.0, 4.0)],
        base={"script": str(Path(__file__).with_name("sdof_script.py")),
              "analysis": "covariance", "simulation": {"order": 0}}, folder=tmp_path)
    s = run_campaign(c, scheduler="serial", progress=False)
    assert s.finished == 2, s.failures
    store = CaseStore(c.folder)
    for case in c.cases:
        with h5py.File(store.result_path(case.key)) as f:
            rms = f["campaign/figures/rms"][()]
            P = f["covariance/P"][()]
        expected = np.pi * 1e-2 / (2.0 * case.params["c"] * 100.0)
        assert P[0, 0, 0] == pytest.approx(expected, rel=1e-10)
        assert rms[0] == pytest.approx(np.sqrt(expected), rel=1e-10)
