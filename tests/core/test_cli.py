"""The command line: `fmbs run` never destroys a result and speaks plainly (issue 12 §3),
`fmbs channels|plot|export`, `--version`, `python -m fmbs`.

Small models in temporary scripts (a pendulum); the demo model once."""

import csv
import importlib.metadata
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from fmbs import Results, warmup
from fmbs.cli import main

ROOT = Path(__file__).resolve().parents[2]

PENDULUM = """\
import fmbs

SIMULATION = dict(t_end=0.2, dt_out=0.01, plot=["joint/pin/angle", "joint/pin/force:z"])


def build_model():
    m = fmbs.Model("pendulum", gravity=(0, 0, -9.81))
    bar = m.add_body("bar", mass=1.0, inertia=(0.01, 0.01, 0.01), com=(0.5, 0, 0))
    m.add_revolute("pin", m.ground.add_marker("o", z_axis=(0, 1, 0)),
                   bar.add_marker("o", z_axis=(0, 1, 0)))
    return m
"""


def script(tmp_path, text, name="model.py"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def fmbs_cli(*args):
    return main([str(a) for a in args])


def fmbs_lines(err):
    """The lines fmbs printed to stderr, without the progress bar's and the first run's
    compile notice (fmbs/warmup.py), which a cold kernel cache adds."""
    return [ln for ln in err.replace("\r", "\n").splitlines()
            if ln.startswith("fmbs:") and not ln.startswith(warmup.NOTICE[:25])]


def stderr_lines(captured):
    return fmbs_lines(captured.err)


@pytest.fixture(scope="module")
def good_run(tmp_path_factory):
    """A finished pendulum run: (script, out folder, bytes of its h5 and png)."""
    tmp = tmp_path_factory.mktemp("good")
    model = script(tmp, PENDULUM)
    out = tmp / "out"
    assert fmbs_cli("run", model, "--out", out) == 0
    return model, out


def copy_of(good_run, tmp_path):
    model, out = good_run
    dest = tmp_path / "out"
    dest.mkdir()
    files = {}
    for name in ("pendulum.h5", "pendulum.png"):
        files[name] = (out / name).read_bytes()
        (dest / name).write_bytes(files[name])
    return model, dest, files


@pytest.mark.parametrize("option, value", [("--rtol", "0"), ("--atol", "-1"), ("--dt-out", "0"),
                                           ("--dt-out", "-0.01")])
def test_bad_option_is_refused_before_anything_is_written(good_run, tmp_path, capsys, option,
                                                         value):
    """Issue 12: each of these overwrote a good out/<model>.h5 with an empty file marked
    'running' (--dt-out 0 a ZeroDivisionError, --dt-out -0.01 an IndexError)."""
    model, out, files = copy_of(good_run, tmp_path)
    capsys.readouterr()
    assert fmbs_cli("run", model, "--out", out, option, value) == 1
    captured = capsys.readouterr()
    assert stderr_lines(captured) == [ln for ln in captured.err.splitlines()]
    (line,) = stderr_lines(captured)
    assert line.startswith(f"fmbs: {option}: `{option[2:].replace('-', '_')}` must be")
    assert "Traceback" not in captured.err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == files


BREAKING = PENDULUM.replace("import fmbs\n", """import fmbs
import numpy as np
from numba import njit


@njit
def breaks(t, x, xd, lam, params, w):
    if t > 0.1:
        w[0] = np.nan
""").replace("    return m",
              "    m.add_user_force('bad', 'ground.o', bar.marker('o'), breaks)\n    return m")


def test_failed_run_keeps_the_good_result_and_names_the_partial_file(good_run, tmp_path,
                                                                    capsys):
    """A run that fails at t = 0.1 s (a NaN force) keeps its points as pendulum.failed.h5;
    the good pendulum.h5 and pendulum.png of the earlier run stay as they were."""
    _, out, files = copy_of(good_run, tmp_path)
    model = script(tmp_path, BREAKING)
    capsys.readouterr()
    assert fmbs_cli("run", model, "--out", out) == 1
    lines = stderr_lines(capsys.readouterr())
    res = Results.load(out / "pendulum.failed.h5")
    assert res.info["status"] == "failed" and 0.08 < res.t[-1] <= 0.1
    assert lines[0].startswith("fmbs: simulation of 'pendulum' failed: ")
    assert lines[1] == (f"fmbs: the {len(res)} output points up to the failure are in "
                        f"{out}/pendulum.failed.h5; {out}/pendulum.h5 is unchanged")
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.name in files} == files
    assert sorted(p.name for p in out.iterdir()) == ["pendulum.failed.h5", "pendulum.h5",
                                                     "pendulum.png"]


def test_bad_simulation_dict_names_the_script(tmp_path, capsys):
    bad = script(tmp_path, PENDULUM.replace("dt_out=0.01", "dtout=0.01"))
    assert fmbs_cli("run", bad, "--out", tmp_path / "out") == 1
    (line,) = stderr_lines(capsys.readouterr())
    assert "SIMULATION has the unknown key 'dtout' (did you mean 'dt_out'?)" in line
    bad = script(tmp_path, PENDULUM.replace("dt_out=0.01", "dt_out=0.01, rtol=0"))
    assert fmbs_cli("run", bad, "--out", tmp_path / "out") == 1
    (line,) = stderr_lines(capsys.readouterr())
    assert f"SIMULATION['rtol'] in {bad}: `rtol` must be a positive" in line
    bad = script(tmp_path, PENDULUM.replace("dt_out=0.01", "dt_out=0.01, keep_jacobian=1"))
    assert fmbs_cli("run", bad, "--out", tmp_path / "out") == 1
    (line,) = stderr_lines(capsys.readouterr())
    assert f"SIMULATION['keep_jacobian'] in {bad}: must be True or False, got 1." in line
    bad = script(tmp_path, PENDULUM.replace("dt_out=0.01", "dt_out=0.01, ndf='yes'"))
    assert fmbs_cli("run", bad, "--out", tmp_path / "out") == 1
    (line,) = stderr_lines(capsys.readouterr())
    assert f"SIMULATION['ndf'] in {bad}: must be True or False, got 'yes'." in line
    bad = script(tmp_path, PENDULUM.replace("dt_out=0.01", "dt_out=0.01, linear_solver='lu'"))
    assert fmbs_cli("run", bad, "--out", tmp_path / "out") == 1
    (line,) = stderr_lines(capsys.readouterr())
    assert (f"SIMULATION['linear_solver'] in {bad}: must be one of ('auto', 'dense', "
            "'sparse'), got 'lu'.") in line
    assert not (tmp_path / "out").exists()


def test_unknown_plot_channel_is_refused_before_the_run(tmp_path, capsys):
    bad = script(tmp_path, PENDULUM.replace("joint/pin/force:z", "joint/pin/forse:z"))
    assert fmbs_cli("run", bad, "--out", tmp_path / "out") == 1
    (line,) = stderr_lines(capsys.readouterr())
    assert "SIMULATION['plot']: Unknown channel 'joint/pin/forse'; close matches: " \
           "'joint/pin/force'" in line
    assert not (tmp_path / "out").exists()


def test_model_error_prints_message_and_script_line(tmp_path, capsys):
    """Issue 12: good messages reached the user as 16-22-line tracebacks."""
    text = PENDULUM.replace("inertia=(0.01, 0.01, 0.01)", "inertia=(0.01, 0.01)")
    bad = script(tmp_path, text)
    line_no = 1 + text.splitlines().index(next(ln for ln in text.splitlines()
                                               if "inertia=(0.01, 0.01)" in ln))
    assert fmbs_cli("run", bad, "--out", tmp_path / "out") == 1
    captured = capsys.readouterr()
    assert stderr_lines(captured) == [
        "fmbs: ValueError: body 'bar': `inertia` must be 3 values or 3×3, got shape "
        "(2,).",
        f"fmbs:   from {bad}, line {line_no}, in build_model (--debug shows the traceback)"]
    assert "Traceback" not in captured.err
    assert fmbs_cli("run", bad, "--out", tmp_path / "out", "--debug") == 1
    assert "Traceback (most recent call last)" in capsys.readouterr().err


def test_error_inside_finalize_names_the_stage(tmp_path, capsys):
    bad = script(tmp_path, PENDULUM.replace(
        "    return m", "    m.add_body('lost', mass=1.0, inertia=(1.0, 1.0, 1.0))\n    return m"))
    assert fmbs_cli("run", bad, "--out", tmp_path / "out") == 1
    assert stderr_lines(capsys.readouterr()) == [
        "fmbs: ValueError: body 'lost' is connected to nothing (no joint, driver or force "
        "element); connect it or add it with free=True.",
        f"fmbs:   in finalize() of the model of {bad} (--debug shows the traceback)"]


def test_syntax_error_names_file_and_line(tmp_path, capsys):
    bad = script(tmp_path, PENDULUM.replace("def build_model():", "def build_model()"))
    assert fmbs_cli("run", bad) == 1
    lines = stderr_lines(capsys.readouterr())
    assert lines[0].startswith("fmbs: SyntaxError: ")
    assert lines[1].startswith(f"fmbs:   from {bad}, line 6")


RAMP = PENDULUM.replace("def build_model():", "def build_model(t_end=1.0):").replace(
    "    return m", "    m.add_force('push', bar.add_marker('p'), force=(0.0, "
    "fmbs.timefn.smooth_step(0.0, t_end, 0.0, 1.0), 0.0))\n    return m")


def test_t_end_reaches_build_model(tmp_path):
    """The model lays out its excitation for t_end (as the wheelset demo does its track): a
    smooth step from 0 to 1 N over [0, t_end] ends at exactly 1 N when --t-end is passed on
    (it would be 0.5 N at t = 0.5 s of a step built for the default t_end = 1 s)."""
    model = script(tmp_path, RAMP)
    assert fmbs_cli("run", model, "--out", tmp_path, "--t-end", "0.5", "--no-plot") == 0
    res = Results.load(tmp_path / "pendulum.h5")
    assert res.t[-1] == 0.5 and res.channel("force/push/force")[-1, 1] == 1.0


def test_build_model_needing_other_arguments_is_refused(tmp_path, capsys):
    model = script(tmp_path, PENDULUM.replace("def build_model():", "def build_model(n):"))
    assert fmbs_cli("run", model) == 1
    (line,) = stderr_lines(capsys.readouterr())
    assert "build_model() needs the argument(s) n; fmbs run can pass only t_end" in line


def test_missing_script(tmp_path, capsys):
    assert fmbs_cli("run", tmp_path / "nope.py") == 1
    assert stderr_lines(capsys.readouterr()) == [f"fmbs: model script '{tmp_path}/nope.py' "
                                                 f"not found."]


def test_version_and_python_m_fmbs(capsys):
    expected = f"fmbs {importlib.metadata.version('fmbs')}"
    with pytest.raises(SystemExit) as exc:
        fmbs_cli("--version")
    assert exc.value.code == 0 and capsys.readouterr().out.strip() == expected
    done = subprocess.run([sys.executable, "-m", "fmbs", "--version"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == expected


def test_channels_lists_name_unit_components_description(good_run, capsys):
    _, out = good_run
    capsys.readouterr()
    assert fmbs_cli("channels", out / "pendulum.h5") == 0
    printed = capsys.readouterr().out.splitlines()
    res = Results.load(out / "pendulum.h5")
    assert printed[0].endswith(f"status finished, 21 points, t = 0 to 0.2 s, "
                               f"{len(res.names())} channels")
    for name in res.names():
        spec = res.channels[name][0]
        (line,) = [ln for ln in printed if ln.split()[0] == name]
        assert re.split(r"\s{2,}", line, maxsplit=3) == [
            name, spec.unit or "-", " ".join(spec.components) or "-", spec.description]


def test_plot_command(good_run, tmp_path, capsys):
    _, out = good_run
    png = tmp_path / "pin.png"
    assert fmbs_cli("plot", out / "pendulum.h5", "joint/pin/force:z", "joint/pin/angle",
                    "-o", png) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert fmbs_cli("plot", out / "pendulum.h5", "joint/pin/force:w", "-o", png) == 1
    (line,) = stderr_lines(capsys.readouterr())
    assert "Channel 'joint/pin/force' has no component 'w'; its components are x, y, z" in line


def test_export_csv_reads_back_exactly(good_run, tmp_path):
    _, out = good_run
    res = Results.load(out / "pendulum.h5")
    path = tmp_path / "p.csv"
    assert fmbs_cli("export", out / "pendulum.h5", "--csv", "-o", path) == 0
    with open(path, newline="") as f:
        header = next(csv.reader(f))
    values = np.loadtxt(path, delimiter=",", skiprows=1)
    assert header[:4] == ["t [s]", "body/bar/position:x [m]", "body/bar/position:y [m]",
                          "body/bar/position:z [m]"]
    expected = np.hstack([res.t[:, None]] + [res.channel(n).reshape(len(res), -1)
                                             for n in res.names()])
    np.testing.assert_array_equal(values, expected)  # 17 digits: every float64 exactly
    assert fmbs_cli("export", out / "pendulum.h5", "--csv", "--by-group", "-o", tmp_path) == 0
    groups = sorted(p.name for p in tmp_path.glob("pendulum.*.csv"))
    assert groups == ["pendulum.body.bar.csv", "pendulum.joint.pin.csv", "pendulum.system.csv"]
    joint = np.loadtxt(tmp_path / "pendulum.joint.pin.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(joint[:, -1], res.channel("joint/pin/angle"))
    assert fmbs_cli("export", out / "pendulum.h5", "--csv", "-o", path, "--channels",
                    "joint/pin/force:z", "system/energy") == 0
    with open(path, newline="") as f:
        assert next(csv.reader(f)) == ["t [s]", "joint/pin/force:z [N]", "system/energy:kinetic "
                                       "[J]", "system/energy:potential [J]",
                                       "system/energy:total [J]"]
    np.testing.assert_array_equal(np.loadtxt(path, delimiter=",", skiprows=1)[:, 1],
                                  res.channel("joint/pin/force")[:, 2])


def test_run_demo_model(tmp_path, capsys):
    """The main job end to end: `fmbs run models/ice1_rig.py` writes HDF5 results and the
    plot of car-body motion and suspension forces."""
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


@pytest.mark.parametrize("sig, cause", [(signal.SIGINT, "KeyboardInterrupt"),
                                        (signal.SIGTERM, "SIGTERM")])
def test_ctrl_c_stops_cleanly(tmp_path, sig, cause):
    """SIGINT (Ctrl-C) or SIGTERM (a batch system's stop, `kill`) to a running `python -m fmbs
    run`: one line, exit code 130, every flushed and buffered point in
    <model>.interrupted.h5 with status 'interrupted'; the good result of an earlier run is
    untouched. (Issue 12: a KeyboardInterrupt traceback, 0 points kept at 17 %, status left
    'running'; SIGTERM left <model>.running.h5 saying 'running'.)"""
    model = script(tmp_path, PENDULUM)
    out = tmp_path / "out"
    out.mkdir()
    (out / "pendulum.h5").write_bytes(b"a good result")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT),
                                                         os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, "-m", "fmbs", "run", str(model), "--t-end", "1e4",
                             "--dt-out", "0.001", "--out", str(out), "--no-plot"], cwd=ROOT,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    running = out / "pendulum.running.h5"
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and proc.poll() is None:
            if running.exists():
                try:
                    if len(Results.load(running)) > 0:
                        break
                except (OSError, ValueError):  # the writer is creating the file
                    pass
            time.sleep(0.2)
        assert proc.poll() is None, proc.communicate()[1]
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    lines = fmbs_lines(err)
    assert len(lines) == 1 and f"interrupted ({cause}) at t = " in lines[0]
    res = Results.load(out / "pendulum.interrupted.h5")
    assert lines[0].endswith(f"; {len(res)} output points in {out}/pendulum.interrupted.h5")
    assert res.info["status"] == "interrupted" and res.info["complete"] is True
    assert len(res) > 256 and res.t[-1] == pytest.approx(0.001 * (len(res) - 1))
    assert (out / "pendulum.h5").read_bytes() == b"a good result"
    assert not running.exists()


def test_progress_shows_an_eta_only_with_a_rate():
    """No ETA at t0 or while the first point after t0 is being computed (compiling), nor
    over less than MIN_RATE_SECONDS of measured wall time; then the time left at the
    measured rate: from t = 0.1 s at wall 100 s to t = 0.3 s at wall 102 s, 0.1 s per wall
    second, the 0.7 s left take 7 s."""
    import io

    from fmbs.recording import Progress

    wall = [0.0]
    p = Progress("m", 0.0, 1.0, clock=lambda: wall[0], file=io.StringIO())
    p.update(0.0)
    assert p.eta(0.0, 90.0) is None  # compiling: no point after t0 yet
    wall[0] = 100.0
    p.update(0.1)  # the first point after the compile: the rate starts here
    assert p.eta(0.2, 100.5) is None
    assert p.eta(0.3, 102.0) == pytest.approx(7.0, rel=1e-12)
    wall[0] = 102.0
    p.update(0.3)
    assert p._bar.postfix == "ETA 00:07"
    p.close()


def test_a_closed_pipe_stops_quietly(good_run):
    """`fmbs channels f.h5 | head -1` and the reader gone before fmbs writes: no
    BrokenPipeError message, exit code 0."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT),
                                                         os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, "-m", "fmbs", "channels",
                             str(good_run[1] / "pendulum.h5")], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # the reader is gone
    err = proc.stderr.read()
    assert proc.wait(timeout=60) == 0
    assert "BrokenPipe" not in err and "Exception ignored" not in err
