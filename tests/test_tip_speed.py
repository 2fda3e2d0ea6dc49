"""The tip-speed limit (process paths): held by an independent dense check, and binding."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import CONFIGS
from robopath.config import load_config
from robopath.planner import build_problem, check, plan
from test_arms_planar import LOOSE_3R, config_3r, three_link_urdf


def dense_speed(robot, spline, n=200001):
    """The tip's speed by finite differences of forward kinematics on a dense time grid."""
    t = np.linspace(0.0, spline.duration, n)
    tip = robot.forward_kinematics(spline(t))
    return np.linalg.norm(np.diff(tip, axis=0), axis=1) / np.diff(t)


def test_tip_velocity_is_the_derivative_of_the_tip(tmp_path):
    problem = build_problem(load_config(CONFIGS / "example1_bezier.toml"))
    sp = check(problem, 0.8).spline
    t = np.linspace(0.1, sp.duration - 0.1, 50)
    eps = 1e-6
    fd = (problem.robot.forward_kinematics(sp(t + eps)) -
          problem.robot.forward_kinematics(sp(t - eps))) / (2 * eps)
    np.testing.assert_allclose(problem.robot.tip_velocity(sp(t), sp(t, 1)), fd, atol=1e-7)
    urdf = tmp_path / "3r.urdf"
    urdf.write_text(three_link_urdf())
    p3 = build_problem(config_3r(urdf))
    sp3 = check(p3, 0.5).spline
    t3 = np.linspace(0.05, sp3.duration - 0.05, 40)
    fd3 = (p3.robot.forward_kinematics(sp3(t3 + eps)) -
           p3.robot.forward_kinematics(sp3(t3 - eps))) / (2 * eps)
    np.testing.assert_allclose(p3.robot.tip_velocity(sp3(t3), sp3(t3, 1)), fd3, atol=1e-7)


@pytest.mark.parametrize("method", ["slsqp", "hooke-jeeves"])
def test_tip_speed_binds_and_holds(method):
    cfg = load_config(CONFIGS / "example1_bezier.toml")
    free = plan(build_problem(cfg), method="slsqp")
    free_speed = dense_speed(build_problem(cfg).robot, free.spline).max()
    limit = round(0.6 * free_speed, 3)
    cfg.limits.tip_speed = limit
    problem = build_problem(cfg)
    res = plan(problem, method=method)
    assert res.feasible
    speed = dense_speed(problem.robot, res.spline)
    assert speed.max() <= limit * (1 + 1e-6)
    assert speed.max() >= 0.99 * limit                  # it binds
    assert res.total_time > free.total_time
    assert res.to_dict()["constraints"]["tip_speed"]["upper"] == limit
    if method == "slsqp":
        assert "tip_speed upper" in res.binding()


def test_tip_speed_on_a_3r_arm(tmp_path):
    urdf = tmp_path / "3r.urdf"
    urdf.write_text(three_link_urdf())
    limits = dict(LOOSE_3R, tip_speed=0.4)
    problem = build_problem(config_3r(urdf, orientation="tangent", limits=limits))
    res = plan(problem, method="slsqp")
    assert res.feasible
    speed = dense_speed(problem.robot, res.spline)
    assert 0.99 * 0.4 <= speed.max() <= 0.4 * (1 + 1e-6)


def test_unlimited_tip_speed_is_not_reported():
    res = check(build_problem(load_config(CONFIGS / "example1_bezier.toml")), 1.0)
    assert "tip_speed" not in res.to_dict()["constraints"]
