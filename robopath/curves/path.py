"""The path: a map ``s -> P(s)`` from a parameter interval to Cartesian points [m], with exact
derivatives, and the checks every curve kind shares (points, knot counts, parameters)."""

from __future__ import annotations

import abc
import operator
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from ..exceptions import CurveError

__all__ = ["Path", "as_points", "as_count", "format_value", "S_TOL", "register", "curve_kinds",
           "curve_class", "KINDS"]

#: Relative tolerance for parameters just outside the interval (rounding in s0 + i * step).
S_TOL = 1e-12


def format_value(value: Any) -> str:
    """Format a number or a point compactly for messages."""
    if isinstance(value, (tuple, list, np.ndarray)):
        return "(" + ", ".join(format_value(v) for v in value) + ")"
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.6g}"
    return str(value)


def as_points(points: ArrayLike, *, min_points: int, what: str) -> np.ndarray:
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
        raise CurveError(f"path.points: control point {i} {format_value(point)} is not finite",
                         point, field="path.points")
    arr.flags.writeable = False
    return arr


def as_count(samples: Any, field: str) -> int:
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

    Every kind declares, on its class, what the rest of robopath needs to know of it.

    Attributes:
        points: control points (or knots) [m], shape (m, dim), read-only.
        kind: the ``path.curve`` name (``"bezier"``, ``"bspline"``, ``"parabolic"``,
            ``"knots"``).
        rank: its place in lists of kinds (messages, docs).
        fixed_knots: the points are the knots themselves (``path.samples`` and
            ``path.max_deviation`` do not apply).
        uses_order: the kind has an order (``path.order``: the B-spline).
        continuity: how many derivatives of the point in ``s`` are continuous (a Bezier
            curve: all of them; a B-spline of order k: k - 2; parabolic blending: 1, its
            curvature jumps; the knots: 0). A jerk-limited motion that follows the curve
            exactly needs 2 (:mod:`robopath.reference`).
    """

    points: np.ndarray
    kind: ClassVar[str]
    rank: ClassVar[int] = 100
    fixed_knots: ClassVar[bool] = False
    uses_order: ClassVar[bool] = False

    @property
    def continuity(self) -> int:
        """See the class docstring (every kind declares it)."""
        raise NotImplementedError

    @classmethod
    def build(cls, points: ArrayLike, order: int = 4) -> "Path":
        """The curve of ``points`` [m] (``order``: the kinds that have one)."""
        return cls(points)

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
                raise CurveError(f"s: parameter {format_value(v)} is not finite", v, field="s")
            tol = S_TOL * max(1.0, s1 - s0)
            out = (flat < s0 - tol) | (flat > s1 + tol)
            if out.any():
                v = float(flat[np.flatnonzero(out)[0]])
                raise CurveError(f"s: parameter {format_value(v)} is outside the path interval "
                                 f"[{format_value(s0)}, {format_value(s1)}] of this {self.kind} curve", v, field="s")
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
        n = as_count(samples, "samples")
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


#: The registered curve kinds by name (:func:`register`).
KINDS: dict[str, type[Path]] = {}


def register(cls: type[Path]) -> type[Path]:
    """Class decorator: add a curve kind to the registry, by its ``kind``."""
    KINDS[cls.kind] = cls
    return cls


def curve_kinds() -> tuple[str, ...]:
    """Every registered kind, in the order of their ``rank``."""
    return tuple(sorted(KINDS, key=lambda k: (KINDS[k].rank, k)))


def curve_class(kind: str) -> type[Path]:
    """The class of curve kind ``kind``."""
    return KINDS[kind]
