"""The ``fmbs`` command line.

``fmbs run model.py [--t-end T] [--out DIR] [--formulation ggl|index1] [--rtol R] [--atol A]
[--dt-out DT] [--statics] [--no-plot]``

A model script defines ``build_model() -> fmbs.Model`` and may define a dict ``SIMULATION``
with defaults for ``t_end``, ``formulation``, ``rtol``, ``atol``, ``dt_out``, ``statics`` and
``plot`` (channel names to plot). The run writes ``<out>/<model>.h5`` (streamed while it runs)
and ``<out>/<model>.png``.
"""

import argparse
import importlib.util
import sys
from pathlib import Path

from .simulate import SimulationError, simulate
from .statics import static_equilibrium


def load_model_script(path):
    path = Path(path)
    if not path.is_file():
        raise SystemExit(f"fmbs: model script '{path}' not found.")
    spec = importlib.util.spec_from_file_location(f"fmbs_model_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(path.resolve().parent.parent))  # so models can import their package
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.pop(0)
    if not hasattr(module, "build_model"):
        raise SystemExit(f"fmbs: '{path}' defines no build_model() function.")
    return module


def run(args):
    module = load_model_script(args.model)
    config = dict(getattr(module, "SIMULATION", {}))
    for key in ("t_end", "formulation", "rtol", "atol", "dt_out"):
        value = getattr(args, key)
        if value is not None:
            config[key] = value
    if "t_end" not in config:
        raise SystemExit("fmbs: give --t-end (the model script sets no SIMULATION['t_end']).")
    model = module.build_model()
    system = model.finalize()
    print(system.describe())
    q0 = None
    if args.statics or config.get("statics", False):
        eq = static_equilibrium(system)
        print(f"static equilibrium: {eq.iterations} Newton iterations, force residual "
              f"{eq.force_residual:.2e} N")
        q0 = eq.q
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    h5 = out / f"{system.name}.h5"
    try:
        res = simulate(system, config["t_end"], formulation=config.get("formulation", "ggl"),
                       rtol=config.get("rtol", 1e-6), atol=config.get("atol", 1e-6),
                       dt_out=config.get("dt_out"), q0=q0, out=h5, progress=True)
    except SimulationError as exc:
        print(f"fmbs: {exc}\nfmbs: results up to the failure are in {h5}", file=sys.stderr)
        return 1
    stats = res.info["stats"]
    print(f"{len(res)} output points, {stats['n_steps']} steps ({stats['n_rejected']} "
          f"rejected), {stats['nfev']} residual and {stats['njev']} Jacobian evaluations, "
          f"{stats['wall_s']:.2f} s; results in {h5}")
    plot = config.get("plot") or res.names()[:4]
    if not args.no_plot:
        png = out / f"{system.name}.png"
        res.plot(plot, png)
        print(f"plot of {', '.join(plot)} in {png}")
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="fmbs", description="Flexible multibody simulation.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run a model script")
    p.add_argument("model", help="model script defining build_model()")
    p.add_argument("--t-end", dest="t_end", type=float, help="end time [s]")
    p.add_argument("--out", default="out", help="output folder (default: out)")
    p.add_argument("--formulation", choices=("ggl", "index1"))
    p.add_argument("--rtol", type=float)
    p.add_argument("--atol", type=float)
    p.add_argument("--dt-out", dest="dt_out", type=float, help="output interval [s]")
    p.add_argument("--statics", action="store_true", help="start from static equilibrium")
    p.add_argument("--no-plot", action="store_true")
    args = parser.parse_args(argv)
    if args.command == "run":
        return run(args)
    return 2


if __name__ == "__main__":
    sys.exit(main())
