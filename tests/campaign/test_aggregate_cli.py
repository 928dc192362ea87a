"""``fmbs campaign run`` (serial) and ``fmbs campaign report`` on a TOML study, and the
operational mix against a hand computation: Palmgren–Miner on a one-slope S–N curve,
N = ND (SD/S)^k, over the rainflow cycles of the channel, per km d = D / (V T / 1000)
(the SUV-frame chapter, eq. 4.7), D_total = Σ share·d (Dietz et al., §2)."""

import csv
from pathlib import Path

import numpy as np
import pytest

import fatigue
from fmbs import cli
from fmbs.campaign import load_campaign
from fmbs.campaign.aggregate import case_damage, figures, operational_mix
from fmbs.campaign.store import CaseStore
from fmbs.results import Results

ROOT = Path(__file__).resolve().parents[2]
K, ND, SD, V_KMH, T_END = 5.0, 1e6, 10.0, 36.0, 0.2


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study")
    path = folder / "study.toml"
    path.write_text(f"""
name = "mix"
seed = 5
output = "out"
[base]
script = "{ROOT / 'validation' / 'campaign_faults.py'}"
analysis = "simulate"
simulation = {{t_end = {T_END}}}
params = {{n_bars = 2}}
[grid]
length = [0.3, 0.4]
[[case]]
name = "bump"
params = {{length = 0.35}}
[damage]
channel = "joint/pin0/force:z"
sn = {{k_1 = {K}, k_2 = {K}, ND = {ND}, SD = {SD}, quantity = "range"}}
speed_kmh = {V_KMH}
[mix]
km_share = {{"length=0.3" = 0.7, "length=0.4" = 0.3}}
events_per_km = {{bump = 0.1}}
""")
    assert cli.main(["campaign", "run", str(path), "--scheduler", "serial",
                     "--no-progress"]) == 0
    return path


def _hand_damage(results_path):
    res = Results.load(results_path)
    y = res.select("joint/pin0/force:z")[1]
    rf = fatigue.rainflow(y)
    D = float(np.sum(rf.count * (rf.range / SD) ** K / ND))
    return D, V_KMH / 3.6 * (res.t[-1] - res.t[0]) / 1000.0


def test_mix_against_hand_computation(study):
    c = load_campaign(study)
    store = CaseStore(c.folder)
    D = {x.name: _hand_damage(store.result_path(x.key)) for x in c.cases}
    assert all(d > 0 for d, _ in D.values())
    expected = (0.7 * D["length=0.3"][0] / D["length=0.3"][1]
                + 0.3 * D["length=0.4"][0] / D["length=0.4"][1] + 0.1 * D["bump"][0])
    mix = operational_mix(c)
    assert float(mix.damage_per_km) == pytest.approx(expected, rel=1e-12)
    assert float(mix.life_km) == pytest.approx(1.0 / expected, rel=1e-12)
    d, kind = case_damage(c, c.by_name("bump"))
    assert kind == "event" and float(d) == pytest.approx(D["bump"][0], rel=1e-12)


def test_report_files(study, capsys):
    assert cli.main(["campaign", "report", str(study)]) == 0
    out = load_campaign(study).folder / "report"
    names = {p.name for p in out.iterdir()}
    assert {"cases.csv", "figures.csv", "damage.csv", "mix.csv",
            "damage_vs_length.png"} <= names
    rows = list(csv.reader(open(out / "mix.csv")))
    total = float(rows[-2][3])
    assert total == pytest.approx(float(operational_mix(load_campaign(study)).damage_per_km),
                                  rel=1e-12)
    peaks = [r for r in figures(load_campaign(study)) if r["figure"] == "joint/pin0/force:z"
             and r["kind"] == "peak"]
    assert len(peaks) == 3 and all(r["value"] > 0 for r in peaks)


def test_cli_errors(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('output = "o"\n[base]\nscript = "nowhere.py"\nanalysis = "simulate"\n'
                   '[[case]]\nname = "a"\n')
    assert cli.main(["campaign", "run", str(bad)]) == cli.EXIT_FAILED
    assert "`script` 'nowhere.py' not found" in capsys.readouterr().err
    assert cli.main(["campaign", "run", str(tmp_path / "none.toml")]) == cli.EXIT_FAILED
