"""Time simulation of a System: the multibody DAE through the BDF integrator into Results.

``simulate(system, t_end, ...)`` builds the residual of the chosen formulation
(formulations.py), integrates it with the variable-order BDF (integrate/bdf.py), evaluates the
output channels at every stored point and streams them to HDF5 when ``out`` is given, so a
killed run keeps what it computed (DESIGN.md, decision 7; recording.py). Only a finished run
replaces the file at ``out``: a failed or interrupted one is kept beside it as
``<stem>.failed.h5`` or ``<stem>.interrupted.h5`` (fmbs/writer.py, "File names").
"""

import fnmatch
import numbers
import time
import warnings
from collections.abc import Mapping
from types import SimpleNamespace

import numpy as np

from . import compiled as kernels
from . import warmup
from .forces.friction import self_locking_message, zone_tolerance_warnings
from .formulations import MultibodyDAE
from .integrate import Event, solve_dae_jit
from .integrate.sparse_lu import sparse_lu
from .jacobian_coo import coo_pattern, jacobian_coo_jit, jacobian_yp_coo_jit
from .recording import Recording, Terminated, sigterm_stops
from .switching import Switches

LINEAR_SOLVERS = ("auto", "dense", "sparse")
#: ``linear_solver="auto"`` is "sparse" from this many DAE unknowns on (the crossover measured
#: on the spatial chain, see ``simulate``'s ``linear_solver``).
SPARSE_FROM = 500


class SimulationError(RuntimeError):
    """The integration failed; ``results`` holds everything computed up to the failure and
    ``path`` the file they are in (``<out stem>.failed.h5``; None without ``out``)."""

    def __init__(self, message, results, path=None):
        super().__init__(message)
        self.results = results
        self.path = path


class SimulationInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped ``simulate``: ``results`` holds every point computed until then (None
    if it came before the first) and ``path`` their file (``<out stem>.interrupted.h5``;
    None without ``out``). A KeyboardInterrupt, so code that stops on those still does."""

    def __init__(self, message, results, path=None):
        super().__init__(message)
        self.results = results
        self.path = path


def output_times(t0, t_end, dt_out):
    """The output times t0, t0 + dt_out, ... ending exactly at ``t_end`` [s].

    A multiple of ``dt_out`` within 1e-9 dt_out of ``t_end`` (0.3 = 3 × 0.1 in floating point
    is 0.30000000000000004) is ``t_end`` itself; otherwise ``t_end`` is appended.
    """
    n = int(np.floor((t_end - t0) / dt_out + 1e-9))
    t_eval = t0 + dt_out * np.arange(n + 1)
    if t_end - t_eval[-1] > 1e-9 * dt_out:
        return np.append(t_eval, t_end)
    t_eval[-1] = t_end
    return t_eval


def _positive(name, value, unit, allow_inf=False):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not value > 0 or (
            not allow_inf and not np.isfinite(value)):
        kind = "a positive number" if allow_inf else "a positive finite number"
        raise ValueError(f"`{name}` must be {kind}{unit}, got {value!r}.")
    return float(value)


def check_options(t_end, *, formulation="ggl", rtol=1e-6, atol=1e-6, t0=0.0, dt_out=None,
                  max_step=np.inf, first_step=None, max_order=5, atol_v=None):
    """Check the options of ``simulate`` before anything runs or is written; returns the
    output times (None for every accepted step). Raises ValueError naming the argument."""
    if formulation not in ("ggl", "index1"):
        raise ValueError(f"`formulation` must be 'ggl' or 'index1', got {formulation!r}.")
    if isinstance(t0, bool) or not isinstance(t0, numbers.Real) or not np.isfinite(t0):
        raise ValueError(f"`t0` must be a finite number [s], got {t0!r}.")
    if (isinstance(t_end, bool) or not isinstance(t_end, numbers.Real)
            or not np.isfinite(t_end) or t_end <= t0):
        raise ValueError(f"`t_end` must be a finite number > t0 = {t0} s, got {t_end!r}.")
    _positive("rtol", rtol, "")
    if isinstance(atol, bool) or not isinstance(atol, numbers.Real) or not (
            np.isfinite(atol) and atol > 0):
        raise ValueError(f"`atol` must be positive and finite, one number for all positions "
                         f"and velocities (per body: `atol_v`), got {atol!r}.")
    if isinstance(atol_v, Mapping):
        if not atol_v:
            raise ValueError("`atol_v` is an empty mapping; give body-name patterns and their "
                             "velocity tolerances [m/s, rad/s], or one number.")
        for pattern, value in atol_v.items():
            if not isinstance(pattern, str) or not pattern:
                raise ValueError(f"`atol_v`: the keys are body-name patterns (strings), got "
                                 f"{pattern!r}.")
            _positive(f"atol_v[{pattern!r}]", value, " [m/s, rad/s]")
    elif atol_v is not None:
        _positive("atol_v", atol_v, " [m/s, rad/s]")
    _positive("max_step", max_step, " [s]", allow_inf=True)
    if first_step is not None:
        _positive("first_step", first_step, " [s]")
    if isinstance(max_order, bool) or not isinstance(max_order, numbers.Integral) or not (
            1 <= max_order <= 5):
        raise ValueError(f"`max_order` must be an integer in 1..5, got {max_order!r}.")
    if dt_out is None:
        return None
    dt_out = _positive("dt_out", dt_out, " [s]")
    if (t_end - t0) / dt_out > 1e8:
        raise ValueError(f"`dt_out` = {dt_out} s gives more than 1e8 output points over "
                         f"{t_end - t0} s.")
    return output_times(float(t0), float(t_end), dt_out)


def velocity_tolerances(system, atol, atol_v):
    """``atol_v`` of ``simulate`` for ``system``: None or a number as given, a mapping as the
    array of the velocity coordinates' tolerances [m/s, rad/s] (in the order of
    ``system.coordinate_names()["v"]``, modal velocities with their body): each takes the
    value of the last pattern (fnmatch) its body's name matches, as in ``{"*": 1e-5,
    "sleeper_*": 1e-3}``, ``atol`` if none does.
    Patterns that match no body are ignored, so that the variants of a model share one
    mapping (the ICE-1 coach's trailing arms exist in one adaptation only)."""
    if not isinstance(atol_v, Mapping):
        return atol_v
    bodies = [name.rsplit(".", 1)[0] for name in system.coordinate_names()["v"]]
    names = list(dict.fromkeys(bodies))
    values = {}
    for name in names:
        match = next((p for p in reversed(atol_v) if fnmatch.fnmatchcase(name, p)), None)
        values[name] = float(atol if match is None else atol_v[match])
    return np.array([values[b] for b in bodies])


def simulate(system, t_end, *, formulation="ggl", rtol=1e-6, atol=1e-6, atol_v=None, q0=None,
             v0=None, t0=0.0, dt_out=None, accelerations=False, multipliers=False, out=None,
             progress=False, max_step=np.inf, first_step=None, max_order=5, events=(),
             keep_jacobian=False, jacobian_rate=None, jacobian_max_age=None,
             linear_solver="auto", ndf=False, raise_on_failure=True):
    """Integrate ``system`` from ``t0`` to ``t_end`` [s].

    Parameters
    ----------
    formulation : "ggl" (stabilised index 2) or "index1" (acceleration level + projection).
    rtol, atol : tolerances of the error test on positions and velocities.
    atol_v : absolute tolerance of the velocities [m/s, rad/s] (default ``atol``), or a
        mapping from body-name patterns (fnmatch) to the tolerances of those bodies'
        velocities, the last matching pattern counting (``{"*": 1e-5, "sleeper_*": 1e-3}``),
        ``atol`` for bodies matched by none (`velocity_tolerances`). A stiff
        light body (the ICE-1 coach's 300 kg sleepers on their pads and the Hertz contact,
        about 550 Hz) has a velocity error ω times its displacement error: one ``atol`` for
        both holds that mode's motion ω times tighter than the positions. Measured on the
        coach (0.5 s at 300 km/h, rtol 1e-5, atol 1e-7): atol_v 1e-5 takes 2153 steps
        against 4724, its primary spring forces within 35 N (0.7 % of their range) of a run
        at rtol 1e-7, atol 1e-9; atol_v 1e-4 takes 1199 steps but is 427 N (8 %) off. Its
        mapping (models/ice1_coach.py's ATOL_V: 1e-3 for the sleepers only) takes 2561 steps
        for 1 s (BDF) against 5794 with 1e-5 for all (the track frames then driven bodies),
        the primary spring forces' RMS error 0.9 % of their σ against 0.8 %
        (docs/ice1_coach.md, "Speed").
    q0, v0 : initial state (default: the consistent state assembled by finalize()).
    dt_out : output interval [s]; None stores every accepted step.
    accelerations, multipliers : include accelerations / multipliers in the error test.
    out : path of an HDF5 file to stream the results to.
    progress : show a progress bar (tqdm).
    max_step : largest step [s]. A sticking joint under a constant load takes steps that grow
        tenfold per step; the switched friction of ``Switches`` ends its segments at the breaks
        of the loads' time functions (fmbs.timefn) meanwhile, so a pulse of smooth steps or a
        tabulated load is seen. A load of another form (a user force of t) with a feature
        shorter than the stick phase needs ``max_step`` below half that feature's duration.
    max_order : highest BDF order (1-5). Orders 3-5 are not A-stable: their stability regions
        miss part of the imaginary axis, so lightly damped high-frequency modes (flexible
        bodies, stiff chains) can force very small steps; ``max_order=2`` (A-stable) is then
        much faster (Hairer & Wanner, *Solving ODEs II*, §V.2).
    keep_jacobian : keep the Jacobian over changes of the step size: a new h only re-forms
        ``J + (cj' - cj) dF/dy'`` and refactors; a new Jacobian comes when Newton fails or
        converges slowly with it, or after 51 steps (`integrate.stepper.BDF`, ``jac_yp``).
        Measured: 3.3x faster on the ICE-1 coach at 300 km/h (benchmarks/wheelrail_speed.py),
        not faster on the spatial chain and Andrews' squeezer (small systems whose Jacobian
        is cheap and goes stale fast); hence off by default.
    jacobian_rate : with ``keep_jacobian``, the contraction rate of Newton's iteration above
        which the kept Jacobian is evaluated anew (in (0, 1); default 0.2, which Andrews'
        squeezer needs: 0.3 failed there at h = 1e-17). A model whose Newton iterations
        converge with an older Jacobian can take a higher one: the ICE-1 coach at 300 km/h
        takes 0.5 (``ice1_coach.SIMULATION``), its Jacobians are a third of its time.
    jacobian_max_age : with ``keep_jacobian``, the accepted steps after which the kept
        Jacobian is evaluated anew (an integer ≥ 1; default 51, CVODE's MSBJ). The rate
        rule above renews a Jacobian that has gone stale, so a model whose Jacobian stays
        good can take more: the coach takes 400 (with 0.5: 260 instead of 740 Jacobians
        over 10 s at 300 km/h, the same steps). Not for every model: the conservative
        pendulum of the tests fails with both (at h = 3e-16 s), with 0.5 alone it takes
        1.8 times the steps.
    linear_solver : "auto" (default), "dense" or "sparse". "dense": LAPACK's LU of the dense
        iteration matrix (compiled.jacobian_jit); "sparse": the matrix as a list of entries
        (jacobian_coo.py) and the sparse LU of integrate/sparse_lu.py, in a minimum-degree
        order of its pattern at the start; equal matrices, the same solution to rounding, and
        O(entries) work per matrix and solve instead of O(n³) and O(n²). "auto": "sparse" from
        `SPARSE_FROM` = 500 DAE unknowns on. Measured on the GGL spatial chain (20 unknowns
        a bar), 1 s, CPU seconds dense / sparse: 0.21 / 0.26 at 10 bars, 0.40 / 0.42 at 15,
        0.47 / 0.47 at 20, 0.83 / 0.60 at 25; at 200 bars 414 s / 19 s wall on a loaded
        machine (sparse: 4.6 s CPU). The ICE-1 coach (438 unknowns, 6 % of the entries):
        0.25 s in 1.24 s dense, 1.28 s sparse (benchmarks/wheelrail_speed.py), so it stays
        dense.
    ndf : the numerical differentiation formulas of Shampine & Reichelt (1997, the
        ``kappa`` of their Table 1; MATLAB's ode15s and scipy's BDF take them by default)
        instead of the plain BDF: smaller error constants at orders 1–4 for a little of the
        stability angle (order 2: 90° to 85°). Measured on the ICE-1 coach at 300 km/h
        (benchmarks/coach_rtf.py, 10 s): 20 696 steps against 28 150, the primary spring and
        trailing-arm bushing forces as close to a run at rtol 1e-7, atol 1e-9 as with BDF
        (docs/ice1_coach.md, "Speed").
    events : ``fmbs.Event(fun, terminal=False, direction=0)`` objects with
        ``fun(t, q, v, lam) -> float``; zero crossings are located on the dense output and
        listed in ``results.info["events"]`` (a terminal one ends the run there).

    Returns ``Results``; on failure raises ``SimulationError`` (with the partial results)
    unless ``raise_on_failure`` is False, in which case results.info["status"] == "failed".
    """
    t_eval = check_options(t_end, formulation=formulation, rtol=rtol, atol=atol, t0=t0,
                           dt_out=dt_out, max_step=max_step, first_step=first_step,
                           max_order=max_order, atol_v=atol_v)
    atol_v_values = velocity_tolerances(system, atol, atol_v)
    for name, value in (("keep_jacobian", keep_jacobian), ("ndf", ndf)):
        if not isinstance(value, bool):
            raise TypeError(f"`{name}` must be True or False, got {value!r}.")
    if jacobian_rate is not None and (
            isinstance(jacobian_rate, bool) or not isinstance(jacobian_rate, numbers.Real)
            or not 0.0 < jacobian_rate < 1.0):
        raise ValueError(f"`jacobian_rate` must be a number in (0, 1) (Newton's contraction "
                         f"rate), got {jacobian_rate!r}.")
    if jacobian_max_age is not None and (
            isinstance(jacobian_max_age, bool)
            or not isinstance(jacobian_max_age, numbers.Integral) or jacobian_max_age < 1):
        raise ValueError(f"`jacobian_max_age` must be an integer >= 1 (accepted steps), got "
                         f"{jacobian_max_age!r}.")
    if not isinstance(linear_solver, str) or linear_solver not in LINEAR_SOLVERS:
        raise ValueError(f"`linear_solver` must be one of {LINEAR_SOLVERS}, got "
                         f"{linear_solver!r}.")
    for k, ev in enumerate(events):
        if not isinstance(ev, Event):
            raise TypeError(f"events[{k}] must be an fmbs.Event, got {type(ev).__name__}.")
    recording = Recording(system, out=out, progress=progress, t0=t0, t_end=t_end, info={
        "model": system.name,
        "formulation": formulation,
        "rtol": rtol,
        "atol": atol,
        "atol_v": (atol if atol_v is None else
                   {k: float(v) for k, v in atol_v.items()} if isinstance(atol_v, Mapping)
                   else atol_v),
        "error_test": {"accelerations": accelerations, "multipliers": multipliers},
        "ndf": ndf,
        "jacobian_rate": jacobian_rate,
        "jacobian_max_age": jacobian_max_age,
        "flexible_bodies": {b.name: b.data.signature() for b in system.model.bodies.values()
                            if hasattr(b, "data") and hasattr(b.data, "signature")},
    })
    try:
        with sigterm_stops(recording):
            sol, wall = _simulate(system, t_end, t_eval, recording, formulation=formulation,
                                  rtol=rtol, atol=atol, atol_v=atol_v_values, q0=q0, v0=v0,
                                  t0=t0, accelerations=accelerations, multipliers=multipliers,
                                  progress=progress, max_step=max_step, first_step=first_step,
                                  max_order=max_order, events=events,
                                  keep_jacobian=keep_jacobian, linear_solver=linear_solver,
                                  ndf=ndf, jacobian_rate=jacobian_rate,
                                  jacobian_max_age=jacobian_max_age)
    except KeyboardInterrupt as exc:
        at = "before the first output point" if recording.t_last is None else (
            f"at t = {recording.t_last:.6g} s")
        cause = "SIGTERM" if isinstance(exc, Terminated) else "KeyboardInterrupt"
        message = f"interrupted ({cause}) {at}"
        results, path = recording.finish("interrupted", message)
        raise SimulationInterrupted(f"simulation of '{system.name}' {message}", results,
                                    path) from exc
    except Exception as exc:  # a model function or an output channel raised: keep the points
        recording.finish("failed", f"{type(exc).__name__}: {exc}")
        raise
    stats = dict(sol.stats)
    stats["wall_s"] = wall
    results, path = recording.finish("finished" if sol.success else "failed", sol.message,
                                     stats=stats,
                                     events=[np.asarray(te).tolist() for te in sol.t_events])
    if results.info["status"] != "finished" and raise_on_failure:
        raise SimulationError(f"simulation of '{system.name}' failed: "
                              f"{results.info['message']}", results, path)
    return results


def _simulate(system, t_end, t_eval, recording, *, formulation, rtol, atol, atol_v, q0, v0, t0,
              accelerations, multipliers, progress, max_step, first_step, max_order, events,
              keep_jacobian, linear_solver, ndf, jacobian_rate, jacobian_max_age):
    """The integration of ``simulate``, every stored point into ``recording``; returns the
    solution and the wall time [s]."""
    switches = (Switches(system) if system.switched_friction or system.unilateral_rows
                else None)
    # the run's state (system.SwitchState), shared by its DAEs and the recorder; the results
    # of a switched run hold every stick row's multiplier (0 while slipping)
    state = (system.state() if switches is None
             else switches.state.with_rows(switches.layout))
    dae = MultibodyDAE(system, formulation, accelerations=accelerations,
                       multipliers=multipliers, state=state)
    y0, yp0 = dae.initial_values(q0, v0, t0)
    for msg in zone_tolerance_warnings(system, rtol, atol if atol_v is None else atol_v,
                                       dae.unpack(y0)[1]):
        warnings.warn(msg, RuntimeWarning, stacklevel=3)
    info = recording.start(state)
    store_point = recording.store_point

    def store(t, y, yp):
        store_point(t, *dae.unpack(y))

    warmup.join()  # the solver's kernels, if a second process compiles them (warmup.py)
    wall = time.perf_counter()
    if switches is not None:
        q0 = np.array(system.q0 if q0 is None else q0, dtype=float)
        v0 = np.array(system.v0 if v0 is None else v0, dtype=float)
        sol, user_t_events = _integrate_switched(
            switches, system, formulation, dict(accelerations=accelerations,
                                                multipliers=multipliers),
            t0, t_end, q0, v0, events, t_eval, store_point,
            dict(rtol=rtol, max_step=max_step, max_order=max_order,
                 first_step=first_step, keep_jacobian=keep_jacobian,
                 linear_solver=linear_solver, ndf=ndf, jacobian_rate=jacobian_rate,
                 jacobian_max_age=jacobian_max_age, poll=recording.check_terminated),
            (atol, atol_v))
        info["switches"] = [dict(t=t, element=e, state=st, direction=d)
                            for t, e, st, d in switches.log]
        sol.t_events = user_t_events
    else:
        dae_events = [Event(lambda t, y, yp, fun=ev.fun: fun(t, *dae.unpack(y)),
                            terminal=ev.terminal, direction=ev.direction) for ev in events]
        if t_eval is not None:  # solve_dae stores t0 itself only when t_eval is None
            store(t0, y0, yp0)
            t_eval = t_eval[1:]
        options = dict(rtol=rtol, atol=dae.absolute_tolerances(atol, y0, atol_v),
                       error_scale=dae.error_scale(), index2=dae.index2_mask(),
                       max_step=max_step, max_order=max_order, first_step=first_step,
                       component_names=dae.component_names(), t_eval=t_eval, callback=store,
                       poll=recording.check_terminated, ndf=ndf, jacobian_rate=jacobian_rate,
                       jacobian_max_age=jacobian_max_age)
        compiled = not dae_events
        jam = self_locking_message(system, t0, *dae.unpack(y0)[:2])
        if jam is not None:  # no consistent state to start from
            if t_eval is None:
                store(t0, y0, yp0)
            sol = _failed_at_start(jam)
        else:
            # residual, Jacobian and projection are the fused kernels of compiled.py, the BDF
            # is integrate/bdf.py; the user's Python events are evaluated after every step
            solver, jac, jac_yp = linear_algebra(linear_solver, dae, t0, y0, yp0,
                                                  keep_jacobian)
            sol = solve_dae_jit(kernels.residual_jit, (t0, t_end), y0, yp0, args=dae.args,
                                jac=jac, jac_yp=jac_yp, linear_solver=solver,
                                project=kernels.project_jit if formulation == "index1" else None,
                                events=dae_events, chunk_steps=200 if progress else 2000,
                                **options)
            dae.n_jacobians = sol.stats["njev"]
            dae.nfev_jacobian = sol.stats["njev"] * dae.residuals_per_jacobian()
            if formulation == "index1":
                dae.n_projections = sol.stats["n_steps"]
        if not sol.success and jam is None and len(sol.t):  # why Newton failed, if it is this
            sol.message = self_locking_message(system, sol.t[-1],
                                               *dae.unpack(sol.y[-1])[:2]) or sol.message
        sol.stats["n_projections"] = dae.n_projections
        sol.stats["nfev_jacobian"] = dae.nfev_jacobian
        sol.stats["compiled"] = compiled
    return sol, time.perf_counter() - wall


def linear_algebra(kind, dae, t, y, yp, keep_jacobian):
    """(linear solver, jac, jac_yp) of the BDF for ``linear_solver=kind``: the dense LU (None)
    with the dense iteration matrix of compiled.py, or the sparse LU (integrate/sparse_lu.py)
    of the entry list of jacobian_coo.py, its pattern and order taken at (t, y, yp)."""
    if kind == "auto":
        kind = "sparse" if y.size >= SPARSE_FROM else "dense"
    if kind == "dense":
        return None, kernels.jacobian_jit, kernels.jacobian_yp_jit if keep_jacobian else None
    rows, cols = coo_pattern(dae.args, t, y, yp)
    values = np.zeros((rows.size, 1), order="F")
    jacobian_coo_jit(float(t), y, yp, 1.0, dae.args, values)
    return (sparse_lu(y.size, rows, cols, values[:, 0]), jacobian_coo_jit,
            jacobian_yp_coo_jit if keep_jacobian else None)


def _failed_at_start(message):
    """The result of a run that could not start (the solvers' result attributes)."""
    return SimpleNamespace(success=False, status="failed", message=message, t=np.zeros(0),
                           t_events=[], event_index=-1, stats={"n_steps": 0, "n_rejected": 0})


def _add_stats(stats, new):
    """Add the counters of a segment's ``new`` stats to ``stats`` (per-component counts
    key by key)."""
    for key, val in new.items():
        if isinstance(val, dict):
            into = stats.setdefault(key, {})
            for k, v in val.items():
                into[k] = into.get(k, 0) + v
        else:
            stats[key] = stats.get(key, 0) + val


def _integrate_switched(switches, system, formulation, dae_options, t0, t_end, q, v, events,
                        t_eval, store_point, options, tolerances):
    """Integrate segment by segment between stick/slip switches (switching.py): each segment
    is a DAE with the rows of the sticking elements, started from a consistent state; the
    switch events are terminal, the user's events are located in every segment. While a
    friction element sticks a segment also ends at the next break of the time functions
    (a load pulse of smooth steps or a tabulated load), which the steps of a stick phase,
    growing while the load is constant, would otherwise stride over."""
    q, v, rows = switches.initial_states(t0, q, v)
    breaks = system.time_functions.breaks
    breaks = np.unique(breaks[np.isfinite(breaks)])
    stats = {}
    user_t_events = [[] for _ in events]
    user_counts = [0] * len(events)
    last = {"t": -np.inf}
    t = t0
    n_switch = len(switches.items)
    daes = {}  # one DAE per set of active rows: switches often alternate between two
    while True:
        switches.use_rows(rows)
        key = tuple(rows.tolist())
        if key not in daes:
            daes[key] = MultibodyDAE(system, formulation, state=switches.state, **dae_options)
        dae = daes[key]
        y0, yp0 = dae.initial_values(q, v, t)

        def wrap(fun, dae=dae):
            return lambda t_, y, yp: fun(t_, *dae.unpack(y))

        seg_events = [Event(wrap(ev.fun), terminal=True, direction=ev.direction)
                      for ev in switches.events(rows)]
        seg_events += [Event(wrap(ev.fun), terminal=ev.terminal, direction=ev.direction)
                       for ev in events]

        t_seg = t_end
        if switches.holding():
            later = breaks[(breaks > t) & (breaks < t_end)]
            t_seg = float(later[0]) if later.size else t_end
        seg_eval = None
        if t_eval is not None:
            seg_eval = t_eval[t_eval >= t] if t == t0 else t_eval[t_eval > t]
            seg_eval = seg_eval[seg_eval <= t_seg]
        extra = None  # the end of a segment at a break is no output time of the user's
        if seg_eval is not None and t_seg < t_end and not np.any(seg_eval == t_seg):
            extra = t_seg
            seg_eval = np.append(seg_eval, t_seg)

        def callback(t_, y, yp, dae=dae, rows=rows, extra=extra):
            if t_ <= last["t"] or t_ == extra:
                return None
            last["t"] = t_
            q_, v_, lam = dae.unpack(y)
            store_point(t_, q_, v_, switches.to_layout(lam, rows))  # the results' layout
            return None

        jam = self_locking_message(system, t, q, v, switches.state)
        if jam is not None:  # a sliding element with no consistent state: stop here
            callback(t, y0, yp0)
            sol = _failed_at_start(jam)
            _add_stats(stats, sol.stats)
            break
        error_scale = dae.error_scale()
        error_scale[dae.L.sl_lam][switches.margin_multipliers(rows)] = 1.0
        common = dict(rtol=options["rtol"],
                      atol=dae.absolute_tolerances(tolerances[0], y0, tolerances[1]),
                      error_scale=error_scale, index2=dae.index2_mask(),
                      max_step=min(options["max_step"], switches.zone_max_step(t, q, v)),
                      max_order=options["max_order"], first_step=options["first_step"],
                      component_names=dae.component_names(), t_eval=seg_eval,
                      callback=callback, poll=options["poll"], ndf=options["ndf"],
                      jacobian_rate=options["jacobian_rate"],
                      jacobian_max_age=options["jacobian_max_age"])
        solver, jac, jac_yp = linear_algebra(options["linear_solver"], dae, t, y0, yp0,
                                              options["keep_jacobian"])
        project = kernels.project_jit if formulation == "index1" else None
        if events:  # the user's Python events, and the switch events with them in Python
            sol = solve_dae_jit(kernels.residual_jit, (t, t_seg), y0, yp0, args=dae.args,
                                jac=jac, jac_yp=jac_yp, linear_solver=solver,
                                project=project, events=seg_events, **common)
        else:  # the switch events in machine code (compiled.switch_watch_jit)
            switches.update_codes()
            sol = solve_dae_jit(kernels.residual_jit, (t, t_seg), y0, yp0, args=dae.args,
                                jac=jac, jac_yp=jac_yp, linear_solver=solver,
                                project=project, watch=kernels.switch_watch_jit,
                                watch_directions=np.full(n_switch, -1), **common)
        dae.n_projections = sol.stats["n_steps"] if formulation == "index1" else 0
        _add_stats(stats, sol.stats)
        stats["n_projections"] = stats.get("n_projections", 0) + dae.n_projections
        stats["n_segments"] = stats.get("n_segments", 0) + 1
        fired = None
        for i, te in enumerate(sol.t_events):
            if i >= n_switch and te.size:
                k = i - n_switch
                user_t_events[k].extend(te.tolist())
                user_counts[k] += te.size
        if sol.success and sol.event_index >= 0:
            fired = sol.event_index
        elif not sol.success and len(sol.t):  # why Newton failed, if it is this
            sol.message = self_locking_message(system, sol.t[-1], *dae.unpack(sol.y[-1])[:2],
                                               switches.state) or sol.message
        if fired is None and sol.success and t_seg < t_end:  # at a break: on from there
            t = t_seg
            q, v, _ = (a.copy() for a in dae.unpack(sol.y[-1]))
            continue
        if fired is None or fired >= n_switch or not sol.success:
            break
        t = float(sol.t_events[fired][-1])
        y_e = sol.y_events[fired][-1]
        q_e, v_e, _ = dae.unpack(y_e)
        if last["t"] < t:  # the switch point itself, before the switch
            callback(t, y_e, sol.yp_events[fired][-1])
        try:
            q, v, rows = switches.switch(fired, t, q_e.copy(), v_e.copy())
        except RuntimeError as exc:  # chattering: stop with what was computed
            sol.status, sol.success, sol.message = "failed", False, str(exc)
            break
    stats["compiled"] = not events
    stats["n_switches"] = len(switches.log)
    sol.stats = stats
    return sol, [np.array(te) for te in user_t_events]
