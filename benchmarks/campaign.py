"""64 cases of a small model, serially and on a 2-worker dask LocalCluster (issue 18, "Must
show"): parallel efficiency = serial_s / (workers × dask_s).

The cases: models/spatial_chain.py, 5 bars, 2.5 s each (fmbs.simulate, GGL, rtol 1e-6, about
1 s of wall time each), an 8 × 8 grid over bar length and width. The numba kernels are
compiled (or loaded from the disk cache) before anything is timed: one case runs first in
this process, and every worker runs one warm-up simulation before the dask timing starts
(``Client.run``), so neither timing holds compilation or process start-up. Both campaigns
write their 64 HDF5 files; the arrays of the two are compared bit for bit. The machine may
be shared: the load average is reported, the CPU share each process got (CPU seconds over
wall seconds: 1 on a quiet machine) and the CPU efficiency (CPU seconds of the serial run over
those of all workers: below 1 by what dask adds per case), and ``--repeat`` gives best-of
timings.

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
    """Compile or load the kernels in this process (a short run of the benchmark's model)."""
    from fmbs.simulate import simulate
    from models.spatial_chain import build_model

    simulate(build_model(n_bars=N_BARS).finalize(), 0.01)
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
    load_before = os.getloadavg()
    serial, dask_s, failed, share_serial, share_dask = [], [], 0, [], []
    for r in range(repeat):
        c = campaign(tmp / f"serial{r}", n_cases)
        t, cpu = time.perf_counter(), cpu_seconds()
        s = run_campaign(c, scheduler="serial", progress=False)
        serial.append(time.perf_counter() - t)
        share_serial.append((cpu_seconds() - cpu) / serial[-1])
        failed += s.failed + s.lost
    cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                       processes=True, dashboard_address=":0")
    client = distributed.Client(cluster)
    try:
        client.run(warm)
        for r in range(repeat):
            c = campaign(tmp / f"dask{r}", n_cases)
            cpu = client.run(cpu_seconds)
            t = time.perf_counter()
            s = run_campaign(c, scheduler=client, progress=False)
            dask_s.append(time.perf_counter() - t)
            used = sum(client.run(cpu_seconds).values()) - sum(cpu.values())
            share_dask.append(used / (workers * dask_s[-1]))
            failed += s.failed + s.lost
    finally:
        client.close()
        cluster.close()
    load_after = os.getloadavg()
    a = campaign(tmp / "serial0", n_cases)
    b = Campaign(**{**a.__dict__, "folder": tmp / "dask0"})
    identical = all(arrays_sha256(CaseStore(a.folder).result_path(x.key))
                    == arrays_sha256(CaseStore(b.folder).result_path(x.key)) for x in a.cases)
    best_serial, best_dask = min(serial), min(dask_s)
    return {"serial_s": round(best_serial, 2), "dask_s": round(best_dask, 2),
            "workers": workers,
            "parallel_efficiency": round(best_serial / (workers * best_dask), 3),
            "failed": failed, "cases": n_cases, "case_s": round(best_serial / n_cases, 3),
            "identical_arrays": identical, "repeat": repeat,
            "serial_all_s": [round(x, 2) for x in serial],
            "dask_all_s": [round(x, 2) for x in dask_s],
            # CPU seconds of the serial run over those of the workers: the work dask adds
            "cpu_efficiency": round(best_serial * share_serial[serial.index(best_serial)] / (
                workers * best_dask * share_dask[dask_s.index(best_dask)]), 3),
            "cpu_share_serial": [round(x, 3) for x in share_serial],
            "cpu_share_dask_per_worker": [round(x, 3) for x in share_dask],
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
