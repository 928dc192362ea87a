"""Real-time factor of the ICE-1 coach (issue 16: 10 s of coach running at 300 km/h on irregular
track in at most 10 s of wall time on one core) and where the time goes.

The case is benchmarks/wheelrail_speed.py's coach: models/ice1_coach.py, bearings adaptation,
scenario 3 (300 km/h into a 5000 m curve on ERRI B176 low-level irregularities, the flexible
track of GEARBODIES D4.2 §5.3.3), GGL, rtol 1e-5, atol 1e-7, the Jacobian kept over changes
of h. Best of ``--repeat`` runs after one that loads the compiled kernels; rtf = wall /
simulated time. The profile is each stage's share of the wall time: the integrator's counters
times the cost of one call of each compiled kernel timed alone (residual, iteration matrix,
LU), the rest (solves, error test, history, output) the remainder.

    OPENBLAS_NUM_THREADS=1 python -m benchmarks.coach_rtf [--json] [--repeat 2] [--t-end 10]
        [--linear-solver dense] [--windows WIDTH]

(one BLAS thread: the issue's "on one core"; two processes with two threads each on the 2
cores made one LU 107 ms instead of 1.6 ms). Prints ``{"sim_s": 10, "wall_s": ..., "rtf":
..., "steps": ..., "profile": {stage: share}}``; ``--windows 0.5`` prints instead the
integrator's counters per 0.5 s and the components that limit h (`windows`).

The contact model is that of the scenario runs (validation/ice1_coach.py's CONTACT_MODEL),
the velocity tolerances the coach's (ice1_coach.ATOL_V: 1e-3 m/s for the sleepers, 1e-5 for
the vehicle). Measured on a quiet machine, one BLAS thread, dense LU, best of 2 after the
loading run:

| version | wall | rtf | steps | rejected | n | residual | iter. matrix | LU | rest |
| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |
| and Jacobian 0.5 / 400 | 8.1 s | 0.81 | 20 945 | 1 852 | 230 | 52 % | 13 % | 5 % | 23 % |
| and NDF | 11.3 s | 1.13 | 20 696 | 1 896 | 230 | 37 % | 33 % | 10 % | 17 % |
| moving frames, local contacts | 14.1 s | 1.41 | 28 150 | 2 962 | 230 | 40 % | 33 % | 12 % | 10 % |
| moving track frames | 17.8 s | 1.78 | 28 208 | 2 962 | 230 | – | – | – | – |
| driven track frames | 23.0 s | 2.3 | 25 960 | 2 575 | 438 | 19 % | 20 % | 36 % | 18 % |

(n: unknowns; local contacts: the iteration matrix's colours evaluate only the contacts on
their bodies; NDF: ``simulate(ndf=True)``; Jacobian 0.5 / 400: ``jacobian_rate=0.5,
jacobian_max_age=400``, ice1_coach.SIMULATION's options.)
(solves 4–7 %). Kernels over 8 states of the run (the first rows; the last row's at the
centred start): residual 86–88 us, of which the four wheel-rail contacts about 80 % (the roll
table's gap searches most of it), iteration matrix 5.0 ms, dense LU 0.31 ms (1.63 ms for 438
unknowns), solve 12 us. A wheelset's roll velocity leads the error test (docs/ice1_coach.md,
"Speed").
"""

import argparse
import json
import re

import numpy as np

from benchmarks import wheelrail_speed
from fmbs import compiled
from fmbs.formulations import MultibodyDAE
from fmbs.integrate import bdf
from fmbs.integrate.stepper import BDF
from fmbs.simulate import linear_algebra, velocity_tolerances
from models import ice1_coach

SIM_S = 10.0


def profile(shares_s, wall_s):
    """{stage: share of the wall time} from the seconds per stage (the remainder under
    "rest" already), rounded to 3 digits."""
    if not wall_s > 0:
        raise ValueError(f"`wall_s` must be positive, got {wall_s!r}.")
    return {k: round(v / wall_s, 3) for k, v in shares_s.items()}


def run(t_end=SIM_S, repeat=2, linear_solver="dense"):
    """The benchmark's figures (module docstring)."""
    r = wheelrail_speed.run("coach", t_end=t_end, repeat=repeat, linear_solver=linear_solver)
    return dict(sim_s=t_end, linear_solver=linear_solver, wall_s=round(r["wall_s"], 2),
                rtf=round(r["rtf"], 2),
                steps=r["stats"]["n_steps"], rejected=r["stats"]["n_rejected"],
                profile=profile(r["shares_s"], r["wall_s"]), kernels_us={
                    k: round(v, 1) for k, v in r["kernels"].items() if k.endswith("_us")},
                unknowns=r["kernels"]["n"])


def _group(name):
    """A component's name with the wheelset/sleeper/bogie number as ``*``."""
    return re.sub(r"_\d+([.\]])", r"_*\1", name)


def windows(t_end=SIM_S, width=0.5, linear_solver="dense"):
    """The integrator's counters per window of ``width`` [s], stepping the BDF one accepted
    step at a time with the coach's options: steps, error-test and Newton failures, LUs,
    the median h and, grouped over wheelsets, sleepers and bogies, the components with the
    largest weighted error of the accepted steps (those that limit h) and of the failed
    error tests."""
    system, q0 = wheelrail_speed.coach_case()
    dae = MultibodyDAE(system, "ggl")
    y0, yp0 = dae.initial_values(q0, None, 0.0)
    names = [_group(n) for n in dae.component_names()]
    solver, jac, jac_yp = linear_algebra(linear_solver, dae, 0.0, y0, yp0, True)
    opts = ice1_coach.SIMULATION
    atol_v = velocity_tolerances(system, opts["atol"], opts["atol_v"])
    bdf_ = BDF(compiled.residual_jit, 0.0, y0, yp0, t_end, rtol=opts["rtol"],
               atol=dae.absolute_tolerances(opts["atol"], y0, atol_v), jac=jac,
               jac_yp=jac_yp, error_scale=dae.error_scale(),
               index2=dae.index2_mask(), jitted=True, args=dae.args, linear_solver=solver,
               ndf=opts["ndf"], jacobian_rate=opts["jacobian_rate"],
               jacobian_max_age=opts["jacobian_max_age"])
    n = y0.size
    buf = (np.empty(1), np.empty((1, n)), np.empty((1, n)),
           np.empty((1, bdf.N_COUNTERS), dtype=np.int64))
    out, rows, lead, etf0, c0 = [], [], {}, np.zeros(n), bdf_.counters()
    while bdf_.status == "running" and bdf_.advance(None, *buf, max_steps=1):
        rows.append(bdf_.fs[bdf.F_H_USED])
        err = np.abs(bdf_.wk[bdf.W_D] * bdf_.wk[bdf.W_ERR_W])
        lead[names[int(np.argmax(err))]] = lead.get(names[int(np.argmax(err))], 0) + 1
        if bdf_.t >= width * (len(out) + 1) - 1e-12 or bdf_.status != "running":
            c, etf = bdf_.counters(), bdf_.wk[bdf.W_ETF].copy()
            failed = {}
            for i in np.flatnonzero(etf - etf0):
                failed[names[i]] = failed.get(names[i], 0) + int(etf[i] - etf0[i])
            dc = dict(zip(bdf.COUNTER_NAMES, (int(v) for v in c - c0)))
            out.append(dict(t=round(width * len(out), 6), **dc, h_median=float(np.median(rows)),
                            limiting=dict(sorted(lead.items(), key=lambda kv: -kv[1])[:3]),
                            error_tests=dict(sorted(failed.items(), key=lambda kv: -kv[1])[:3])))
            rows, lead, etf0, c0 = [], {}, etf, c
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m benchmarks.coach_rtf",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument("--repeat", type=int, default=2, help="timed runs (best is kept)")
    parser.add_argument("--t-end", type=float, default=SIM_S, help="simulated time [s]")
    parser.add_argument("--linear-solver", default="dense", choices=("dense", "sparse"),
                        help="the iteration matrix's LU (simulate's option)")
    parser.add_argument("--windows", type=float, default=None, metavar="WIDTH",
                        help="the counters per window of WIDTH seconds instead (`windows`)")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error("--repeat must be at least 1")
    if not args.t_end > 0:
        parser.error("--t-end must be positive")
    if args.windows is not None:
        if not args.windows > 0:
            parser.error("--windows must be positive")
        for w in windows(args.t_end, args.windows, args.linear_solver):
            print(json.dumps(w))
        return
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
