"""The ``fmbs`` command line (also ``python -m fmbs``).

    fmbs run model.py [--t-end T] [--out DIR] [--formulation ggl|index1] [--rtol R]
                      [--atol A] [--atol-v AV] [--dt-out DT] [--statics] [--no-plot] [--debug]
    fmbs channels results.h5
    fmbs plot results.h5 channel[:component] ... [--together] [-o plot.png]
    fmbs export results.h5 --csv [--by-group] [-o PATH] [--channels channel[:component] ...]
    fmbs durability config.toml
    fmbs campaign run study.toml [--scheduler serial|local|ADDRESS] [--workers N] [--retries N]
                                 [--retry-failed] [--no-progress]
    fmbs campaign report study.toml
    fmbs --version

A model script defines ``build_model() -> fmbs.Model`` (given ``t_end`` [s] if it takes
that argument, e.g. to lay out a track long enough) and may define a dict ``SIMULATION`` with
defaults for ``t_end``, ``formulation``, ``rtol``, ``atol``, ``atol_v``, ``dt_out``, ``statics``,
``keep_jacobian`` (``fmbs.simulate``'s option: wheel–rail models run 3x faster with it),
``jacobian_rate`` and ``jacobian_max_age`` (when a kept Jacobian is renewed), ``ndf`` (the
numerical differentiation formulas), ``linear_solver`` ("auto", "dense" or "sparse",
``fmbs.simulate``'s option) and ``plot`` (panels of channels: a name, ``"name:component"`` or
a list of those drawn together).
Every option is checked before anything is built or written. A run streams to
``<out>/<model>.running.h5`` and, when finished, replaces ``<out>/<model>.h5`` and its PNG; a
failed or interrupted run (Ctrl-C: exit code 130) is kept as ``<model>.failed.h5`` or
``<model>.interrupted.h5`` and the previous result stays. Errors print their message and
where in the model script they came from; ``--debug`` shows the traceback.
"""

import argparse
import importlib.metadata
import importlib.util
import os
import sys
import traceback
from pathlib import Path

from . import model_script
from .checks import did_you_mean
from .plotting import panel_selections

EXIT_FAILED = 1
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report a Ctrl-C
SIMULATION_KEYS = ("t_end", "formulation", "rtol", "atol", "atol_v", "dt_out", "statics",
                   "keep_jacobian", "jacobian_rate",
                   "jacobian_max_age", "ndf", "linear_solver", "plot")
SOLVER_OPTIONS = ("formulation", "rtol", "atol", "atol_v", "dt_out")
DEFAULTS = {"formulation": "ggl", "rtol": 1e-6, "atol": 1e-6, "atol_v": None, "dt_out": None}
# frames of these packages are fmbs's own: an error is reported where the user's code called in
LIBRARY_DIRS = tuple(Path(__file__).resolve().parents[1] / p for p in ("fmbs", "wheelrail",
                                                                       "fatigue"))


class CliError(Exception):
    """A problem the user can fix from its message alone: printed as ``fmbs: <message>``."""


class Stage:
    """What the command is doing, for errors raised inside fmbs without a frame of the
    user's code (e.g. "finalize() of the model of models/x.py")."""

    text = None


def version():
    """The installed fmbs version (package metadata)."""
    try:
        return importlib.metadata.version("fmbs")
    except importlib.metadata.PackageNotFoundError:
        return "unknown (not installed: pip install -e .)"


def load_model_script(path):
    """model_script.load_model_script, its errors as CliError."""
    try:
        return model_script.load_model_script(path)
    except model_script.ModelScriptError as exc:
        raise CliError(str(exc)) from None


def run_config(module, args):
    """SIMULATION of the script with the command-line options over it, every value checked;
    returns (config, output times). A CliError names the option and where it was set."""
    script = Path(args.model)
    config = getattr(module, "SIMULATION", {})
    if not isinstance(config, dict):
        raise CliError(f"{script}: SIMULATION must be a dict, got {type(config).__name__}.")
    unknown = [k for k in config if k not in SIMULATION_KEYS]
    if unknown:
        hint = did_you_mean(unknown[0], SIMULATION_KEYS)
        raise CliError(f"{script}: SIMULATION has the unknown key {unknown[0]!r}{hint}; the "
                       f"keys are {', '.join(SIMULATION_KEYS)}.")
    config = dict(config)
    source = {k: f"SIMULATION['{k}'] in {script}" for k in config}
    for key in ("t_end", *SOLVER_OPTIONS):
        value = getattr(args, key)
        if value is not None:
            config[key] = value
            source[key] = "--" + key.replace("_", "-")
    if "t_end" not in config:
        raise CliError(f"give --t-end (the model script {script} sets no SIMULATION['t_end']).")
    from .simulate import LINEAR_SOLVERS, check_options

    t_end = config["t_end"]
    try:
        check_options(t_end)
    except ValueError as exc:
        raise CliError(f"{source['t_end']}: {exc}") from None
    for key in SOLVER_OPTIONS:  # one at a time, so the message names where it was set
        if key in config:
            try:
                check_options(t_end, **{key: config[key]})
            except ValueError as exc:
                raise CliError(f"{source[key]}: {exc}") from None
    options = {k: config.get(k, DEFAULTS[k]) for k in SOLVER_OPTIONS}
    t_eval = check_options(t_end, **options)
    for key in ("statics", "keep_jacobian", "ndf"):
        if not isinstance(config.get(key, False), bool):
            raise CliError(f"{source[key]}: must be True or False, got {config[key]!r}.")
    rate = config.get("jacobian_rate")
    if rate is not None and (isinstance(rate, bool) or not isinstance(rate, (int, float))
                             or not 0.0 < rate < 1.0):
        raise CliError(f"{source['jacobian_rate']}: must be a number in (0, 1), got {rate!r}.")
    age = config.get("jacobian_max_age")
    if age is not None and (isinstance(age, bool) or not isinstance(age, int) or age < 1):
        raise CliError(f"{source['jacobian_max_age']}: must be an integer >= 1, got {age!r}.")
    if config.get("linear_solver", "auto") not in LINEAR_SOLVERS:
        raise CliError(f"{source['linear_solver']}: must be one of {LINEAR_SOLVERS}, got "
                       f"{config['linear_solver']!r}.")
    if config.get("plot") is not None:
        try:
            config["plot"] = panel_selections(config["plot"])
        except (TypeError, ValueError) as exc:
            raise CliError(f"{source['plot']}: {exc}") from None
    return {**config, **options}, t_eval


def build(module, script, t_end):
    """model_script.build, its errors as CliError."""
    try:
        return model_script.build(module, script, t_end)
    except model_script.ModelScriptError as exc:
        raise CliError(str(exc)) from None


def check_plot(panels, system, script):
    """Every selection of the plot panels names a channel of `system` (before the run)."""
    from .outputs import channel_specs
    from .results import parse_selection

    specs = {s.name: s for s in channel_specs(system)}
    for sel in (s for panel in panels for s in panel):
        try:
            parse_selection(sel, specs)
        except (KeyError, ValueError) as exc:
            raise CliError(f"{script}: SIMULATION['plot']: {exc.args[0]}") from None


def run(args):
    from .simulate import SimulationError, SimulationInterrupted, simulate
    from .statics import static_equilibrium

    script = Path(args.model)
    Stage.text = f"loading {script}"
    module = load_model_script(script)
    config, _ = run_config(module, args)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise CliError(f"--out {out}: is a file, not a folder.")
    Stage.text = f"build_model() of {script}"
    model = build(module, script, config["t_end"])
    Stage.text = f"finalize() of the model of {script}"
    system = model.finalize()
    if config.get("plot") and not args.no_plot:
        check_plot(config["plot"], system, script)
    print(system.describe())
    q0 = None
    if args.statics or config.get("statics", False):
        Stage.text = f"the static equilibrium of the model of {script}"
        eq = static_equilibrium(system)
        print(f"static equilibrium: {eq.iterations} Newton iterations, force residual "
              f"{eq.force_residual:.2e} N")
        q0 = eq.q
    out.mkdir(parents=True, exist_ok=True)
    h5 = out / f"{system.name}.h5"
    Stage.text = f"the run of the model of {script}"
    try:
        res = simulate(system, config["t_end"], formulation=config["formulation"],
                       rtol=config["rtol"], atol=config["atol"], atol_v=config["atol_v"],
                       dt_out=config["dt_out"],
                       keep_jacobian=config.get("keep_jacobian", False),
                       ndf=config.get("ndf", False),
                       jacobian_rate=config.get("jacobian_rate"),
                       jacobian_max_age=config.get("jacobian_max_age"),
                       linear_solver=config.get("linear_solver", "auto"), q0=q0, out=h5,
                       progress=True)
    except SimulationError as exc:
        print(f"fmbs: {exc}\nfmbs: the {len(exc.results)} output points up to the failure are "
              f"in {exc.path}; {h5} is unchanged", file=sys.stderr)
        return EXIT_FAILED
    except SimulationInterrupted as exc:
        where = "" if exc.results is None else (
            f"; {len(exc.results)} output points in {exc.path}")
        print(f"fmbs: {exc}{where}", file=sys.stderr)
        return EXIT_INTERRUPTED
    stats = res.info["stats"]
    print(f"{len(res)} output points, {stats['n_steps']} steps ({stats['n_rejected']} "
          f"rejected), {stats['nfev']} residual and {stats['njev']} Jacobian evaluations, "
          f"{stats['wall_s']:.2f} s; results in {h5}")
    if not args.no_plot:
        panels = config.get("plot") or [[n] for n in res.names()[:4]]
        png = out / f"{system.name}.png"
        res.plot(panels, png)
        print(f"plot of {', '.join('+'.join(p) for p in panels)} in {png}")
    return 0


def channels(args):
    res = _load(args.results)
    names = res.names()
    rows = [(n, res.channels[n][0].unit or "-", " ".join(res.channels[n][0].components) or "-",
             res.channels[n][0].description) for n in names]
    span = f"t = {res.t[0]:g} to {res.t[-1]:g} s" if len(res) else "no points"
    print(f"{args.results}: model {res.info.get('model', '?')!r}, status "
          f"{res.info.get('status', '?')}, {len(res)} points, {span}, {len(names)} channels")
    head = ("channel", "unit", "components", "description")
    widths = [max(len(r[k]) for r in [head, *rows]) for k in range(3)]
    for r in [head, *rows]:
        print("  ".join(r[k].ljust(widths[k]) for k in range(3)) + "  " + r[3])
    return 0


def plot(args):
    res = _load(args.results)
    panels = [args.selections] if args.together else [[s] for s in args.selections]
    path = Path(args.output) if args.output else Path(args.results).with_suffix(
        f".{args.selections[0].replace('/', '_').replace(':', '_')}.png")
    try:
        res.plot(panels, path)
    except (KeyError, ValueError) as exc:
        raise CliError(f"{args.results}: {exc.args[0]}") from None
    print(f"plot of {', '.join(args.selections)} in {path}")
    return 0


def export(args):
    from .export import to_csv, to_csv_by_group

    if not args.csv:
        raise CliError("give the format: --csv (the only one so far).")
    res = _load(args.results)
    source = Path(args.results)
    try:
        if args.by_group:
            if args.selections:
                raise CliError("--by-group writes every channel; leave out --channels.")
            folder = Path(args.output) if args.output else source.parent
            paths = to_csv_by_group(res, folder, source.stem)
        else:
            path = Path(args.output) if args.output else source.with_suffix(".csv")
            paths = [to_csv(res, path, args.selections or None)]
    except (KeyError, ValueError) as exc:
        raise CliError(f"{args.results}: {exc.args[0]}") from None
    print(f"{len(res)} rows in {', '.join(str(p) for p in paths)}")
    return 0


def _load(path):
    from .results import Results

    try:
        return Results.load(path)
    except (FileNotFoundError, ValueError) as exc:
        raise CliError(str(exc)) from None


def parser():
    p = argparse.ArgumentParser(prog="fmbs", description="Flexible multibody simulation.")
    p.add_argument("--version", action="version", version=f"fmbs {version()}")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a model script")
    r.add_argument("model", help="model script defining build_model()")
    r.add_argument("--t-end", dest="t_end", type=float, help="end time [s]")
    r.add_argument("--out", default="out", help="output folder (default: out)")
    r.add_argument("--formulation", choices=("ggl", "index1"))
    r.add_argument("--rtol", type=float, help="relative tolerance (> 0)")
    r.add_argument("--atol", type=float, help="absolute tolerance (> 0)")
    r.add_argument("--atol-v", type=float,
                   help="absolute tolerance of the velocities (> 0; default: --atol)")
    r.add_argument("--dt-out", dest="dt_out", type=float, help="output interval [s] (> 0)")
    r.add_argument("--statics", action="store_true", help="start from static equilibrium")
    r.add_argument("--no-plot", action="store_true")
    c = sub.add_parser("channels", help="list the channels of a results file")
    c.add_argument("results")
    g = sub.add_parser("plot", help="plot channels of a results file")
    g.add_argument("results")
    g.add_argument("selections", nargs="+", metavar="channel[:component]")
    g.add_argument("--together", action="store_true", help="all in one panel (one unit)")
    g.add_argument("-o", "--output", help="PNG file (default: <results>.<channel>.png)")
    e = sub.add_parser("export", help="write channels of a results file as CSV")
    e.add_argument("results")
    e.add_argument("--channels", dest="selections", nargs="+", metavar="channel[:component]",
                   help="only these (default: every channel)")
    e.add_argument("--csv", action="store_true", help="comma-separated values")
    e.add_argument("--by-group", action="store_true",
                   help="one file per channel group (e.g. force/contact)")
    e.add_argument("-o", "--output", help="file (default: <results>.csv) or, with "
                   "--by-group, folder (default: beside the results)")
    d = sub.add_parser("durability", help="damage and life from a durability config (TOML)")
    d.add_argument("config", help="durability config, see fmbs.stress.durability")
    k = sub.add_parser("campaign", help="load-case campaigns (docs/campaign.md)")
    ksub = k.add_subparsers(dest="campaign_command", required=True)
    kr = ksub.add_parser("run", help="run the cases of a campaign that are not finished")
    kr.add_argument("study", help="campaign definition (TOML), see fmbs.campaign.cases")
    kr.add_argument("--scheduler", default="local",
                    help="'local' (default: a LocalCluster of --workers processes), 'serial' "
                    "or the address of a running dask scheduler (tcp://host:8786)")
    kr.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    kr.add_argument("--retries", type=int, default=2,
                    help="restarts of a case whose worker died (default 2)")
    kr.add_argument("--retry-failed", action="store_true",
                    help="run again the cases recorded failed")
    kr.add_argument("--no-progress", action="store_true", help="no progress bar")
    kp = ksub.add_parser("report", help="tables, operational mix and plots of a campaign")
    kp.add_argument("study", help="campaign definition (TOML)")
    for s in (r, c, g, e, d, kr, kp):
        s.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    return p


def durability(args):
    """``fmbs durability config.toml``: the config checked, the chain run, the report
    written (fmbs.stress.durability)."""
    from .stress.durability import ConfigError
    from .stress.durability import durability as run_durability

    try:
        res = run_durability(args.config)
    except ConfigError as exc:
        raise CliError(str(exc)) from None
    D = res.mix.damage_per_km
    worst = max(range(len(res.matrix.locations)), key=lambda k: D[k])
    print(f"worst location {res.matrix.locations[worst]}: damage {D[worst]:.4g} per km, "
          f"life {res.mix.life_km[worst]:.4g} km; report in {res.report}")
    return 0


def campaign(args):
    """``fmbs campaign run|report study.toml`` (fmbs.campaign; docs/campaign.md): exit code 0
    when every case finished, 1 if one failed or was lost, 130 if interrupted."""
    from .campaign import load_campaign, run_campaign

    try:
        study = load_campaign(args.study)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    if args.campaign_command == "report":
        from .campaign.aggregate import write_report

        try:
            paths = write_report(study)
        except ValueError as exc:
            raise CliError(str(exc)) from None
        print(f"campaign '{study.name}': report in {', '.join(str(p) for p in paths)}")
        return 0
    try:
        summary = run_campaign(study, scheduler=args.scheduler, workers=args.workers,
                               retries=args.retries, retry_failed=args.retry_failed,
                               progress=not args.no_progress)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    print(f"campaign '{study.name}': {summary.line()}; results in {study.folder}")
    for name, why in summary.failures.items():
        print(f"  failed: {name}: {why}")
    if summary.interrupted:
        return EXIT_INTERRUPTED
    return EXIT_FAILED if summary.failed or summary.lost else 0


COMMANDS = {"run": run, "channels": channels, "plot": plot, "export": export,
            "durability": durability, "campaign": campaign}


def main(argv=None):
    """Run the command line; returns the exit code (0 done, 1 failed, 2 usage, 130
    interrupted)."""
    args = parser().parse_args(argv)
    Stage.text = None
    try:
        code = COMMANDS[args.command](args)
        sys.stdout.flush()  # a closed pipe shows here, not at exit
        return code
    except CliError as exc:
        if args.debug:
            traceback.print_exc()
        print(f"fmbs: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("fmbs: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # `fmbs channels f.h5 | head`: the reader is gone, stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # (Python docs, "Note on SIGPIPE")
        return 0
    except Exception as exc:  # the model's or a library's error: its message and its origin
        if args.debug:
            traceback.print_exc()
        message = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"fmbs: {type(exc).__name__}: {message}", file=sys.stderr)
        where = origin(exc)
        where = f"from {where}" if where else f"in {Stage.text}" if Stage.text else None
        hint = "" if args.debug else " (--debug shows the traceback)"
        if where:
            print(f"fmbs:   {where}{hint}", file=sys.stderr)
        elif hint:
            print(f"fmbs: {hint.strip(' ()')}", file=sys.stderr)
        return EXIT_FAILED


def origin(exc):
    """'file, line N, in function' of the innermost traceback frame in the user's code (a
    model script or its helpers, not fmbs, wheelrail, fatigue or installed packages); the
    file and line of a SyntaxError."""
    if isinstance(exc, SyntaxError) and exc.filename:
        return f"{_shown(exc.filename)}, line {exc.lineno}"
    import sysconfig

    skip = (*LIBRARY_DIRS, *(Path(sysconfig.get_paths()[k]).resolve()
                             for k in ("stdlib", "purelib", "platlib")))
    user = [f for f in traceback.extract_tb(exc.__traceback__)
            if not any(Path(f.filename).resolve().is_relative_to(d) for d in skip)
            and not f.filename.startswith("<")]
    if not user:
        return None
    f = user[-1]
    return f"{_shown(f.filename)}, line {f.lineno}, in {f.name}"


def _shown(filename):
    """A file name relative to the working folder where it lies below it."""
    p = Path(filename).resolve()
    try:
        return str(p.relative_to(Path.cwd()))
    except ValueError:
        return str(p)


if __name__ == "__main__":
    sys.exit(main())
