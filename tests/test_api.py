"""The Python API (``import robopath as rp``; robopath/api.py): docs/api.md's examples run as
doctests; ``rp.plan`` with keyword arguments in the config's user units equals the command
line's T on the thesis's Example 1; the keywords are the config's keys and fail with its
messages; ``import robopath`` stays light; the result's ``show()`` is the command line's table.
"""

from __future__ import annotations

import doctest
import inspect
import io
import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import robopath
import robopath as rp
from robopath import api
from robopath.cli import main
from robopath.config import _KEYS, config_from_dict, load_config
from robopath.exceptions import ConfigError
from robopath.planner import build_problem, check as planner_check, plan as planner_plan

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE1 = ROOT / "configs" / "example1_bezier.toml"


def example1_keywords() -> dict:
    """configs/example1_bezier.toml's values as rp.plan keyword arguments (user units)."""
    doc = tomllib.loads(EXAMPLE1.read_text(encoding="utf-8"))
    keys = {"title": doc["title"], **doc["robot"], **doc["path"], **doc["optimizer"],
            "limits": doc["limits"]}
    keys["urdf"] = str((EXAMPLE1.parent / doc["robot"]["urdf"]).resolve())
    return keys


@pytest.fixture(scope="module")
def slsqp() -> rp.PlanResult:
    """Example 1 planned with SLSQP through the API."""
    return rp.plan(EXAMPLE1, method="slsqp")


# ------------------------------------------------------------------------------- the docs
def test_docs_api_examples_run_as_doctests(monkeypatch):
    monkeypatch.chdir(ROOT)  # the examples use the repository's relative paths
    failures, attempted = doctest.testfile(
        str(ROOT / "docs" / "api.md"), module_relative=False, report=True,
        optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert attempted >= 40, attempted
    assert failures == 0, f"{failures} of docs/api.md's {attempted} examples failed (see above)"


def test_module_docstring_lists_every_entry_point():
    doc = robopath.__doc__
    for name in ("plan(", "check(", "problem(", "load_config(", "config_from_dict(", "plot(",
                 "animate(", "sweep(", "PlanResult", "Problem", "Config"):
        assert name in doc, name
    import pydoc

    text = pydoc.plain(pydoc.render_doc(robopath))
    for name in ("plan(source", "check(source", "problem(source", "animate(result",
                 "plot(result", "load_config(path"):
        assert name in text, name


def test_all_is_curated_and_resolves():
    assert set(robopath.__all__) >= {"plan", "check", "problem", "load_config",
                                     "config_from_dict", "plot", "animate", "sweep", "Config",
                                     "Problem", "PlanResult", "RobopathError", "ConfigError"}
    # No submodule but the callable sweep module, no private name.
    assert not [n for n in robopath.__all__ if n.startswith("_") and n != "__version__"]
    for name in robopath.__all__:
        assert getattr(robopath, name) is not None, name
    from robopath.config import Config
    from robopath.planner import Problem
    from robopath.results import PlanResult

    assert (rp.Config, rp.Problem, rp.PlanResult) == (Config, Problem, PlanResult)
    assert rp.load_config is load_config and rp.config_from_dict is config_from_dict
    assert set(robopath.__all__) <= set(dir(robopath))
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        robopath.nope  # noqa: B018


def test_import_is_light_and_plan_never_loads_matplotlib_or_meshcat():
    code = ("import sys, robopath as rp\n"
            "heavy = ('numpy', 'pinocchio', 'matplotlib', 'meshcat', 'scipy')\n"
            "loaded = lambda: sorted({m.split('.')[0] for m in sys.modules} & set(heavy))\n"
            "print(loaded())\n"
            f"r = rp.plan({str(EXAMPLE1)!r}, method='slsqp')\n"
            "print(loaded(), round(r.total_time, 3))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == "[]"                                   # import robopath: exceptions only
    assert lines[1] == "['numpy', 'pinocchio', 'scipy'] 5.855"  # planning: no plots, no meshcat


def test_sweep_is_the_module_and_callable():
    import robopath.sweep as sweep_module
    from robopath.sweep import load_sweep

    assert rp.sweep is sweep_module and callable(rp.sweep)
    assert rp.sweep.load_sweep is load_sweep
    assert type(sweep_module).__name__ == "_CallableModule"


# ------------------------------------------------------------------------------- rp.plan
def test_plan_keywords_equal_the_cli_on_example1(tmp_path):
    """The acceptance test: Example 1's values as keywords (hooke-jeeves, as the config has)."""
    keys = example1_keywords()
    assert keys["method"] == "hooke-jeeves" and keys["initial"] == 7.0
    result = rp.plan(**keys)
    out = tmp_path / "r.json"
    assert main(["plan", str(EXAMPLE1), "--json", str(out), "--quiet"]) == 0
    cli = json.loads(out.read_text(encoding="utf-8"))
    assert result.feasible and cli["feasible"]
    assert result.total_time == cli["total_time"]        # the same T, to the last bit
    assert result.intervals.tolist() == cli["intervals"]
    assert result.optimizer.method == cli["optimizer"]["method"] == "hooke-jeeves"
    assert result.optimizer.evaluations == cli["optimizer"]["evaluations"]
    assert 5.85 < result.total_time < 5.9                # README: 5.871 s from 7 s intervals
    assert result.to_dict()["constraints"] == cli["constraints"]


def test_every_source_gives_the_same_plan(slsqp):
    doc = tomllib.loads(EXAMPLE1.read_text(encoding="utf-8"))
    doc["robot"]["urdf"] = str((EXAMPLE1.parent / doc["robot"]["urdf"]).resolve())
    config = load_config(EXAMPLE1)
    direct = planner_plan(build_problem(config), method="slsqp")
    results = [rp.plan(str(EXAMPLE1), method="slsqp"), rp.plan(doc, method="slsqp"),
               rp.plan(config, method="slsqp"), rp.plan(rp.problem(config), method="slsqp"),
               rp.plan(slsqp), rp.plan(dict(doc, optimizer={"method": "slsqp"}))]
    for r in results:
        assert r.total_time == direct.total_time == slsqp.total_time
        assert r.optimizer.method == "slsqp"
    # A keyword given with a file goes into the config (the file says hooke-jeeves).
    assert rp.problem(slsqp).config.optimizer.method == "slsqp"
    assert rp.problem(EXAMPLE1).config.optimizer.method == "hooke-jeeves"


def test_keywords_are_the_config_keys():
    sig = inspect.signature(rp.plan)
    params = set(sig.parameters) - {"source"}
    sections = set().union(*(_KEYS[s] for s in ("robot", "path", "optimizer", "evaluation")))
    # Besides the config's keys: model= (a pinocchio model) and hj_acceleration=
    # (optimizer.acceleration's name in Python).
    assert params == api.KEYWORDS == sections | {"title", "unit_system", "limits", "obstacles",
                                                 "model", "geometry", "hj_acceleration"}
    assert len(params) == len(sections) + 7   # no key in two sections
    assert all(p.kind is p.KEYWORD_ONLY and p.default is None
               for name, p in sig.parameters.items() if name != "source")


def test_values_are_user_units():
    """Degrees in, radians inside (as a config file), for limits and locked joints."""
    p = rp.problem(**{**example1_keywords(), "locked": {"joint4": 30.0}})
    np.testing.assert_allclose(p.limits.velocity, np.radians([[-200, 200], [-150, 150]]))
    np.testing.assert_allclose(p.limits.jerk, np.radians([[-60, 60], [-60, 60]]))
    np.testing.assert_allclose(p.limits.torque, [[-20, 20], [-10, 10]])
    assert p.robot.locked["joint4"] == pytest.approx(math.radians(30.0), abs=1e-15)
    assert p.limits.tip_acceleration == 19.62


def test_numpy_arrays_tuples_and_paths_are_accepted():
    keys = example1_keywords()
    a = rp.problem(**keys)
    b = rp.problem(**{**keys, "urdf": Path(keys["urdf"]), "points": np.array(keys["points"]),
                      "samples": np.int64(9),
                      "limits": {k: tuple(map(tuple, v)) if isinstance(v, list) else v
                                 for k, v in keys["limits"].items()}})
    np.testing.assert_array_equal(a.joint_knots, b.joint_knots)
    assert a.limits == b.limits
    doc = {"robot": {"urdf": Path(keys["urdf"]), "elbow": "positive"},
           "path": {"points": np.array(keys["points"]), "samples": np.int64(9)},
           "limits": {"jerk": np.array(keys["limits"]["jerk"])}}
    c = rp.problem(doc)
    np.testing.assert_array_equal(a.joint_knots, c.joint_knots)
    np.testing.assert_allclose(c.limits.jerk, np.radians([[-60, 60], [-60, 60]]))


def test_overrides_merge_into_the_file():
    slow = rp.plan(EXAMPLE1, method="slsqp", limits={"acceleration": [[-90, 90], [-35, 35]]})
    d = slow.to_dict()["constraints"]
    assert d["acceleration"]["upper"] == [90.0, 35.0]
    assert d["jerk"]["upper"] == [60.0, 60.0] and d["torque"]["upper"] == [20.0, 10.0]
    assert slow.total_time == pytest.approx(7.244, abs=5e-4)
    assert "acceleration joint2 lower" in slow.binding()
    # samples and max_deviation replace each other (a config holds one of them).
    p = rp.problem(EXAMPLE1, samples=5)
    assert p.n_intervals == 4
    chosen = rp.problem(EXAMPLE1, max_deviation=0.002)
    assert chosen.config.path.max_deviation == 0.002
    with pytest.raises(ConfigError, match="give path.samples .* or path.max_deviation"):
        rp.problem(EXAMPLE1, samples=5, max_deviation=0.002)


@pytest.mark.parametrize("key, value, field", [
    ("payload", -1.0, "robot.payload"),
    ("samples", 1, "path.samples"),
    ("curve", "bezir", "path.curve"),
    ("method", "newton", "optimizer.method"),
    ("initial", [1.0, -2.0], "optimizer.initial[1]"),
    ("limits", {"jerk": [[60, -60], [-60, 60]]}, "limits.jerk[0]"),
    ("limits", {"velocty": [[-1, 1], [-1, 1]]}, "limits.velocty"),
    ("elbow", "up", "robot.elbow"),
])
def test_bad_values_get_the_config_messages(key, value, field):
    keys = example1_keywords()
    doc = {"robot": {"urdf": keys["urdf"]}, "path": {"points": keys["points"]}}
    section = "limits" if key == "limits" else api._SECTION_OF[key]
    expected = json.loads(json.dumps(doc))
    if key == "limits":
        expected["limits"] = value
    else:
        expected.setdefault(section, {})[key] = value
    with pytest.raises(ConfigError) as want:
        config_from_dict(expected)
    with pytest.raises(ConfigError) as got:
        rp.plan(urdf=keys["urdf"], points=keys["points"], **{key: value})
    assert str(got.value) == str(want.value)
    assert got.value.field == want.value.field == field


def test_unknown_keywords_and_wrong_sources():
    with pytest.raises(TypeError, match="unexpected keyword argument 'point'"):
        rp.plan(urdf="x.urdf", point=[[0, 0]])
    with pytest.raises(TypeError, match="'paylod'; did you mean 'payload'"):
        rp.problem(EXAMPLE1, paylod=1.0)
    config = load_config(EXAMPLE1)
    with pytest.raises(TypeError, match="payload cannot change a Config"):
        rp.plan(config, payload=1.0)
    with pytest.raises(TypeError, match="expected a config file"):
        rp.plan(42)
    with pytest.raises(ConfigError, match="config file not found"):
        rp.plan(ROOT / "no_such.toml")
    with pytest.raises(ConfigError, match="robot.urdf: missing"):
        rp.plan(points=[[0.5, 0.5], [0.6, 0.5]])
    # The optimiser's keywords on a built problem are validated as [optimizer] entries.
    with pytest.raises(ConfigError, match=r"optimizer.tolerance: must be > 0, got -1"):
        rp.plan(rp.problem(config), tolerance=-1)
    with pytest.raises(ValueError, match="not made by robopath.plan"):
        rp.check(planner_plan(build_problem(config), method="slsqp"))


# ------------------------------------------------------------------------------- rp.check
def test_check(slsqp):
    again = rp.check(slsqp)
    assert again.feasible and again.total_time == slsqp.total_time
    assert again.optimizer is None
    h = slsqp.intervals * 1.1
    mine = rp.check(EXAMPLE1, h)
    theirs = planner_check(build_problem(load_config(EXAMPLE1)), h)
    assert mine.feasible and mine.total_time == pytest.approx(1.1 * slsqp.total_time, rel=1e-12)
    assert mine.to_dict()["constraints"] == theirs.to_dict()["constraints"]
    fast = rp.check(slsqp, 0.5)
    assert not fast.feasible and fast.total_time == 4.0
    assert fast.violations[0].startswith("acceleration of joint1: max 192.6")
    with pytest.raises(ConfigError, match="^intervals: 3 intervals given"):
        rp.check(slsqp, [1.0, 2.0, 3.0])
    with pytest.raises(TypeError, match="give the knot intervals"):
        rp.check(EXAMPLE1)
    with pytest.raises(TypeError, match="optimizer settings"):
        rp.check(load_config(EXAMPLE1), 1.0, method="slsqp")


# ------------------------------------------------------------------------------- the result
def test_show_prints_the_cli_table(slsqp, capsys):
    from robopath.output.tables import result_table

    slsqp.show()
    printed = capsys.readouterr().out
    assert printed == result_table(slsqp) + "\n"
    assert printed.startswith("Example 1, bezier: T = 5.8549 s, feasible\n")
    buf = io.StringIO()
    slsqp.show(buf)
    assert buf.getvalue() == printed


def test_show_displays_html_in_a_kernel(slsqp, monkeypatch):
    import IPython.display

    from robopath.output import tables

    shown = []
    monkeypatch.setattr(tables, "in_jupyter_kernel", lambda: True)
    monkeypatch.setattr(IPython.display, "display", shown.append)
    slsqp.show()
    (obj,) = shown
    from robopath.output.tables import result_table

    assert repr(obj) == result_table(slsqp)
    html = obj._repr_html_()
    assert "<table>" in html and html.count("<tr>") == len(result_table(slsqp).splitlines()) - 4
    assert "T = 5.8549 s, feasible" in html
    assert "binding: acceleration joint2 upper, jerk joint1 upper" in html
    assert "<td style='text-align:right'>70.000</td>" in html


def test_to_json_and_to_csv(slsqp):
    data = json.loads(slsqp.to_json())
    assert data["total_time"] == slsqp.total_time and data["binding"] == slsqp.binding()
    rows = slsqp.to_csv(rp.problem(slsqp).robot).splitlines()
    assert len(rows) == 1 + 8 * 49 + 1
    last = dict(zip(rows[0].split(","), map(float, rows[-1].split(","))))
    assert last["time_s"] == pytest.approx(slsqp.total_time, abs=1e-8)
    assert last["joint1_velocity_deg_s"] == pytest.approx(0.0, abs=1e-6)   # at rest at the end


# ------------------------------------------------------------------------------- outputs
def test_animate_checks_fps_and_returns_inline_html(slsqp):
    with pytest.raises(ConfigError, match="^fps: must be > 0 and at most 240"):
        rp.animate(slsqp, "x.html", fps=0)
    with pytest.raises(ConfigError, match=r"make 24000 frames \(at most 20000\); lower fps"):
        rp.animate({**slsqp.to_dict(), "intervals": [100.0] * 8}, "x.html", fps=30.0)
    page = rp.animate(slsqp, inline=True, height=300)
    assert page.data.startswith('<div style="width: 100%; height: 300px')
    assert "<iframe srcdoc=" in page.data and "MeshCat.Viewer" in page.data


def test_sweep_dict_equals_sweep_file(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    doc = {"base": "configs/example1_bezier.toml",
           "axis": [{"key": "optimizer.method", "values": ["slsqp"]},
                    {"key": "limits.acceleration[1]", "values": [[-70, 70], [-35, 35]]}]}
    from_dict = rp.sweep(doc, tmp_path / "a", jobs=1)
    file = tmp_path / "study.toml"
    file.write_text(f'base = "{EXAMPLE1}"\n[[axis]]\nkey = "optimizer.method"\nvalues = ["slsqp"]\n'
                    '[[axis]]\nkey = "limits.acceleration[1]"\nvalues = [[-70, 70], [-35, 35]]\n',
                    encoding="utf-8")
    from_file = rp.sweep(file, jobs=1)
    assert [f.name for f in from_file.files] == ["sweep.csv", "sweep.png"]
    assert from_file.files[0].parent == tmp_path / "study_sweep"   # the CLI's default folder
    T = [r["total_time"] for r in from_dict.rows]
    assert T == [r["total_time"] for r in from_file.rows]
    assert T[0] == pytest.approx(5.855, abs=5e-4) and T[1] == pytest.approx(7.244, abs=5e-4)
    assert (tmp_path / "a" / "sweep.csv").read_text().count("\n") == 3
    with pytest.raises(ConfigError, match=r"^sweep: axis 1 \(robot.paylod\): unknown key"):
        rp.sweep({"base": str(EXAMPLE1), "axis": [{"key": "robot.paylod", "values": [0.0]}]},
                 tmp_path / "b", jobs=1)
    with pytest.raises(TypeError, match="give out_dir"):
        rp.sweep(doc)


def test_compare_and_sample_are_entry_points():
    """rp.compare (TOPP-RA beside ours) and rp.sample (a fixed rate) from the package."""
    import robopath as rp

    assert "compare" in rp.__all__ and "sample" in rp.__all__
    result = rp.plan(str(Path(__file__).resolve().parents[1] / "configs" / "example1_bezier.toml"),
                     method="slsqp")
    s = rp.sample(result, 0.01)
    assert s.t[0] == 0.0 and s.t[-1] == pytest.approx(result.total_time, abs=1e-12)
    assert len(s.t) == int(result.total_time / 0.01) + 2   # 0, dt, ..., then T itself
    import robopath.compare as module

    assert callable(module) and module.compare is not None
