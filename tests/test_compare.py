"""``robopath compare`` and ``robopath.compare.compare``: robopath beside TOPP-RA on one path.

Independent checks: our T against a separate ``plan`` run, our jerk from SciPy's clamped
spline through the result's knots, TOPP-RA's T and jerk against the benchmark's own TOPP-RA
run (benchmarks/bench_long_paths.py ``toppra_time``), TOPP-RA's trajectory against the limits
it was given (velocity, acceleration, and torque by the robot's RNEA at its 1 kHz samples).
"""

from __future__ import annotations

import importlib.util
import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

pytest.importorskip("toppra")

from robopath.cli import main  # noqa: E402
from robopath.compare import Comparison, compare  # noqa: E402
from robopath.config import config_from_dict, load_config  # noqa: E402
from robopath.exceptions import InputError  # noqa: E402
from robopath.planner import build_problem, plan  # noqa: E402

from conftest import CONFIGS, URDF, one_message, run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BEZIER = CONFIGS / "example1_bezier.toml"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
JERK_LIMIT = 60.0  # [deg/s^3], Table 4


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    """``robopath compare configs/example1_bezier.toml --optimizer auto --out DIR``."""
    import contextlib
    import io

    out = tmp_path_factory.mktemp("compare")
    so, se = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(so), contextlib.redirect_stderr(se):
        code = main(["compare", str(BEZIER), "--optimizer", "auto", "--out", str(out)])
    return code, so.getvalue(), se.getvalue(), out


@pytest.fixture(scope="module")
def data(cli_run) -> dict:
    return json.loads((cli_run[3] / "compare.json").read_text())


@pytest.fixture(scope="module")
def api():
    return compare(BEZIER, method="auto")


@pytest.fixture(scope="module")
def bench():
    """The benchmark's TOPP-RA run on the same problem: (T, seconds, peak |jerk| [rad/s^3])."""
    spec = importlib.util.spec_from_file_location("bench_long_paths",
                                                  ROOT / "benchmarks" / "bench_long_paths.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.toppra_time(build_problem(load_config(BEZIER)), grid=1000)


def test_exit_0_and_toppra_below_ours(cli_run, data):
    code, out, err, _ = cli_run
    assert code == 0, err
    assert data["toppra"]["total_time"] < data["robopath"]["total_time"]
    assert data["ratio"] == pytest.approx(data["robopath"]["total_time"] /
                                          data["toppra"]["total_time"], rel=1e-12)
    assert data["robopath"]["feasible"] is True
    assert data["robopath"]["method"] == "slsqp"          # auto on 9 knots
    assert data["toppra"]["gridpoints"] == 1001
    assert data["limits_in_toppra"] == ["velocity", "acceleration", "torque"]
    assert data["limits_not_in_toppra"] == ["jerk", "tip_acceleration"]
    assert "TOPP-RA has no jerk or tip-acceleration limit" in out
    for key in ("robopath", "toppra"):
        assert data[key]["seconds"] > 0


def test_our_T_equals_an_independent_plan(data):
    res = plan(build_problem(load_config(BEZIER)), method="auto")
    assert data["robopath"]["total_time"] == pytest.approx(res.total_time, rel=1e-12)
    assert data["robopath"]["total_time"] == pytest.approx(5.8549, abs=1e-3)  # the README's


def test_our_jerk_is_exact_and_within_the_limit(api, data):
    res = api.ours
    times = np.concatenate([[0.0], np.cumsum(res.intervals)])
    cs = CubicSpline(times, res.joint_knots, axis=0, bc_type="clamped")
    mid = (times[:-1] + times[1:]) / 2
    jerk = np.degrees(cs(mid, 3))                         # constant per span
    np.testing.assert_allclose(data["robopath"]["jerk"]["max"], jerk.max(axis=0), rtol=1e-9)
    np.testing.assert_allclose(data["robopath"]["jerk"]["min"], jerk.min(axis=0), rtol=1e-9)
    peak = np.abs(jerk).max(axis=0)
    np.testing.assert_allclose(data["robopath"]["jerk"]["peak"], peak, rtol=1e-9)
    assert np.all(peak <= JERK_LIMIT * (1 + 1e-6))
    assert np.all(peak >= JERK_LIMIT * (1 - 1e-3))        # the jerk limit binds
    assert data["robopath"]["jerk_within_limit"] is True
    assert data["jerk_limit"] == {"lower": [-60.0, -60.0], "upper": [60.0, 60.0]}


def test_toppra_T_and_jerk_against_the_benchmark_run(data, bench):
    T, _, jerk = bench
    assert data["toppra"]["total_time"] == pytest.approx(T, rel=1e-9)
    # The benchmark samples at int(1000 T) + 1 points, we at round(1000 T) + 1: same ~1 ms.
    np.testing.assert_allclose(data["toppra"]["jerk"]["peak"], np.degrees(jerk), rtol=0.02)
    factor = np.array(data["toppra"]["jerk"]["factor"])
    np.testing.assert_allclose(factor, np.array(data["toppra"]["jerk"]["peak"]) / JERK_LIMIT,
                               rtol=1e-12)
    assert np.all(factor > 100)                           # far above the jerk limit
    assert data["toppra"]["jerk_sample_step"] == pytest.approx(1e-3, rel=1e-3)


def test_toppra_trajectory_keeps_the_limits_it_was_given(api):
    c = api
    assert isinstance(c, Comparison)
    assert c.t[0] == 0 and c.t[-1] == pytest.approx(c.toppra_total_time, rel=1e-12)
    np.testing.assert_allclose(c.v[[0, -1]], 0.0, atol=1e-6)   # rest to rest
    vlim = np.radians([200.0, 150.0])
    alim = np.radians([90.0, 70.0])
    assert np.all(np.abs(c.v) <= vlim * (1 + 1e-6))
    assert np.all(np.abs(c.a) <= alim * (1 + 1e-5))
    assert np.max(np.abs(c.a) / alim) > 1 - 1e-3               # the acceleration limit binds
    robot = build_problem(load_config(BEZIER)).robot
    torques = robot.torques(c.q, c.v, c.a)
    assert np.all(np.abs(torques) <= np.array([20.0, 10.0]) * 1.01)
    # The path is the designed curve: the tip at TOPP-RA's end points is the curve's ends.
    tip = robot.forward_kinematics(c.q[[0, -1]])
    np.testing.assert_allclose(tip, [[-0.8, 0.5], [0.8, 0.55]], atol=1e-9)
    assert c.knot_mismatch < 1e-9                              # the same path as our knots


def test_stdout_values_match_the_json(cli_run, data):
    out = cli_run[1]
    first = out.splitlines()[0]
    m = re.search(r"robopath T = ([\d.]+) s, TOPP-RA T = ([\d.]+) s, ratio ([\d.]+)", first)
    assert m, first
    ours, theirs, ratio = (float(x) for x in m.groups())
    assert ours == pytest.approx(data["robopath"]["total_time"], abs=1e-6)
    assert theirs == pytest.approx(data["toppra"]["total_time"], abs=1e-6)
    assert ratio == pytest.approx(data["ratio"], abs=1e-6)
    rows = {}
    for line in out.splitlines():
        parts = line.split()
        if parts and parts[0] in ("joint1", "joint2") and len(parts) == 7:
            rows[parts[0]] = parts
    assert set(rows) == {"joint1", "joint2"}
    for j, name in enumerate(("joint1", "joint2")):
        _, unit, limit, ours_j, ours_f, tp_j, tp_f = rows[name]
        assert unit == "deg/s^3" and float(limit) == JERK_LIMIT
        assert float(ours_j) == pytest.approx(data["robopath"]["jerk"]["peak"][j], rel=1e-5)
        assert float(ours_f) == pytest.approx(data["robopath"]["jerk"]["factor"][j], abs=1e-4)
        assert float(tp_j) == pytest.approx(data["toppra"]["jerk"]["peak"][j], rel=1e-5)
        assert float(tp_f) == pytest.approx(data["toppra"]["jerk"]["factor"][j], abs=0.05)
    seconds = re.search(r"feasible, every limit of the config, ([\d.]+) s", out)
    assert float(seconds.group(1)) == pytest.approx(data["robopath"]["seconds"], abs=1e-3)


def test_the_overlay_plot(cli_run):
    import matplotlib.image as mpimg

    path = cli_run[3] / "compare.png"
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    pixels = mpimg.imread(path)
    assert pixels.shape[0] > 300 and pixels.shape[1] > 600
    assert float(np.var(pixels[..., :3])) > 0.0
    assert f"wrote {path}" in cli_run[1]


def test_the_api_takes_a_config_a_problem_or_a_file(api):
    cfg = load_config(BEZIER)
    by_problem = compare(build_problem(cfg), method="auto")
    assert by_problem.ours_total_time == pytest.approx(api.ours_total_time, rel=1e-12)
    assert by_problem.toppra_total_time == pytest.approx(api.toppra_total_time, rel=1e-12)
    with pytest.raises(TypeError):
        compare(42)


def test_knot_and_joint_paths_use_the_knots_over_their_index():
    c = compare(CONFIGS / "example1_parabolic_knots.toml", method="slsqp")
    assert "knots' joint values interpolated over their index" in c.toppra_path
    assert c.toppra_total_time < c.ours_total_time
    cfg = {"robot": {"urdf": str(URDF)},
           "path": {"curve": "joints", "points": [[0, 0, 0, 0], [30, 20, 0.05, 10],
                                                  [60, 10, 0.1, 0]]},
           "limits": {"velocity": [[-100, 100], [-100, 100], [-0.2, 0.2], [-100, 100]],
                      "acceleration": [[-200, 200], [-200, 200], [-1, 1], [-200, 200]]},
           "optimizer": {"method": "slsqp", "initial": 1.0}}
    c = compare(config_from_dict(cfg))
    assert "3 joint knots" in c.toppra_path
    assert c.to_dict()["limits_in_toppra"] == ["velocity", "acceleration"]
    assert c.to_dict()["limits_not_in_toppra"] == []
    # Without a jerk limit both are the same time-optimal problem up to the path between the
    # knots: TOPP-RA's T is within a few per cent of ours, never far above.
    assert c.ratio > 0.9
    # The TOPP-RA path passes through the knots (index 0, 1, 2 at its grid's ends and middle).
    knots = np.array([[0, 0, 0, 0], [30, 20, 0.05, 10], [60, 10, 0.1, 0]], dtype=float)
    knots[:, [0, 1, 3]] = np.radians(knots[:, [0, 1, 3]])
    np.testing.assert_allclose(c.q[[0, -1]], knots[[0, -1]], atol=1e-9)
    assert c.to_dict()["joint_units"] == ["deg", "deg", "m", "deg"]
    assert c.to_dict()["units"]["jerk"][2] == "m/s^3"


def test_no_limit_for_toppra_is_bad_input():
    cfg = {"robot": {"urdf": str(URDF)},
           "path": {"curve": "bezier", "points": [[-0.8, 0.5], [0.1, 0.8], [0.8, 0.55]]},
           "limits": {"jerk": [[-60, 60], [-60, 60]]}}
    with pytest.raises(InputError, match="TOPP-RA needs a velocity, acceleration or torque"):
        compare(config_from_dict(cfg))


def test_missing_toppra_exit_2_with_the_install_command(capsys, monkeypatch, tmp_path):
    for name in [m for m in sys.modules if m == "toppra" or m.startswith("toppra.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "toppra", None)      # import toppra -> ImportError
    code, out, err = run(capsys, "compare", BEZIER, "--out", tmp_path / "o")
    assert code == 2
    line = one_message(err)
    assert ".venv/bin/pip install 'robopath[compare]'" in line
    assert "pip install toppra==0.6.10" in line
    assert not (tmp_path / "o").exists() and out == ""


def test_bad_config_exit_2(capsys, tmp_path):
    code, _, err = run(capsys, "compare", tmp_path / "missing.toml")
    assert code == 2
    assert "missing.toml" in one_message(err)
    bad = tmp_path / "bad.toml"
    bad.write_text(BEZIER.read_text().replace("velocity = ", "velocityy = ")
                   .replace('"../urdf/scara.urdf"', json.dumps(str(URDF))))
    code, _, err = run(capsys, "compare", bad, "--out", tmp_path / "o")
    assert code == 2
    line = one_message(err)
    assert "velocityy" in line and "bad.toml" in line
    assert not (tmp_path / "o").exists()


def test_out_that_is_a_file_exit_2_before_work(capsys, tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    code, _, err = run(capsys, "compare", BEZIER, "--out", target)
    assert code == 2
    assert "not a folder" in one_message(err)
    (tmp_path / "d" / "compare.json").mkdir(parents=True)
    code, _, err = run(capsys, "compare", BEZIER, "--out", tmp_path / "d")
    assert code == 2
    assert "compare.json" in one_message(err)


def test_tip_orientation_rides_along_in_the_dense_ik(tmp_path):
    from test_arms_planar import LOOSE_3R, config_3r, three_link_urdf

    urdf = tmp_path / "3r.urdf"
    urdf.write_text(three_link_urdf())
    problem = build_problem(config_3r(urdf, orientation="tangent", limits=LOOSE_3R))
    c = compare(problem, method="slsqp")
    assert c.knot_mismatch < 1e-9 and not c.notes          # the planned knots' path
    assert c.toppra_total_time < c.ours_total_time
    assert c.not_in_toppra == ["jerk"]
    # TOPP-RA's tip follows the Bezier curve with the tip along its tangent.
    robot = problem.robot
    tip = robot.forward_kinematics(c.q)
    d = np.gradient(tip, axis=0)
    moving = np.hypot(d[:, 0], d[:, 1]) > 1e-6
    tangent = np.arctan2(d[moving, 1], d[moving, 0])
    err = np.angle(np.exp(1j * (robot.orientation(c.q[moving]) - tangent)))
    assert np.max(np.abs(err)) < 0.05                      # finite differences of 1 kHz samples


def test_a_curve_out_of_reach_between_the_knots_exit_2(capsys, tmp_path):
    cfg = tmp_path / "reach.toml"
    cfg.write_text(f"""title = "reach"
[robot]
urdf = {json.dumps(str(URDF))}
[limits]
velocity = [[-200, 200], [-150, 150]]
acceleration = [[-90, 90], [-70, 70]]
[path]
curve = "bezier"
points = [[0.9, 0.0], [1.2, 1.2], [0.0, 0.9]]
samples = 2
""")
    code, out, err = run(capsys, "compare", cfg, "--optimizer", "slsqp")
    assert code == 2
    line = one_message(err)
    assert "reach.toml" in line and "TOPP-RA's path" in line and "out of reach" in line
