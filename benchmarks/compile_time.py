"""First-run (cold kernel cache) compile time of fmbs: the reference its reductions are measured
against (issue 16: the main job in 2 minutes on 2 cores, first run included).

    python -m benchmarks.compile_time [--json] [--cases chain,chain_warmup,contact,flexible]

Each case runs in a fresh subprocess with an empty ``NUMBA_CACHE_DIR`` and reports its wall
time and CPU time (the process and the warm-up process it starts, fmbs/warmup.py):

- ``chain``: the spatial chain (models/spatial_chain.py) ``finalize`` + ``simulate(0.05 s)``,
  ``FMBS_WARMUP=0`` (everything compiles in one process);
- ``chain_warmup``: the same with the warm-up process compiling the solver side on the
  second core;
- ``contact``: the wheelset on track with the elastic contact element
  (models/wheelset_on_track.py, ``contact_channels.add_contact``): build, finalize and a
  first ``simulate(0.01 s)``, ``FMBS_WARMUP=0``;
- ``flexible``: the CB flexible carbody beam (models/carbody_beam.py): build, finalize and a
  first ``simulate(0.01 s)``, ``FMBS_WARMUP=0``.

In the cases without the warm-up process, numba's compile events (``numba:compile``) are
recorded: per function the inclusive CPU time (with the functions it compiles on the way),
the exclusive time and the number of signatures compiled (a function compiled for several
argument types costs several times); the largest are listed.
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = ("chain", "chain_warmup", "contact", "flexible")

_CHILD = r"""
import json, sys, time
from collections import defaultdict
import numba.core.event as ev

case, out_path = sys.argv[1], sys.argv[2]
stack = []
incl, excl, sigs = defaultdict(float), defaultdict(float), defaultdict(set)

def _name(event):
    d = event.data["dispatcher"]
    f = getattr(d, "py_func", None) or getattr(d, "_pyfunc", None)
    return f"{f.__module__}.{f.__qualname__}" if f is not None else str(d)

class Listener(ev.Listener):
    def on_start(self, event):
        stack.append([time.process_time(), 0.0, _name(event)])

    def on_end(self, event):
        start, inner, name = stack.pop()
        spent = time.process_time() - start
        if stack:
            stack[-1][1] += spent
        if not any(s[2] == name for s in stack):
            incl[name] += spent  # the outermost compilation of a name only
        excl[name] += spent - inner
        sigs[name].add(str(event.data.get("args")))

ev.register("numba:compile", Listener())

phases = {}
t0, c0 = time.perf_counter(), time.process_time()

def mark(name):
    global t0, c0
    t1, c1 = time.perf_counter(), time.process_time()
    phases[name] = [round(t1 - t0, 2), round(c1 - c0, 2)]
    t0, c0 = t1, c1

import fmbs
mark("import")
if case.startswith("chain"):
    from models import spatial_chain as mod
    model = mod.build_model()
    mark("build")
    system = model.finalize()
    mark("finalize")
    res = fmbs.simulate(system, 0.05, formulation="ggl", rtol=1e-6, atol=1e-6)
elif case == "contact":
    from models import wheelset_on_track as mod
    model = mod.build_model(t_end=0.01)
    mark("build")
    system = model.finalize()
    mark("finalize")
    res = fmbs.simulate(system, 0.01, formulation="ggl", rtol=1e-5, atol=1e-7)
elif case == "flexible":
    from models import carbody_beam as mod
    model = mod.build_model()
    mark("build")
    system = model.finalize()
    mark("finalize")
    res = fmbs.simulate(system, 0.01, rtol=1e-6, atol=1e-6)
else:
    raise SystemExit(f"unknown case {case!r}")
mark("simulate")
from fmbs import warmup
p = warmup._state.get("process")
if p is not None:
    p.wait()
json.dump({"phases": phases, "t_last": float(res.t[-1]),
           "incl": incl, "excl": excl, "sigs": {k: len(v) for k, v in sigs.items()}},
          open(out_path, "w"))
"""


def run_case(case, top=20):
    """Wall and CPU time [s] of ``case`` in a fresh process on an empty kernel cache, its
    phases (import, build, finalize, simulate: wall, CPU of this process) and the ``top``
    functions by inclusive compile time."""
    if case not in CASES:
        raise ValueError(f"case must be one of {CASES}, got {case!r}")
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "cache"),
                   OPENBLAS_NUM_THREADS="1", PYTHONPATH=str(ROOT))
        env["FMBS_WARMUP"] = "1" if case == "chain_warmup" else "0"
        out = Path(tmp) / "out.json"
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        done = subprocess.run([sys.executable, "-c", _CHILD, case, str(out)], cwd=ROOT, env=env,
                              capture_output=True, text=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if done.returncode != 0:
            raise RuntimeError(f"case {case} failed ({done.returncode}):\n{done.stderr[-3000:]}")
        data = json.loads(out.read_text())
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    ranked = sorted(data["incl"], key=lambda k: -data["incl"][k])[:top]
    return {"case": case, "wall_s": round(wall, 1), "cpu_s": round(cpu, 1),
            "phases": data["phases"], "t_last": data["t_last"],
            "compile_total_s": round(sum(data["excl"].values()), 1),
            "n_signatures": sum(data["sigs"].values()),
            "top": [{"name": k, "incl_s": round(data["incl"][k], 2),
                     "excl_s": round(data["excl"][k], 2), "signatures": data["sigs"][k]}
                    for k in ranked]}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--cases", default=",".join(CASES))
    parser.add_argument("--top", type=int, default=20)
    args = parser.parse_args(argv)
    results = [run_case(c, args.top) for c in args.cases.split(",")]
    if args.json:
        print(json.dumps(results, indent=1))
        return
    for r in results:
        print(f"{r['case']}: wall {r['wall_s']} s, CPU {r['cpu_s']} s; phases (wall, CPU) "
              f"{r['phases']}; compile {r['compile_total_s']} s in {r['n_signatures']} "
              "signatures")
        for f in r["top"]:
            print(f"  {f['incl_s']:7.2f} s incl {f['excl_s']:7.2f} s excl "
                  f"{f['signatures']:3d} sig  {f['name']}")


if __name__ == "__main__":
    main()
