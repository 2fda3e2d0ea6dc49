"""Long paths: the screened sparse programme (#23 item 1).

Independent references, computed here:

1. :meth:`SparseTiming.screened` against the whole programme: each kept row's value and
   Jacobian entries equal the whole's, and the Hessian of ``lam^T g`` over the kept rows equals
   the whole's with the dropped rows' multipliers at zero (every row kind, clamped and at rest,
   with torque, tip acceleration and tip speed rows);
2. :func:`solve_screened` against IPOPT on the whole programme from the same start: the same
   T to 1e-6, and every row of the whole programme held at its result (evaluated here);
3. a 257-knot plan: the T of the code before screening (the whole programme from the same
   start, 5.738028616216836 s, measured 2026-12-24) in fewer iterations.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import sparse

from robopath.optimize import ipopt
from robopath.optimize.programme import SparseTiming
from robopath.planner import plan
from test_sparse import TIP_SPEED, problem_of

CASES = [("clamped", 0.0), ("rest", 2.5)]


def matrices(nlp: SparseTiming, x: np.ndarray, lam: np.ndarray):
    g, vals = nlp.evaluate(x)
    jac = sparse.csc_matrix((vals, (nlp.rows, nlp.cols)), shape=(nlp.ng, nlp.nx)).toarray()
    hv = nlp.hessian(x, lam)
    hess = sparse.csc_matrix((hv, (nlp.hess_rows, nlp.hess_cols)), shape=(nlp.nx, nlp.nx))
    return g, jac, hess.toarray()


@pytest.mark.parametrize("boundary, payload", CASES)
def test_screened_rows_are_the_whole_programmes(boundary, payload):
    problem = problem_of(samples=7, payload=payload, boundary=boundary, tip_speed=TIP_SPEED)
    whole = SparseTiming(problem.evaluator())
    rng = np.random.default_rng(3)
    x = whole.point(np.full(whole.m, 0.7)) * (1 + 0.05 * rng.standard_normal(whole.nx))
    x[:whole.m] = np.abs(x[:whole.m])
    keep = rng.random(whole.ng) < 0.4
    sub = whole.screened(keep)
    kept = np.flatnonzero(keep | (np.arange(whole.ng) < whole.n_eq))
    assert sub.ng == len(kept) and sub.n_eq == whole.n_eq
    assert sub.screened_out == whole.ng - len(kept) > 0
    kinds = {b["kind"] for b in sub.blocks}
    assert kinds == {"spline", "exact", "sampled"}
    assert 0 < len(sub.grid_used) < len(whole.grid_span)
    lam = rng.standard_normal(whole.ng)
    lam_sub = lam[kept]
    g, jac, hess = matrices(whole, x, np.where(np.isin(np.arange(whole.ng), kept), lam, 0.0))
    gs, jacs, hesss = matrices(sub, x, lam_sub)
    np.testing.assert_array_equal(gs, g[kept])
    np.testing.assert_allclose(jacs, jac[kept], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(hesss, hess, rtol=1e-10, atol=1e-10)
    np.testing.assert_array_equal(sub.lbg, whole.lbg[kept])
    np.testing.assert_array_equal(sub.ubg, whole.ubg[kept])
    # near(): within the margin of a bound or beyond it, and the jerk's rows always.
    near = whole.near(g, 0.5)
    jerk = np.concatenate([b["rows"] for b in whole.blocks
                           if b["kind"] == "exact" and b["family"].name == "jerk"])
    assert near[jerk].all() and near[:whole.n_eq].all()
    others = np.setdiff1d(np.arange(whole.n_eq, whole.ng), jerk)
    close = (g[others] > whole.ubg[others] - 0.5) | (g[others] < whole.lbg[others] + 0.5)
    np.testing.assert_array_equal(near[others], close)


def test_screened_solve_holds_every_row_and_finds_the_whole_optimum():
    problem = problem_of(samples=33, tip_speed=TIP_SPEED)
    nlp = SparseTiming(problem.evaluator())
    nlp.lbx[:nlp.m] = np.maximum(nlp.lbx[:nlp.m], problem.lower_bounds)
    x0 = nlp.point(np.full(nlp.m, 6.0 / nlp.m) * 1.5)
    whole = ipopt.solve(nlp, x0, max_iterations=300)
    screened = ipopt.solve_screened(nlp, x0, max_iterations=300, screen_at=x0)
    unscreened = ipopt.solve_screened(nlp, x0, max_iterations=300)
    assert unscreened["screened_out"] == 0 and unscreened["solves"] == 1
    assert whole["status"] == screened["status"] == "Solve_Succeeded"
    assert screened["screened_out"] > 0.3 * (nlp.ng - nlp.n_eq)
    T = float(np.sum(screened["x"][:nlp.m]))
    assert T == pytest.approx(float(np.sum(whole["x"][:nlp.m])), abs=1e-6)
    g, _ = nlp.evaluate(screened["x"])
    assert np.all(g <= nlp.ubg + 1e-8) and np.all(g >= nlp.lbg - 1e-8)
    assert nlp.violation(g) <= 1e-8


def test_a_long_plan_screens_its_rows_and_keeps_its_T():
    """257 knots of Example 1: the rows far from their bounds at the scaled start left out (a
    message says how many), one solve, and the T of the whole programme (5.738028616216836 s,
    36 iterations before screening) in fewer iterations."""
    problem = problem_of(samples=257)
    result = plan(problem, method="ipopt")
    assert result.feasible
    assert result.total_time == pytest.approx(5.738028616216836, abs=1e-6)
    message = result.optimizer.message
    assert "of the 4865 inequality rows were far from their bounds and checked at the result " \
           "only" in message and "solves" not in message
    assert result.optimizer.iterations <= 36


def test_rows_added_round_by_round_and_the_shared_cap():
    """Screened at a start stretched ten times (almost every row looks far from its bound),
    IPOPT must add rows and solve again: the result holds every row and has the whole
    programme's T. With the iterations used up while a left-out row is broken, the run is
    never reported as converged."""
    problem = problem_of(samples=33, tip_speed=0.15)
    nlp = SparseTiming(problem.evaluator())
    nlp.lbx[:nlp.m] = np.maximum(nlp.lbx[:nlp.m], problem.lower_bounds)
    h = np.full(nlp.m, 6.0 / nlp.m)
    x0 = nlp.point(h * 1.5)
    whole = ipopt.solve(nlp, x0, max_iterations=300)
    res = ipopt.solve_screened(nlp, x0, max_iterations=600, screen_at=nlp.point(h * 10))
    assert res["solves"] > 1 and res["status"] == "Solve_Succeeded"
    g, _ = nlp.evaluate(res["x"])
    assert nlp.violation(g) <= 1e-8
    assert float(np.sum(res["x"][:nlp.m])) == pytest.approx(float(np.sum(whole["x"][:nlp.m])),
                                                          abs=1e-6)
    first = ipopt.solve(nlp.screened(nlp.near(nlp.evaluate(nlp.point(h * 10))[0], 0.5)), x0,
                        max_iterations=300)
    capped = ipopt.solve_screened(nlp, x0, max_iterations=first["iterations"],
                                  screen_at=nlp.point(h * 10))
    g, _ = nlp.evaluate(capped["x"])
    assert nlp.violation(g) > 1e-3                          # a left-out row is broken there
    assert capped["solves"] == 1 and capped["status"] == "Maximum_Iterations_Exceeded"
