"""Cartesian path curves (thesis section 3.2): a registry of kinds, one module each.

Every curve is a :class:`~robopath.curves.path.Path`: a map ``s -> P(s)`` from a parameter interval ``(s0, s1)`` to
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

Each kind is one module of this package, a :class:`~robopath.curves.path.Path` subclass
decorated with :func:`register`; the package imports every module it holds, so a new curve
kind is one new module (docs/architecture.md).
"""

from __future__ import annotations

import importlib
import pkgutil

from numpy.typing import ArrayLike

from ..exceptions import CurveError
from .bezier import BezierCurve
from .bspline import BSplineCurve, bspline_knot_vector
from .knots import KnotPath
from .parabolic import ParabolicBlendCurve
from .path import Path, curve_class, curve_kinds, register
from .path import KINDS as _KINDS

__all__ = ["CURVE_KINDS", "Path", "BezierCurve", "BSplineCurve", "ParabolicBlendCurve",
           "KnotPath", "make_curve", "bspline_knot_vector", "register", "curve_kinds",
           "curve_class"]

for _module in sorted(m.name for m in pkgutil.iter_modules(__path__)):
    if _module != "path":
        importlib.import_module(f".{_module}", __name__)     # registers its kind

#: Valid values of ``kind`` for :func:`make_curve` (the ``path.curve`` config field).
CURVE_KINDS: tuple[str, ...] = curve_kinds()


def make_curve(kind: str, points: ArrayLike, order: int = 4) -> Path:
    """Build the path named by ``kind`` (the ``path.curve`` config field).

    Args:
        kind: a registered kind (:func:`curve_kinds`: ``"bezier"``, ``"bspline"``,
            ``"parabolic"``, ``"knots"``), case-insensitive.
        points: control points (or knots) [m], shape (m, dim).
        order: the order of the kinds that have one (the B-spline's k).

    Returns:
        The curve.

    Raises:
        CurveError: (field ``path.curve``) unknown kind; any error of the curve's constructor.
    """
    name = kind.strip().lower() if isinstance(kind, str) else None
    if name not in _KINDS:
        valid = ", ".join(repr(k) for k in curve_kinds())
        raise CurveError(f"path.curve: unknown curve kind {kind!r}; valid kinds are {valid}",
                         kind, field="path.curve")
    return _KINDS[name].build(points, order)
