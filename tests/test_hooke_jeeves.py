"""Tests of the modified Hooke–Jeeves pattern search (robopath.hooke_jeeves) on analytic
problems with known optima."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robopath.exceptions import OptimizerError
from robopath.optimize.hooke_jeeves import HookeJeevesResult, hooke_jeeves


def _x1x2_violation(x):
    """x1 * x2 >= 1."""
    return max(0.0, 1.0 - x[0] * x[1])


def _inverse_square_violation(c):
    """sum(1 / x_i^2) <= c, like a velocity limit on the time intervals h_i."""
    return lambda x: max(0.0, float(np.sum(1.0 / x**2)) - c)


# -- unconstrained problems -----------------------------------------------------------------

def test_convex_quadratic_reaches_its_minimum():
    a = np.array([[3.0, 1.0], [1.0, 2.0]])
    b = np.array([1.0, -2.0])
    x_star = np.linalg.solve(a, b)  # (0.8, -1.4), f* = -1.8

    result = hooke_jeeves(lambda x: 0.5 * x @ a @ x - b @ x, [3.0, -4.0], tolerance=1e-6)

    assert isinstance(result, HookeJeevesResult)
    np.testing.assert_allclose(result.x, x_star, atol=1e-5)
    assert result.fun == pytest.approx(-1.8, abs=1e-9)
    assert result.feasible and result.start_feasible
    assert result.violation == 0.0
    assert result.escapes == 0  # an interior optimum never triggers the escape algorithm
    assert result.message.startswith("converged")
    assert result.cycles == len(result.history) > 0
    assert np.all(np.diff(result.history) < 0)  # every cycle strictly improves the base
    assert result.history[-1] == result.fun


def test_rosenbrock_from_the_classical_start():
    def rosenbrock(x):
        return 100.0 * (x[1] - x[0] ** 2) ** 2 + (1.0 - x[0]) ** 2

    result = hooke_jeeves(rosenbrock, [-1.2, 1.0], tolerance=1e-6, max_evaluations=20000)

    assert np.linalg.norm(result.x - [1.0, 1.0]) < 0.05
    assert result.fun < 1e-6
    assert result.message.startswith("converged")
    assert 0 < result.evaluations < 20000


def test_nan_objective_counts_as_worst():
    def f(x):
        return math.nan if x[0] < 0.5 else (x[0] - 1.0) ** 2

    result = hooke_jeeves(f, [3.0], step=1.0, tolerance=1e-6)
    assert result.x[0] == pytest.approx(1.0, abs=1e-5)


# -- the escape algorithm on a boundary optimum --------------------------------------------

@pytest.mark.parametrize("x0", [[0.5, 4.0], [4.0, 0.5], [2.0, 1.0], [3.0, 3.0]])
def test_escape_leaves_the_constraint_boundary(x0):
    """min x1 + x2 s.t. x1 x2 >= 1: optimum (1, 1), f = 2, on the constraint's boundary."""
    def objective(x):
        return x[0] + x[1]

    stuck = hooke_jeeves(objective, x0, violation=_x1x2_violation, lower=1e-3, escape=False)
    # escape_depth=None: the thorough escape (its searches run down to the tolerance).
    freed = hooke_jeeves(objective, x0, violation=_x1x2_violation, lower=1e-3, escape=True,
                         escape_depth=None)

    for result in (stuck, freed):
        assert result.feasible
        assert result.x[0] * result.x[1] >= 1.0
    assert stuck.escapes == 0
    assert freed.fun <= stuck.fun
    assert freed.fun <= 2.0 + 0.01
    np.testing.assert_allclose(freed.x, [1.0, 1.0], atol=0.05)


def test_classical_search_gets_stuck_where_escape_does_not():
    def objective(x):
        return x[0] + x[1]

    stuck = hooke_jeeves(objective, [0.5, 4.0], violation=_x1x2_violation, escape=False)
    freed = hooke_jeeves(objective, [0.5, 4.0], violation=_x1x2_violation, escape_depth=None)

    assert stuck.fun > 3.0  # stuck on the hyperbola at (0.3125, 3.2)
    assert stuck.x[0] * stuck.x[1] == pytest.approx(1.0, abs=0.01)
    assert freed.escapes >= 1
    assert freed.fun == pytest.approx(2.0, abs=0.002)
    assert len(freed.history) == freed.cycles
    assert np.all(np.diff(freed.history) < 0)


def test_escape_with_a_shuffled_variable_order():
    result = hooke_jeeves(lambda x: x[0] + x[1], [4.0, 0.5], violation=_x1x2_violation,
                          rng=np.random.default_rng(7))
    assert result.feasible
    assert result.fun <= 2.01
    again = hooke_jeeves(lambda x: x[0] + x[1], [4.0, 0.5], violation=_x1x2_violation, rng=7)
    assert again.fun <= 2.01


# -- a trajectory-like problem: linear objective, inverse-square constraint ----------------

@pytest.mark.parametrize(
    "n, c, x0, start_feasible",
    [
        (3, 3.0, [2.0, 3.0, 4.0], True),
        (3, 3.0, [0.3, 0.5, 0.4], False),  # starting-point algorithm
        (3, 3.0, [0.8, 0.9, 0.7], False),
        (5, 2.0, [0.5, 0.5, 0.6, 0.7, 0.8], False),
    ],
)
def test_sum_subject_to_inverse_squares(n, c, x0, start_feasible):
    """min sum(x) s.t. sum(1/x_i^2) <= c: by symmetry x_i = sqrt(n/c), T = n sqrt(n/c)."""
    x_opt = math.sqrt(n / c)
    t_opt = n * x_opt

    result = hooke_jeeves(np.sum, x0, violation=_inverse_square_violation(c), lower=0.05,
                          escape_depth=None)

    assert result.start_feasible is start_feasible
    assert result.feasible
    assert result.violation == 0.0
    assert np.sum(1.0 / result.x**2) <= c
    assert result.fun == pytest.approx(t_opt, rel=0.01)
    np.testing.assert_allclose(result.x, x_opt, rtol=0.06)
    assert result.message.startswith("converged")


def test_starting_point_algorithm_history_reaches_feasibility_then_improves():
    c = 3.0
    result = hooke_jeeves(np.sum, [0.3, 0.5, 0.4], violation=_inverse_square_violation(c),
                          lower=0.05)
    history = np.array(result.history)
    # outside the constraints the intervals must grow (the objective rises) to get inside ...
    assert history[0] > 1.2
    peak = int(np.argmax(history))
    assert peak > 0
    # ... and once inside, every cycle lowers the objective
    assert np.all(np.diff(history[peak:]) < 0)
    assert result.fun == pytest.approx(3.0, rel=0.01)


def test_infeasible_problem_is_reported():
    def violation(x):  # never 0, smallest at (3, 0)
        return 1.0 + (x[0] - 3.0) ** 2 + x[1] ** 2

    result = hooke_jeeves(lambda x: x[0] ** 2 + x[1] ** 2, [1.0, 1.0], violation=violation)

    assert not result.feasible
    assert not result.start_feasible
    assert result.violation == pytest.approx(1.0, abs=1e-5)
    np.testing.assert_allclose(result.x, [3.0, 0.0], atol=2e-3)
    assert "no feasible point" in result.message
    assert result.escapes == 0


# -- bounds --------------------------------------------------------------------------------

def test_lower_bounds_are_respected():
    result = hooke_jeeves(np.sum, [3.0, 3.0], lower=[0.5, 0.7])
    np.testing.assert_array_equal(result.x, [0.5, 0.7])
    assert result.fun == pytest.approx(1.2)


def test_start_outside_the_bounds_is_clipped():
    seen = []

    def objective(x):
        seen.append(x.copy())
        return float(np.sum(x))

    result = hooke_jeeves(objective, [0.0, 9.0], lower=[0.5, 0.7], upper=[2.0, 2.0])
    np.testing.assert_array_equal(seen[0], [0.5, 2.0])
    np.testing.assert_array_equal(result.x, [0.5, 0.7])
    assert all(np.all(p >= [0.5, 0.7]) and np.all(p <= 2.0) for p in seen)


def test_upper_bounds_are_respected():
    result = hooke_jeeves(lambda x: -float(np.sum(x)), [0.0, 0.0], step=0.3, upper=[1.0, 2.0])
    np.testing.assert_array_equal(result.x, [1.0, 2.0])


# -- goal programming ------------------------------------------------------------------------

def _quadratic(x):
    return (x[0] - 1.0) ** 2 + (x[1] + 2.0) ** 2


def test_unreachable_goal_changes_nothing():
    """When f > goal everywhere, the deviation f - goal orders points exactly as f does."""
    plain = hooke_jeeves(_quadratic, [3.0, 4.0])
    with_goal = hooke_jeeves(_quadratic, [3.0, 4.0], goal=-1.0)

    np.testing.assert_array_equal(with_goal.x, plain.x)
    assert with_goal.evaluations == plain.evaluations
    assert with_goal.cycles == plain.cycles
    assert with_goal.history == plain.history


def test_reachable_goal_stops_the_search_there():
    """Points that meet the goal all have deviation 0: the search does not go beyond it."""
    plain = hooke_jeeves(_quadratic, [3.0, 4.0])
    with_goal = hooke_jeeves(_quadratic, [3.0, 4.0], goal=1.0)

    assert with_goal.fun <= 1.0
    assert with_goal.fun > 10 * plain.fun + 0.1  # stopped well short of the minimum f = 0
    assert with_goal.evaluations < plain.evaluations


# -- counting and memoisation ---------------------------------------------------------------

def test_each_distinct_point_is_evaluated_once():
    calls = {"objective": 0, "violation": 0}
    order = []
    points = set()

    def objective(x):
        calls["objective"] += 1
        order.append("f")
        points.add(tuple(x))
        return float(x[0] + x[1])

    def violation(x):
        calls["violation"] += 1
        order.append("v")
        return _x1x2_violation(x)

    result = hooke_jeeves(objective, [0.5, 4.0], violation=violation)

    assert result.evaluations > 0 and result.cycles > 0
    assert calls["violation"] == result.evaluations
    assert calls["objective"] == result.objective_evaluations == len(points)
    assert result.objective_evaluations > result.evaluations  # lazy constraint checks
    assert order[:2] == ["v", "f"]  # the start: constraints are checked before the objective


def test_unconstrained_counting_objective():
    calls = []

    def objective(x):
        calls.append(tuple(x))
        return float(np.sum((x - 0.25) ** 2))

    result = hooke_jeeves(objective, [2.0, -1.0, 0.5])
    assert len(calls) == result.evaluations == len(set(calls))
    assert result.cycles > 0


def test_max_evaluations_stops_the_search():
    result = hooke_jeeves(np.sum, [2.0, 3.0, 4.0, 2.0, 6.0],
                          violation=_inverse_square_violation(2.0), lower=0.05,
                          max_evaluations=150)
    assert result.evaluations == 150
    assert result.feasible
    assert result.fun < 17.0  # better than the start
    assert "max_evaluations" in result.message


def test_max_evaluations_before_feasibility():
    result = hooke_jeeves(np.sum, [0.2] * 5, violation=_inverse_square_violation(2.0),
                          lower=0.05, max_evaluations=30)
    assert not result.feasible
    assert result.evaluations == 30
    assert "before a feasible point" in result.message


# -- settings ------------------------------------------------------------------------------

@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"step": 0.0}, "step"),
        ({"step": -1.0}, "step"),
        ({"step": [1.0, 2.0, 3.0]}, "step"),
        ({"step": [1.0, math.nan]}, "step"),
        ({"tolerance": 0.0}, "tolerance"),
        ({"tolerance": -1e-3}, "tolerance"),
        ({"tolerance": math.inf}, "tolerance"),
        ({"acceleration": 0.5}, "acceleration"),
        ({"reduction": 1.0}, "reduction"),
        ({"reduction": 0.0}, "reduction"),
        ({"lower": [0.0, 0.0, 0.0]}, "lower"),
        ({"upper": [1.0]}, "upper"),
        ({"lower": [2.0, 0.0], "upper": [1.0, 1.0]}, "lower"),
        ({"escape_step": 0.0}, "escape_step"),
        ({"max_evaluations": 0}, "max_evaluations"),
        ({"escape_scales": ()}, "escape_scales"),
        ({"escape_scales": (1.0, -0.5)}, "escape_scales"),
        ({"escape_depth": -1}, "escape_depth"),
        ({"escape_evaluations": 0}, "escape_evaluations"),
        ({"max_evaluations": 2.5}, "max_evaluations"),
        ({"goal": math.nan}, "goal"),
        ({"violation": 3.0}, "violation"),
    ],
)
def test_bad_settings_raise(kwargs, name):
    with pytest.raises(OptimizerError, match=name) as info:
        hooke_jeeves(np.sum, [1.0, 1.0], **kwargs)
    assert info.value.value is not None or name == "goal"


@pytest.mark.parametrize("x0", [[], [[1.0, 2.0]], [1.0, math.inf], "ab"])
def test_bad_start_raises(x0):
    with pytest.raises(OptimizerError, match="x0"):
        hooke_jeeves(np.sum, x0)


def test_objective_must_be_callable():
    with pytest.raises(OptimizerError, match="objective"):
        hooke_jeeves(None, [1.0])


def test_negative_violation_raises():
    with pytest.raises(OptimizerError, match="violation"):
        hooke_jeeves(np.sum, [1.0], violation=lambda x: -1.0)


# -- property: random convex quadratics -----------------------------------------------------

@settings(max_examples=40, deadline=None)
@given(n=st.integers(2, 4), seed=st.integers(0, 2**32 - 1))
def test_random_convex_quadratics_reach_the_minimiser(n, seed):
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    a = q @ np.diag(rng.uniform(1.0, 10.0, size=n)) @ q.T
    x_star = rng.uniform(-3.0, 3.0, size=n)
    x0 = rng.uniform(-3.0, 3.0, size=n)

    result = hooke_jeeves(lambda x: float((x - x_star) @ a @ (x - x_star)), x0, step=0.5,
                          tolerance=1e-6)

    assert result.message.startswith("converged")
    assert np.linalg.norm(result.x - x_star) < 1e-3
    assert np.all(np.diff(result.history) < 0)


def test_batched_prefetch_makes_the_same_search():
    """With violation_batch (NaN rows left to violation) the search visits the same points."""
    calls = {"batch": 0}

    def batch(X):
        calls["batch"] += 1
        out = np.array([_inverse_square_violation(3.0)(x) for x in X])
        out[out == 0] = np.nan  # feasible rows: left to the single-point path
        return out

    plain = hooke_jeeves(np.sum, [2.0, 3.0, 4.0], violation=_inverse_square_violation(3.0),
                         lower=0.05)
    batched = hooke_jeeves(np.sum, [2.0, 3.0, 4.0], violation=_inverse_square_violation(3.0),
                           violation_batch=batch, lower=0.05)
    assert calls["batch"] > 0
    np.testing.assert_array_equal(plain.x, batched.x)
    assert plain.cycles == batched.cycles and plain.escapes == batched.escapes
    assert plain.history == batched.history
