"""The joint spline (thesis §3.3): a clamped cubic spline in time through the joint knots.

For each joint, the knot accelerations ``w`` solve the symmetric tridiagonal system of eq. 3.26
(zero velocity at both ends); between knots the acceleration is linear (eq. 3.27), the position
cubic (eq. 3.28), the velocity quadratic (eq. 3.29, whose second brace is printed with the wrong
sign: the derivative of eq. 3.28 *subtracts* ``theta_i/h_i - h_i w_i/6``) and the jerk constant
(eq. 3.30). One tridiagonal solve serves every joint at once, O(n): LAPACK ``gtsv`` through
``scipy.linalg.lapack``, the very routine ``scipy.linalg.solve_banded`` calls for a (1, 1)-banded
matrix, called directly to skip the wrapper's checks (17 us -> 6 us for 9 knots, which matters
in the optimisers' inner loop; ``tests/test_spline.py`` checks it against ``solve_banded``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.linalg.lapack import dgtsv

__all__ = ["JointSpline", "SplineBatch", "knot_accelerations", "knot_accelerations_batch",
           "rest_knots", "BOUNDARIES"]

#: The spline's end conditions: "clamped" (zero end velocity, the thesis's eq. 3.26) or
#: "rest" (zero end velocity and acceleration, with two virtual knots; Lin, Chang & Luh 1983).
BOUNDARIES = ("clamped", "rest")


def knot_accelerations_batch(knots: np.ndarray, H: np.ndarray) -> np.ndarray:
    """Knot accelerations of the clamped cubic spline (eq. 3.26) for many interval vectors.

    The B tridiagonal systems are solved as one block-diagonal system by LAPACK ``gtsv``
    (zero couplings between consecutive systems): the one assembly of eq. 3.26 in robopath,
    used by :func:`knot_accelerations` (B = 1) and by the optimisers' batched checks.

    Args:
        knots: joint positions at the knots, (n, J) [rad, m].
        H: knot intervals, (B, n-1) [s], all positive.

    Returns:
        Accelerations at the knots, (B, n, J) [rad/s^2, m/s^2].
    """
    K = np.asarray(knots, dtype=float)
    H = np.atleast_2d(np.asarray(H, dtype=float))
    n, J = K.shape
    B = H.shape[0]
    slope = np.diff(K, axis=0)[None] / H[:, :, None]       # (B, n-1, J)
    diag = np.empty((B, n))
    diag[:, 0], diag[:, -1] = 2 * H[:, 0], 2 * H[:, -1]
    diag[:, 1:-1] = 2 * (H[:, :-1] + H[:, 1:])
    rhs = np.empty((B, n, J))
    rhs[:, 0] = slope[:, 0]
    rhs[:, 1:-1] = slope[:, 1:] - slope[:, :-1]
    rhs[:, -1] = -slope[:, -1]
    rhs *= 6.0
    off = np.zeros((B, n))
    off[:, :-1] = H                       # zero between consecutive systems
    off = off.reshape(-1)[:-1]
    _, _, _, acc, info = dgtsv(off, diag.reshape(-1), off.copy(), rhs.reshape(B * n, J),
                               overwrite_b=True)
    if info != 0:  # pragma: no cover - strictly diagonally dominant for positive h
        raise ValueError(f"the spline system is singular for intervals {H.tolist()}")
    return acc.reshape(B, n, J)


def knot_accelerations(knots: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Knot accelerations of the clamped cubic spline (eq. 3.26).

    Args:
        knots: joint positions at the knots, (n, J) [rad].
        h: knot intervals, (n-1,) [s], all positive.

    Returns:
        Accelerations at the knots, (n, J) [rad/s^2].
    """
    return knot_accelerations_batch(knots, np.asarray(h, dtype=float)[None])[0]


def rest_knots(knots: np.ndarray, h: np.ndarray) -> np.ndarray:
    """The knots of a rest-to-rest spline: the real ones with the two virtual knots filled in.

    Lin, Chang & Luh (1983): two extra knots, free in position, in the first and last spans, so
    that the clamped cubic spline (zero end velocities) also has zero end accelerations. With
    ``w_0 = w_{N-1} = 0`` the N equations of eq. 3.26 are linear in the N - 2 inner knot
    accelerations and the two virtual positions; ordered (v1, w_1, ..., w_{N-2}, v2) they form
    a (2, 2)-banded system, solved for every joint at once.

    Args:
        knots: the real knots, (n, J) [rad, m], n >= 2.
        h: the intervals of the n + 1 spans, virtual ones included, (n + 1,) [s].

    Returns:
        (n + 2, J): knot 0, the virtual knot, knots 1..n-2, the virtual knot, knot n-1.
    """
    from scipy.linalg import solve_banded

    Q = np.asarray(knots, dtype=float)
    h = np.asarray(h, dtype=float).reshape(-1)
    n, J = Q.shape
    N = n + 2
    if len(h) != N - 1:
        raise ValueError(f"{n} knots at rest need {N - 1} intervals (virtual ones included), "
                         f"got {len(h)}")
    P = np.zeros((N, J))
    P[0], P[N - 1] = Q[0], Q[-1]
    P[2:N - 2] = Q[1:-1]
    known = np.ones(N, dtype=bool)
    known[[1, N - 2]] = False
    col = {1: 0, N - 2: N - 1}                  # unknown positions' columns; w_k -> column k
    ab = np.zeros((5, N))                       # banded storage: ab[2 + r - c, c] = A[r, c]
    rhs = np.zeros((N, J))

    def put(r: int, c: int, v: float) -> None:
        ab[2 + r - c, c] += v

    for i in range(N):
        # Row i of eq. 3.26 written as sum(coefficients) = 0: acceleration terms and position
        # terms; unknown ones go to the matrix, known ones to the right-hand side.
        acc = {}
        pos = {}
        if i == 0:
            acc = {1: h[0]}                                   # 2 h0 w0 + h0 w1 (w0 = 0)
            pos = {0: 6 / h[0], 1: -6 / h[0]}                 # - 6 (P1 - P0) / h0
        elif i == N - 1:
            acc = {N - 2: h[N - 2]}
            pos = {N - 1: 6 / h[N - 2], N - 2: -6 / h[N - 2]}
        else:
            a, b = h[i - 1], h[i]
            acc = {i - 1: a, i: 2 * (a + b), i + 1: b}
            pos = {i + 1: -6 / b, i: 6 / b + 6 / a, i - 1: -6 / a}
        for k, v in acc.items():
            if 1 <= k <= N - 2:
                put(i, k, v)
        for k, v in pos.items():
            if known[k]:
                rhs[i] -= v * P[k]
            else:
                put(i, col[k], v)
    x = solve_banded((2, 2), ab, rhs)
    P[1], P[N - 2] = x[0], x[N - 1]
    return P


@dataclass(frozen=True)
class JointSpline:
    """Clamped cubic splines through joint knots, one per joint, on shared knot times.

    Build with :meth:`fit`. Attributes:
        knots: joint positions at the knots, (n, J) [rad].
        h: knot intervals, (n-1,) [s].
        times: knot times, (n,) [s], starting at 0.
        acc: accelerations at the knots, (n, J) [rad/s^2].
        jerk: constant jerk of each span, (n-1, J) [rad/s^3].
        vel: velocities at the knots, (n, J) [rad/s] (zero at both ends).
    """

    knots: np.ndarray
    h: np.ndarray
    times: np.ndarray = field(repr=False)
    acc: np.ndarray = field(repr=False)
    jerk: np.ndarray = field(repr=False)
    vel: np.ndarray = field(repr=False)

    @classmethod
    def fit(cls, knots: np.ndarray, h: np.ndarray) -> "JointSpline":
        """Fit the splines.

        Args:
            knots: joint positions at the knots, (n, J) [rad], n >= 2.
            h: knot intervals, (n-1,) [s], all positive and finite.

        Returns:
            The fitted splines.

        Raises:
            ValueError: wrong shapes or non-positive intervals.
        """
        knots = np.asarray(knots, dtype=float)
        if knots.ndim == 1:
            knots = knots[:, None]
        h = np.asarray(h, dtype=float).reshape(-1)
        if len(knots) < 2 or len(h) != len(knots) - 1:
            raise ValueError(f"{len(knots)} knots need {len(knots) - 1} intervals, got {len(h)}")
        if not np.all(np.isfinite(h)) or np.any(h <= 0):
            raise ValueError(f"knot intervals must be positive and finite, got {h.tolist()}")
        acc = knot_accelerations(knots, h)
        return cls._from_accelerations(knots, h, acc)

    @classmethod
    def fit_rest(cls, knots: np.ndarray, h: np.ndarray) -> "JointSpline":
        """Fit a rest-to-rest spline: zero velocity and acceleration at both ends.

        Args:
            knots: the real knots, (n, J) [rad, m].
            h: the n + 1 intervals, the two virtual spans included [s].

        Returns:
            The spline through the n + 2 knots of :func:`rest_knots`.
        """
        knots = np.asarray(knots, dtype=float)
        if knots.ndim == 1:
            knots = knots[:, None]
        h = np.asarray(h, dtype=float).reshape(-1)
        if len(knots) < 2 or len(h) != len(knots) + 1:
            raise ValueError(f"{len(knots)} knots at rest need {len(knots) + 1} intervals, "
                             f"got {len(h)}")
        if not np.all(np.isfinite(h)) or np.any(h <= 0):
            raise ValueError(f"knot intervals must be positive and finite, got {h.tolist()}")
        return cls.fit(rest_knots(knots, h), h)

    @classmethod
    def _from_accelerations(cls, knots: np.ndarray, h: np.ndarray,
                            acc: np.ndarray) -> "JointSpline":
        hh = h[:, None]
        jerk = np.diff(acc, axis=0) / hh                                  # eq. 3.30
        slope = np.diff(knots, axis=0) / hh
        vel = np.empty_like(knots)
        vel[:-1] = slope - hh * (2 * acc[:-1] + acc[1:]) / 6              # eq. 3.29 at t_i
        vel[-1] = slope[-1] + h[-1] * (acc[-2] + 2 * acc[-1]) / 6         # eq. 3.29 at t_n
        times = np.concatenate([[0.0], np.cumsum(h)])
        times[-1] = np.sum(h)       # T exactly as PlanResult.total_time sums it (pairwise)
        return cls(knots, h, times, acc, jerk, vel)

    @property
    def duration(self) -> float:
        """Total time T = sum of the intervals [s]."""
        return float(self.times[-1])

    @property
    def n_joints(self) -> int:
        """Number of joints J."""
        return self.knots.shape[1]

    def span_of(self, t: np.ndarray) -> np.ndarray:
        """Index of the span holding each time (the last span holds T itself)."""
        idx = np.searchsorted(self.times, t, side="right") - 1
        return np.clip(idx, 0, len(self.h) - 1)

    def __call__(self, t: float | np.ndarray, order: int = 0) -> np.ndarray:
        """Evaluate the splines or their time derivatives.

        Args:
            t: times in [0, T], scalar or (k,) [s].
            order: 0 position [rad], 1 velocity [rad/s], 2 acceleration [rad/s^2],
                3 jerk [rad/s^3] (piecewise constant; at a knot, the following span's).

        Returns:
            (J,) for a scalar time, else (k, J).
        """
        tt = np.asarray(t, dtype=float)
        scalar = tt.ndim == 0
        tt = np.atleast_1d(tt)
        i = self.span_of(tt)
        tau = (tt - self.times[i])[:, None]            # time since the span's start
        q0, v0, a0, j = self.knots[i], self.vel[i], self.acc[i], self.jerk[i]
        if order == 0:
            out = q0 + tau * (v0 + tau * (a0 / 2 + tau * j / 6))
        elif order == 1:
            out = v0 + tau * (a0 + tau * j / 2)
        elif order == 2:
            out = a0 + tau * j
        elif order == 3:
            out = np.array(j, dtype=float)
        elif order > 3:
            out = np.zeros_like(q0)
        else:
            raise ValueError(f"order must be >= 0, got {order}")
        return out[0] if scalar else out

    def state(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration at many times in one pass.

        Args:
            t: times in [0, T], (k,) [s].

        Returns:
            ``(q, v, a)``, each (k, J) [rad, rad/s, rad/s^2].
        """
        tt = np.asarray(t, dtype=float).reshape(-1)
        i = np.searchsorted(self.times, tt, side="right") - 1
        np.clip(i, 0, len(self.h) - 1, out=i)
        tau = (tt - self.times[i])[:, None]
        a0, j = self.acc[i], self.jerk[i]
        acc = a0 + tau * j
        vel = self.vel[i] + tau * (a0 + 0.5 * tau * j)
        pos = self.knots[i] + tau * (self.vel[i] + tau * (0.5 * a0 + tau * j / 6))
        return pos, vel, acc

    def sample_times(self, per_span: int) -> np.ndarray:
        """``per_span`` evenly spaced times in every span, both ends included, no duplicates.

        Args:
            per_span: points per span including its two ends (>= 2).

        Returns:
            Sorted times, ((per_span - 1) (n - 1) + 1,) [s].
        """
        frac = np.linspace(0.0, 1.0, per_span)[:-1]
        t = (self.times[:-1, None] + self.h[:, None] * frac[None, :]).reshape(-1)
        return np.concatenate([t, [self.times[-1]]])


class SplineBatch:
    """Many sets of intervals through the same clamped knots, for the batched checks.

    The optimisers' hot path (:meth:`robopath.constraints.ConstraintEvaluator.violation_batch`)
    solves the B tridiagonal systems of eq. 3.26 at once and lets each exact family take its
    extremes from the knot and span quantities below (their own batched closed forms:
    :meth:`robopath.constraints.family.ExactFamily.batch_extremes`).

    Args:
        knots: joint knots, (n, J) [rad, m].
        H: knot intervals, (B, n-1) [s].

    Attributes:
        size: B.
        knots, H: as given.
        acc: knot accelerations (B, n, J) (eq. 3.26).
        jerk: each span's jerk (B, n-1, J) (eq. 3.30).
        v0, v1: each span's velocity at its start and its end (B, n-1, J) (eq. 3.29).
        vbar: each span's velocity where its acceleration crosses zero, else at its start
            (eq. 4.11).
    """

    def __init__(self, knots: np.ndarray, H: np.ndarray) -> None:
        self.knots = np.asarray(knots, dtype=float)
        self.H = np.atleast_2d(np.asarray(H, dtype=float))
        self.size = self.H.shape[0]
        hh = self.H[:, :, None]
        slope = np.diff(self.knots, axis=0)[None] / hh
        self.acc = knot_accelerations_batch(self.knots, self.H)
        a0, a1 = self.acc[:, :-1], self.acc[:, 1:]
        da = a1 - a0
        self.jerk = da / hh
        self.v0 = slope - hh * (2 * a0 + a1) / 6
        self.v1 = slope + hh * (a0 + 2 * a1) / 6
        with np.errstate(divide="ignore", invalid="ignore"):
            self.vbar = np.where(a0 * a1 < 0, self.v0 - a0 * a0 * hh / (2 * da), self.v0)
        self._range: tuple[np.ndarray, np.ndarray] | None = None

    def velocity_range(self) -> tuple[np.ndarray, np.ndarray]:
        """Each span's least and largest velocity (B, n-1, J) (exact: eq. 4.11)."""
        if self._range is None:
            v0, v1, vbar = self.v0, self.v1, self.vbar
            self._range = (np.minimum(np.minimum(v0, v1), vbar),
                           np.maximum(np.maximum(v0, v1), vbar))
        return self._range

    def spline(self, b: int) -> "JointSpline":
        """The spline of the ``b``-th set of intervals."""
        return JointSpline.fit(self.knots, self.H[b])
