"""`fmbs durability` from a model script (fmbs.stress.durability_model): a short fmbs run of
models/carbody_beam.py saved to .h5 and a covariance condition of its linearization, against
the same chain assembled from the library calls by hand (1e-9: the same arithmetic, so only
round-off may differ), and the errors of the model route."""

from pathlib import Path

import numpy as np
import pytest

import fatigue
import fmbs
from fmbs.linear.covariance import covariance
from fmbs.results import Results
from fmbs.statics import static_equilibrium
from fmbs.stress.correction import MeanStressCorrection
from fmbs.stress.durability import ConfigError, durability
from fmbs.stress.frequency_domain import spectral_fatigue, stress_covariance
from fmbs.stress.linear_loads import body_load_statespace
from fmbs.stress.loads import BodyLoads
from fmbs.stress.stress_matrix import StressMatrix
from fmbs.stress.time_domain import time_domain_fatigue
from models import carbody_beam as cb

SCRIPT = Path(cb.__file__).resolve()
T_RUN = 0.3  # s: the front foot's bump (0–0.1 s) and the beam's ringing after it
CONFIG = f"""output = "report"
[model]
script = "{SCRIPT}"
body = "beam"
[stress]
method = "D"
locations = [{{node = 41, layer = "y+z-"}}, {{node = 21, layer = "y+z-"}}]
components = ["xx"]
unit = "MPa"
[sn]
k_1 = 5.0
ND = 2e6
SD = 100.0
k_2 = 5.0
quantity = "amplitude"
[mean_stress]
method = "none"
[[condition]]
name = "bump"
results = "straight.h5"
speed_m_s = 20.0
km_share = 0.3
[[condition]]
name = "rough"
analysis = "covariance"
params = {{rms_mm = 1.0, corner_hz = 20.0}}
duration_s = 50.0
spectral = "dirlik"
speed_m_s = 20.0
km_share = 0.7
"""


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("dur")
    s = cb.build_model().finalize()
    eq = static_equilibrium(s)
    fmbs.simulate(s, T_RUN, q0=eq.q, dt_out=0.002, out=folder / "straight.h5")
    (folder / "d.toml").write_text(CONFIG)
    return folder, s


def test_damage_per_km_equals_the_library_chain(run):
    folder, s = run
    res = durability(folder / "d.toml")
    bs = cb.stress_bodies()["beam"]
    from fmbs.stress.locations import Location

    locs = [Location(node=41, layer="y+z-"), Location(node=21, layer="y+z-")]
    M = bs.stress_load_matrix("D", locs, ["xx"])
    S = StressMatrix(M.matrix * 1e-6, M.columns, [x.label() for x in locs], ["xx"],
                     M.offset * 1e-6)
    curve = fatigue.SNCurve(k_1=5.0, ND=2e6, SD=100.0, k_2=5.0, quantity="amplitude")
    corr = MeanStressCorrection("none")
    loads = BodyLoads.from_results(s, Results.load(folder / "straight.h5"), "beam")
    td = time_domain_fatigue(S, loads, curve, corr)
    d_bump = np.array([td[k].damage for k in S.locations]) / (20.0 * T_RUN / 1000.0)
    lin, ex = cb.linear_condition(rms_mm=1.0, corner_hz=20.0)
    cov = covariance(body_load_statespace(lin, "beam"), ex, "lyapunov", order=2,
                     outputs=list(S.columns))  # P(σ) = B P(y) Bᵀ: the code takes C_σ = B C_y
    fd = spectral_fatigue(stress_covariance(cov, S), curve, corr, duration=50.0)
    d_rough = np.array([fd[f"{k}.xx"].damage["dirlik"] for k in S.locations]) / (
        20.0 * 50.0 / 1000.0)
    expect = 0.3 * d_bump + 0.7 * d_rough
    assert np.all(d_bump > 0) and np.all(d_rough > 0)
    np.testing.assert_allclose(res.mix.per_condition["bump"], 0.3 * d_bump, rtol=1e-9)
    np.testing.assert_allclose(res.mix.per_condition["rough"], 0.7 * d_rough, rtol=1e-9)
    np.testing.assert_allclose(res.mix.damage_per_km, expect, rtol=1e-9)
    for f in ("report.md", "report.html", "damage.vtu", "damage_map.png", "history_bump.png",
              "rainflow_bump.png", "sn_bump.png", "damage_conditions.png"):
        assert (folder / "report" / f).is_file(), f


@pytest.mark.parametrize("change, message", [
    (('body = "beam"', 'body = "bogie"'), r"'bogie' is not a body of stress_bodies\(\)"),
    (("node = 21,", "node = 999,"), "node 999 is not on the body"),
    (('method = "D"', 'method = "A"'), "method A needs the loads of a rigid-body model"),
    (('spectral = "dirlik"', 'spectral = "rayleigh"'), "`spectral` must be one of"),
    (('km_share = 0.3', 'km_share = 0.3\nquasi_static = true'), "goes with `max_excitation_hz`"),
    (('km_share = 0.3', 'km_share = 0.2'), r"km shares .* sum to 0.9, not 1"),
])
def test_model_route_errors(run, change, message):
    folder, _ = run
    cfg = folder / "bad.toml"
    cfg.write_text(CONFIG.replace(*change).replace('output = "report"', 'output = "bad"'))
    with pytest.raises(ConfigError, match=message):
        durability(cfg)
    assert not (folder / "bad").exists()


def test_results_of_another_model(run, tmp_path):
    folder, _ = run
    other = Results.load(folder / "straight.h5")
    other.info["model"] = "quarter_car"
    other.save(tmp_path / "other.h5")
    (tmp_path / "d.toml").write_text(CONFIG.replace("straight.h5", "other.h5"))
    with pytest.raises(ConfigError, match="a run of model 'quarter_car'"):
        durability(tmp_path / "d.toml")


def test_quasi_static_check_is_written_into_the_report(run):
    """The first bending mode (8.9 Hz) is below 3 × 10 Hz: the SUV-frame chapter's range
    check fails and says so in the report."""
    folder, _ = run
    cfg = folder / "qs.toml"
    cfg.write_text(CONFIG.replace('output = "report"', 'output = "qs"').replace(
        "km_share = 0.3", "km_share = 0.3\nquasi_static = true\nmax_excitation_hz = 10.0"))
    res = durability(cfg)
    assert any("below 3 × the highest excitation frequency (10 Hz)" in n for n in res.notes)
    assert "below 3 × the highest" in (folder / "qs" / "report.md").read_text()


def test_covariance_condition_in_a_worker_equals_it_here(run, monkeypatch):
    """The covariance condition runs in a worker process on two or more cores (module
    docstring of durability_model) and here with FMBS_DURABILITY_PROCESSES=1: the same code on
    the same input, the worker with one BLAS thread, so the same damage to round-off (1e-10;
    measured: equal bit for bit); an error of the worker's linear_condition reaches the user
    as here; a bad setting is named."""
    import fmbs.stress.durability_model as dm

    folder, _ = run
    started = []
    real = dm._linear_workers
    monkeypatch.setattr(dm, "_linear_workers", lambda cfg: started.append(real(cfg))
                        or started[-1])
    monkeypatch.setenv("FMBS_DURABILITY_PROCESSES", "2")
    there = durability(folder / "d.toml", report=False)
    assert started[-1] is not None and set(started[-1][1]) == {"rough"}
    monkeypatch.setenv("FMBS_DURABILITY_PROCESSES", "1")
    here = durability(folder / "d.toml", report=False)
    assert started[-1] is None
    np.testing.assert_allclose(there.mix.damage_per_km, here.mix.damage_per_km, rtol=1e-10)
    cfg = folder / "neg.toml"
    cfg.write_text(CONFIG.replace("corner_hz = 20.0}", "corner_hz = 20.0, wrong = 1}"))
    for processes in ("2", "1"):
        monkeypatch.setenv("FMBS_DURABILITY_PROCESSES", processes)
        with pytest.raises(ConfigError, match=r"condition 'rough': linear_condition"):
            durability(cfg, report=False)
    monkeypatch.setenv("FMBS_DURABILITY_PROCESSES", "two")
    with pytest.raises(ConfigError, match="FMBS_DURABILITY_PROCESSES must be a whole number"):
        durability(folder / "d.toml", report=False)


DYING = """import multiprocessing
import os

from models.carbody_beam import SIMULATION, build_model, stress_bodies  # noqa: F401
from models.carbody_beam import linear_condition as _linear_condition


def linear_condition(**params):
    if multiprocessing.parent_process() is not None:  # the worker dies mid-condition
        os._exit(3)
    return _linear_condition(**params)
"""


def test_a_worker_that_dies_costs_only_the_time(run, monkeypatch):
    """A script whose linear_condition kills its worker process (os._exit): the condition is
    computed here instead (once: counted here), and the damage is that of the run done here
    (1e-10)."""
    import fmbs.stress.durability_model as dm

    folder, _ = run
    here = []
    real = dm._linear
    monkeypatch.setattr(dm, "_linear", lambda *a: here.append(a[2]) or real(*a))
    (folder / "dying.py").write_text(DYING)
    (folder / "dying.toml").write_text(CONFIG.replace(str(SCRIPT), str(folder / "dying.py"))
                                       .replace('output = "report"', 'output = "dying"'))
    monkeypatch.setenv("FMBS_DURABILITY_PROCESSES", "2")
    res = durability(folder / "dying.toml", report=False)
    assert here == ["rough"]
    monkeypatch.setenv("FMBS_DURABILITY_PROCESSES", "1")
    ref = durability(folder / "d.toml", report=False)
    np.testing.assert_allclose(res.mix.damage_per_km, ref.mix.damage_per_km, rtol=1e-10)
