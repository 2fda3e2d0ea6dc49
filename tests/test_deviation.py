"""Path fidelity: the tip's deviation from the designed curve, against a brute-force check."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import CONFIGS
from robopath.cli import main
from robopath.config import load_config
from robopath.planner import build_problem, check, plan


def brute_force(problem, spline, per_span=400, curve_points=200001):
    """Distances of densely sampled tip positions to a very dense polyline of the curve."""
    from scipy.spatial import cKDTree

    s0, s1 = problem.curve.path_interval
    dense = np.asarray(problem.curve(np.linspace(s0, s1, curve_points)))
    t = spline.sample_times(per_span)
    tip = problem.robot.forward_kinematics(spline(t))
    d, _ = cKDTree(dense).query(tip)
    return t, d


@pytest.mark.parametrize("name", ["example1_bezier.toml", "example2_bspline.toml"])
def test_deviation_equals_a_dense_check(name):
    problem = build_problem(load_config(CONFIGS / name))
    result = plan(problem, method="slsqp")
    dev = result.path_deviation
    t, d = brute_force(problem, result.spline)
    # The reported maximum is on the 64-per-span grid with exact nearest points: within a few
    # micrometres of the dense maximum, never above it by more than the polyline's resolution.
    assert dev.max == pytest.approx(d.max(), abs=5e-6)
    assert dev.time == pytest.approx(t[np.argmax(d)], abs=2 * float(np.max(result.spline.h)) / 64)
    # RMS over time: the dense samples are uniform per span; weight them by the span length.
    span = np.clip(np.searchsorted(result.spline.times, t, side="right") - 1, 0,
                   len(result.spline.h) - 1)
    w = result.spline.h[span]
    assert dev.rms == pytest.approx(np.sqrt(np.sum(w * d * d) / np.sum(w)), rel=2e-2)
    assert 0 < dev.rms < dev.max
    assert 0 <= dev.span < len(result.intervals)


def test_example1_deviation_is_the_measured_13_mm_and_shrinks_with_knots():
    cfg = load_config(CONFIGS / "example1_bezier.toml")
    r9 = plan(build_problem(cfg), method="slsqp")
    assert r9.path_deviation.max == pytest.approx(0.0132, abs=2e-4)   # issue 10's table
    cfg.path.samples = 17
    r17 = plan(build_problem(cfg), method="slsqp")
    assert r17.path_deviation.max < 0.5 * r9.path_deviation.max


def test_deviation_in_the_json_and_the_table(tmp_path, capsys):
    out = tmp_path / "r.json"
    # 1 s intervals break the jerk limit (exit 3); the deviation is reported all the same.
    assert main(["check", str(CONFIGS / "example1_bezier.toml"), "--intervals", "1.0",
                 "--json", str(out)]) == 3
    text = capsys.readouterr().out
    data = json.loads(out.read_text())
    dev = data["path_deviation"]
    assert set(dev) == {"max", "rms", "time", "span"} and dev["max"] > 0
    assert f"{1e3 * dev['max']:.4f}" in text and "path deviation [mm]" in text


def test_joint_paths_have_no_deviation():
    from robopath.config import config_from_dict
    from conftest import URDF

    data = {"robot": {"urdf": str(URDF), "joints": ["joint1", "joint2"]},
            "path": {"curve": "joints", "points": [[0, 10], [30, 40], [60, 20]]},
            "limits": {"velocity": [[-50, 50], [-50, 50]]}}
    res = check(build_problem(config_from_dict(data)), 1.0)
    assert res.path_deviation is None and res.to_dict()["path_deviation"] is None


def test_long_paths_refine_the_spans_near_the_maximum():
    """300 knots: 16 samples per span, then 64 in the spans near the largest: the same maximum
    as 64 everywhere and as the brute-force check; the RMS within 1e-4 relative."""
    import robopath.deviation as deviation

    cfg = load_config(CONFIGS / "example1_bezier.toml")
    cfg.path.samples = 300
    problem = build_problem(cfg)
    h = problem.intervals(0.02) * np.random.default_rng(3).uniform(0.5, 2.0, 299)
    spline = check(problem, h).spline
    assert 299 * deviation.SAMPLES_PER_SPAN > deviation.DENSE_UP_TO       # the two passes
    two_pass = deviation.path_deviation(problem, spline, problem.nearest())
    dense_limit = deviation.DENSE_UP_TO
    try:
        deviation.DENSE_UP_TO = 10 ** 9
        dense = deviation.path_deviation(problem, spline, problem.nearest())
    finally:
        deviation.DENSE_UP_TO = dense_limit
    assert two_pass.max == dense.max and two_pass.span == dense.span
    assert two_pass.time == dense.time
    assert two_pass.rms == pytest.approx(dense.rms, rel=1e-4)
    _, d = brute_force(problem, spline, per_span=200, curve_points=400001)
    assert two_pass.max == pytest.approx(d.max(), abs=2e-7)


def test_brute_force_nearest_points_are_the_kd_trees():
    """Small batches find their nearest polyline point by brute force, large ones by the KD
    tree: the same indices (and distances) on scattered points around the curve."""
    from robopath import deviation
    from robopath.deviation import CurveNearest

    problem = build_problem(load_config(CONFIGS / "example1_bspline.toml"))
    finder = CurveNearest(problem.curve)
    rng = np.random.default_rng(7)
    on_curve = finder.points[rng.integers(0, len(finder.points), 3000)]
    p = on_curve + rng.normal(scale=0.05, size=on_curve.shape)
    brute = np.concatenate([finder.nearest_index(p[a:a + 1000]) for a in range(0, 3000, 1000)])
    tree = finder.nearest_index(p)               # 3000 > BRUTE_FORCE_QUERIES: the tree
    assert len(p) > deviation.BRUTE_FORCE_QUERIES >= 1000
    assert finder._tree is not None
    # The same point, or a tie to 1e-12 m.
    d_brute = np.linalg.norm(finder.points[brute] - p, axis=1)
    d_tree = np.linalg.norm(finder.points[tree] - p, axis=1)
    np.testing.assert_allclose(d_brute, d_tree, rtol=0, atol=1e-12)
    assert np.mean(brute == tree) > 0.999


def test_a_short_check_does_not_load_scipy_spatial():
    """Example 1 (9 knots) is checked and its deviation reported without the KD tree (whose
    import, 0.3 s, a short ``robopath check`` does not pay; SLSQP's scipy.optimize loads it)."""
    code = ("import sys; from robopath import api; r = api.check('"
            + str(CONFIGS / "example1_bezier.toml") + "', [1.0] * 8); "
            "print(r.path_deviation.max > 0, 'scipy.spatial' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    assert out.stdout.strip().splitlines()[-1] == "True False"
