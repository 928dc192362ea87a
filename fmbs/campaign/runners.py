"""Running a campaign's cases: serially in this process, or on dask.distributed (issue 18,
§1 "Schedulers", "Faults", "Progress").

``run_campaign(campaign, scheduler=...)``:

- ``"serial"``: every case here, one after the other (also the fallback, with a notice, when
  dask.distributed is not installed: the results are the same, cases.py "seed");
- ``"local"`` (default): a ``distributed.LocalCluster(n_workers=workers, processes=True,
  threads_per_worker=1)``, its scheduler started with ``distributed.scheduler.allowed-failures
  = retries``: a case whose worker dies (killed, segfault, out of memory) is resubmitted by the
  scheduler to another worker up to ``retries`` times, then fails as ``KilledWorker`` and is
  recorded failed;
- an address ``"tcp://host:8786"``: a running scheduler (its own allowed-failures applies);
- a ``distributed.Client`` or a cluster object (e.g. dask_jobqueue.SLURMCluster, scaled to
  ``workers``): see docs/campaign.md.

Finished cases (cases.py key and seed, store.py) are skipped; failed ones too unless
``retry_failed``. A case that raises is recorded by the worker (execute.py) and never retried
within a run. The Summary counts the cases finished, failed, retried (started more than once
in this run),
skipped (finished before this run) and lost (neither finished nor failed at the end of a run
that was not interrupted: always 0 unless a scheduler drops a task).
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field

from .execute import run_case
from .store import FAILED, FINISHED, PENDING, CaseStore

__all__ = ["Summary", "run_campaign"]

DEFAULT_RETRIES = 2


@dataclass
class Summary:
    """Counts of a campaign run; ``failures`` {case name: "Type: message"}."""

    cases: int
    finished: int = 0
    failed: int = 0
    retried: int = 0
    skipped: int = 0
    lost: int = 0
    pending: int = 0
    interrupted: bool = False
    wall_s: float = 0.0
    case_wall_s: float = 0.0  # the cases' own run times in this run, summed [s]
    scheduler: str = ""
    dashboard: str | None = None
    failures: dict = field(default_factory=dict)

    def as_dict(self):
        return dict(self.__dict__)

    def line(self):
        text = (f"{self.cases} cases: {self.finished} finished ({self.skipped} before this "
                f"run), {self.failed} failed, {self.retried} retried, {self.lost} lost")
        if self.interrupted:
            text += f", {self.pending} not run (interrupted)"
        if self.scheduler == "nothing to run":
            return text + "; nothing to run"
        return text + f"; {self.wall_s:.1f} s on {self.scheduler}"


def run_campaign(campaign, *, scheduler="local", workers=2, retries=DEFAULT_RETRIES,
                 retry_failed=False, progress=True) -> Summary:
    """Run the cases of ``campaign`` that are not finished (module docstring); a
    KeyboardInterrupt stops the run, cancels what is queued and returns the Summary with
    ``interrupted`` set (finished cases stay: the next run resumes)."""
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise ValueError(f"run_campaign: `workers` must be an integer >= 1, got {workers!r}.")
    if not isinstance(retries, int) or isinstance(retries, bool) or retries < 0:
        raise ValueError(f"run_campaign: `retries` must be an integer >= 0, got {retries!r}.")
    store = CaseStore(campaign.folder)
    store.prepare()
    start = time.perf_counter()
    status = {c.key: store.status(c) for c in campaign.cases}
    todo = [c for c in campaign.cases
            if status[c.key] == PENDING or (retry_failed and status[c.key] == FAILED)]
    summary = Summary(len(campaign.cases), skipped=sum(s == FINISHED for s in status.values()))
    started = {c.key: store.attempts(c.key) for c in todo}
    if scheduler == "local":
        try:
            import distributed  # noqa: F401
        except ImportError:
            print("fmbs campaign: dask.distributed is not installed (pip install "
                  "'fmbs[campaign]'): running the cases serially")
            scheduler = "serial"
    try:
        if not todo:
            summary.scheduler = "nothing to run"
        elif scheduler == "serial":
            summary.scheduler = "serial"
            summary.case_wall_s = _serial(todo, campaign, progress)
        else:
            _dask(todo, campaign, store, scheduler, workers, retries, progress, summary)
    except KeyboardInterrupt:
        summary.interrupted = True
    summary.wall_s = time.perf_counter() - start
    _count(campaign, store, summary, started)
    return summary


def _count(campaign, store, summary, started):
    """The counts of the Summary; ``started`` {key: starts before this run} of the cases
    this run was to run (retried: started more than once in this run)."""
    for c in campaign.cases:
        s = store.status(c)
        if s == FINISHED:
            summary.finished += 1
        elif s == FAILED:
            summary.failed += 1
            f = store.failure(c.key)
            summary.failures[c.name] = f"{f['exception']}: {f['message']}"
        elif summary.interrupted:
            summary.pending += 1
        else:
            summary.lost += 1
        if c.key in started and store.attempts(c.key) - started[c.key] > 1:
            summary.retried += 1


def _bar(total, progress):
    from tqdm import tqdm

    return tqdm(total=total, disable=not progress, unit="case", desc="campaign")


def _serial(todo, campaign, progress):
    """Run ``todo`` here; returns the cases' run times summed [s]."""
    wall = 0.0
    with _bar(len(todo), progress) as bar:
        for case in todo:
            wall += run_case(case.spec(), str(campaign.folder))["wall_s"]
            bar.update()
    return wall


def _client(scheduler, workers, retries):
    """(client, whether this run made it, the cluster this run started or None, description)."""
    import dask
    import distributed

    if isinstance(scheduler, distributed.Client):
        return scheduler, False, None, f"client of {scheduler.scheduler.address}"
    if isinstance(scheduler, str) and scheduler != "local":
        return distributed.Client(scheduler), True, None, f"scheduler {scheduler}"
    if scheduler == "local":
        with dask.config.set({"distributed.scheduler.allowed-failures": retries}):
            cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                               processes=True, dashboard_address=":0")
        return (distributed.Client(cluster), True, cluster,
                f"LocalCluster of {workers} processes")
    if hasattr(scheduler, "scheduler_address"):  # a cluster object (dask-jobqueue, ...)
        scheduler.scale(workers)
        return distributed.Client(scheduler), True, None, type(scheduler).__name__
    raise ValueError(f"run_campaign: `scheduler` must be 'serial', 'local', a scheduler "
                     f"address, a distributed.Client or a cluster, got {scheduler!r}.")


def _dask(todo, campaign, store, scheduler, workers, retries, progress, summary):
    import distributed

    client, own, cluster, summary.scheduler = _client(scheduler, workers, retries)
    summary.dashboard = getattr(client, "dashboard_link", None)
    if progress and summary.dashboard:
        print(f"fmbs campaign: dashboard {summary.dashboard}")
    by_key, futures = {}, []
    try:
        for case in todo:
            fut = client.submit(run_case, case.spec(), str(campaign.folder), pure=False,
                                key=f"case-{case.key}")
            by_key[fut.key] = case
            futures.append(fut)
        with _bar(len(futures), progress) as bar:
            for fut in distributed.as_completed(futures):
                try:
                    summary.case_wall_s += fut.result()["wall_s"]
                except Exception as exc:  # KilledWorker after `retries`, or the scheduler's
                    case = by_key[fut.key]
                    store.record_failure(case, type(exc).__name__, str(exc),
                                         traceback.format_exc(), store.attempts(case.key))
                bar.update()
    except BaseException:
        for f in futures:
            f.cancel()
        raise
    finally:
        if own:
            client.close()
        if cluster is not None:
            cluster.close()
