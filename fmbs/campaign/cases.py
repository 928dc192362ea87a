"""The case table of a load-case campaign: its definition (Python or TOML), checked whole
before any file is opened; each case's key and its random seed (issue 18, §1 "Cases and keys").

A case is a model script, the keyword parameters of its ``build_model`` (analysis
``"simulate"``) or ``linear_condition`` (``"covariance"``), or a durability config
(``"durability"``, as ``fmbs durability`` runs it, fmbs.stress.durability), and the analysis
options. Its **key** is the first 16 hex digits of the SHA-256 of the canonical JSON (sorted
keys, floats by ``repr``, so 0.1 and 0.1000000000000000055 are one value) of
``{script hash, analysis, params, options}``: the same case has the same key on every machine,
and an edit of the script (its SHA-256) gives new keys; for a durability case the hash covers
the config and every file it names (config_sha256). Its **seed** is the SeedSequence of the
campaign seed with the case's key as spawn key, ``SeedSequence(campaign seed, spawn_key=(key
>> 32, key & 0xffffffff))`` (numpy's child mechanism, spawned by name instead of by count):
it depends on the campaign seed and the case alone, never on the other cases of the table,
on which worker runs it or when; adding a case leaves the others' seeds and results as they
were.
A script that takes an argument ``rng`` gets ``numpy.random.default_rng(seed)``; one that takes
``seed`` gets the 32-bit integer ``seed.generate_state(1)[0]``.

TOML form (paths relative to the file; ``[grid]`` is the Cartesian product of its lists over
``[base]``, ``[[case]]`` tables are explicit cases over ``[base]``)::

    name = "chain study"
    seed = 2026
    output = "out/chain"              # the campaign folder
    [base]
    script = "models/spatial_chain.py"
    analysis = "simulate"
    simulation = {t_end = 1.0, rtol = 1e-6}
    params = {n_bars = 4}
    [grid]
    length = [0.4, 0.5]
    [[case]]
    name = "long"
    params = {length = 0.8}
    [damage]                          # optional: rainflow + Miner damage of a channel
    channel = "joint/pin0/force:z"
    sn = {k_1 = 5.0, ND = 2e6, SD = 50.0, quantity = "amplitude"}
    speed_kmh = 80.0                  # the block's speed (or a parameter: speed_param = "v")
    [mix]                             # shares of life by case name (km shares sum to 1)
    km_share = {"length=0.4" = 0.7, "length=0.5" = 0.2, long = 0.1}
"""

from __future__ import annotations

import ast
import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..checks import did_you_mean, read_toml

__all__ = ["ANALYSES", "Campaign", "Case", "canonical_json", "case_key", "load_campaign"]

ANALYSES = ("simulate", "covariance", "durability")
#: options of a "simulate" case (fmbs.simulate's; t_end required)
SIMULATION_KEYS = ("t_end", "formulation", "rtol", "atol", "atol_v", "dt_out", "statics",
                   "keep_jacobian", "jacobian_rate",
                   "jacobian_max_age", "ndf", "linear_solver")
#: options of a "covariance" case (fmbs.linear.covariance's: derivative order, route)
COVARIANCE_KEYS = ("order", "method")
CASE_KEYS = ("name", "script", "analysis", "params", "simulation", "config")
TOP_KEYS = ("name", "seed", "output", "base", "grid", "case", "damage", "mix")
DAMAGE_KEYS = ("channel", "sn", "speed_kmh", "speed_param")
MIX_KEYS = ("km_share", "events_per_km")
SN_KEYS = ("k_1", "ND", "SD", "k_2", "N_L", "quantity")
#: the functions of the script each analysis calls with the case's params
ENTRY = {"simulate": "build_model", "covariance": "linear_condition"}
SHARE_TOL = 1e-9  # as fmbs.stress.mix
KEY_DIGITS = 16


def canonical_json(value) -> str:
    """JSON with sorted keys and floats by ``repr`` (shortest round-trip form); numpy scalars
    as Python numbers, tuples as lists. A NaN or infinite float is a ValueError."""
    def plain(v, where):
        if isinstance(v, dict):
            return {str(k): plain(x, f"{where}.{k}") for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [plain(x, f"{where}[{i}]") for i, x in enumerate(v)]
        if isinstance(v, np.generic):
            v = v.item()
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError(f"{where}: {v!r} is not a finite number.")
        if v is None or isinstance(v, (bool, int, float, str)):
            return v
        raise TypeError(f"{where}: {type(v).__name__} is not a campaign value (numbers, "
                        "strings, booleans, lists and tables only).")
    return json.dumps(plain(value, "case"), sort_keys=True, separators=(",", ":"),
                      allow_nan=False)


def file_sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def config_sha256(path, where="") -> str:
    """SHA-256 of a durability config and of every file it names (each string value that is
    the path of a file, relative to the config's folder: the stress matrix, histories, result
    files, the model script), so that a changed input gives a new key."""
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{where}: `config` '{path}': not valid TOML: {exc}") from None
    h = hashlib.sha256(path.read_bytes())

    def walk(v):
        if isinstance(v, dict):
            for k in sorted(v):
                walk(v[k])
        elif isinstance(v, list):
            for x in v:
                walk(x)
        elif isinstance(v, str) and (path.parent / v).is_file():
            h.update(v.encode())
            h.update(file_sha256(path.parent / v).encode())
    walk(raw)
    return h.hexdigest()


def case_key(script_sha256, analysis, params, options) -> str:
    """The case's key (module docstring)."""
    text = canonical_json({"script": script_sha256, "analysis": analysis, "params": params,
                           "options": options})
    return hashlib.sha256(text.encode()).hexdigest()[:KEY_DIGITS]


@dataclass(frozen=True)
class Case:
    """One checked case: ``key``, ``index`` (in the key-sorted table) and ``seed`` (the
    campaign seed and the key's spawn key, `spawn_key`) are set by the Campaign."""

    name: str
    script: Path
    analysis: str
    params: dict
    options: dict
    script_sha256: str
    key: str
    index: int = -1
    seed: tuple = ()  # (campaign entropy, spawn key)

    def seed_sequence(self) -> np.random.SeedSequence:
        return np.random.SeedSequence(self.seed[0], spawn_key=tuple(self.seed[1]))

    def spec(self) -> dict:
        """The case as plain data (what a worker receives and the result file records)."""
        return {"name": self.name, "script": str(self.script), "analysis": self.analysis,
                "params": self.params, "options": self.options,
                "script_sha256": self.script_sha256, "key": self.key, "index": self.index,
                "seed": [self.seed[0], list(self.seed[1])]}


@dataclass(frozen=True)
class Campaign:
    """A checked campaign: ``cases`` sorted by key, the ``folder`` of its results, the
    optional channel damage of simulate cases and the life mix (by case name)."""

    name: str
    seed: int
    folder: Path
    cases: tuple
    damage: dict | None = None
    mix: dict = field(default_factory=dict)

    @classmethod
    def from_cases(cls, cases, *, folder, seed=0, name="campaign", damage=None, mix=None,
                   base=None, grid=None, root="."):
        """A Campaign from a list of case dicts (keys of CASE_KEYS) over ``base`` and a
        ``grid`` {param: [values]}; paths relative to ``root``. Every field is checked (a
        ValueError naming the case and field) before any file but the scripts is read."""
        return _build({"name": name, "seed": seed, "output": str(folder), "base": base or {},
                       "grid": grid or {}, "case": list(cases), "damage": damage,
                       "mix": mix or {}}, Path(root), "the campaign")

    def by_name(self, name) -> Case:
        for c in self.cases:
            if c.name == name:
                return c
        raise KeyError(f"campaign '{self.name}': no case '{name}'.")


def load_campaign(path) -> Campaign:
    """The Campaign of a TOML file (module docstring), checked whole."""
    path = Path(path)
    raw = read_toml(path, "campaign file")
    return _build(raw, path.resolve().parent, str(path))


def _unknown(keys, allowed, where):
    bad = [k for k in keys if k not in allowed]
    if bad:
        raise ValueError(f"{where}: unknown key {bad[0]!r}{did_you_mean(bad[0], allowed)}; "
                         f"the keys are {', '.join(allowed)}.")


def _table(raw, key, where):
    value = raw.get(key)
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError(f"{where}: `{key}` must be a table, got {type(value).__name__}.")
    return value


def spawn_key(key):
    """The SeedSequence spawn key of a case from its 16-hex-digit ``key``: its 64 bits as two
    32-bit words (module docstring)."""
    k = int(key, 16)
    return (k >> 32, k & 0xFFFFFFFF)


def _build(raw, root, file):
    _unknown(raw, TOP_KEYS, file)
    name = raw.get("name", "campaign")
    seed = raw.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"{file}: `seed` must be an integer >= 0, got {seed!r}.")
    if "output" not in raw:
        raise ValueError(f"{file}: give `output`, the campaign folder.")
    base = _table(raw, "base", file)
    _unknown(base, CASE_KEYS, f"{file}: [base]")
    grid = _table(raw, "grid", file)
    for p, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"{file}: [grid] `{p}` must be a non-empty list of values.")
    explicit = raw.get("case") or []
    if not isinstance(explicit, list):
        raise ValueError(f"{file}: `case` must be a list of tables ([[case]]).")
    defs = []
    for combo in (itertools.product(*grid.values()) if grid else ()):
        point = dict(zip(grid, combo))
        label = ",".join(f"{k}={v}" for k, v in point.items())
        defs.append((f"grid point {label}", {"name": label, "params": point}))
    for i, c in enumerate(explicit):
        if not isinstance(c, dict):
            raise ValueError(f"{file}: case {i} must be a table, got {type(c).__name__}.")
        defs.append((f"case {c.get('name', i)!r}", c))
    if not defs:
        raise ValueError(f"{file}: no cases: give a [grid] and/or [[case]] tables.")
    hashes, signatures = {}, {}
    cases = [_case(d, base, root, f"{file}: {where}", hashes, signatures) for where, d in defs]
    names = [c.name for c in cases]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"{file}: case names used twice: {twice}.")
    keys = {}
    for c in cases:
        if c.key in keys:
            raise ValueError(f"{file}: cases '{keys[c.key]}' and '{c.name}' are the same case "
                             f"(key {c.key}: same script, analysis, params and options).")
        keys[c.key] = c.name
    damage = _damage(raw.get("damage"), cases, file)
    mix = _mix(_table(raw, "mix", file), names, file)
    cases.sort(key=lambda c: c.key)
    cases = tuple(Case(**{**c.__dict__, "index": i, "seed": (seed, spawn_key(c.key))})
                  for i, c in enumerate(cases))
    folder = Path(raw["output"])
    return Campaign(str(name), seed, folder if folder.is_absolute() else root / folder, cases,
                    damage, mix)


def _case(d, base, root, where, hashes, signatures):
    _unknown(d, CASE_KEYS, where)
    merged = {**base, **d}
    for k in ("params", "simulation"):  # tables merge key by key over the base
        merged[k] = {**base.get(k, {}), **d.get(k, {})}
        if not isinstance(merged[k], dict):
            raise ValueError(f"{where}: `{k}` must be a table.")
    name = merged.get("name")
    if not isinstance(name, str) or not name:
        raise ValueError(f"{where}: give the case a `name` (a non-empty string).")
    analysis = merged.get("analysis")
    if analysis not in ANALYSES:
        raise ValueError(f"{where}: `analysis` must be one of {', '.join(ANALYSES)}, got "
                         f"{analysis!r}.")
    if analysis == "durability":
        script = _path(merged, "config", root, where)
        if merged["params"] or merged["simulation"]:
            raise ValueError(f"{where}: a durability case takes only `config` (its conditions "
                             "carry their params), not `params` or `simulation`.")
        options = {}
    else:
        script = _path(merged, "script", root, where)
        options = dict(merged["simulation"])
        if analysis == "simulate":
            _unknown(options, SIMULATION_KEYS, f"{where}: `simulation`")
            if "t_end" not in options:
                raise ValueError(f"{where}: `simulation` needs `t_end` [s].")
            from ..simulate import LINEAR_SOLVERS, check_options

            solver = {k: options[k] for k in ("formulation", "rtol", "atol", "atol_v",
                                              "dt_out") if k in options}
            try:
                check_options(options["t_end"], **solver)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{where}: `simulation`: {exc}") from None
            for k in ("statics", "keep_jacobian", "ndf"):
                if not isinstance(options.get(k, False), bool):
                    raise ValueError(f"{where}: `simulation.{k}` must be true or false.")
            rate = options.get("jacobian_rate")
            if rate is not None and (isinstance(rate, bool) or not isinstance(rate, (int, float))
                                     or not 0.0 < rate < 1.0):
                raise ValueError(f"{where}: `simulation.jacobian_rate` must be a number in "
                                 f"(0, 1), got {rate!r}.")
            age = options.get("jacobian_max_age")
            if age is not None and (isinstance(age, bool) or not isinstance(age, int) or age < 1):
                raise ValueError(f"{where}: `simulation.jacobian_max_age` must be an integer "
                                 f">= 1, got {age!r}.")
            if options.get("linear_solver", "dense") not in LINEAR_SOLVERS:
                raise ValueError(f"{where}: `simulation.linear_solver` must be one of "
                                 f"{LINEAR_SOLVERS}.")
        else:
            _unknown(options, COVARIANCE_KEYS, f"{where}: `simulation`")
            if options.get("order", 2) not in (0, 1, 2):
                raise ValueError(f"{where}: `simulation.order` must be 0, 1 or 2, got "
                                 f"{options['order']!r}.")
            if options.get("method", "lyapunov") not in ("lyapunov", "frequency"):
                raise ValueError(f"{where}: `simulation.method` must be \"lyapunov\" or "
                                 f"\"frequency\", got {options['method']!r}.")
        if script not in signatures:
            signatures[script] = _signatures(script)
        _check_params(signatures[script], ENTRY[analysis], merged["params"], script, where)
    if script not in hashes:
        hashes[script] = (config_sha256(script, where) if analysis == "durability"
                          else file_sha256(script))
    params = json.loads(canonical_json(merged["params"]))  # plain, checked values
    key = case_key(hashes[script], analysis, params, options)
    return Case(name, script, analysis, params, options, hashes[script], key)


def _path(merged, key, root, where):
    value = merged.get(key)
    if not isinstance(value, str):
        raise ValueError(f"{where}: give `{key}` (a file path).")
    p = Path(value)
    p = (p if p.is_absolute() else root / p).resolve()
    if not p.is_file():
        raise ValueError(f"{where}: `{key}` '{value}' not found (looked at {p}).")
    return p


def _signatures(script):
    """{function name: (argument names, takes **kwargs)} of the script's top-level functions,
    read with ``ast`` (the script is not executed)."""
    try:
        tree = ast.parse(script.read_text(), filename=str(script))
    except SyntaxError as exc:
        raise ValueError(f"model script '{script}': syntax error, line {exc.lineno}: "
                         f"{exc.msg}.") from None
    out = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            a = node.args
            out[node.name] = ({x.arg for x in a.posonlyargs + a.args + a.kwonlyargs},
                              a.kwarg is not None)
    return out


def _check_params(signatures, entry, params, script, where):
    if entry not in signatures:
        raise ValueError(f"{where}: the script '{script}' defines no {entry}().")
    names, var = signatures[entry]
    for reserved in ("rng", "seed"):
        if reserved in params:
            raise ValueError(f"{where}: `params.{reserved}` is set by the campaign (the case's "
                             "SeedSequence child), not by the case.")
    bad = [p for p in params if p not in names]
    if bad and not var:
        raise ValueError(f"{where}: {entry}() of '{script.name}' has no argument "
                         f"{bad[0]!r} (it takes {', '.join(sorted(names)) or 'none'}).")


def _damage(raw, cases, file):
    if raw is None:
        return None
    where = f"{file}: [damage]"
    if not isinstance(raw, dict):
        raise ValueError(f"{where} must be a table.")
    _unknown(raw, DAMAGE_KEYS, where)
    if not isinstance(raw.get("channel"), str):
        raise ValueError(f"{where}: give `channel` (\"name\" or \"name:component\").")
    sn = raw.get("sn")
    if not isinstance(sn, dict):
        raise ValueError(f"{where}: give `sn`, the S–N curve (k_1, ND, SD, quantity).")
    _unknown(sn, SN_KEYS, f"{where} sn")
    import fatigue

    try:
        fatigue.SNCurve(**sn)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where} sn: {exc}") from None
    if ("speed_kmh" in raw) == ("speed_param" in raw):
        raise ValueError(f"{where}: give exactly one of `speed_kmh` or `speed_param` (the "
                         "case parameter that is the speed in km/h).")
    for c in cases:
        if c.analysis != "simulate":
            raise ValueError(f"{where}: channel damage needs simulate cases; case '{c.name}' "
                             f"is {c.analysis}.")
        v = c.params.get(raw["speed_param"]) if "speed_param" in raw else raw["speed_kmh"]
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not v > 0:
            raise ValueError(f"{where}: case '{c.name}': the speed must be a number > 0 km/h, "
                             f"got {v!r}.")
    return dict(raw)


def _mix(raw, names, file):
    where = f"{file}: [mix]"
    _unknown(raw, MIX_KEYS, where)
    out = {}
    for kind in MIX_KEYS:
        shares = raw.get(kind, {})
        if not isinstance(shares, dict):
            raise ValueError(f"{where}: `{kind}` must be a table {{case name = share}}.")
        for n, s in shares.items():
            if n not in names:
                raise ValueError(f"{where}: `{kind}` names no case {n!r}"
                                 f"{did_you_mean(n, names)}.")
            if not isinstance(s, (int, float)) or isinstance(s, bool) or not (
                    math.isfinite(s) and s >= 0):
                raise ValueError(f"{where}: `{kind}.{n}` must be a number >= 0, got {s!r}.")
            out[n] = (kind, float(s))
    km = [s for kind, s in out.values() if kind == "km_share"]
    if out and abs(sum(km) - 1.0) > SHARE_TOL:
        raise ValueError(f"{where}: the km shares sum to {sum(km):.6g}, not 1 (each is km of "
                         "the case per km of service).")
    return out
