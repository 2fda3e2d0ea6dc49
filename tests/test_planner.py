"""The planner against the thesis's optimisation tables (Tables 5, 6, 10-12) and beyond them."""

from __future__ import annotations

import numpy as np
import pytest

from robopath.config import load_config
from robopath.planner import build_problem, check, plan

from conftest import CONFIGS, make_problem
from thesis_data import EX1_POINTS, EX2_FINAL, EX2_INITIAL, LIMITS, T5, T9

CURVES = ("bezier", "bspline", "parabolic")


def config_file(example: int, curve: str):
    """The shipped config; parabolic runs on the thesis's printed knots."""
    suffix = "_knots" if curve == "parabolic" else ""
    return CONFIGS / f"example{example}_{curve}{suffix}.toml"


_PROBLEMS: dict = {}


def problem_for(example: int, curve: str):
    key = (example, curve)
    if key not in _PROBLEMS:
        _PROBLEMS[key] = build_problem(load_config(config_file(example, curve)))
    return _PROBLEMS[key]


CASES = [(1, c, [float(h0)] * 8, T5[c][h0]) for c in CURVES for h0 in (3, 5, 7)] + \
    [(2, c, [float(v) for v in EX2_INITIAL[k]], EX2_FINAL[c][k][1])
     for c in CURVES for k in range(6)]
IDS = [f"ex{e}-{c}-{'-'.join(f'{v:g}' for v in h0[:2])}" for e, c, h0, _ in CASES]
_HJ: dict = {}


def hooke_jeeves_result(example, curve, initial):
    key = (example, curve, tuple(initial))
    if key not in _HJ:
        _HJ[key] = plan(problem_for(example, curve), method="hooke-jeeves", initial=initial)
    return _HJ[key]


@pytest.mark.parametrize("example,curve,initial,thesis_total", CASES, ids=IDS)
def test_hooke_jeeves_no_worse_than_thesis(example, curve, initial, thesis_total):
    """Table 5 (3, 5, 7 s) and Tables 10-12 (six initial sets), all six cases."""
    result = hooke_jeeves_result(example, curve, initial)
    assert result.feasible, result.violations
    assert result.total_time <= thesis_total
    assert result.optimizer.cycles > 0 and result.optimizer.evaluations > 0


# Example 2, parabolic: the problem has two local minima, T = 8.6014 s and T = 8.6355 s, with
# infeasible intervals between them (test_two_local_minima_in_example2_parabolic). From set 1
# SLSQP converges to the upper one, and the pattern search ends in the lower basin, which SLSQP
# refines to 8.6014 s.
TWO_BASINS = "ex2-parabolic-3-3"


# The hybrid (a pattern search again, then SLSQP) on every Example 1 case and on each curve's
# first and third Example 2 sets (the two-basin case among them); the other Example 2 sets
# check SLSQP against the pattern search alone (the hybrid repeats the whole search: about
# 2.5 s a case).
HYBRID = {i for i in IDS if i.startswith("ex1-")} | {IDS[9 + 6 * c + k] for c in range(3)
                                                     for k in (0, 2)}


@pytest.mark.parametrize("example,curve,initial,thesis_total", CASES, ids=IDS)
def test_gradient_no_worse_than_hooke_jeeves(example, curve, initial, thesis_total, request):
    hj = hooke_jeeves_result(example, curve, initial)
    grad = plan(problem_for(example, curve), method="slsqp", initial=initial)
    assert grad.feasible, grad.violations
    assert grad.total_time <= thesis_total
    assert grad.total_time <= hj.total_time + 1e-9
    if request.node.callspec.id not in HYBRID:
        return
    refined = plan(problem_for(example, curve), method="hooke-jeeves+slsqp", initial=initial)
    assert refined.feasible
    assert refined.total_time <= hj.total_time + 1e-9
    if TWO_BASINS in request.node.name:
        assert grad.total_time == pytest.approx(8.6355, abs=1e-3)
        assert refined.total_time == pytest.approx(8.6014, abs=1e-3)
    else:
        assert refined.total_time <= grad.total_time + 1e-6


def test_two_local_minima_in_example2_parabolic():
    """The straight segment between the two optima leaves the feasible set: two basins."""
    problem = problem_for(2, "parabolic")
    upper = plan(problem, method="slsqp", initial=EX2_INITIAL[0]).intervals
    lower = plan(problem, method="hooke-jeeves+slsqp", initial=EX2_INITIAL[0]).intervals
    assert np.sum(upper) == pytest.approx(8.6355, abs=1e-3)
    assert np.sum(lower) == pytest.approx(8.6014, abs=1e-3)
    ev = problem.evaluator()
    assert ev.violation(upper) == 0 and ev.violation(lower) == 0
    middle = [ev.violation((1 - a) * upper + a * lower) for a in (0.25, 0.5, 0.75)]
    assert min(middle) > 0.01


def test_refined_hooke_jeeves_is_no_worse_than_either():
    problem = problem_for(1, "bezier")
    hj = hooke_jeeves_result(1, "bezier", [7.0] * 8)
    both = plan(problem, method="hooke-jeeves+slsqp", initial=7.0)
    assert both.feasible
    assert both.total_time <= hj.total_time
    assert both.optimizer.hooke_jeeves_total == pytest.approx(hj.total_time)


def test_optimum_is_on_the_acceleration_limit_of_joint_2():
    """Like the thesis's optimum (Table 6), ours is held by joint 2's 70 deg/s^2."""
    result = plan(problem_for(1, "bezier"), method="slsqp", initial=7.0)
    acc = result.constraint_table()["acceleration"]
    assert max(acc["max"][1], -acc["min"][1]) == pytest.approx(70.0, rel=1e-4)


def test_tight_torque_limits_bind_at_the_optimum():
    """The thesis's torque limits never bind; tight ones do, and the optimum respects them."""
    limits = dict(LIMITS, torque=[(-0.4, 0.4), (-0.1, 0.1)])
    problem = make_problem(EX1_POINTS, curve="bezier", limits=limits)
    free = plan(problem_for(1, "bezier"), method="slsqp", initial=7.0)
    tight = plan(problem, method="slsqp", initial=7.0)
    assert tight.feasible, tight.violations
    assert tight.total_time > free.total_time + 0.05
    tq = tight.constraint_table()["torque"]
    worst = max(max(tq["max"][j] / 0.4 if j == 0 else tq["max"][j] / 0.1,
                    -tq["min"][j] / 0.4 if j == 0 else -tq["min"][j] / 0.1) for j in range(2))
    assert worst == pytest.approx(1.0, abs=0.005)
    hj = plan(problem, method="hooke-jeeves", initial=7.0)
    assert hj.feasible
    assert tight.total_time <= hj.total_time + 1e-9


def test_thesis_table9_typo_parabolic_knot_8():
    """Table 9 prints joint 2 of parabolic knot 8 as 38.80 deg; FK of (24.41, 38.80) misses the
    printed knot (0.673, 0.657) by 7.7 mm, while 39.80 deg lands on it: a typo for 39.80."""
    problem = problem_for(2, "parabolic")
    ours = np.degrees(problem.joint_knots[7])
    assert ours[0] == pytest.approx(T9["parabolic"][7][0], abs=0.05)
    assert ours[1] == pytest.approx(39.80, abs=0.1)
    assert abs(ours[1] - T9["parabolic"][7][1]) > 0.9


def test_check_reports_violations_and_feasibility():
    problem = problem_for(1, "bezier")
    slow = check(problem, [2.0] * 8)
    assert slow.feasible and slow.violations == []
    fast = check(problem, [0.5] * 8)
    assert not fast.feasible
    assert any("acceleration of joint2" in v for v in fast.violations)


def test_infeasible_start_is_repaired_by_the_starting_point_algorithm():
    problem = problem_for(1, "bezier")
    result = plan(problem, method="hooke-jeeves", initial=0.5)
    assert result.optimizer.start_feasible is False
    assert result.feasible
    assert result.total_time < 6.105


def test_result_json_has_the_contract_keys():
    result = plan(problem_for(1, "bspline"), method="slsqp", initial=7.0)
    data = result.to_dict()
    for key in ("total_time", "intervals", "feasible", "cartesian_knots", "joint_knots_deg",
                "constraints", "optimizer"):
        assert key in data
    assert data["total_time"] == pytest.approx(sum(data["intervals"]))
    for name in ("position", "velocity", "acceleration", "jerk", "torque"):
        c = data["constraints"][name]
        assert set(c) == {"min", "max", "lower", "upper"}
        assert len(c["min"]) == 2
    assert data["constraints"]["velocity"]["upper"] == [200.0, 150.0]
    assert data["constraints"]["tip_acceleration"]["upper"] == pytest.approx(19.62)
    assert set(data["optimizer"]) >= {"method", "initial", "cycles", "evaluations", "seconds"}
    assert data["joint_knots_deg"][0] == pytest.approx([128.62, 38.74], abs=0.01)


def test_goal_on_total_time_stops_the_search_there():
    """Goal programming: with a goal of 6.5 s the pattern search stops once T <= 6.5 s."""
    problem = problem_for(1, "bezier")
    free = hooke_jeeves_result(1, "bezier", [7.0] * 8)
    goal = plan(problem, method="hooke-jeeves", initial=7.0, goal=6.5)
    assert goal.feasible
    assert free.total_time < goal.total_time <= 6.5
    assert goal.optimizer.evaluations < free.optimizer.evaluations
