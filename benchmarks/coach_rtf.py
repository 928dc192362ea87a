"""Real-time factor of the ICE-1 coach (issue 16: 10 s of coach running at 300 km/h on irregular
track in at most 10 s of wall time on one core) and where the time goes.

The case is benchmarks/wheelrail_speed.py's coach: models/ice1_coach.py, bearings adaptation,
scenario 3 (300 km/h into a 5000 m curve on ERRI B176 low-level irregularities, the flexible
track of GEARBODIES D4.2 §5.3.3), GGL, rtol 1e-5, atol 1e-7, the Jacobian kept over changes
of h. Best of ``--repeat`` runs after one that loads the compiled kernels; rtf = wall /
simulated time. The profile is each stage's share of the wall time: the integrator's counters
times the cost of one call of each compiled kernel timed alone (residual, iteration matrix,
LU), the rest (solves, error test, history, output) the remainder.

    python -m benchmarks.coach_rtf [--json] [--repeat 2] [--t-end 10] [--linear-solver sparse]

Prints ``{"sim_s": 10, "wall_s": ..., "rtf": ..., "steps": ..., "profile": {stage: share}}``.
"""

import argparse
import json

from benchmarks import wheelrail_speed

SIM_S = 10.0


def profile(shares_s, wall_s):
    """{stage: share of the wall time} from the seconds per stage (the remainder under
    "rest" already), rounded to 3 digits."""
    if not wall_s > 0:
        raise ValueError(f"`wall_s` must be positive, got {wall_s!r}.")
    return {k: round(v / wall_s, 3) for k, v in shares_s.items()}


def run(t_end=SIM_S, repeat=2, linear_solver="sparse"):
    """The benchmark's figures (module docstring)."""
    r = wheelrail_speed.run("coach", t_end=t_end, repeat=repeat, linear_solver=linear_solver)
    return dict(sim_s=t_end, linear_solver=linear_solver, wall_s=round(r["wall_s"], 2),
                rtf=round(r["rtf"], 2),
                steps=r["stats"]["n_steps"], rejected=r["stats"]["n_rejected"],
                profile=profile(r["shares_s"], r["wall_s"]), kernels_us={
                    k: round(v, 1) for k, v in r["kernels"].items() if k.endswith("_us")},
                unknowns=r["kernels"]["n"])


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m benchmarks.coach_rtf",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument("--repeat", type=int, default=2, help="timed runs (best is kept)")
    parser.add_argument("--t-end", type=float, default=SIM_S, help="simulated time [s]")
    parser.add_argument("--linear-solver", default="sparse", choices=("dense", "sparse"),
                        help="the iteration matrix's LU (simulate's option)")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error("--repeat must be at least 1")
    if not args.t_end > 0:
        parser.error("--t-end must be positive")
    res = run(args.t_end, args.repeat, args.linear_solver)
    if args.json:
        print(json.dumps(res))
        return
    print(f"ICE-1 coach, {res['sim_s']:g} s at 300 km/h: wall {res['wall_s']:.1f} s, "
          f"rtf {res['rtf']:.2f} (target <= 1), {res['steps']} steps "
          f"({res['rejected']} rejected), {res['unknowns']} unknowns")
    for stage, share in res["profile"].items():
        print(f"  {stage:18s} {100 * share:5.1f} %")


if __name__ == "__main__":
    main()
