"""Real-time factor of the 10-car ICE-1 train (issue 18, section 2's last target: a 10-car train
of the coach model runs 10 s of straight track at 200 km/h; report its real-time factor).

The case is models/ice1_train.py (``--cars`` coaches, 13 vehicle bodies and 4 moving track
frames each, couplers between the carbodies) with the coach's integrator options
(ice1_coach.SIMULATION: GGL, rtol 1e-5, atol 1e-7, the velocity tolerances ice1_coach.ATOL_V,
the Jacobian kept over changes of h, output every 10 ms). One run after a 1 ms run that loads
the compiled kernels (numba's cache; not timed); build and finalize are timed apart from the
run. rtf = wall / simulated time; ``machine_load`` is the 1-minute load average at the end (2
shared cores here: a load of 4 roughly halves the speed).

    python -m benchmarks.train --json [--cars 10] [--sim-s 10] [--solver auto|dense|sparse]

Prints ``{"bodies", "cars", "unknowns", "sim_s", "wall_s", "rtf", "steps", "linear_solver",
"build_s", "machine_load"}`` and ``bodies_total``, ``rejected``, ``newton_failures``,
``jacobians``, ``lus`` (the integrator's counters), ``finalize_s``, ``warmup_s``:
``bodies`` the vehicle's (``bodies_total`` all of the system's; the track frames are none),
``unknowns`` the DAE's (q, v, the GGL multipliers), ``linear_solver`` the one used ("auto"
resolved).

Measured (2 shared cores, the load average given):

- 10 cars, the first 2 s, with ice1_coach.SIMULATION's final options (NDF, the kept
  Jacobian renewed at a rate of 0.5 or after 400 steps), load 0.9, one BLAS thread: 44.4 s
  wall, rtf 22, 6405 steps, 1656 rejected, 434 Newton failures, 629 Jacobians, 2485 LUs.
- The same with BDF and the default renewal, the track frames as moving frames (no
  unknowns; 2300 unknowns in all), ice1_coach.ATOL_V (the sleepers at 1e-3 m/s), the
  iteration matrix's colours evaluating only their contacts, load 1.1: 79.1 s wall, rtf 40,
  8167 steps, 2558 rejected, 649 Newton failures, 1058 Jacobians, 4378 LUs; build 17 s,
  finalize 12 s. The figures below are of the 80 driven track-frame bodies before.
- 10 cars, the first 2 s, with ice1_coach.ATOL_V (the sleepers and track frames at 1e-3 m/s,
  load 1.4, one BLAS thread): 155 s wall, rtf 78, 7459 steps, 2205 rejected, 595 Newton
  failures, 934 Jacobians, 3934 LUs. With 1e-5 for all (the figures below): 13475 steps and
  431 s before the LU refactorization.
- 10 cars, 130 + 80 bodies, 4380 unknowns, sparse, the full 10 s (``--sim-s 10``, load 1.0, one
  BLAS thread, 1e-5 m/s for all velocities): 3522 s wall, rtf 352, 171327 steps, 64610 rejected,
  8978 Newton failures, 14993 Jacobians, 88220 LUs (each a refactorization on the last pivots
  where they hold, integrate/sparse_lu.py; the split is not counted). The step rate grows as car
  after car reaches the irregularities (car k at (5 + 26.4 (k - 1)) / 55.6 s): 13475 steps over
  the first 2 s (431 s wall, rtf 216, before the refactorization), 17100 steps per simulated
  second on average over the 10 s, 3.5 times the single coach's: every contact event of one of the
  40 wheelsets sets the step of the whole train.
- 0.2 s (perfect rails): sparse 3.7 s wall, 75 steps (load 3.1); dense 53.9 s, 33 steps
  (load 3.8).
- 1 car, 438 unknowns, 1 s (load 1.9): sparse 5.4 s (3693 steps, 120 Jacobians, 1206 LUs),
  dense 6.8 s (3733 steps, 135 Jacobians, 1173 LUs).
- Kernels at the start (benchmarks.wheelrail_speed.kernel_costs, sparse), 10 cars: residual
  549 us, iteration matrix 46 ms (67 residuals), dF/dy' 10.7 ms, LU 19.0 ms new and 8.3 ms
  refactored (SuperLU: 7.8 ms on the same column order), solve 425 us.
"""

import argparse
import json
import os
import time

import fmbs
from fmbs.formulations import MultibodyDAE
from fmbs.simulate import SPARSE_FROM
from models import ice1_coach as coach
from models import ice1_train

SOLVERS = ("auto", "dense", "sparse")
#: the coach's integrator options (without the run's length and the plots)
OPTIONS = {k: v for k, v in coach.SIMULATION.items() if k not in ("t_end", "plot")}


def unknowns(system):
    """The DAE's unknowns (positions, velocities, the GGL multipliers), as ``fmbs.simulate``
    counts them to choose the linear solver."""
    dae = MultibodyDAE(system, OPTIONS["formulation"])
    return int(dae.initial_values(system.q0, None, 0.0)[0].size)


def run(cars=ice1_train.N_CARS, sim_s=ice1_train.T_END, solver="auto"):
    """The benchmark's figures (module docstring)."""
    if solver not in SOLVERS:
        raise ValueError(f"`solver` must be one of {SOLVERS}, got {solver!r}.")
    if not sim_s > 0:
        raise ValueError(f"`sim_s` must be positive [s], got {sim_s!r}.")
    t0 = time.perf_counter()
    model = ice1_train.build_model(cars, t_end=sim_s)
    t1 = time.perf_counter()
    system = model.finalize()
    t2 = time.perf_counter()
    fmbs.simulate(system, 1e-3, **OPTIONS, linear_solver=solver)   # loads the kernels
    t3 = time.perf_counter()
    r = fmbs.simulate(system, sim_s, **OPTIONS, linear_solver=solver)
    wall = time.perf_counter() - t3
    st = r.info["stats"]
    n = unknowns(system)
    used = solver if solver != "auto" else ("sparse" if n >= SPARSE_FROM else "dense")
    return dict(bodies=len(ice1_train.vehicle_bodies(system)),
                bodies_total=len(system.body_names), cars=cars, unknowns=n,
                sim_s=sim_s, wall_s=round(wall, 2), rtf=round(wall / sim_s, 2),
                steps=int(st["n_steps"]), rejected=int(st["n_rejected"]),
                newton_failures=int(st["n_newton_failures"]), jacobians=int(st["njev"]),
                lus=int(st["nlu"]),
                linear_solver=used, build_s=round(t1 - t0, 2), finalize_s=round(t2 - t1, 2),
                warmup_s=round(t3 - t2, 2), machine_load=round(os.getloadavg()[0], 2))


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m benchmarks.train", description=__doc__.split(
        "\n")[0])
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    ap.add_argument("--cars", type=int, default=ice1_train.N_CARS)
    ap.add_argument("--sim-s", type=float, default=ice1_train.T_END)
    ap.add_argument("--solver", choices=SOLVERS, default="auto")
    a = ap.parse_args(argv)
    res = run(a.cars, a.sim_s, a.solver)
    if a.json:
        print(json.dumps(res))
    else:
        for k, v in res.items():
            print(f"{k:>14}: {v}")


if __name__ == "__main__":
    main()
