"""Rest-to-rest boundaries: two virtual knots (Lin, Chang & Luh 1983), zero end acceleration."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from conftest import CONFIGS
from robopath.cli import main
from robopath.config import load_config
from robopath.output.rebuild import load_result, trajectory_from_result
from robopath.planner import build_problem, check, plan
from robopath.spline import JointSpline, rest_knots


def test_rest_spline_has_zero_end_velocity_and_acceleration():
    rng = np.random.default_rng(3)
    for n in (2, 3, 5, 9):
        q = rng.normal(size=(n, 3))
        h = rng.uniform(0.2, 2.0, n + 1)
        sp = JointSpline.fit_rest(q, h)
        np.testing.assert_allclose(sp.vel[[0, -1]], 0.0, atol=1e-9)
        np.testing.assert_allclose(sp.acc[[0, -1]], 0.0, atol=1e-9)
        full = rest_knots(q, h)
        np.testing.assert_allclose(full[[0, *range(2, n), n + 1]], q, atol=1e-12)
        # The same trajectory as SciPy's clamped spline through all n + 2 knots.
        t = np.concatenate([[0.0], np.cumsum(h)])
        ref = CubicSpline(t, full, bc_type="clamped")
        tt = np.linspace(0, t[-1], 1001)
        np.testing.assert_allclose(sp(tt), ref(tt), atol=1e-9)
        np.testing.assert_allclose(sp(tt, 2), ref(tt, 2), atol=1e-7)


@pytest.fixture(scope="module")
def rest_result():
    cfg = load_config(CONFIGS / "example1_bezier.toml")
    cfg.path.boundary = "rest"
    problem = build_problem(cfg)
    return problem, plan(problem, method="slsqp")


def test_rest_plan_is_feasible_and_at_rest(rest_result):
    problem, res = rest_result
    assert res.feasible and problem.n_intervals == 10 and len(res.intervals) == 10
    sp = res.spline
    np.testing.assert_allclose(sp(np.array([0.0, sp.duration]), 1), 0.0, atol=1e-9)
    np.testing.assert_allclose(sp(np.array([0.0, sp.duration]), 2), 0.0, atol=1e-9)
    clamped = plan(build_problem(load_config(CONFIGS / "example1_bezier.toml")), method="slsqp")
    assert res.total_time > clamped.total_time    # starting and stopping softly takes longer
    d = res.to_dict()
    assert d["virtual_knots"] == [1, 9] and len(d["joint_knots_deg"]) == 11
    # The real knots are the path's; the re-check (finer, Pinocchio) agrees.
    np.testing.assert_allclose(np.asarray(d["cartesian_knots"])[[0, 2, 3, 8, 10]],
                               problem.cartesian_knots[[0, 1, 2, 7, 8]], atol=1e-12)
    again = check(problem, res.intervals)
    assert again.feasible


def test_rest_results_rebuild_the_same_trajectory(rest_result, tmp_path):
    _, res = rest_result
    f = tmp_path / "r.json"
    f.write_text(res.to_json())
    traj = trajectory_from_result(load_result(f))
    t = traj["time"]
    q, v, a = res.spline.state(t)
    np.testing.assert_allclose(traj["position"], np.degrees(q), atol=1e-9)
    np.testing.assert_allclose(traj["acceleration"], np.degrees(a), atol=1e-7)
    np.testing.assert_allclose(traj["acceleration"][[0, -1]], 0.0, atol=1e-7)
    assert main(["plot", str(f), "--out", str(tmp_path / "png")]) == 0
    assert (tmp_path / "png" / "joint_accelerations.png").is_file()


def test_rest_with_hooke_jeeves_and_the_interval_count(tmp_path, capsys):
    cfg = (CONFIGS / "example1_bezier.toml").read_text()
    cfg = cfg.replace('urdf = "../urdf/scara.urdf"',
                      f'urdf = "{CONFIGS.parent / "urdf" / "scara.urdf"}"')
    cfg = cfg.replace("[path]", '[path]\nboundary = "rest"')
    # The pattern search on the rest problem's 10 intervals runs for about 50 s to its end; a
    # budget of 3000 evaluations keeps its best feasible point (the rest boundary's handling,
    # not the search's length, is tested here).
    assert "[optimizer]" in cfg
    cfg = cfg.replace("[optimizer]", "[optimizer]\nmax_evaluations = 3000")
    path = tmp_path / "rest.toml"
    path.write_text(cfg)
    assert main(["check", str(path), "--intervals", ",".join(["1"] * 8)]) == 2
    assert "10 intervals are needed" in capsys.readouterr().err
    out = tmp_path / "r.json"
    assert main(["plan", str(path), "--json", str(out), "--quiet"]) == 0
    data = json.loads(out.read_text())
    assert data["path"]["boundary"] == "rest" and data["feasible"]
    assert len(data["intervals"]) == 10 and data["optimizer"]["method"] == "hooke-jeeves"
    # (the pattern search checks its budget between moves: 5135 evaluations were measured)
    assert data["optimizer"]["evaluations"] <= 2 * 3000
