"""Cartesian path curves: Bezier, B-spline, parabolic blending and given knots (thesis section 3.2).

Every curve is a :class:`Path`: a map ``s -> P(s)`` from a parameter interval ``(s0, s1)`` to
Cartesian points [m], with exact derivatives ``d^order P / ds^order`` (like toppra's
``path(s, order)``). The curves are written out in NumPy (no ``scipy.interpolate``):

* :class:`BezierCurve` - Bernstein basis of any degree (eq. 3.11-3.13), ``s = u`` in [0, 1];
  derivatives through the hodograph (differences of the control points).
* :class:`BSplineCurve` - order ``k`` B-spline on the non-periodic uniform knot vector of
  eq. 3.22, Cox-de Boor recursion (eq. 3.20-3.21, 0/0 = 0), ``s = u`` in [0, n - k + 2];
  derivatives are B-splines of order ``k - 1`` on differenced control points.
* :class:`ParabolicBlendCurve` - Rogers & Adams (1976) parabolic blending (eq. 3.1-3.10 with the
  thesis's typos fixed), ``s`` in [0, m - 1], span ``i`` is ``s`` in [i, i + 1].
* :class:`KnotPath` - the Cartesian knots themselves, piecewise linear, ``s`` in [0, m - 1].

Knot placement
--------------
``Path.knots(samples)`` evaluates the curve at ``samples`` parameter values spaced *uniformly in
the curve's own parameter* (``Path.knot_parameters``: ``numpy.linspace(s0, s1, samples)``), not
uniformly in arc length. That is what the thesis's Tables 2 and 8 (9 knots from 5 control points)
show:

* Bezier: ``u = 0, 1/8, 2/8, ..., 1``;
* B-spline ``k = 4`` with 5 control points: ``u = 0, 0.25, 0.5, ..., 2``;
* parabolic blending: the control points plus one knot in the middle of each span, which is
  ``s = 0, 0.5, 1, ..., 4`` here because each span's own parameter (``r`` for the two end
  parabolas, ``t`` for the blends) is mapped linearly onto [i, i + 1]. For other sample counts
  the knots fall uniformly in ``s`` and hit the control points only when ``samples - 1`` is a
  multiple of ``m - 1``.

Knots of :class:`KnotPath` are its points: ``knots()`` returns them (and refuses any other count).

Parabolic blending: parametrisation and the thesis's interior knots
-------------------------------------------------------------------
In a blend between ``P1`` and ``P2`` the thesis moves ``r = x d + t cos(theta)`` and
``s = t cos(phi)`` (eq. 3.4, 3.9) for ``t`` in [0, t0], ``t0 = |P2 - P1|``. This is exact: since
``(P1 - P0) + (P2 - P1) = P2 - P0``, ``x d + t0 cos(theta) = (P2 - P0).(P2 - P0) / d = d`` and
``t0 cos(phi) = (P2 - P1).(P3 - P1) / e = x' e``; so ``r`` runs linearly from ``x d`` (where
``P(r) = P1``) to ``d`` (``P(r) = P2``) and ``s`` from 0 (``Q = P1``) to ``x' e`` (``Q = P2``),
and the blend interpolates ``P1`` and ``P2``. We use exactly this linear map, written as
``r = x d + lam (d - x d)``, ``s = lam x' e`` with ``lam = t / t0`` in [0, 1].

Knots 1, 2, 3, 5, 7, 8, 9 of the parabolic columns of Tables 2 and 8 are reproduced to 1e-3 m.
The printed interior blend midpoints (knots 4 and 6) are not:

============  ==================  ==================  ==============
Knot          thesis (printed)    these equations     distance [m]
============  ==================  ==================  ==============
Table 2, 4    (-0.035, 0.030)     (-0.140, 0.405)     0.390
Table 2, 6    (0.288, 0.609)      (0.255, 0.471)      0.142
Table 8, 4    (-0.232, 0.403)     (-0.297, 0.498)     0.115
Table 8, 6    (0.126, 0.836)      (0.145, 0.834)      0.019
============  ==================  ==================  ==============

No variant of the printed typos tried (``P2 - P1`` in eq. 3.2, ``x`` shared between eq. 3.8 and
3.10, ``cos(theta)`` reused in eq. 3.9) reproduces them, and three of the four printed points do
not lie on the blend curve at any ``t`` (0.218, 0.081 and 0.092 m away; Table 8 knot 6 lies
1.7 mm from the curve, at ``t / t0 = 0.47``). The printed knots are not misprints, though. Forward
kinematics of the thesis's parabolic joint angles (Tables 3 and 9, L1 = L2 = 0.5 m) gives back
the printed knots to about 1e-4 m, so the original program computed the blends differently. We keep
the textbook construction. To reproduce the thesis's parabolic timings, give its printed knots to
:class:`KnotPath`.

Parabolic blending interpolates every control point and its tangent *direction* is continuous at
interior points (G1); the speed ``|dP/ds|`` generally jumps there because each span has its own
parameter. The construction needs each triple's middle point to project strictly inside the
chord of its neighbours (``0 < x < 1``): ``x = 0`` or ``1`` divides by zero in ``alpha`` and
``x`` outside [0, 1] makes the end parabolas run backwards and the tangent reverse at the middle
point, so such triples (hairpin turns) are rejected.
"""

from __future__ import annotations

import abc
import math
import operator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .exceptions import CurveError

__all__ = [
    "CURVE_KINDS",
    "Path",
    "BezierCurve",
    "BSplineCurve",
    "ParabolicBlendCurve",
    "KnotPath",
    "make_curve",
    "bspline_knot_vector",
]

#: Valid values of ``kind`` for :func:`make_curve` (the ``path.curve`` config field).
CURVE_KINDS: tuple[str, ...] = ("bezier", "bspline", "parabolic", "knots")

# Relative tolerance for parameters just outside the interval (rounding in s0 + i * step).
_S_TOL = 1e-12
# Smallest admissible x (1 - x) for a parabolic triple, and relative chord length.
_X_TOL = 1e-9
_CHORD_TOL = 1e-12


def _fmt(value: Any) -> str:
    """Format a number or a point compactly for messages."""
    if isinstance(value, (tuple, list, np.ndarray)):
        return "(" + ", ".join(_fmt(v) for v in value) + ")"
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.6g}"
    return str(value)


def _as_points(points: ArrayLike, *, min_points: int, what: str) -> np.ndarray:
    """Validate control points and return them as a read-only float array.

    Args:
        points: control points [m], shape (m, dim) with dim >= 2.
        min_points: the fewest points the curve needs.
        what: the curve's name for messages ("a Bezier curve").

    Returns:
        A read-only ``float`` copy of ``points``, shape (m, dim).

    Raises:
        CurveError: (field ``path.points``) not numeric, wrong shape, too few points, or a
            non-finite coordinate (naming the point's index).
    """
    try:
        arr = np.array(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise CurveError(f"path.points: control points {points!r} are not an array of numbers ({exc})",
                         points, field="path.points") from None
    if arr.ndim != 2 or arr.shape[1] < 2:
        raise CurveError(f"path.points: control points must have shape (m, dim) with dim >= 2, "
                         f"got shape {arr.shape}", arr.shape, field="path.points")
    m = arr.shape[0]
    if m < min_points:
        raise CurveError(f"path.points: {what} needs at least {min_points} control points, got {m}",
                         m, field="path.points")
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        point = tuple(float(v) for v in arr[i])
        raise CurveError(f"path.points: control point {i} {_fmt(point)} is not finite",
                         point, field="path.points")
    arr.flags.writeable = False
    return arr


def _as_count(samples: Any, field: str) -> int:
    """Check a knot count: an integer >= 2."""
    if isinstance(samples, bool):
        raise CurveError(f"{field}: knot count {samples!r} must be an integer >= 2", samples, field=field)
    try:
        n = operator.index(samples)
    except TypeError:
        raise CurveError(f"{field}: knot count {samples!r} must be an integer >= 2", samples,
                         field=field) from None
    if n < 2:
        raise CurveError(f"{field}: knot count {n} must be an integer >= 2", n, field=field)
    return n


class Path(abc.ABC):
    """A Cartesian path ``s -> P(s)`` [m] on a parameter interval, with exact derivatives.

    Attributes:
        points: control points (or knots) [m], shape (m, dim), read-only.
        kind: ``"bezier"``, ``"bspline"``, ``"parabolic"`` or ``"knots"``.
    """

    points: np.ndarray
    kind: str

    @property
    @abc.abstractmethod
    def path_interval(self) -> tuple[float, float]:
        """The parameter range ``(s0, s1)`` [-]."""

    @property
    def dim(self) -> int:
        """Number of Cartesian coordinates of a point (usually 2)."""
        return int(self.points.shape[1])

    @abc.abstractmethod
    def _evaluate(self, s: np.ndarray, order: int) -> np.ndarray:
        """Evaluate the ``order``-th derivative at a flat array of valid parameters.

        Args:
            s: parameters inside the interval, shape (k,).
            order: derivative order >= 0.

        Returns:
            Shape (k, dim) [m / unit-of-s^order].
        """

    def _parameters(self, s: float | ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Check parameters and return them as an array and as a flat array clipped to the interval.

        Raises:
            CurveError: (field ``s``) a parameter is not a finite number inside the interval.
        """
        try:
            arr = np.asarray(s, dtype=float)
        except (TypeError, ValueError):
            raise CurveError(f"s: parameter {s!r} is not a number", s, field="s") from None
        s0, s1 = self.path_interval
        flat = arr.reshape(-1)
        if flat.size:
            bad = ~np.isfinite(flat)
            if bad.any():
                v = float(flat[np.flatnonzero(bad)[0]])
                raise CurveError(f"s: parameter {_fmt(v)} is not finite", v, field="s")
            tol = _S_TOL * max(1.0, s1 - s0)
            out = (flat < s0 - tol) | (flat > s1 + tol)
            if out.any():
                v = float(flat[np.flatnonzero(out)[0]])
                raise CurveError(f"s: parameter {_fmt(v)} is outside the path interval "
                                 f"[{_fmt(s0)}, {_fmt(s1)}] of this {self.kind} curve", v, field="s")
            flat = np.clip(flat, s0, s1)
        return arr, flat

    def __call__(self, s: float | ArrayLike, order: int = 0) -> np.ndarray:
        """Position or derivative ``d^order P / ds^order`` of the path.

        Args:
            s: parameter value(s) inside :attr:`path_interval`; a scalar or an array.
            order: derivative order (0 = position [m], 1 = [m/unit s], 2 = [m/unit s^2], ...).

        Returns:
            Shape (dim,) for a scalar ``s``, ``s.shape + (dim,)`` for an array (so (k, dim) for
            shape (k,)).

        Raises:
            CurveError: (field ``s``) a parameter is not finite or lies outside the interval;
                (field ``order``) ``order`` is not a non-negative integer.
        """
        if isinstance(order, bool):
            raise CurveError(f"order: derivative order {order!r} must be a non-negative integer",
                             order, field="order")
        try:
            order = operator.index(order)
        except TypeError:
            raise CurveError(f"order: derivative order {order!r} must be a non-negative integer",
                             order, field="order") from None
        if order < 0:
            raise CurveError(f"order: derivative order {order} must be a non-negative integer",
                             order, field="order")
        arr, flat = self._parameters(s)
        values = self._evaluate(flat, order)
        return values.reshape(arr.shape + (self.dim,))

    def knot_parameters(self, samples: int) -> np.ndarray:
        """Parameters of ``samples`` knots spaced uniformly in the curve's parameter.

        Args:
            samples: number of knots, >= 2.

        Returns:
            ``numpy.linspace(s0, s1, samples)``, shape (samples,).

        Raises:
            CurveError: (field ``samples``) ``samples`` is not an integer >= 2.
        """
        n = _as_count(samples, "samples")
        s0, s1 = self.path_interval
        return np.linspace(s0, s1, n)

    def knots(self, samples: int = 9) -> np.ndarray:
        """Cartesian knots at :meth:`knot_parameters` [m].

        Args:
            samples: number of knots, >= 2 (the thesis uses 9).

        Returns:
            Shape (samples, dim) [m].
        """
        return self(self.knot_parameters(samples))

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.points.shape[0]} points, interval={self.path_interval})"


class BezierCurve(Path):
    """Bezier curve of degree ``n = m - 1`` (eq. 3.11-3.13), parameter ``u`` in [0, 1].

    Args:
        points: control points P_0..P_n [m], shape (m, dim), m >= 2.

    Raises:
        CurveError: (field ``path.points``) fewer than 2 points, bad shape, non-finite values.
    """

    kind = "bezier"

    def __init__(self, points: ArrayLike) -> None:
        self.points = _as_points(points, min_points=2, what="a Bezier curve")

    @property
    def degree(self) -> int:
        """Polynomial degree n = number of control points - 1."""
        return self.points.shape[0] - 1

    @property
    def path_interval(self) -> tuple[float, float]:
        return (0.0, 1.0)

    def _evaluate(self, s: np.ndarray, order: int) -> np.ndarray:
        n = self.degree
        if order > n:
            return np.zeros((s.size, self.dim))
        # Hodograph: d^r/du^r P = n!/(n-r)! sum_i (Delta^r P)_i B_{i,n-r}(u).
        ctrl = np.diff(self.points, n=order, axis=0) if order else self.points
        scale = math.perm(n, order)
        # de Casteljau (numerically stable form of the Bernstein sum), vectorised over u.
        u = s[:, None, None]
        q = np.broadcast_to(ctrl, (s.size,) + ctrl.shape)
        for _ in range(ctrl.shape[0] - 1):
            q = (1.0 - u) * q[:, :-1] + u * q[:, 1:]
        return scale * q[:, 0, :]


def bspline_knot_vector(n_points: int, order: int) -> np.ndarray:
    """Non-periodic uniform knot vector of eq. 3.22.

    For control points P_0..P_n (``n = n_points - 1``) and order ``k``: ``t_i = 0`` if ``i < k``,
    ``t_i = i - k + 1`` if ``k <= i <= n``, ``t_i = n - k + 2`` if ``i > n``, for
    ``0 <= i <= n + k``.

    Args:
        n_points: number of control points (n + 1).
        order: B-spline order k, 2 <= k <= n_points.

    Returns:
        The knots t_0..t_{n+k}, shape (n + k + 1,).
    """
    n, k = n_points - 1, order
    i = np.arange(n + k + 1)
    return np.clip(i - k + 1, 0, n - k + 2).astype(float)


def _bspline_basis(t: np.ndarray, k: int, u: np.ndarray) -> np.ndarray:
    """Cox-de Boor blending functions N_{i,k}(u) (eq. 3.20-3.21, 0/0 = 0).

    Args:
        t: knot vector, non-decreasing, length n + k + 1.
        k: order >= 1.
        u: parameters in [t[0], t[-1]], shape (q,).

    Returns:
        N, shape (q, n + 1). ``u = t[-1]`` is put in the last non-empty span so the curve ends on
        the last control point.
    """
    uu = u[:, None]
    n_basis = (t[:-1] <= uu) & (uu < t[1:])
    nonempty = np.flatnonzero(t[:-1] < t[1:])
    if nonempty.size:
        at_end = u >= t[-1]
        if at_end.any():
            n_basis[at_end] = False
            n_basis[at_end, nonempty[-1]] = True
    basis = n_basis.astype(float)
    for p in range(2, k + 1):
        count = len(t) - p  # number of order-p functions
        left_den = t[p - 1:p - 1 + count] - t[:count]
        right_den = t[p:p + count] - t[1:1 + count]
        left_num = (uu - t[:count]) * basis[:, :count]
        right_num = (t[p:p + count] - uu) * basis[:, 1:count + 1]
        left = np.divide(left_num, left_den, out=np.zeros_like(left_num), where=left_den > 0)
        right = np.divide(right_num, right_den, out=np.zeros_like(right_num), where=right_den > 0)
        basis = left + right
    return basis


class BSplineCurve(Path):
    """Open uniform (non-periodic) B-spline of order ``k`` (eq. 3.19-3.22), ``u`` in [0, n - k + 2].

    ``k = 2`` is the control polygon; ``k = m`` (number of points) is the Bezier curve.

    Args:
        points: control points P_0..P_n [m], shape (m, dim), m >= 2; repeats allowed.
        order: order k (degree k - 1), 2 <= k <= m; the thesis uses 4.

    Raises:
        CurveError: (field ``path.points``) bad points; (field ``path.order``) bad order.
    """

    kind = "bspline"

    def __init__(self, points: ArrayLike, order: int = 4) -> None:
        self.points = _as_points(points, min_points=2, what="a B-spline curve")
        m = self.points.shape[0]
        if isinstance(order, bool):
            k = None
        else:
            try:
                k = operator.index(order)
            except TypeError:
                k = None
        if k is None:
            raise CurveError(f"path.order: B-spline order {order!r} must be an integer between 2 "
                             f"and the number of control points ({m})", order, field="path.order")
        if not 2 <= k <= m:
            raise CurveError(f"path.order: B-spline order {k} must be between 2 and the number of "
                             f"control points ({m})", k, field="path.order")
        self.order = k
        self.knot_vector = bspline_knot_vector(m, k)
        self.knot_vector.flags.writeable = False
        # Derivative B-splines: (order k - r, knots t[r:-r], control points Q^(r)).
        self._derivatives: list[tuple[int, np.ndarray, np.ndarray]] = [(k, self.knot_vector, self.points)]

    @property
    def path_interval(self) -> tuple[float, float]:
        return (0.0, float(self.knot_vector[-1]))

    def _derivative_spline(self, r: int) -> tuple[int, np.ndarray, np.ndarray]:
        """Order, knots and control points of the r-th derivative (r < k)."""
        while len(self._derivatives) <= r:
            k, t, ctrl = self._derivatives[-1]
            # Q_i = (k-1) (P_{i+1} - P_i) / (t_{i+k} - t_{i+1}), 0/0 = 0; knots t_1..t_{n+k-1}.
            den = (t[k:k + ctrl.shape[0] - 1] - t[1:ctrl.shape[0]])[:, None]
            diff = (k - 1) * np.diff(ctrl, axis=0)
            q = np.divide(diff, den, out=np.zeros_like(diff), where=den > 0)
            self._derivatives.append((k - 1, t[1:-1], q))
        return self._derivatives[r]

    def basis(self, u: float | ArrayLike) -> np.ndarray:
        """Blending functions N_{i,k}(u) [-].

        Args:
            u: parameter(s) in :attr:`path_interval`.

        Returns:
            Shape (m,) for scalar ``u``, (q, m) for shape (q,).
        """
        arr, flat = self._parameters(u)
        return _bspline_basis(self.knot_vector, self.order, flat).reshape(arr.shape + (-1,))

    def _evaluate(self, s: np.ndarray, order: int) -> np.ndarray:
        if order >= self.order:
            return np.zeros((s.size, self.dim))
        k, t, ctrl = self._derivative_spline(order)
        return _bspline_basis(t, k, s) @ ctrl


class _Parabola:
    """Rogers & Adams parabola through three points, as a polynomial in its chord parameter r.

    P(r) = P0 + (r/d)(P2 - P0) + alpha r (d - r) W, W = (P1 - P0) - x (P2 - P0),
    x = (P1 - P0).(P2 - P0) / d^2, alpha = 1 / (d^2 x (1 - x)), d = |P2 - P0|;
    P(0) = P0, P(x d) = P1, P(d) = P2.
    """

    def __init__(self, p0: np.ndarray, p1: np.ndarray, p2: np.ndarray, index: int) -> None:
        chord = p2 - p0
        d = float(np.linalg.norm(chord))
        scale = max(float(np.abs(np.stack([p0, p1, p2])).max()), 1.0)
        if d <= _CHORD_TOL * scale:
            raise CurveError(f"path.points: control points {index} and {index + 2} coincide at "
                             f"{_fmt(tuple(p0))}; the parabola through points {index}, {index + 1}, "
                             f"{index + 2} has a zero chord", (index, index + 2), field="path.points")
        x = float((p1 - p0) @ chord) / d ** 2
        if not x * (1.0 - x) > _X_TOL:
            raise CurveError(
                f"path.points: control point {index + 1} {_fmt(tuple(p1))} does not project strictly "
                f"inside the chord from point {index} to point {index + 2} (x = {_fmt(x)}, need "
                f"0 < x < 1); parabolic blending would divide by zero or reverse direction there "
                f"(collinear or hairpin triple)", (index, index + 1, index + 2), field="path.points")
        alpha = 1.0 / (d * d * x * (1.0 - x))
        w = (p1 - p0) - x * chord
        self.d, self.x = d, x
        # P(r) = c0 + c1 r + c2 r^2
        self.coef = (p0, chord / d + alpha * d * w, -alpha * w)

    def __call__(self, r: np.ndarray, order: int) -> np.ndarray:
        """d^order P / dr^order at r (shape (q,)) -> (q, dim)."""
        c0, c1, c2 = self.coef
        r = r[:, None]
        if order == 0:
            return c0 + r * (c1 + r * c2)
        if order == 1:
            return c1 + 2.0 * r * c2
        if order == 2:
            return np.broadcast_to(2.0 * c2, (r.shape[0], c2.shape[0])).copy()
        return np.zeros((r.shape[0], c2.shape[0]))


def _reparam(parabola: _Parabola, r0: float, r1: float, lam: np.ndarray, order: int) -> np.ndarray:
    """d^order/dlam^order of P(r0 + r1 lam) = r1^order P^(order)(r0 + r1 lam)."""
    return r1 ** order * parabola(r0 + r1 * lam, order)


class ParabolicBlendCurve(Path):
    """Parabolic blending curve (Rogers & Adams 1976; thesis eq. 3.1-3.10), ``s`` in [0, m - 1].

    Span i (``s`` in [i, i + 1], ``lam = s - i``) runs from P_i to P_{i+1}:

    * first span: the parabola through P_0, P_1, P_2, ``r = lam x d`` (0 to x d);
    * last span: the parabola through the last three points, ``r = x d + lam (d - x d)``;
    * interior span: ``C = (1 - lam) P(r) + lam Q(s')`` with P through P_{i-1}, P_i, P_{i+1},
      Q through P_i, P_{i+1}, P_{i+2}, ``r = x d + lam (d - x d)`` and ``s' = lam x' e``; this is
      eq. 3.1, 3.4 and 3.9 with ``t = lam t0`` (the thesis's ``r(t0) = d`` holds exactly).

    With 3 points the curve is the single parabola (two spans). The curve interpolates every
    control point with a continuous tangent direction at interior points.

    Args:
        points: control points P_0..P_{m-1} [m], shape (m, dim), m >= 3.

    Raises:
        CurveError: (field ``path.points``) fewer than 3 points, coincident consecutive points, or
            a triple whose middle point does not project strictly inside its chord (0 < x < 1).
    """

    kind = "parabolic"

    def __init__(self, points: ArrayLike) -> None:
        self.points = pts = _as_points(points, min_points=3, what="a parabolic blending curve")
        m = pts.shape[0]
        lengths = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        scale = max(float(np.abs(pts).max()), 1.0)
        for i, length in enumerate(lengths):
            if length <= _CHORD_TOL * scale:
                raise CurveError(f"path.points: consecutive control points {i} and {i + 1} coincide at "
                                 f"{_fmt(tuple(pts[i]))}; parabolic blending needs distinct "
                                 f"consecutive points", (i, i + 1), field="path.points")
        parabolas = [_Parabola(pts[j], pts[j + 1], pts[j + 2], j) for j in range(m - 2)]
        # Per span: list of (weight kind, parabola, r0, r1) with r = r0 + lam r1.
        spans: list[tuple[tuple[_Parabola, float, float], tuple[_Parabola, float, float] | None]] = []
        first = parabolas[0]
        spans.append(((first, 0.0, first.x * first.d), None))
        for i in range(1, m - 2):
            p, q = parabolas[i - 1], parabolas[i]
            spans.append(((p, p.x * p.d, p.d * (1.0 - p.x)), (q, 0.0, q.x * q.d)))
        last = parabolas[-1]
        spans.append(((last, last.x * last.d, last.d * (1.0 - last.x)), None))
        self._spans = spans

    @property
    def path_interval(self) -> tuple[float, float]:
        return (0.0, float(self.points.shape[0] - 1))

    def _evaluate(self, s: np.ndarray, order: int) -> np.ndarray:
        n_spans = self.points.shape[0] - 1
        out = np.empty((s.size, self.dim))
        span_of = np.minimum(np.floor(s).astype(int), n_spans - 1)
        for i in np.unique(span_of):
            sel = span_of == i
            lam = s[sel] - i
            (pa, a0, a1), second = self._spans[i]
            # A(lam) = P(a0 + a1 lam): A^(j) = a1^j P^(j)
            val = _reparam(pa, a0, a1, lam, order)
            if second is not None:
                qb, b0, b1 = second
                w = lam[:, None]
                # Leibniz: d^n[(1 - lam) A + lam B] = (1-lam) A^(n) - n A^(n-1) + lam B^(n) + n B^(n-1)
                val = (1.0 - w) * val + w * _reparam(qb, b0, b1, lam, order)
                if order >= 1:
                    val = val + order * (_reparam(qb, b0, b1, lam, order - 1)
                                         - _reparam(pa, a0, a1, lam, order - 1))
            if order == 0:  # exact interpolation of the control points
                val[lam == 0.0] = self.points[i]
                val[lam == 1.0] = self.points[i + 1]
            out[sel] = val
        return out


class KnotPath(Path):
    """The Cartesian knots as given (``curve = "knots"``), piecewise linear, ``s`` in [0, m - 1].

    ``s = i`` is knot i; the first derivative is constant on each segment (at ``s = i`` it is the
    one of segment i, at ``s = m - 1`` the one of the last segment), higher derivatives are zero.

    Args:
        points: knots [m], shape (m, dim), m >= 2.

    Raises:
        CurveError: (field ``path.points``) fewer than 2 points, bad shape, non-finite values.
    """

    kind = "knots"

    def __init__(self, points: ArrayLike) -> None:
        self.points = _as_points(points, min_points=2, what="a knots path")

    @property
    def path_interval(self) -> tuple[float, float]:
        return (0.0, float(self.points.shape[0] - 1))

    def knots(self, samples: int | None = None) -> np.ndarray:
        """The knots themselves [m], shape (m, dim).

        Args:
            samples: ``None`` or the number of points m; any other count is refused.

        Raises:
            CurveError: (field ``path.samples``) ``samples`` differs from the number of points.
        """
        m = self.points.shape[0]
        if samples is not None and (isinstance(samples, bool) or not isinstance(samples, (int, np.integer))
                                    or int(samples) != m):
            raise CurveError(f"path.samples: {samples!r} knots requested, but a knots curve uses its "
                             f"{m} points as knots (leave samples unset or set it to {m})",
                             samples, field="path.samples")
        return self.points.copy()

    def _evaluate(self, s: np.ndarray, order: int) -> np.ndarray:
        m = self.points.shape[0]
        seg = np.minimum(np.floor(s).astype(int), m - 2)
        lam = (s - seg)[:, None]
        p, q = self.points[seg], self.points[seg + 1]
        if order == 0:
            val = (1.0 - lam) * p + lam * q
            on_knot = lam[:, 0] == 0.0
            val[on_knot] = p[on_knot]
            val[lam[:, 0] == 1.0] = q[lam[:, 0] == 1.0]
            return val
        if order == 1:
            return q - p
        return np.zeros((s.size, self.dim))


def make_curve(kind: str, points: ArrayLike, order: int = 4) -> Path:
    """Build the path named by ``kind`` (the ``path.curve`` config field).

    Args:
        kind: ``"bezier"``, ``"bspline"``, ``"parabolic"`` or ``"knots"`` (case-insensitive).
        points: control points (or knots) [m], shape (m, dim).
        order: B-spline order k (used by ``"bspline"`` only).

    Returns:
        The curve.

    Raises:
        CurveError: (field ``path.curve``) unknown kind; any error of the curve's constructor.
    """
    name = kind.strip().lower() if isinstance(kind, str) else None
    if name not in CURVE_KINDS:
        valid = ", ".join(repr(k) for k in CURVE_KINDS)
        raise CurveError(f"path.curve: unknown curve kind {kind!r}; valid kinds are {valid}",
                         kind, field="path.curve")
    if name == "bezier":
        return BezierCurve(points)
    if name == "bspline":
        return BSplineCurve(points, order)
    if name == "parabolic":
        return ParabolicBlendCurve(points)
    return KnotPath(points)
