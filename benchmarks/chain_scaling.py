"""Cost per step against the number of bodies: the spatial chain of N rigid bars on spherical
joints (models/spatial_chain.py), GGL, rtol = atol = 1e-6, 1 s under gravity, at N = 25, 50,
100, 200 (issue 18, "a core that scales").

Each size is compiled/loaded by a 10 ms run first (reported apart as ``warm_s``), then the
1 s run is timed ``--repeat`` times and the best wall time kept; ``ms_per_step`` is that
wall time over the accepted steps (``cpu_ms_per_step`` the same with the process's CPU
time, the figure to compare on a loaded machine). ``ratio_200_25`` is ms per step at N = 200
over N = 25 (linear cost: 8; the target is at most 12).

    python -m benchmarks.chain_scaling [--json] [--sizes 25 50 100 200] [--repeat 3]
        [--linear-solver auto|dense|sparse]
"""

import argparse
import json
import time

from fmbs.simulate import simulate
from models.spatial_chain import build_model

T_END = 1.0
SIZES = (25, 50, 100, 200)


def run_size(n_bars, repeat=3, linear_solver="auto", t_end=T_END):
    """Best-of-``repeat`` figures of the ``n_bars`` chain over ``t_end`` [s]."""
    system = build_model(n_bars).finalize()
    opts = dict(formulation="ggl", rtol=1e-6, atol=1e-6, linear_solver=linear_solver)
    t0 = time.perf_counter()
    simulate(system, 0.01, **opts)
    warm = time.perf_counter() - t0
    best = None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        res = simulate(system, t_end, dt_out=t_end / 100, **opts)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        if best is None or wall < best[0]:
            best = (wall, cpu, res)
    wall, cpu, res = best
    st = res.info["stats"]
    return {"ms_per_step": 1e3 * wall / st["n_steps"], "steps": int(st["n_steps"]),
            "wall_s": wall, "cpu_s": cpu, "cpu_ms_per_step": 1e3 * cpu / st["n_steps"],
            "warm_s": warm, "n_lu": int(st["nlu"])}


def run(sizes=SIZES, repeat=3, linear_solver="auto"):
    """The figures of every size, and ``ratio_200_25``."""
    out = {str(n): run_size(n, repeat, linear_solver) for n in sizes}
    if "25" in out and "200" in out:
        out["ratio_200_25"] = out["200"]["ms_per_step"] / out["25"]["ms_per_step"]
    out["linear_solver"] = linear_solver
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--linear-solver", default="auto", choices=("auto", "dense", "sparse"))
    args = ap.parse_args(argv)
    out = run(args.sizes, args.repeat, args.linear_solver)
    if args.json:
        print(json.dumps(out, indent=1))
        return
    for n in args.sizes:
        r = out[str(n)]
        print(f"N = {n:4d}: {r['steps']:5d} steps, {r['ms_per_step']:8.2f} ms/step, "
              f"{r['wall_s']:7.2f} s (compile/load {r['warm_s']:.1f} s)")
    if "ratio_200_25" in out:
        print(f"ratio 200/25 = {out['ratio_200_25']:.2f}")


if __name__ == "__main__":
    main()
