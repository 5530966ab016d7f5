"""The package's layers (docs/architecture.md): no import runs from a lower layer up to a
higher one, and no module uses another module's private names.

Read from the source with :mod:`ast` (every ``import`` and ``from ... import``, at any depth,
function-local imports included).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from conftest import ROOT

PKG = ROOT / "rotorcore"

#: Layer of each top-level part of the package, lowest first (docs/architecture.md).
LAYERS = {
    "errors": 0,
    "seam": 0,
    "spectral": 0,
    "progress": 0,
    "rotorcore": 0,  # the package itself (its version)
    "kernels": 1,
    "io": 1,
    "model": 1,
    "schemas": 1,
    "airfoil": 2,
    "structure": 2,
    "inflow": 2,
    "aero": 2,
    "response": 3,
    "loads": 4,
    "trim": 4,
    "ca": 5,
    "hifi": 5,
    "coupling": 6,
    "control": 6,
    "plots": 6,
    "cli": 7,
    "jobserver": 7,  # forks the command line's verbs (it imports rotorcore.cli)
}


def _modules():
    for p in sorted(PKG.rglob("*.py")):
        parts = p.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        yield name, p


def _part(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "rotorcore"


def _imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module, [a.name for a in node.names], node.lineno
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, [], node.lineno


def test_every_part_of_the_package_has_a_layer():
    parts = {_part(m) for m, _ in _modules()}
    assert parts <= set(LAYERS), sorted(parts - set(LAYERS))


def test_no_import_runs_up_the_layers():
    bad = []
    for name, path in _modules():
        own = LAYERS[_part(name)]
        for mod, _, line in _imports(path):
            if mod.split(".")[0] != "rotorcore":
                continue
            if LAYERS[_part(mod)] > own:
                bad.append(f"{path.relative_to(ROOT)}:{line} ({_part(name)}) imports {mod}")
    assert not bad, "\n".join(bad)


#: What the configuration layer may import: itself and the layers below it (no solver, no
#: application).
LOW = ("errors", "model", "io", "schemas")


def test_configuration_layer_imports_no_application_layer():
    for name, path in _modules():
        if _part(name) != "model":
            continue
        for mod, _, line in _imports(path):
            if mod.startswith("rotorcore"):
                assert _part(mod) in LOW, f"{path}:{line} imports {mod}"


def test_no_module_imports_private_names_of_another():
    bad = []
    for _name, path in _modules():
        for mod, names, line in _imports(path):
            if not mod.startswith("rotorcore"):
                continue
            for n in names:
                if n.startswith("_") and not n.startswith("__"):
                    bad.append(f"{path.relative_to(ROOT)}:{line} imports {mod}.{n}")
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("name", ["rotorcore.seam"])
def test_the_seam_imports_no_solver(name):
    path = PKG / "seam.py"
    mods = {m for m, _, _ in _imports(path) if m.startswith("rotorcore")}
    assert mods <= {"rotorcore.errors"}, mods
