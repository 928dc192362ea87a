"""The model route of ``fmbs durability`` (issue 15, §4 "Entry points"): stresses and
operational conditions from a model script, its fmbs runs and its linear systems.

The model script (as ``fmbs run`` loads it, fmbs.model_script.load_model_script) defines, besides
``build_model()``:

- ``stress_bodies()`` → {body name: :class:`~fmbs.stress.recovery.BodyStress`}: the FE model,
  the FlexibleBodyData of the body in ``build_model()`` (same modes) and its markers {marker
  name: node id};
- for covariance conditions, ``linear_condition(**params)`` → (LinearSystem, Excitation):
  ``build_model()``'s system linearized with the outputs
  :func:`fmbs.stress.linear_loads.body_load_outputs` of the body, and the stationary
  excitation of its inputs; ``params`` is the condition's ``params`` table.

Stresses: σ = B y + σ₀ (Dietz et al., eq. 5) with B of ``[stress] method`` (B–E of
Arczewski & Frączek, §3; A needs the loads of a rigid-body model: not supported here) at the
``locations`` or at the ``hotspots`` screened on the body (fmbs.stress.hotspots: largest von
Mises or range over the conditions' runs joined, or the narrow-band damage of the first
covariance condition), scaled to ``[stress] unit``. A ``quasi_static`` condition uses B of
inertia relief (method C: the marker wrenches only, the unit-load method of the SUV-frame
chapter, §4.4) instead, with its 3× check (mix.check_quasi_static) recorded in the report.

- ``results = "out/x.h5"``: an fmbs run of ``build_model()`` → BodyLoads.from_results →
  σ(t) → the time-domain chain (time_domain.location_fatigue); block = the run's span;
- ``analysis = "covariance"``: ``linear_condition`` → body_load_statespace → the stresses'
  StateSpace (C_σ = B C_y) → fmbs.linear.covariance (Lyapunov, order 2) → spectral_fatigue
  with ``spectral`` = "dirlik", "kowalewski", "narrow_band" or "tovo_benasciutti" over the
  block ``duration_s`` (or ``distance_km`` at the speed); per location the worst component
  (no plane scan); the mean of the Kowalewski matrix is the preload σ₀.

On a machine with two or more cores the covariance conditions run in worker processes
(``linear_condition`` in a fresh interpreter each, the script loaded there as here) while this
process builds the model and recovers the runs' loads; ``FMBS_DURABILITY_PROCESSES=1`` in the
environment runs them here, one after the other (the same results to round-off: the workers
run one BLAS thread). A worker process that dies is replaced by the computation here.
"""

from __future__ import annotations

import os
import warnings
from types import SimpleNamespace

import numpy as np

from ..fe.stress import VOIGT
from .locations import Location
from .mix import Condition, QuasiStaticWarning, check_quasi_static
from .stress_matrix import StressMatrix, stress_history
from .time_domain import location_fatigue

__all__ = ["ConfigError", "HOTSPOT_CRITERIA", "SPECTRAL", "UNITS", "run_model"]

SPECTRAL = ("dirlik", "kowalewski", "narrow_band", "tovo_benasciutti")
HOTSPOT_CRITERIA = ("von_mises", "range", "spectral")
UNITS = {"Pa": 1.0, "MPa": 1e-6}
LOCATION_KEYS = {"node", "element", "point", "group", "layer"}


class ConfigError(ValueError):
    """A durability config that cannot run, with the file and the key at fault (raised by
    both routes; fmbs.stress.durability re-exports it)."""


def _error(msg):
    return ConfigError(msg)


def check_locations(raw, file):
    """[stress] `locations` as Location objects (keys and types only; the body checks the
    rest)."""
    if not isinstance(raw, list) or not raw:
        raise _error(f"{file}: [stress] `locations` must list at least one table such as "
                     "{node = 41, layer = \"y+z+\"}.")
    out = []
    for k, d in enumerate(raw):
        where = f"{file}: [stress] `locations` {k + 1}"
        if not isinstance(d, dict) or set(d) - LOCATION_KEYS:
            raise _error(f"{where}: must be a table of {sorted(LOCATION_KEYS)}, got {d!r}.")
        for key in ("node", "element", "group"):
            if key in d and (not isinstance(d[key], int) or isinstance(d[key], bool)):
                raise _error(f"{where}: `{key}` must be an integer, got {d[key]!r}.")
        if "layer" in d and not isinstance(d["layer"], str):
            raise _error(f"{where}: `layer` must be a name, got {d['layer']!r}.")
        point = d.get("point")
        if point is not None:
            if not (isinstance(point, list) and len(point) == 2 and point[0] in ("node", "gauss")
                    and isinstance(point[1], int)):
                raise _error(f"{where}: `point` must be [\"node\", k] or [\"gauss\", g], got "
                             f"{point!r}.")
            point = (point[0], point[1])
        if ("node" in d) == ("element" in d) or (("element" in d) != (point is not None)):
            raise _error(f"{where}: give `node`, or `element` with `point`, got {d!r}.")
        out.append(Location(d.get("node"), d.get("element"), point, d.get("group"),
                            d.get("layer")))
    return tuple(out)


def check_hotspots(raw, file):
    if not isinstance(raw, dict) or set(raw) != {"count", "by"}:
        raise _error(f"{file}: [stress] `hotspots` must be a table {{count = 10, by = "
                     f"\"von_mises\"}} (by one of {list(HOTSPOT_CRITERIA)}), got {raw!r}.")
    n = raw["count"]
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise _error(f"{file}: [stress] `hotspots` `count` must be an integer >= 1, got {n!r}.")
    if raw["by"] not in HOTSPOT_CRITERIA:
        raise _error(f"{file}: [stress] `hotspots` `by` must be one of {list(HOTSPOT_CRITERIA)},"
                     f" got {raw['by']!r}.")
    return int(n), str(raw["by"])


def check_components(raw, file):
    comps = list(VOIGT) if raw is None else raw
    if not isinstance(comps, list) or not comps or any(c not in VOIGT for c in comps) \
            or len(set(comps)) != len(comps):
        raise _error(f"{file}: [stress] `components` must be distinct Voigt names of "
                     f"{list(VOIGT)}, got {raw!r}.")
    return tuple(comps)


def _load(cfg):
    from ..model_script import ModelScriptError, load_model_script

    try:
        module = load_model_script(cfg.script)
    except ModelScriptError as exc:
        raise _error(f"{cfg.path}: [model] `script`: {exc}") from None
    if not callable(getattr(module, "stress_bodies", None)):
        raise _error(f"{cfg.path}: [model] `script` '{cfg.script}' defines no stress_bodies() "
                     "(→ {body name: fmbs.stress.BodyStress}; fmbs.stress.durability_model).")
    bodies = module.stress_bodies()
    if not isinstance(bodies, dict):
        raise _error(f"{cfg.script}: stress_bodies() must return a dict {{body name: "
                     f"BodyStress}}, got {type(bodies).__name__}.")
    if cfg.body not in bodies:
        raise _error(f"{cfg.path}: [model] `body` '{cfg.body}' is not a body of "
                     f"stress_bodies() of '{cfg.script}' (its bodies: {sorted(bodies)}).")
    return module, bodies[cfg.body]


def _matrix(cfg, bs, method, locs, labels, scale):
    try:
        M = bs.stress_load_matrix(method, locs, cfg.components)
    except ValueError as exc:
        raise _error(f"{cfg.path}: [stress] method {method} on body '{cfg.body}': {exc}") \
            from None
    return StressMatrix(M.matrix * scale, M.columns, labels, M.components, M.offset * scale)


def _results_loads(cfg, system, bs, name, path):
    from ..results import Results
    from .loads import BodyLoads

    res = Results.load(path)
    model = res.info.get("model")
    if model != system.name:
        raise _error(f"condition '{name}': `results` '{path}' are a run of model {model!r}, "
                     f"the script '{cfg.script}' builds '{system.name}'.")
    try:
        return BodyLoads.from_results(system, res, cfg.body)
    except ValueError as exc:
        raise _error(f"condition '{name}': `results` '{path}': {exc}") from None


def _linear(cfg, module, name, params):
    fn = getattr(module, "linear_condition", None)
    if not callable(fn):
        raise _error(f"condition '{name}': analysis = \"covariance\" needs a function "
                     f"linear_condition(**params) → (LinearSystem, Excitation) in "
                     f"'{cfg.script}'.")
    from .linear_loads import body_load_statespace

    try:
        lin, ex = fn(**params)
        return body_load_statespace(lin, cfg.body), ex
    except (TypeError, ValueError) as exc:
        raise _error(f"condition '{name}': linear_condition(**{params}) of '{cfg.script}': "
                     f"{exc}") from None


#: the thread counts of the BLAS libraries, set to 1 in the worker processes
BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _linear_in_worker(script, path, body, name, params):
    """`_linear` in a worker process, the script loaded there."""
    from ..model_script import load_model_script

    cfg = SimpleNamespace(script=script, path=path, body=body)
    return _linear(cfg, load_model_script(script), name, params)


def _linear_workers(cfg):
    """(executor, {condition: future}) of the covariance conditions started in worker
    processes (module docstring), or None where they run here."""
    raw = os.environ.get("FMBS_DURABILITY_PROCESSES", "")
    if raw and not (raw.isdigit() and int(raw) >= 1):
        raise _error(f"FMBS_DURABILITY_PROCESSES must be a whole number >= 1, got {raw!r}.")
    cores = int(raw) if raw else (os.cpu_count() or 1)
    todo = [c for c in cfg.conditions if not c["results"]]
    if cores < 2 or not todo or (len(todo) == 1 and len(todo) == len(cfg.conditions)):
        return None
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    # one BLAS thread in each worker (as dask's workers): processes of two OpenBLAS threads
    # each on two cores spin against each other (the ICE-1 main job's durability, cold: 32 s
    # wall, 56 CPU s, against 21.5 s with one thread everywhere)
    saved = {k: os.environ.get(k) for k in BLAS_THREADS}
    os.environ.update(dict.fromkeys(BLAS_THREADS, "1"))
    try:   # spawned at submit, with this environment
        pool = ProcessPoolExecutor(max_workers=min(len(todo), cores),
                                   mp_context=multiprocessing.get_context("spawn"))
        return pool, {c["name"]: pool.submit(_linear_in_worker, str(cfg.script), str(cfg.path),
                                             cfg.body, c["name"], c["params"]) for c in todo}
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _linear_result(cfg, module, c, workers):
    """(StateSpace, Excitation) of covariance condition ``c``: its worker's, or computed
    here (also when the worker process died)."""
    from concurrent.futures.process import BrokenProcessPool

    if workers and c["name"] in workers[1]:
        try:
            return workers[1][c["name"]].result()
        except BrokenProcessPool:
            pass
    return _linear(cfg, module, c["name"], c["params"])


def _locations(cfg, bs, loads, linear):
    """The Location list: the config's, or the hot spots screened on the body."""
    if cfg.locations is not None:
        return list(cfg.locations)
    from .hotspots import ModalMoments, screen_spectral, screen_time

    n, by = cfg.hotspots
    if by == "spectral":
        if not linear:
            raise _error(f"{cfg.path}: [stress] hotspots by \"spectral\" need a covariance "
                         "condition (analysis = \"covariance\").")
        (name, (ss, ex, c)), = list(linear.items())[:1]
        from ..linear.covariance import covariance

        eta = [f"eta{k + 1}" for k in range(bs.data.n_modes)]
        cov = covariance(ss, ex, "lyapunov", order=2, outputs=eta)
        scr = screen_spectral(bs.data, ModalMoments.from_covariance(*cov.P), cfg.curve,
                              curve_unit=cfg.unit, method="narrow_band",
                              duration=c["duration"])
    else:
        if not loads:
            raise _error(f"{cfg.path}: [stress] hotspots by \"{by}\" need a condition with "
                         "`results` (an fmbs run).")
        eta = np.concatenate([ld.modal for ld in loads.values()])
        scr = screen_time(bs.data, eta, criterion=by)
    return scr.locations(n)


def run_model(cfg):
    """(StressMatrix, points, {condition: {location: fatigue}}, {condition: (t, σ)},
    [mix.Condition], notes) of a model-route config (module docstring)."""
    module, bs = _load(cfg)
    workers = _linear_workers(cfg)      # started first: they run beside the build below
    try:
        system = None
        if any(c["results"] for c in cfg.conditions):
            from ..model_script import ModelScriptError, build

            try:
                system = build(module, cfg.script, None).finalize()
            except ModelScriptError as exc:
                raise _error(f"{cfg.path}: [model] `script`: {exc}") from None
        loads, linear = {}, {}
        for c in cfg.conditions:
            if c["results"]:
                loads[c["name"]] = _results_loads(cfg, system, bs, c["name"], c["results"])
            else:
                ss, ex = _linear_result(cfg, module, c, workers)
                speed = Condition(c["name"], 0.0, 1.0, **c["speed"], km_share=1.0).speed
                c["duration"] = (c["duration_s"] if c["duration_s"] is not None
                                 else c["distance_km"] * 1000.0 / speed)
                linear[c["name"]] = (ss, ex, c)
    finally:
        if workers:
            workers[0].shutdown(cancel_futures=True)
    locs = _locations(cfg, bs, loads, linear)
    labels = [loc.label() for loc in locs]
    if len(set(labels)) != len(labels):
        raise _error(f"{cfg.path}: [stress] a location is given twice: {labels}.")
    scale = UNITS[cfg.unit]
    S = _matrix(cfg, bs, cfg.method, locs, labels, scale)
    quasi = (_matrix(cfg, bs, "C", locs, labels, scale)
             if any(c["quasi_static"] for c in cfg.conditions) else None)
    points = (np.array([bs.data.nodes[bs.data.node_index(loc.node)] for loc in locs])
              if all(loc.node is not None for loc in locs) else None)
    fatigue_out, hist, conds, notes = {}, {}, [], []
    first_mode = float(bs.data.frequencies[0]) if bs.data.n_modes else np.inf
    for c in cfg.conditions:
        name = c["name"]
        B = S
        if c["quasi_static"]:
            B = quasi
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", QuasiStaticWarning)
                check_quasi_static(first_mode, c["max_excitation_hz"])
            notes += [f"condition '{name}': {w.message}" for w in caught]
            if not caught:
                notes.append(f"condition '{name}': quasi-static unit-load method, first elastic "
                             f"mode {first_mode:g} Hz >= 3 × {c['max_excitation_hz']:g} Hz.")
        if name in loads:
            ld = loads[name]
            sig = stress_history(B, ld)
            per = {loc: location_fatigue(sig[:, i, :], B.components, cfg.curve, cfg.correction,
                                         location=loc, plane=cfg.plane, rule=cfg.miner)
                   for i, loc in enumerate(B.locations)}
            D = np.array([per[loc].damage for loc in B.locations])
            hist[name] = (ld.t, sig)
            T = float(ld.t[-1] - ld.t[0])
        else:
            per, D, T = _spectral(cfg, B, *linear[name])
        fatigue_out[name] = per
        conds.append(Condition(name, D, T, **c["speed"], **c["share"]))
    return S, points, fatigue_out, hist, conds, notes


def _spectral(cfg, B, ss, ex, c):
    from ..linear.covariance import covariance
    from .frequency_domain import spectral_fatigue, stress_statespace

    try:
        cov = covariance(stress_statespace(ss, B, cfg.unit), ex, "lyapunov", order=2)
        res = spectral_fatigue(cov, cfg.curve, cfg.correction, duration=c["duration"],
                               mean=dict(zip(B.rows, B.offset)), rule=cfg.miner)
    except ValueError as exc:
        raise _error(f"condition '{c['name']}' (covariance): {exc}") from None
    per, D = {}, []
    for loc in B.locations:
        rows = [res[f"{loc}.{comp}"] for comp in B.components]
        worst = max(rows, key=lambda r: r.damage[c["spectral"]])
        per[loc] = worst
        D.append(worst.damage[c["spectral"]])
    return per, np.array(D), float(c["duration"])
