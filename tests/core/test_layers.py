"""Imports go down the layers of fmbs, with no import cycle (DESIGN.md, "Layers inside fmbs/").

The reference is the house plan, top to bottom::

    cli → campaign → stress, linear → simulate, statics → formulations → system → assembly,
    joints, forces, flexible → fe, integrate, results, rotations, timefn

``LAYER`` places every module of fmbs in it. The checks read each module's own source with
``ast``: module-level and function-level imports alike (a lazy import that hides a cycle is
still a cycle), relative imports resolved against the module's package. The implicit import
of a module's parent packages is not an edge (every ``import fmbs.x`` runs ``fmbs/__init__``).
"""

import ast
import importlib
import importlib.util
import pkgutil
from pathlib import Path

import pytest

PACKAGES = ("fmbs", "wheelrail", "fatigue")

#: rank of every fmbs module; an import may go to the same or a lower rank, never up.
LAYER = {
    # 8 entry: the package's public names, the command line
    "fmbs": 8, "fmbs.__main__": 8, "fmbs.cli": 8,
    # 7 campaign: load-case sweeps, serial or on Dask
    "fmbs.campaign": 7, "fmbs.campaign.cases": 7, "fmbs.campaign.store": 7,
    "fmbs.campaign.execute": 7, "fmbs.campaign.runners": 7, "fmbs.campaign.aggregate": 7,
    # 6 analysis (planned): stress recovery, linearization
    "fmbs.stress": 6, "fmbs.linear": 6, "fmbs.linear.linearize": 6,
    "fmbs.linear.statespace": 6, "fmbs.linear.steady": 6, "fmbs.linear.describing": 6,
    "fmbs.linear.spectra": 6, "fmbs.linear.shaping": 6, "fmbs.linear.covariance": 6,
    "fmbs.linear.modes": 6, "fmbs.linear.stability": 6, "fmbs.linear.perturbation": 6,
    "fmbs.linear.tangents": 6, "fmbs.linear.excitation": 6, "fmbs.linear.animation": 6,
    "fmbs.linear.statistical": 6,
    # 5 run: a time simulation and the static equilibrium of a System
    "fmbs.simulate": 5, "fmbs.statics": 5,
    # 4 on a System: its DAE forms, switch events, output channels and their recording, and
    #   the user's Model, whose finalize() builds a System through system.build_system
    "fmbs.formulations": 4, "fmbs.switching": 4, "fmbs.outputs": 4, "fmbs.recording": 4,
    "fmbs.energy": 4, "fmbs.model": 4, "fmbs.interface_loads": 4,
    # 3 system: the finalized System (flat arrays, index maps) and build_system
    "fmbs.system": 3,
    # 2 compiled: the fused kernels of a System (attributes only, no System import), the DAE
    #   residual they fill, and the first run's compilation in a second process
    "fmbs.compiled": 2, "fmbs.dae_residual": 2, "fmbs.warmup": 2, "fmbs.jacobian_coo": 2,
    # 1 elements: body kernels, joints, force families, flexible bodies, assembly
    "fmbs.bodies": 1, "fmbs.assembly": 1,
    "fmbs.joints": 1, "fmbs.joints.library": 1, "fmbs.joints.primitives": 1,
    "fmbs.joints.user": 1,
    "fmbs.forces": 1, "fmbs.forces.applied": 1, "fmbs.forces.base": 1,
    "fmbs.forces.bilinear_damper": 1, "fmbs.forces.bump_stop": 1, "fmbs.forces.bushing": 1,
    "fmbs.forces.friction": 1, "fmbs.forces.kinematics": 1, "fmbs.forces.spring_damper": 1,
    "fmbs.forces.tyre": 1, "fmbs.forces.user": 1,
    "fmbs.flexible": 1, "fmbs.flexible.data": 1, "fmbs.flexible.kernels": 1,
    # 0 base: FE library, integrators, results and their files, rotations, time functions,
    #   and the helpers that import nothing of fmbs (checks, 3-vectors, callbacks, kernel
    #   argument packing, the kernel cache, plotting, export, pickling by reference)
    "fmbs.fe": 0, "fmbs.fe.base": 0, "fmbs.fe.beam": 0, "fmbs.fe.craig_bampton": 0,
    "fmbs.fe.h5format": 0, "fmbs.fe.material": 0, "fmbs.fe.matrix_market": 0,
    "fmbs.fe.mesh": 0, "fmbs.fe.meshio_io": 0, "fmbs.fe.modal": 0, "fmbs.fe.nastran": 0,
    "fmbs.fe.rbe": 0, "fmbs.fe.sections": 0, "fmbs.fe.shell": 0, "fmbs.fe.solid": 0,
    "fmbs.fe.spring": 0, "fmbs.fe.stress": 0, "fmbs.fe.vtu": 0,
    "fmbs.integrate": 0, "fmbs.integrate.bdf": 0, "fmbs.integrate.common": 0,
    "fmbs.integrate.events": 0, "fmbs.integrate.lapack": 0, "fmbs.integrate.linsolve": 0,
    "fmbs.integrate.oracle": 0, "fmbs.integrate.pycall": 0, "fmbs.integrate.solve": 0,
    "fmbs.integrate.stepper": 0, "fmbs.integrate.sparse_lu": 0,
    "fmbs.results": 0, "fmbs.files": 0, "fmbs.writer": 0, "fmbs.plotting": 0, "fmbs.export": 0,
    "fmbs.rotations": 0, "fmbs.timefn": 0, "fmbs.checks": 0, "fmbs.vec3": 0,
    "fmbs.callbacks": 0, "fmbs.kernel_args": 0, "fmbs.kernel_cache": 0, "fmbs.kernel_linalg": 0,
    "fmbs.model_script": 0, "fmbs.pickling": 0,
}
#: layers of the plan whose modules are not written yet
PLANNED = set()
#: known cycles, each to be broken and then removed here (none)
KNOWN_CYCLES = []
LAYER_NAMES = {8: "entry", 7: "campaign", 6: "analysis", 5: "run", 4: "on a System",
               3: "system", 2: "compiled", 1: "elements", 0: "base"}


def _modules():
    """{module name: source path} of every module of PACKAGES (pkgutil)."""
    found = {}
    for package in PACKAGES:
        spec = importlib.util.find_spec(package)
        found[package] = Path(spec.origin)
        for info in pkgutil.walk_packages(spec.submodule_search_locations, package + "."):
            found[info.name] = Path(importlib.util.find_spec(info.name).origin)
    return found


MODULES = _modules()
#: subpackages whose every module sits in one layer (the package's modules then need no entry)
PACKAGE_LAYER = {"fmbs.stress": 6}
LAYER.update({m: rank for m in MODULES for pkg, rank in PACKAGE_LAYER.items()
              if m.startswith(pkg + ".") and m not in LAYER})


def _targets(name, path, node):
    """The modules of PACKAGES that import statement ``node`` of module ``name`` loads."""
    if isinstance(node, ast.Import):
        candidates = [alias.name for alias in node.names]
    else:
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        base = importlib.util.resolve_name("." * node.level + (node.module or ""), package)
        # ``from package import x`` loads module package.x if there is one, else package
        candidates = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base
                      for a in node.names]
    out = set()
    for target in candidates:
        while target and target not in MODULES:  # ``import fmbs.fe.mesh.Mesh`` is no module
            target = target.rpartition(".")[0]
        if target and target != name:
            out.add(target)
    return out


def _imports():
    """[(importer, line, imported)] over every import statement of every module."""
    edges = []
    for name, path in MODULES.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                edges += [(name, node.lineno, t) for t in sorted(_targets(name, path, node))]
    return edges


EDGES = _imports()


def _where(name, line):
    root = MODULES[name.split(".")[0]].parent.parent
    return f"{MODULES[name].relative_to(root)}:{line}"


def _layer(name):
    return f"layer {LAYER[name]} ({LAYER_NAMES[LAYER[name]]})"


def test_every_module_is_found_by_pkgutil():
    """Every .py file of the packages is a module pkgutil walks (a folder without __init__.py
    is a namespace package that pkgutil, and so these checks, would skip)."""
    for package in PACKAGES:
        root = MODULES[package].parent
        on_disk = {".".join((package,) + p.relative_to(root).with_suffix("").parts)
                   .removesuffix(".__init__") for p in root.rglob("*.py")}
        missing = sorted(on_disk - set(MODULES))
        assert not missing, f"modules pkgutil does not walk (no __init__.py?): {missing}"


def test_every_module_imports():
    """Import every module: a broken import fails here, whatever imports it."""
    for name, path in MODULES.items():
        if name.endswith(".__main__"):  # runs the command line on import: compile only
            compile(path.read_text(encoding="utf-8"), str(path), "exec")
            continue
        importlib.import_module(name)


def test_layer_table_is_complete():
    fmbs_modules = {m for m in MODULES if m.split(".")[0] == "fmbs"}
    unplaced = sorted(fmbs_modules - set(LAYER))
    assert not unplaced, f"modules without a layer (add them to LAYER): {unplaced}"
    stale = sorted(set(LAYER) - fmbs_modules - PLANNED)
    assert not stale, f"LAYER names modules that do not exist: {stale}"


def test_fmbs_imports_go_down_the_layers():
    upward = [f"{_where(a, line)}: {a} ({_layer(a)}) imports {b} ({_layer(b)})"
              for a, line, b in EDGES
              if a in LAYER and b in LAYER and LAYER[b] > LAYER[a]]
    assert not upward, "imports going up the layers:\n" + "\n".join(upward)


def test_packages_depend_one_way():
    """wheelrail sits above the fmbs core it uses; fatigue stands alone."""
    bad = []
    for a, line, b in EDGES:
        pa, pb = a.split(".")[0], b.split(".")[0]
        if (pb == "wheelrail" and pa != "wheelrail") or (pa == "fatigue" and pb != "fatigue"):
            bad.append(f"{_where(a, line)}: {a} imports {b}")
    assert not bad, "imports across packages the wrong way:\n" + "\n".join(bad)


def _cycles():
    """The strongly connected components with more than one module (Tarjan 1972), each as
    (its modules, one closed path through it as [(module, line, next module)])."""
    graph = {}
    for a, line, b in EDGES:
        graph.setdefault(a, {}).setdefault(b, line)
    index, low, stack, on_stack, components = {}, {}, [], set(), []

    def visit(v):  # recursion depth is bounded by the number of modules (about 130)
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, {}):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while not component or w != v:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
            if len(component) > 1:
                components.append(component)

    for v in sorted(MODULES):
        if v not in index:
            visit(v)
    paths = []
    for component in components:
        start = min(component)
        previous, frontier = {start: None}, [start]  # breadth first back to start
        while start not in previous or previous[start] is None:
            step = []
            for v in frontier:
                for w in graph[v]:
                    if w in component and (w not in previous or w == start):
                        previous[w] = v
                        step.append(w)
            frontier = step
        path, w = [], start
        while True:
            v = previous[w]
            path.append((v, graph[v][w], w))
            w = v
            if w == start:
                break
        paths.append((sorted(component), path[::-1]))
    return paths


def test_no_import_cycle():
    """No cycle among the modules of the three packages, inside a layer too (fe/), beyond
    KNOWN_CYCLES (which must still exist: a broken cycle is removed from the list)."""
    lines = []
    cycles = _cycles()
    for known in KNOWN_CYCLES:
        assert any(set(component) == known for component, _ in cycles), (
            f"the cycle {sorted(known)} is gone: remove it from KNOWN_CYCLES")
    for component, path in cycles:
        if set(component) in KNOWN_CYCLES:
            continue
        lines.append(f"{len(component)} modules import each other, {component}; e.g. "
                     + " -> ".join(f"{a} ({_where(a, line)})" for a, line, _ in path)
                     + f" -> {path[0][0]}")
    assert not lines, "import cycles:\n" + "\n".join(lines)


@pytest.mark.parametrize("module, source, expected", [
    ("fmbs.system", "from . import compiled", {"fmbs.compiled"}),
    ("fmbs.system", "from .forces import FAMILIES", {"fmbs.forces"}),
    ("fmbs.system", "import fmbs.forces.user", {"fmbs.forces.user"}),
    ("fmbs.system", "from fmbs import Model", {"fmbs"}),
    ("fmbs.system", "def f():\n    if True:\n        from .model import Model", {"fmbs.model"}),
    ("fmbs.flexible.data", "from ..fe import h5format, mesh", {"fmbs.fe.h5format",
                                                               "fmbs.fe.mesh"}),
    ("fmbs.flexible.data", "from ..fe.mesh import NODAL_DOFS", {"fmbs.fe.mesh"}),
    ("fmbs.forces", "from .user import UserOutputs", {"fmbs.forces.user"}),
    ("fmbs.forces.user", "import numpy as np", set()),
])
def test_imports_are_resolved(module, source, expected):
    """The resolution the checks rest on, as Python resolves the statements (the language
    reference, "The import statement"): in a package's __init__ '.' is the package itself,
    in a module it is the module's package; a name that is not a module is the package."""
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            found |= _targets(module, MODULES[module], node)
    assert found == expected
