"""Andrews' squeezer in minimal coordinates (the Test Set's 27-unknown index-1 DAE) through
fmbs's BDF alone, side by side with CasADi's IDAS (SUNDIALS) on the same equations
(validation/andrews_minimal.py), same tolerances, same error test (all components).

    python -m benchmarks.andrews_vs_idas [--json] [--repeat 3]

Wall times are the best of ``repeat`` runs of the integration alone (model set-up excluded for
both; IDAS's integrator object is built before timing).
"""

import argparse
import json
import time

import numpy as np

from fmbs.integrate import solve_dae
from validation import andrews_minimal as am

TOLERANCES = (1e-6, 1e-8, 1e-10)


def run_fmbs(tol, p, repeat=1):
    y0, yp0 = am.initial_values(p)
    pv = am.parameter_vector(p)
    out = np.empty(27)

    def fun(t, y, yp):
        am.residual_jit(t, y, yp, pv, out)
        return out.copy()

    fun(0.0, y0, yp0)  # compile
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        sol = solve_dae(fun, (0.0, am.T_END), y0, yp0, rtol=tol, atol=tol)
        best = min(best, time.perf_counter() - t0)
    q = sol.y[-1, :7]
    return {"scd": am.scd(q, p["q_ref"]), "wall_s": best, "steps": sol.stats["n_steps"],
            "nfev": sol.stats["nfev"], "njev": sol.stats["njev"], "status": sol.status}


def run(tolerances=TOLERANCES, repeat=3):
    p = am.load_parameters()
    out = {}
    for tol in tolerances:
        f = run_fmbs(tol, p, repeat)
        idas = min((am.run_idas(tol, tol, p) for _ in range(repeat)), key=lambda r: r["wall_s"])
        out[f"{tol:.0e}"] = {
            "fmbs": f,
            "idas": {"scd": idas["scd"], "wall_s": idas["wall_s"],
                     "steps": idas["stats"].get("nsteps"), "nfev": idas["stats"].get("nfevals")},
            "wall_ratio": f["wall_s"] / idas["wall_s"],
        }
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    out = run(repeat=args.repeat)
    if args.json:
        print(json.dumps({k: {"fmbs": {"scd": v["fmbs"]["scd"], "wall_s": v["fmbs"]["wall_s"]},
                              "idas": {"scd": v["idas"]["scd"], "wall_s": v["idas"]["wall_s"]},
                              "wall_ratio": v["wall_ratio"]} for k, v in out.items()},
                         indent=1))
        return
    print(f"{'tol':>7s} | {'fmbs scd':>8s} {'steps':>6s} {'nfev':>6s} {'wall s':>8s} | "
          f"{'IDAS scd':>8s} {'steps':>6s} {'nfev':>6s} {'wall s':>8s} | ratio")
    for tol, v in out.items():
        f, i = v["fmbs"], v["idas"]
        print(f"{tol:>7s} | {f['scd']:8.2f} {f['steps']:6d} {f['nfev']:6d} {f['wall_s']:8.4f} | "
              f"{i['scd']:8.2f} {str(i['steps']):>6s} {str(i['nfev']):>6s} {i['wall_s']:8.4f} | "
              f"{v['wall_ratio']:.2f}")


if __name__ == "__main__":
    main()
