"""Tests of robopath.plots: the PNG files of a result and the Axes helpers."""

from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "configs" / "example1_bezier.toml"
# Near-optimal intervals of thesis Example 1 (Bezier), so several limits are almost active.
INTERVALS = [1.495, 0.618, 0.618, 0.568, 0.475, 0.439, 0.493, 1.400]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
ALL_FILES = {"joint_positions.png", "joint_velocities.png", "joint_accelerations.png",
             "joint_jerks.png", "joint_torques.png", "tip_acceleration.png", "path.png",
             "arm_top_view.png", "overview.png"}
NEEDS_ROBOT = {"joint_torques.png", "tip_acceleration.png"}


@pytest.fixture(scope="module")
def problem():
    from robopath.config import load_config
    from robopath.planner import build_problem

    return build_problem(load_config(CONFIG))


@pytest.fixture(scope="module")
def data(problem) -> dict:
    from robopath.planner import check

    return check(problem, INTERVALS).to_dict()


@pytest.fixture(scope="module")
def written(data, tmp_path_factory) -> tuple[Path, list[Path]]:
    from robopath.output.plots import plot_result

    out = tmp_path_factory.mktemp("plots")
    return out, plot_result(data, out, robot=None, dpi=50)


@pytest.fixture(scope="module")
def traj(data, problem) -> dict:
    from robopath.output.rebuild import trajectory_from_result

    return trajectory_from_result(data, robot=problem.robot)


def _assert_png_not_blank(path: Path) -> None:
    import matplotlib.image as mpimg

    assert path.read_bytes()[:8] == PNG_SIGNATURE, path
    pixels = mpimg.imread(path)
    assert pixels.ndim == 3 and pixels.shape[0] > 50 and pixels.shape[1] > 50, path
    assert float(np.var(pixels[..., :3])) > 0.0, f"{path.name} is blank"


def test_plot_result_writes_every_figure(written):
    out, paths = written
    assert {p.name for p in paths} == ALL_FILES
    assert len(paths) == len(ALL_FILES)
    for p in paths:
        assert p.parent == out and p.is_file()
        _assert_png_not_blank(p)
    # Written atomically: no temporary files left behind.
    assert sorted(f.name for f in out.iterdir()) == sorted(ALL_FILES)


def test_import_does_not_import_matplotlib():
    code = ("import sys, robopath.output.plots; "
            "sys.exit(1 if 'matplotlib' in sys.modules else 0)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr or "matplotlib was imported by robopath.output.plots"


def test_without_robot_skips_torque_and_tip_plots(data, tmp_path):
    from robopath.output.plots import plot_result

    no_robot = copy.deepcopy(data)
    del no_robot["robot"]
    paths = plot_result(no_robot, tmp_path, dpi=40)
    names = {p.name for p in paths}
    assert not names & NEEDS_ROBOT
    assert {"joint_positions.png", "joint_velocities.png", "joint_accelerations.png",
            "joint_jerks.png", "path.png", "overview.png"} <= names
    assert {f.name for f in tmp_path.iterdir()} == names  # only what was returned was written
    for p in paths:
        _assert_png_not_blank(p)


def test_arm_view_falls_back_to_link_lengths(data, tmp_path):
    """An unloadable URDF: no torques, but the arm is still drawn from the link lengths."""
    from robopath.output.plots import plot_result

    broken = copy.deepcopy(data)
    broken["robot"]["urdf"] = str(tmp_path / "missing.urdf")
    names = {p.name for p in plot_result(broken, tmp_path / "out", dpi=40)}
    assert "arm_top_view.png" in names
    assert not names & NEEDS_ROBOT


def _dashed_lines_at(ax, value: float) -> list:
    out = []
    for line in ax.get_lines():
        y = np.asarray(line.get_ydata(), dtype=float)
        if line.get_linestyle() == "--" and y.size and np.allclose(y, value, rtol=0, atol=1e-9):
            out.append(line)
    return out


def test_acceleration_limit_line_drawn_at_limit(traj):
    from matplotlib.figure import Figure

    from robopath.output.plots import plot_joint_quantity

    fig = Figure(figsize=(10, 6))
    axes = fig.subplots(2, 1, sharex=True)
    returned = plot_joint_quantity(axes, traj, "acceleration")
    assert list(returned) == list(axes)
    # Table 4: joint 2 acceleration limits +-70 deg/s^2, joint 1 +-90 deg/s^2.
    upper = _dashed_lines_at(axes[1], 70.0)
    assert len(upper) == 1 and upper[0].get_label().startswith("upper limit 70")
    assert len(_dashed_lines_at(axes[1], -70.0)) == 1
    assert len(_dashed_lines_at(axes[0], 90.0)) == 1
    assert not _dashed_lines_at(axes[0], 70.0)
    # The near-active limit is inside the visible range; labels carry units.
    bottom, top = axes[1].get_ylim()
    assert bottom < -70.0 and top > 70.0
    assert "deg/s²" in axes[1].get_ylabel() and axes[1].get_xlabel() == "time [s]"


def test_far_limits_are_drawn_but_marked_off_scale(traj):
    from matplotlib.figure import Figure

    from robopath.output.plots import plot_joint_quantity

    fig = Figure()
    axes = fig.subplots(2, 1)
    plot_joint_quantity(axes, traj, "torque")
    (line,) = _dashed_lines_at(axes[0], 20.0)  # +-20 N m, torques below 1 N m
    assert "off scale" in line.get_label()
    assert axes[0].get_ylim()[1] < 20.0


def test_single_axes_draws_every_joint(traj):
    from matplotlib.figure import Figure

    from robopath.output.plots import plot_joint_quantity

    ax = Figure().subplots()
    plot_joint_quantity(ax, traj, "velocity")
    labels = {line.get_label() for line in ax.get_lines()}
    assert {"joint1", "joint2"} <= labels


def test_plot_joint_quantity_errors(traj):
    from matplotlib.figure import Figure

    from robopath.output.plots import plot_joint_quantity

    axes = Figure().subplots(2, 1)
    with pytest.raises(ValueError, match="unknown quantity"):
        plot_joint_quantity(axes, traj, "snap")
    no_torque = {k: v for k, v in traj.items() if k != "torque"}
    with pytest.raises(KeyError, match="torque"):
        plot_joint_quantity(axes, no_torque, "torque")


def test_path_and_arm_helpers(data, problem, traj):
    from matplotlib.figure import Figure

    from robopath.curves import make_curve
    from robopath.output.plots import plot_arm, plot_path

    fig = Figure()
    ax1, ax2 = fig.subplots(1, 2)
    curve = make_curve(data["curve"], data["control_points"])
    assert plot_path(ax1, data["control_points"], data["cartesian_knots"], curve) is ax1
    dense = max(ax1.get_lines(), key=lambda line: len(line.get_xdata()))
    assert len(dense.get_xdata()) >= 100  # the curve is sampled densely
    knot_labels = {t.get_text() for t in ax1.texts}
    assert {str(i + 1) for i in range(len(data["cartesian_knots"]))} <= knot_labels
    assert ax1.get_aspect() == 1.0

    assert plot_arm(ax2, problem.robot, traj["joint_knots"], data["cartesian_knots"]) is ax2
    # Each arm pose ends on its Cartesian knot.
    poses = [line for line in ax2.get_lines() if len(line.get_xdata()) == 3]
    assert len(poses) == len(data["cartesian_knots"])
    tips = np.array([[line.get_xdata()[-1], line.get_ydata()[-1]] for line in poses])
    np.testing.assert_allclose(tips, np.asarray(data["cartesian_knots"]), atol=1e-6)
