"""One entry point from stress histories to damage and life: ``durability(config_or_path)``
and ``fmbs durability config.toml``.

A TOML config (every key checked before any file is read or written; unknown keys are
errors naming them)::

    output = "report"                 # folder, relative to the config file
    [body]
    name = "carbody"
    [stress]                          # the stress–load matrix (Dietz et al., eq. 5)
    matrix = "B.npz"                  # arrays matrix, columns, locations[, components, points]
    plane = ["sx", "sy", "sxy"]       # optional: critical-plane scan of these components
    [sn]                              # fatigue.SNCurve; `quantity` is required
    k_1 = 5.0
    ND = 2e6
    SD = 50.0
    quantity = "amplitude"            # or "range": what SD is
    [mean_stress]                     # method psi (with psi), goodman or fkm (with R_m), none
    method = "goodman"
    R_m = 440.0
    [[condition]]                     # one per operational condition, each simulated once
    name = "straight"
    history = "straight.npz"          # arrays t [s], y (n_t, n_y), columns (names of y)
    speed_kmh = 80.0                  # or speed_m_s
    km_share = 0.8                    # or events_per_km

The block duration is the span of ``t``. Results: damage per location per block and per
km by condition, total damage per km and life in km (mix.operational_mix), and a report
(report.write_report) written to a temporary folder and moved onto ``output`` only when the
whole run succeeded.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import fatigue

from ..checks import read_toml
from .correction import MeanStressCorrection
from .durability_model import ConfigError
from .mix import SHARE_TOL, Condition, operational_mix
from .stress_matrix import StressMatrix, stress_history
from .time_domain import time_domain_fatigue

__all__ = ["ConfigError", "DurabilityResult", "durability", "read_config"]

KEYS = {"": {"output", "body", "model", "stress", "sn", "mean_stress", "condition"},
        "body": {"name"}, "model": {"script", "body"},
        "stress": {"matrix", "plane", "method", "locations", "hotspots", "components", "unit"},
        "sn": {"k_1", "ND", "SD", "k_2", "N_L", "quantity", "miner"},
        "mean_stress": {"method", "psi", "R_m"},
        "condition": {"name", "history", "speed_kmh", "speed_m_s", "km_share",
                      "events_per_km", "results", "analysis", "params", "duration_s",
                      "distance_km", "spectral", "quasi_static", "max_excitation_hz"}}
REQUIRED = {"": {"output", "stress", "sn", "mean_stress", "condition"},
            "body": {"name"}, "model": {"script", "body"}, "stress": set(),
            "sn": {"k_1", "ND", "SD", "quantity"}, "mean_stress": {"method"},
            "condition": {"name"}}
#: keys of the .npz route (no [model]) and of the model route (fmbs.stress.durability_model)
NPZ_ONLY = {"stress": {"matrix"}, "condition": {"history"}}
MODEL_ONLY = {"stress": {"method", "locations", "hotspots", "components", "unit"},
              "condition": {"results", "analysis", "params", "duration_s", "distance_km",
                            "spectral", "quasi_static", "max_excitation_hz"}}


@dataclass(frozen=True)
class Config:
    path: Path
    output: Path
    body: str
    matrix: Path | None
    plane: tuple | None
    curve: fatigue.SNCurve
    miner: str | None
    correction: MeanStressCorrection
    conditions: list  # .npz route: (name, history, speed, share); model route: dicts
    script: Path | None = None
    method: str | None = None
    locations: tuple | None = None
    hotspots: tuple | None = None
    components: tuple | None = None
    unit: str | None = None


def _keys(where, table, section, file):
    if not isinstance(table, dict):
        raise ConfigError(f"{file}: [{section or 'top level'}] must be a table.")
    unknown = sorted(set(table) - KEYS[section])
    if unknown:
        raise ConfigError(f"{file}: unknown key(s) {unknown} in {where}; allowed: "
                          f"{sorted(KEYS[section])}.")
    missing = sorted(REQUIRED[section] - set(table))
    if missing:
        raise ConfigError(f"{file}: {where} lacks the key(s) {missing}.")


def _file(base, value, what, file):
    if not isinstance(value, str):
        raise ConfigError(f"{file}: {what} must be a file name, got {value!r}.")
    p = (base / value).resolve()
    if not p.is_file():
        raise ConfigError(f"{file}: {what} '{value}' not found (looked at {p}).")
    return p


def read_config(config_or_path) -> Config:
    """A checked Config from a TOML file or a dict (paths relative to the working folder)."""
    if isinstance(config_or_path, dict):
        raw, file, base = config_or_path, "config", Path.cwd()
    else:
        file = Path(config_or_path)
        raw = read_toml(file, "durability config", ConfigError)
        base = file.resolve().parent
    _keys("the top level", raw, "", file)
    model = "model" in raw
    for sec in ("body", "model", "stress", "sn", "mean_stress"):
        if sec in raw:
            _keys(f"[{sec}]", raw[sec], sec, file)
    if not model and "body" not in raw:
        raise ConfigError(f"{file}: give [body] name (with [stress] matrix) or [model] script "
                          "and body.")
    _route("[stress]", raw["stress"], "stress", model, file)
    conds = raw["condition"]
    if not isinstance(conds, list) or not conds:
        raise ConfigError(f"{file}: [[condition]] must list at least one condition.")
    parsed = []
    for k, c in enumerate(conds):
        _keys(f"[[condition]] {k + 1}", c, "condition", file)
        _route(f"[[condition]] {k + 1}", c, "condition", model, file)
        where = f"condition '{c['name']}'"
        speed = {s: c[s] for s in ("speed_kmh", "speed_m_s") if s in c}
        share = {s: c[s] for s in ("km_share", "events_per_km") if s in c}
        try:  # units and shares checked now (a dummy block), before any file is read
            Condition(str(c["name"]), 0.0, 1.0, **speed, **share)
        except ValueError as exc:
            raise ConfigError(f"{file}: {exc}") from None
        if model:
            parsed.append(_model_condition(base, c, where, speed, share, file))
        else:
            if "history" not in c:
                raise ConfigError(f"{file}: {where} lacks the key `history`.")
            parsed.append((str(c["name"]), _file(base, c["history"], f"{where}: `history`",
                                                 file), speed, share))
    km = {str(c["name"]): c["km_share"] for c in conds if "km_share" in c}
    if km and abs(sum(km.values()) - 1.0) > SHARE_TOL:  # as operational_mix, but before the runs
        raise ConfigError(f"{file}: the km shares {km} sum to {sum(km.values()):.6g}, not 1 "
                          "(each is km of the condition per km of service).")
    sn = dict(raw["sn"])
    miner = sn.pop("miner", None)
    if miner not in fatigue.MINER_RULES:
        raise ConfigError(f"{file}: [sn] `miner` must be one of "
                          f"{[r for r in fatigue.MINER_RULES if r]}, got {miner!r}.")
    if sn["quantity"] not in ("amplitude", "range"):
        raise ConfigError(f"{file}: [sn] `quantity` must be 'amplitude' or 'range' (what SD "
                          f"is), got {sn['quantity']!r}.")
    try:
        curve = fatigue.SNCurve(**sn)
        correction = MeanStressCorrection(**raw["mean_stress"])
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{file}: {exc}") from None
    st = raw["stress"]
    plane = st.get("plane")
    if plane is not None and (not isinstance(plane, list) or len(plane) != 3):
        raise ConfigError(f"{file}: [stress] `plane` must name 3 components (σx, σy, τxy), "
                          f"got {plane!r}.")
    out = raw["output"]
    if not isinstance(out, str) or not out:
        raise ConfigError(f"{file}: `output` must be a folder name, got {out!r}.")
    path = file if isinstance(file, Path) else Path(file)
    common = (path, (base / out).resolve())
    rest = (tuple(plane) if plane else None, curve, miner, correction, parsed)
    if not model:
        return Config(*common, str(raw["body"]["name"]),
                      _file(base, st["matrix"], "[stress] `matrix`", file), *rest)
    return Config(*common, str(raw["model"]["body"]), None, *rest,
                  **_model_stress(base, raw["model"], st, plane, parsed, file))


def _route(where, table, section, model, file):
    """Keys of the other route are errors naming it."""
    wrong = sorted(set(table) & (NPZ_ONLY if model else MODEL_ONLY)[section])
    if wrong:
        raise ConfigError(f"{file}: {where}: the key(s) {wrong} belong to the "
                          f"{'.npz route (no [model])' if model else 'model route ([model])'}.")


def _model_stress(base, model, st, plane, conditions, file):
    from .durability_model import UNITS, check_components, check_hotspots, check_locations

    method = st.get("method")
    if method not in ("A", "B", "C", "D", "E"):
        raise ConfigError(f"{file}: [stress] `method` must be one of B, C, D, E (Arczewski & "
                          f"Frączek, §3), got {method!r}.")
    if method == "A":
        raise ConfigError(f"{file}: [stress] method A needs the loads of a rigid-body model of "
                          "the vehicle, which a model-route condition does not give; use B–E.")
    if ("locations" in st) == ("hotspots" in st):
        raise ConfigError(f"{file}: [stress] give exactly one of `locations` or `hotspots`.")
    if st.get("unit") not in UNITS:
        raise ConfigError(f"{file}: [stress] `unit` (of the stresses and of the S–N curve's SD)"
                          f" must be one of {list(UNITS)}, got {st.get('unit')!r}.")
    comps = check_components(st.get("components"), file)
    if plane is not None and not set(plane) <= set(comps):
        raise ConfigError(f"{file}: [stress] `plane` {plane} must be among `components` "
                          f"{list(comps)}.")
    if plane is not None and any(c["analysis"] for c in conditions):
        raise ConfigError(f"{file}: [stress] `plane`: covariance conditions take the "
                          "components only (no critical-plane scan).")
    if not isinstance(model["body"], str):
        raise ConfigError(f"{file}: [model] `body` must be a body name, got {model['body']!r}.")
    return {"script": _file(base, model["script"], "[model] `script`", file),
            "method": method, "components": comps, "unit": st["unit"],
            "locations": check_locations(st["locations"], file) if "locations" in st else None,
            "hotspots": check_hotspots(st["hotspots"], file) if "hotspots" in st else None}


def _model_condition(base, c, where, speed, share, file):
    from .durability_model import SPECTRAL

    if ("results" in c) == ("analysis" in c):
        raise ConfigError(f"{file}: {where}: give exactly one of `results` (an fmbs run) or "
                          "`analysis = \"covariance\"`.")
    out = {"name": str(c["name"]), "speed": speed, "share": share, "results": None,
           "analysis": None, "params": {}, "duration_s": None, "distance_km": None,
           "spectral": None, "quasi_static": c.get("quasi_static", False),
           "max_excitation_hz": c.get("max_excitation_hz")}
    if not isinstance(out["quasi_static"], bool):
        raise ConfigError(f"{file}: {where}: `quasi_static` must be true or false.")
    mx = out["max_excitation_hz"]
    if out["quasi_static"] != (mx is not None):
        raise ConfigError(f"{file}: {where}: `quasi_static = true` goes with "
                          "`max_excitation_hz` [Hz] (the highest excitation frequency of the "
                          "3× check, the SUV-frame chapter §4.4), and only with it.")
    if mx is not None and not (isinstance(mx, (int, float)) and np.isfinite(mx) and mx > 0):
        raise ConfigError(f"{file}: {where}: `max_excitation_hz` must be > 0 Hz, got {mx!r}.")
    if "results" in c:
        bad = sorted({"params", "duration_s", "distance_km", "spectral"} & set(c))
        if bad:
            raise ConfigError(f"{file}: {where}: {bad} belong to covariance conditions.")
        out["results"] = _file(base, c["results"], f"{where}: `results`", file)
        return out
    if c["analysis"] != "covariance":
        raise ConfigError(f"{file}: {where}: `analysis` must be \"covariance\", got "
                          f"{c['analysis']!r}.")
    out["analysis"] = "covariance"
    if not isinstance(c.get("params", {}), dict):
        raise ConfigError(f"{file}: {where}: `params` must be a table (the arguments of "
                          "linear_condition).")
    out["params"] = dict(c.get("params", {}))
    if ("duration_s" in c) == ("distance_km" in c):
        raise ConfigError(f"{file}: {where}: give exactly one of `duration_s` [s] or "
                          "`distance_km` [km] (the block of the covariance condition).")
    for key in ("duration_s", "distance_km"):
        if key in c:
            v = c[key]
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ConfigError(f"{file}: {where}: `{key}` must be > 0, got {v!r}.")
            out[key] = float(v)
    if c.get("spectral") not in SPECTRAL:
        raise ConfigError(f"{file}: {where}: `spectral` must be one of {list(SPECTRAL)}, got "
                          f"{c.get('spectral')!r}.")
    out["spectral"] = c["spectral"]
    return out


def _load_npz(path, names, what):
    try:
        z = np.load(path, allow_pickle=False)
    except Exception as exc:  # noqa: BLE001 - any unreadable file: say which and why
        raise ConfigError(f"{what} '{path}': cannot be read as .npz ({exc}).") from None
    missing = [n for n in names if n not in z.files]
    if missing:
        raise ConfigError(f"{what} '{path}': lacks the array(s) {missing} (has {z.files}).")
    return z


@dataclass(frozen=True)
class DurabilityResult:
    """Per condition {location: LocationFatigue} (one block; a SpectralFatigue of the worst
    component for a covariance condition), the stress histories {condition: (t, σ (n_t,
    n_loc, n_comp))} of the time-domain conditions, the stress matrix, the operational mix
    (mix.MixResult, damage per km per location), the report folder and the ``notes`` (the
    quasi-static 3× checks) that the report lists."""

    config: Config
    matrix: StressMatrix
    points: np.ndarray | None
    fatigue: dict
    histories: dict
    mix: object
    report: Path | None
    notes: tuple = ()


def _npz_route(cfg):
    z = _load_npz(cfg.matrix, ("matrix", "columns", "locations"), "[stress] `matrix`")
    comps = z["components"].tolist() if "components" in z.files else ["s"]
    try:
        S = StressMatrix(z["matrix"], z["columns"].tolist(), z["locations"].tolist(), comps)
    except ValueError as exc:
        raise ConfigError(f"[stress] `matrix` '{cfg.matrix}': {exc}") from None
    points = np.asarray(z["points"], float) if "points" in z.files else None
    if points is not None and points.shape != (len(S.locations), 3):
        raise ConfigError(f"[stress] `matrix` '{cfg.matrix}': `points` must be "
                          f"({len(S.locations)}, 3), got {points.shape}.")
    results, hist, conds = {}, {}, []
    for name, path, speed, share in cfg.conditions:
        h = _load_npz(path, ("t", "y", "columns"), f"condition '{name}': `history`")
        t = np.asarray(h["t"], float)
        if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
            raise ConfigError(f"condition '{name}': `t` of '{path}' must be increasing, >= 2 "
                              "samples.")
        try:
            res = time_domain_fatigue(S, h["y"], cfg.curve, cfg.correction,
                                      columns=h["columns"].tolist(), plane=cfg.plane,
                                      rule=cfg.miner)
        except ValueError as exc:
            raise ConfigError(f"condition '{name}' ('{path}'): {exc}") from None
        results[name] = res
        hist[name] = (t, stress_history(S, h["y"], h["columns"].tolist()))
        D = np.array([res[loc].damage for loc in S.locations])
        conds.append(Condition(name, D, float(t[-1] - t[0]), **speed, **share))
    return S, points, results, hist, conds, []


def durability(config_or_path, *, report=True) -> DurabilityResult:
    """Run the chain of a durability config (module docstring); returns the result and
    writes the report to ``output`` (replacing an earlier one only on success)."""
    cfg = read_config(config_or_path)
    if cfg.script is None:
        S, points, results, hist, conds, notes = _npz_route(cfg)
    else:
        from .durability_model import run_model

        S, points, results, hist, conds, notes = run_model(cfg)
    mix = operational_mix(conds)
    out = DurabilityResult(cfg, S, points, results, hist, mix, None, tuple(notes))
    if not report:
        return out
    from .report import write_report

    cfg.output.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{cfg.output.name}.", dir=cfg.output.parent))
    try:
        write_report(out, tmp)
        old = None
        if cfg.output.exists():
            old = cfg.output.with_name(cfg.output.name + ".old")
            if old.exists():
                shutil.rmtree(old)
            os.replace(cfg.output, old)
        os.replace(tmp, cfg.output)
        if old is not None:
            shutil.rmtree(old)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return DurabilityResult(cfg, S, points, results, hist, mix, cfg.output, tuple(notes))
