"""Durability cases (``fmbs durability`` configs of the .npz route) in a campaign, and their
operational mix, against the hand computation of tests/stress/test_durability.py: a 1-slope
S–N curve (k = 5, ND = 1e6, SD = 100 MPa); straight: 100 cycles of 80 MPa per 0.1 km,
switch: 2 cycles of 160 MPa per passage, 0.1 per km; location L2 sees half the stress."""

import numpy as np
import pytest

from fmbs.campaign import Campaign, run_campaign
from fmbs.campaign.aggregate import case_damage, operational_mix

CONFIG = """output = "report"
[body]
name = "bar"
[stress]
matrix = "B.npz"
[sn]
k_1 = 5.0
ND = 1e6
SD = 100.0
k_2 = 5.0
quantity = "amplitude"
[mean_stress]
method = "none"
[[condition]]
name = "straight"
history = "a.npz"
speed_kmh = 36.0
km_share = 1.0
[[condition]]
name = "switch"
history = "b.npz"
speed_m_s = 5.0
events_per_km = 0.1
"""


def _config(folder, scale):
    folder.mkdir()
    np.savez(folder / "B.npz", matrix=scale * np.array([[1.0], [0.5]]),
             columns=np.array(["F.fz"]), locations=np.array(["L1", "L2"]),
             components=np.array(["sx"]), points=np.array([[0.0, 0, 0], [1.0, 0, 0]]))
    for name, amp, n in (("a", 80.0, 100), ("b", 160.0, 2)):
        t = np.linspace(0.0, 10.0, n * 20 + 1)
        np.savez(folder / f"{name}.npz", t=t,
                 y=(-amp * np.cos(2 * np.pi * n * t / 10))[:, None], columns=np.array(["F.fz"]))
    (folder / "d.toml").write_text(CONFIG)
    return str(folder / "d.toml")


def test_durability_cases_and_their_mix(tmp_path):
    cases = [{"name": "empty", "config": _config(tmp_path / "empty", 1.0)},
             {"name": "laden", "config": _config(tmp_path / "laden", 2.0)}]
    c = Campaign.from_cases(cases, base={"analysis": "durability"}, folder=tmp_path / "out",
                            mix={"km_share": {"empty": 0.75, "laden": 0.25}})
    s = run_campaign(c, scheduler="serial", progress=False)
    assert s.finished == 2, s.failures
    d = np.array([100 * a**5 / 1e6 / 0.1 + 0.1 * 2 * (2 * a) ** 5 / 1e6 for a in (0.8, 0.4)])
    empty, kind = case_damage(c, c.by_name("empty"))
    assert kind == "km"
    np.testing.assert_allclose(empty, d, rtol=1e-12)
    np.testing.assert_allclose(case_damage(c, c.by_name("laden"))[0], 32 * d, rtol=1e-12)
    mix = operational_mix(c)
    np.testing.assert_allclose(mix.damage_per_km, (0.75 + 0.25 * 32) * d, rtol=1e-12)
    np.testing.assert_allclose(mix.life_km, 1 / ((0.75 + 0.25 * 32) * d), rtol=1e-12)


def test_durability_case_takes_no_params(tmp_path):
    cfg = _config(tmp_path / "c", 1.0)
    with pytest.raises(ValueError, match="a durability case takes only `config`"):
        Campaign.from_cases([{"name": "x", "config": cfg, "params": {"a": 1}}],
                            base={"analysis": "durability"}, folder=tmp_path / "out")
