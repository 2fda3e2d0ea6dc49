"""The fixed-rate export: ``robopath.sampling.sample`` and ``robopath plan --dt``.

Every value is checked against the spline evaluated independently: SciPy's clamped cubic
spline through the result's knots at the knot times (the thesis's eq. 3.26 spline is the
clamped cubic spline with zero end velocities), and ``JointSpline.fit`` from the result's
knots and intervals evaluated through ``__call__`` (not the ``state`` path the export uses).
"""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from robopath.config import config_from_dict, load_config
from robopath.exceptions import ConfigError
from robopath.planner import build_problem, check
from robopath.sampling import MAX_ROWS, SampledTrajectory, sample, sample_times
from robopath.spline import JointSpline

from conftest import CONFIGS, URDF, one_message, run

BEZIER = CONFIGS / "example1_bezier.toml"
# Near-optimal intervals of Example 1 (Bezier): T = 6.106 s, not a multiple of 0.004 s.
INTERVALS = [1.495, 0.618, 0.618, 0.568, 0.475, 0.439, 0.493, 1.400]


@pytest.fixture(scope="module")
def problem():
    return build_problem(load_config(BEZIER))


@pytest.fixture(scope="module")
def result(problem):
    return check(problem, INTERVALS)


def scipy_state(knots: np.ndarray, h: np.ndarray, t: np.ndarray):
    """Position, velocity, acceleration of the clamped cubic spline, by SciPy."""
    times = np.concatenate([[0.0], np.cumsum(h)])
    cs = CubicSpline(times, knots, axis=0, bc_type="clamped")
    return cs(t), cs(t, 1), cs(t, 2)


def test_values_equal_the_spline_evaluated_independently(result):
    dt = 0.004
    s = sample(result, dt)
    T = float(np.sum(INTERVALS))
    n = math.floor(T / dt) + 1            # 0, dt, ..., floor(T/dt) dt, then T
    assert len(s) == n + 1 == len(s.t)
    np.testing.assert_allclose(s.t[:-1], np.arange(n) * dt, rtol=0, atol=1e-12)
    assert s.t[-1] == T and s.total_time == T
    assert s.t[-2] < T
    # SciPy's clamped spline through the knots.
    q, v, a = scipy_state(result.joint_knots, np.asarray(INTERVALS), s.t)
    np.testing.assert_allclose(s.q, q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.v, v, rtol=0, atol=1e-11)
    np.testing.assert_allclose(s.a, a, rtol=0, atol=1e-10)
    # JointSpline.fit from the result's knots and intervals, through __call__.
    sp = JointSpline.fit(result.joint_knots, result.intervals)
    for k, arr in enumerate((s.q, s.v, s.a)):
        np.testing.assert_allclose(arr, sp(s.t, k), rtol=0, atol=1e-12)
    # At rest at both ends (zero end velocities of the clamped spline).
    np.testing.assert_allclose(s.v[[0, -1]], 0.0, atol=1e-12)
    np.testing.assert_allclose(s.q[-1], result.joint_knots[-1], atol=1e-12)


def test_a_multiple_of_dt_ends_on_T_without_a_duplicate_row(problem):
    res = check(problem, [0.75] * 8)       # T = 6 s exactly
    s = sample(res, 0.004)                 # 6 / 0.004 = 1500 steps
    assert len(s) == 1501
    assert s.t[-1] == 6.0 and np.all(np.diff(s.t) > 0.004 * (1 - 1e-9))
    s = sample(res, 0.5)
    np.testing.assert_array_equal(s.t, np.arange(13) * 0.5)
    s = sample(res, 7.0)                   # dt > T: the two ends only
    np.testing.assert_array_equal(s.t, [0.0, 6.0])


def test_csv_and_npz_columns_user_units_and_trajectory_csv_names(result):
    s = sample(result, 0.01)
    text = s.to_csv()
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    names = result.joint_names
    assert header == ["time_s"] + [f"{j}_position_deg" for j in names] + \
        [f"{j}_velocity_deg_s" for j in names] + [f"{j}_acceleration_deg_s2" for j in names]
    # The same names as the full trajectory.csv's columns for these quantities.
    full = result.to_csv().splitlines()[0].split(",")
    assert set(header) <= set(full)
    assert body.shape == (len(s), 1 + 3 * len(names))
    np.testing.assert_allclose(body[:, 0], s.t, rtol=1e-12, atol=1e-12)
    q, v, a = scipy_state(result.joint_knots, np.asarray(INTERVALS), s.t)
    expect = np.column_stack([np.degrees(q), np.degrees(v), np.degrees(a)])
    np.testing.assert_allclose(body[:, 1:], expect, rtol=1e-11, atol=1e-9)
    # NPZ: one float64 array per CSV column, the same names, exact values, no pickle.
    data = np.load(io.BytesIO(s.to_npz_bytes()), allow_pickle=False)
    assert list(data.files) == header
    np.testing.assert_array_equal(data["time_s"], s.t)
    for k, name in enumerate(header[1:], start=1):
        assert data[name].dtype == np.float64
        np.testing.assert_allclose(data[name], expect[:, k - 1], rtol=1e-14, atol=1e-12)


def test_save_npz_writes_exactly_the_path(result, tmp_path):
    s = sample(result, 0.1)
    path = s.save_npz(tmp_path / "table")  # no ".npz" appended
    assert path == tmp_path / "table" and path.exists()
    np.testing.assert_array_equal(np.load(path)["time_s"], s.t)


def test_prismatic_joint_columns_in_metres():
    cfg = {"robot": {"urdf": str(URDF)},
           "path": {"curve": "joints", "points": [[0, 0, 0, 0], [30, 20, 0.05, 10],
                                                  [60, 10, 0.1, 0]]},
           "limits": {"velocity": [[-100, 100], [-100, 100], [-0.2, 0.2], [-100, 100]]}}
    res = check(build_problem(config_from_dict(cfg)), [1.0, 1.5])
    s = sample(res, 0.25)
    cols = s.columns()
    assert list(cols)[1:5] == ["joint1_position_deg", "joint2_position_deg",
                               "joint3_position_m", "joint4_position_deg"]
    assert "joint3_velocity_m_s" in cols and "joint3_acceleration_m_s2" in cols
    knots = np.array([[0, 0, 0, 0], [30, 20, 0.05, 10], [60, 10, 0.1, 0]], dtype=float)
    knots_si = knots.copy()
    knots_si[:, [0, 1, 3]] = np.radians(knots_si[:, [0, 1, 3]])
    q, v, _ = scipy_state(knots_si, np.array([1.0, 1.5]), s.t)
    np.testing.assert_allclose(cols["joint3_position_m"], q[:, 2], atol=1e-12)
    np.testing.assert_allclose(cols["joint3_velocity_m_s"], v[:, 2], atol=1e-12)
    np.testing.assert_allclose(cols["joint1_position_deg"], np.degrees(q[:, 0]), atol=1e-10)
    np.testing.assert_array_equal(s.t, [0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25,
                                        2.5])


def test_rest_boundary_samples_the_spline_with_its_virtual_knots(problem):
    cfg = load_config(BEZIER).with_overrides(boundary="rest")
    pb = build_problem(cfg)
    h = [0.3] + INTERVALS + [0.3]
    res = check(pb, h)
    s = sample(res, 0.02)
    sp = JointSpline.fit(res.joint_knots, res.intervals)  # the knots include the virtual two
    np.testing.assert_allclose(s.a, sp(s.t, 2), atol=1e-12)
    np.testing.assert_allclose(s.a[[0, -1]], 0.0, atol=1e-9)  # at rest: zero accelerations
    assert s.t[-1] == pytest.approx(sum(h), abs=1e-15)


@pytest.mark.parametrize("dt", [0.0, -0.004, float("nan"), float("inf"), "x", None])
def test_bad_dt_is_refused_naming_it(result, dt):
    with pytest.raises(ConfigError) as info:
        sample(result, dt)
    assert info.value.field == "dt" and info.value.message.startswith("dt: ")


def test_the_row_limit():
    # 1e6 rows exactly are allowed, one more is not.
    t = sample_times(999_999 * 0.5, 0.5)
    assert len(t) == MAX_ROWS == 1_000_000 and t[-1] == 999_999 * 0.5
    with pytest.raises(ConfigError, match=r"--dt: .*at most 1000000"):
        sample_times(1_000_000 * 0.5, 0.5, field="--dt")      # 1000001 rows
    with pytest.raises(ConfigError, match="at most 1000000"):
        sample_times(6.0, 1e-300)                             # no huge array is attempted
    assert len(sample_times(10.0, 1.0, max_rows=11)) == 11
    with pytest.raises(ConfigError):
        sample_times(10.5, 1.0, max_rows=11)                  # 0..10 and 10.5: 12 rows


# ----------------------------------------------------------------------------- the CLI
def test_plan_dt_writes_csv_and_npz_equal_to_the_result_spline(capsys, tmp_path, monkeypatch):
    import robopath.output.plots as plots

    # The nine figures take most of a plan's time and are tested in test_plots.py.
    monkeypatch.setattr(plots, "plot_result", lambda *args, **kwargs: [])
    out = tmp_path / "out"
    code, _, err = run(capsys, "plan", BEZIER, "--optimizer", "slsqp", "--dt", "0.004",
                       "--out", out, "--quiet")
    assert code == 0, err
    data = json.loads((out / "result.json").read_text())
    h = np.array(data["intervals"])
    knots = np.radians(np.array(data["joint_knots_deg"]))
    T = float(np.sum(h))
    n = math.floor(T / 0.004) + 1
    rows = list(csv.reader(io.StringIO((out / "trajectory_dt.csv").read_text())))
    body = np.array(rows[1:], dtype=float)
    assert len(body) == n + 1 and rows[0][0] == "time_s"
    assert body[-1, 0] == pytest.approx(T, rel=1e-12)
    np.testing.assert_allclose(body[:-1, 0], np.arange(n) * 0.004, atol=1e-12)
    q, v, a = scipy_state(knots, h, body[:, 0])
    # result.json's knots are degrees at 17 digits: agreement to ~1e-12 deg.
    np.testing.assert_allclose(body[:, 1:3], np.degrees(q), rtol=1e-11, atol=1e-9)
    np.testing.assert_allclose(body[:, 3:5], np.degrees(v), rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(body[:, 5:7], np.degrees(a), rtol=1e-10, atol=1e-8)
    npz = np.load(out / "trajectory_dt.npz", allow_pickle=False)
    assert list(npz.files) == rows[0]
    assert npz["time_s"][-1] == pytest.approx(T, rel=1e-15)
    np.testing.assert_allclose(npz["joint2_acceleration_deg_s2"], np.degrees(a[:, 1]),
                               rtol=1e-10, atol=1e-8)
    # The usual files are there too.
    assert (out / "trajectory.csv").exists() and (out / "result.json").exists()


@pytest.mark.parametrize("value, words", [("0", "> 0"), ("-1", "> 0"), ("nan", "not a number"),
                                          ("inf", "not a number"), ("abc", "not a number"),
                                          ("1e-9", "at most 1000000")])
def test_plan_bad_dt_exit_2_naming_it_and_writing_nothing(capsys, tmp_path, value, words):
    out = tmp_path / "out"
    code, _, err = run(capsys, "plan", BEZIER, "--optimizer", "slsqp", f"--dt={value}",
                       "--out", out)
    assert code == 2
    line = one_message(err)
    assert "--dt" in line and words in line, line
    assert not out.exists()


def test_plan_dt_needs_out(capsys, tmp_path):
    code, _, err = run(capsys, "plan", BEZIER, "--dt", "0.004", "--json", tmp_path / "r.json")
    assert code == 2
    line = one_message(err)
    assert "--dt" in line and "--out" in line
    assert not (tmp_path / "r.json").exists()


def test_plan_dt_targets_are_checked_before_planning(capsys, tmp_path):
    out = tmp_path / "out"
    (out / "trajectory_dt.npz").mkdir(parents=True)      # a folder where the file goes
    code, _, err = run(capsys, "plan", BEZIER, "--dt", "0.004", "--out", out)
    assert code == 2
    line = one_message(err)
    assert "trajectory_dt.npz" in line and "folder" in line
    assert not (out / "result.json").exists()
    # Without --dt the same folder is fine: the export's names are checked only with it.
    from robopath.output.files import SAMPLED_FILES, result_file_names

    assert set(SAMPLED_FILES) <= set(result_file_names(sampled=True))
    assert not set(SAMPLED_FILES) & set(result_file_names())


def test_sampled_trajectory_is_a_plain_dataclass(result):
    s = sample(result, 0.5)
    assert isinstance(s, SampledTrajectory)
    assert s.dt == 0.5 and s.joint_names == ["joint1", "joint2"]
    assert s.joint_units == ["rad", "rad"] and s.file_units == ["deg", "deg"]   # arrays SI
    assert s.q.shape == s.v.shape == s.a.shape == (len(s), 2)
