"""``unit_system = "si"``: SI inputs and reports, the same plans as in degrees (#22 part 2).

Every SI input here is converted by the test itself (``math.radians``), and each SI plan is
compared with the same plan given in degrees: the times are equal, the SI reports are the
degree reports divided by 180/pi, and the result JSON keeps its named units.
"""

from __future__ import annotations

import copy
import csv
import io
import json
import math
import subprocess
import sys
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

import robopath as rp
from robopath.config import config_from_dict
from robopath.config_units import key_unit
from robopath.exceptions import ConfigError
from robopath.output.rebuild import load_result, trajectory_from_result
from test_arms_planar import NAMES3, PATH3, three_link_urdf

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "example1_bezier.toml"
URDF = ROOT / "urdf" / "scara.urdf"
#: The joint families whose revolute values differ between the systems.
ANGULAR = ("position", "velocity", "acceleration", "jerk")


def _rad(value):
    """Degrees (a number, or nested lists) to radians, as a user converting by hand would."""
    if isinstance(value, list):
        return [_rad(v) for v in value]
    return math.radians(value)


def example1(si: bool) -> dict:
    data = tomllib.loads(CONFIG.read_text())
    data["robot"]["urdf"] = str(URDF)
    data["optimizer"] = {"method": "slsqp", "initial": 7.0}
    if si:
        data["unit_system"] = "si"
        for name in ANGULAR:
            data["limits"][name] = _rad(data["limits"][name])
    return data


@pytest.fixture(scope="module")
def pair():
    deg = rp.plan(example1(False))
    si = rp.plan(example1(True))
    return deg, si


def _csv(text: str) -> tuple[list[str], np.ndarray]:
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], np.array(rows[1:], dtype=float)


def test_example1_in_si_is_the_same_plan(pair):
    deg, si = pair
    assert deg.total_time == pytest.approx(5.8549, abs=2e-4)     # Table 6 (SLSQP: 5.8549 s)
    assert si.total_time == pytest.approx(deg.total_time, rel=1e-12)
    assert si.feasible and deg.feasible
    assert si.unit_system == "si" and deg.unit_system == "deg"
    np.testing.assert_allclose(si.intervals, deg.intervals, rtol=1e-9)
    assert si.binding() == deg.binding()


def test_the_json_keeps_its_named_units_and_records_the_system(pair):
    deg, si = pair
    d, s = json.loads(deg.to_json()), json.loads(si.to_json())
    assert s["unit_system"] == "si" and d["unit_system"] == "deg"
    np.testing.assert_allclose(s["joint_knots_deg"], d["joint_knots_deg"], rtol=1e-9, atol=1e-9)
    for name in ANGULAR:                 # the contract's constraints stay in degrees
        for key in ("min", "max", "lower", "upper"):
            np.testing.assert_allclose(s["constraints"][name][key], d["constraints"][name][key],
                                       rtol=1e-8)
    assert s["constraints"]["velocity"]["upper"] == [200.0, 150.0]


def test_csv_headers_and_values_are_si(pair):
    deg, si = pair
    hd, vd = _csv(deg.to_csv())
    hs, vs = _csv(si.to_csv())
    assert hd[1:3] == ["joint1_position_deg", "joint2_position_deg"]
    assert hs[:9] == ["time_s", "joint1_position_rad", "joint2_position_rad",
                      "joint1_velocity_rad_s", "joint2_velocity_rad_s",
                      "joint1_acceleration_rad_s2", "joint2_acceleration_rad_s2",
                      "joint1_jerk_rad_s3", "joint2_jerk_rad_s3"]
    assert len(hs) == len(hd)
    np.testing.assert_allclose(vs[:, 0], vd[:, 0], rtol=1e-9)
    np.testing.assert_allclose(vs[:, 1:9], np.radians(vd[:, 1:9]), rtol=1e-7, atol=1e-9)
    # The API's columns are the CSV's: the spline's own SI values.
    cols = si.sample_spans(4)
    np.testing.assert_allclose(cols["velocity"], si.spline(cols["time"], 1), atol=1e-12)


def test_the_summary_table_is_si(pair):
    deg, si = pair
    buf = io.StringIO()
    si.show(buf)
    text = buf.getvalue()
    assert "velocity joint1 [rad/s]" in text and "jerk joint2 [rad/s^3]" in text
    assert "deg" not in text
    row = next(line for line in text.splitlines() if line.startswith("velocity joint1"))
    upper = float(row.split()[-1])
    assert upper == pytest.approx(math.radians(200), abs=1e-5)      # 5 decimals in rad
    assert "torque joint1 [N m]" in text                             # efforts are SI anyway


def test_a_fixed_rate_table_says_its_units(pair):
    deg, si = pair
    s = rp.sample_every(si, 0.25)
    assert s.joint_units == ["rad", "rad"]           # the arrays: SI, as the truth
    assert s.file_units == ["rad", "rad"]
    assert list(s.columns())[1] == "joint1_position_rad"
    np.testing.assert_allclose(s.columns()["joint1_velocity_rad_s"], s.v[:, 0], rtol=0, atol=0)
    d = rp.sample_every(deg, 0.25)
    assert d.joint_units == ["rad", "rad"] and d.file_units == ["deg", "deg"]
    np.testing.assert_allclose(d.columns()["joint1_position_deg"], np.degrees(d.q[:, 0]),
                               rtol=1e-15)
    assert si.trajectory.sample(0.25).file_units == ["rad", "rad"]


def test_violations_speak_the_system():
    data = example1(True)
    data["limits"]["jerk"] = [[-1.0, 1.0], [-1.0, 1.0]]              # [rad/s^3]
    r = rp.check(data, 0.5)
    assert not r.feasible
    jerk = [v for v in r.violations if v.startswith("jerk of joint1: max")]
    assert jerk and "rad/s^3 > upper limit 1 rad/s^3" in jerk[0]
    ref = rp.check(example1(False), 0.5)
    value = float(jerk[0].split("max ")[1].split()[0])
    deg_value = float(next(v for v in ref.violations if v.startswith("jerk of joint1: max"))
                      .split("max ")[1].split()[0])
    assert value == pytest.approx(math.radians(deg_value), rel=1e-5)


def test_a_physical_floor_is_told_in_rad():
    data = example1(True)
    data["limits"]["velocity"] = [[-1e-9, 1e-9], [-2.6, 2.6]]
    with pytest.raises(ConfigError) as err:
        rp.plan(data)
    msg = str(err.value)
    assert "limits.velocity[0]" in msg and "-1e-09 rad/s" in msg
    lo, hi = rp.constraints.family("velocity").magnitudes["deg"]     # [deg/s]
    assert f"{math.radians(lo):g} to {math.radians(hi):g} rad/s" in msg


def test_an_unknown_system_is_refused_with_the_choices(tmp_path):
    data = example1(False)
    data["unit_system"] = "rad"
    with pytest.raises(ConfigError) as err:
        config_from_dict(data)
    assert err.value.field == "unit_system" and "deg, si" in str(err.value)
    cfg = tmp_path / "c.toml"
    cfg.write_text(CONFIG.read_text().replace('title =', 'unit_system = "SI"\ntitle =')
                   .replace("../urdf", str(ROOT / "urdf")))
    proc = subprocess.run([sys.executable, "-m", "robopath", "plan", str(cfg)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert f"{cfg}: unit_system: 'SI' is not one of deg, si" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_figures_of_an_si_result_are_drawn_in_si(pair, tmp_path):
    deg, si = pair
    path = tmp_path / "result.json"
    path.write_text(si.to_json())
    data = load_result(path)
    traj = trajectory_from_result(data)
    ref = trajectory_from_result(json.loads(deg.to_json()))
    assert traj["unit_system"] == "si"
    np.testing.assert_allclose(traj["velocity"], np.radians(ref["velocity"]), atol=1e-9)
    np.testing.assert_allclose(traj["limits"]["velocity"]["upper"],
                               [math.radians(200), math.radians(150)], rtol=1e-12)
    np.testing.assert_allclose(traj["joint_knots_deg"], ref["joint_knots"], atol=1e-9)
    import matplotlib

    matplotlib.use("Agg")
    from robopath.output.plots import plot_joint_quantity
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1)
    plot_joint_quantity(axes, traj, "velocity")
    assert axes[0].get_ylabel() == "joint velocity [rad/s]"
    limit_lines = [ln for ln in axes[0].get_lines() if "upper limit" in (ln.get_label() or "")]
    assert limit_lines and limit_lines[0].get_ydata()[0] == pytest.approx(math.radians(200))
    plt.close(fig)
    bad = dict(json.loads(si.to_json()), unit_system="radians")
    path.write_text(json.dumps(bad))
    with pytest.raises(ConfigError) as err:
        load_result(path)
    assert err.value.field == "unit_system"


def _three_link(tmp_path, si: bool, orientation, obstacles=None):
    urdf = tmp_path / "three_link.urdf"
    urdf.write_text(three_link_urdf())
    limits = {"velocity": [[-120, 120]] * 3, "acceleration": [[-400, 400]] * 3,
              "jerk": [[-3000, 3000]] * 3}
    data = {"robot": {"urdf": str(urdf), "joints": list(NAMES3)},
            "path": {"curve": "bezier", "points": [list(p) for p in PATH3], "samples": 7,
                     "orientation": orientation},
            "limits": limits, "optimizer": {"method": "slsqp", "initial": 2.0}}
    if obstacles:
        data["obstacles"] = copy.deepcopy(obstacles)
        data["limits"]["clearance"] = 0.0
    if si:
        data["unit_system"] = "si"
        data["path"]["orientation"] = _rad(orientation)
        data["limits"] = {k: _rad(v) if k != "clearance" else v for k, v in limits.items()}
        if obstacles:
            data["limits"]["clearance"] = 0.0
            for ob in data["obstacles"]:
                ob["rpy"] = _rad(ob["rpy"])
    return data


def test_orientations_and_obstacle_angles_in_rad(tmp_path):
    angles = [60.0, 75.0, 90.0, 100.0]
    box = [{"shape": "box", "size": [0.05, 0.3, 0.1], "position": [0.75, -0.25, 0.0],
            "rpy": [0.0, 0.0, 35.0], "name": "crate"}]
    deg = rp.plan(_three_link(tmp_path, False, angles, box))
    si = rp.plan(_three_link(tmp_path, True, angles, box))
    assert si.total_time == pytest.approx(deg.total_time, rel=1e-9)
    np.testing.assert_allclose(si.orientation_knots, deg.orientation_knots, atol=1e-12)
    assert si.obstacles[0]["rpy"] == pytest.approx([0.0, 0.0, 35.0])   # the JSON: degrees
    assert si.path["orientation"] == pytest.approx(angles)
    d, s = deg.to_dict(), si.to_dict()
    assert s["clearance"]["min"] == pytest.approx(d["clearance"]["min"], abs=1e-9)
    constant = rp.plan(_three_link(tmp_path, True, 80.0))
    np.testing.assert_allclose(constant.orientation_knots, math.radians(80.0), atol=1e-12)


def test_joint_points_and_locked_joints_in_rad():
    pts = [[0, -90, 90, -90], [30, -80, 70, -80], [60, -60, 50, -70]]
    lim = {"velocity": [[-90, 90]] * 4, "acceleration": [[-180, 180]] * 4,
           "jerk": [[-720, 720]] * 4}
    joints = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint"]
    locked = {"wrist_2_joint": -90.0, "wrist_3_joint": 20.0}
    deg = rp.plan(urdf="erd:ur5", curve="joints", joints=joints, points=pts, limits=lim,
                  locked=locked, method="slsqp")
    si = rp.plan(urdf="erd:ur5", curve="joints", joints=joints, points=_rad(pts),
                 limits={k: _rad(v) for k, v in lim.items()}, unit_system="si",
                 locked={k: math.radians(v) for k, v in locked.items()}, method="slsqp")
    assert si.total_time == pytest.approx(deg.total_time, rel=1e-9)
    np.testing.assert_allclose(si.joint_knots, deg.joint_knots, atol=1e-12)
    assert si.locked_joints["wrist_2_joint"]["position"] == pytest.approx(-90.0)
    for name in ("wrist_2_joint", "wrist_3_joint"):
        np.testing.assert_allclose(si.locked_joints[name]["torque"]["max"],
                                   deg.locked_joints[name]["torque"]["max"], rtol=1e-9)
    note = next(n for n in si.notes if "locked:" in n)
    assert f"wrist_2_joint at {math.radians(-90):g} rad" in note


def test_sweep_axis_units_follow_the_system():
    assert key_unit("limits.velocity[0][1]") == "deg/s"
    assert key_unit("limits.velocity[0][1]", unit_system="si") == "rad/s"
    assert key_unit("limits.jerk[1][0]", ["deg", "m"], unit_system="si") == "m/s^3"
    assert key_unit("obstacles[0].rpy[2]", unit_system="si") == "rad"
    assert key_unit("path.points[1][0]", ["deg"], joints_curve=True, unit_system="si") == "rad"
    assert key_unit("limits.torque[0][1]", unit_system="si") == "N m"
    assert key_unit("robot.payload", unit_system="si") == "kg"


def test_the_old_names_warn_and_give_the_same(pair):
    deg, _ = pair
    with pytest.warns(DeprecationWarning, match="sample_every"):
        old = rp.sample(deg, 0.5)
    new = rp.sample_every(deg, 0.5)
    np.testing.assert_array_equal(old.q, new.q)
    with pytest.warns(DeprecationWarning, match="sample_spans"):
        cols = deg.sample(3)
    np.testing.assert_array_equal(cols["position"], deg.sample_spans(3)["position"])
    assert "sample_every" in rp.__all__ and "sample" in rp.__all__
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rp.sample_every(deg, 0.5)
        deg.sample_spans(3)


def test_a_knot_outside_the_position_limit_is_told_in_rad():
    data = example1(True)
    data["limits"]["position"] = [[-1.0, 1.0], [-4.7, 4.7]]          # [rad]
    with pytest.raises(ConfigError) as err:
        rp.plan(data)
    msg = str(err.value)
    assert "rad is outside its position limit [-1, 1] rad" in msg and "deg" not in msg


def test_the_keyword_cannot_reread_a_config_in_another_system():
    with pytest.raises(ConfigError) as err:
        rp.plan(CONFIG, unit_system="si")
    assert err.value.field == "unit_system" and "the config's values are in 'deg'" in \
        str(err.value)
    ok = rp.plan(example1(True), unit_system="si")      # the config's own system: fine
    assert ok.unit_system == "si"


def test_compare_speaks_the_system():
    pytest.importorskip("toppra")
    deg = rp.compare(config_from_dict(example1(False)))
    si = rp.compare(config_from_dict(example1(True)))
    d, s = deg.to_dict(), si.to_dict()
    assert s["unit_system"] == "si" and d["unit_system"] == "deg"
    assert s["units"]["jerk"] == ["rad/s^3", "rad/s^3"]
    np.testing.assert_allclose(s["jerk_limit"]["upper"], np.radians(d["jerk_limit"]["upper"]),
                               rtol=1e-9)
    np.testing.assert_allclose(s["robopath"]["jerk"]["peak"],
                               np.radians(d["robopath"]["jerk"]["peak"]), rtol=1e-6)
    assert "rad/s^3" in si.summary() and "deg" not in si.summary()


def test_the_ik_messages_speak_the_system():
    si = rp.problem(example1(True)).robot
    deg = rp.problem(example1(False)).robot
    assert (si.angle_unit, deg.angle_unit) == ("rad", "deg")
    assert si._angles([math.pi / 2, -0.25]) == "+1.5708, -0.2500 rad"
    assert deg._angles([math.pi / 2, -0.25]) == "+90.00, -14.32 deg"
