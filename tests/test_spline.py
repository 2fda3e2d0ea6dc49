"""The joint spline (thesis §3.3, eq. 3.26-3.30) against independent computations."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicSpline
from scipy.linalg import solve_banded

from robopath.spline import JointSpline, knot_accelerations

# Hypothesis strategies: 3-12 knots of 1-3 joints, intervals in [0.2, 3] s.
n_knots = st.integers(min_value=3, max_value=12)


@st.composite
def spline_inputs(draw):
    n = draw(n_knots)
    joints = draw(st.integers(min_value=1, max_value=3))
    knots = np.array(draw(st.lists(st.lists(st.floats(-3, 3), min_size=joints, max_size=joints),
                                   min_size=n, max_size=n)))
    h = np.array(draw(st.lists(st.floats(0.2, 3.0), min_size=n - 1, max_size=n - 1)))
    return knots, h


@settings(max_examples=60, deadline=None)
@given(spline_inputs())
def test_equals_scipy_clamped_cubic_spline(inputs):
    """Eq. 3.26-3.28 is the clamped cubic spline: compare with SciPy's independent one."""
    knots, h = inputs
    sp = JointSpline.fit(knots, h)
    ref = CubicSpline(sp.times, knots, bc_type="clamped")
    t = np.linspace(0, sp.duration, 301)
    for order in range(4):
        np.testing.assert_allclose(sp(t, order), ref(t, order), rtol=1e-9, atol=1e-8)


@settings(max_examples=60, deadline=None)
@given(spline_inputs())
def test_passes_through_knots_zero_end_velocity_c2(inputs):
    knots, h = inputs
    sp = JointSpline.fit(knots, h)
    np.testing.assert_allclose(sp(sp.times, 0), knots, atol=1e-12)
    np.testing.assert_allclose(sp(np.array([0.0, sp.duration]), 1), 0.0, atol=1e-10)
    eps = 1e-9
    inner = sp.times[1:-1]
    # Across 2 eps the next derivative can move each value by at most 2 eps x its bound.
    bound = 4 * eps * max(np.abs(sp.vel).max(), np.abs(sp.acc).max(), np.abs(sp.jerk).max()) + 1e-9
    for order in (0, 1, 2):
        left = sp(inner - eps, order)
        right = sp(inner + eps, order)
        np.testing.assert_allclose(left, right, atol=bound)


def test_jerk_is_constant_per_span_eq_3_30():
    knots = np.array([[0.0, 1.0], [0.4, 0.2], [1.1, -0.3], [0.7, 0.5], [1.5, 0.0]])
    h = np.array([1.2, 0.7, 0.9, 1.5])
    sp = JointSpline.fit(knots, h)
    np.testing.assert_allclose(sp.jerk, np.diff(sp.acc, axis=0) / h[:, None])
    for i in range(len(h)):
        t = np.linspace(sp.times[i] + 1e-6, sp.times[i + 1] - 1e-6, 7)
        np.testing.assert_allclose(sp(t, 3), np.repeat(sp.jerk[i][None], 7, axis=0))
        # Finite differences of the acceleration give the same jerk.
        fd = (sp(t + 1e-7, 2) - sp(t - 1e-7, 2)) / 2e-7
        np.testing.assert_allclose(fd, sp(t, 3), rtol=1e-5, atol=1e-6)


def test_knot_accelerations_solve_the_printed_tridiagonal_system():
    """Build eq. 3.26's matrix densely, as printed, and solve it with numpy."""
    rng = np.random.default_rng(1)
    knots = rng.normal(size=(9, 2))
    h = rng.uniform(0.3, 2.0, size=8)
    n = 9
    A = np.zeros((n, n))
    A[0, :2] = [2 * h[0], h[0]]
    A[-1, -2:] = [h[-1], 2 * h[-1]]
    for i in range(1, n - 1):
        A[i, i - 1:i + 2] = [h[i - 1], 2 * (h[i - 1] + h[i]), h[i]]
    d = np.diff(knots, axis=0) / h[:, None]
    b = np.vstack([6 * d[0], 6 * (d[1:] - d[:-1]), -6 * d[-1]])
    np.testing.assert_allclose(knot_accelerations(knots, h), np.linalg.solve(A, b), atol=1e-10)
    banded = np.zeros((3, n))
    banded[0, 1:] = np.diag(A, 1)
    banded[1] = np.diag(A)
    banded[2, :-1] = np.diag(A, -1)
    np.testing.assert_allclose(knot_accelerations(knots, h), solve_banded((1, 1), banded, b),
                               atol=1e-12)


def test_velocity_eq_3_29_has_a_sign_typo():
    """The derivative of eq. 3.28 subtracts the second brace; the printed '+' is wrong."""
    knots = np.array([[0.0], [1.0], [0.5], [2.0]])
    h = np.array([1.0, 0.8, 1.3])
    sp = JointSpline.fit(knots, h)
    w = sp.acc[:, 0]
    i, t = 1, sp.times[1] + 0.3
    ti, ti1, hi = sp.times[i], sp.times[i + 1], h[i]
    th, th1 = knots[i, 0], knots[i + 1, 0]
    first = -w[i] / (2 * hi) * (ti1 - t) ** 2 + w[i + 1] / (2 * hi) * (t - ti) ** 2
    brace1 = th1 / hi - hi * w[i + 1] / 6
    brace2 = th / hi - hi * w[i] / 6
    fd = (sp(t + 1e-7, 0) - sp(t - 1e-7, 0))[0] / 2e-7
    assert first + brace1 - brace2 == pytest.approx(sp(t, 1)[0], abs=1e-12)
    assert first + brace1 - brace2 == pytest.approx(fd, abs=1e-6)
    assert abs((first + brace1 + brace2) - fd) > 0.1


def test_state_matches_call_and_sample_times():
    knots = np.array([[0.0, 1.0], [0.4, 0.2], [1.1, -0.3], [0.7, 0.5]])
    sp = JointSpline.fit(knots, np.array([1.0, 0.5, 2.0]))
    t = sp.sample_times(5)
    assert len(t) == 3 * 4 + 1
    np.testing.assert_allclose(t[::4], sp.times)
    q, v, a = sp.state(t)
    np.testing.assert_allclose(q, sp(t, 0))
    np.testing.assert_allclose(v, sp(t, 1))
    np.testing.assert_allclose(a, sp(t, 2))


def test_bad_intervals_raise():
    knots = np.zeros((4, 2))
    with pytest.raises(ValueError, match="3 intervals"):
        JointSpline.fit(knots, [1.0, 2.0])
    with pytest.raises(ValueError, match="positive"):
        JointSpline.fit(knots, [1.0, 0.0, 2.0])
