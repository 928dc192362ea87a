"""The first run's compilation: one line of notice, and the solver's kernels on a second core.

fmbs compiles its kernels with numba on first use and caches them on disk (``cache=True``), so
only the first run after an installation, or after an edit of the kernels, compiles. That run
has two independent sets to compile:

- the model side: kinematics, constraint rows, force elements and the evaluation of the
  system's kind (compiled.variant), which ``finalize``, statics and the first residual need;
- the solver side: the compiled BDF loop (integrate/bdf.py) and the residual, Jacobian,
  projection and event kernels (compiled.py), whose arguments have one type for every model
  (compiled.args_type), so they can be compiled without one.

`start` (called by ``Model.finalize``) finds out whether the solver side is cached. If it is
not, it prints one line and compiles the solver side in a background process
(``python -m fmbs.warmup``) while this process compiles the model side; `join` (called before
the first DAE is integrated) waits until that process has compiled what every run needs (the
loop, residual and Jacobian; it goes on with the projection and event kernels), and the
kernels are then loaded from the disk cache. With one core, or ``FMBS_WARMUP=0`` in the
environment, everything is compiled in this process as it is needed.
"""

import atexit
import os
import subprocess
import sys
import threading
from pathlib import Path

from . import compiled, jacobian_coo
from .integrate import linsolve, sparse_lu, stepper

#: compile time of the first run of the demo job on the reference machine (2 cores), s
EXPECTED_FIRST_RUN_S = 50
NOTICE = ("fmbs: compiling kernels (first run after installation only, about {} s on two "
          "cores)")

READY = "ready"  # the background process's line once the loop, residual and Jacobian are
_state = {"checked": False, "process": None, "ready": None}


def _solver_kernels():
    """(dispatcher, signature) of the solver side (the same for every system): those every
    run needs (the loop, the residual and the Jacobian), then the others."""
    from numba import types

    args_t = compiled.args_type()
    fun_t, jac_t, project_t, watch_t = stepper.function_types(args_t)
    vec = types.float64[::1]
    needed = [(stepper.loop_dispatcher(), stepper.driver_signature(args_t).args),
              (compiled.residual_jit, fun_t.signature.args),
              (compiled.jacobian_jit, jac_t.signature.args)]
    others = [(compiled.project_jit, project_t.signature.args),
              (compiled.jacobian_yp_jit, jac_t.signature.args),  # simulate(keep_jacobian=)
              (compiled.switch_watch_jit, watch_t.signature.args),
              (compiled.evaluate_system, (types.float64, vec, vec, vec, args_t)),
              # simulate(linear_solver="sparse"), "auto" from SPARSE_FROM unknowns
              (jacobian_coo.jacobian_coo_jit, jac_t.signature.args),
              (jacobian_coo.jacobian_yp_coo_jit, jac_t.signature.args),
              (sparse_lu.sparse_factor, linsolve.FACTOR_TYPE.signature.args),
              (sparse_lu.sparse_solve, linsolve.SOLVE_TYPE.signature.args)]
    return args_t, needed, others


def _cached(dispatcher, signature):
    """Whether the disk cache holds ``dispatcher`` for ``signature`` (None if unknown: numba's
    cache internals differ from those this was written for)."""
    try:
        cache = dispatcher._cache
        key = cache._index_key(tuple(signature), dispatcher.targetctx.codegen())
        for stored in cache._cache_file._load_index():
            # the signature is stored as given to compile(): a tuple or a Signature
            args = getattr(stored[0], "args", stored[0])
            if tuple(args) == key[0] and stored[1:] == key[1:]:
                return True
        return False
    except Exception:  # pragma: no cover - other numba internals
        return None


def solver_side_cached():
    """Whether the solver kernels every run needs are in the disk cache (None if unknown)."""
    _, needed, _ = _solver_kernels()
    states = [_cached(d, sig) for d, sig in needed]
    return None if None in states else all(states)


def start():
    """Once per process: if the solver side is not cached, print the notice and compile it
    in a background process (see the module docstring)."""
    if _state["checked"]:
        return
    _state["checked"] = True
    if os.environ.get("FMBS_WARMUP", "1") == "0" or solver_side_cached() is not False:
        return
    print(NOTICE.format(EXPECTED_FIRST_RUN_S), file=sys.stderr, flush=True)
    if (os.cpu_count() or 1) < 2:
        return
    # the same fmbs as this process's (not another one on the path), for the same cache
    here = str(Path(__file__).resolve().parents[1])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        p for p in (here, os.environ.get("PYTHONPATH")) if p))
    process = subprocess.Popen([sys.executable, "-m", "fmbs.warmup"], stdin=subprocess.DEVNULL,
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                               env=env)
    ready = threading.Event()

    def wait_for_ready():
        for line in process.stdout:
            if line.strip() == READY:
                break
        ready.set()  # also when the process ended without the line (it failed)

    threading.Thread(target=wait_for_ready, daemon=True).start()
    _state["process"], _state["ready"] = process, ready


def join(timeout=900.0):
    """Wait until the background process has compiled the loop, residual and Jacobian, if one
    runs (they are then loaded from the disk cache; what it has not compiled by then, this
    process compiles when it needs it)."""
    ready = _state["ready"]
    if ready is None:
        return
    ready.wait(timeout)
    _state["ready"] = None


@atexit.register
def _stop():
    """The background compilation ends with the process that started it (what it compiled
    so far stays cached)."""
    process = _state["process"]
    if process is not None:
        if process.poll() is None:
            process.kill()
        process.wait()
        process.stdout.close()


def compile_solver_side(report=None):
    """Compile the solver side into the disk cache (what the background process does): the
    loop, residual and Jacobian first, then ``report()``, then the projection, event and
    evaluation kernels."""
    args_t, _, others = _solver_kernels()
    stepper.precompile(args_t, compiled.residual_jit, compiled.jacobian_jit)
    if report is not None:
        report()
    stepper.precompile(args_t, compiled.residual_jit, compiled.jacobian_jit,
                       compiled.project_jit, compiled.switch_watch_jit,
                       jac_yp=compiled.jacobian_yp_jit)
    for dispatcher, signature in others:
        dispatcher.compile(signature)


if __name__ == "__main__":
    compile_solver_side(report=lambda: print(READY, flush=True))
