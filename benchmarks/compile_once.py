"""One compiled build serves every model: two different models in one fresh process.

    python -m benchmarks.compile_once [--json]

Runs, in a subprocess with an empty ``NUMBA_CACHE_DIR`` and ``FMBS_WARMUP=0`` (so that every
compilation happens in that process and is seen), first a rigid pendulum on a revolute joint
(no user functions), then a ball held by a user force and a user constraint (two user
functions), each finalized and simulated for 0.2 s. numba's compile events are recorded per
model. ``recompiled`` is true if a kernel compiled for the first model is compiled again
(another signature) for the second — counting the kernels of fmbs and wheelrail, not numba's
own library overloads (np.zeros, ...) that new code specialises: the handle ``args`` has one
type for every model (fmbs/kernel_args.py), so it must stay false. What the second model
compiles is listed: the energy kernels of its user force family and the user-row terms of
its constraint, which a model without them never needs; never the residual, the Jacobian or
the integrator.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from numba import njit

ROOT = Path(__file__).resolve().parents[1]

_CHILD = r"""
import json, sys, time
from collections import defaultdict
import numba.core.event as ev

phase = {"name": None}
seen = defaultdict(list)

class Listener(ev.Listener):
    def on_start(self, event):
        pass

    def on_end(self, event):
        d = event.data["dispatcher"]
        f = getattr(d, "py_func", None) or getattr(d, "_pyfunc", None)
        name = f"{f.__module__}.{f.__qualname__}" if f is not None else str(d)
        seen[phase["name"]].append([name, str(event.data.get("args"))])

ev.register("numba:compile", Listener())
from benchmarks.compile_once import pendulum, held_ball
import fmbs
times = {}
for key, build in (("first_model", pendulum), ("second_model", held_ball)):
    phase["name"] = key
    t0, c0 = time.perf_counter(), time.process_time()
    res = fmbs.simulate(build().finalize(), 0.2)
    times[key] = (time.perf_counter() - t0, time.process_time() - c0)
    assert res.t[-1] == 0.2, key
json.dump({"times": times, "events": seen}, open(sys.argv[1], "w"))
"""


def pendulum():
    """A bar on a revolute joint under gravity: no user functions."""
    import fmbs

    m = fmbs.Model("pendulum", gravity=(0, 0, -9.81))
    bar = m.add_body("bar", mass=2.0, inertia=(0.002, 0.17, 0.17), com=(0.5, 0, 0))
    m.add_revolute("pin", m.ground.add_marker("o", z_axis=(0, 1, 0)),
                   bar.add_marker("o", z_axis=(0, 1, 0)))
    return m


@njit
def user_spring(t, x, xd, lam, params, w):
    """A user force: a spring–damper along x."""
    w[0] = -params[0] * x[0] - params[1] * xd[0]


@njit
def user_plane(t, x, params, out):
    """A user constraint: z = 0 (value, then its gradient)."""
    out[0] = x[2]
    out[3] = 1.0


def held_ball():
    """A ball on a plane (user constraint z = 0) pulled back by a user spring–damper along x:
    two user functions."""
    import fmbs

    m = fmbs.Model("held ball", gravity=(0, 0, -9.81))
    ball = m.add_body("ball", mass=1.0, inertia=(0.1, 0.1, 0.1), position=(0.1, 0, 0.0))
    m.add_user_force("spring", m.ground.add_marker("o"), ball.add_marker("c"), user_spring,
                     params=[100.0, 2.0])
    m.add_user_constraint("plane", m.ground.add_marker("p"), ball.marker("c"), user_plane)
    return m


def run():
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "events.json"
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "cache"), FMBS_WARMUP="0",
                   OPENBLAS_NUM_THREADS="1", PYTHONPATH=str(ROOT))
        done = subprocess.run([sys.executable, "-c", _CHILD, str(out)], cwd=ROOT, env=env,
                              capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"compile_once child failed ({done.returncode}):\n"
                               f"{done.stderr[-3000:]}")
        data = json.loads(out.read_text())
    first = data["events"].get("first_model", [])
    second = data["events"].get("second_model", [])
    first_names = {name for name, _ in first}
    again = sorted({name for name, _ in second
                    if name in first_names and name.startswith(("fmbs.", "wheelrail."))})
    (wall1, cpu1), (wall2, cpu2) = data["times"]["first_model"], data["times"]["second_model"]
    return {"first_model_s": round(wall1, 1), "second_model_s": round(wall2, 1),
            "first_model_cpu_s": round(cpu1, 1), "second_model_cpu_s": round(cpu2, 1),
            "recompiled": bool(again), "compiled_again": again,
            "second_model_compiled": sorted({name for name, _ in second
                                             if name.startswith(("fmbs.", "wheelrail."))}),
            "first_model_kernels": len(first_names)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    out = run()
    if args.json:
        print(json.dumps(out, indent=1))
        return
    print(f"first model (no user functions): {out['first_model_s']} s, compiled "
          f"{out['first_model_kernels']} kernels; second model (2 user functions): "
          f"{out['second_model_s']} s; recompiled: {out['recompiled']}")
    for name in out["second_model_compiled"]:
        print(f"  second model compiled {name}")


if __name__ == "__main__":
    main()
