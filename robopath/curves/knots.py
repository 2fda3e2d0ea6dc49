"""The Cartesian knots themselves: piecewise linear, ``s`` in [0, m - 1]; ``knots()`` returns
them (and refuses any other count)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..exceptions import CurveError
from .path import Path, as_points, register

__all__ = ["KnotPath"]


@register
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
    rank = 40
    #: Path.continuity (the segments meet in position only).
    continuity = 0
    fixed_knots = True

    def __init__(self, points: ArrayLike) -> None:
        self.points = as_points(points, min_points=2, what="a knots path")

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
