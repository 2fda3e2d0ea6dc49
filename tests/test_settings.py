"""One Settings dataclass holds the plan's options; the optimisers and the knots form no circle."""

from __future__ import annotations

import ast
import dataclasses
import inspect
import subprocess
import sys
from pathlib import Path

import pytest

import robopath.api as api
from robopath import planner
from robopath.config import OptimizerConfig, config_from_dict, load_config
from robopath.exceptions import ConfigError, OptimizerError
from robopath.optimize import registry
from robopath.optimize import METHODS
from robopath.optimize.settings import OPTION_NAMES, Settings
from robopath.planner import build_problem, plan, resolve_settings

from conftest import CONFIGS, make_config

PKG = Path(__file__).resolve().parents[1] / "robopath"
EXAMPLE1 = CONFIGS / "example1_bezier.toml"


def test_the_config_table_the_planner_and_the_api_take_the_same_options():
    assert OptimizerConfig is Settings
    assert OPTION_NAMES == tuple(f.name for f in dataclasses.fields(Settings))
    # planner.plan: the problem, then exactly the options, in the table's order.
    params = list(inspect.signature(plan).parameters)
    assert params[0] == "problem" and tuple(params[1:]) == OPTION_NAMES
    # rp.plan: every option is a keyword (with the other config keys), None by default.
    sig = inspect.signature(api.plan).parameters
    for name in OPTION_NAMES:
        assert sig[name].kind is inspect.Parameter.KEYWORD_ONLY and sig[name].default is None
    assert set(OPTION_NAMES) <= api.KEYWORDS
    # Every name has an implementation, in the names' order.
    assert registry.method_names() == METHODS


def _sample(option: dataclasses.Field):
    """A valid value of an option, other than its default."""
    check = option.metadata
    return {"method": "slsqp", "intervals": [3.0], "boolean": False,
            "number": check.get("at_least", 0.25) * 2,
            "integer": check.get("minimum", 0) + 2}[check["kind"]]


@pytest.mark.parametrize("option", dataclasses.fields(Settings), ids=lambda f: f.name)
def test_every_field_is_read_from_the_optimizer_table(option):
    value = _sample(option)
    assert value != option.default
    data = make_config([[0.3, 0.3], [0.4, 0.4]])
    data["optimizer"] = {option.name: value}
    assert getattr(config_from_dict(data).optimizer, option.name) == value
    # ... and the planner takes it by the same name.
    problem = build_problem(config_from_dict(make_config([[0.3, 0.3], [0.4, 0.4]])))
    assert getattr(resolve_settings(problem, {option.name: value}), option.name) == value


def test_the_defaults_are_the_dataclass_defaults():
    data = make_config([[0.3, 0.3], [0.4, 0.4]])
    data.pop("optimizer", None)
    assert config_from_dict(data).optimizer == Settings()


@pytest.fixture(scope="module")
def problem():
    return build_problem(load_config(EXAMPLE1).with_overrides(seed=5, max_evaluations=300))


def test_an_explicit_zero_is_used(problem):
    assert resolve_settings(problem, {"seed": 0}).seed == 0
    assert resolve_settings(problem, {"seed": None}).seed == 5          # not given: the config's
    assert resolve_settings(problem, {"max_evaluations": None}).max_evaluations == 300


@pytest.mark.parametrize("name, value, needle", [
    ("max_evaluations", 0, "optimizer.max_evaluations: must be >= 1, got 0"),
    ("starts", 0, "optimizer.starts: must be >= 1, got 0"),
    ("tolerance", 0.0, "optimizer.tolerance: must be > 0, got 0"),
    ("step", 0, "optimizer.step: must be > 0, got 0"),
    ("goal", 0, "optimizer.goal: must be > 0, got 0"),
    ("acceleration", 0, "optimizer.acceleration: must be >= 1 (eq. 4.1), got 0"),
    ("method", "", "optimizer.method: '' is not one of"),
])
def test_an_explicit_zero_the_config_refuses_is_refused_not_replaced(problem, name, value,
                                                                      needle):
    with pytest.raises(OptimizerError) as info:
        plan(problem, **{name: value})
    assert str(info.value).startswith(needle) and "\n" not in str(info.value)
    with pytest.raises(ConfigError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        api.plan(EXAMPLE1, **{name: value})


def test_an_explicit_zero_sampling_is_refused(problem):
    with pytest.raises(ValueError, match="samples_per_span must be >= 2, got 0"):
        problem.evaluator(samples_per_span=0)


def test_the_config_loads_without_scipy_optimize():
    code = "import sys, robopath.config; print('scipy.optimize' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=PKG.parent)
    assert out.stdout.strip() == "False"


def _module(path: Path) -> str:
    parts = list(path.relative_to(PKG.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _runtime_imports(path: Path) -> set[str]:
    """The robopath modules a module imports when run, lazy imports included (those under
    ``if TYPE_CHECKING:`` are for the type checker only)."""
    name = _module(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out: set[str] = set()

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                continue
            if isinstance(child, ast.ImportFrom):
                base = package.split(".")[:len(package.split(".")) - (child.level - 1)] \
                    if child.level else []
                mod = ".".join(base + ([child.module] if child.module else []))
                subs = {f"{mod}.{a.name}" for a in child.names} & MODULES.keys()
                out.update(subs or {mod})
            elif isinstance(child, ast.Import):
                out.update(a.name for a in child.names)
            visit(child)

    visit(ast.parse(path.read_text(encoding="utf-8")))
    return {m for m in out if m in MODULES and m != name}


MODULES = {_module(p): p for p in PKG.rglob("*.py")}
OURS = {n for n in MODULES if n.startswith("robopath.optimize")} | {
    "robopath.knots", "robopath.planner", "robopath.problems"}


def test_no_import_cycle_through_the_optimisers_the_knots_or_the_planner_even_lazily():
    graph = {n: _runtime_imports(p) for n, p in MODULES.items()}

    def reaches(start: str, goal: str) -> bool:
        seen, todo = set(), [start]
        while todo:
            n = todo.pop()
            if n == goal:
                return True
            if n not in seen:
                seen.add(n)
                todo += graph.get(n, ())
        return False

    cycles = sorted(f"{a} -> {b}" for a in OURS for b in graph[a] if reaches(b, a))
    assert not cycles, cycles
    assert "robopath.knots" in graph["robopath.planner"]          # the scan sees imports
    assert "robopath.planner" not in graph["robopath.knots"]


@pytest.mark.parametrize("name", sorted(n for n in OURS if n != "robopath.planner"))
def test_no_private_names_of_other_modules_and_no_late_imports(name):
    text = MODULES[name].read_text(encoding="utf-8")
    assert "noqa: E402" not in text
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.ImportFrom):
            private = [a.name for a in node.names if a.name.startswith("_")]
            assert not private, f"{name} imports {private} from {node.module}"
