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
    from matplotlib.collections import LineCollection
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
    # Each arm pose (a segment of the poses' collection, base - elbow - tip) ends on its
    # Cartesian knot.
    (poses,) = [c for c in ax2.collections if isinstance(c, LineCollection)]
    segments = poses.get_segments()
    assert len(segments) == len(data["cartesian_knots"])
    assert all(len(seg) == 3 for seg in segments)
    tips = np.array([seg[-1] for seg in segments])
    np.testing.assert_allclose(tips, np.asarray(data["cartesian_knots"]), atol=1e-6)


# --------------------------------------------------------------- fast figures, long paths
LONG = 300  # knots of the long path


@pytest.fixture(scope="module")
def long_result():
    """Example 1's curve with 300 knots at uniform intervals (``check``: a valid result)."""
    from robopath.config import load_config
    from robopath.planner import build_problem, check

    cfg = load_config(CONFIG)
    cfg.path.samples = LONG
    problem = build_problem(cfg)
    return check(problem, np.full(LONG - 1, 7.0 / (LONG - 1))).to_dict(), problem


@pytest.fixture
def captured(monkeypatch):
    """plot_result in this process only, each figure kept (by file name) with the number of
    times it was drawn while saved."""
    from matplotlib.figure import Figure

    from robopath.output import canvas, plots

    monkeypatch.setattr(canvas, "PROCESSES", 1)
    figures: dict[str, tuple[Figure, int]] = {}
    draws = [0]
    draw = Figure.draw

    def counted(self, renderer):
        draws[0] += 1
        return draw(self, renderer)

    def save(fig, path, dpi):
        before = draws[0]
        written = canvas.save_png(fig, path, dpi)
        figures[written.name] = (fig, draws[0] - before)
        return written

    monkeypatch.setattr(Figure, "draw", counted)
    monkeypatch.setattr(plots, "save_png", save)
    return figures


def _knot_numbers(ax) -> list[int]:
    """The knot numbers written on an Axes (texts that are whole numbers)."""
    return sorted(int(t.get_text()) for t in ax.texts if t.get_text().isdigit())


def test_every_figure_is_drawn_once(data, problem, tmp_path, captured):
    from robopath.output.plots import plot_result

    paths = plot_result(data, tmp_path, robot=problem.robot, dpi=40)
    assert {p.name for p in paths} == ALL_FILES
    assert {name: n for name, (_, n) in captured.items()} == {name: 1 for name in ALL_FILES}
    for fig, _ in captured.values():
        assert fig.get_layout_engine() is None  # no layout engine to run at drawing time


def test_long_path_figures_collect_their_knots(long_result, tmp_path, captured):
    """300 knots: the knot lines are one collection per Axes, at most 30 knots are numbered
    (the first and the last among them), the arm's poses are one collection."""
    from matplotlib.collections import LineCollection

    from robopath.output.canvas import MAX_KNOT_LABELS
    from robopath.output.plots import plot_result

    data, problem = long_result
    paths = plot_result(data, tmp_path, robot=problem.robot, dpi=40,
                        figures={"velocity", "path", "arm", "overview"})
    assert sorted(p.name for p in paths) == ["arm_top_view.png", "joint_velocities.png",
                                             "overview.png", "path.png"]
    assert {name: n for name, (_, n) in captured.items()} == {p.name: 1 for p in paths}
    times = np.asarray(data["intervals"], dtype=float).cumsum()
    fig, _ = captured["joint_velocities.png"]
    top, bottom = fig.axes
    for ax in (top, bottom):
        lines = [c for c in ax.collections if c.get_label().endswith("knot times")]
        assert len(lines) == 1
        x = lines[0].get_paths()[0].vertices[:, 0]
        np.testing.assert_allclose(np.unique(x[np.isfinite(x)])[1:], times, rtol=1e-9)
        # A few dozen artists per Axes, not several per knot.
        assert len(ax.get_children()) < 60, len(ax.get_children())
    numbers = _knot_numbers(top)
    assert 10 <= len(numbers) <= MAX_KNOT_LABELS and numbers[0] == 1 and numbers[-1] == LONG
    assert len(set(np.diff(numbers[1:-1]))) == 1  # evenly spaced
    assert not _knot_numbers(bottom)

    (path_ax,) = captured["path.png"][0].axes
    numbers = _knot_numbers(path_ax)
    assert len(numbers) <= MAX_KNOT_LABELS and numbers[0] == 1 and numbers[-1] == LONG
    (arm_ax,) = captured["arm_top_view.png"][0].axes
    (poses,) = [c for c in arm_ax.collections if isinstance(c, LineCollection)
                and "arm" in c.get_label()]
    tips = np.array([seg[-1] for seg in poses.get_segments()])
    np.testing.assert_allclose(tips, np.asarray(data["cartesian_knots"])[:, :2], atol=1e-6)
    assert len(arm_ax.get_children()) < 60
    numbers = _knot_numbers(arm_ax)
    assert len(numbers) <= MAX_KNOT_LABELS and numbers[0] == 1 and numbers[-1] == LONG
    for ax in captured["overview.png"][0].axes:
        assert len(ax.get_children()) < 60


def test_knot_label_indices():
    from robopath.output.canvas import knot_label_indices

    np.testing.assert_array_equal(knot_label_indices(9), np.arange(9))
    np.testing.assert_array_equal(knot_label_indices(30), np.arange(30))
    for n in (31, 100, 257, 1025, 10_001):
        idx = knot_label_indices(n)
        assert len(idx) <= 30 and idx[0] == 0 and idx[-1] == n - 1
        numbers = idx + 1
        steps = set(np.diff(numbers[1:-1]))
        assert len(steps) == 1 and numbers[1] % steps.pop() == 0  # multiples of one step
    np.testing.assert_array_equal(knot_label_indices(1025)[:3] + 1, [1, 50, 100])


def test_figures_keyword_writes_only_those(data, problem, tmp_path):
    from robopath.exceptions import InputError
    from robopath.output.plots import plot_files, plot_result

    paths = plot_result(data, tmp_path / "one", robot=problem.robot, dpi=40,
                        figures={"overview"})
    assert paths == [tmp_path / "one" / "overview.png"]
    assert [f.name for f in (tmp_path / "one").iterdir()] == ["overview.png"]
    _assert_png_not_blank(paths[0])

    two = plot_result(data, tmp_path / "two", robot=problem.robot, dpi=40,
                      figures=["path", "velocity"])
    assert [p.name for p in two] == ["joint_velocities.png", "path.png"]  # plot_files' order
    assert sorted(f.name for f in (tmp_path / "two").iterdir()) == ["joint_velocities.png",
                                                                    "path.png"]

    with pytest.raises(InputError) as err:
        plot_result(data, tmp_path / "bad", figures={"overview", "snap"})
    assert "'snap'" in str(err.value) and err.value.value == "snap"
    assert all(name in str(err.value) for name in plot_files())
    assert not (tmp_path / "bad").exists()


def test_two_processes_draw_the_same_files(data, problem, tmp_path, monkeypatch):
    """The figures drawn in two processes are the bytes drawn in one."""
    from robopath.output import canvas
    from robopath.output.plots import plot_result

    if not canvas.can_fork():
        pytest.skip("no second process here (not Linux, other threads, or one CPU)")
    two = plot_result(data, tmp_path / "two", robot=problem.robot, dpi=40)
    monkeypatch.setattr(canvas, "PROCESSES", 1)
    one = plot_result(data, tmp_path / "one", robot=problem.robot, dpi=40)
    assert [p.name for p in two] == [p.name for p in one] and len(one) == len(ALL_FILES)
    for a, b in zip(one, two):
        assert a.read_bytes() == b.read_bytes(), a.name


_FORK_SCRIPT = """
import os, sys
from pathlib import Path

import pytest

from robopath.exceptions import InputError
from robopath.output import canvas

tmp_path = Path(sys.argv[1])
assert canvas.can_fork(), "a one-thread process on this machine may fork"


def job(name):
    def run():
        path = tmp_path / f"{name}.txt"
        path.write_text(str(os.getpid()))
        return path
    return run


paths = canvas.draw_files([(1.0, job("a")), (1.0, job("b")), (3.0, job("c"))])
assert [p.name for p in paths] == ["a.txt", "b.txt", "c.txt"]
pids = {p.name: int(p.read_text()) for p in paths}
assert pids["c.txt"] == os.getpid()  # the last run here, the first in the copy
assert pids["a.txt"] == pids["b.txt"] != os.getpid()


def failing():
    raise InputError("no such figure", "snap")


with pytest.raises(InputError, match="no such figure") as err:
    canvas.draw_files([(1.0, failing), (1.0, job("d")), (3.0, job("e"))])
assert err.value.value == "snap"
print("forked-ok")
"""


def test_draw_files_runs_a_share_in_another_process(tmp_path):
    """In a process of one thread (a subprocess: a test worker of pytest-xdist has others,
    where robopath never forks), two of three jobs run in a forked copy; a job's error in the
    copy is raised here."""
    import os
    import subprocess
    import sys

    if not sys.platform.startswith("linux") or len(os.sched_getaffinity(0)) < 2:
        pytest.skip("no second process here (not Linux, or one CPU)")
    script = tmp_path / "fork_check.py"
    script.write_text(_FORK_SCRIPT, encoding="utf-8")
    env = {k: v for k, v in os.environ.items() if k != "ROBOPATH_FIGURE_PROCESSES"}
    done = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True,
                          text=True, timeout=120, env=env)
    assert done.returncode == 0 and "forked-ok" in done.stdout, done.stderr[-3000:]
