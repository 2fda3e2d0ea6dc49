"""A start for long paths: the optimum on every k-th knot, its timing interpolated.

From the uniformly scaled start, IPOPT walks a long path's time down from far above the
optimum: the worst span sets the scale of all of them (a clamped path's first and last spans,
which must reach speed within one short interval, stretch a 1025-knot Example 1 to 385 s
against an optimum of 5.73 s), and it needed 138 iterations at 1025 knots against 36 at 257.
Here the same problem is first solved on a subset of the knots (every ``k``-th, the last one
always, at most :data:`COARSE_SPANS` spans), and the time at which that optimum passes each
of its knots is interpolated at every knot (a monotone cubic, PCHIP, in the knots' cumulative
chord length in joint space with each joint measured in its own range of motion, so that
knots chosen unevenly, by ``path.max_deviation`` or from a planner's file, are timed by where
they lie). The interpolated intervals are a start only: the sparse optimiser scales them to
feasibility and solves the whole problem from there.
"""

from __future__ import annotations

import numpy as np

from ..constraints import ConstraintEvaluator, interval_lower_bounds

__all__ = ["COARSE_ABOVE", "COARSE_SPANS", "coarse_knots", "interpolate_timing"]

#: Paths of more spans than this start from the coarse optimum (at 129 knots and fewer the
#: uniform start is as good: benchmarks/bench_long_paths.py).
COARSE_ABOVE = 128
#: The coarse problem's spans (at most).
COARSE_SPANS = 64


def coarse_knots(n: int) -> np.ndarray:
    """The indices of the coarse problem's knots among ``n``: every ``k``-th, and the last.

    A last coarse span shorter than half the others is merged into the one before it.
    """
    step = -(-(n - 1) // COARSE_SPANS)
    idx = np.arange(0, n, step)
    if idx[-1] != n - 1:
        if (n - 1 - idx[-1]) * 2 < step and len(idx) > 2:
            idx = idx[:-1]
        idx = np.concatenate([idx, [n - 1]])
    return idx


def chord_parameter(knots: np.ndarray) -> np.ndarray:
    """Each knot's cumulative chord length in joint space, every joint in units of its range
    of motion (a joint that does not move counts nothing), from 0 to 1; the knot index where
    nothing moves at all."""
    knots = np.asarray(knots, dtype=float)
    span = np.ptp(knots, axis=0)
    scaled = knots[:, span > 0] / span[span > 0]
    step = np.linalg.norm(np.diff(scaled, axis=0), axis=1)
    u = np.concatenate([[0.0], np.cumsum(step)])
    if u[-1] <= 0:
        return np.linspace(0.0, 1.0, len(knots))
    # Coincident knots (a pause in the path) still get distinct parameters.
    u = u + 1e-9 * u[-1] * np.arange(len(u)) / max(len(u) - 1, 1)
    return u / u[-1]


def real_knot_times(h: np.ndarray, boundary: str) -> np.ndarray:
    """The times at which a spline with intervals ``h`` passes its given knots (the virtual
    knots of ``boundary = "rest"`` skipped) [s]."""
    t = np.concatenate([[0.0], np.cumsum(h)])
    if boundary != "rest":
        return t
    return np.concatenate([[t[0]], t[2:-2], [t[-1]]])


def intervals_from_times(t: np.ndarray, boundary: str) -> np.ndarray:
    """Knot intervals from the times of the given knots; at rest the first and last are
    split in two halves, the virtual knots in their middle [s]."""
    d = np.diff(t)
    if boundary != "rest":
        return d
    if len(d) == 1:
        return np.full(3, d[0] / 3.0)
    return np.concatenate([[d[0] / 2] * 2, d[1:-1], [d[-1] / 2] * 2])


def coarse_problem(ev, lower: np.ndarray) -> tuple[ConstraintEvaluator, np.ndarray, np.ndarray]:
    """The evaluator on the coarse knots (:func:`coarse_knots`), its intervals' lower bounds
    (eq. 4.17, with the problem's smallest as the floor) and their indices."""
    idx = coarse_knots(len(ev.knots))
    knots = ev.knots[idx]
    coarse = ConstraintEvaluator(knots, ev.limits, ev.robot, ev.samples_per_span, ev.refine,
                                 ev.tip_method, ev.certify, ev.boundary, ev.limited_only)
    low = interval_lower_bounds(knots, ev.limits, floor=float(np.min(lower)),
                                boundary=ev.boundary)
    return coarse, low, idx


def interpolate_timing(knots: np.ndarray, idx: np.ndarray, h_coarse: np.ndarray,
                       boundary: str) -> np.ndarray:
    """Every knot's interval from the coarse problem's optimum ``h_coarse`` on the knots
    ``idx`` (module docstring) [s]."""
    from scipy.interpolate import PchipInterpolator

    u = chord_parameter(knots)
    t = real_knot_times(np.asarray(h_coarse, dtype=float), boundary)
    times = PchipInterpolator(u[idx], t)(u)
    return intervals_from_times(times, boundary)
