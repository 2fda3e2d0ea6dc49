"""Edge cases of any-arm planning found in review: each asserts the behaviour the docs promise."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pinocchio as pin
import pytest

from conftest import CONFIGS, URDF
from robopath.cli import main
from robopath.config import config_from_dict, load_config
from robopath.constraints import Limits
from robopath.curves import make_curve
from robopath.exceptions import ConfigError, RobopathWarning, UnreachableKnotError
from robopath.planner import build_problem, check, plan
from robopath.robot import RobotModel

from test_arms_planar import NAMES3, PATH3, config_3r, three_link_urdf, two_link_vertical_urdf


@pytest.fixture(scope="module")
def arm_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("edges")
    out = {"3r": d / "3r.urdf", "2r_v": d / "2r_v.urdf", "one": d / "one.urdf"}
    out["3r"].write_text(three_link_urdf())
    out["2r_v"].write_text(two_link_vertical_urdf())
    out["one"].write_text(
        '<robot name="one"><link name="base"/><link name="a"><inertial><mass value="1"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="a"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="3" velocity="2"/></joint></robot>')
    return out


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_payload_loads_the_locked_joints(tmp_path):
    # The SCARA's tool hangs on the locked joints 3 (vertical slide) and 4: a 2 kg payload
    # is held by joint 3 with m g, a full-model RNEA of the static pose says the same.
    cfg = load_config(CONFIGS / "example1_bezier.toml")
    cfg.robot.payload = 2.0
    problem = build_problem(cfg)
    result = check(problem, 1.0)
    force = result.locked_joints["joint3"]["torque"]
    assert force["min"] == pytest.approx(2.0 * 9.81, abs=1e-9)
    assert force["max"] == pytest.approx(2.0 * 9.81, abs=1e-9)
    full = pin.buildModelFromUrdf(str(URDF))
    tool = full.frames[full.getFrameId("tool")]
    full.inertias[tool.parentJoint] += tool.placement.act(
        pin.Inertia(2.0, np.zeros(3), np.zeros((3, 3))))
    q = pin.neutral(full)
    tau = pin.rnea(full, full.createData(), q, np.zeros(full.nv), np.zeros(full.nv))
    assert tau[full.joints[full.getJointId("joint3")].idx_v] == pytest.approx(2.0 * 9.81)


def test_orientation_needs_three_joints(arm_files):
    data = {"robot": {"urdf": str(URDF)}, "path": {"curve": "bezier", "orientation": 30.0,
            "points": [[-0.8, 0.5], [0.1, 0.8], [0.8, 0.55]]}}
    with pytest.raises(ConfigError, match="needs 3 or more planned joints"):
        build_problem(config_from_dict(data))


def test_joint_columns_must_match_the_planned_joints():
    data = {"robot": {"urdf": str(URDF), "joints": ["joint1", "joint2"]},
            "path": {"curve": "joints", "points": [[0, 10, 0], [10, 20, 0]]}}
    with pytest.raises(ConfigError, match=r"path.points: 3 column\(s\) per knot, but 2 joints"):
        build_problem(config_from_dict(data))


def test_3r_wrist_out_of_reach_names_the_knot(arm_files):
    # Knot 3 at 1.5 m is beyond the 1.1 m reach: the message names the knot's coordinates,
    # then its wrist point.
    cfg = config_3r(arm_files["3r"], orientation=0.0, curve="knots",
                    points=[(0.75, 0.1), (0.9, 0.1), (1.5, 0.1)])
    with pytest.raises(UnreachableKnotError) as info:
        build_problem(cfg)
    msg = str(info.value)
    assert msg.startswith("knot 3 at (1.5000, 0.1000) m is out of reach: its wrist point")
    assert "(1.3000, 0.1000)" in msg and info.value.index == 3


def test_per_point_orientation_is_exact_on_a_parabolic_blend(arm_files):
    # The angles ride along with the control points without moving the path: the knots equal
    # the 2-D parabolic blend's to 1e-12, and constant angles stay constant.
    angles = [10.0, 10.0, 10.0, 10.0]
    cfg = config_3r(arm_files["3r"], orientation=angles, curve="parabolic")
    problem = build_problem(cfg)
    curve2d = make_curve("parabolic", PATH3)
    np.testing.assert_allclose(problem.cartesian_knots, curve2d.knots(9), atol=1e-12)
    np.testing.assert_allclose(np.degrees(problem.orientation_knots), 10.0, atol=1e-9)
    np.testing.assert_allclose(problem.robot.orientation(problem.joint_knots),
                               math.radians(10.0), atol=1e-9)


def test_branch_flip_is_warned_naming_the_knots():
    # Knots through the SCARA's stretched pose along the x axis: the elbow changes side.
    pts = [[0.6, 0.3], [0.95, 0.0], [0.6, -0.3]]
    data = {"robot": {"urdf": str(URDF)}, "path": {"curve": "knots", "points": pts}}
    cfg = config_from_dict(data)
    robot = RobotModel(URDF)
    # The closed form's nearest-solution rule keeps the elbow up; ask for the branch down at
    # knot 3 by starting the last knot from the other elbow.
    q = robot.inverse_kinematics(np.array(pts), elbow="positive")
    flipped = q.copy()
    flipped[2] = robot.inverse_kinematics(np.array(pts[2:]), elbow="negative")[0]
    with pytest.warns(RobopathWarning, match=r"flips between knots 2-3"):
        robot._warn_flips(flipped)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot._warn_flips(q)  # no flip, no warning
    assert build_problem(cfg).joint_knots.shape == (3, 2)


def test_vertical_arm_plots_name_x_and_z(arm_files, tmp_path):
    from matplotlib.figure import Figure

    from robopath.output.plots import plot_arm, plot_path

    data = {"robot": {"urdf": str(arm_files["2r_v"])},
            "path": {"curve": "bezier", "points": [[0.6, 0.3], [0.5, 0.7], [0.1, 0.8]]}}
    problem = build_problem(config_from_dict(data))
    result = check(problem, 1.0).to_dict()
    assert result["robot"]["plane_labels"] == ["x", "z"]
    ax = Figure().subplots()
    plot_path(ax, result["control_points"], result["cartesian_knots"], "bezier",
              axis_labels=result["robot"]["plane_labels"])
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [m]", "z [m]")
    ax = Figure().subplots()
    plot_arm(ax, problem.robot, result["joint_knots_deg"], result["cartesian_knots"],
             axis_labels=("x", "z"))
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [m]", "z [m]")
    # The arm's drawn tips are the knots (FK in the xz plane); the poses are one collection.
    (poses,) = [c for c in ax.collections if c.get_label() == "arm at the knots (dark = first)"]
    tips = [pose[-1] for pose in poses.get_segments()]
    np.testing.assert_allclose(tips, result["cartesian_knots"], atol=1e-12)


def test_info_on_one_joint_and_in_user_units(arm_files, capsys):
    code, out, err = run(capsys, "info", str(arm_files["one"]))
    assert code == 0, err
    assert "j1: planned (revolute, deg)" in out and "not planar" in out
    assert "position [-57.2958, 57.2958] deg, velocity 114.592 deg/s, effort 3 N m" in out
    code, out, err = run(capsys, "info", str(URDF), "--json")
    desc = json.loads(out)
    assert desc["urdf_limits"]["joint1"]["upper"] == pytest.approx(240.0, abs=1e-6)
    assert desc["urdf_limits"]["joint1"]["velocity"] == pytest.approx(200.0, abs=1e-6)
    assert desc["locked"] == {"joint3": 0.0, "joint4": 0.0}
    assert desc["plane_labels"] == ["x", "y"] and desc["link_lengths"] == [0.5, 0.5]
    code, out, err = run(capsys, "info", str(URDF), "--joints", "joint1,elbow")
    assert code == 2 and "--joints: no joint named 'elbow'" in err and "robot.joints" not in err


@pytest.mark.parametrize("edit, key", [
    (lambda d: d.update(robot="abc"), "robot"),
    (lambda d: d["robot"].pop("urdf"), "robot.urdf"),
    (lambda d: d["robot"].update(joints=["joint1"]), "robot.joints"),
    (lambda d: d.update(constraints={"torque": 5}), "constraints.torque"),
    (lambda d: d["constraints"]["velocity"].update(max=[1.0]), "constraints.velocity.max"),
    (lambda d: d.update(joint_units=["m", "deg"]), "joint_units"),
    (lambda d: d.update(clearance={"min": "x"}), "clearance"),
])
def test_result_files_are_validated(edit, key, tmp_path, capsys):
    res = tmp_path / "r.json"
    assert main(["plan", str(CONFIGS / "example1_bezier.toml"), "--optimizer", "slsqp",
                 "--json", str(res), "--quiet"]) == 0
    data = json.loads(res.read_text())
    edit(data)
    res.write_text(json.dumps(data))
    capsys.readouterr()
    code, out, err = run(capsys, "plot", str(res), "--out", str(tmp_path / "png"))
    assert code == 2, err
    assert err.count("robopath: error:") == 1 and "Traceback" not in err and key in err
    assert not (tmp_path / "png").exists() or not any((tmp_path / "png").iterdir())


def test_explicit_zero_payload_beside_scara_dat_wins(tmp_path):
    # A SCARA.DAT whose m3 is 5 kg (the shipped one has 0).
    lines = (CONFIGS / "SCARA.DAT").read_text().splitlines()
    masses = next(i for i, ln in enumerate(lines) if ln.strip().startswith("3.38"))
    lines[masses] = "3.38, 3.38, 5.0"
    dat = tmp_path / "SCARA.DAT"
    dat.write_text("\n".join(lines) + "\n")
    base = {"robot": {"scara_dat": str(dat)},
            "path": {"curve": "bezier", "points": [[-0.8, 0.5], [0.1, 0.8], [0.8, 0.55]]}}
    with_file = build_problem(config_from_dict(base))
    zero = dict(base, robot={"scara_dat": str(dat), "payload": 0.0})
    explicit = build_problem(config_from_dict(zero))
    from robopath.robot.scara_dat import read_scara_dat

    assert with_file.robot.payload == read_scara_dat(dat).payload == 5.0
    assert explicit.robot.payload == 0.0


def test_limits_with_too_few_entries_are_refused():
    from robopath.constraints import ConstraintEvaluator

    knots = np.zeros((3, 3))
    knots[1] = 0.3
    with pytest.raises(ValueError, match=r"limits.velocity: 2 entries for 3 joints"):
        ConstraintEvaluator(knots, Limits(velocity=((-1, 1), (-1, 1))))
    ConstraintEvaluator(knots, Limits())  # the defaults (no limits) fit any arm
