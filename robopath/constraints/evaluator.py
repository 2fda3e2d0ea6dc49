"""Constraints on a joint trajectory (thesis §4.3, eq. 4.3-4.17).

Given the joint knots and the knot intervals, :class:`ConstraintEvaluator` fits the joint spline
and returns, per constraint and joint, the extreme values reached over the whole trajectory and the
signed margin to each limit. Exact extrema are used where the maths gives them:

- acceleration is linear per span, so its extremes are at the knots (eq. 4.13);
- jerk is constant per span (eq. 4.14);
- velocity is quadratic per span: extremes at the knots or where the acceleration crosses zero
  (eq. 4.11);
- position is cubic per span: extremes at the knots or at the roots of the velocity.

Torque (Pinocchio RNEA, eq. 4.15) and the tip's acceleration magnitude (eq. 4.16) have no closed
form: they are sampled at ``samples_per_span`` evenly spaced times per span (both ends included),
and each worst sample is then refined on a grid 16 times finer around it, finished by a parabola
through the three best points. The reported extreme is within 0.1 % of the true one (tested against
sampling at 4000 points per span). Every sampled local extreme within 2 % of the worst is
refined, since an optimum puts several peaks on a limit at once.

Everything here is SI (rad, rad/s, ..., N m, m/s^2).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from scipy.linalg.lapack import dgtsv as _dgtsv

from ..spline import JointSpline

if TYPE_CHECKING:  # pragma: no cover
    from ..robot import RobotModel

__all__ = [
    "JOINT_CONSTRAINTS",
    "CONSTRAINTS",
    "Limits",
    "ConstraintValues",
    "Evaluation",
    "ConstraintEvaluator",
    "interval_lower_bounds",
]

JOINT_CONSTRAINTS = ("position", "velocity", "acceleration", "jerk", "torque")
CONSTRAINTS = JOINT_CONSTRAINTS + ("tip_acceleration",)

Bound = tuple[float, float] | None


@dataclass(frozen=True)
class Limits:
    """Limits on the planned joints, SI units; ``None`` means not constrained.

    Attributes:
        position: ``(lower, upper)`` or None per joint [rad].
        velocity: per joint [rad/s].
        acceleration: per joint [rad/s^2].
        jerk: per joint [rad/s^3].
        torque: per joint [N m].
        tip_acceleration: bound on the magnitude of the tip's linear acceleration [m/s^2].
    """

    position: tuple[Bound, ...] = (None, None)
    velocity: tuple[Bound, ...] = (None, None)
    acceleration: tuple[Bound, ...] = (None, None)
    jerk: tuple[Bound, ...] = (None, None)
    torque: tuple[Bound, ...] = (None, None)
    tip_acceleration: float | None = None

    def __post_init__(self) -> None:
        for name in JOINT_CONSTRAINTS:
            value = getattr(self, name)
            if value is None:
                value = (None, None)
            value = tuple(None if b is None else (float(b[0]), float(b[1])) for b in value)
            for b in value:
                if b is not None and not (np.isfinite(b[0]) and np.isfinite(b[1]) and b[0] < b[1]):
                    raise ValueError(f"limits.{name}: {b} is not a finite [lower, upper] pair "
                                     "with lower < upper")
            object.__setattr__(self, name, value)

    def joint(self, name: str) -> tuple[Bound, ...]:
        """The per-joint bounds of constraint ``name``."""
        return getattr(self, name)

    def bounds_arrays(self, name: str, n_joints: int) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of ``name`` as arrays, -inf/+inf where unconstrained."""
        b = self.joint(name)
        lower = np.array([-np.inf if (j >= len(b) or b[j] is None) else b[j][0]
                          for j in range(n_joints)])
        upper = np.array([np.inf if (j >= len(b) or b[j] is None) else b[j][1]
                          for j in range(n_joints)])
        return lower, upper

    def active(self) -> list[str]:
        """Names of the constraints with at least one limit."""
        names = [n for n in JOINT_CONSTRAINTS if any(b is not None for b in self.joint(n))]
        if self.tip_acceleration is not None:
            names.append("tip_acceleration")
        return names


@dataclass
class ConstraintValues:
    """Extremes of one constrained quantity over a trajectory.

    Attributes:
        name: the constraint (``velocity``, ``tip_acceleration``...).
        min: smallest value reached per joint (for tip_acceleration: None).
        max: largest value reached per joint (tip_acceleration: one magnitude).
        lower: lower limit per joint, -inf where none.
        upper: upper limit per joint, +inf where none.
        t_min: time of each minimum [s].
        t_max: time of each maximum [s].
    """

    name: str
    min: np.ndarray | None
    max: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    t_min: np.ndarray | None = None
    t_max: np.ndarray | None = None

    @property
    def margin(self) -> np.ndarray:
        """Signed margin to the nearer limit per joint (negative = violated), the quantity's units."""
        up = self.upper - self.max
        if self.min is None:
            return up
        return np.minimum(up, self.min - self.lower)

    @property
    def relative_excess(self) -> np.ndarray:
        """Excess over each limit divided by the limits' scale (:func:`limit_scale`; 0 if held)."""
        scale = limit_scale(self.lower, self.upper)
        up = np.where(np.isfinite(self.upper), np.maximum(0.0, self.max - self.upper), 0.0)
        if self.min is not None:
            up = up + np.where(np.isfinite(self.lower), np.maximum(0.0, self.lower - self.min), 0.0)
        return up / scale


@dataclass
class Evaluation:
    """The constraint evaluation of one set of knot intervals.

    Attributes:
        h: the knot intervals [s].
        spline: the joint spline.
        values: one :class:`ConstraintValues` per constraint (all six, constrained or not).
    """

    h: np.ndarray
    spline: JointSpline
    values: dict[str, ConstraintValues] = field(default_factory=dict)

    @property
    def total_time(self) -> float:
        """T = sum of the intervals [s]."""
        return float(np.sum(self.h))

    @property
    def violation(self) -> float:
        """Sum over constraints and joints of the relative excess over the limits (0 = feasible)."""
        return float(sum(np.sum(v.relative_excess) for v in self.values.values()))

    @property
    def feasible(self) -> bool:
        """Every limit holds."""
        return all(np.all(v.margin >= 0) for v in self.values.values())

    def violations(self) -> list[str]:
        """One line per violated limit, e.g. ``acceleration joint 2: max 71.2 > upper 70`` (SI)."""
        out = []
        for v in self.values.values():
            for j in range(len(v.max)):
                label = v.name if v.min is None else f"{v.name} joint {j + 1}"
                if v.max[j] > v.upper[j]:
                    out.append(f"{label}: max {v.max[j]:.6g} > upper {v.upper[j]:.6g}")
                if v.min is not None and v.min[j] < v.lower[j]:
                    out.append(f"{label}: min {v.min[j]:.6g} < lower {v.lower[j]:.6g}")
        return out


def interval_lower_bounds(knots: np.ndarray, limits: Limits, floor: float = 1e-3) -> np.ndarray:
    """Lower bound of each knot interval from the velocity limits (eq. 4.17, Lin et al. 1983).

    ``h'_i = max_j |theta_j,i+1 - theta_j,i| / VC_j`` with ``VC_j`` the velocity limit in the
    direction of the motion; ``floor`` where no joint has a velocity limit.

    Args:
        knots: joint knots, (n, J) [rad].
        limits: the limits.
        floor: smallest interval returned [s].

    Returns:
        (n-1,) [s].
    """
    knots = np.asarray(knots, dtype=float)
    dq = np.diff(knots, axis=0)
    lower, upper = limits.bounds_arrays("velocity", knots.shape[1])
    vmax = np.where(dq >= 0, upper[None, :], -lower[None, :])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(np.isfinite(vmax) & (vmax > 0), np.abs(dq) / vmax, 0.0)
    return np.maximum(ratio.max(axis=1), floor)


class ConstraintEvaluator:
    """Evaluates every constraint of a trajectory through fixed joint knots.

    Args:
        knots: joint knots, (n, J) [rad].
        limits: the limits (SI).
        robot: the robot model for torques and tip acceleration (None: those are not evaluated).
        samples_per_span: sampling resolution for torque and tip acceleration (points per span,
            both ends included).
        refine: refine each worst torque/tip sample (see the module docstring).
        tip_method: ``"closed-form"`` (2R formula on the model's geometry, fast) or
            ``"pinocchio"`` (Pinocchio frame accelerations, used by the independent re-check).
    """

    def __init__(self, knots: np.ndarray, limits: Limits, robot: "RobotModel | None" = None,
                 samples_per_span: int = 16, refine: bool = True,
                 tip_method: str = "closed-form") -> None:
        self.knots = np.asarray(knots, dtype=float)
        self.limits = limits
        self.robot = robot
        if samples_per_span < 2:
            raise ValueError(f"samples_per_span must be >= 2, got {samples_per_span}")
        self.samples_per_span = int(samples_per_span)
        self.refine = bool(refine)
        self.tip_method = tip_method
        self.n_joints = self.knots.shape[1]
        self._bounds = {name: limits.bounds_arrays(name, self.n_joints) for name in JOINT_CONSTRAINTS}
        tip = limits.tip_acceleration
        self._tip_bounds = (np.array([-np.inf]), np.array([np.inf if tip is None else float(tip)]))
        self.evaluations = 0
        # For the fast violation(): limits stacked as (4, J) for position, velocity,
        # acceleration, jerk, then torque and tip; the inverse magnitudes scale the excesses.
        kin = ("position", "velocity", "acceleration", "jerk")
        self._kin_limits = _Scaled(np.array([self._bounds[n][0] for n in kin]),
                                   np.array([self._bounds[n][1] for n in kin]))
        self._dyn_limits = _Scaled(np.concatenate([self._bounds["torque"][0], [-np.inf]]),
                                   np.concatenate([self._bounds["torque"][1], self._tip_bounds[1]]))
        self._dq = np.diff(self.knots, axis=0)
        self._kmax = np.maximum(self.knots[:-1], self.knots[1:])
        self._kmin = np.minimum(self.knots[:-1], self.knots[1:])

    # ----------------------------------------------------------------- dynamics helpers
    def _dynamics(self, spline: JointSpline, t: np.ndarray) -> np.ndarray:
        """Columns: torque of each joint [N m], then the tip acceleration magnitude [m/s^2]."""
        q, v, a = spline.state(t)
        tau = self.robot.torques(q, v, a)
        acc = self.robot.tip_acceleration(q, v, a, method=self.tip_method)
        return np.column_stack([tau, np.linalg.norm(acc, axis=1)])

    def _dynamics_extremes(self, spline: JointSpline) -> tuple:
        """Sampled (and refined) extremes of the torques and the tip acceleration.

        Returns:
            ``(min, max, t_min, t_max)`` per column of :meth:`_dynamics`.
        """
        t = spline.sample_times(self.samples_per_span)
        vals = self._dynamics(spline, t)                         # (k, J + 1)
        ncol = vals.shape[1]
        mins, maxs = vals.min(axis=0), vals.max(axis=0)
        tmin, tmax = t[vals.argmin(axis=0)], t[vals.argmax(axis=0)]
        if not self.refine:
            return mins, maxs, tmin, tmax
        # Refine around every sampled local extreme that comes within 2 % (of the column's
        # range) of the worst one: at an optimum several peaks sit on the limit together, and
        # refining only the single worst sample would leave the others under-estimated. Every
        # candidate is refined in one batched call on a grid 16 times finer than the sampling,
        # spanning one sampling step either side, finished by a parabola through the best three.
        jobs = []
        span = np.maximum(maxs - mins, 1e-12)
        for c in range(ncol):
            signs = (1.0, -1.0) if c < ncol - 1 else (1.0,)   # the tip's magnitude: max only
            for s in signs:
                f = s * vals[:, c]
                best = f.max()
                peak = np.ones(len(f), dtype=bool)
                peak[1:] &= f[1:] >= f[:-1]
                peak[:-1] &= f[:-1] >= f[1:]
                idx = np.flatnonzero(peak & (f >= best - 0.02 * span[c]))
                idx = idx[np.argsort(-f[idx])][:8]
                jobs += [(c, s, t[i]) for i in idx]
        dt = float(np.max(spline.h)) / (self.samples_per_span - 1)
        offsets = np.linspace(-1.0, 1.0, 33) * dt
        grid = np.clip(np.array([t0 + offsets for _, _, t0 in jobs]), 0.0, spline.duration)
        fine = self._dynamics(spline, grid.reshape(-1)).reshape(len(jobs), len(offsets), ncol)
        for k, (c, s, _) in enumerate(jobs):
            g, f = grid[k], s * fine[k, :, c]
            i = int(np.argmax(f))
            best_t, best = g[i], f[i]
            if 0 < i < len(f) - 1 and g[i - 1] < g[i] < g[i + 1]:
                # Vertex of the parabola through the three best points.
                d = g[i] - g[i - 1]
                denom = f[i - 1] - 2 * f[i] + f[i + 1]
                if denom < 0:
                    u = 0.5 * (f[i - 1] - f[i + 1]) / denom
                    if abs(u) < 1.0:
                        peak_value = f[i] - 0.25 * (f[i - 1] - f[i + 1]) * u
                        if peak_value > best:
                            best_t, best = g[i] + u * d, peak_value
            if s > 0 and best > maxs[c]:
                maxs[c], tmax[c] = best, best_t
            elif s < 0 and -best < mins[c]:
                mins[c], tmin[c] = -best, best_t
        return mins, maxs, tmin, tmax

    # ----------------------------------------------------------------- evaluation
    def _kinematic_candidates(self, sp: JointSpline) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Every candidate extreme of the kinematic quantities, with its time.

        Returns:
            ``{name: (values (k, J), times (k, J))}`` for position, velocity, acceleration, jerk.
        """
        J = self.n_joints
        tk = np.repeat(sp.times[:, None], J, axis=1)
        span_start = np.repeat(sp.times[:-1, None], J, axis=1)
        a0, a1, jerk, v0, q0 = sp.acc[:-1], sp.acc[1:], sp.jerk, sp.vel[:-1], sp.knots[:-1]
        hh = sp.h[:, None]
        # Velocity: knots and zero crossings of the acceleration (eq. 4.11).
        crossing = a0 * a1 < 0
        with np.errstate(divide="ignore", invalid="ignore"):
            tau = np.where(crossing, a0 / (a0 - a1) * hh, 0.0)
        vbar = np.where(crossing, v0 + a0 * tau + 0.5 * jerk * tau ** 2, v0)
        # Position: knots and roots of the velocity inside each span.
        pos, pos_t = [sp.knots], [tk]
        for root in _quadratic_roots(0.5 * jerk, a0, v0):
            inside = (root > 0) & (root < hh)
            r = np.where(inside, root, 0.0)
            pos.append(np.where(inside, q0 + r * (v0 + r * (a0 / 2 + r * jerk / 6)), q0))
            pos_t.append(span_start + r)
        return {
            "acceleration": (sp.acc, tk),                                   # eq. 4.13
            "jerk": (jerk, span_start),                                     # eq. 4.14
            "velocity": (np.concatenate([sp.vel, vbar]), np.concatenate([tk, span_start + tau])),
            "position": (np.concatenate(pos), np.concatenate(pos_t)),
        }

    def evaluate(self, h: np.ndarray) -> Evaluation:
        """Every constraint's extremes for the intervals ``h``.

        Args:
            h: knot intervals, (n-1,) [s].

        Returns:
            The evaluation (all six constraints, constrained or not; torque and tip acceleration
            only when a robot is given).
        """
        self.evaluations += 1
        h = np.asarray(h, dtype=float)
        sp = JointSpline.fit(self.knots, h)
        ev = Evaluation(h.copy(), sp)
        cols = np.arange(self.n_joints)
        kin = self._kinematic_candidates(sp)
        for name in ("position", "velocity", "acceleration", "jerk"):
            cand, cand_t = kin[name]
            imin, imax = cand.argmin(axis=0), cand.argmax(axis=0)
            lower, upper = self._bounds[name]
            ev.values[name] = ConstraintValues(name, cand[imin, cols], cand[imax, cols], lower,
                                               upper, cand_t[imin, cols], cand_t[imax, cols])
        if self.robot is not None:
            lower, upper = self._bounds["torque"]
            mn, mx, tmn, tmx = self._dynamics_extremes(sp)
            J = self.n_joints
            ev.values["torque"] = ConstraintValues("torque", mn[:J], mx[:J], lower, upper,
                                                   tmn[:J], tmx[:J])
            ev.values["tip_acceleration"] = ConstraintValues(
                "tip_acceleration", None, mx[J:], self._tip_bounds[0], self._tip_bounds[1], None,
                tmx[J:])
        return ev

    def _kinematic_excess(self, H: np.ndarray) -> np.ndarray:
        """Relative excess of the kinematic limits for many sets of intervals at once.

        The optimisers' hot path, fused and batched: the same extremes as
        :meth:`_kinematic_candidates` (acceleration at the knots, jerk per span, velocity at the
        knots and at the acceleration's zeros), for B interval vectors in one pass; their B
        tridiagonal systems (eq. 3.26) are solved as one block-diagonal system by LAPACK.
        Position is tested against a rigorous bound (each span stays within its knots widened
        by max |velocity| x h); :meth:`violation_batch` computes the exact position extremes
        where that bound reaches a limit.

        Args:
            H: knot intervals, (B, n-1) [s].

        Returns:
            (B, 4, J) relative excesses of position (the bound), velocity, acceleration, jerk.
        """
        K = self.knots
        n, J = K.shape
        B = H.shape[0]
        hh = H[:, :, None]
        slope = self._dq[None] / hh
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
        acc = _dgtsv(off, diag.reshape(-1), off.copy(), rhs.reshape(B * n, J),
                     overwrite_b=True)[3].reshape(B, n, J)      # eq. 3.26
        a0, a1 = acc[:, :-1], acc[:, 1:]
        da = a1 - a0
        jerk = da / hh                                          # eq. 3.30
        v0 = slope - hh * (2 * a0 + a1) / 6                     # eq. 3.29 at t_i
        v1 = slope + hh * (a0 + 2 * a1) / 6                     # eq. 3.29 at t_i+1
        with np.errstate(divide="ignore", invalid="ignore"):
            vbar = np.where(a0 * a1 < 0, v0 - a0 * a0 * hh / (2 * da), v0)   # eq. 4.11
        vmax = np.maximum(np.maximum(v0, v1), vbar)
        vmin = np.minimum(np.minimum(v0, v1), vbar)
        reach = np.maximum(vmax, -vmin) * hh
        maxs = np.stack([(self._kmax + reach).max(1), vmax.max(1), acc.max(1), jerk.max(1)], 1)
        mins = np.stack([(self._kmin - reach).min(1), vmin.min(1), acc.min(1), jerk.min(1)], 1)
        return self._kin_limits.excess(mins, maxs)

    def screen_batch(self, H: np.ndarray) -> np.ndarray:
        """The kinematic part of :meth:`violation` for many sets of intervals at once.

        Returns the violation where a kinematic limit is exceeded (it is then the whole
        violation) and NaN where the kinematics hold, leaving the costlier torque/tip check (and
        the exact position extremes) to :meth:`violation`: the batch for Hooke-Jeeves'
        prefetching.

        Args:
            H: knot intervals, (B, n-1) [s].

        Returns:
            (B,) violations or NaN.
        """
        H = np.atleast_2d(np.asarray(H, dtype=float))
        self.evaluations += len(H)
        excess = self._kinematic_excess(H)
        others = excess[:, 1:].sum(axis=(1, 2))
        out = excess[:, 0].sum(axis=1) + others
        out[others == 0] = np.nan
        return out

    def violation_batch(self, H: np.ndarray) -> np.ndarray:
        """:meth:`violation` of many sets of intervals at once (B, n-1) -> (B,)."""
        H = np.atleast_2d(np.asarray(H, dtype=float))
        self.evaluations += len(H)
        excess = self._kinematic_excess(H)
        others = excess[:, 1:].sum(axis=(1, 2))
        out = excess[:, 0].sum(axis=1) + others
        for b in np.flatnonzero(others == 0):
            sp = None
            if np.any(excess[b, 0] > 0):
                # The position bound reaches a limit while everything else holds: exact
                # extremes. (When another limit is exceeded the bound's excess stands in for the
                # position term: the point is infeasible either way.)
                sp = JointSpline.fit(self.knots, H[b])
                cand = self._kinematic_candidates(sp)["position"][0]
                out[b] = float(self._kin_limits.excess(cand.min(0)[None], cand.max(0)[None],
                                                       rows=1).sum())
            if out[b] == 0 and self.robot is not None:
                out[b] = self._dynamic_excess(sp or JointSpline.fit(self.knots, H[b]))
        return out

    def _dynamic_excess(self, sp: JointSpline) -> float:
        """Relative excess of the torque and tip limits (sampled; refined within 5 %)."""
        vals = self._dynamics(sp, sp.sample_times(self.samples_per_span))
        mn, mx = vals.min(axis=0), vals.max(axis=0)
        if self.refine and self._dyn_limits.near(mn, mx, 0.05):
            mn, mx, _, _ = self._dynamics_extremes(sp)
        return float(self._dyn_limits.excess(mn, mx).sum())

    def violation(self, h: np.ndarray) -> float:
        """Total relative constraint violation of ``h`` (0 = feasible): the optimisers' test.

        Zero exactly when :meth:`evaluate` finds ``h`` feasible, computed faster: the kinematic
        limits first (:meth:`_kinematic_excess`); when one is exceeded, the torque and tip terms
        are not computed and the kinematic excess alone is returned. The sampled torque/tip
        extremes are refined only when one comes within 5 % of its limit (refinement moves an
        extreme by far less than that).

        Args:
            h: knot intervals (n-1,) [s].

        Returns:
            The violation [-].
        """
        return float(self.violation_batch(np.asarray(h, dtype=float)[None])[0])

    def margin_vector(self, h: np.ndarray) -> np.ndarray:
        """Smooth constraint functions for a gradient optimiser: all >= 0 when feasible.

        Every term is a margin divided by its limit's magnitude: accelerations at the knots, the
        jerk of each span, velocities at the knots and at each span's clipped acceleration zero,
        positions at the knots and at the clipped velocity roots, torques and tip acceleration on
        the fixed sampling grid (no refinement). Unconstrained quantities are left out.

        Args:
            h: knot intervals (n-1,) [s].

        Returns:
            1-D array of scaled margins [-].
        """
        h = np.asarray(h, dtype=float)
        sp = JointSpline.fit(self.knots, h)
        terms: list[np.ndarray] = []

        def add(values: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
            scale = limit_scale(lower, upper)
            for j in range(values.shape[1]):
                if np.isfinite(upper[j]):
                    terms.append((upper[j] - values[:, j]) / scale[j])
                if np.isfinite(lower[j]):
                    terms.append((values[:, j] - lower[j]) / scale[j])

        a0, a1, jerk, v0 = sp.acc[:-1], sp.acc[1:], sp.jerk, sp.vel[:-1]
        hh = h[:, None]
        add(sp.acc, *self._bounds["acceleration"])
        add(sp.jerk, *self._bounds["jerk"])
        with np.errstate(divide="ignore", invalid="ignore"):
            tau = np.where(np.abs(a0 - a1) > 1e-300, a0 / (a0 - a1), 0.0)
        tau = np.clip(tau, 0.0, 1.0) * hh
        vbar = v0 + a0 * tau + 0.5 * jerk * tau ** 2
        add(np.concatenate([sp.vel, vbar]), *self._bounds["velocity"])
        lo, up = self._bounds["position"]
        if np.any(np.isfinite(lo)) or np.any(np.isfinite(up)):
            pos = [sp.knots]
            for root in _quadratic_roots(0.5 * jerk, a0, v0):
                r = np.clip(np.nan_to_num(root, nan=0.0), 0.0, hh)
                pos.append(sp.knots[:-1] + r * (v0 + r * (a0 / 2 + r * jerk / 6)))
            add(np.concatenate(pos), lo, up)
        if self.robot is not None:
            dyn = self._dynamics(sp, sp.sample_times(self.samples_per_span))
            J = self.n_joints
            add(dyn[:, :J], *self._bounds["torque"])
            add(dyn[:, J:], *self._tip_bounds)
        return np.concatenate(terms) if terms else np.zeros(1)

def limit_scale(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The magnitude relative excesses and margins are measured in, per joint.

    The larger finite magnitude of a joint's two bounds (so a one-sided limit such as
    ``[-10, 0]`` N m is measured in 10 N m, never divided by its zero bound); 1 where neither
    bound is finite and non-zero.
    """
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    mags = np.maximum(np.where(np.isfinite(lower), np.abs(lower), 0.0),
                      np.where(np.isfinite(upper), np.abs(upper), 0.0))
    return np.where(mags > 0, mags, 1.0)


class _Scaled:
    """Limits prepared for fast relative-excess sums (infinite limits contribute nothing)."""

    def __init__(self, lower: np.ndarray, upper: np.ndarray) -> None:
        scale = limit_scale(lower, upper)
        self.lower = np.where(np.isfinite(lower), lower, -1e300)
        self.upper = np.where(np.isfinite(upper), upper, 1e300)
        self.inv_lower = np.where(np.isfinite(lower), 1 / scale, 0.0)
        self.inv_upper = np.where(np.isfinite(upper), 1 / scale, 0.0)

    def excess(self, mins: np.ndarray, maxs: np.ndarray, rows: int | None = None) -> np.ndarray:
        """Relative excesses ``(max(0, max - upper) + max(0, lower - min)) / scale``."""
        sl = slice(None) if rows is None else slice(0, rows)
        out = np.maximum(maxs - self.upper[sl], 0.0) * self.inv_upper[sl] + \
            np.maximum(self.lower[sl] - mins, 0.0) * self.inv_lower[sl]
        return np.where(np.isnan(out), np.inf, out)

    def near(self, mins: np.ndarray, maxs: np.ndarray, fraction: float) -> bool:
        """Whether an extreme comes within ``fraction`` of a finite limit."""
        up = self.upper - fraction * np.abs(self.upper)
        low = self.lower + fraction * np.abs(self.lower)
        return bool(np.any((maxs > up) & (self.inv_upper > 0)) or
                    np.any((mins < low) & (self.inv_lower > 0)))


def _quadratic_roots(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Real roots of a x^2 + b x + c elementwise (NaN where none); linear when a is ~0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - 4 * a * c
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
        small = np.abs(a) <= 1e-12 * (np.abs(b) + np.abs(c) + 1e-300)
        qq = -0.5 * (b + np.copysign(sq, b))
        r1 = np.where(small, -c / b, qq / a)
        r2 = np.where(small, np.nan, c / qq)
    return r1, r2
