"""The case table (fmbs/campaign/cases.py): keys against the documented canonical form, the
seeds against numpy's SeedSequence, and the checks of a definition before any run."""

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from fmbs.campaign import Campaign, load_campaign
from fmbs.campaign.cases import canonical_json, case_key

SCRIPT = "def build_model(length=0.5, width=0.05, n_bars=2):\n    pass\n"


@pytest.fixture
def script(tmp_path):
    p = tmp_path / "model.py"
    p.write_text(SCRIPT)
    return p


def _campaign(tmp_path, script, cases, **kw):
    base = {"script": str(script), "analysis": "simulate", "simulation": {"t_end": 0.1}}
    return Campaign.from_cases(cases, base={**base, **kw.pop("base", {})},
                               folder=tmp_path / "out", **kw)


def test_key_is_sha256_of_the_documented_canonical_json(script):
    """Reference: the format of the module docstring written out by hand (sorted keys, no
    spaces, floats by repr)."""
    sha = hashlib.sha256(SCRIPT.encode()).hexdigest()
    text = ('{"analysis":"simulate","options":{"t_end":0.1},"params":{"length":0.4,'
            '"n_bars":3},"script":"' + sha + '"}')
    assert case_key(sha, "simulate", {"n_bars": 3, "length": 0.4}, {"t_end": 0.1}) == \
        hashlib.sha256(text.encode()).hexdigest()[:16]
    assert canonical_json({"b": 1, "a": [0.1, np.float64(0.2)]}) == '{"a":[0.1,0.2],"b":1}'


def test_keys_stable_and_distinct(tmp_path, script):
    c = _campaign(tmp_path, script, [{"name": "a", "params": {"length": 0.1}},
                                     {"name": "b", "params": {"length": 0.1 + 2**-56}},
                                     {"name": "c", "params": {"length": 0.30000000000000004}},
                                     {"name": "d", "params": {"length": 0.3}}])
    keys = {x.name: x.key for x in c.cases}
    assert keys["a"] != keys["b"] and keys["c"] != keys["d"]  # repr tells them apart
    again = _campaign(tmp_path, script, [{"name": "d", "params": {"length": 0.3}}])
    assert again.cases[0].key == keys["d"]
    script.write_text(SCRIPT + "# an edit\n")  # a new script hash: new keys
    edited = _campaign(tmp_path, script, [{"name": "d", "params": {"length": 0.3}}])
    assert edited.cases[0].key != keys["d"]


def test_a_seed_is_the_campaign_seed_and_the_case_key_alone(tmp_path, script):
    """Each case's stream is numpy's SeedSequence(campaign seed, spawn_key = the key's two
    32-bit words): the same for any order of the definition and when other cases are added
    (their files stay valid); another campaign seed gives other streams."""
    defs = [{"name": f"c{i}", "params": {"length": 0.1 * (i + 1)}} for i in range(5)]
    a = _campaign(tmp_path, script, defs, seed=7)
    b = _campaign(tmp_path, script, defs[::-1], seed=7)
    more = _campaign(tmp_path, script, defs + [{"name": "c9", "params": {"length": 0.77}}],
                     seed=7)
    assert [x.key for x in a.cases] == sorted(x.key for x in a.cases)
    by_name = {x.name: x for x in more.cases}
    for x, y in zip(a.cases, b.cases):
        assert (x.name, x.index, x.seed) == (y.name, y.index, y.seed)
        k = int(x.key, 16)
        expect = np.random.SeedSequence(7, spawn_key=(k >> 32, k & 0xFFFFFFFF))
        np.testing.assert_array_equal(x.seed_sequence().generate_state(4),
                                      expect.generate_state(4))
        assert by_name[x.name].seed == x.seed
    c = _campaign(tmp_path, script, defs, seed=8)
    assert a.cases[0].seed_sequence().generate_state(1) != c.cases[0].seed_sequence(
    ).generate_state(1)


def test_toml_grid_and_cases(tmp_path, script):
    (tmp_path / "study.toml").write_text(f"""
name = "s"
seed = 3
output = "out"
[base]
script = "{script.name}"
analysis = "simulate"
simulation = {{t_end = 0.2, rtol = 1e-5}}
params = {{n_bars = 2}}
[grid]
length = [0.4, 0.5]
width = [0.04, 0.05]
[[case]]
name = "long"
params = {{length = 0.8}}
[mix]
km_share = {{"length=0.4,width=0.04" = 0.5, long = 0.5}}
""")
    c = load_campaign(tmp_path / "study.toml")
    assert len(c.cases) == 5 and c.folder == tmp_path / "out"
    long = c.by_name("long")
    assert long.params == {"n_bars": 2, "length": 0.8} and long.options["rtol"] == 1e-5
    assert c.by_name("length=0.5,width=0.04").params == {"n_bars": 2, "length": 0.5,
                                                         "width": 0.04}
    assert c.mix == {"length=0.4,width=0.04": ("km_share", 0.5), "long": ("km_share", 0.5)}
    json.dumps([x.spec() for x in c.cases])  # plain data for the workers


@pytest.mark.parametrize("change, message", [
    ({"base": {"scirpt": "x.py"}}, "unknown key 'scirpt' (did you mean 'script'?)"),
    ({"base": {"script": "missing.py"}}, "`script` 'missing.py' not found"),
    ({"base": {"analysis": "transient"}}, "`analysis` must be one of"),
    ({"base": {"simulation": {"t_end": -1.0}}}, "case 'a': `simulation`:"),
    ({"base": {"simulation": {"rtol": 1e-6}}}, "`simulation` needs `t_end`"),
    ({"base": {"simulation": {"t_end": 1.0, "stepsize": 1}}}, "unknown key 'stepsize'"),
    ({"cases": [{"name": "a", "params": {"lenght": 1.0}}]},
     "build_model() of 'model.py' has no argument 'lenght'"),
    ({"cases": [{"name": "a"}, {"name": "a", "params": {"n_bars": 3}}]},
     "case names used twice: ['a']"),
    ({"cases": [{"name": "a"}, {"name": "b"}]}, "cases 'a' and 'b' are the same case"),
    ({"cases": [{"name": "a", "params": {"rng": 1}}]}, "`params.rng` is set by the campaign"),
    ({"mix": {"km_share": {"a": 0.6}}}, "the km shares sum to 0.6, not 1"),
    ({"mix": {"km_share": {"b": 1.0}}}, "`km_share` names no case 'b'"),
    ({"mix": {"kmshare": {"a": 1.0}}}, "unknown key 'kmshare'"),
    ({"damage": {"channel": "x", "sn": {"k_1": 5, "ND": 2e6, "SD": 50, "quantity": "amp"}}},
     "[damage] sn:"),
    ({"damage": {"channel": "x", "sn": {"k_1": 5, "ND": 2e6, "SD": 50}}},
     "exactly one of `speed_kmh` or `speed_param`"),
])
def test_definition_errors_name_the_field(tmp_path, script, change, message):
    cases = change.pop("cases", [{"name": "a"}])
    with pytest.raises(ValueError) as err:
        _campaign(tmp_path, script, cases, **change)
    assert message in str(err.value)
    assert not (tmp_path / "out").exists()  # nothing opened or created


def test_bad_toml_and_missing_file(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        load_campaign(tmp_path / "none.toml")
    (tmp_path / "bad.toml").write_text("name = \n")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_campaign(tmp_path / "bad.toml")
    (tmp_path / "empty.toml").write_text('output = "o"\n')
    with pytest.raises(ValueError, match="no cases"):
        load_campaign(tmp_path / "empty.toml")
    assert Path(tmp_path / "o").exists() is False
