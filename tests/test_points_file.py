"""Joint paths from files: ``path.points_file`` (#23 item 3).

The references: the same knots given inline as ``path.points`` (the plan must be the same to
the last digit), the knots converted here by hand (degrees to radians; SI files read as
radians), and for bad files one exit-2 message naming the file, the row (from 1) and its line.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import URDF, one_message, run
from robopath.config import config_from_dict, load_config
from robopath.planner import build_problem, plan

#: Example 1's joint path at 9 knots [deg] (any knots work; these are a SCARA's reachable ones).
KNOTS = np.array([[10.0, 100.0], [14.0, 92.0], [20.0, 85.0], [27.0, 80.0], [35.0, 76.0],
                  [43.0, 74.0], [50.0, 74.0], [56.0, 77.0], [60.0, 82.0]])
LIMITS = """
[limits]
velocity = [[-200, 200], [-200, 200]]
acceleration = [[-400, 400], [-400, 400]]
jerk = [[-3000, 3000], [-3000, 3000]]
"""


def write_config(tmp_path, path_lines: str, extra: str = "", name: str = "c.toml"):
    text = (f"{extra}[robot]\nurdf = \"{URDF}\"\njoints = [\"joint1\", \"joint2\"]\n"
            f"[path]\ncurve = \"joints\"\n{path_lines}\n{LIMITS}")
    cfg = tmp_path / name
    cfg.write_text(text)
    return cfg


def write_csv(path, knots, header="joint1,joint2"):
    path.write_text(header + "\n" + "\n".join(",".join(repr(float(v)) for v in r)
                                              for r in knots) + "\n")
    return path


def test_csv_and_npy_plan_as_the_same_points_inline(tmp_path):
    write_csv(tmp_path / "path.csv", KNOTS)
    np.save(tmp_path / "path.npy", KNOTS)
    inline = write_config(tmp_path, "points = " + str(KNOTS.tolist()), name="inline.toml")
    from_csv = write_config(tmp_path, "points_file = \"path.csv\"", name="csv.toml")
    from_npy = write_config(tmp_path, "points_file = \"path.npy\"", name="npy.toml")
    ref = plan(build_problem(load_config(inline)), method="slsqp")
    assert ref.feasible
    for cfg, name in ((from_csv, "path.csv"), (from_npy, "path.npy")):
        config = load_config(cfg)
        assert config.path.points == KNOTS.tolist()
        assert config.path.points_file == str((tmp_path / name).resolve())
        problem = build_problem(config)
        np.testing.assert_allclose(problem.joint_knots, np.radians(KNOTS), rtol=0, atol=1e-15)
        result = plan(problem, method="slsqp")
        assert result.total_time == ref.total_time
        np.testing.assert_array_equal(result.intervals, ref.intervals)


def test_si_file_is_read_in_radians(tmp_path):
    write_csv(tmp_path / "rad.csv", np.radians(KNOTS))
    cfg = write_config(tmp_path, "points_file = \"rad.csv\"", extra="unit_system = \"si\"\n")
    text = cfg.read_text().replace(LIMITS, LIMITS.replace("200", repr(math.radians(200)))
                                   .replace("400", repr(math.radians(400)))
                                   .replace("3000", repr(math.radians(3000))))
    cfg.write_text(text)
    problem = build_problem(load_config(cfg))
    np.testing.assert_allclose(problem.joint_knots, np.radians(KNOTS), atol=1e-15)


def test_a_planners_thousand_waypoints_are_retimed(tmp_path):
    t = np.linspace(0.0, 1.0, 1000)
    knots = np.column_stack([10 + 50 * t, 100 - 26 * np.sin(np.pi * t)])
    write_csv(tmp_path / "long.csv", knots)
    cfg = write_config(tmp_path, "points_file = \"long.csv\"")
    problem = build_problem(load_config(cfg))
    assert problem.n_intervals == 999
    result = plan(problem, method="ipopt")
    assert result.feasible
    assert "inequality rows were far from their bounds and checked at the result only" in \
        result.optimizer.message
    # Independent: the spline's jerk from its knot accelerations, (W_i+1 - W_i) / h_i, is at
    # the limit that binds (3000 deg/s^3) and never beyond it.
    W = result.spline.acc
    jerk = np.abs(np.diff(W, axis=0) / np.asarray(result.intervals)[:, None])
    assert jerk.max() == pytest.approx(np.radians(3000), rel=1e-3)
    assert jerk.max() <= np.radians(3000) * (1 + 1e-9)


@pytest.mark.parametrize("setup, needle", [
    (lambda d: write_csv(d / "p.csv", KNOTS, "joint2,joint1"),
     "the header must be exactly the planned joints' names, in order: joint1,joint2 (the "
     "columns are in another order)"),
    (lambda d: write_csv(d / "p.csv", KNOTS, "joint1,elbow"),
     "not planned: elbow; missing: joint2"),
    (lambda d: write_csv(d / "p.csv", KNOTS[:, :1], "joint1"), "missing: joint2"),
])
def test_header_must_name_the_planned_joints(tmp_path, capsys, setup, needle):
    setup(tmp_path)
    cfg = write_config(tmp_path, "points_file = \"p.csv\"")
    code, _, err = run(capsys, "plan", cfg)
    assert code == 2
    line = one_message(err)
    assert "path.points_file: p.csv: " in line and needle in line


def test_npy_columns_must_match_the_planned_joints(tmp_path, capsys):
    np.save(tmp_path / "p.npy", np.column_stack([KNOTS, KNOTS[:, :1]]))
    cfg = write_config(tmp_path, "points_file = \"p.npy\"")
    code, _, err = run(capsys, "plan", cfg)
    assert code == 2
    assert "path.points_file: 3 column(s) per knot, but 2 joints are planned" in one_message(err)


def bad_csv_row(d):
    (d / "p.csv").write_text("joint1,joint2\n1,2\n3,4\n5,abc\n7,8\n")


def blank_then_bad(d):
    (d / "p.csv").write_text("joint1,joint2\n\n1,2\n3\n")


@pytest.mark.parametrize("setup, path_lines, needle", [
    (bad_csv_row, "points_file = \"p.csv\"",
     "p.csv row 3 (line 4), joint 'joint2': 'abc' is not a finite number"),
    (lambda d: (d / "p.csv").write_text("joint1,joint2\n1,nan\n"), "points_file = \"p.csv\"",
     "p.csv row 1 (line 2), joint 'joint2': 'nan' is not a finite number"),
    (blank_then_bad, "points_file = \"p.csv\"",
     "p.csv row 2 (line 4): 1 values, but the header names 2 joints"),
    (lambda d: (d / "p.csv").write_text("1,2\n3,4\n"), "points_file = \"p.csv\"",
     "expected a header of the planned joints' names before the waypoints"),
    (lambda d: (d / "p.csv").write_text(""), "points_file = \"p.csv\"", "p.csv: empty"),
    (lambda d: (d / "p.csv").write_text("joint1,joint1\n1,2\n"), "points_file = \"p.csv\"",
     "header names joint 'joint1' twice"),
    (lambda d: (d / "p.csv").write_text("joint1,joint2\n"), "points_file = \"p.csv\"",
     "p.csv: no waypoints"),
    (lambda d: write_csv(d / "p.csv", np.zeros((10001, 2))), "points_file = \"p.csv\"",
     "more than 10000 waypoints (row 10001, line 10002)"),
    (lambda d: np.save(d / "p.npy", np.zeros((10001, 2))), "points_file = \"p.npy\"",
     "p.npy: 10001 waypoints (at most 10000)"),
    (lambda d: np.save(d / "p.npy", np.zeros(5)), "points_file = \"p.npy\"",
     "p.npy: an array of shape (5,)"),
    (lambda d: np.save(d / "p.npy", np.array([[1.0, np.inf]])), "points_file = \"p.npy\"",
     "p.npy row 1, column 2: inf is not a finite number"),
    (lambda d: np.save(d / "p.npy", np.array([["a", "b"]])), "points_file = \"p.npy\"",
     "an array of <U1 values; expected numbers"),
    (lambda d: (d / "p.npy").write_text("not an array"), "points_file = \"p.npy\"",
     "p.npy: not a numeric NPY array"),
    (lambda d: (d / "p.npy").write_bytes(b""), "points_file = \"p.npy\"",
     "p.npy: not a numeric NPY array"),
    (lambda d: (d / "p.csv").write_text("joint1,joint2\n1_0,2\n"), "points_file = \"p.csv\"",
     "p.csv row 1 (line 2), joint 'joint1': '1_0' is not a finite number"),
    (lambda d: (d / "p.csv").write_text('joint1,joint2\n"1\n",2\n3,x\n'),
     "points_file = \"p.csv\"", "p.csv row 2 (line 4), joint 'joint2': 'x'"),   # a cell of 2 lines
    (lambda d: (d / "p.txt").write_text("x"), "points_file = \"p.txt\"",
     "p.txt: expected a .csv or .npy file"),
    (lambda d: None, "points_file = \"missing.csv\"", "missing.csv is not a file"),
    (lambda d: write_csv(d / "p.csv", KNOTS), "points_file = \"p.csv\"\npoints = [[0, 0]]",
     "give path.points or path.points_file, not both"),
])
def test_bad_files_are_one_message(tmp_path, capsys, setup, path_lines, needle):
    setup(tmp_path)
    cfg = write_config(tmp_path, path_lines)
    code, _, err = run(capsys, "plan", cfg)
    assert code == 2
    line = one_message(err)
    assert f"{cfg}: path.points_file: " in line and needle in line, line


def test_points_file_needs_a_joint_path(tmp_path):
    write_csv(tmp_path / "p.csv", KNOTS)
    with pytest.raises(Exception) as info:
        config_from_dict({"robot": {"urdf": str(URDF)},
                          "path": {"curve": "bezier", "points_file": str(tmp_path / "p.csv")}})
    assert "path.points_file: reads joint waypoints: only with curve = \"joints\" (this " \
           "path's curve is 'bezier')" in str(info.value)
    assert info.value.field == "path.points_file"


def test_sweeps_resolve_the_file_and_see_its_contents(tmp_path):
    """A sweep's cases name the points file by its absolute path, and a file edited in place
    makes new cases (its contents are in the case id)."""
    from robopath.sweep import _absolute, case_id

    csv = write_csv(tmp_path / "p.csv", KNOTS)
    data = {"robot": {"urdf": str(URDF)}, "path": {"curve": "joints", "points_file": "p.csv"}}
    _absolute(data, tmp_path)
    assert data["path"]["points_file"] == str(csv.resolve())
    before = case_id(data)
    write_csv(csv, KNOTS * 1.01)
    assert case_id(data) != before
    write_csv(csv, KNOTS)
    assert case_id(data) == before
