"""One case of a campaign, run where a worker (or the serial runner) calls `run_case`: the
analysis, its HDF5 result through the case store, or the failure record.

Analyses (the script loaded as ``fmbs run`` loads it, fmbs.model_script):

- ``"simulate"``: ``build_model(**params)`` → finalize → (static equilibrium if
  ``simulation.statics``) → fmbs.simulate with the case's options; the file is the run's
  Results (fmbs/results.py layout) with, per channel component, its peak |x| and RMS in
  ``campaign/figures``;
- ``"covariance"``: ``linear_condition(**params)`` → (LinearSystem, Excitation) →
  fmbs.linear.covariance (``simulation.method``, default the Lyapunov route, and
  ``simulation.order``, default 2); the file holds ``covariance/P`` (order + 1, n, n),
  the output names and units, and their RMS as figures;
- ``"durability"``: fmbs.stress.durability of the case's config without its report; the file
  holds the locations, damage per km and life [km] per location (figures ``damage_per_km``).

The random generator of a case is built from its SeedSequence child (cases.py). An exception
of the case is caught here and recorded (``<key>.failed.json``): the task itself returns
normally, so the scheduler only ever retries a case whose worker died.
"""

from __future__ import annotations

import inspect
import os
import time
import traceback
from pathlib import Path

import h5py
import numpy as np

from .. import model_script
from .cases import Case
from .store import FAILED, FINISHED, CaseStore

__all__ = ["case_from_spec", "run_case"]

_modules = {}  # (script, sha256) -> module, per worker process


def case_from_spec(spec) -> Case:
    return Case(spec["name"], Path(spec["script"]), spec["analysis"], spec["params"],
                spec["options"], spec["script_sha256"], spec["key"], spec["index"],
                (spec["seed"][0], tuple(spec["seed"][1])))


def run_case(spec, folder) -> dict:
    """Run the case ``spec`` (Case.spec) into the store at ``folder``; returns
    {key, name, status, wall_s, pid, attempts}. A case already finished in the store returns
    at once (the scheduler reruns a task whose result was held by a worker that died).
    Exceptions of the case are recorded, not raised (a KeyboardInterrupt or SystemExit still
    stops the run)."""
    case = case_from_spec(spec)
    store = CaseStore(folder)
    if store.is_finished(case):  # dask recomputes a task whose result died with its worker
        return {"key": case.key, "name": case.name, "status": FINISHED, "pid": os.getpid(),
                "wall_s": 0.0, "attempts": store.attempts(case.key)}
    attempts = store.start_attempt(case)
    start = time.perf_counter()
    status = FINISHED
    try:
        ANALYSES[case.analysis](case, store)
    except Exception as exc:
        status = FAILED
        store.record_failure(case, type(exc).__name__, str(exc), traceback.format_exc(),
                             attempts)
    return {"key": case.key, "name": case.name, "status": status, "pid": os.getpid(),
            "wall_s": time.perf_counter() - start, "attempts": attempts}


def _module(case):
    k = (str(case.script), case.script_sha256)
    if k not in _modules:
        _modules[k] = model_script.load_model_script(case.script)
    return _modules[k]


def _call(fn, case):
    """``fn(**params)`` plus ``rng`` or ``seed`` from the case's seed if ``fn`` takes them."""
    kwargs = dict(case.params)
    params = inspect.signature(fn).parameters
    if "rng" in params:
        kwargs["rng"] = np.random.default_rng(case.seed_sequence())
    if "seed" in params:
        kwargs["seed"] = int(case.seed_sequence().generate_state(1)[0])
    return fn(**kwargs)


def _figures(f, names, **values):
    g = f.require_group("campaign/figures")
    g["names"] = np.array(names, dtype=h5py.string_dtype())
    for k, v in values.items():
        g[k] = np.asarray(v, float)


def _simulate(case, store):
    from ..simulate import simulate
    from ..statics import static_equilibrium

    module = _module(case)
    system = _call(module.build_model, case).finalize()
    o = dict(case.options)
    q0 = static_equilibrium(system).q if o.pop("statics", False) else None
    res = simulate(system, o.pop("t_end"), q0=q0, progress=False, **o)
    names, peak, rms = [], [], []
    for name, (spec, y) in res.channels.items():
        y2 = y.reshape(len(res), -1)
        comps = spec.components or ("",)
        for j, c in enumerate(comps):
            names.append(f"{name}:{c}" if c else name)
            peak.append(np.max(np.abs(y2[:, j])) if len(res) else np.nan)
            rms.append(np.sqrt(np.mean(y2[:, j] ** 2)) if len(res) else np.nan)

    def fill(tmp):
        res.save(tmp)
        with h5py.File(tmp, "a") as f:
            _figures(f, names, peak=peak, rms=rms)
    store.write(case, fill)


def _covariance(case, store):
    from ..linear.covariance import covariance

    module = _module(case)
    lin, ex = _call(module.linear_condition, case)
    cov = covariance(lin, ex, method=case.options.get("method", "lyapunov"),
                     order=case.options.get("order", 2))

    def fill(tmp):
        with h5py.File(tmp, "w") as f:
            g = f.create_group("covariance")
            g["P"] = cov.P
            g["outputs"] = np.array(cov.outputs, dtype=h5py.string_dtype())
            g["units"] = np.array(cov.units, dtype=h5py.string_dtype())
            _figures(f, list(cov.outputs), rms=cov.rms)
    store.write(case, fill)


def _durability(case, store):
    from ..stress.durability import durability

    res = durability(case.script, report=False)
    locations = [str(x) for x in res.matrix.locations]
    D = np.atleast_1d(np.asarray(res.mix.damage_per_km, float))
    life = np.atleast_1d(np.asarray(res.mix.life_km, float))

    def fill(tmp):
        with h5py.File(tmp, "w") as f:
            g = f.create_group("durability")
            g["locations"] = np.array(locations, dtype=h5py.string_dtype())
            g["damage_per_km"] = D
            g["life_km"] = life
            _figures(f, locations, damage_per_km=D, life_km=life)
    store.write(case, fill)


ANALYSES = {"simulate": _simulate, "covariance": _covariance, "durability": _durability}
