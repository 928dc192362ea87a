"""Wall time of a wheel-rail run and where it goes, GGL, rtol 1e-5, atol 1e-7, output every
0.01 s, the Jacobian kept over changes of h (``simulate(keep_jacobian=True)``):

- ``--case coach`` (default): the ICE-1 coach (models/ice1_coach.py, bearings adaptation,
  scenario 3: 300 km/h into a 5000 m curve on ERRI B176 low irregularities), 2 s from its
  static balance (the model takes ~100 s to build: its contact table and track frames);
- ``--case bogie``: the MD 530 bogie (models/bogie_on_track.py) at 300 km/h on ERRI B176
  "low" irregularities (wavelengths 3-70 m, faded in over the first 30 m), 3 s. It has no yaw
  damper and hunts at this speed (the flange contact from ~2 s on).

Best of ``--repeat`` runs after one that loads the compiled kernels; the real-time factor is
wall / simulated time. The shares per stage are the integrator's counters times the cost of
one call of each compiled kernel timed alone (residual and iteration matrix: the mean over
``STATES`` states of the run; its LU, dF/dy' and one solve per residual, one per Newton
iteration, at the initial state); the rest (error test, history, output) is the remainder of
the wall time.

    python -m benchmarks.wheelrail_speed [--case coach] [--json] [--repeat 3] [--t-end T]
        [--save PATH] [--no-keep-jacobian] [--linear-solver dense|sparse]

Measured (coach, best of 3, load ~2.6 on 2 cores): wall 13.0 s for 2 s (rtf 6.5); 17274
steps, 3456 rejected (3450 error test), nfev 41031, njev 399, nlu 4773; n = 358, residual
60 us, iteration matrix 4.4 ms (67 residuals), LU 1.25 ms; shares LU 46 %, residual 19 %,
iteration matrix 14 %, rest 22 %; error tests led by the wheelsets' roll and vertical
velocities (v[wheelset_*.wx] 1764, v[wheelset_*.vz] 1346 of 3450).

``--save`` writes the wheel loads and lateral displacements (npz) for a comparison of runs;
the components that led the most error-test failures are listed per body coordinate.
"""

import argparse
import dataclasses
import json
import time

import numpy as np

import fmbs
from fmbs import compiled
from fmbs.formulations import MultibodyDAE
from fmbs.integrate import linsolve
from fmbs.simulate import linear_algebra
from models import bogie_on_track, ice1_coach
from wheelrail import irregularities as ir

SPEED = 300 / 3.6       # [m/s]
OPTIONS = dict(formulation="ggl", rtol=1e-5, atol=1e-7, dt_out=0.01)
CHANNELS = ("force/contact_{k}/wheel_load", "force/contact_{k}/lateral_displacement")
CONTACTS = {"bogie": ("1", "2"), "coach": ("11", "12", "21", "22")}
T_END = {"bogie": 3.0, "coach": 2.0}
STATES = 8  # the run's states at which the residual and iteration matrix are timed


def bogie_case(V=SPEED, seed=12):
    """(finalized System, static-equilibrium q) of the bogie on irregular track at V [m/s]."""
    w_min, w_max = ir.band_from_wavelengths(3.0, 70.0)
    psds = {c: ir.erri_b176(c, "low") for c in ir.COMPONENTS}
    irr = ir.synthesize_rails(psds, 1200.0, 0.25, w_min, w_max, seed=seed)
    ramp = np.clip(irr.s / 30.0, 0.0, 1.0)
    irr = dataclasses.replace(irr, values=irr.values * (ramp * ramp * (3 - 2 * ramp))[:, None])
    system = bogie_on_track.build_model(V=V, rails=irr).finalize()
    return system, fmbs.static_equilibrium(system).q


def coach_case():
    """(finalized System, q0) of the ICE-1 coach, bearings, scenario 3 (300 km/h), with the
    contact model of the scenario runs (validation/ice1_coach.py's CONTACT_MODEL), starting
    in the static balance its preloads give."""
    from validation.ice1_coach import CONTACT_MODEL

    system = ice1_coach.build_model("bearings", scenario_number=3,
                                    contact_model=CONTACT_MODEL).finalize()
    return system, system.q0.copy()


def _best_us(f, n, *args):
    f(*args)
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            f(*args)
        best = min(best, (time.perf_counter() - t0) / n)
    return 1e6 * best


def kernel_costs(system, q0, linear_solver="dense", states=None):
    """Cost [µs] of one residual, one iteration matrix (``jacobian_jit``), one dF/dy'
    (``jacobian_yp_jit``), one LU and one solve with it (``linear_solver``: "dense" or
    "sparse", as ``fmbs.simulate``) of the run's DAE at its initial state; with ``states``
    ((t, q, v) of a run) the residual and the iteration matrix are the mean over those (a
    wheel with two contact points, in a curve, costs more than the centred start)."""
    dae = MultibodyDAE(system, OPTIONS["formulation"])
    y, yp = dae.initial_values(q0, None, 0.0)
    n = y.size
    solver, jac_kernel, jyp_kernel = linear_algebra(linear_solver, dae, 0.0, y, yp, True)
    solver = linsolve.DENSE_LU if solver is None else solver
    out, J = np.zeros(n), solver.matrix(n)
    res = compiled.entry_point(compiled.residual_jit, 0.0, y, yp, dae.args, out)
    jac = compiled.entry_point(jac_kernel, 0.0, y, yp, 1.0, dae.args, J.T)
    jyp = compiled.entry_point(jyp_kernel, 0.0, y, yp, 1.0, dae.args, J.T)
    jac(0.0, y, yp, 1e4, dae.args, J.T)
    fw, iw = solver.work_arrays(n)
    A = J.copy()
    b = np.ones(n)

    def lu():
        A[:] = J
        solver.factor(A, fw, iw)

    def solve():
        b[:] = 1.0
        solver.solve(A, fw, iw, b)

    lu_us = _best_us(lu, 200)
    points = [(0.0, y, yp)] if states is None else [
        (t, *dae.initial_values(q, v, t)) for t, q, v in states]
    residual_us = np.mean([_best_us(res, 200, t, y_, yp_, dae.args, out)
                           for t, y_, yp_ in points])
    jacobian_us = np.mean([_best_us(jac, 10, t, y_, yp_, 1e4, dae.args, J.T)
                           for t, y_, yp_ in points])
    return dict(n=n, residual_us=residual_us, jacobian_us=jacobian_us,
                jacobian_yp_us=_best_us(jyp, 500, 0.0, y, yp, 1e4, dae.args, J.T),
                lu_us=lu_us, solve_us=_best_us(solve, 500),
                residuals_per_jacobian=dae.residuals_per_jacobian())


def run(case="coach", t_end=None, repeat=3, save=None, keep_jacobian=True,
        linear_solver="dense"):
    """The benchmark's figures as a dict (see the module docstring)."""
    t_end = T_END[case] if t_end is None else t_end
    system, q0 = coach_case() if case == "coach" else bogie_case()
    opts = dict(OPTIONS, keep_jacobian=keep_jacobian, linear_solver=linear_solver)
    if case == "coach":  # the coach's own velocity tolerance (ice1_coach.SIMULATION)
        opts["atol_v"] = ice1_coach.SIMULATION["atol_v"]
        opts["ndf"] = ice1_coach.SIMULATION["ndf"]
        opts["jacobian_rate"] = ice1_coach.SIMULATION["jacobian_rate"]
        opts["jacobian_max_age"] = ice1_coach.SIMULATION["jacobian_max_age"]
    fmbs.simulate(system, 0.01, q0=q0, **opts)  # compile or load the kernels
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = fmbs.simulate(system, t_end, q0=q0, **opts)
        wall = time.perf_counter() - t0
        if best is None or wall < best[0]:
            best = (wall, r)
    wall, r = best
    st = r.info["stats"]
    picks = np.linspace(0, len(r.t) - 1, STATES + 1).astype(int)[1:]
    cost = kernel_costs(system, q0, linear_solver,
                        states=[(r.t[i], r.q[i], r.v[i]) for i in picks])
    # one solve per Newton iteration, one residual per iteration (the first: the prediction's)
    shares = {"residual (steps)": st["nfev"] * cost["residual_us"],
              "iteration matrix": st["njev"] * (cost["jacobian_us"]
                                                + keep_jacobian * cost["jacobian_yp_us"]),
              "LU": st["nlu"] * cost["lu_us"], "solves": st["nfev"] * cost["solve_us"]}
    shares = {k: 1e-6 * v for k, v in shares.items()}
    shares["rest"] = wall - sum(shares.values())
    if save:
        np.savez(save, t=r.t, **{c.format(k=k).replace("/", "."): r.channel(c.format(k=k))
                                 for c in CHANNELS for k in CONTACTS[case]})
    leaders = dict(list(st["error_test_components"].items())[:12])
    return dict(case=case, t_end=t_end, keep_jacobian=keep_jacobian,
                linear_solver=linear_solver, wall_s=wall,
                rtf=wall / t_end, stats={k: st[k] for k in (
                    "n_steps", "n_rejected", "n_error_test_failures", "n_newton_failures",
                    "nfev", "njev", "nlu", "nfev_jacobian")},
                kernels=cost, shares_s=shares, error_test_leaders=leaders)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument("--repeat", type=int, default=3, help="timed runs (best counts)")
    parser.add_argument("--case", default="coach", choices=tuple(T_END))
    parser.add_argument("--t-end", type=float, default=None,
                        help="simulated time [s] (coach 2, bogie 3)")
    parser.add_argument("--save", default=None, help="npz of wheel loads and displacements")
    parser.add_argument("--no-keep-jacobian", action="store_true",
                        help="a new Jacobian at every change of h (simulate's default)")
    parser.add_argument("--linear-solver", default="dense",
                        choices=("auto", "dense", "sparse"))
    a = parser.parse_args(argv)
    res = run(a.case, a.t_end, a.repeat, a.save, not a.no_keep_jacobian, a.linear_solver)
    if a.json:
        print(json.dumps(res, indent=1))
        return
    st, k = res["stats"], res["kernels"]
    print(f"{res['case']}, {res['t_end']} s, keep_jacobian={res['keep_jacobian']}: "
          f"wall {res['wall_s']:.2f} s (rtf {res['rtf']:.2f})")
    print("  " + ", ".join(f"{key} {val}" for key, val in st.items()))
    print(f"  n = {k['n']}: residual {k['residual_us']:.1f} us, iteration matrix "
          f"{k['jacobian_us']:.0f} us ({k['residuals_per_jacobian']} residuals), dF/dy' "
          f"{k['jacobian_yp_us']:.1f} us, LU {k['lu_us']:.1f} us")
    for key, val in res["shares_s"].items():
        print(f"  {key:18s} {val:7.2f} s  {100 * val / res['wall_s']:5.1f} %")
    print("  error-test failures led by: " + ", ".join(
        f"{name} {n}" for name, n in res["error_test_leaders"].items()))


if __name__ == "__main__":
    main()
