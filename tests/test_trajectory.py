"""The trajectory object (``r.trajectory``: duration, at_time, sample; SI) and the ROS 2 export
(``plan --ros``, ``--ros-yaml``, ``r.to_rosbag``), checked against the trajectory CSV, finite
differences of the trajectory's own positions, and the bag read back with ``rosbags``."""

from __future__ import annotations

import csv
import io
import math
import warnings

import numpy as np
import pytest

import robopath as rp
from conftest import CONFIGS
from robopath.cli import main
from robopath.exceptions import ConfigError

EXAMPLE1 = CONFIGS / "example1_bezier.toml"


@pytest.fixture(scope="module")
def result():
    return rp.plan(str(EXAMPLE1), method="slsqp")


def test_at_time_matches_the_csv_and_its_own_finite_differences(result):
    traj = result.trajectory
    assert traj.duration == pytest.approx(5.8549, abs=2e-3)
    assert traj.duration == result.total_time
    assert traj.joint_names == ["joint1", "joint2"]
    assert traj.units["position"] == ["rad", "rad"] and traj.units["jerk"] == ["rad/s^3"] * 2
    rows = list(csv.DictReader(io.StringIO(result.to_csv())))
    t = np.array([float(r["time_s"]) for r in rows])
    s = traj.at_time(t)
    assert s.position.shape == (len(t), 2)
    for j, name in enumerate(traj.joint_names):   # the CSV is in degrees, 9 digits
        for q, arr in (("position", s.position), ("velocity", s.velocity),
                       ("acceleration", s.acceleration)):
            unit = {"position": "deg", "velocity": "deg_s", "acceleration": "deg_s2"}[q]
            col = np.radians([float(r[f"{name}_{q}_{unit}"]) for r in rows])
            np.testing.assert_allclose(arr[:, j], col, rtol=1e-8, atol=1e-8)
    # Finite differences of its own positions (central, h = 1e-5 s) inside the spans.
    h = 1e-5
    inner = np.linspace(0.01, traj.duration - 0.01, 400)
    knots = result.spline.times
    inner = inner[np.min(np.abs(inner[:, None] - knots[None, :]), axis=1) > 3 * h]
    p = lambda x: traj.at_time(x).position                       # noqa: E731
    v_fd = (p(inner + h) - p(inner - h)) / (2 * h)
    a_fd = (p(inner + h) - 2 * p(inner) + p(inner - h)) / h ** 2
    st = traj.at_time(inner)
    np.testing.assert_allclose(st.velocity, v_fd, atol=1e-6)
    np.testing.assert_allclose(st.acceleration, a_fd, atol=2e-4)    # h^2 rounding: 1e-16/1e-10
    acc = lambda x: traj.at_time(x).acceleration                 # noqa: E731
    np.testing.assert_allclose(st.jerk, (acc(inner + h) - acc(inner - h)) / (2 * h), atol=1e-6)
    # At rest at both ends (clamped boundary), a scalar time gives (J,) arrays.
    end = traj.at_time(traj.duration)
    assert end.position.shape == (2,) and np.max(np.abs(end.velocity)) < 1e-12
    np.testing.assert_allclose(traj.at_time(0.0).position, result.spline.knots[0], atol=1e-15)


def test_at_time_refuses_times_outside_the_trajectory_unless_clamped(result):
    traj = result.trajectory
    T = traj.duration
    with pytest.raises(ValueError, match=rf"t = 10 s is outside the trajectory's \[0, T\] = "
                                         rf"\[0, {T:.9g}\] s"):
        traj.at_time(10.0)
    with pytest.raises(ValueError, match="t = -0.001 s is outside"):
        traj.at_time(np.array([0.5, -1e-3]))
    with pytest.raises(ValueError, match="finite"):
        traj.at_time(math.nan)
    late = traj.at_time(np.array([T + 5.0, -2.0]), clamp=True)
    np.testing.assert_array_equal(late.position[0], traj.at_time(T).position)
    np.testing.assert_array_equal(late.position[1], traj.at_time(0.0).position)
    s = traj.sample(0.01)
    assert s.t[0] == 0 and s.t[-1] == T and len(s) == math.floor(T / 0.01) + 2
    np.testing.assert_allclose(s.q, traj.at_time(s.t).position, atol=0)


def test_hj_acceleration_is_the_pattern_factor_and_acceleration_its_old_name():
    kw = dict(method="hooke-jeeves", max_evaluations=300)
    new = rp.plan(str(EXAMPLE1), hj_acceleration=2.0, **kw)
    with pytest.warns(DeprecationWarning, match="now named hj_acceleration"):
        old = rp.plan(str(EXAMPLE1), acceleration=2.0, **kw)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        default = rp.plan(str(EXAMPLE1), **kw)
    assert new.total_time == old.total_time != default.total_time
    with pytest.raises(ConfigError) as info:
        rp.plan(str(EXAMPLE1), acceleration=[[-90, 90], [-70, 70]])
    assert info.value.message == (
        "plan(): hj_acceleration (acceleration) takes Hooke-Jeeves' pattern acceleration "
        "factor, a number >= 1, got a list; did you mean limits={'acceleration': [[-90, 90], "
        "[-70, 70]]}?")
    with pytest.raises(TypeError, match="not both"):
        rp.plan(str(EXAMPLE1), acceleration=2.0, hj_acceleration=2.0)


# ------------------------------------------------------------------------------ ROS 2
def read_bag(folder):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_FOXY)
    with Reader(folder) as reader:
        msgs = [(c.topic, c.msgtype, store.deserialize_cdr(raw, c.msgtype))
                for c, _, raw in reader.messages()]
    meta = (folder / "metadata.yaml").read_text()
    storage = "sqlite3" if "storage_identifier: sqlite3" in meta else meta
    return msgs, storage


def test_the_rosbag_holds_every_point_of_at_time(result, tmp_path, capsys):
    pytest.importorskip("rosbags")
    bag, yaml_file = tmp_path / "bag", tmp_path / "traj.yaml"
    code = main(["plan", str(EXAMPLE1), "--optimizer", "slsqp", "--quiet", "--ros", str(bag),
                 "--ros-yaml", str(yaml_file), "--ros-rate", "50"])
    assert code == 0, capsys.readouterr().err
    assert sorted(p.name for p in bag.iterdir()) == ["bag.db3", "metadata.yaml"]
    assert not list(tmp_path.glob(".*partial"))
    msgs, storage = read_bag(bag)
    assert storage == "sqlite3" and len(msgs) == 1
    topic, msgtype, msg = msgs[0]
    assert (topic, msgtype) == ("/robopath/joint_trajectory", "trajectory_msgs/msg/JointTrajectory")
    assert list(msg.joint_names) == ["joint1", "joint2"]
    t = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in msg.points])
    traj = result.trajectory                  # the same plan (SLSQP is deterministic)
    assert t[-1] == pytest.approx(traj.duration, abs=1e-9)
    assert np.all(np.diff(t) > 0)
    # The knots and the 50 Hz grid, merged.
    for knot in result.spline.times:
        assert np.min(np.abs(t - knot)) <= 1e-9
    assert len(t) >= math.floor(traj.duration * 50) + 1
    s = traj.at_time(np.minimum(t, traj.duration))
    for field, arr in (("positions", s.position), ("velocities", s.velocity),
                       ("accelerations", s.acceleration)):
        got = np.array([getattr(p, field) for p in msg.points])
        np.testing.assert_allclose(got, arr, atol=1e-9, rtol=0)
    assert all(len(p.effort) == 0 for p in msg.points)
    # The YAML: the same points, all digits.
    yaml = pytest.importorskip("yaml")
    doc = yaml.safe_load(yaml_file.read_text())
    assert doc["joint_names"] == ["joint1", "joint2"] and len(doc["points"]) == len(t)
    np.testing.assert_array_equal(np.array([p["positions"] for p in doc["points"]]),
                                  np.array([p.positions for p in msg.points]))
    # The API writes the same bag; an existing folder is refused before any work.
    again = result.to_rosbag(tmp_path / "api", rate=50)
    np.testing.assert_array_equal(read_bag(again)[0][0][2].points[3].positions,
                                  msg.points[3].positions)
    assert main(["plan", str(EXAMPLE1), "--quiet", "--ros", str(bag)]) == 2
    assert capsys.readouterr().err.strip() == (f"robopath: error: --ros: {bag} exists; a "
                                               "rosbag2 folder is written new (remove it, or "
                                               "name another)")


def test_ros_options_are_checked_before_the_plan(tmp_path, capsys, monkeypatch):
    from robopath import planner

    def no_plan(*args, **kwargs):
        raise AssertionError("planned before the --ros options were checked")

    monkeypatch.setattr(planner, "plan", no_plan)
    assert main(["plan", str(EXAMPLE1), "--ros-yaml", str(tmp_path / "t.yaml"),
                 "--ros-rate", "0"]) == 2
    assert "--ros-rate: expected a rate in (0, 10000] Hz, got '0'" in capsys.readouterr().err
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "rosbags" else real(name, *a))
    assert main(["plan", str(EXAMPLE1), "--ros", str(tmp_path / "bag")]) == 2
    assert capsys.readouterr().err.strip() == (
        "robopath: error: --ros needs the 'ros' extra: .venv/bin/pip install 'robopath[ros]' "
        "(or: pip install rosbags)")
    assert not (tmp_path / "bag").exists() and not (tmp_path / "t.yaml").exists()


def test_json_on_stdout_stays_json_beside_the_ros_files(tmp_path, capsys):
    import json

    assert main(["plan", str(EXAMPLE1), "--optimizer", "slsqp", "--json", "-", "--ros-yaml",
                 str(tmp_path / "t.yaml")]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["feasible"] is True
    assert str(tmp_path / "t.yaml") in err.splitlines()


def test_an_infeasible_trajectory_is_never_exported(tmp_path, capsys):
    """Example 1's arm turned vertical (no timing holds joint 1 under 20 N m): exit 3, a note,
    no YAML and no bag."""
    text = EXAMPLE1.read_text().replace('"../urdf/scara.urdf"', repr(
        str(EXAMPLE1.parent.parent / "urdf" / "scara.urdf")).replace("'", '"'))
    text = text.replace("[robot]", "[robot]\ngravity = [0, -9.81, 0]").replace(
        'method = "hooke-jeeves"', 'method = "hooke-jeeves"\nfeasibility_time_limit = 0.3')
    cfg = tmp_path / "vertical.toml"
    cfg.write_text(text)
    code = main(["plan", str(cfg), "--quiet", "--ros-yaml", str(tmp_path / "t.yaml"),
                 "--ros", str(tmp_path / "bag")])
    assert code == 3
    err = capsys.readouterr().err
    assert "robopath: note: --ros/--ros-yaml not written: the trajectory is infeasible" in err
    assert not (tmp_path / "t.yaml").exists() and not (tmp_path / "bag").exists()


#: What each distribution's metadata.yaml decoder requires (rosbag2's yaml.hpp /
#: metadata_io.cpp on the foxy, galactic, humble, iron, jazzy and rolling branches: no branch
#: refuses a newer version; each reads the keys of the versions it knows, a missing one fails).
_REQUIRED = {1: ("version", "storage_identifier", "duration", "starting_time", "message_count",
                 "topics_with_message_count", "relative_file_paths"),
             3: ("compression_format", "compression_mode"), 5: ("files",),
             6: ("custom_data",), 8: ("ros_distro",)}
#: The sqlite columns the readers SELECT (Foxy: the first three of topics).
_TOPIC_COLUMNS = {"id", "name", "type", "serialization_format", "offered_qos_profiles"}


def test_the_bag_has_what_every_distribution_since_foxy_reads(result, tmp_path):
    """Version 8 (not 9: its QoS sequence breaks Humble's and Iron's readers), every key each
    decoder requires, the QoS as a string of integer enums, and the sqlite columns the
    readers select: a structural check against rosbag2's readers (no ROS 2 here to run)."""
    import sqlite3

    yaml = pytest.importorskip("yaml")
    pytest.importorskip("rosbags")
    bag = result.to_rosbag(tmp_path / "bag")
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 8
    for keys in _REQUIRED.values():
        assert set(keys) <= set(info), set(keys) - set(info)
    assert info["storage_identifier"] == "sqlite3" and info["message_count"] == 1
    topic = info["topics_with_message_count"][0]["topic_metadata"]
    assert {"name", "type", "serialization_format", "offered_qos_profiles",
            "type_description_hash"} <= set(topic)
    assert isinstance(topic["offered_qos_profiles"], str)       # v9 would be a sequence
    for qos in yaml.safe_load(topic["offered_qos_profiles"]) or []:
        assert all(isinstance(qos[k], int) for k in ("history", "reliability", "durability"))
    assert (topic["name"], topic["type"]) == ("/robopath/joint_trajectory",
                                              "trajectory_msgs/msg/JointTrajectory")
    db = bag / info["relative_file_paths"][0]
    with sqlite3.connect(db) as con:
        cols = {r[1] for r in con.execute("PRAGMA table_info(topics)")}
        assert _TOPIC_COLUMNS <= cols
        rows = con.execute("SELECT data, timestamp, topics.name FROM messages JOIN topics ON "
                           "messages.topic_id = topics.id ORDER BY messages.timestamp"
                           ).fetchall()
        assert len(rows) == 1 and rows[0][2] == "/robopath/joint_trajectory"
        tables = {r[0] for r in
                  con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        assert "metadata" in tables     # Iron and later read the db's own copy: version 8 too
        version, text = con.execute("SELECT metadata_version, metadata FROM metadata").fetchone()
        assert version == 8 and yaml.safe_load(text)["version"] == 8
