"""Driver ``solve_dae``: steps a solver, stores output, locates events, streams to a callback."""

import time
from dataclasses import dataclass, field

import numpy as np

from .base import DaeSolver
from .bdf import BDF
from .common import validate_callable, validate_t_span
from .events import Event, crossed, locate_event

METHODS = {"BDF": BDF}


@dataclass
class DaeResult:
    """Result of `solve_dae`.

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


def _validate_method(method):
    if isinstance(method, str):
        if method not in METHODS:
            raise ValueError(f"`method` must be one of {sorted(METHODS)} or a DaeSolver "
                             f"subclass, got {method!r}.")
        return METHODS[method]
    if not (isinstance(method, type) and issubclass(method, DaeSolver)):
        raise ValueError(f"`method` must be a DaeSolver subclass, got {method!r}.")
    return method


def _validate_events(events):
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
    return t_eval


def solve_dae(fun, t_span, y0, yp0, *, method=BDF, t_eval=None, events=(), callback=None,
              **options):
    """Integrate ``F(t, y, y') = 0`` over ``t_span`` from consistent ``(y0, yp0)``.

    Parameters
    ----------
    fun : callable
        Residual ``fun(t, y, yp) -> ndarray, shape (n,)``.
    t_span : (float, float)
        ``(t0, t_end)`` with ``t_end > t0``.
    y0, yp0 : array_like, shape (n,)
        Consistent initial values.
    method : DaeSolver subclass or 'BDF', optional
        Solver class.
    t_eval : array_like, optional
        Output times (interpolated on the dense output). When None every
        accepted step is stored, starting with ``t0``.
    events : Event, callable or sequence of them, optional
        Zero crossings to locate; a terminal one ends the integration at its time.
    callback : callable, optional
        ``callback(t, y, yp)`` for every stored point, in order; returning the
        string ``"stop"`` ends the integration ('finished', "stopped by callback").
    **options
        Passed to the solver, e.g. ``rtol``, ``atol``, ``jac``, ``error_scale``.

    Returns
    -------
    DaeResult
        On a failure it holds everything computed so far, ``success=False``
        and the solver's message.
    """
    wall_start = time.perf_counter()
    t0, t1 = validate_t_span(t_span)
    method = _validate_method(method)
    t_eval = _validate_t_eval(t_eval, t0, t1)
    events = _validate_events(events)
    callback = validate_callable(callback, "callback", allow_none=True)

    solver = method(fun, t0, y0, yp0, t1, **options)
    n = solver.n
    ts, ys, yps = [], [], []

    def store(t, y, yp):
        """Append one output point; True when the callback asks to stop."""
        ts.append(t)
        ys.append(y)
        yps.append(yp)
        return callback is not None and _is_stop(callback(t, y, yp))

    t_ev = [[] for _ in events]
    y_ev = [[] for _ in events]
    yp_ev = [[] for _ in events]
    counts = [0] * len(events)

    i_eval = 0
    stopped = False
    if t_eval is None:
        stopped = store(t0, solver.y.copy(), solver.yp.copy())
    elif t_eval.size and t_eval[0] == t0:
        stopped = store(t0, solver.y.copy(), solver.yp.copy())
        i_eval = 1
    g_old = [ev(t0, solver.y, solver.yp) for ev in events]

    status, message = None, None
    while not stopped and solver.status == "running":
        solver.step()
        if solver.status == "failed":
            break
        t_old, t, y, yp = solver.t_old, solver.t, solver.y, solver.yp
        sol = None
        stop_event = None
        if events:
            g_new = [ev(t, y, yp) for ev in events]
            active = [i for i, ev in enumerate(events) if crossed(g_old[i], g_new[i], ev.direction)]
            if active:
                sol = solver.dense_output()
                roots = sorted((locate_event(events[i], sol, t_old, t, g_old[i], g_new[i]), i)
                               for i in active)
                for t_root, i in roots:
                    y_root, yp_root = (y, yp) if t_root == t else sol.evaluate(t_root)
                    t_ev[i].append(t_root)
                    y_ev[i].append(y_root)
                    yp_ev[i].append(yp_root)
                    counts[i] += 1
                    m = events[i].max_occurrences
                    if m is not None and counts[i] >= m:
                        stop_event = (i, t_root, y_root, yp_root)
                        break
            g_old = g_new
        t_end = t if stop_event is None else stop_event[1]
        if t_eval is None:
            stopped = store(t, y, yp) if stop_event is None else store(*stop_event[1:])
        else:
            while not stopped and i_eval < t_eval.size and t_eval[i_eval] <= t_end:
                te = t_eval[i_eval]
                if te == t:
                    stopped = store(t, y, yp)
                else:
                    if sol is None:
                        sol = solver.dense_output()
                    stopped = store(te, *sol.evaluate(te))
                i_eval += 1
        if stop_event is not None and not stopped:
            status = "finished"
            message = f"Terminal event {stop_event[0]} occurred at t = {stop_event[1]:.10g} s."
            break

    if stopped:
        status, message = "finished", "stopped by callback"
    elif status is None:
        status = solver.status
        message = (solver.message if status == "failed"
                   else "The solver reached the end of the integration interval.")
    stats = {
        "nfev": solver.nfev,
        "njev": solver.njev,
        "nlu": solver.nlu,
        "n_steps": solver.n_steps,
        "n_rejected": solver.n_rejected,
        "n_error_test_failures": solver.n_error_test_failures,
        "n_newton_failures": solver.n_newton_failures,
        "wall_s": time.perf_counter() - wall_start,
    }
    return DaeResult(
        t=np.array(ts, dtype=float),
        y=np.array(ys, dtype=float).reshape(-1, n),
        yp=np.array(yps, dtype=float).reshape(-1, n),
        status=status,
        message=message,
        success=status == "finished",
        t_events=[np.array(v, dtype=float) for v in t_ev],
        y_events=[np.array(v, dtype=float).reshape(-1, n) for v in y_ev],
        yp_events=[np.array(v, dtype=float).reshape(-1, n) for v in yp_ev],
        stats=stats,
    )


def _is_stop(value):
    return isinstance(value, str) and value == "stop"
