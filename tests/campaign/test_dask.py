"""Campaigns on dask.distributed: the faults validation's quick variant (2-worker
LocalCluster: a raising case, a worker killed mid-case, the campaign killed and resumed; its
arrays against the serial run's, bit for bit), and the dask-jobqueue example of
docs/campaign.md built without submitting a job."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_faults_quick():
    pytest.importorskip("distributed")
    from validation.campaign_faults import QUICK, run

    out = run(quick=True)
    assert out["cases"] == len(QUICK["lengths"]) + 2
    assert out["failed_recorded"] == 1 and out["failed_exception"] == "ValueError"
    assert out["lost"] == 0 and out["finished"] == out["cases"] - 1
    assert out["worker_killed"] and out["killed_case_finished"]
    assert out["killed_case_attempts"] >= 2 and out["retried"] >= 1
    assert out["interrupted_after"] is not None  # the driver was killed mid-campaign
    assert out["resume_identical"] is True


def test_jobqueue_example_builds_its_job_script():
    """The SLURMCluster block of docs/campaign.md, as written, gives a job script (no job is
    submitted: the cluster is never scaled)."""
    pytest.importorskip("dask_jobqueue")
    text = (ROOT / "docs" / "campaign.md").read_text()
    block = re.search(r"<!-- jobqueue example -->\s*```python\n(.*?)```", text, re.S)
    assert block, "docs/campaign.md lost its jobqueue example block"
    namespace = {}
    exec(block.group(1), namespace)
    cluster = namespace["cluster"]
    try:
        script = cluster.job_script()
        assert "#SBATCH" in script and "--cpus-per-task=1" in script
        assert "OPENBLAS_NUM_THREADS=1" in script and "distributed.cli.dask_worker" in script
    finally:
        cluster.close()


def test_running_scheduler_by_address(tmp_path):
    """``scheduler="tcp://..."``: a scheduler started elsewhere (here an in-process one with a
    thread worker); the case's arrays equal the serial run's."""
    distributed = pytest.importorskip("distributed")
    from fmbs.campaign import Campaign, run_campaign
    from fmbs.campaign.store import CaseStore
    from validation.campaign_faults import arrays_sha256

    base = {"script": str(ROOT / "validation" / "campaign_faults.py"), "analysis": "simulate",
            "params": {"n_bars": 2}, "simulation": {"t_end": 0.2}}
    serial = Campaign.from_cases([{"name": "a", "params": {"length": 0.3}}], base=base,
                                 folder=tmp_path / "serial")
    run_campaign(serial, scheduler="serial", progress=False)
    remote = Campaign(**{**serial.__dict__, "folder": tmp_path / "remote"})
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        s = run_campaign(remote, scheduler=cluster.scheduler_address, progress=False)
    assert (s.finished, s.failed, s.lost) == (1, 0, 0)
    assert 0 < s.case_wall_s <= s.wall_s  # the case's time on the worker, within the run's
    assert s.scheduler == f"scheduler {cluster.scheduler_address}"
    key = serial.cases[0].key
    assert arrays_sha256(CaseStore(serial.folder).result_path(key)) == arrays_sha256(
        CaseStore(remote.folder).result_path(key))


def test_a_case_that_kills_its_worker_every_time_fails_as_killed_worker(tmp_path):
    """retries = 1: the case is started twice (two workers die), then recorded failed as
    KilledWorker; the other case finishes."""
    pytest.importorskip("distributed")
    from fmbs.campaign import Campaign, run_campaign
    from fmbs.campaign.store import CaseStore

    base = {"script": str(ROOT / "validation" / "campaign_faults.py"), "analysis": "simulate",
            "params": {"n_bars": 2}, "simulation": {"t_end": 0.2}}
    c = Campaign.from_cases([{"name": "dies", "params": {"die": True}},
                             {"name": "fine", "params": {"length": 0.3}}], base=base,
                            folder=tmp_path)
    s = run_campaign(c, scheduler="local", workers=1, retries=1, progress=False)
    assert (s.finished, s.failed, s.lost) == (1, 1, 0)
    record = CaseStore(c.folder).failure(c.by_name("dies").key)
    assert record["exception"] == "KilledWorker" and record["attempts"] == 2
    assert s.retried == 1 and "KilledWorker" in s.failures["dies"]
