"""The layers: every module has a place, every import goes down (or across), and no import
circle exists, counting every import: module level, inside functions, under TYPE_CHECKING.

The layer order (docs/architecture.md draws it from these same scans), top to bottom; a module
may import modules of its own layer or of any layer below it, never above:

====  ==============  ==========================================================================
  7   face            the package's API (``robopath``), ``__main__``, ``cli``, ``api``,
                      ``reproduce``, ``sweep``, ``compare``
  6   output          ``robopath.output.*``: files, figures, tables, the scene, the viewer
  5   orchestration   ``problems`` (a problem in SI), ``knots`` (knot selection: plans
                      again), ``planner``
  4   contract        ``config``, ``results``, ``deviation``, ``sampling``
  3   optimisers      ``robopath.optimize.*`` (the sparse programme among them)
  2   constraints     ``robopath.constraints.*``, ``spline``, ``span``
  1   model           ``robopath.robot.*``, ``curves``, ``obstacles``
  0   base            ``exceptions``, ``units``, ``interrupt``, ``executor``, ``data``
====  ==============  ==========================================================================

Imports within a layer are allowed (the family modules share ``constraints.family``; the robot's
mixins make one model), but the whole graph has no cycle.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "robopath"

#: Layer index by module name or package prefix (the longest match wins).
LAYERS: dict[str, int] = {
    "robopath": 7, "robopath.__main__": 7, "robopath.cli": 7, "robopath.api": 7,
    "robopath.reproduce": 7, "robopath.sweep": 7, "robopath.compare": 7,
    "robopath.reference": 7,
    "robopath.output": 6,
    "robopath.knots": 5, "robopath.planner": 5, "robopath.problems": 5,
    "robopath.feasibility": 5,
    "robopath.config": 4, "robopath.results": 4, "robopath.deviation": 4,
    "robopath.sampling": 4, "robopath.trajectory": 4, "robopath.config_units": 4,
    "robopath.config_reader": 4, "robopath.waypoints": 4,
    "robopath.optimize": 3,
    "robopath.constraints": 2, "robopath.spline": 2, "robopath.span": 2,
    "robopath.robot": 1, "robopath.robot.erd": 1, "robopath.curves": 1, "robopath.obstacles": 1,
    "robopath.exceptions": 0, "robopath.units": 0, "robopath.interrupt": 0,
    "robopath.executor": 0, "robopath.data": 0, "robopath.progress": 0,
}
LAYER_NAMES = ("base", "model", "constraints", "optimisers", "contract", "orchestration",
               "output", "face")


def modules(package: Path) -> dict[str, Path]:
    """Every module of ``package`` (a folder) by dotted name (a package by its own name)."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def absolute_module(node: ast.ImportFrom, package: str) -> str:
    """The module a ``from ... import`` names, made absolute from ``package`` (the importing
    module's package)."""
    if not node.level:
        return node.module or ""
    base = package.split(".")
    base = base[:len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def import_graph(package: Path) -> dict[str, set[str]]:
    """Module -> the package's modules it imports, every import statement counted (module
    level, inside functions and classes, under ``if TYPE_CHECKING``); a package that discovers
    its modules (``pkgutil.iter_modules``: the registries of families, optimisers, curves and
    result files) imports each of its own modules."""
    mods = modules(package)
    graph: dict[str, set[str]] = {}
    for name, path in mods.items():
        pkg = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        found: set[str] = set()
        text = path.read_text(encoding="utf-8")
        if path.name == "__init__.py" and "pkgutil.iter_modules" in text:
            found |= {m for m in mods if m.rpartition(".")[0] == name}
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                mod = absolute_module(node, pkg)
                subs = [f"{mod}.{a.name}" for a in node.names if f"{mod}.{a.name}" in mods]
                targets = subs or [mod]    # "from . import x" imports the submodule x
            else:
                continue
            for t in targets:
                # "import a.b.c" binds the deepest module that exists in the package.
                while t and t not in mods:
                    t = t.rpartition(".")[0]
                if t and t != name:
                    found.add(t)
        graph[name] = found
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` (``[a, b, ..., a]``), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                cycle = visit(m)
                if cycle:
                    return cycle
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            cycle = visit(n)
            if cycle:
                return cycle
    return None


def layer(name: str) -> int | None:
    """The layer of module ``name`` (its longest listed prefix), or None if it has none."""
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        key = ".".join(parts[:k])
        if key in LAYERS:
            return LAYERS[key]
    return None


GRAPH = import_graph(PKG)


def test_every_module_has_a_layer():
    # robopath (the package itself) is listed, so a prefix match would place anything new in
    # the face layer: a module must be listed under a package that is not robopath itself.
    unplaced = [n for n in GRAPH if n != "robopath" and
                max((k for k in LAYERS if n == k or n.startswith(k + ".")), key=len) == "robopath"]
    assert not unplaced, f"modules without a layer (add them to LAYERS): {unplaced}"
    assert len(GRAPH) > 60


@pytest.mark.parametrize("name", sorted(GRAPH))
def test_imports_go_down_the_layers(name):
    up = sorted(f"{m} ({LAYER_NAMES[layer(m)]})" for m in GRAPH[name] if layer(m) > layer(name))
    assert not up, f"{name} ({LAYER_NAMES[layer(name)]}) imports a higher layer: {up}"


def test_no_import_cycle_counting_every_import():
    cycle = find_cycle(GRAPH)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_scan_counts_lazy_type_checking_and_discovered_imports():
    # The scan would pass vacuously if it missed the imports it is meant to count.
    assert "robopath.output.files" in GRAPH["robopath.cli"]          # inside functions
    assert "robopath.constraints.family" in GRAPH["robopath.config"]
    assert "robopath.spline" in GRAPH["robopath.constraints.family"]  # TYPE_CHECKING only
    assert "robopath.constraints.power" in GRAPH["robopath.constraints"]   # discovered
    assert "robopath.output.exports.result_json" in GRAPH["robopath.output.exports"]


def test_a_planted_function_level_cycle_fails(tmp_path):
    pkg = tmp_path / "planted"
    (pkg / "low").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "low" / "__init__.py").write_text("")
    (pkg / "low" / "base.py").write_text("X = 1\n")
    (pkg / "top.py").write_text("from .low import base\n\n\ndef run():\n    return base.X\n")
    assert find_cycle(import_graph(pkg)) is None
    # A lazy import back up, inside a function: a circle all the same.
    (pkg / "low" / "base.py").write_text("X = 1\n\n\ndef lazy():\n    from .. import top\n"
                                        "    return top.run\n")
    assert find_cycle(import_graph(pkg)) == ["planted.low.base", "planted.top",
                                             "planted.low.base"]
    # And one under TYPE_CHECKING.
    (pkg / "low" / "base.py").write_text("from typing import TYPE_CHECKING\n\n"
                                        "if TYPE_CHECKING:\n    import planted.top\n")
    assert find_cycle(import_graph(pkg)) is not None
    # And a plugin that imports the package which discovers it.
    (pkg / "low" / "base.py").write_text("X = 1\n")
    (pkg / "low" / "__init__.py").write_text(
        "import importlib\nimport pkgutil\n\nREG = []\n\nfor m in pkgutil.iter_modules(__path__):\n"
        "    importlib.import_module(f'.{m.name}', __name__)\n")
    assert find_cycle(import_graph(pkg)) is None
    (pkg / "low" / "base.py").write_text("from . import REG\n")
    assert find_cycle(import_graph(pkg)) == ["planted.low", "planted.low.base", "planted.low"]


def test_the_architecture_diagram_is_drawn_from_these_imports():
    import importlib.util

    path = PKG.parent / "scripts" / "architecture_diagram.py"
    spec = importlib.util.spec_from_file_location("architecture_diagram", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.current() == module.diagram(), \
        "docs/architecture.md's diagram is stale: run scripts/architecture_diagram.py --write"
    assert "L7 -->" in module.diagram() and "L1 -->|" in module.diagram()


#: The most lines a source file may have (a concept that outgrows it is split by concept).
MAX_LINES = 700


def test_no_source_file_over_700_lines():
    sizes = {p.relative_to(PKG.parent).as_posix(): len(p.read_text(encoding="utf-8").splitlines())
             for p in PKG.rglob("*.py")}
    big = {k: v for k, v in sizes.items() if v > MAX_LINES}
    assert not big, f"split by concept: {big}"
    assert max(sizes.values()) > 300      # the scan read the files
