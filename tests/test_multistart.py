"""Global search: [optimizer] starts (multi-start) on Example 2's two-basin parabolic path."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import CONFIGS
from robopath.cli import main
from robopath.config import load_config
from robopath.planner import build_problem, plan, start_points
from robopath.reproduce import CASES

LOWER_BASIN = 8.6014   # Example 2's parabolic path has two local minima: 8.6014 and 8.6355 s
SETS = [c.initial for c in CASES if c.example == 2 and c.curve == "parabolic"
        and c.method == "slsqp"]


@pytest.fixture(scope="module")
def problem():
    return build_problem(load_config(CONFIGS / "example2_parabolic_knots.toml"))


def test_single_starts_find_both_basins(problem):
    # Without multi-start SLSQP ends in the upper basin from sets 1 and 5, in the lower one
    # from the others (docs/optimisation.md).
    totals = [plan(problem, method="slsqp", initial=list(s)).total_time for s in SETS]
    upper = [abs(T - 8.6355) < 1e-3 for T in totals]
    lower = [abs(T - LOWER_BASIN) < 1e-3 for T in totals]
    assert all(u != lo for u, lo in zip(upper, lower)), totals      # one basin or the other
    assert any(upper) and any(lower), totals                       # both are found


def test_eight_starts_reach_the_lower_basin_from_every_set(problem):
    for s in SETS:
        res = plan(problem, method="slsqp", initial=list(s), starts=8, seed=0)
        assert res.feasible
        assert res.total_time == pytest.approx(LOWER_BASIN, abs=2e-4), s
        starts = res.optimizer.starts
        assert len(starts) == 8 and min(T for T in starts if T is not None) == \
            pytest.approx(res.total_time, abs=1e-9)
        assert res.to_dict()["optimizer"]["starts"] == starts


def test_start_points_are_deterministic_and_bounded():
    h0 = np.array([1.0, 2.0, 3.0])
    lower = np.array([0.5, 0.1, 0.1])
    a, b = start_points(h0, 5, 7, lower), start_points(h0, 5, 7, lower)
    c = start_points(h0, 5, 8, lower)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[1], c[1])
    np.testing.assert_array_equal(a[0], h0)
    for x in a[1:]:
        assert np.all(x >= lower) and np.all(x <= 3 * h0 + 1e-12) and np.all(x >= h0 / 3 - 1e-12)


def test_starts_from_the_command_line_run_in_parallel(tmp_path, capsys):
    cfg = (CONFIGS / "example2_parabolic_knots.toml").read_text()
    cfg = cfg.replace('urdf = "../urdf/scara.urdf"',
                      f'urdf = "{CONFIGS.parent / "urdf" / "scara.urdf"}"')
    cfg = cfg.replace("[optimizer]", '[optimizer]\nstarts = 8\nseed = 0')
    import re

    cfg = re.sub(r'method = "[^"]*"', 'method = "slsqp"', cfg)
    path = tmp_path / "c.toml"
    path.write_text(cfg)
    out = tmp_path / "r.json"
    assert main(["plan", str(path), "--initial", ",".join(map(str, SETS[4])), "--json",
                 str(out), "--quiet"]) == 0
    data = json.loads(out.read_text())
    assert data["total_time"] == pytest.approx(LOWER_BASIN, abs=2e-4)
    assert len(data["optimizer"]["starts"]) == 8


def test_main_leaves_parallel_starts_as_it_was(tmp_path):
    """robopath.cli.main turns parallel multi-starts on for its own run only: a later plan()
    from Python (whose main module may lack the __main__ guard) runs its starts in turn."""
    from robopath import planner
    from robopath.cli import main

    assert planner.PARALLEL_STARTS is False
    assert main(["plan", str(tmp_path / "missing.toml"), "--quiet"]) == 2
    assert planner.PARALLEL_STARTS is False
    assert main(["sweep", str(tmp_path / "missing.toml"), "--jobs", "-1"]) == 2
    assert planner.PARALLEL_STARTS is False
