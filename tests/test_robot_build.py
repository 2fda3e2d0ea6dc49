"""One robot description -> one model: the planner, the outputs and ``robopath info`` agree.

:func:`robopath.robot.build_robot` is the one place a URDF or a SCARA.DAT becomes a
:class:`~robopath.robot.RobotModel`: the planner (a config), :func:`robot_from_result` (a result
JSON) and ``robopath info`` (the command line) build the same model from the same robot.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import run
from robopath.config import config_from_dict
from robopath.output.rebuild import robot_from_result
from robopath.planner import build_problem, plan
from robopath.robot import RobotModel, build_robot, is_scara_dat

ROOT = Path(__file__).resolve().parent.parent
SCARA_URDF = ROOT / "urdf" / "scara.urdf"
SCARA_DAT = ROOT / "configs" / "SCARA.DAT"
POINTS = [[0.5, 0.2], [0.4, 0.4], [0.2, 0.5]]


def _config(robot: dict) -> dict:
    return {"title": "build", "robot": robot, "path": {"curve": "bezier", "points": POINTS},
            "limits": {"velocity": [[-200, 200], [-150, 150]]},
            "optimizer": {"method": "slsqp", "initial": 1.0}}


def _same_model(a: RobotModel, b: RobotModel) -> None:
    assert json.loads(json.dumps(a.describe())) == json.loads(json.dumps(b.describe()))
    rng = np.random.default_rng(3)
    th, v, acc = (rng.uniform(-1, 1, (5, a.n_joints)) for _ in range(3))
    np.testing.assert_allclose(a.torques(th, v, acc), b.torques(th, v, acc), rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.forward_kinematics(th), b.forward_kinematics(th), atol=1e-12)
    np.testing.assert_allclose(a.locked_torques(th, v, acc), b.locked_torques(th, v, acc),
                               atol=1e-12)


@pytest.mark.parametrize("robot", [{"urdf": str(SCARA_URDF), "payload": 0.3},
                                   {"scara_dat": str(SCARA_DAT)}], ids=["urdf", "scara_dat"])
def test_planner_result_and_info_build_the_same_model(robot, capsys):
    problem = build_problem(config_from_dict(_config(robot)))
    result = plan(problem, method="slsqp").to_dict()
    rebuilt = robot_from_result(result)
    _same_model(problem.robot, rebuilt)
    source = problem.robot.urdf_path  # as the config resolved it
    direct, limits = build_robot(source, payload=robot.get("payload"))
    _same_model(problem.robot, direct)
    assert (limits is not None) == ("scara_dat" in robot)
    code, out, _ = run(capsys, "info", source, "--json")
    assert code == 0
    desc = json.loads(json.dumps(problem.robot.describe()))
    info = json.loads(out)
    if "payload" in robot:  # robopath info has no payload option
        info["payload"] = desc["payload"]
    assert info == desc


def test_scara_dat_limits_and_detection():
    robot, limits = build_robot(SCARA_DAT)
    assert is_scara_dat(SCARA_DAT) and not is_scara_dat(SCARA_URDF)
    assert limits["position"] == [[-240.0, 240.0], [-270.0, 270.0]]
    assert limits["tip_acceleration"] == pytest.approx(19.62)
    assert robot.joint_names == ["joint1", "joint2"] and robot.planar


def test_explicit_zero_payload_stays_zero(tmp_path):
    """payload None takes the SCARA.DAT's m3; an explicit 0 is 0, not "absent"."""
    lines = SCARA_DAT.read_text().splitlines()
    assert lines[2].replace(" ", "") == "3.38,3.38,0.0"  # m1, m2, m3
    lines[2] = "3.38, 3.38, 1.5"
    dat = tmp_path / "HEAVY.DAT"
    dat.write_text("\n".join(lines) + "\n")
    assert build_robot(dat)[0].payload == 1.5
    assert build_robot(dat, payload=0)[0].payload == 0.0
    assert build_robot(dat, payload=0.25)[0].payload == 0.25
    # A SCARA.DAT under another name is read as one when told so.
    other = tmp_path / "scara_params.txt"
    other.write_text(dat.read_text())
    assert build_robot(other, scara_dat=True)[0].payload == 1.5
    # URDF: None is no payload.
    assert build_robot(SCARA_URDF)[0].payload == 0.0
    assert build_robot(SCARA_URDF, payload=0.5)[0].payload == 0.5
