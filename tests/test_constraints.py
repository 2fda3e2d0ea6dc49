"""Constraint evaluation (thesis §4.3) against the thesis's tables and dense sampling."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robopath.constraints import ConstraintEvaluator, Limits, interval_lower_bounds
from robopath.spline import JointSpline

from conftest import make_problem
from thesis_data import EX1_POINTS, EX2_FINAL, EX2_POINTS, H_MIN_BEZIER, T2, T6, T8

DEG = np.degrees


def _relative_excess(ev) -> float:
    """Largest excess over any limit, relative to the limit."""
    worst = 0.0
    for v in ev.values.values():
        with np.errstate(invalid="ignore", divide="ignore"):
            up = np.where(np.isfinite(v.upper), (v.max - v.upper) / np.abs(v.upper), -np.inf)
            worst = max(worst, float(np.max(up)))
            if v.min is not None:
                low = np.where(np.isfinite(v.lower), (v.lower - v.min) / np.abs(v.lower), -np.inf)
                worst = max(worst, float(np.max(low)))
    return worst


CASES = [("ex1", c, T6[c]) for c in ("bezier", "bspline", "parabolic")] + \
    [("ex2", c, final) for c in ("bezier", "bspline", "parabolic") for final, _ in EX2_FINAL[c]]


def thesis_problem(example: str, curve: str):
    """The thesis's knots: Bezier and B-spline computed on its control points (Tables 2 and 8
    print them rounded to 1 mm, and the jerk is sensitive enough that the rounded knots push the
    thesis's own optima up to 3 % over the jerk limit), parabolic as printed."""
    if curve == "parabolic":
        return make_problem(T2[curve] if example == "ex1" else T8[curve])
    return make_problem(EX1_POINTS if example == "ex1" else EX2_POINTS, curve=curve)


@pytest.mark.parametrize("example,curve,h", CASES,
                         ids=[f"{e}-{c}-{i}" for i, (e, c, _) in enumerate(CASES)])
def test_thesis_optima_are_feasible_up_to_rounding(example, curve, h):
    """Table 6 and Tables 10-12 on the thesis's knots: no limit exceeded by more than 1 %."""
    ev = thesis_problem(example, curve).recheck_evaluator().evaluate(np.array(h))
    assert _relative_excess(ev) < 0.01, ev.violations()


def test_printed_rounded_knots_push_thesis_optima_over_the_jerk_limit():
    """The reason the test above computes the Bezier/B-spline knots: on the printed (rounded)
    Table 8 knots, Table 10's optimum of set 3 breaks the jerk limit by more than 2 %."""
    ev = make_problem(T8["bezier"]).recheck_evaluator().evaluate(np.array(EX2_FINAL["bezier"][2][0]))
    assert _relative_excess(ev) > 0.02
    exact = thesis_problem("ex2", "bezier").recheck_evaluator().evaluate(
        np.array(EX2_FINAL["bezier"][2][0]))
    assert _relative_excess(exact) < 0.001


@pytest.mark.parametrize("curve", ["bezier", "bspline", "parabolic"])
def test_table6_active_constraint_is_joint2_acceleration(curve):
    """The thesis's optimum sits on joint 2's acceleration limit (70 deg/s^2) to 1 %."""
    ev = thesis_problem("ex1", curve).evaluator().evaluate(np.array(T6[curve]))
    acc = ev.values["acceleration"]
    extreme = max(DEG(acc.max[1]), -DEG(acc.min[1]))
    assert extreme == pytest.approx(70.0, rel=0.01)


@pytest.mark.parametrize("curve", ["bezier", "bspline", "parabolic"])
def test_thesis_torque_limits_never_bind(curve):
    """At the thesis's optima the torques stay far below Table 4's 20 / 10 N m."""
    tq = thesis_problem("ex1", curve).evaluator().evaluate(np.array(T6[curve])).values["torque"]
    assert np.max(np.abs(np.concatenate([tq.min, tq.max]))) < 2.0  # N m, vs limits 20 and 10


def test_lower_bound_eq_4_17_matches_thesis():
    problem = make_problem(EX1_POINTS, curve="bezier")
    np.testing.assert_allclose(problem.lower_bounds, H_MIN_BEZIER, atol=0.005)
    assert problem.lower_bounds == pytest.approx(interval_lower_bounds(problem.joint_knots,
                                                                       problem.limits))


@pytest.fixture(scope="module")
def bezier():
    return make_problem(EX1_POINTS, curve="bezier")


intervals = st.lists(st.floats(0.3, 3.0), min_size=8, max_size=8).map(np.array)


@settings(max_examples=40, deadline=None)
@given(intervals)
def test_exact_kinematic_extremes_match_dense_sampling(bezier, h):
    ev = bezier.evaluator().evaluate(h)
    sp = JointSpline.fit(bezier.joint_knots, h)
    t = np.union1d(np.linspace(0, sp.duration, 20001), sp.times)  # the knots are on the grid
    for order, name in enumerate(("position", "velocity", "acceleration")):
        vals = sp(t, order)
        v = ev.values[name]
        # Exact extremes bound the samples and are reached to sampling precision.
        assert np.all(vals.max(0) <= v.max + 1e-9)
        assert np.all(vals.min(0) >= v.min - 1e-9)
        span = vals.max(0) - vals.min(0)
        np.testing.assert_allclose(vals.max(0), v.max, atol=1e-5 * span.max() + 1e-9)
        np.testing.assert_allclose(vals.min(0), v.min, atol=1e-5 * span.max() + 1e-9)
    jerk = ev.values["jerk"]
    np.testing.assert_allclose(jerk.max, sp.jerk.max(0))
    np.testing.assert_allclose(jerk.min, sp.jerk.min(0))


@settings(max_examples=40, deadline=None)
@given(intervals)
def test_fast_violation_agrees_with_full_evaluation(bezier, h):
    ev = bezier.evaluator()
    full = ev.evaluate(h)
    fast = ev.violation(h)
    assert (fast == 0) == full.feasible
    kinematic = sum(float(np.sum(full.values[n].relative_excess))
                    for n in ("velocity", "acceleration", "jerk"))
    if kinematic > 0:
        assert fast >= kinematic - 1e-12


@pytest.mark.parametrize("h", [np.array(T6["bezier"]), np.array(T6["bezier"]) * 0.6])
def test_torque_and_tip_extremes_within_0_1_percent_of_dense(bezier, h):
    """Sampled + refined torque/tip extremes vs 4000 samples per span."""
    ev = bezier.evaluator().evaluate(h)
    sp = JointSpline.fit(bezier.joint_knots, h)
    t = sp.sample_times(4000)
    q, v, a = sp.state(t)
    tau = bezier.robot.torques(q, v, a)
    acc = bezier.robot.tip_acceleration(q, v, a, method="closed-form")
    tip = np.hypot(acc[:, 0], acc[:, 1])
    tq = ev.values["torque"]
    scale = np.abs(tau).max(0)  # per joint: 0.1 % of each joint's own peak
    np.testing.assert_array_less(np.abs(tq.max - tau.max(0)), 1e-3 * scale)
    np.testing.assert_array_less(np.abs(tq.min - tau.min(0)), 1e-3 * scale)
    assert ev.values["tip_acceleration"].max[0] == pytest.approx(tip.max(), rel=1e-3)


def test_margins_signs_and_violation_lines(bezier):
    h = np.array(T6["bezier"]) * 0.9  # too fast: acceleration and jerk limits break
    ev = bezier.evaluator().evaluate(h)
    assert not ev.feasible
    assert ev.values["acceleration"].margin[1] < 0
    assert any(line.startswith("acceleration joint 2") for line in ev.violations())
    ok = bezier.evaluator().evaluate(np.array(T6["bezier"]) * 1.2)
    assert ok.feasible and ok.violation == 0
    assert np.all(ok.values["velocity"].margin > 0)


def test_margin_vector_is_nonnegative_exactly_when_grid_feasible(bezier):
    ev = bezier.evaluator()
    good = np.array(T6["bezier"]) * 1.1
    bad = np.array(T6["bezier"]) * 0.9
    assert ev.margin_vector(good).min() > 0
    assert ev.margin_vector(bad).min() < 0


def test_unconstrained_limits_report_infinite_bounds():
    knots = np.radians([[0, 0], [30, 20], [60, 10]])
    ev = ConstraintEvaluator(knots, Limits(velocity=((-1.0, 1.0), None))).evaluate([1.0, 1.0])
    vel = ev.values["velocity"]
    assert np.isfinite(vel.upper[0]) and np.isinf(vel.upper[1])
    assert vel.margin[1] == np.inf
    assert "torque" not in ev.values  # no robot, no dynamics


def test_limits_validate_pairs():
    with pytest.raises(ValueError, match="limits.jerk"):
        Limits(jerk=((1.0, -1.0), None))


@settings(max_examples=30, deadline=None)
@given(st.lists(intervals, min_size=1, max_size=6))
def test_batched_violations_equal_single_ones(bezier, hs):
    ev = bezier.evaluator()
    H = np.array(hs)
    single = np.array([ev.violation(h) for h in H])
    np.testing.assert_array_equal(ev.violation_batch(H), single)
    screened = ev.screen_batch(H)
    np.testing.assert_array_equal(np.isnan(screened), [
        all(np.all(ev.evaluate(h).values[n].margin >= 0) for n in ("velocity", "acceleration",
                                                                     "jerk")) for h in H])
    known = ~np.isnan(screened)
    np.testing.assert_array_equal(screened[known], single[known])


def test_one_sided_limits_with_a_zero_bound():
    """A bound of exactly 0 (e.g. joint 2 kept on the negative elbow) is scaled by the other."""
    limits = {"position": [(-240, 240), (-170, 0)], "velocity": [(-200, 200), (-150, 150)],
              "acceleration": [(-90, 90), (-70, 70)], "jerk": [(-60, 60), (-60, 60)],
              "torque": [(-20, 20), (-10, 0.5)], "tip_acceleration": 19.62}
    problem = make_problem(EX1_POINTS, curve="bezier", limits=limits, elbow="negative")
    ev = problem.evaluator()
    h = np.array(T6["bezier"]) * 1.2
    m = ev.margin_vector(h)
    assert np.all(np.isfinite(m))
    assert ev.violation(h) == 0 and ev.evaluate(h).feasible
    from robopath.planner import plan

    grad = plan(problem, method="slsqp", initial=7.0)
    assert grad.feasible and grad.total_time < 6.0  # not stuck at the uniform start (13.3 s)
