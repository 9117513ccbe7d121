"""The layers of docs (ARCHITECTURE): imports run one way only.

Every module of the package is assigned a layer; a module may import modules of its own
layer or lower ones, never a higher one.  Imports inside functions count too (they are
where a lazy upward import would hide).  A new module must be given its layer here.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import vibrosync

SRC = Path(vibrosync.__file__).resolve().parent

#: layer of each module (or package prefix); lower rows never import higher ones
LAYERS: dict[str, int] = {
    # 0: one exception tree, constants, numeric and I/O helpers
    "vibrosync.errors": 0,
    "vibrosync._numeric": 0,
    "vibrosync._io": 0,
    "vibrosync._json": 0,
    "vibrosync.syntax": 0,
    "vibrosync._compat": 0,
    "vibrosync._roots": 0,
    # 1: closed-form theory (NumPy only)
    "vibrosync.theory": 1,
    # deprecated paths of vibrosync.theory.*
    "vibrosync.params": 1,
    "vibrosync.conventions": 1,
    "vibrosync.modal": 1,
    "vibrosync.response": 1,
    "vibrosync.synchronization": 1,
    # 2: the machine: motors, equations of motion, compiled right-hand side
    "vibrosync.machine": 2,
    "vibrosync.motors": 2,  # deprecated path of vibrosync.machine.motors
    "vibrosync.dynamics": 2,  # deprecated path of vibrosync.machine.dynamics
    # 2: descriptions of any planar machine, their linear analysis and synchronization
    "vibrosync.machines.description": 2,
    "vibrosync.machines.files": 2,
    "vibrosync.machines.builtin": 2,
    "vibrosync.machines.linear": 2,
    "vibrosync.machines.sync": 2,
    "vibrosync.machines.paths": 2,  # field paths of a description (sweep axes)
    "vibrosync.machines.motors": 2,
    "vibrosync.machines.equations": 2,
    # 3: the system block of generated machines (the one stepper's hooks) and the module
    # generator
    "vibrosync.machines.stepper": 3,
    "vibrosync.machines.compiled": 3,
    "vibrosync.machines.simulate": 4,
    "vibrosync.machines.results": 4,
    # 3: integrators
    "vibrosync.integrate": 3,
    # 4: simulation
    "vibrosync.simulation": 4,
    "vibrosync.machines": 4,  # the package's entry points (its modules have their own rows)
    # 5: analysis built on simulations
    "vibrosync.analysis": 5,
    "vibrosync.machines.averaging": 5,  # numerical averaging of any machine (shooting)
    "vibrosync.averaging": 5,  # deprecated path of vibrosync.analysis.averaging
    "vibrosync.locking": 5,  # deprecated path of vibrosync.analysis.locking
    # 6: sweeps
    "vibrosync.quantities": 6,  # deprecated path of vibrosync.sweep.quantities
    "vibrosync.sweep": 6,
    "vibrosync.verdicts": 6,  # verdicts of kicked runs, maps of them over motor data (sweeps)
    # 7: plotting (Matplotlib only, fed arrays or Datasets; imports layer 0 only, see
    # PLOTTING_IMPORTS)
    "vibrosync.plotting": 7,
    "vibrosync.figures": 7,  # deprecated path of vibrosync.plotting
    # 8: the reproduction of the paper
    "vibrosync.report": 8,  # deprecated path of vibrosync.reproduce
    "vibrosync.reproduce": 8,
    # 9: command line, the explorer in the browser
    "vibrosync.cli": 9,  # the package: app, options, inputs, output and the command modules
    "vibrosync.__main__": 9,
    "vibrosync.explore": 9,
}


#: layers the plotting package may import besides its own modules: it draws what it is
#: given and never calls into the theory, the simulator or the analyses
PLOTTING_IMPORTS = {0}


def _layer(module: str) -> int | None:
    best = None
    for name, layer in LAYERS.items():
        if module == name or module.startswith(name + "."):
            if best is None or len(name) > len(best[0]):
                best = (name, layer)
    return None if best is None else best[1]


def _modules() -> list[tuple[str, Path]]:
    out = []
    for f in sorted(SRC.rglob("*.py")):
        parts = f.relative_to(SRC.parent).with_suffix("").parts
        name = ".".join(parts).removesuffix(".__init__")
        if name != "vibrosync":
            out.append((name, f))
    return out


def _imports(path: Path, module: str) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                head = package.split(".")
                head = head[: len(head) - node.level + 1]
                base = ".".join(head + ([base] if base else []))
            if base == "vibrosync":
                found.update(f"vibrosync.{a.name}" for a in node.names)
            elif base.startswith("vibrosync."):
                found.add(base)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("vibrosync."))
    return found


@pytest.mark.parametrize("module, path", _modules(), ids=[m for m, _ in _modules()])
def test_no_upward_import(module, path):
    layer = _layer(module)
    assert layer is not None, f"{module}: give it a layer in tests/test_architecture.py"
    upward = []
    for dep in sorted(_imports(path, module)):
        dep_layer = _layer(dep)
        if dep_layer is None:
            continue  # a name re-exported by the package root, e.g. __version__
        if dep_layer > layer:
            upward.append(f"{dep} (layer {dep_layer})")
    assert not upward, f"{module} (layer {layer}) imports upward: {', '.join(upward)}"


@pytest.mark.parametrize(
    "module, path",
    [(m, p) for m, p in _modules() if m.startswith("vibrosync.plotting")],
    ids=[m for m, _ in _modules() if m.startswith("vibrosync.plotting")],
)
def test_plotting_imports_layer_0_only(module, path):
    bad = sorted(
        dep for dep in _imports(path, module)
        if not dep.startswith("vibrosync.plotting") and _layer(dep) not in PLOTTING_IMPORTS
    )
    assert not bad, f"{module} imports {', '.join(bad)}: plotting takes computed arrays"


def test_the_walk_sees_a_lazy_import(tmp_path):
    # the checker itself: an import inside a function is found
    f = tmp_path / "m.py"
    f.write_text("def f():\n    from vibrosync.cli import app\n    return app\n")
    assert _imports(f, "vibrosync.m") == {"vibrosync.cli"}


def test_the_package_does_not_import_its_own_deprecated_paths():
    # a moved module's old path only warns; code inside the package uses the new one
    old = {m for m, p in _modules() if p.read_text(encoding="utf-8").startswith('"""Moved to')}
    found = [f"{m} imports {dep}" for m, p in _modules() if m not in old
             for dep in sorted(_imports(p, m)) if dep in old]
    assert not found, "; ".join(found)


@pytest.mark.parametrize("old, new", [("motors", "machine.motors"),
                                      ("dynamics", "machine.dynamics"),
                                      ("averaging", "analysis.averaging"),
                                      ("locking", "analysis.locking"),
                                      ("params", "theory.params"),
                                      ("conventions", "theory.conventions"),
                                      ("modal", "theory.modal"),
                                      ("response", "theory.response"),
                                      ("synchronization", "theory.synchronization"),
                                      ("quantities", "sweep.quantities"),
                                      ("figures", "plotting"),
                                      ("report", "reproduce")])
def test_moved_modules_keep_their_old_path_for_one_release(old, new):
    import importlib
    import sys

    sys.modules.pop(f"vibrosync.{old}", None)
    with pytest.warns(DeprecationWarning, match=f"vibrosync.{old} moved to vibrosync.{new}"):
        mod = importlib.import_module(f"vibrosync.{old}")
    target = importlib.import_module(f"vibrosync.{new}")
    assert mod.__getattr__("__doc__") == target.__doc__
    for name in target.__all__:
        assert getattr(mod, name) is getattr(target, name)
