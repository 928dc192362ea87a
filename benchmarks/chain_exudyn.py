"""Exudyn reference run of the conservative spatial 10-bar chain benchmark.

The problem (built identically in fmbs by the lead):

* N = 10 steel bars, length L = 0.5 m, square cross-section 0.05 x 0.05 m,
  density 7850 kg/m^3, so m = 9.8125 kg; inertia about the CoM in the bar frame
  (bar axis = local x): Ixx = m (b^2 + c^2) / 12, Iyy = Izz = m (L^2 + b^2) / 12.
* z up, gravity 9.81 m/s^2 in -z.
* Joint points P_0 = 0, P_{i+1} = P_i + L (cos a_i, sin a_i, 0), a_i = 0.25 i rad;
  bar i spans P_i -> P_{i+1}, CoM at the midpoint, local x along the bar,
  local z = global z.
* Spherical joints: ground--bar 0 at P_0, bar i-1--bar i at P_i (10 in total).
* At rest at t = 0, simulated on [0, 2] s. The energy
  E = sum 1/2 m |v_c|^2 + 1/2 w^T J w + m g z_c is conserved exactly.

Exudyn set-up chosen (see ``run_exudyn_chain``): Euler-parameter nodes
(``NodeRigidBodyEP``), ``DynamicSolverType.TrapezoidalIndex2`` (Newmark with
beta = 1/4, gamma = 1/2, i.e. the undamped trapezoidal rule, with the joint
constraints imposed on velocity level), fixed step size, modified Newton with
Exudyn's default tolerances and the sparse linear solver (``EigenSparse``).

Why: index-3 generalized-alpha with spectral radius 1 (and the index-3 Newmark
trapezoidal rule) diverge for this chain in Exudyn 1.13.6: the energy error grows
exponentially from t ~ 0.7 s and Newton fails at t ~ 1.0 s, at every step size
tried (1000, 2000, 4000, 8000 steps); with spectral radius 0.99 and 0.999 it fails
likewise (tried at 1000 steps). Index-3 generalized-alpha ran with rho = 0.95 and 0.9,
which is numerical damping. The
index-2 trapezoidal rule is undamped and stable; its price is a drift of the
position-level constraints of O(h^2), which is reported as ``constraint_residual``.
Euler parameters were about 10 % faster than Lie-group rotation vectors
(``NodeRigidBodyRotVecLG``) at the same energy error (the Lie group version has
about 6 % smaller energy error), and ``EigenSparse`` about twice as fast as the
default dense solver for this 110-unknown system.
"""

from __future__ import annotations

import math
import time

import numpy as np

N_BARS = 10
LENGTH = 0.5  # m, bar length
WIDTH = 0.05  # m, side of the square cross-section
DENSITY = 7850.0  # kg/m^3
GRAVITY = 9.81  # m/s^2, acting in -z
T_END = 2.0  # s
ALPHA_STEP = 0.25  # rad, bar i is rotated by ALPHA_STEP * i about z

BAR_MASS = DENSITY * LENGTH * WIDTH * WIDTH  # 9.8125 kg
# inertia about the CoM in the bar frame (local x = bar axis)
BAR_INERTIA = np.diag(
    [
        BAR_MASS * (WIDTH**2 + WIDTH**2) / 12.0,
        BAR_MASS * (LENGTH**2 + WIDTH**2) / 12.0,
        BAR_MASS * (LENGTH**2 + WIDTH**2) / 12.0,
    ]
)
# potential energy scale m g L N (J), used to state relative tolerances
ENERGY_SCALE = BAR_MASS * GRAVITY * LENGTH * N_BARS

SOLVERS = ("trapezoidalIndex2", "generalizedAlpha")
NODE_TYPES = ("EP", "LieGroup")

_HALF_BAR = np.array([0.5 * LENGTH, 0.0, 0.0])  # local position of the bar's end P_{i+1}


# ---------------------------------------------------------------------------
# geometry and energy (independent of Exudyn)
# ---------------------------------------------------------------------------
def joint_points() -> np.ndarray:
    """The joint points P_0 ... P_N in the initial configuration, shape (N+1, 3)."""
    pts = np.zeros((N_BARS + 1, 3))
    for i in range(N_BARS):
        a = ALPHA_STEP * i
        pts[i + 1] = pts[i] + LENGTH * np.array([math.cos(a), math.sin(a), 0.0])
    return pts


def chain_initial_state() -> list[tuple[np.ndarray, np.ndarray]]:
    """Per bar i: (CoM position (3,), rotation matrix (3, 3), body to world).

    The bar's local x axis is along P_{i+1} - P_i, local z is global z, so the
    rotation is about z by ALPHA_STEP * i. All velocities are zero initially.
    """
    pts = joint_points()
    state = []
    for i in range(N_BARS):
        a = ALPHA_STEP * i
        c, s = math.cos(a), math.sin(a)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        state.append((0.5 * (pts[i] + pts[i + 1]), rot))
    return state


def chain_energy(com_pos, com_vel, omega_body) -> np.ndarray:
    """Total energy of the chain.

    Arguments have shape (..., N, 3): CoM positions, CoM velocities (world frame) and
    angular velocities in the body frame. Returns E of shape (...).
    """
    com_pos = np.asarray(com_pos, dtype=float)
    com_vel = np.asarray(com_vel, dtype=float)
    omega_body = np.asarray(omega_body, dtype=float)
    kin_t = 0.5 * BAR_MASS * np.sum(com_vel * com_vel, axis=-1)
    kin_r = 0.5 * np.einsum("...i,ij,...j->...", omega_body, BAR_INERTIA, omega_body)
    pot = BAR_MASS * GRAVITY * com_pos[..., 2]
    return np.sum(kin_t + kin_r + pot, axis=-1)


def _end_points(com_pos, rot):
    """Both end points of every bar: (start, end), each of shape (..., N, 3)."""
    d = np.einsum("...ij,j->...i", rot, _HALF_BAR)
    return com_pos - d, com_pos + d


def joint_residuals(com_pos, rot) -> np.ndarray:
    """Distance between the two copies of every joint point, shape (..., N).

    Entry 0 is |P_0 on bar 0 - ground point|, entry i the gap between the end of
    bar i-1 and the start of bar i.
    """
    start, end = _end_points(np.asarray(com_pos, float), np.asarray(rot, float))
    gaps = np.concatenate([start[..., :1, :], start[..., 1:, :] - end[..., :-1, :]], axis=-2)
    return np.linalg.norm(gaps, axis=-1)


# ---------------------------------------------------------------------------
# Exudyn model
# ---------------------------------------------------------------------------
def _build_model(exu, node_type: str, n_out: int):
    """Create the chain in a fresh SystemContainer; return (SC, mbs, nodes, bodies, sensors)."""
    import exudyn.itemInterface as eii
    from exudyn.rigidBodyUtilities import (
        InertiaTensor2Inertia6D,
        RotationMatrix2EulerParameters,
        RotationMatrix2RotationVector,
    )

    ov = exu.OutputVariableType
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddObject(eii.ObjectGround(visualization=eii.VObjectGround(show=False)))
    m_ground = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0, 0]))
    inertia6d = list(InertiaTensor2Inertia6D(BAR_INERTIA))

    nodes, bodies = [], []
    m_prev_end = m_ground
    for pos, rot in chain_initial_state():
        if node_type == "EP":
            ref = list(pos) + list(RotationMatrix2EulerParameters(rot))
            node = mbs.AddNode(
                eii.NodeRigidBodyEP(
                    referenceCoordinates=ref,
                    initialVelocities=[0.0] * 7,
                    visualization=eii.VNodeRigidBodyEP(show=False),
                )
            )
        elif node_type == "LieGroup":
            ref = list(pos) + list(RotationMatrix2RotationVector(rot))
            node = mbs.AddNode(
                eii.NodeRigidBodyRotVecLG(
                    referenceCoordinates=ref,
                    initialVelocities=[0.0] * 6,
                    visualization=eii.VNodeRigidBodyRotVecLG(show=False),
                )
            )
        else:
            raise ValueError(f"node_type must be one of {NODE_TYPES}, got {node_type!r}")
        body = mbs.AddObject(
            eii.ObjectRigidBody(
                mass=BAR_MASS,
                inertia=inertia6d,
                nodeNumber=node,
                visualization=eii.VObjectRigidBody(show=False),
            )
        )
        m_mass = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=body))
        mbs.AddLoad(
            eii.LoadMassProportional(
                markerNumber=m_mass,
                loadVector=[0.0, 0.0, -GRAVITY],
                visualization=eii.VLoadMassProportional(show=False),
            )
        )
        m_start = mbs.AddMarker(
            eii.MarkerBodyPosition(bodyNumber=body, localPosition=list(-_HALF_BAR))
        )
        m_end = mbs.AddMarker(
            eii.MarkerBodyPosition(bodyNumber=body, localPosition=list(_HALF_BAR))
        )
        mbs.AddObject(
            eii.ObjectJointSpherical(
                markerNumbers=[m_prev_end, m_start],
                visualization=eii.VObjectJointSpherical(show=False),
            )
        )
        m_prev_end = m_end
        nodes.append(node)
        bodies.append(body)

    sensors = []
    if n_out > 0:
        for node in nodes:
            sensors.append(
                [
                    mbs.AddSensor(
                        eii.SensorNode(
                            nodeNumber=node,
                            outputVariableType=var,
                            storeInternal=True,
                            writeToFile=False,
                            fileName="",
                            visualization=eii.VSensorNode(show=False),
                        )
                    )
                    for var in (
                        ov.Position,
                        ov.Velocity,
                        ov.AngularVelocityLocal,
                        ov.RotationMatrix,
                    )
                ]
            )
    mbs.Assemble()
    return sc, mbs, nodes, bodies, sensors


def _simulation_settings(exu, n_steps, t_end, n_out, solver, spectral_radius, linear_solver):
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.numberOfSteps = int(n_steps)
    ti.startTime = 0.0
    ti.endTime = float(t_end)
    ti.verboseMode = 0
    ti.verboseModeFile = 0
    ti.adaptiveStep = False  # fixed step size: n_steps is what is run, Newton failure -> error
    ti.automaticStepSize = False
    # Newton: Exudyn defaults (modified Newton, relTol 1e-8, absTol 1e-10), stated explicitly
    ti.newton.useModifiedNewton = True
    ti.newton.relativeTolerance = 1e-8
    ti.newton.absoluteTolerance = 1e-10
    ga = ti.generalizedAlpha
    ga.computeInitialAccelerations = True
    if solver == "trapezoidalIndex2":
        # SolveDynamic overrides these two for TrapezoidalIndex2 anyway; beta, gamma = 1/4, 1/2
        ga.useNewmark = True
        ga.useIndex2Constraints = True
        ga.newmarkBeta = 0.25
        ga.newmarkGamma = 0.5
        solver_type = exu.DynamicSolverType.TrapezoidalIndex2
    elif solver == "generalizedAlpha":
        ga.useNewmark = False
        ga.useIndex2Constraints = False  # Exudyn's GA only allows index-3 constraints
        ga.spectralRadius = float(spectral_radius)
        solver_type = exu.DynamicSolverType.GeneralizedAlpha
    else:
        raise ValueError(f"solver must be one of {SOLVERS}, got {solver!r}")
    ti.solverType = solver_type

    if linear_solver == "sparse":
        ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    elif linear_solver == "dense":
        ss.linearSolver.solverType = exu.LinearSolverType.EXUdense
    else:
        raise ValueError(f"linear_solver must be 'sparse' or 'dense', got {linear_solver!r}")
    ss.parallel.numberOfThreads = 1

    # no printing, no files, no graphics
    ss.show.computationTime = False
    ss.show.statistics = False
    ss.show.globalTimers = False
    ss.solution.file.write = False
    ss.solution.restart.write = False
    ss.solution.recordImagesInterval = -1.0
    ss.solution.sensors.active = n_out > 0  # sensors store in memory only (writeToFile=False)
    if n_out > 0:
        ss.solution.sensors.writePeriod = float(t_end) / n_out
    return ss, solver_type


def _import_exudyn():
    import exudyn

    return exudyn


def run_exudyn_chain(
    n_steps: int,
    *,
    t_end: float = T_END,
    n_out: int = 200,
    solver: str = "trapezoidalIndex2",
    spectral_radius: float = 1.0,
    node_type: str = "EP",
    linear_solver: str = "sparse",
    repeat: int = 1,
    raise_on_failure: bool = True,
) -> dict:
    """Simulate the chain with Exudyn using ``n_steps`` fixed time steps on [0, t_end].

    solver: "trapezoidalIndex2" (default, the chosen set-up: undamped trapezoidal rule,
        velocity-level constraints) or "generalizedAlpha" (index 3, ``spectral_radius``;
        with spectral radius 1 it diverges at t ~ 1 s for this chain, so it needs
        rho <= 0.95, i.e. numerical damping).
    node_type: "EP" (Euler parameters, default) or "LieGroup" (NodeRigidBodyRotVecLG).
    linear_solver: "sparse" (EigenSparse, default) or "dense" (EXUdense).
    repeat: build and solve this many times, report the smallest ``wall_s`` (the
        results of the repetitions are identical; this only reduces timing noise).
    raise_on_failure: if False, a failed solve returns ``success=False``,
        ``energy_error=inf`` and the history up to the failure instead of raising.

    Energy and joint residuals are evaluated at the output times, which are the steps
    at (or just after) multiples of t_end / n_out, plus t = 0; the states come from
    in-memory node sensors (Position, Velocity, AngularVelocityLocal, RotationMatrix).

    Returns a dict with: wall_s (SolveDynamic only, min over repeats), wall_total_s
    (import-free build + assemble + solve + evaluation of one run), energy_error (J),
    energy_error_rel (energy_error / (m g L N)), constraint_residual (m), tip_position
    (P_N at the final time, (3,)), n_steps, step_size, t (output times), E (energy at t),
    success, t_reached, newton_iterations, jacobian_updates, and the settings used.
    """
    exu = _import_exudyn()
    n_steps = int(n_steps)
    if n_steps < 1:
        raise ValueError("n_steps must be >= 1")
    if n_out < 1:
        raise ValueError("n_out must be >= 1 (the energy history is needed)")
    walls = []
    result = None
    for _ in range(max(1, int(repeat))):
        t_total0 = time.perf_counter()
        _sc, mbs, nodes, bodies, sensors = _build_model(exu, node_type, n_out)
        ss, solver_type = _simulation_settings(
            exu, n_steps, t_end, n_out, solver, spectral_radius, linear_solver
        )
        success, error = True, None
        t0 = time.perf_counter()
        try:
            mbs.SolveDynamic(ss, solverType=solver_type, showHints=False, autoAssemble=False)
        except Exception as exc:  # Exudyn raises SolverError / ExudynError on failure
            success, error = False, exc
        wall = time.perf_counter() - t0
        if not success and raise_on_failure:
            rho_txt = f" (rho={spectral_radius})" if solver == "generalizedAlpha" else ""
            raise RuntimeError(
                f"Exudyn {solver}{rho_txt} failed with n_steps={n_steps}, "
                f"t_reached={mbs.systemData.GetTime():.6g}: {error}"
            ) from error
        walls.append(wall)

        it = mbs.sys["dynamicSolver"].it
        res = _evaluate(exu, mbs, bodies, sensors)
        res.update(
            success=success,
            newton_iterations=int(it.newtonStepsCount),
            jacobian_updates=int(it.newtonJacobiCount),
        )
        if not success:
            res["energy_error_reached"] = res["energy_error"]
            res["energy_error"] = math.inf
            res["error_message"] = str(error)
        res["wall_total_s"] = time.perf_counter() - t_total0
        result = res
    result.update(
        wall_s=min(walls),
        wall_s_all=walls,
        n_steps=n_steps,
        step_size=t_end / n_steps,
        t_end=t_end,
        n_out=n_out,
        solver=solver,
        spectral_radius=spectral_radius if solver == "generalizedAlpha" else None,
        node_type=node_type,
        linear_solver=linear_solver,
    )
    return result


def _evaluate(exu, mbs, bodies, sensors) -> dict:
    """Energy history, joint residuals and final tip position from the sensors."""
    ov = exu.OutputVariableType
    data = [[np.asarray(mbs.GetSensorStoredData(s)) for s in row] for row in sensors]
    t = data[0][0][:, 0]
    pos = np.stack([d[0][:, 1:4] for d in data], axis=1)  # (nt, N, 3)
    vel = np.stack([d[1][:, 1:4] for d in data], axis=1)
    omg = np.stack([d[2][:, 1:4] for d in data], axis=1)
    rot = np.stack([d[3][:, 1:10].reshape(-1, 3, 3) for d in data], axis=1)
    energy = chain_energy(pos, vel, omg)
    # reference energy from the exact initial state (at rest): sum m g z_c = 0 here
    com0 = np.array([p for p, _ in chain_initial_state()])
    e0 = chain_energy(com0, np.zeros_like(com0), np.zeros_like(com0))
    if t[0] != 0.0 or abs(energy[0] - e0) > 1e-9 * ENERGY_SCALE:
        raise RuntimeError("first sensor sample is not the initial state")
    residuals = joint_residuals(pos, rot)  # (nt, N)
    tip = np.asarray(
        mbs.GetObjectOutputBody(bodies[-1], ov.Position, localPosition=list(_HALF_BAR)), float
    )
    energy_error = float(np.max(np.abs(energy - e0)))
    return dict(
        t=t,
        E=energy,
        E0=float(e0),
        energy_error=energy_error,
        energy_error_rel=energy_error / ENERGY_SCALE,
        constraint_residual=float(np.max(residuals)),
        tip_position=tip,
        t_reached=float(mbs.systemData.GetTime()),
    )


# ---------------------------------------------------------------------------
# step count for a target energy error, reference solution
# ---------------------------------------------------------------------------
def exudyn_at_energy_error(
    target: float,
    *,
    t_end: float = T_END,
    n_start: int = 250,
    n_max: int = 1_024_000,
    rel_tol: float = 0.01,
    **run_kwargs,
) -> dict:
    """Smallest n_steps whose energy_error <= target (J).

    Doubling from ``n_start`` until the target is met, then bisection on integers
    between the last failing and the first passing count until they differ by
    <= max(1, rel_tol * n). (The energy error decreases ~ h^2 but not strictly
    monotonically, so this is the smallest count found by the bracketing search.)
    If ``n_start`` already meets the target it is returned without searching below it;
    runs that fail (Newton divergence, e.g. below ~150 steps) count as not meeting it.
    ``run_kwargs`` go to ``run_exudyn_chain`` (e.g. repeat=3, node_type=...).
    Returns that run's dict plus ``tried``: a list of (n_steps, energy_error, wall_s),
    in the order run.
    """
    if target <= 0:
        raise ValueError("target must be positive")
    run_kwargs.setdefault("raise_on_failure", False)
    tried = []
    cache = {}

    def run(n):
        if n not in cache:
            r = run_exudyn_chain(n, t_end=t_end, **run_kwargs)
            cache[n] = r
            tried.append((n, r["energy_error"], r["wall_s"]))
        return cache[n]

    lo, hi = None, int(n_start)
    while run(hi)["energy_error"] > target:
        lo = hi
        hi *= 2
        if hi > n_max:
            raise RuntimeError(f"target {target} J not reached with n_steps <= {n_max}")
    if lo is not None:
        while hi - lo > max(1, int(rel_tol * hi)):
            mid = (lo + hi) // 2
            if run(mid)["energy_error"] <= target:
                hi = mid
            else:
                lo = mid
    best = dict(cache[hi])
    best["tried"] = tried
    best["target"] = target
    return best


def reference_tip_position(n_steps: int = 64_000, *, t_end: float = T_END, **run_kwargs) -> dict:
    """Converged tip position P_N(t_end) from two fine Exudyn runs (n_steps and n_steps/2).

    Returns tip (from n_steps), tip_half (from n_steps // 2), diff = |tip - tip_half|
    (the error estimate of tip_half; tip's own error is ~diff/4 for this 2nd-order
    method), tip_richardson = tip + (tip - tip_half)/3, and both runs' energy errors
    and constraint residuals. Nothing is cached.
    """
    kw = dict(n_out=1)
    kw.update(run_kwargs)
    fine = run_exudyn_chain(n_steps, t_end=t_end, **kw)
    half = run_exudyn_chain(n_steps // 2, t_end=t_end, **kw)
    tip, tip_half = fine["tip_position"], half["tip_position"]
    return dict(
        tip=tip,
        tip_half=tip_half,
        diff=float(np.linalg.norm(tip - tip_half)),
        tip_richardson=tip + (tip - tip_half) / 3.0,
        n_steps=n_steps,
        n_steps_half=n_steps // 2,
        energy_error=fine["energy_error"],
        energy_error_half=half["energy_error"],
        constraint_residual=fine["constraint_residual"],
        constraint_residual_half=half["constraint_residual"],
        wall_s=fine["wall_s"] + half["wall_s"],
    )


def main() -> None:
    import exudyn

    print(f"Exudyn {exudyn.__version__}: {N_BARS}-bar spatial chain, t_end = {T_END} s")
    print("set-up: NodeRigidBodyEP, TrapezoidalIndex2 (Newmark 1/4, 1/2, index-2 constraints),")
    print("        fixed step, modified Newton (relTol 1e-8), EigenSparse; wall = min of 3 runs")
    print(f"energy scale m g L N = {ENERGY_SCALE:.2f} J; E(0) = 0 J")
    header = (
        f"{'n_steps':>8} {'h [s]':>10} {'energy_error [J]':>17} {'rel':>10} "
        f"{'residual [m]':>13} {'Newton it':>10} {'wall_s':>8} {'total_s':>8}"
    )
    print(header)
    for n in (250, 500, 1000, 2000, 4000, 8000):
        r = run_exudyn_chain(n, repeat=3, raise_on_failure=False)
        ok = "" if r["success"] else f"  FAILED at t={r['t_reached']:.3f}"
        print(
            f"{n:8d} {T_END / n:10.2e} {r['energy_error']:17.3e} {r['energy_error_rel']:10.2e} "
            f"{r['constraint_residual']:13.2e} {r['newton_iterations']:10d} "
            f"{r['wall_s']:8.3f} {r['wall_total_s']:8.3f}{ok}"
        )
    ref = reference_tip_position()
    np.set_printoptions(precision=9, suppress=False)
    print(f"reference tip P_{N_BARS}({T_END} s), n_steps = {ref['n_steps']}: {ref['tip']}")
    print(f"  n_steps = {ref['n_steps_half']}: {ref['tip_half']}  |diff| = {ref['diff']:.2e} m")
    print(f"  Richardson: {ref['tip_richardson']}")
    print(
        f"  energy_error (n_out=1) = {ref['energy_error']:.2e} J, "
        f"constraint residual = {ref['constraint_residual']:.2e} m"
    )


if __name__ == "__main__":
    main()
