"""The main job end to end: `fmbs run models/ice1_rig.py` writes HDF5 results and a plot."""

from pathlib import Path

import numpy as np

from fmbs import Results
from fmbs.cli import main

ROOT = Path(__file__).resolve().parents[2]


def test_run_demo_model(tmp_path, capsys):
    rc = main(["run", str(ROOT / "models" / "ice1_rig.py"), "--t-end", "0.2", "--out",
               str(tmp_path)])
    assert rc == 0
    printed = capsys.readouterr().out
    assert "static equilibrium" in printed
    res = Results.load(tmp_path / "ice1_rig.h5")
    assert res.info["status"] == "finished" and res.info["complete"]
    assert res.t[-1] == 0.2
    # started from static equilibrium: the four secondary springs carry the car body's weight
    fz = sum(res.channel(f"force/secondary_{k}/wrench")[0, 2] for k in ("1l", "1r", "2l", "2r"))
    np.testing.assert_allclose(fz, 33106.0 * 9.81, rtol=1e-8)
    assert (tmp_path / "ice1_rig.png").stat().st_size > 10_000


def test_run_reports_missing_script(tmp_path):
    try:
        main(["run", str(tmp_path / "nope.py")])
    except SystemExit as exc:
        assert "not found" in str(exc)
    else:
        raise AssertionError("expected SystemExit")
