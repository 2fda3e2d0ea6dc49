"""Long paths: knots chosen for path.max_deviation, and Ctrl-C during a long plan.

- ``path.max_deviation`` holds on the final trajectory by an independent dense check: the
  planned spline sampled at 400 points per span, its tip's distance to a 200001-point polyline
  of the designed curve (nothing of robopath's deviation code);
- the knots are chosen (more than the thesis's 9) and the result says how;
- bad combinations are exit 2 naming the key;
- SIGINT during a 600-knot IPOPT plan (300 knots now take under 2 s) and a 200-knot pattern
  search: exit 130 within a
  second, one line, no traceback, and the result written with ``"interrupted": true`` (a
  feasible point, loadable), no figures.
"""

from __future__ import annotations

import json
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from robopath.cli import main
from robopath.config import load_config
from robopath.data import config_path
from robopath.planner import build_problem, plan
from robopath.spline import JointSpline

ROOT = Path(__file__).resolve().parents[1]


def _config(tmp_path: Path, extra_path: str = "", drop_samples: bool = True,
            method: str = "auto", samples: int | None = None) -> Path:
    text = Path(config_path("example1_bezier.toml")).read_text(encoding="utf-8")
    text = text.replace('urdf = "../urdf/scara.urdf"',
                        f'urdf = "{(ROOT / "urdf" / "scara.urdf").as_posix()}"')
    if drop_samples:
        text = text.replace("samples = 9\n", "")
    if samples is not None:
        text = text.replace("samples = 9\n", f"samples = {samples}\n")
    text = text.replace('method = "hooke-jeeves"', f'method = "{method}"')
    text = text.replace('curve = "bezier"', 'curve = "bezier"\n' + extra_path)
    p = tmp_path / "config.toml"
    p.write_text(text, encoding="utf-8")
    return p


def _dense_deviation(problem, h: np.ndarray) -> float:
    """The tip's largest distance from the designed curve, independently of robopath's code."""
    sp = JointSpline.fit(problem.joint_knots, h)
    t = np.concatenate([np.linspace(a, b, 400, endpoint=False)
                        for a, b in zip(sp.times[:-1], sp.times[1:])] + [sp.times[-1:]])
    tip = problem.robot.forward_kinematics(sp(t))
    s0, s1 = problem.curve.path_interval
    poly = np.asarray(problem.curve(np.linspace(s0, s1, 200001)))[:, :2]
    from scipy.spatial import cKDTree

    d, _ = cKDTree(poly).query(tip)
    # A polyline point is within (chord sag) of the curve: the polyline distance over-estimates
    # the true one by at most the spacing, 1.7 m / 2e5 = 9 um; subtracting nothing keeps the
    # check conservative.
    return float(d.max())


@pytest.mark.parametrize("bound", [1e-3, 2e-4])
def test_max_deviation_holds_by_a_dense_check(tmp_path, bound):
    cfg = load_config(_config(tmp_path, f"max_deviation = {bound}\n"))
    problem = build_problem(cfg)
    assert len(problem.joint_knots) == 9               # the first plan's uniform knots
    res = plan(problem)
    assert res.feasible
    knots = len(res.intervals) + 1
    assert knots > 9
    final = build_problem(cfg, knot_params=None)        # rebuilt below from the result's knots
    final.joint_knots = np.radians(np.asarray(res.to_dict()["joint_knots_deg"], dtype=float))
    dense = _dense_deviation(final, np.asarray(res.intervals))
    assert dense <= bound, (dense, bound, knots)
    assert res.path_deviation.max <= bound
    # robopath's own measurement agrees with the dense check to 2 %.
    assert res.path_deviation.max == pytest.approx(dense, rel=0.02, abs=2e-5)
    assert any("max_deviation" in n and f"{knots} knots" in n for n in res.notes), res.notes


def test_max_deviation_fewer_knots_than_uniform(tmp_path):
    """The chosen knots hold 0.1 mm with fewer knots than uniform spacing needs (65: 0.095 mm
    in the issue's table), and uniform 33 knots (0.50 mm) do not hold it."""
    cfg = load_config(_config(tmp_path, "max_deviation = 0.0001\n"))
    res = plan(build_problem(cfg))
    assert res.feasible and res.path_deviation.max <= 1e-4
    assert len(res.intervals) + 1 <= 65
    uniform = load_config(_config(tmp_path, drop_samples=False))
    uniform.path.samples = 33
    r33 = plan(build_problem(uniform), method="auto")
    assert r33.path_deviation.max > 1e-4


@pytest.mark.parametrize("extra, drop, needle", [
    ("max_deviation = 0.001\n", False, "not both"),
    ("max_deviation = -1\n", True, "must be > 0"),
    ("max_deviation = 1e-9\n", True, "below"),
    ("max_deviation = true\n", True, "expected a number"),
])
def test_max_deviation_bad_input(tmp_path, capsys, extra, drop, needle):
    cfg = _config(tmp_path, extra, drop_samples=drop)
    code = main(["plan", str(cfg), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert "path.max_deviation" in err and needle in err, err
    assert "Traceback" not in err


def test_max_deviation_refused_on_explicit_knots(tmp_path, capsys):
    cfg = _config(tmp_path, "max_deviation = 0.001\n")
    text = cfg.read_text().replace('curve = "bezier"', 'curve = "knots"')
    cfg.write_text(text)
    assert main(["plan", str(cfg), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "path.max_deviation" in err and "knots" in err


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True,
                         text=True).stdout
    return [int(x) for x in out.split()]


# (method, knots): the signal is sent once the plan's progress line shows this method on
# these knots with a feasible point reported (its best T), whatever the machine's speed and
# load. Writing the interrupted 300-knot result (re-check, JSON, CSV) takes 0.73-0.77 s of CPU
# here, idle or beside two CPU-bound processes, and up to 1.01 s in a suite run with two test
# workers beside other work; 250 knots keep a margin under the second.
LONG_PLANS = [("ipopt", 250), ("hooke-jeeves", 200)]


@pytest.mark.parametrize("method, knots", LONG_PLANS, ids=[p[0] for p in LONG_PLANS])
@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"),
                                             (signal.SIGTERM, 143, "terminated")])
def test_signal_during_a_long_plan(tmp_path, sig, code, word, method, knots):
    from conftest import Running

    cfg = _config(tmp_path, drop_samples=False, method=method, samples=knots)
    out_json = tmp_path / "result.json"
    out_dir = tmp_path / "out"
    run = Running(["plan", str(cfg), "--json", str(out_json), "--out", str(out_dir)])
    try:
        run.wait_for(rf"^robopath: plan: {method}, {knots} knots, .*best T = ")
        # as Ctrl-C does: the whole process group
        run.signal(sig, group=sig == signal.SIGINT)
        assert run.finish() == code, run.stderr
    finally:
        run.kill()
    err = run.stderr
    run.assert_stopped_in_time()
    assert "Traceback" not in err
    lines = run.message_lines()
    assert len(lines) == 1 and word in lines[0], lines
    assert _children(run.proc.pid) == []
    # The best feasible point so far, re-checked, written with "interrupted": true, no figures.
    assert "interrupted\": true" in lines[0]
    data = json.loads(out_json.read_text(encoding="utf-8"))
    assert data["interrupted"] is True
    assert data["feasible"] is True
    assert len(data["intervals"]) == knots - 1
    assert (out_dir / "result.json").is_file() and (out_dir / "trajectory.csv").is_file()
    assert not list(out_dir.glob("*.png"))
    from robopath.output.rebuild import load_result

    assert load_result(out_json)["interrupted"] is True


def test_max_deviation_leaves_the_problem_as_it_was(tmp_path):
    """Planning twice on one Problem chooses the knots twice (the API and notebooks replan)."""
    problem = build_problem(load_config(_config(tmp_path, "max_deviation = 0.001\n")))
    first = plan(problem)
    second = plan(problem)
    assert len(problem.joint_knots) == 9
    assert len(first.intervals) == len(second.intervals) > 8
    assert second.total_time == pytest.approx(first.total_time, rel=1e-12)
    assert second.to_dict()["path"]["max_deviation"] == 0.001
    assert len(second.to_dict()["path"]["knot_parameters"]) == len(second.intervals) + 1
    # The knot selection sets no undeclared attribute on a Problem (it shares the curve's
    # nearest-point finder through the declared field).
    import dataclasses

    assert set(vars(problem)) == {f.name for f in dataclasses.fields(problem)}
    assert problem.nearest_finder is not None


@pytest.mark.parametrize("argv_extra, text_extra, needle", [
    ([], "", "no fixed knots to check"),
])
def test_check_refuses_max_deviation(tmp_path, capsys, argv_extra, text_extra, needle):
    cfg = _config(tmp_path, "max_deviation = 0.001\n")
    assert main(["check", str(cfg), "--intervals", "1"]) == 2
    err = capsys.readouterr().err
    assert "path.max_deviation" in err and needle in err and "Traceback" not in err


@pytest.mark.parametrize("replace, argv, needle", [
    (('initial = 7.0', 'initial = 7.0\nstarts = 3'), [], "optimizer.starts = 3"),
    (('initial = 7.0', 'initial = [7, 7, 7, 7, 7, 7, 7, 7]'), [], "give one interval"),
    (None, ["--curve", "knots"], "fixes its own knots"),
])
def test_max_deviation_needs_chosen_knots(tmp_path, capsys, replace, argv, needle):
    cfg = _config(tmp_path, "max_deviation = 0.001\n")
    if replace:
        cfg.write_text(cfg.read_text().replace(*replace))
    assert main(["plan", str(cfg), "--quiet", *argv]) == 2
    err = capsys.readouterr().err
    assert "path.max_deviation" in err and needle in err and "Traceback" not in err, err


def test_interrupt_during_knot_selection_writes_the_current_round(tmp_path):
    """SIGINT while the knots are being chosen: the result written belongs to the round that
    was running (its own knots and intervals), says the bound is not yet met, and loads."""
    from conftest import Running

    cfg = _config(tmp_path, "max_deviation = 2e-6\n")
    out_json = tmp_path / "r.json"
    run = Running(["plan", str(cfg), "--json", str(out_json)])
    try:
        # the second round, once it has a feasible point (its progress line says so)
        run.wait_for(r"^robopath: plan: knot selection round 2, .*best T = ")
        run.signal(signal.SIGINT, group=True)
        code = run.finish()
    finally:
        run.kill()
    run.assert_stopped_in_time()
    err = run.stderr
    assert code == 130 and "Traceback" not in err, err
    from robopath.output.rebuild import load_result

    data = load_result(out_json)
    assert data["interrupted"] is True
    assert len(data["joint_knots_deg"]) == len(data["intervals"]) + 1
    assert len(data["intervals"]) > 8            # the second round's knots, not the first's
    assert any("not yet met" in n for n in data["notes"]), data["notes"]
    assert data["optimizer"]["method"] in ("slsqp", "ipopt")


@pytest.mark.parametrize("method", ["slsqp", "hooke-jeeves+slsqp"])
def test_slsqp_refuses_more_intervals_than_ctrl_c_can_wait_for(tmp_path, capsys, method):
    """Beyond 80 intervals SciPy's SLSQP would hold the interpreter for seconds per QP call:
    refused before any work (exit 2) with the alternative; 80 intervals are taken."""
    from robopath.optimize.size import MAX_INTERVALS

    assert MAX_INTERVALS == 80
    cfg = _config(tmp_path, drop_samples=False, method=method, samples=82)
    t0 = time.perf_counter()
    assert main(["plan", str(cfg), "--quiet"]) == 2
    assert time.perf_counter() - t0 < 2.0
    err = capsys.readouterr().err
    assert f'optimizer.method = "{method}": 81 intervals' in err and "at most 80" in err, err
    assert '"ipopt"' in err and "Traceback" not in err


def test_slsqp_refusal_after_knot_selection_names_max_deviation(tmp_path, capsys):
    cfg = _config(tmp_path, "max_deviation = 1e-5\n", method="slsqp")
    assert main(["plan", str(cfg), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "path.max_deviation = 1e-05 m: the knots chosen for it give" in err, err
    assert '"slsqp" takes at most 80' in err and "Traceback" not in err
