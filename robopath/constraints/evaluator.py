"""The constraint evaluation of a trajectory (thesis §4.3, eq. 4.3-4.17).

Given the joint knots and the knot intervals, :class:`ConstraintEvaluator` fits the joint spline
and returns, per registered constraint family (:mod:`robopath.constraints.family`) and joint,
the extreme values reached over the whole trajectory and the signed margin to each limit. Exact
extrema are used where the maths gives them (position, velocity, acceleration, jerk: see their
modules). Torque (Pinocchio RNEA, eq. 4.15) and the tip's acceleration magnitude (eq. 4.16)
have no closed form: they are sampled at ``samples_per_span`` evenly spaced times per span (both
ends included), and each worst sample is then refined on a grid 16 times finer around it,
finished by a parabola through the three best points. The reported extreme is within 0.1 % of
the true one (tested against sampling at 4000 points per span). Every sampled local extreme
within 2 % of the worst is refined, since an optimum puts several peaks on a limit at once.

The optimisers' hot path, :meth:`ConstraintEvaluator.violation_batch`, checks the exact
families for many sets of intervals in one batched pass (:class:`~robopath.spline.SplineBatch`,
each family's :meth:`~robopath.constraints.family.ExactFamily.batch_extremes`); property tests
assert it agrees with the families' own candidates.

Everything here is SI (rad, rad/s, ..., N m, m/s^2).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import interrupt as _interrupt
from ..spline import JointSpline, SplineBatch
from .family import families
from .limits import Limits, ScaledLimits, limit_scale
from .values import ConstraintValues, Evaluation

if TYPE_CHECKING:  # pragma: no cover
    from ..robot import RobotModel

__all__ = ["ConstraintEvaluator"]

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
        boundary: ``"clamped"`` (the thesis) or ``"rest"`` (two virtual knots, placed for each
            set of intervals: :meth:`JointSpline.fit_rest`; the fused batch check then runs per
            row on the exact candidates).
        certify: replace sampled extremes by certified ones where a family has them
            (clearance; the independent re-check). Otherwise such families are held
            ``optimiser_margin`` inside their limits.
        limited_only: evaluate only the sampled families that have a limit (the optimisers':
            an unlimited tip acceleration is reported by the re-check, and sampling it cost a
            1000-waypoint ur5 plan 0.5 s of Pinocchio calls that decided nothing).

    Attributes:
        exact: the exact families (every one, constrained or not).
        sampled: the sampled families that apply to the robot and the limits.
        bounds: ``{family: (lower, upper)}`` per column [SI] as the optimisers see them (a
            family's ``optimiser_margin`` added unless certifying).
        columns: where each sampled family's columns start among :meth:`dynamics`' columns.
    """

    def __init__(self, knots: np.ndarray, limits: Limits, robot: "RobotModel | None" = None,
                 samples_per_span: int = 16, refine: bool = True,
                 tip_method: str = "closed-form", certify: bool = False,
                 boundary: str = "clamped", limited_only: bool = False) -> None:
        self.knots = np.asarray(knots, dtype=float)
        self.limits = limits
        self.robot = robot
        if samples_per_span < 2:
            raise ValueError(f"samples_per_span must be >= 2, got {samples_per_span}")
        self.samples_per_span = int(samples_per_span)
        self.refine = bool(refine)
        self.tip_method = tip_method
        self.certify = bool(certify)
        if boundary not in ("clamped", "rest"):
            raise ValueError(f"boundary must be 'clamped' or 'rest', got {boundary!r}")
        self.boundary = boundary
        self.n_joints = self.knots.shape[1]
        self.exact = [f for f in families() if not f.sampled]
        self.sampled = [f for f in families() if f.sampled and f.active(robot, limits) and
                        (f.limited(limits) or not limited_only)] if robot is not None else []
        self.bounds = {f.name: f.bounds(limits, self.n_joints) for f in families()}
        if not self.certify:
            for f in self.sampled:
                if f.optimiser_margin:
                    lo, up = self.bounds[f.name]
                    self.bounds[f.name] = (np.where(np.isfinite(lo), lo + f.optimiser_margin,
                                                    lo), up)
        self.evaluations = 0
        # For the fast violation(): the exact families' limits stacked as (F, J), then the
        # sampled families' columns side by side; the inverse magnitudes scale the excesses.
        self._kin_limits = ScaledLimits(np.array([self.bounds[f.name][0] for f in self.exact]),
                                        np.array([self.bounds[f.name][1] for f in self.exact]))
        #: The exact families whose batched extremes are outer bounds (position), and their
        #: limits for the exact check where a bound reaches one.
        self._bound_rows = np.array([f.batch_bound for f in self.exact], dtype=bool)
        rows = np.flatnonzero(self._bound_rows)
        self._bound_limits = ScaledLimits(self._kin_limits.raw_lower[rows],
                                          self._kin_limits.raw_upper[rows])
        widths = [f.width(self.n_joints) for f in self.sampled]
        self.columns = np.cumsum([0] + widths)
        # Sampled extremes are refined when within 5 % of a limit, or within a family's
        # `refine_within` (clearance: a dip between samples can be deep) [its units].
        self._near = np.concatenate([np.full(w, f.refine_within)
                                     for f, w in zip(self.sampled, widths)] or [np.zeros(0)])
        self._dyn_limits = ScaledLimits(
            np.concatenate([self.bounds[f.name][0] for f in self.sampled] or [np.zeros(0)]),
            np.concatenate([self.bounds[f.name][1] for f in self.sampled] or [np.zeros(0)]))

    # ----------------------------------------------------------------- dynamics helpers
    def dynamics(self, spline: JointSpline, t: np.ndarray) -> np.ndarray:
        """The sampled families' columns side by side (torque of each joint [N m], then the
        tip acceleration magnitude [m/s^2], ...), at the times ``t``."""
        q, v, a = spline.state(t)
        return np.column_stack([f.columns(self.robot, q, v, a, self.tip_method)
                                for f in self.sampled])

    def _dynamics_extremes(self, spline: JointSpline) -> tuple:
        """Sampled (and refined) extremes of the torques and the tip acceleration.

        Returns:
            ``(min, max, t_min, t_max)`` per column of :meth:`_dynamics`.
        """
        t = spline.sample_times(self.samples_per_span)
        vals = self.dynamics(spline, t)                         # (k, J + 1)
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
        two_sided = np.concatenate([np.full(f.width(self.n_joints), f.two_sided)
                                    for f in self.sampled])
        for c in range(ncol):
            signs = (1.0, -1.0) if two_sided[c] else (1.0,)   # a magnitude: max only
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
        fine = self.dynamics(spline, grid.reshape(-1)).reshape(len(jobs), len(offsets), ncol)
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
    def _fit(self, h: np.ndarray) -> JointSpline:
        """The spline of the intervals ``h`` under the evaluator's boundary condition."""
        if self.boundary == "rest":
            return JointSpline.fit_rest(self.knots, h)
        return JointSpline.fit(self.knots, h)

    def evaluate(self, h: np.ndarray) -> Evaluation:
        """Every constraint's extremes for the intervals ``h``.

        Args:
            h: knot intervals, (n-1,) [s].

        Returns:
            The evaluation (every registered family, constrained or not; the sampled ones
            only when a robot is given).
        """
        _interrupt.check(1)
        self.evaluations += 1
        h = np.asarray(h, dtype=float)
        sp = self._fit(h)
        ev = Evaluation(h.copy(), sp)
        cols = np.arange(self.n_joints)
        for fam in self.exact:
            cand, cand_t = fam.candidates(sp)
            imin, imax = cand.argmin(axis=0), cand.argmax(axis=0)
            lower, upper = self.bounds[fam.name]
            ev.values[fam.name] = ConstraintValues(fam.name, cand[imin, cols], cand[imax, cols],
                                                   lower, upper, cand_t[imin, cols],
                                                   cand_t[imax, cols])
        if self.sampled:
            mn, mx, tmn, tmx = self._dynamics_extremes(sp)
            for k, fam in enumerate(self.sampled):
                c = slice(self.columns[k], self.columns[k + 1])
                lower, upper = self.bounds[fam.name]
                ev.values[fam.name] = ConstraintValues(
                    fam.name, mn[c] if fam.two_sided else None, mx[c], lower, upper,
                    tmn[c] if fam.two_sided else None, tmx[c])
                cert = fam.certified(self, sp) if self.certify else None
                if cert is not None:  # the certified minimum (clearance)
                    v = ev.values[fam.name]
                    v.min, v.t_min = np.array([cert.bound]), np.array([cert.time])
                    v.info = {"min": cert.min, "bound": cert.bound, "link": cert.link,
                              "obstacle": cert.obstacle, "obstacle_label": cert.obstacle_label,
                              "time": cert.time, "evaluations": cert.evaluations}
        return ev

    def _kinematic_excess(self, H: np.ndarray) -> np.ndarray:
        """Relative excess of the exact families' limits for many sets of intervals at once.

        The optimisers' hot path, batched: each family's extremes over the B interval vectors
        from one :class:`~robopath.spline.SplineBatch` (its B tridiagonal systems, eq. 3.26,
        solved as one block-diagonal system by LAPACK), by the family's
        :meth:`~robopath.constraints.family.ExactFamily.batch_extremes`. A family whose batched
        extremes are a bound (position: each span within its knots widened by max |velocity|
        x h) has its exact extremes computed by :meth:`violation_batch` where that bound
        reaches a limit. At rest the knots depend on ``h``: exact candidates, row by row.

        Args:
            H: knot intervals, (B, n-1) [s].

        Returns:
            (B, F, J) relative excesses of the F exact families (in registry order).
        """
        if self.boundary == "rest":
            rows = []
            for hb in H:
                sp = self._fit(hb)
                cands = [f.candidates(sp)[0] for f in self.exact]
                rows.append(self._kin_limits.excess(np.stack([c.min(0) for c in cands]),
                                                    np.stack([c.max(0) for c in cands])))
            return np.stack(rows)
        batch = SplineBatch(self.knots, H)
        ext = [f.batch_extremes(batch) for f in self.exact]
        return self._kin_limits.excess(np.stack([e[0] for e in ext], 1),
                                       np.stack([e[1] for e in ext], 1))

    def _split(self, excess: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The excesses of the bounded families (B,) and of the others (B,)."""
        B = len(excess)   # contiguous rows: the same sums whatever the batch size
        bound = np.ascontiguousarray(excess[:, self._bound_rows]).reshape(B, -1).sum(axis=1)
        others = np.ascontiguousarray(excess[:, ~self._bound_rows]).reshape(B, -1).sum(axis=1)
        return bound, others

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
        _interrupt.check(len(H))
        self.evaluations += len(H)
        bound, others = self._split(self._kinematic_excess(H))
        out = bound + others
        out[others == 0] = np.nan
        return out

    def violation_batch(self, H: np.ndarray) -> np.ndarray:
        """:meth:`violation` of many sets of intervals at once (B, n-1) -> (B,)."""
        H = np.atleast_2d(np.asarray(H, dtype=float))
        _interrupt.check(len(H))
        self.evaluations += len(H)
        bound, others = self._split(self._kinematic_excess(H))
        out = bound + others
        for b in np.flatnonzero(others == 0):
            sp = None
            if bound[b] > 0:
                # A bound (position's) reaches a limit while everything else holds: exact
                # extremes. (When another limit is exceeded the bound's excess stands in for the
                # exact term: the point is infeasible either way.)
                sp = self._fit(H[b])
                out[b] = self._exact_excess(sp)
            if out[b] == 0 and self.sampled:
                out[b] = self._dynamic_excess(sp or self._fit(H[b]))
        return out

    def _exact_excess(self, sp: JointSpline) -> float:
        """Relative excess of the bounded exact families' limits, from their candidates."""
        cands = [self.exact[i].candidates(sp)[0] for i in np.flatnonzero(self._bound_rows)]
        return float(self._bound_limits.excess(np.stack([c.min(0) for c in cands]),
                                               np.stack([c.max(0) for c in cands])).sum())

    def _dynamic_excess(self, sp: JointSpline) -> float:
        """Relative excess of the torque and tip limits (sampled; refined within 5 %)."""
        vals = self.dynamics(sp, sp.sample_times(self.samples_per_span))
        mn, mx = vals.min(axis=0), vals.max(axis=0)
        if self.refine and self._dyn_limits.near(mn, mx, 0.05, self._near):
            mn, mx, _, _ = self._dynamics_extremes(sp)
        return float(self._dyn_limits.excess(mn, mx).sum())

    def violation(self, h: np.ndarray) -> float:
        """Total relative constraint violation of ``h`` (0 = feasible): the optimisers' test.

        Zero when :meth:`evaluate` finds ``h`` feasible, computed faster: the kinematic
        limits first (:meth:`_kinematic_excess`); when one is exceeded, the torque and tip terms
        are not computed and the kinematic excess alone is returned. The sampled extremes are
        refined only when one comes within 5 % of its limit (refinement moves a torque or the
        tip's acceleration by far less than that), or within a family's ``refine_within``
        (clearance: 2 cm). A clearance dip deeper than that between two samples can escape
        this test; :meth:`evaluate` and the certified re-check see it.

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
        _interrupt.check()
        h = np.asarray(h, dtype=float)
        sp = self._fit(h)
        terms: list[np.ndarray] = []

        def add(values: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                floor: float = 0.0) -> None:
            scale = np.maximum(limit_scale(lower, upper), floor)
            for j in range(values.shape[1]):
                if np.isfinite(upper[j]):
                    terms.append((upper[j] - values[:, j]) / scale[j])
                if np.isfinite(lower[j]):
                    terms.append((values[:, j] - lower[j]) / scale[j])

        for fam in self.exact:
            lower, upper = self.bounds[fam.name]
            if np.any(np.isfinite(lower)) or np.any(np.isfinite(upper)):
                add(fam.smooth(sp), lower, upper)
        if self.sampled:
            dyn = self.dynamics(sp, sp.sample_times(self.samples_per_span))
            for k, fam in enumerate(self.sampled):
                lower, upper = self.bounds[fam.name]
                # A family held inside its limit (clearance) is held once more on this fixed
                # grid, which can miss the refined minimum between its samples.
                lower = lower + fam.optimiser_margin
                add(dyn[:, self.columns[k]:self.columns[k + 1]], lower, upper,
                    fam.margin_scale)
        return np.concatenate(terms) if terms else np.zeros(1)
