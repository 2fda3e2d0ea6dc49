"""The architecture: data flows one way and each heavy library has one home.

Scans every module's import statements (lazy imports inside functions included) with ``ast``:
- core modules (everything but ``output/`` and the shells ``cli``, ``reproduce``, ``sweep``) never import
  ``robopath.output``, matplotlib or meshcat;
- only ``robot/`` imports Pinocchio, coal and yourdfpy;
- only ``output/`` imports matplotlib and meshcat;
- module-level imports inside robopath form no cycle, and no cycle runs through ``output/``
  even counting lazy and type-checking imports; ``output/`` never imports the shells;
- no module imports another module's private (``_name``) names, nor reads them off an imported
  module (``module._name``); a planted import in a temporary package shows the scan catches it.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

from test_layers import absolute_module

PKG = Path(__file__).resolve().parents[1] / "robopath"
APPS = {"robopath.cli", "robopath.reproduce", "robopath.sweep", "robopath.__main__",
        "robopath.api"}  # the shells (the command line, the Python API)


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


_ALL = {".".join(p.relative_to(PKG.parent).with_suffix("").parts).removesuffix(".__init__")
        for p in PKG.rglob("*.py")}


def _imports(path: Path, top_level_only: bool = False) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out: set[str] = set()
    nodes = tree.body if top_level_only else ast.walk(tree)
    for node in nodes:
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            mod = absolute_module(node, package)
            subs = {f"{mod}.{a.name}" for a in node.names} & set(_ALL)
            # "from . import position" imports the submodule, not (only) the package's names.
            out |= subs if subs else {mod}
    return out


MODULES = {_module_name(p): p for p in sorted(PKG.rglob("*.py"))}


def _is(mod: str, root: str) -> bool:
    return mod == root or mod.startswith(root + ".")


@pytest.mark.parametrize("name", sorted(n for n in MODULES if not _is(n, "robopath.output")
                                        and n not in APPS))
def test_core_never_imports_output_matplotlib_or_meshcat(name):
    bad = {m for m in _imports(MODULES[name])
           if _is(m, "robopath.output") or _is(m, "matplotlib") or _is(m, "meshcat")}
    assert not bad, f"{name} imports {sorted(bad)}"


@pytest.mark.parametrize("name", sorted(MODULES))
def test_only_robot_imports_pinocchio_coal_yourdfpy(name):
    if _is(name, "robopath.robot"):
        return
    bad = {m for m in _imports(MODULES[name])
           if any(_is(m, lib) for lib in ("pinocchio", "coal", "hppfcl", "yourdfpy"))}
    assert not bad, f"{name} imports {sorted(bad)}"


def test_the_scan_sees_imports():
    # The checks above would pass vacuously if the scan found nothing.
    assert "pinocchio" in _imports(MODULES["robopath.robot.model"])
    assert "matplotlib.figure" in _imports(MODULES["robopath.output.canvas"])
    assert "robopath.output.files" in _imports(MODULES["robopath.cli"])
    assert len(MODULES) > 30


def test_no_import_cycles_at_module_level():
    graph = {n: {m for m in _imports(p, top_level_only=True) if m in MODULES and m != n}
             for n, p in MODULES.items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                cycle = stack[stack.index(m):] + [m]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if m not in state:
                visit(m)
        stack.pop()
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n)


# ---------------------------------------------------------------------- the output layer
@functools.cache
def _graph(all_imports: bool) -> dict[str, set[str]]:
    """Module -> the package modules it imports (with ``all_imports``, lazy ones too)."""
    return {n: {m for m in _imports(p, top_level_only=not all_imports) if m in MODULES and m != n}
            for n, p in MODULES.items()}


def _cycle_through(graph: dict[str, set[str]], start: str) -> list[str] | None:
    """A shortest import cycle from ``start`` back to it, or None."""
    paths = {m: [start, m] for m in graph[start]}
    queue = list(paths)
    while queue:
        n = queue.pop(0)
        if n == start:
            return paths[n]
        for m in sorted(graph.get(n, ())):
            if m not in paths:
                paths[m] = paths[n] + [m]
                queue.append(m)
    return None


@pytest.mark.parametrize("name", sorted(n for n in MODULES if _is(n, "robopath.output")))
def test_no_import_cycle_runs_through_output(name):
    # Lazy imports inside functions and TYPE_CHECKING imports count: a circle through them
    # still ties the modules together (files <-> plots, sweep <-> sweep_plots were two).
    cycle = _cycle_through(_graph(all_imports=True), name)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


@pytest.mark.parametrize("name", sorted(n for n in MODULES if _is(n, "robopath.output")))
def test_output_never_imports_the_shells(name):
    bad = {m for m in _imports(MODULES[name]) if any(_is(m, app) for app in APPS)}
    assert not bad, f"{name} imports {sorted(bad)} (the shells sit above the output layer)"


# ------------------------------------------------------------------------ private names
def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def private_imports(package: Path) -> list[str]:
    """Every use of another module's private name inside ``package`` (a folder of a Python
    package): ``from .x import _y`` (at module level or in a function) and ``x._y`` where
    ``x`` is bound to one of the package's modules.

    Returns:
        ``"<module>:<line>: <what>"`` entries, sorted.
    """
    root = package.parent
    names = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        names[".".join(parts)] = path
    found = []
    for name, path in names.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        pkg = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        bound: dict[str, str] = {}   # local name -> the package module it is bound to
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name in names:
                        bound[a.asname or a.name] = a.name if a.asname else a.name.split(".")[0]
            elif isinstance(node, ast.ImportFrom):
                mod = absolute_module(node, pkg)
                if mod not in names:
                    continue
                for a in node.names:
                    if f"{mod}.{a.name}" in names:
                        bound[a.asname or a.name] = f"{mod}.{a.name}"
                    elif _private(a.name) and mod != name:
                        found.append(f"{name}:{node.lineno}: from {mod} import {a.name}")
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and _private(node.attr):
                chain, value = [], node.value
                while isinstance(value, ast.Attribute):
                    chain.insert(0, value.attr)
                    value = value.value
                if isinstance(value, ast.Name) and value.id in bound:
                    mod = ".".join([bound[value.id]] + chain)
                    if mod in names and mod != name:
                        found.append(f"{name}:{node.lineno}: {mod}.{node.attr}")
    return sorted(found)


#: Private imports in modules other engineers are changing (issue #19); each is to be made
#: public or removed there. A new one anywhere fails the test.
KNOWN_PRIVATE_IMPORTS = {
    "robopath.api: from robopath.config import _KEYS",
    "robopath.api: from robopath.sweep import _PATH_KEYS",
    "robopath.sweep: from robopath.config import _KEYS",
}


def _without_line(entry: str) -> str:
    module, _, rest = entry.split(":", 2)
    return f"{module}:{rest}"


def test_no_module_imports_another_modules_private_names():
    found = {_without_line(e): e for e in private_imports(PKG)}
    new = sorted(e for key, e in found.items() if key not in KNOWN_PRIVATE_IMPORTS)
    assert not new, "private names used across modules (make them public or move them):\n" + \
        "\n".join(new)


def test_the_private_scan_catches_a_planted_import(tmp_path):
    pkg = tmp_path / "planted"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from . import a\n__version__ = '1'\n")
    (pkg / "a.py").write_text("_secret = 1\npublic = 2\n\n\ndef _helper():\n    return _secret\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text(
        "from .. import __version__, a\n"          # a dunder and a module: fine
        "from ..a import public\n"                  # a public name: fine
        "\n\ndef f():\n"
        "    from ..a import _helper\n"            # lazy, inside a function: caught
        "    return _helper(), a._secret, public\n")  # read off the module: caught
    (pkg / "c.py").write_text("import planted.a as m\n\nx = m._secret\n")
    assert private_imports(pkg) == [
        "planted.c:3: planted.a._secret",
        "planted.sub.b:6: from planted.a import _helper",
        "planted.sub.b:7: planted.a._secret",
    ]
    (pkg / "sub" / "b.py").write_text("from ..a import public\n")
    (pkg / "c.py").write_text("")
    assert private_imports(pkg) == []
