"""Tests of robopath.curves against the thesis's Tables 2 and 8 and the curves' properties.

The numbers below are typed in from Yildirim (1989), Table 2 (Example 1) and Table 8 (Example 2):
nine Cartesian knots [m] per curve from five control points.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, QhullError

from robopath.curves import (
    CURVE_KINDS,
    BezierCurve,
    BSplineCurve,
    KnotPath,
    ParabolicBlendCurve,
    Path,
    bspline_knot_vector,
    make_curve,
)
from robopath.exceptions import CurveError, InputError

# --------------------------------------------------------------------------------------------
# Thesis data (typed in; the thesis text is not read at test time)

EX1_POINTS = [(-0.8, 0.5), (-0.45, 0.1), (0.1, 0.8), (0.5, 0.3), (0.8, 0.55)]
EX2_POINTS = [(-0.95, 0.2), (-0.5, 0.2), (-0.1, 0.8), (0.4, 0.8), (0.9, 0.4)]

TABLE2 = {
    "bezier": [(-0.800, 0.500), (-0.609, 0.386), (-0.395, 0.385), (-0.172, 0.427), (0.050, 0.466),
               (0.263, 0.481), (0.461, 0.476), (0.640, 0.481), (0.800, 0.550)],
    "bspline": [(-0.800, 0.500), (-0.551, 0.324), (-0.327, 0.331), (-0.123, 0.423), (0.063, 0.500),
                (0.236, 0.494), (0.408, 0.450), (0.592, 0.444), (0.800, 0.550)],
    "parabolic": [(-0.800, 0.500), (-0.614, 0.268), (-0.450, 0.100), (-0.035, 0.030), (0.100, 0.800),
                  (0.288, 0.609), (0.500, 0.300), (0.640, 0.396), (0.800, 0.550)],
}
TABLE8 = {
    "bezier": [(-0.950, 0.200), (-0.729, 0.247), (-0.510, 0.355), (-0.290, 0.481), (-0.066, 0.588),
               (0.166, 0.648), (0.405, 0.643), (0.651, 0.561), (0.900, 0.400)],
    "bspline": [(-0.950, 0.200), (-0.655, 0.249), (-0.428, 0.369), (-0.243, 0.516), (-0.075, 0.650),
                (0.102, 0.730), (0.309, 0.731), (0.568, 0.629), (0.900, 0.400)],
    "parabolic": [(-0.950, 0.200), (-0.705, 0.171), (-0.500, 0.200), (-0.232, 0.403), (-0.100, 0.800),
                  (0.126, 0.836), (0.400, 0.800), (0.673, 0.657), (0.900, 0.400)],
}
EXAMPLES = [pytest.param(EX1_POINTS, TABLE2, id="table2"), pytest.param(EX2_POINTS, TABLE8, id="table8")]

TABLE_TOL = 1e-3  # the tables print 3 decimals [m]
# Parabolic knots 1, 2, 3, 5, 7, 8, 9 (1-based) follow from eq. 3.1-3.10; 4 and 6 do not.
PARABOLIC_MATCHED = [0, 1, 2, 4, 6, 7, 8]

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


# --------------------------------------------------------------------------------------------
# Thesis tables


@pytest.mark.parametrize("points, table", EXAMPLES)
@pytest.mark.parametrize("kind", ["bezier", "bspline"])
def test_bezier_and_bspline_knots_match_thesis(points, table, kind):
    """Bezier (u = 0, 1/8, ..., 1) and B-spline k=4 (u = 0, 0.25, ..., 2) knots, every one to 1e-3 m."""
    curve = make_curve(kind, points, order=4)
    knots = curve.knots(9)
    assert knots.shape == (9, 2)
    np.testing.assert_allclose(knots, np.array(table[kind]), atol=TABLE_TOL, rtol=0)


def test_knot_parameters_are_the_thesis_ones():
    np.testing.assert_allclose(BezierCurve(EX1_POINTS).knot_parameters(9), np.arange(9) / 8)
    np.testing.assert_allclose(BSplineCurve(EX1_POINTS, 4).knot_parameters(9), np.arange(9) * 0.25)
    np.testing.assert_allclose(ParabolicBlendCurve(EX1_POINTS).knot_parameters(9), np.arange(9) * 0.5)


@pytest.mark.parametrize("points, table", EXAMPLES)
def test_parabolic_knots_match_thesis_except_interior_blends(points, table):
    """Control points and end-span midpoints (knots 1, 2, 3, 5, 7, 8, 9) match the tables to 1e-3 m."""
    knots = ParabolicBlendCurve(points).knots(9)
    expected = np.array(table["parabolic"])
    np.testing.assert_allclose(knots[PARABOLIC_MATCHED], expected[PARABOLIC_MATCHED], atol=TABLE_TOL, rtol=0)
    # Control points are hit exactly, not just to table precision.
    np.testing.assert_array_equal(knots[::2], np.array(points))


# Our interior blend midpoints (knots 4 and 6) from eq. 3.1-3.10, and how far the printed ones lie.
OUR_INTERIOR = {
    "table2": [(-0.13978, 0.40531), (0.25495, 0.47084)],
    "table8": [(-0.29653, 0.49766), (0.14451, 0.83436)],
}
MIN_DISCREPANCY = {"table2": [0.05, 0.05], "table8": [0.05, 0.01]}


@pytest.mark.parametrize("points, table", EXAMPLES)
def test_parabolic_interior_knots_differ_from_thesis(request, points, table):
    """Documents a discrepancy in the thesis: the printed interior blend knots 4 and 6.

    Knots 4 and 6 are the midpoints (t = t0 / 2) of the blends C(t) = (1 - t/t0) P(r) + (t/t0) Q(s)
    between P1-P2 and P2-P3. Evaluating eq. 3.1-3.10 (typos fixed) gives the values in
    OUR_INTERIOR; the thesis prints (-0.035, 0.030), (0.288, 0.609) (Table 2) and (-0.232, 0.403),
    (0.126, 0.836) (Table 8). The distances are 0.390, 0.142, 0.115 and 0.019 m - far beyond the
    tables' 1e-3 rounding - while every other parabolic knot matches, so the thesis's program must
    have computed these blends differently. We keep the textbook construction and assert the
    difference instead of bending the maths. (Table 8 knot 6 is the closest: 0.019 m.)
    """
    case = request.node.callspec.id
    knots = ParabolicBlendCurve(points).knots(9)
    ours = knots[[3, 5]]
    np.testing.assert_allclose(ours, np.array(OUR_INTERIOR[case]), atol=1e-5, rtol=0)
    printed = np.array(table["parabolic"])[[3, 5]]
    distance = np.linalg.norm(ours - printed, axis=1)
    assert np.all(distance > np.array(MIN_DISCREPANCY[case])), distance


def test_blend_linear_r_reaches_d_exactly():
    """r(t0) = x d + t0 cos(theta) equals d (and s(t0) = x' e): eq. 3.4 and 3.9 hit P2 exactly."""
    for points in (EX1_POINTS, EX2_POINTS):
        p = np.array(points)
        for i in (1, 2):
            p0, p1, p2, p3 = p[i - 1:i + 3]
            d, e, t0 = np.linalg.norm(p2 - p0), np.linalg.norm(p3 - p1), np.linalg.norm(p2 - p1)
            x = (p1 - p0) @ (p2 - p0) / d ** 2
            xp = (p2 - p1) @ (p3 - p1) / e ** 2
            cos_theta = (p2 - p1) / t0 @ (p2 - p0) / d
            cos_phi = (p2 - p1) / t0 @ (p3 - p1) / e
            assert math.isclose(x * d + t0 * cos_theta, d, rel_tol=1e-14)
            assert math.isclose(t0 * cos_phi, xp * e, rel_tol=1e-14)


# --------------------------------------------------------------------------------------------
# Strategies

coord = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False, allow_infinity=False)


@st.composite
def control_points(draw, min_points=2, max_points=8):
    m = draw(st.integers(min_points, max_points))
    pts = draw(st.lists(st.tuples(coord, coord), min_size=m, max_size=m))
    return np.array(pts, dtype=float)


@st.composite
def spread_points(draw, min_points=3, max_points=8):
    """Points with x increasing by 0.1-0.5 and |slope| < 0.95 per step: every triple has 0 < x < 1."""
    m = draw(st.integers(min_points, max_points))
    dx = draw(st.lists(st.floats(0.1, 0.5), min_size=m - 1, max_size=m - 1))
    slope = draw(st.lists(st.floats(-0.95, 0.95), min_size=m - 1, max_size=m - 1))
    x0 = draw(st.floats(-1.0, 0.0))
    y0 = draw(st.floats(-0.5, 0.5))
    steps = np.column_stack([dx, np.array(dx) * np.array(slope)])
    return np.vstack([[x0, y0], [x0, y0] + np.cumsum(steps, axis=0)])


@st.composite
def bspline_case(draw):
    pts = draw(control_points(min_points=2, max_points=8))
    k = draw(st.integers(2, len(pts)))
    return pts, k


def in_hull(points: np.ndarray, samples: np.ndarray, tol: float = 1e-9) -> bool:
    hull = ConvexHull(points)
    return bool(np.all(samples @ hull.equations[:, :-1].T + hull.equations[:, -1] <= tol))


def hull_or_skip(points: np.ndarray) -> None:
    assume(len(points) >= 3)
    try:
        hull = ConvexHull(points)
    except QhullError:
        assume(False)
    assume(hull.volume > 1e-4)


# --------------------------------------------------------------------------------------------
# Bezier and B-spline properties


@FAST
@given(control_points())
def test_bezier_endpoints_and_convex_hull(pts):
    curve = BezierCurve(pts)
    np.testing.assert_allclose(curve(0.0), pts[0], atol=1e-12)
    np.testing.assert_allclose(curve(1.0), pts[-1], atol=1e-12)
    hull_or_skip(pts)
    assert in_hull(pts, curve(np.linspace(0, 1, 101)))


@FAST
@given(bspline_case())
def test_bspline_endpoints_and_convex_hull(case):
    pts, k = case
    curve = BSplineCurve(pts, k)
    s0, s1 = curve.path_interval
    assert (s0, s1) == (0.0, len(pts) - k + 1.0)
    np.testing.assert_allclose(curve(s0), pts[0], atol=1e-12)
    np.testing.assert_allclose(curve(s1), pts[-1], atol=1e-12)
    basis = curve.basis(np.linspace(s0, s1, 57))
    np.testing.assert_allclose(basis.sum(axis=1), 1.0, atol=1e-12)
    assert basis.min() >= -1e-15
    hull_or_skip(pts)
    assert in_hull(pts, curve(np.linspace(s0, s1, 101)))


@FAST
@given(bspline_case(), st.data())
def test_bspline_local_control(case, data):
    pts, k = case
    i = data.draw(st.integers(0, len(pts) - 1))
    delta = np.array(data.draw(st.tuples(st.floats(0.1, 1.0), st.floats(-1.0, 1.0))))
    moved = pts.copy()
    moved[i] += delta
    a, b = BSplineCurve(pts, k), BSplineCurve(moved, k)
    t = a.knot_vector
    u = np.linspace(*a.path_interval, 201)
    outside = (u < t[i]) | (u > t[i + k])
    np.testing.assert_allclose(a(u[outside]), b(u[outside]), atol=1e-12, rtol=0)
    mid = 0.5 * (t[i] + t[i + k])  # N_{i,k} > 0 inside its support, so the curve moves there
    assert np.linalg.norm(a(mid) - b(mid)) > 1e-6


@FAST
@given(control_points())
def test_bspline_of_order_m_is_bezier(pts):
    u = np.linspace(0, 1, 41)
    spline, bezier = BSplineCurve(pts, len(pts)), BezierCurve(pts)
    for order in range(3):
        np.testing.assert_allclose(spline(u, order), bezier(u, order), atol=1e-9 * (1 + 10 ** order))


@FAST
@given(control_points())
def test_bspline_order_2_is_control_polygon(pts):
    curve = BSplineCurve(pts, 2)
    n = len(pts) - 1
    assert curve.path_interval == (0.0, float(n))
    u = np.linspace(0, n, 8 * n + 1)
    polygon = np.column_stack([np.interp(u, np.arange(n + 1), pts[:, j]) for j in range(2)])
    np.testing.assert_allclose(curve(u), polygon, atol=1e-12)
    np.testing.assert_allclose(curve(np.arange(n + 1.0)), pts, atol=1e-12)
    np.testing.assert_allclose(curve(u, 1), KnotPath(pts)(u, 1), atol=1e-12)


def test_bspline_knot_vector_eq_3_22():
    np.testing.assert_array_equal(bspline_knot_vector(5, 4), [0, 0, 0, 0, 1, 2, 2, 2, 2])
    np.testing.assert_array_equal(bspline_knot_vector(5, 2), [0, 0, 1, 2, 3, 4, 4])
    np.testing.assert_array_equal(bspline_knot_vector(4, 4), [0, 0, 0, 0, 1, 1, 1, 1])


def test_bspline_repeated_control_points_and_k3_matrix_form():
    """Repeated control points are allowed; k = 3 interior spans follow eq. 3.23."""
    pts = np.array([(0, 0), (1, 1), (1, 1), (2, 0), (3, 1.0)])
    curve = BSplineCurve(pts, 3)
    assert np.all(np.isfinite(curve(np.linspace(0, 3, 31))))
    m3 = 0.5 * np.array([[1, -2, 1], [-2, 2, 0], [1, 1, 0]])
    for i in (2,):  # span u in [1, 2] uses P_1, P_2, P_3 (the uniform interior span)
        for v in (0.0, 0.3, 0.7):
            expected = np.array([v * v, v, 1]) @ m3 @ pts[i - 1:i + 2]
            np.testing.assert_allclose(curve(i - 1 + v), expected, atol=1e-12)


# --------------------------------------------------------------------------------------------
# Parabolic blending properties


@FAST
@given(spread_points())
def test_parabolic_passes_through_points_with_continuous_tangent_direction(pts):
    curve = ParabolicBlendCurve(pts)
    m = len(pts)
    assert curve.path_interval == (0.0, m - 1.0)
    np.testing.assert_array_equal(curve(np.arange(m, dtype=float)), pts)
    for i in range(1, m - 1):
        right = curve(float(i), 1)
        left = curve(i - 1e-9, 1)
        assert np.linalg.norm(right) > 1e-6 and np.linalg.norm(left) > 1e-6
        np.testing.assert_allclose(left / np.linalg.norm(left), right / np.linalg.norm(right), atol=1e-6)
        # position continuity across the span boundary
        np.testing.assert_allclose(curve(i - 1e-12), pts[i], atol=1e-9)


@FAST
@given(spread_points(min_points=3, max_points=3))
def test_parabolic_three_points_is_one_parabola(pts):
    """With 3 points both spans lie on the parabola through them: second derivative is constant in r."""
    curve = ParabolicBlendCurve(pts)
    p0, p1, p2 = pts
    d = np.linalg.norm(p2 - p0)
    x = (p1 - p0) @ (p2 - p0) / d ** 2
    alpha = 1 / (d * d * x * (1 - x))
    w = (p1 - p0) - x * (p2 - p0)
    r = np.concatenate([np.linspace(0, 1, 5) * x * d, x * d + np.linspace(0, 1, 5) * (d - x * d)])
    s = np.concatenate([np.linspace(0, 1, 5), 1 + np.linspace(0, 1, 5)])
    expected = p0 + np.outer(r / d, p2 - p0) + np.outer(alpha * r * (d - r), w)
    np.testing.assert_allclose(curve(s), expected, atol=1e-12)


# --------------------------------------------------------------------------------------------
# Derivatives vs central finite differences, every curve type


def _check_derivatives(curve: Path, s: np.ndarray) -> None:
    h = 1e-5
    f = lambda v: curve(v)  # noqa: E731
    d1 = curve(s, 1)
    d2 = curve(s, 2)
    fd1 = (f(s + h) - f(s - h)) / (2 * h)
    h2 = 1e-4
    fd2 = (f(s + h2) - 2 * f(s) + f(s - h2)) / h2 ** 2
    np.testing.assert_allclose(d1, fd1, atol=1e-6 * (1 + np.abs(d1).max()), rtol=0)
    np.testing.assert_allclose(d2, fd2, atol=1e-4 * (1 + np.abs(d2).max()), rtol=0)
    # derivative of the derivative
    fd3 = (curve(s + h, 2) - curve(s - h, 2)) / (2 * h)
    d3 = curve(s, 3)
    np.testing.assert_allclose(d3, fd3, atol=1e-5 * (1 + np.abs(d3).max()), rtol=0)


def _interior_params(curve: Path, fractions: list[float]) -> np.ndarray:
    """Parameters inside unit spans (away from breakpoints at integers) of the curve's interval."""
    s0, s1 = curve.path_interval
    spans = np.arange(math.floor(s0), math.ceil(s1))
    return np.array([i + f for i in spans for f in fractions if i + f < s1])


fractions = st.lists(st.floats(0.05, 0.95), min_size=1, max_size=4)


@FAST
@given(control_points(), fractions)
def test_bezier_derivatives_vs_finite_differences(pts, fr):
    _check_derivatives(BezierCurve(pts), np.array(fr))


@FAST
@given(bspline_case(), fractions)
def test_bspline_derivatives_vs_finite_differences(case, fr):
    curve = BSplineCurve(*case)
    _check_derivatives(curve, _interior_params(curve, fr))


@FAST
@given(spread_points(), fractions)
def test_parabolic_derivatives_vs_finite_differences(pts, fr):
    curve = ParabolicBlendCurve(pts)
    _check_derivatives(curve, _interior_params(curve, fr))
    assert np.all(curve(_interior_params(curve, fr), 4) == 0.0)  # cubic blends


@FAST
@given(control_points(), fractions)
def test_knotpath_derivatives_vs_finite_differences(pts, fr):
    curve = KnotPath(pts)
    s = _interior_params(curve, fr)
    _check_derivatives(curve, s)
    seg = np.floor(s).astype(int)
    np.testing.assert_allclose(curve(s, 1), pts[seg + 1] - pts[seg], atol=1e-12)
    assert np.all(curve(s, 2) == 0.0)


def test_bezier_high_order_derivatives_exact():
    pts = np.array(EX1_POINTS)
    curve = BezierCurve(pts)
    # 4th derivative of a quartic: 4! * Delta^4 P_0, constant; 5th is zero.
    np.testing.assert_allclose(curve(0.3, 4), 24 * np.diff(pts, 4, axis=0)[0], atol=1e-12)
    np.testing.assert_array_equal(curve([0.1, 0.9], 5), np.zeros((2, 2)))
    # End tangents along P0P1 and P(n-1)Pn.
    np.testing.assert_allclose(curve(0.0, 1), 4 * (pts[1] - pts[0]), atol=1e-12)
    np.testing.assert_allclose(curve(1.0, 1), 4 * (pts[-1] - pts[-2]), atol=1e-12)


# --------------------------------------------------------------------------------------------
# Interface


@pytest.mark.parametrize("kind", CURVE_KINDS)
def test_interface_shapes(kind):
    curve = make_curve(kind, EX1_POINTS)
    assert isinstance(curve, Path) and curve.kind == kind
    s0, s1 = curve.path_interval
    assert curve(0.5 * (s0 + s1)).shape == (2,)
    assert curve(np.linspace(s0, s1, 7)).shape == (7, 2)
    assert curve(np.linspace(s0, s1, 7), 1).shape == (7, 2)
    assert curve([]).shape == (0, 2)
    assert not curve.points.flags.writeable


def test_three_dimensional_points():
    pts = np.array([(0, 0, 0), (1, 1, 0.5), (2, 0, 1.0), (3, 1, 0.0)])
    for kind in CURVE_KINDS:
        curve = make_curve(kind, pts, order=3)
        assert curve(np.linspace(*curve.path_interval, 5)).shape == (5, 3)


def test_knotpath_knots_are_its_points():
    curve = KnotPath(EX2_POINTS)
    np.testing.assert_array_equal(curve.knots(), np.array(EX2_POINTS))
    np.testing.assert_array_equal(curve.knots(5), np.array(EX2_POINTS))
    np.testing.assert_array_equal(curve(np.arange(5.0)), np.array(EX2_POINTS))
    np.testing.assert_allclose(curve(0.5), [-0.725, 0.2])
    with pytest.raises(CurveError) as info:
        curve.knots(9)
    assert info.value.field == "path.samples" and info.value.value == 9
    assert "9" in str(info.value) and "knots" in str(info.value)


def test_make_curve_is_case_insensitive_and_passes_order():
    curve = make_curve("BSpline", EX1_POINTS, order=3)
    assert isinstance(curve, BSplineCurve) and curve.order == 3


# --------------------------------------------------------------------------------------------
# Bad input


def _raises(func, field, *texts):
    with pytest.raises(CurveError) as info:
        func()
    err = info.value
    assert isinstance(err, InputError)
    assert err.field == field
    msg = str(err)
    assert msg.startswith(field + ":"), msg
    for text in texts:
        assert text in msg, (text, msg)
    return err


@pytest.mark.parametrize("cls, minimum", [(BezierCurve, 2), (BSplineCurve, 2), (KnotPath, 2),
                                          (ParabolicBlendCurve, 3)])
def test_too_few_points(cls, minimum):
    pts = EX1_POINTS[:minimum - 1]
    err = _raises(lambda: cls(pts), "path.points", f"at least {minimum}", f"got {minimum - 1}")
    assert err.value == minimum - 1


@pytest.mark.parametrize("order", [1, 0, -3, 6, 7])
def test_bad_bspline_order(order):
    err = _raises(lambda: BSplineCurve(EX1_POINTS, order), "path.order", f"order {order} ", "(5)")
    assert err.value == order


def test_bspline_order_message_example():
    err = _raises(lambda: make_curve("bspline", EX1_POINTS, order=7), "path.order")
    assert str(err) == ("path.order: B-spline order 7 must be between 2 and the number of control "
                        "points (5)")


def test_non_integer_bspline_order():
    err = _raises(lambda: BSplineCurve(EX1_POINTS, 2.5), "path.order", "2.5")
    assert err.value == 2.5


@pytest.mark.parametrize("kind", CURVE_KINDS)
@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_points(kind, bad):
    pts = [list(p) for p in EX1_POINTS]
    pts[2][1] = bad
    err = _raises(lambda: make_curve(kind, pts), "path.points", "point 2", str(bad))
    assert err.value[0] == 0.1 and (np.isnan(err.value[1]) if np.isnan(bad) else err.value[1] == bad)


@pytest.mark.parametrize("pts", [[1.0, 2.0, 3.0], [[1.0], [2.0]], [[[1.0, 2.0]]]])
def test_bad_point_shapes(pts):
    _raises(lambda: BezierCurve(pts), "path.points", "shape")


def test_non_numeric_points():
    _raises(lambda: BezierCurve([("a", 1), (2, 3)]), "path.points", "not an array of numbers")


def test_parabolic_coincident_consecutive_points():
    pts = [(-0.8, 0.5), (-0.45, 0.1), (-0.45, 0.1), (0.5, 0.3)]
    err = _raises(lambda: ParabolicBlendCurve(pts), "path.points", "1 and 2", "(-0.45, 0.1)")
    assert err.value == (1, 2)


def test_parabolic_coincident_chord_ends():
    pts = [(0.0, 0.0), (1.0, 1.0), (0.0, 0.0)]
    err = _raises(lambda: ParabolicBlendCurve(pts), "path.points", "0 and 2", "zero chord")
    assert err.value == (0, 2)


@pytest.mark.parametrize("pts, bad_x", [
    ([(0.0, 0.0), (2.0, 0.0), (1.0, 0.0)], "x = 2"),        # collinear, middle point beyond the end
    ([(0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (2.0, 0.0)], "x = 0"),  # P1 projects onto P0: 0/0 in alpha
    ([(0.0, 0.0), (1.0, 1.0), (0.2, -1.0)], "x = -0.769231"),  # hairpin: tangent would reverse
])
def test_parabolic_degenerate_triples(pts, bad_x):
    err = _raises(lambda: ParabolicBlendCurve(pts), "path.points", "point 1", "point 0", "point 2", bad_x)
    assert err.value == (0, 1, 2)


def test_parabolic_collinear_ordered_triple_is_a_line():
    curve = ParabolicBlendCurve([(0.0, 0.0), (1.0, 0.0), (3.0, 0.0)])
    np.testing.assert_allclose(curve(np.linspace(0, 2, 9))[:, 1], 0.0, atol=1e-15)


@pytest.mark.parametrize("samples", [1, 0, -2, 2.5, True, "9"])
def test_bad_sample_counts(samples):
    curve = BezierCurve(EX1_POINTS)
    err = _raises(lambda: curve.knots(samples), "samples", repr(samples) if not isinstance(samples, int)
                  or isinstance(samples, bool) else str(samples))
    assert err.value == samples
    _raises(lambda: curve.knot_parameters(samples), "samples")


def test_unknown_kind():
    err = _raises(lambda: make_curve("spline", EX1_POINTS), "path.curve", "'spline'", "'bezier'",
                  "'bspline'", "'parabolic'", "'knots'")
    assert err.value == "spline"
    _raises(lambda: make_curve(None, EX1_POINTS), "path.curve", "None")


@pytest.mark.parametrize("kind", CURVE_KINDS)
@pytest.mark.parametrize("where", ["below", "above", "nan"])
def test_s_outside_interval(kind, where):
    curve = make_curve(kind, EX1_POINTS)
    s0, s1 = curve.path_interval
    value = {"below": s0 - 0.25, "above": s1 + 0.5, "nan": float("nan")}[where]
    err = _raises(lambda: curve([0.5 * (s0 + s1), value]), "s", f"{value:g}")
    assert err.value == value or (where == "nan" and np.isnan(err.value))
    _raises(lambda: curve(value, 1), "s")


def test_s_rounding_at_interval_ends_is_accepted():
    curve = BSplineCurve(EX1_POINTS)
    np.testing.assert_allclose(curve(2.0 + 1e-14), EX1_POINTS[-1], atol=1e-12)


@pytest.mark.parametrize("order", [-1, 1.5, True])
def test_bad_derivative_order(order):
    err = _raises(lambda: BezierCurve(EX1_POINTS)(0.5, order), "order", str(order))
    assert err.value == order
