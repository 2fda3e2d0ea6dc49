"""The architecture: data flows one way and each heavy library has one home.

Scans every module's import statements (lazy imports inside functions included) with ``ast``:
- core modules (everything but ``output/`` and the shells ``cli``, ``reproduce``, ``sweep``) never import
  ``robopath.output``, matplotlib or meshcat;
- only ``robot/`` imports Pinocchio, coal and yourdfpy;
- only ``output/`` imports matplotlib and meshcat;
- module-level imports inside robopath form no cycle.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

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
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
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
