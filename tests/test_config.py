"""Config validation (user units) and SCARA.DAT (§5.6)."""

from __future__ import annotations

import numpy as np
import pytest

from robopath.config import config_from_dict, load_config
from robopath.exceptions import ConfigError
from robopath.planner import build_problem
from robopath.robot.scara_dat import read_scara_dat

from conftest import CONFIGS, URDF, make_config
from thesis_data import EX1_POINTS, LIMITS


def test_shipped_configs_load_and_build():
    sweeps = {"study.toml"}  # a sweep file (docs/sweep.md), not a config: tests/test_docs_blocks.py
    for path in sorted(p for p in CONFIGS.glob("*.toml") if p.name not in sweeps):
        problem = build_problem(load_config(path))
        assert len(problem.joint_knots) == 9, path
        assert problem.limits.tip_acceleration == pytest.approx(19.62)


def test_limits_are_converted_to_si():
    problem = build_problem(config_from_dict(make_config(EX1_POINTS, curve="bezier")))
    assert problem.limits.velocity[0] == pytest.approx((np.radians(-200), np.radians(200)))
    assert problem.limits.torque[1] == (-10.0, 10.0)


def test_omitted_limits_are_unconstrained_and_from_urdf_fills_them():
    data = make_config(EX1_POINTS, curve="bezier", limits={"acceleration": LIMITS["acceleration"]})
    problem = build_problem(config_from_dict(data))
    assert problem.limits.velocity == (None, None)
    data["limits"]["from_urdf"] = True
    problem = build_problem(config_from_dict(data))
    assert problem.limits.velocity[1] == pytest.approx((np.radians(-150), np.radians(150)))
    assert problem.limits.torque[0] == pytest.approx((-20, 20))
    assert problem.limits.jerk == (None, None)


def test_per_joint_empty_pair_means_unconstrained():
    data = make_config(EX1_POINTS, curve="bezier")
    data["limits"]["jerk"] = [[], [-60, 60]]
    problem = build_problem(config_from_dict(data))
    assert problem.limits.jerk[0] is None and problem.limits.jerk[1] is not None


def test_relative_paths_resolve_against_the_config(tmp_path):
    (tmp_path / "sub").mkdir()
    cfg = tmp_path / "sub" / "c.toml"
    cfg.write_text(f'[robot]\nurdf = "{URDF}"\n[path]\npoints = [[0.5, 0.5], [0.6, 0.3]]\n'
                   'curve = "knots"\n')
    assert load_config(cfg).robot.urdf == URDF
    cfg.write_text('[robot]\nurdf = "../scara.urdf"\n[path]\npoints = [[0.5, 0.5], [0.6, 0.3]]\n')
    assert load_config(cfg).robot.urdf == (tmp_path / "scara.urdf").resolve()


@pytest.mark.parametrize("mutate,field,text", [
    (lambda d: d.pop("robot"), "robot.urdf", "missing"),
    (lambda d: d["path"].pop("points"), "path.points", "missing"),
    (lambda d: d["path"].update(points=[[0, 0], [1]]), "path.points[1]", "[x, y] pair"),
    (lambda d: d["robot"].update(payload=-1), "robot.payload", ">= 0"),
    (lambda d: d["robot"].update(elbow="up"), "robot.elbow", "'up' is not one of"),
    (lambda d: d["robot"].update(joints="joint1"), "robot.joints", "a list of joint names"),
    (lambda d: d.update(optimizer={"method": "newton"}), "optimizer.method", "newton"),
    (lambda d: d.update(optimizer={"acceleration": 0.5}), "optimizer.acceleration", ">= 1"),
    (lambda d: d.update(optimizer={"initial": [1, 0]}), "optimizer.initial[1]", "> 0"),
    (lambda d: d.update(optimizer={"initial": True}), "optimizer.initial", "expected a number"),
    (lambda d: d.update(evaluation={"samples_per_span": 1}), "evaluation.samples_per_span", ">= 3"),
    (lambda d: d.update(extra={}), "extra", "unknown key"),
    (lambda d: d["path"].update(curv="bezier"), "path.curv", "did you mean 'curve'"),
])
def test_bad_fields_name_field_and_value(mutate, field, text):
    data = make_config(EX1_POINTS, curve="bezier")
    mutate(data)
    with pytest.raises(ConfigError) as info:
        config_from_dict(data, "x.toml")
    assert info.value.field == field
    assert field in str(info.value) and text in str(info.value)
    assert "x.toml" in str(info.value)


def test_scara_dat_reads_the_thesis_values():
    dat = read_scara_dat(CONFIGS / "SCARA.DAT")
    assert dat.lengths == (0.5, 0.5) and dat.centres == (0.25, 0.25)
    assert dat.masses == (3.38, 3.38) and dat.payload == 0.0
    assert dat.velocity == ((-200, 200), (-150, 150))
    assert dat.torque == ((-20, 20), (-10, 10)) and dat.tip_acceleration == 19.62


def test_scara_dat_model_equals_the_urdf_model():
    """The URDF written from SCARA.DAT has the same kinematics and dynamics as urdf/scara.urdf."""
    toml = build_problem(load_config(CONFIGS / "example1_bezier.toml"))
    cfg = load_config(CONFIGS / "example1_bezier.toml").with_overrides(
        scara_dat=CONFIGS / "SCARA.DAT", urdf=None)
    dat = build_problem(cfg)
    rng = np.random.default_rng(3)
    q, v, a = (rng.normal(size=(200, 2)) for _ in range(3))
    np.testing.assert_allclose(dat.robot.torques(q, v, a), toml.robot.torques(q, v, a), atol=1e-12)
    np.testing.assert_allclose(dat.robot.forward_kinematics(q), toml.robot.forward_kinematics(q),
                               atol=1e-12)
    np.testing.assert_allclose(dat.joint_knots, toml.joint_knots, atol=1e-12)


def test_scara_dat_payload_line(tmp_path):
    text = (CONFIGS / "SCARA.DAT").read_text().replace("3.38, 3.38, 0.0", "3.38, 3.38, 2.0")
    path = tmp_path / "SCARA.DAT"
    path.write_text(text)
    assert read_scara_dat(path).payload == 2.0


@pytest.mark.parametrize("edit,message", [
    (lambda lines: lines[:8], "needs 9 lines"),
    (lambda lines: lines[:2] + ["3.38, x, 0"] + lines[3:], "line 3: 'x' is not a number"),
    (lambda lines: lines[:4] + ["-200, 200, -150"] + lines[5:], "line 5 (velocity limits"),
    (lambda lines: ["0, 0.5"] + lines[1:], "line 1: link lengths must be > 0"),
])
def test_bad_scara_dat(tmp_path, edit, message):
    lines = (CONFIGS / "SCARA.DAT").read_text().splitlines()
    path = tmp_path / "SCARA.DAT"
    path.write_text("\n".join(edit(lines)) + "\n")
    with pytest.raises(ConfigError, match=message.replace("(", r"\(")) as info:
        read_scara_dat(path)
    assert str(path) in str(info.value)


def test_missing_scara_dat(tmp_path):
    with pytest.raises(ConfigError, match="SCARA.DAT file not found"):
        read_scara_dat(tmp_path / "none.dat")


def test_locked_joints_take_metres_and_degrees():
    data = make_config(EX1_POINTS, curve="bezier", locked={"joint3": -0.1, "joint4": 90.0})
    problem = build_problem(config_from_dict(data))
    assert problem.robot.locked == pytest.approx({"joint3": -0.1, "joint4": np.pi / 2})
    free = build_problem(config_from_dict(make_config(EX1_POINTS, curve="bezier")))
    q = problem.joint_knots[:1]
    assert problem.robot.tip_height(q[0]) == pytest.approx(free.robot.tip_height(q[0]) - 0.1)
    # Rolling the gripper about the tool's own axis leaves the path's joint angles unchanged.
    np.testing.assert_allclose(problem.joint_knots, free.joint_knots, atol=1e-12)
    # The result JSON speaks user units, and the robot is rebuilt from it the same.
    from robopath.planner import check
    from robopath.output.rebuild import robot_from_result

    data = check(problem, 2.0).to_dict()
    assert data["robot"]["locked"] == pytest.approx({"joint3": -0.1, "joint4": 90.0})
    again = robot_from_result(data)
    assert again.locked == pytest.approx(problem.robot.locked)
    assert again.tip_height(q[0]) == pytest.approx(problem.robot.tip_height(q[0]))
