"""64 cases of a small model, serially and on a 2-worker dask LocalCluster (issue 18, "Must
show"): parallel efficiency = serial_s / (workers × dask_s).

The cases: models/spatial_chain.py, 5 bars, 2.5 s each (fmbs.simulate, GGL, rtol 1e-6, about
0.15 s of wall time each), an 8 × 8 grid over bar length and width. The numba kernels are
compiled (or loaded from the disk cache) before anything is timed: one case runs first in this
process, and every worker runs one case into a scratch folder before the timing starts
(``Client.run``), so neither timing holds compilation or process start-up. The serial and the
dask rounds alternate, so that a drift in the speed of this shared machine hits both, and the
figures reported are those of the median round by its efficiency (``--repeat`` rounds; the best
serial and the best dask time of different rounds gave efficiencies above 1 here). Both
campaigns write their 64 HDF5 files; the arrays of the two are compared bit for bit. What the
efficiency loses is split into ``workers_busy`` (the cases' own run time over workers × wall:
what dask costs between cases) and ``case_time_ratio`` (the cases' run time on the workers over
the same cases' here: what running side by side on shared caches costs each case);
``main_process_cpu`` is the share of one core the client and scheduler used.

    python -m benchmarks.campaign [--json] [--cases 64] [--workers 2] [--repeat 1]
"""

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "models" / "spatial_chain.py"
N_BARS, T_END = 5, 2.5


def campaign(folder, n_cases):
    from fmbs.campaign import Campaign

    side = int(np.ceil(np.sqrt(n_cases)))
    lengths = np.round(np.linspace(0.4, 0.6, side), 4)
    widths = np.round(np.linspace(0.04, 0.06, side), 4)
    cases = [{"name": f"L={L},w={w}", "params": {"length": float(L), "width": float(w)}}
             for L in lengths for w in widths][:n_cases]
    base = {"script": str(SCRIPT), "analysis": "simulate", "params": {"n_bars": N_BARS},
            "simulation": {"t_end": T_END, "rtol": 1e-6, "atol": 1e-6}}
    return Campaign.from_cases(cases, base=base, folder=folder, seed=18)


def warm():
    """Compile or load the kernels in this process: one case of the benchmark, run into a
    scratch folder (a simulation alone leaves the results' writing cold)."""
    from fmbs.campaign.execute import run_case

    with tempfile.TemporaryDirectory() as folder:
        c = campaign(Path(folder), 1)
        run_case(c.cases[0].spec(), folder)
    return os.getpid()


def cpu_seconds():
    """CPU time of this process [s] (user + system, its threads included)."""
    return time.process_time()


def run(n_cases=64, workers=2, repeat=1):
    import distributed

    from fmbs.campaign import Campaign, run_campaign
    from fmbs.campaign.store import CaseStore
    from validation.campaign_faults import arrays_sha256

    tmp = Path(tempfile.mkdtemp(prefix="campaign_bench."))
    warm()
    cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                       processes=True, dashboard_address=":0")
    client = distributed.Client(cluster)
    load_before = os.getloadavg()
    serial, dask_s, failed, case_serial, case_dask, main_cpu = [], [], 0, [], [], []
    try:
        client.run(warm)
        for r in range(repeat):  # interleaved, so that a drift of the machine hits both
            c = campaign(tmp / f"serial{r}", n_cases)
            t = time.perf_counter()
            s = run_campaign(c, scheduler="serial", progress=False)
            serial.append(time.perf_counter() - t)
            case_serial.append(s.case_wall_s)
            failed += s.failed + s.lost
            c = campaign(tmp / f"dask{r}", n_cases)
            t, cpu = time.perf_counter(), cpu_seconds()
            s = run_campaign(c, scheduler=client, progress=False)
            dask_s.append(time.perf_counter() - t)
            main_cpu.append((cpu_seconds() - cpu) / dask_s[-1])
            case_dask.append(s.case_wall_s)
            failed += s.failed + s.lost
    finally:
        client.close()
        cluster.close()
    load_after = os.getloadavg()
    a = campaign(tmp / "serial0", n_cases)
    b = Campaign(**{**a.__dict__, "folder": tmp / "dask0"})
    identical = all(arrays_sha256(CaseStore(a.folder).result_path(x.key))
                    == arrays_sha256(CaseStore(b.folder).result_path(x.key)) for x in a.cases)
    rounds = [x / (workers * y) for x, y in zip(serial, dask_s)]
    j = int(np.argsort(rounds)[(len(rounds) - 1) // 2])  # the median round (lower middle)
    return {"serial_s": round(serial[j], 2), "dask_s": round(dask_s[j], 2),
            "workers": workers, "parallel_efficiency": round(rounds[j], 3),
            "failed": failed, "cases": n_cases, "case_s": round(serial[j] / n_cases, 3),
            "identical_arrays": identical, "repeat": repeat,
            "serial_all_s": [round(x, 2) for x in serial],
            "dask_all_s": [round(x, 2) for x in dask_s],
            "efficiency_per_round": [round(x, 3) for x in rounds],
            # the share of the workers' time spent in cases, and the cases' own run time on
            # the workers over the same cases' here: what dask adds between cases, and what
            # running side by side costs each case
            "workers_busy": round(case_dask[j] / (workers * dask_s[j]), 3),
            "case_time_ratio": round(case_dask[j] / case_serial[j], 3),
            "main_process_cpu": round(main_cpu[j], 3),
            "load_before": [round(x, 2) for x in load_before],
            "load_after": [round(x, 2) for x in load_after], "cpus": os.cpu_count(),
            "warm": "kernels loaded before timing (this process and every worker)",
            "folder": str(tmp)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--cases", type=int, default=64)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args(argv)
    out = run(args.cases, args.workers, args.repeat)
    print(json.dumps(out, indent=None if args.json else 1))


if __name__ == "__main__":
    main()
