"""The main job's chain on the ICE-1 coach (models/ice1_chain.py, examples/durability_ice1.toml):
the durability config parses and runs on a short run of the flexible coach."""

import tomllib
from pathlib import Path

import numpy as np
import pytest

from fmbs.simulate import simulate
from fmbs.stress.durability import durability
from models import ice1_chain

ROOT = Path(__file__).resolve().parents[2]


def test_durability_config_runs_on_a_short_run(tmp_path):
    """0.1 s of the main job's run (from its static start), then the example config's
    time-domain condition with its paths redirected: six hot spots on the carbody's fibres,
    their stresses about the static ±29 MPa of midspan (|σ| ≤ 35 MPa, test_carbody_fe),
    finite damage and a life in km, the report written."""
    s = ice1_chain.build_model(t_end=0.1).finalize()
    h5 = tmp_path / f"{s.name}.h5"
    simulate(s, 0.1, **{k: ice1_chain.SIMULATION[k] for k in ("formulation", "rtol", "atol",
                                                              "atol_v", "dt_out")}, out=h5)
    raw = tomllib.loads((ROOT / "examples" / "durability_ice1.toml").read_text())
    raw["output"] = str(tmp_path / "report")
    raw["model"]["script"] = str(ROOT / "models" / "ice1_chain.py")
    # the time-domain condition alone (the covariance condition's harmonic balance takes
    # about a minute: test_covariance_condition_inputs_and_excitation checks its pieces)
    raw["condition"] = [dict(raw["condition"][0], results=str(h5), km_share=1.0)]
    res = durability(raw)
    assert len(res.matrix.locations) == 6
    t, sig = res.histories["scenario_3_300kmh"]
    assert t[-1] - t[0] > 0.09 and np.abs(sig).max() < 35.0
    D = np.asarray(res.mix.damage_per_km)
    assert np.all(np.isfinite(D)) and np.all(D >= 0)
    assert np.all(np.asarray(res.mix.life_km) > 0)
    assert any((tmp_path / "report").glob("*.md")) or any((tmp_path / "report").glob("*.html"))


def test_covariance_condition_inputs_and_excitation():
    """The covariance condition's pieces (ice1_chain.linear_condition; the run itself, a
    harmonic balance of about a minute, is in the durability example): the coach built with
    the rails as inputs has the four rail inputs of each wheelset, and the ERRI excitation
    drives each of them with the wheelset's delay behind the leading one (0, 2.5, 19, 21.5 m
    at 200 km/h) and a bandwidth of 2πV/λ_min."""
    from models import ice1_coach as coach

    s = coach.stability_build("bearings", track="flexible", carbody="flexible")(
        200 / 3.6, "inputs", 0.1).finalize()
    names = [n for w, _ in coach.wheelset_offsets() for n in coach.rail_inputs(w)]
    assert set(names) <= set(s.input_names) and len(names) == 16
    ex = ice1_chain.rail_excitation(200.0)
    bandwidth = 2 * np.pi * (200 / 3.6) / ice1_chain.LINEAR_WAVELENGTH
    assert ex.bandwidth == pytest.approx(bandwidth)
    vertical = next(p for p in ex.processes if p.name == "vertical")
    delays = {d.input: d.distance for d in vertical.drives}
    for w, x in zip(("11", "12", "21", "22"), (0.0, 2.5, 19.0, 21.5)):
        assert delays[f"z_left_{w}"] == pytest.approx(x, abs=1e-12)
    with pytest.raises(ValueError, match="speed_kmh"):
        ice1_chain.linear_condition(speed_kmh=-1.0)
    with pytest.raises(ValueError, match="rails"):
        coach.build_model(rails="input")
