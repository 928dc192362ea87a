"""Faults of a load-case campaign on a 2-worker dask LocalCluster (issue 18, "Must show"):
one case raises, one worker is killed mid-case (``os.kill(pid, SIGKILL)`` of the process
whose pid the case wrote), and the whole campaign (the ``fmbs campaign run`` process and its
workers, one process group) is killed after k finished cases and resumed.

Reference: the same campaign run serially, uninterrupted, in another folder. Checked: the
raising case is recorded once (``<key>.failed.json`` with its ValueError), the killed case is
started again on another worker and finishes, no case is lost, every finished case's arrays
are bit-identical to the reference's (SHA-256 over every dataset), and a further run skips
everything and leaves every file byte-identical.

This file is also the cases' model script: ``build_model`` is models/spatial_chain.py's chain
of ``n_bars`` bars of ``length`` [m], the length jittered by 1 % × N(0, 1) from the case's
random generator (so the seeding is exercised).

    python -m validation.campaign_faults [--json] [--quick]
"""

import argparse
import hashlib
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import h5py

ROOT = Path(__file__).resolve().parents[1]
FULL = {"lengths": [0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75], "t_end": 1.0,
        "interrupt_after": 4, "hold_s": 2.0}
QUICK = {"lengths": [0.3, 0.4, 0.5, 0.6], "t_end": 0.3, "interrupt_after": 2, "hold_s": 1.0}


def build_model(length=0.5, n_bars=3, fail=False, pid_file="", hold_s=0.0, die=False,
                rng=None):
    """The case's model (module docstring); ``fail`` raises, ``pid_file`` gets this process's
    pid and the build then waits ``hold_s`` [s] (the time to be killed in), ``die`` kills its
    own process (SIGKILL) on every attempt."""
    from models.spatial_chain import build_model as chain

    if die:
        os.kill(os.getpid(), signal.SIGKILL)
    if pid_file:
        Path(pid_file).write_text(str(os.getpid()))
        time.sleep(hold_s)
    if fail:
        raise ValueError("campaign_faults: this case raises on purpose (fail = true).")
    return chain(n_bars=n_bars, length=length * (1.0 + 0.01 * rng.standard_normal()))


def study(folder, p):
    """The campaign TOML (written to ``folder``/study.toml): a grid over length, a raising
    case and the case whose worker is killed."""
    pid = folder / "worker.pid"
    text = f"""name = "campaign faults"
seed = 18
output = "faults"
[base]
script = "{Path(__file__).resolve()}"
analysis = "simulate"
simulation = {{t_end = {p['t_end']}, rtol = 1e-6, atol = 1e-6}}
[grid]
length = {p['lengths']}
[[case]]
name = "raises"
params = {{fail = true}}
[[case]]
name = "killed"
params = {{pid_file = "{pid}", hold_s = {p['hold_s']}, length = 0.42}}
"""
    path = folder / "study.toml"
    path.write_text(text)
    return path, pid


def arrays_sha256(path):
    """SHA-256 over the name and bytes of every dataset of an HDF5 file (attributes, which
    hold wall-clock times, left out)."""
    h = hashlib.sha256()
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                h.update(name.encode())
                h.update(obj[()].tobytes() if obj.dtype.kind != "O" else
                         "\0".join(str(x) for x in obj[()].ravel()).encode())
        f.visititems(visit)
    return h.hexdigest()


def file_sha256(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class Killer(threading.Thread):
    """Kills, once, the process whose pid appears in ``pid_file``."""

    def __init__(self, pid_file):
        super().__init__(daemon=True)
        self.pid_file, self.killed, self.stop = pid_file, None, threading.Event()

    def run(self):
        while not self.stop.is_set() and self.killed is None:
            if self.pid_file.is_file() and self.pid_file.read_text().strip():
                pid = int(self.pid_file.read_text())
                time.sleep(0.2)  # mid-case: the case holds for hold_s after writing its pid
                os.kill(pid, signal.SIGKILL)
                self.killed = pid
            time.sleep(0.02)


def run(quick=False, workers=2):
    from fmbs.campaign import Campaign, load_campaign, run_campaign
    from fmbs.campaign.store import CaseStore

    p = QUICK if quick else FULL
    tmp = Path(tempfile.mkdtemp(prefix="campaign_faults."))
    toml, pid_file = study(tmp, p)
    campaign = load_campaign(toml)
    # the reference: serial, uninterrupted, its own folder (the pid file is written, no one kills)
    ref = Campaign(**{**campaign.__dict__, "folder": tmp / "reference"})
    run_campaign(ref, scheduler="serial", progress=False)
    pid_file.unlink()
    killer = Killer(pid_file)
    killer.start()
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1",
           "FMBS_WARMUP": "0"}
    driver = subprocess.Popen([sys.executable, "-m", "fmbs", "campaign", "run", str(toml),
                               "--workers", str(workers), "--no-progress"], cwd=ROOT, env=env,
                              start_new_session=True, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    store = CaseStore(campaign.folder)
    deadline = time.monotonic() + 300.0
    interrupted_after = None
    while driver.poll() is None and time.monotonic() < deadline:
        done = sum(store.is_finished(c) for c in campaign.cases)
        if done >= p["interrupt_after"]:
            os.killpg(driver.pid, signal.SIGKILL)  # the driver and its workers at once
            interrupted_after = done
            break
        time.sleep(0.05)
    driver.wait()
    summary = run_campaign(campaign, scheduler="local", workers=workers, progress=False)
    killer.stop.set()
    failed = sorted(campaign.folder.glob("*.failed.json"))
    record = json.loads(failed[0].read_text()) if failed else {}
    same = all(arrays_sha256(store.result_path(c.key)) == arrays_sha256(
        CaseStore(ref.folder).result_path(c.key)) for c in campaign.cases if store.is_finished(c))
    files = {c.key: file_sha256(store.result_path(c.key)) for c in campaign.cases
             if store.is_finished(c)}
    again = run_campaign(campaign, scheduler="serial", progress=False)
    rerun_same = again.skipped == len(files) and files == {
        c.key: file_sha256(store.result_path(c.key)) for c in campaign.cases
        if store.is_finished(c)}
    killed_case = campaign.by_name("killed")
    retried = sum(store.attempts(c.key) > 1 for c in campaign.cases)
    return {"cases": len(campaign.cases), "finished": summary.finished,
            "failed_recorded": len(failed), "failed_exception": record.get("exception"),
            "retried": retried, "lost": summary.lost,
            "resume_identical": bool(same and rerun_same),
            "worker_killed": killer.killed is not None,
            "killed_case_attempts": store.attempts(killed_case.key),
            "killed_case_finished": store.is_finished(killed_case),
            "interrupted_after": interrupted_after, "workers": workers,
            "folder": str(tmp)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--quick", action="store_true", help="4 short grid cases (the test's)")
    args = ap.parse_args(argv)
    out = run(quick=args.quick)
    print(json.dumps(out, indent=None if args.json else 1))


if __name__ == "__main__":
    main()
