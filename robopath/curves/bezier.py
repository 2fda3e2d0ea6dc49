"""Bezier curve of any degree, Bernstein basis (thesis eq. 3.11-3.13), ``s = u`` in [0, 1];
derivatives through the hodograph (differences of the control points)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .path import Path, as_points, register

__all__ = ["BezierCurve"]


@register
class BezierCurve(Path):
    """Bezier curve of degree ``n = m - 1`` (eq. 3.11-3.13), parameter ``u`` in [0, 1].

    Args:
        points: control points P_0..P_n [m], shape (m, dim), m >= 2.

    Raises:
        CurveError: (field ``path.points``) fewer than 2 points, bad shape, non-finite values.
    """

    kind = "bezier"
    rank = 10
    #: Path.continuity (a polynomial: every derivative).
    continuity = 1000

    def __init__(self, points: ArrayLike) -> None:
        self.points = as_points(points, min_points=2, what="a Bezier curve")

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
