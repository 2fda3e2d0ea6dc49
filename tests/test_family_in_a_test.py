"""An exact constraint family defined only here gets rows in SLSQP and IPOPT, a place in the
batched check, the table, the JSON and the CSV, with no edit under ``robopath/`` (issue #19).

The family: each span's mean joint speed, the chord slope ``(q_i+1 - q_i) / h_i`` [rad/s], a
quantity robopath does not know. Its module-to-be declares what every family declares, and its
sparse rows give values and first derivatives only (the programme differences them for the
Hessian).
"""

from __future__ import annotations

import dataclasses
import io

import numpy as np
import pytest

import robopath.output  # noqa: F401  (registers the result summary renderer)
from conftest import CONFIGS, rows_jacobian_fd
from robopath.config import load_config
from robopath.constraints import Limits, family
from robopath.constraints.family import ExactFamily, SpanRows, register, unregister
from robopath.optimize.programme import SparseTiming
from robopath.planner import build_problem, plan
from robopath.units import derivative


def chord_rows(hi, p0, p1, w0, w1):
    d = np.zeros((len(hi), 5))
    d[:, 0] = -(p1 - p0) / hi ** 2
    d[:, 1], d[:, 2] = -1 / hi, 1 / hi
    return (p1 - p0) / hi, d


class ChordSpeed(ExactFamily):
    """Each span's mean joint speed [rad/s] (a test's family)."""

    name = "chord_speed"
    order = 25
    dimension = derivative(1)
    time_power = 1
    must_allow_zero = True

    def candidates(self, sp):
        return np.diff(sp.knots, axis=0) / sp.h[:, None], \
            np.repeat(sp.times[:-1, None], sp.n_joints, axis=1)

    def smooth(self, sp):
        return self.candidates(sp)[0]

    def sparse_rows(self):
        return [SpanRows("span", chord_rows)]

    def sample(self, spline, t, state, robot):
        span = spline.span_of(t)
        return (np.diff(spline.knots, axis=0) / spline.h[:, None])[span]


@pytest.fixture(scope="module")
def chord():
    register(ChordSpeed)
    try:
        cfg = load_config(CONFIGS / "example1_bezier.toml")
        problem = build_problem(cfg)
        free = plan(problem, method="slsqp")
        peak = np.abs(free.evaluation.values["chord_speed"].max)
        peak = np.maximum(peak, np.abs(free.evaluation.values["chord_speed"].min))
        limit = 0.7 * peak
        limited = dataclasses.replace(problem, limits=problem.limits.replace(
            chord_speed=tuple((-x, x) for x in limit)))
        yield free, limited, limit
    finally:
        unregister("chord_speed")


def test_the_family_is_registered_and_limits_take_it(chord):
    assert family("chord_speed").unit("deg") == "deg/s"
    assert Limits(chord_speed=((-1.0, 1.0), None)).chord_speed == ((-1.0, 1.0), None)


def test_the_programme_has_its_rows_with_exact_first_derivatives(chord):
    _, problem, _ = chord
    nlp = SparseTiming(problem.evaluator())
    blocks = [b for b in nlp.blocks if b["kind"] == "exact" and b["family"].name == "chord_speed"]
    assert blocks and sum(len(b["rows"]) for b in blocks) == 2 * problem.n_intervals
    rows = np.concatenate([b["rows"] for b in blocks])
    x = nlp.point(np.full(problem.n_intervals, 0.9))
    J, fd = rows_jacobian_fd(nlp, x, rows)
    np.testing.assert_allclose(J, fd, atol=1e-6)
    # The chord slope is exactly (q1 - q0) / h: each row's value, scaled by its limit.
    h, P, _ = nlp.unpack(x)
    g = nlp.evaluate(x)[0]
    b = blocks[0]
    expected = (P[b["span"] + 1, b["col"]] - P[b["span"], b["col"]]) / h[b["span"]]
    np.testing.assert_allclose(g[b["rows"]] * b["scale"], expected, rtol=1e-12)


@pytest.mark.parametrize("method", ["slsqp", "ipopt", "hooke-jeeves"])
def test_slsqp_ipopt_and_the_pattern_search_hold_and_bind_it(chord, method):
    free, problem, limit = chord
    result = plan(problem, method=method)
    assert result.feasible
    assert result.total_time > free.total_time + 0.1
    v = result.evaluation.values["chord_speed"]
    # Independently: the chord slopes of the result's own knots and intervals.
    slope = np.abs(np.diff(result.joint_knots, axis=0) / result.intervals[:, None]).max(axis=0)
    np.testing.assert_allclose(np.maximum(v.max, -v.min), slope, rtol=1e-12)
    assert np.all(slope <= limit * (1 + 1e-9))
    assert np.max(slope / limit) > (0.995 if method != "hooke-jeeves" else 0.98)
    if method != "hooke-jeeves":
        assert any(b.startswith("chord_speed ") for b in result.binding())


def test_the_two_gradient_optimisers_agree(chord):
    _, problem, _ = chord
    assert plan(problem, method="ipopt").total_time == \
        pytest.approx(plan(problem, method="slsqp").total_time, rel=1e-6)


def test_batched_check_matches_the_evaluation(chord):
    _, problem, _ = chord
    ev = problem.evaluator()
    H = np.array([np.full(problem.n_intervals, s) for s in (0.3, 0.6, 0.9, 1.5)])
    batch = ev.violation_batch(H)
    for h, b in zip(H, batch):
        assert (b == 0) == ev.evaluate(h).feasible


def test_table_json_and_csv_carry_it(chord):
    _, problem, limit = chord
    result = plan(problem, method="slsqp")
    entry = result.to_dict()["constraints"]["chord_speed"]
    np.testing.assert_allclose(entry["upper"], np.degrees(limit), rtol=1e-9)
    text = io.StringIO()
    result.show(file=text)
    assert "chord_speed joint1 [deg/s]" in text.getvalue()
    header = result.to_csv(robot=problem.robot).splitlines()[0].split(",")
    assert "joint1_chord_speed_deg_s" in header and "joint2_chord_speed_deg_s" in header
