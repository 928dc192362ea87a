"""Conservative spatial chain (models/spatial_chain.py: 10 steel bars on spherical joints,
2 s under gravity) in fmbs, both formulations, side by side with Exudyn on the identical chain
(benchmarks/chain_exudyn.py) at equal energy error.

Energy error = max |E(t) − E(0)| over 200 output times (J); Exudyn's step count is searched so
that its energy error matches fmbs's (within 1 %), then the wall times are compared.

    python -m benchmarks.chain_vs_exudyn [--json] [--rtol 1e-6] [--formulation ggl]
"""

import argparse
import json
import time

import numpy as np

from benchmarks import chain_exudyn as ce
from fmbs.rotations import rotation_matrix
from fmbs.simulate import simulate
from models.spatial_chain import LENGTH, N_BARS, build_model

T_END = 2.0


def tip_position(q):
    b = N_BARS - 1
    R = rotation_matrix(q[7 * b + 3:7 * b + 7])
    return q[7 * b:7 * b + 3] + R @ np.array([LENGTH / 2, 0.0, 0.0])


def run_fmbs(formulation, tol, repeat=1):
    system = build_model().finalize()
    simulate(system, 0.01, formulation=formulation, rtol=tol, atol=tol)  # compile / load cache
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = simulate(system, T_END, formulation=formulation, rtol=tol, atol=tol,
                       dt_out=T_END / 200)
        wall = time.perf_counter() - t0
        if best is None or wall < best[0]:
            best = (wall, res)
    wall, res = best
    E = res.channel("system/energy")[:, 2]
    st = res.info["stats"]
    return {"wall_s": wall, "energy_error": float(np.abs(E - E[0]).max()),
            "constraint_residual": float(res.channel("system/constraint_residual").max()),
            "tip_position": tip_position(res.q[-1]).tolist(), "steps": st["n_steps"],
            "rtol": tol, "formulation": formulation}


def run(formulation="ggl", tol=1e-6, repeat=3):
    f = run_fmbs(formulation, tol, repeat)
    e = ce.exudyn_at_energy_error(f["energy_error"], t_end=T_END, repeat=repeat)
    return {"fmbs": f,
            "exudyn": {"wall_s": e["wall_s"], "energy_error": e["energy_error"],
                       "n_steps": e["n_steps"], "constraint_residual": e["constraint_residual"],
                       "tip_position": np.asarray(e["tip_position"]).tolist()},
            "wall_ratio": f["wall_s"] / e["wall_s"]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--formulation", default="ggl", choices=("ggl", "index1"))
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    out = run(args.formulation, args.rtol, args.repeat)
    if args.json:
        print(json.dumps(out, indent=1))
        return
    f, e = out["fmbs"], out["exudyn"]
    print(f"fmbs {f['formulation']} rtol={f['rtol']:g}: {f['steps']} steps, energy error "
          f"{f['energy_error']:.3e} J, constraint residual {f['constraint_residual']:.1e} m, "
          f"{f['wall_s']:.3f} s")
    print(f"Exudyn trapezoidal index 2: {e['n_steps']} steps, energy error "
          f"{e['energy_error']:.3e} J, constraint residual {e['constraint_residual']:.1e} m, "
          f"{e['wall_s']:.3f} s")
    print(f"wall ratio fmbs/Exudyn = {out['wall_ratio']:.2f}")


if __name__ == "__main__":
    main()
