"""A result JSON of schema 2, written by robopath before the families declared themselves
(commit ac6ef45, ``plan configs/example1_bezier.toml --optimizer slsqp``), still loads, plots,
checks and animates. Its robot's absolute URDF path is another machine's; ``urdf_relative``
finds the repository's copy."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import CONFIGS, run
from robopath.output.plots import plot_result
from robopath.output.rebuild import load_result, trajectory_from_result

OLD = Path(__file__).parent / "data" / "schema2_example1_bezier.json"


def test_it_loads_and_rebuilds_the_same_trajectory():
    data = load_result(OLD)
    assert data["schema"] == 2 and data["total_time"] == pytest.approx(5.854898, abs=1e-6)
    traj = trajectory_from_result(data)
    assert traj["robot"] is not None                            # found through urdf_relative
    # The rebuilt spline meets the knots and the JSON's own extremes.
    c = data["constraints"]
    for name in ("position", "velocity", "acceleration", "jerk", "torque"):
        values = np.asarray(traj[name])
        np.testing.assert_allclose(values.max(axis=0), c[name]["max"], rtol=2e-3, atol=2e-3)
        np.testing.assert_allclose(values.min(axis=0), c[name]["min"], rtol=2e-3, atol=2e-3)
    assert "power" not in traj                                  # not limited then, not evaluated


def test_it_plots(tmp_path):
    written = {p.name for p in plot_result(load_result(OLD), tmp_path)}
    assert {"joint_positions.png", "joint_torques.png", "tip_acceleration.png", "path.png",
            "arm_top_view.png", "overview.png"} <= written
    assert "joint_power.png" not in written


def test_check_on_its_intervals_holds(capsys):
    data = json.loads(OLD.read_text())
    intervals = ",".join(repr(h) for h in data["intervals"])
    code, out, err = run(capsys, "check", CONFIGS / "example1_bezier.toml",
                         "--intervals", intervals)
    assert code == 0, err


def test_plot_and_animate_commands(tmp_path, capsys):
    assert run(capsys, "plot", OLD, "--out", tmp_path / "figs")[0] == 0
    code, out, err = run(capsys, "animate", OLD, "--html", tmp_path / "a.html")
    assert code == 0, err
    assert (tmp_path / "a.html").stat().st_size > 10_000
