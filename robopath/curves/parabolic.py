"""Parabolic blending (Rogers & Adams 1976; thesis eq. 3.1-3.10 with its typos fixed).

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


import numpy as np
from numpy.typing import ArrayLike

from ..exceptions import CurveError
from .path import Path, as_points, format_value, register

__all__ = ["ParabolicBlendCurve"]

# Smallest admissible x (1 - x) for a parabolic triple, and relative chord length.
_X_TOL = 1e-9
_CHORD_TOL = 1e-12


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
                             f"{format_value(tuple(p0))}; the parabola through points {index}, {index + 1}, "
                             f"{index + 2} has a zero chord", (index, index + 2), field="path.points")
        x = float((p1 - p0) @ chord) / d ** 2
        if not x * (1.0 - x) > _X_TOL:
            raise CurveError(
                f"path.points: control point {index + 1} {format_value(tuple(p1))} does not project strictly "
                f"inside the chord from point {index} to point {index + 2} (x = {format_value(x)}, need "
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


@register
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
    rank = 30
    #: Path.continuity (the curvature jumps where a blend meets a line).
    continuity = 1

    def __init__(self, points: ArrayLike) -> None:
        self.points = pts = as_points(points, min_points=3, what="a parabolic blending curve")
        m = pts.shape[0]
        lengths = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        scale = max(float(np.abs(pts).max()), 1.0)
        for i, length in enumerate(lengths):
            if length <= _CHORD_TOL * scale:
                raise CurveError(f"path.points: consecutive control points {i} and {i + 1} coincide at "
                                 f"{format_value(tuple(pts[i]))}; parabolic blending needs distinct "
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
