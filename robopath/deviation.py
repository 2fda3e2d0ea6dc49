"""Path fidelity: how far the timed tip strays from the designed curve.

The spline interpolates the knots, but between them its shape depends on the intervals, so the
tip leaves the designed curve. :func:`path_deviation` samples the timed trajectory (64 points
per span; on long paths 16, then 64 in the spans near the largest distance), finds for every sample the nearest point of the designed curve (a dense polyline of
the curve, then Newton steps on the curve's parameter with its exact derivatives) and reports
the maximum and the RMS over time of that distance, and where the maximum is (time, span).
With a planned orientation, the largest orientation error is reported too (on long paths from
the 16 samples per span).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PathDeviation", "path_deviation", "CurveNearest"]

#: Samples per span of the deviation check.
SAMPLES_PER_SPAN = 64
#: On paths of more than this many samples in all (from 130 clamped knots), the spans are sampled
#: at :data:`COARSE_PER_SPAN` first (the RMS comes from these) and the spans whose coarse
#: maximum is within :data:`REFINE_WITHIN` of the largest are sampled again at
#: :data:`SAMPLES_PER_SPAN` for the maximum (1000 knots: 0.23 s was the whole check).
DENSE_UP_TO = 8192
COARSE_PER_SPAN = 16
REFINE_WITHIN = 0.2


@dataclass
class PathDeviation:
    """The tip's distance from the designed curve over the timed trajectory.

    Attributes:
        max: the largest distance [m].
        rms: the root mean square over time [m].
        time: when the largest occurs [s].
        span: in which knot interval (0-based).
        orientation_max: the largest orientation error [rad] (None without an orientation).
    """

    max: float
    rms: float
    time: float
    span: int
    orientation_max: float | None = None

    def to_dict(self) -> dict:
        out = {"max": self.max, "rms": self.rms, "time": self.time, "span": self.span}
        if self.orientation_max is not None:
            out["orientation_max_deg"] = float(np.degrees(self.orientation_max))
        return out


#: Query batches of at most this many points find their nearest polyline point by brute force
#: (one matrix product per chunk); larger ones by a KD tree (``scipy.spatial``, whose import
#: alone costs a short plan 0.3 s).
BRUTE_FORCE_QUERIES = 2048


class CurveNearest:
    """Nearest points of a curve: a dense polyline, refined by Newton steps in the parameter.

    Args:
        curve: the designed curve.
        samples: points of the polyline.
        queries: the largest batch of points expected per :meth:`distance` call; above
            :data:`BRUTE_FORCE_QUERIES` the KD tree is built now (else on first need).
    """

    def __init__(self, curve, samples: int = 4001, queries: int | None = None) -> None:
        self.curve = curve
        s0, s1 = curve.path_interval
        self.s = np.linspace(s0, s1, samples)
        self.points = np.asarray(curve(self.s), dtype=float)[:, :2]
        self._sq = np.einsum("ij,ij->i", self.points, self.points)
        self._tree = None
        if queries is not None and queries > BRUTE_FORCE_QUERIES:
            self.tree()

    def tree(self):
        """The polyline's KD tree (built once)."""
        if self._tree is None:
            from scipy.spatial import cKDTree

            self._tree = cKDTree(self.points)
        return self._tree

    def nearest_index(self, p: np.ndarray) -> np.ndarray:
        """The index of each point's nearest polyline point, (k,) for (k, 2) points."""
        if len(p) > BRUTE_FORCE_QUERIES:
            return self.tree().query(p)[1]
        idx = np.empty(len(p), dtype=int)
        for a in range(0, len(p), 256):
            chunk = p[a:a + 256]
            d2 = self._sq[None, :] - 2.0 * (chunk @ self.points.T)   # |p|^2 is common to a row
            idx[a:a + 256] = np.argmin(d2, axis=1)
        return idx

    def distance(self, p: np.ndarray) -> np.ndarray:
        """Distance of each point (k, 2) to the curve [m]."""
        p = np.atleast_2d(np.asarray(p, dtype=float))
        idx = self.nearest_index(p)
        s = self.s[idx]
        s0, s1 = self.curve.path_interval
        for _ in range(4):  # Newton on d/ds |c(s) - p|^2 / 2 = (c - p) . c' = 0
            c = np.asarray(self.curve(s), dtype=float)[:, :2]
            d1 = np.asarray(self.curve(s, 1), dtype=float)[:, :2]
            d2 = np.asarray(self.curve(s, 2), dtype=float)[:, :2]
            g = np.sum((c - p) * d1, axis=1)
            h = np.sum(d1 * d1, axis=1) + np.sum((c - p) * d2, axis=1)
            step = np.where(h > 1e-12, g / np.where(h > 1e-12, h, 1.0), 0.0)
            s = np.clip(s - step, s0, s1)
        c = np.asarray(self.curve(s), dtype=float)[:, :2]
        refined = np.linalg.norm(c - p, axis=1)
        coarse = np.linalg.norm(self.points[idx] - p, axis=1)
        return np.minimum(refined, coarse)


def path_deviation(problem, spline, nearest: CurveNearest | None = None) -> PathDeviation | None:
    """The tip's deviation from the problem's designed curve along ``spline`` (None for a
    joint-space path, which has no designed curve)."""
    if problem.curve is None or problem.robot.geometry is None:
        return None
    nearest = nearest or CurveNearest(problem.curve)
    m = len(spline.h)
    per_span = SAMPLES_PER_SPAN if m * SAMPLES_PER_SPAN <= DENSE_UP_TO else COARSE_PER_SPAN
    t = spline.sample_times(per_span)
    q = spline(t)
    d = nearest.distance(problem.robot.forward_kinematics(q))
    # RMS over time: the samples are uniform within each span; weight by the span's length.
    span = np.clip(np.searchsorted(spline.times, t, side="right") - 1, 0, m - 1)
    w = spline.h[span] / (per_span - 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    rms = float(np.sqrt(np.sum(w * d * d) / np.sum(w)))
    i = int(np.argmax(d))
    best, t_best, span_best = float(d[i]), float(t[i]), int(span[i])
    if per_span < SAMPLES_PER_SPAN:
        # The maximum, densely, in the spans whose coarse maximum comes near the largest.
        worst = np.full(m, -np.inf)
        np.maximum.at(worst, span, d)
        near = np.flatnonzero(worst >= (1.0 - REFINE_WITHIN) * best)
        frac = np.linspace(0.0, 1.0, SAMPLES_PER_SPAN)
        tt = (spline.times[near][:, None] + spline.h[near][:, None] * frac).reshape(-1)
        dd = nearest.distance(problem.robot.forward_kinematics(spline(tt)))
        k = int(np.argmax(dd))
        if dd[k] > best:
            best, t_best, span_best = float(dd[k]), float(tt[k]), int(near[k // len(frac)])
    orient = None
    if problem.orientation_knots is not None:
        # The designed orientation between knots: the knots' angles, linear in time per span.
        times = spline.times
        if len(times) == len(problem.orientation_knots) + 2:  # "rest": skip the virtual knots
            times = np.concatenate([times[:1], times[2:-2], times[-1:]])
        want = np.interp(t, times, problem.orientation_knots)
        got = problem.robot.orientation(q)
        err = np.abs((got - want + np.pi) % (2 * np.pi) - np.pi)
        orient = float(np.max(err))
    return PathDeviation(best, rms, t_best, span_best, orient)
