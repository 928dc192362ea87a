"""Drivers of the BDF over an interval: ``solve_dae`` (Python callables) and ``solve_dae_jit``
(numba functions). Both run the one compiled BDF loop (bdf.py) through `stepper.BDF`, store
the output, stream it to a callback, and locate events.

The loop runs in chunks: it returns to Python after ``chunk_steps`` stored points (for the
callback), after at most RETURN_STEPS accepted steps (to let Python handle signals and call
``poll`` when many short steps store no point), after every step when there are Python event
functions (they are evaluated here, after each step, on the accepted solution), or after a
step in which a compiled ``watch`` function changed sign. Event zeros are located on the dense
output of the step (events.locate_event). Results do not depend on the chunk size.
"""

import time
from dataclasses import dataclass, field

import numpy as np

from .bdf import I_IEVAL, I_MAX_STEPS, N_COUNTERS
from .common import validate_callable, validate_int, validate_t_span
from .events import Event, crossed, locate_event
from .stepper import BDF

COUNTER_NAMES = ("nfev", "njev", "nlu", "n_steps", "n_error_test_failures",
                 "n_newton_failures")
#: accepted steps after which the compiled loop returns to Python at the latest (a step costs
#: 0.1-10 ms on the models here, a return about 10 µs)
RETURN_STEPS = 500


@dataclass
class DaeResult:
    """Result of `solve_dae` and `solve_dae_jit`.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Output times.
    y, yp : ndarray, shape (n_t, n)
        Solution and derivative at ``t``.
    status : str
        'finished' or 'failed'.
    message : str
        Human-readable reason of the termination.
    success : bool
        ``status == 'finished'``.
    t_events : list of ndarray
        For each event, the times of its occurrences.
    y_events, yp_events : list of ndarray, shape (m_i, n)
        For each event, the solution and derivative at its occurrences.
    stats : dict
        ``nfev, njev, nlu, n_steps, n_rejected, n_error_test_failures,
        n_newton_failures`` and the wall time ``wall_s`` (s).
    event_index : int
        Index of the terminal event that ended the run, −1 if none did.
    """

    t: np.ndarray
    y: np.ndarray
    yp: np.ndarray
    status: str
    message: str
    success: bool
    t_events: list = field(default_factory=list)
    y_events: list = field(default_factory=list)
    yp_events: list = field(default_factory=list)
    stats: dict = field(default_factory=dict)
    event_index: int = -1


def _validate_events(events):
    if events is None:
        return []
    if isinstance(events, Event) or callable(events):
        events = (events,)
    out = []
    for i, ev in enumerate(events):
        if isinstance(ev, Event):
            out.append(ev)
        elif callable(ev):
            out.append(Event(ev))
        else:
            raise ValueError(f"`events[{i}]` must be an Event or a callable.")
    return out


def _validate_t_eval(t_eval, t0, t1):
    if t_eval is None:
        return None
    t_eval = np.asarray(t_eval, dtype=float)
    if t_eval.ndim != 1:
        raise ValueError("`t_eval` must be 1-dimensional.")
    if t_eval.size and (t_eval[0] < t0 or t_eval[-1] > t1):
        raise ValueError("Values in `t_eval` must lie within `t_span`.")
    if np.any(np.diff(t_eval) <= 0):
        raise ValueError("Values in `t_eval` must be strictly increasing.")
    return t_eval.copy()


def _validate_method(method):
    if not (method == "BDF" or method is BDF):
        raise ValueError(f"`method` must be 'BDF' (the one BDF of fmbs.integrate), "
                         f"got {method!r}.")


def solve_dae(fun, t_span, y0, yp0, *, method="BDF", t_eval=None, events=(), callback=None,
              chunk_steps=2000, **options):
    """Integrate ``F(t, y, y') = 0`` over ``t_span`` from consistent ``(y0, yp0)``.

    Parameters
    ----------
    fun : callable
        Residual ``fun(t, y, yp) -> ndarray, shape (n,)``.
    t_span : (float, float)
        ``(t0, t_end)`` with ``t_end > t0``.
    y0, yp0 : array_like, shape (n,)
        Consistent initial values.
    method : 'BDF', optional
        The integrator (`stepper.BDF`, the only one).
    t_eval : array_like, optional
        Output times (interpolated on the dense output). When None every
        accepted step is stored, starting with ``t0``.
    events : Event, callable or sequence of them, optional
        Zero crossings to locate; a terminal one ends the integration at its time.
    callback : callable, optional
        ``callback(t, y, yp)`` for every stored point, in order; returning the
        string ``"stop"`` ends the integration ('finished', "stopped by callback").
    chunk_steps : int, optional
        Points stored by the compiled loop before it returns to Python.
    **options
        Passed to `stepper.BDF`: ``rtol``, ``atol``, ``jac``, ``project``, ``error_scale``,
        ``index2``, ``max_order``, ``first_step``, ``max_step``, ``min_step``,
        ``max_steps``, ``component_names``, ``fixed_step``, ``fixed_order``, ``history``,
        ``ndf``, ``linear_solver``, ``interpreted``.

    Returns
    -------
    DaeResult
        On a failure it holds everything computed so far, ``success=False``
        and the solver's message. A Python function that raised is re-raised after the
        points before it went to the callback.
    """
    wall_start = time.perf_counter()
    _validate_method(method)
    t0, t1 = validate_t_span(t_span)
    t_eval = _validate_t_eval(t_eval, t0, t1)
    events = _validate_events(events)
    callback = validate_callable(callback, "callback", allow_none=True)
    chunk_steps = validate_int(chunk_steps, "chunk_steps", 1)
    solver = BDF(fun, t0, y0, yp0, t1, **options)
    return _drive(solver, t_eval, events, callback, chunk_steps, wall_start)


def solve_dae_jit(fun, t_span, y0, yp0, *, args=None, jac=None, project=None, t_eval=None,
                  callback=None, chunk_steps=2000, events=(), watch=None,
                  watch_directions=None, jac_yp=None, poll=None, **options):
    """Integrate ``F(t, y, y') = 0`` with numba functions: the loop calls them as compiled
    code, without Python in between.

    Same method, options, output, events and failure messages as `solve_dae`.

    Parameters
    ----------
    fun : numba dispatcher
        ``fun(t, y, yp, args, out) -> None`` writing the residual into ``out``.
    t_span, y0, yp0, t_eval, callback, chunk_steps
        As for `solve_dae`.
    args : object, optional
        Passed unchanged to ``fun``, ``jac``, ``project`` and ``watch``; any numba-typable
        object (an array, a tuple of arrays and numbers, ...). Default: an empty int64
        array, the type of the models' kernel handle, so the loop compiled for fmbs models
        serves (no compilation of its own).
    jac : numba dispatcher, optional
        ``jac(t, y, yp, cj, args, J) -> None`` filling ``J = dF/dy + cj dF/dyp``
        (``J`` is zeroed before the call; it is a Fortran-ordered view, index it as
        ``J[i, j]``). Finite differences when None.
    jac_yp : numba dispatcher, optional
        ``jac_yp(t, y, yp, cj, args, B) -> None`` filling ``B = dF/dyp`` (zeroed,
        Fortran-ordered; ``cj`` unused): the Jacobian is then kept over changes of the step
        size and re-evaluated only when Newton fails with it (`stepper.BDF`).
    project : numba dispatcher, optional
        ``project(t, y, yp, args) -> None`` modifying ``y`` and ``yp`` in place after
        every accepted step (the history moves with them).
    events : optional
        Python event functions of the state, as for `solve_dae` (evaluated in Python after
        every step; not together with ``watch``).
    poll : callable, optional
        ``poll()`` each time the loop returns to Python (at least every RETURN_STEPS
        accepted steps); what it raises ends the run (a SIGTERM's `Terminated`).
    watch : numba dispatcher, optional
        Compiled terminal events: ``watch(t, y, yp, args, g) -> None`` writes the values of
        several event functions into ``g``; the run ends at the first zero crossing of one
        of them in its direction (``watch_directions``, -1, 0 or 1 each, as `Event`),
        located on the dense output like `solve_dae`'s events; the result then has
        ``t_events``/``y_events``/``yp_events`` per function (the crossing one holds
        the point) and ``event_index``.
    **options
        As for `solve_dae`.

    Notes
    -----
    ``fun``, ``jac``, ``project`` and ``watch`` are compiled for float64 C-contiguous ``y,
    yp, out`` (``J``: Fortran-contiguous) and ``numba.typeof(args)``, and passed to the
    compiled loop as function values. The loop itself is compiled once per type of
    ``args`` and cached on disk (about 7 s the first time, then about 0.5 s to load in a
    new process); a new residual costs only its own compilation. A chunk cannot be
    interrupted (Ctrl-C takes effect between chunks).
    """
    wall_start = time.perf_counter()
    t0, t1 = validate_t_span(t_span)
    t_eval = _validate_t_eval(t_eval, t0, t1)
    events = _validate_events(events)
    if events and watch is not None:
        raise ValueError("`events` and `watch` cannot be used together: give the Python "
                         "event functions as `events` or all of them compiled as `watch`.")
    callback = validate_callable(callback, "callback", allow_none=True)
    chunk_steps = validate_int(chunk_steps, "chunk_steps", 1)
    solver = BDF(fun, t0, y0, yp0, t1, jac=jac, project=project, jitted=True, args=args,
                 jac_yp=jac_yp, watch=watch, watch_directions=watch_directions, **options)
    poll = validate_callable(poll, "poll", allow_none=True)
    return _drive(solver, t_eval, events, callback, chunk_steps, wall_start, poll)


class _Output:
    """The stored points, in chunks, with the counters at each point."""

    def __init__(self, n):
        self.n = n
        self.t, self.y, self.yp, self.c = [], [], [], []

    def append(self, t, y, yp, c):
        self.t.append(np.array(t, dtype=float).reshape(-1))
        self.y.append(np.array(y, dtype=float).reshape(-1, self.n))
        self.yp.append(np.array(yp, dtype=float).reshape(-1, self.n))
        self.c.append(np.array(c, dtype=np.int64).reshape(-1, N_COUNTERS))

    def stream(self, callback, first):
        """Give the points from chunk ``first`` on to ``callback``; (chunk, row) of the point
        it stopped at, or None."""
        if callback is None:
            return None
        for k in range(first, len(self.t)):
            ct, cy, cyp = self.t[k], self.y[k], self.yp[k]
            for i in range(ct.size):
                if _is_stop(callback(ct[i], cy[i], cyp[i])):
                    return k, i
        return None

    def truncate(self, k, i):
        """Keep the points up to row ``i`` of chunk ``k``."""
        for name in ("t", "y", "yp", "c"):
            lst = getattr(self, name)
            lst[k] = lst[k][:i + 1]
            del lst[k + 1:]

    def arrays(self):
        n = self.n
        if not self.t:
            return np.zeros(0), np.zeros((0, n)), np.zeros((0, n))
        return np.concatenate(self.t), np.concatenate(self.y), np.concatenate(self.yp)


def _drive(solver, t_eval, events, callback, chunk_steps, wall_start, poll=None):
    """Run ``solver`` to its end (see the module docstring) and collect a `DaeResult`."""
    n = solver.n
    out = _Output(n)
    t0 = solver.t
    stop_at = None
    if t_eval is None or (t_eval.size and t_eval[0] == t0):
        out.append(t0, solver.y, solver.yp, solver.counters())
        if t_eval is not None:
            solver.st[I_IEVAL] = 1
        stop_at = out.stream(callback, 0)
    n_events = len(events) if events else solver.n_watched
    occurrences = [[] for _ in range(n_events)]    # (t, y, yp) of each event's zeros
    g_old = [ev(t0, solver.y, solver.yp) for ev in events]
    cap = min(chunk_steps, solver.st[I_MAX_STEPS] if t_eval is None else max(t_eval.size, 1))
    buffers = (np.empty(cap), np.empty((cap, n)), np.empty((cap, n)),
               np.empty((cap, N_COUNTERS), dtype=np.int64))
    stop_event = None       # (index, t, y, yp) of the terminal event that ends the run
    while stop_at is None:
        steps_before = solver.n_steps
        m = solver.advance(t_eval, *buffers, max_steps=1 if events else RETURN_STEPS)
        if poll is not None:
            poll()
        error = solver.python_error
        if error is not None:   # the points of the steps accepted before it
            m = int(np.count_nonzero(buffers[3][:m, I_STEPS_COUNTER] <= error[1]))
        points = [b[:m] for b in buffers]
        if error is None and events and solver.n_steps > steps_before:
            g_new = [ev(solver.t, solver.y, solver.yp) for ev in events]
            stop_event = _python_events(solver, events, g_old, g_new, occurrences)
            g_old = g_new
        elif error is None and solver.status == "watched":
            stop_event = _watched_event(solver, occurrences)
        if stop_event is not None:
            points = _cut_at_event(solver, t_eval, stop_event, points)
        if points[0].size:
            out.append(*points)
            stop_at = out.stream(callback, len(out.t) - 1)
        if error is not None:
            raise error[0]
        if stop_event is not None or (solver.status != "running" and m < cap):
            break

    event_index = -1
    if stop_at is not None:
        out.truncate(*stop_at)
        final = out.c[stop_at[0]][stop_at[1]]
        status, message = "finished", "stopped by callback"
    else:
        final = solver.counters()
        if solver.status == "failed":
            status, message = "failed", solver.failure_message()
        elif stop_event is not None:
            event_index = stop_event[0]
            status = "finished"
            message = f"Terminal event {event_index} occurred at t = {stop_event[1]:.10g} s."
        else:
            status = "finished"
            message = "The solver reached the end of the integration interval."
    t_events, y_events, yp_events = [], [], []
    for occ in occurrences:
        t_events.append(np.array([o[0] for o in occ], dtype=float))
        y_events.append(np.array([o[1] for o in occ], dtype=float).reshape(-1, n))
        yp_events.append(np.array([o[2] for o in occ], dtype=float).reshape(-1, n))
    stats = dict(zip(COUNTER_NAMES, (int(v) for v in final)))
    stats["n_rejected"] = stats["n_error_test_failures"] + stats["n_newton_failures"]
    stats = {key: stats[key] for key in ("nfev", "njev", "nlu", "n_steps", "n_rejected",
                                         "n_error_test_failures", "n_newton_failures")}
    stats["error_test_components"] = solver.error_test_components()
    stats["wall_s"] = time.perf_counter() - wall_start
    t, y, yp = out.arrays()
    return DaeResult(t=t, y=y, yp=yp, status=status, message=message,
                     success=status == "finished", t_events=t_events, y_events=y_events,
                     yp_events=yp_events, stats=stats, event_index=event_index)


I_STEPS_COUNTER = COUNTER_NAMES.index("n_steps")


def _python_events(solver, events, g_old, g_new, occurrences):
    """Record the zeros of the Python events in the last step, in time order; the terminal
    one that ends the run, as (index, t, y, yp), or None."""
    active = [i for i, ev in enumerate(events) if crossed(g_old[i], g_new[i], ev.direction)]
    if not active:
        return None
    sol = solver.dense_output()
    t_old, t = solver.t_old, solver.t
    roots = sorted((locate_event(events[i], sol, t_old, t, g_old[i], g_new[i]), i)
                   for i in active)
    for t_root, i in roots:
        y, yp = ((solver.y.copy(), solver.yp.copy()) if t_root == t
                 else sol.evaluate(t_root))
        occurrences[i].append((t_root, y, yp))
        limit = events[i].max_occurrences
        if limit is not None and len(occurrences[i]) >= limit:
            return i, t_root, y, yp
    return None


def _watched_event(solver, occurrences):
    """The earliest zero of the watched functions that crossed in the last step (all are
    terminal), recorded; (index, t, y, yp)."""
    g_old, g_new, g_dir = solver.watched_values()
    sol = solver.dense_output()
    t_old, t = solver.t_old, solver.t
    roots = []
    for k in range(g_new.size):
        if crossed(g_old[k], g_new[k], g_dir[k]):
            def g(te, y, yp, k=k):
                return solver.watch_values(te, y, yp)[k]
            roots.append((locate_event(g, sol, t_old, t, g_old[k], g_new[k]), k))
    t_root, k = min(roots)
    y, yp = (solver.y.copy(), solver.yp.copy()) if t_root >= t else sol.evaluate(t_root)
    occurrences[k].append((t_root, y, yp))
    return k, t_root, y, yp


def _cut_at_event(solver, t_eval, stop_event, points):
    """The stored points of the last call up to a terminal event: with ``t_eval`` those at or
    before it (with the ones the buffer had no room for), else those before it and the event
    point itself."""
    _, t_root, y_root, yp_root = stop_event
    t, y, yp, c = points
    if t_eval is None:
        keep = t < t_root
        return [np.concatenate((t[keep], [t_root])), np.vstack((y[keep], y_root)),
                np.vstack((yp[keep], yp_root)), np.vstack((c[keep], solver.counters()))]
    keep = t <= t_root
    points = [t[keep], y[keep], yp[keep], c[keep]]
    i = solver.st[I_IEVAL]
    late = t_eval[i:][t_eval[i:] <= t_root]
    if late.size:
        y_late, yp_late = solver.dense_output().evaluate(late)
        counters = np.tile(solver.counters(), (late.size, 1))
        points = [np.concatenate((points[0], late)), np.vstack((points[1], y_late.T)),
                  np.vstack((points[2], yp_late.T)), np.vstack((points[3], counters))]
    return points


def _is_stop(value):
    return isinstance(value, str) and value == "stop"
