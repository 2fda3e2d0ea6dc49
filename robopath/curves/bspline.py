"""Order ``k`` B-spline on the non-periodic uniform knot vector of eq. 3.22, Cox-de Boor
recursion (eq. 3.20-3.21, 0/0 = 0), ``s = u`` in [0, n - k + 2]; derivatives are B-splines of
order ``k - 1`` on differenced control points."""

from __future__ import annotations

import operator

import numpy as np
from numpy.typing import ArrayLike

from ..exceptions import CurveError
from .path import Path, as_points, register

__all__ = ["BSplineCurve", "bspline_knot_vector"]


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


def bspline_basis(t: np.ndarray, k: int, u: np.ndarray) -> np.ndarray:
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


@register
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
    rank = 20

    @property
    def continuity(self) -> int:
        """Path.continuity: order k - 2 (a B-spline of order k is C^(k-2))."""
        return self.order - 2
    uses_order = True

    @classmethod
    def build(cls, points: ArrayLike, order: int = 4) -> "BSplineCurve":
        return cls(points, order)

    def __init__(self, points: ArrayLike, order: int = 4) -> None:
        self.points = as_points(points, min_points=2, what="a B-spline curve")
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
        return bspline_basis(self.knot_vector, self.order, flat).reshape(arr.shape + (-1,))

    def _evaluate(self, s: np.ndarray, order: int) -> np.ndarray:
        if order >= self.order:
            return np.zeros((s.size, self.dim))
        k, t, ctrl = self._derivative_spline(order)
        return bspline_basis(t, k, s) @ ctrl
