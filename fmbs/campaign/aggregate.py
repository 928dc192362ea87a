"""Aggregation of a campaign's results (issue 18, §1 "Aggregation"): the table of per-case
figures, the damage of each case, the operational mix → total damage and life, plots over a
parameter, and ``fmbs campaign report``.

Damage of a case, per unit of service:

- a simulate case with the campaign's ``[damage]`` (cases.py): the rainflow cycles of the
  channel (ASTM E1049-85 §5.4.4, fatigue.rainflow, residue "half") through Palmgren–Miner on
  the S–N curve (fatigue.miner_damage) give D_block over the run's span T; per km of a
  distance-like case d = D_block / (V·T/1000) (the SUV-frame chapter, eq. 4.7), per passage of
  an event d = D_block;
- a durability case: its damage per km per location (fmbs.stress.durability), distance-like
  only.

Total damage per km of service D = Σ_c share_c · d_c (Dietz et al., §2 and §4;
fatigue.operational_mix) over the ``[mix]`` shares (km shares summing to 1, events per km),
life = 1/D km.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from .store import FINISHED, CaseStore

__all__ = ["MixTable", "case_damage", "figures", "operational_mix", "plot_over",
           "write_report"]


@dataclass(frozen=True)
class MixTable:
    """Per-case damage per unit ``d`` and share, the contributions share·d, the total damage
    per km ``damage_per_km`` and the life [km] (arrays per location for durability cases)."""

    d: dict
    shares: dict
    contributions: dict
    damage_per_km: object
    life_km: object


def _finished(campaign, store, case):
    if store.status(case) != FINISHED:
        raise ValueError(f"campaign '{campaign.name}': case '{case.name}' is not finished "
                         f"({store.status(case)}): run the campaign first.")
    return store.result_path(case.key)


def figures(campaign) -> list[dict]:
    """Rows {case, key, figure, kind, value} of every finished case's figures (peak and RMS
    per channel component, RMS per covariance output, damage per km per location)."""
    store = CaseStore(campaign.folder)
    rows = []
    for case in campaign.cases:
        if store.status(case) != FINISHED:
            continue
        with h5py.File(store.result_path(case.key), "r") as f:
            g = f["campaign/figures"]
            names = [n.decode() if isinstance(n, bytes) else str(n) for n in g["names"][()]]
            for kind in sorted(k for k in g if k != "names"):
                for n, v in zip(names, g[kind][()]):
                    rows.append({"case": case.name, "key": case.key, "figure": n,
                                 "kind": kind, "value": float(v)})
    return rows


def case_damage(campaign, case):
    """(d, kind): the case's damage per km ("km") or per passage ("event") (module
    docstring); ``kind`` follows its ``[mix]`` entry (km when it has none)."""
    store = CaseStore(campaign.folder)
    path = _finished(campaign, store, case)
    kind = campaign.mix.get(case.name, ("km_share", 0.0))[0]
    if case.analysis == "durability":
        if kind != "km_share":
            raise ValueError(f"campaign '{campaign.name}': durability case '{case.name}' gives "
                             "damage per km: give it a km_share, not events_per_km.")
        with h5py.File(path, "r") as f:
            return np.asarray(f["durability/damage_per_km"][()]), "km"
    if campaign.damage is None:
        raise ValueError(f"campaign '{campaign.name}': case '{case.name}' ({case.analysis}) "
                         "has no damage: give [damage] (channel and sn) for simulate cases.")
    import fatigue

    from ..results import Results

    res = Results.load(path)
    spec, y = res.select(campaign.damage["channel"])
    if y.ndim != 1:
        raise ValueError(f"campaign '{campaign.name}': [damage] channel "
                         f"'{campaign.damage['channel']}' has components {spec.components}: "
                         "name one as 'name:component'.")
    rf = fatigue.rainflow(y)
    D = float(fatigue.miner_damage(fatigue.SNCurve(**campaign.damage["sn"]), count=rf.count,
                                   range_=rf.range)) if len(rf.count) else 0.0
    if kind == "events_per_km":
        return np.asarray(D), "event"
    v = campaign.damage.get("speed_kmh") or case.params[campaign.damage["speed_param"]]
    km = v / 3.6 * float(res.t[-1] - res.t[0]) / 1000.0
    return np.asarray(D / km), "km"


def operational_mix(campaign) -> MixTable:
    """The campaign's ``[mix]`` over its cases' damage (module docstring)."""
    import fatigue

    if not campaign.mix:
        raise ValueError(f"campaign '{campaign.name}': no [mix] (km_share / events_per_km "
                         "by case name).")
    d = {n: case_damage(campaign, campaign.by_name(n))[0] for n in campaign.mix}
    shares = {n: s for n, (_, s) in campaign.mix.items()}
    D = np.asarray(fatigue.operational_mix(d, shares), float)
    with np.errstate(divide="ignore"):
        life = np.where(D > 0.0, 1.0 / np.where(D > 0.0, D, 1.0), np.inf)
    return MixTable(d, shares, {n: shares[n] * d[n] for n in d}, D, life)


def plot_over(campaign, param, values, path, *, ylabel, log=False):
    """PNG of ``values`` {case name: number} against the case parameter ``param``, one line
    per combination of the other varying parameters."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = [c for c in campaign.cases if c.name in values and param in c.params]
    if not cases:
        raise ValueError(f"campaign '{campaign.name}': no case with parameter '{param}'.")
    others = sorted({k for c in cases for k in c.params if k != param
                     and len({repr(x.params.get(k)) for x in cases}) > 1})
    lines = {}
    for c in cases:
        label = ", ".join(f"{k}={c.params.get(k)}" for k in others)
        lines.setdefault(label, []).append((c.params[param], values[c.name]))
    fig, ax = plt.subplots(figsize=(6, 4))
    for label, pts in sorted(lines.items()):
        x, y = zip(*sorted(pts))
        ax.plot(x, y, "o-", label=label or None)
    ax.set_xlabel(param)
    ax.set_ylabel(ylabel)
    if log:
        ax.set_yscale("log")
    if any(lines):
        ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return Path(path)


def _varying(campaign):
    params = sorted({k for c in campaign.cases for k in c.params})
    return [p for p in params if len({repr(c.params.get(p)) for c in campaign.cases}) > 1
            and all(isinstance(c.params.get(p), (int, float)) for c in campaign.cases
                    if p in c.params)]


def write_report(campaign) -> list[Path]:
    """``<folder>/report/``: cases.csv (status and parameters), figures.csv (figures()),
    damage.csv and mix.csv (with [damage] or durability cases and a [mix]) and
    damage_vs_<param>.png per numeric varying parameter; returns the paths."""
    store = CaseStore(campaign.folder)
    out = campaign.folder / "report"
    out.mkdir(parents=True, exist_ok=True)
    params = sorted({k for c in campaign.cases for k in c.params})
    paths = [out / "cases.csv", out / "figures.csv"]
    with open(paths[0], "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["case", "key", "analysis", "status", *params])
        for c in campaign.cases:
            w.writerow([c.name, c.key, c.analysis, store.status(c),
                        *(c.params.get(p, "") for p in params)])
    rows = figures(campaign)
    with open(paths[1], "w", newline="") as f:
        w = csv.DictWriter(f, ["case", "key", "figure", "kind", "value"])
        w.writeheader()
        w.writerows(rows)
    damaged = [c for c in campaign.cases if store.status(c) == FINISHED
               and (c.analysis == "durability" or campaign.damage is not None)]
    if damaged:
        d = {c.name: case_damage(campaign, c) for c in damaged}
        paths.append(out / "damage.csv")
        with open(paths[-1], "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["case", "per", "damage (max over locations)"])
            w.writerows([n, kind, float(np.max(v))] for n, (v, kind) in d.items())
        for p in _varying(campaign):
            name = re.sub(r"[^A-Za-z0-9_.-]", "_", p)
            paths.append(plot_over(campaign, p, {n: float(np.max(v)) for n, (v, _) in d.items()},
                                   out / f"damage_vs_{name}.png", ylabel="damage per km or "
                                   "passage (max over locations)", log=True))
    if campaign.mix:
        mix = operational_mix(campaign)
        paths.append(out / "mix.csv")
        with open(paths[-1], "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["case", "share", "damage per unit", "share x damage"])
            for n in mix.d:
                w.writerow([n, mix.shares[n], float(np.max(mix.d[n])),
                            float(np.max(mix.contributions[n]))])
            w.writerow(["total per km", "", "", float(np.max(mix.damage_per_km))])
            w.writerow(["life km", "", "", float(np.min(mix.life_km))])
    return paths
