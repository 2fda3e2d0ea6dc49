"""The pipeline: config -> path -> knots -> joints -> spline -> constraints -> optimiser -> result.

:func:`build_problem` turns a validated :class:`~robopath.config.Config` into a :class:`Problem`
(robot model, curve, Cartesian and joint knots, limits in SI, eq. 4.17 lower bounds);
:func:`plan` minimises ``T = sum(h)`` with the chosen optimiser and :func:`check` evaluates given
intervals. Both return a :class:`~robopath.results.PlanResult` whose ``feasible`` flag comes from an
independent re-check: a new evaluation with a four times finer torque/tip sampling and Pinocchio's
own frame accelerations (the optimisers use the closed-form 2R tip acceleration). An optimiser
result that fails the re-check by a hair (it ends on the constraint boundary, and the finer
sampling may see a peak 1e-6 higher) is stretched by the smallest uniform time scale that passes
it; one that fails otherwise is reported infeasible, never feasible.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from .config import Config, METHODS
from .constraints import ConstraintEvaluator, Evaluation, Limits, interval_lower_bounds
from .curves import Path as CurvePath
from .curves import make_curve
from .exceptions import ConfigError, OptimizerError
from .optimize import hooke_jeeves, scale_to_feasible, slsqp
from .results import OptimizerInfo, PlanResult
from .robot import RobotModel

__all__ = ["Problem", "build_problem", "plan", "check", "limits_from_config"]


@dataclass
class Problem:
    """Everything the optimiser needs, in SI units.

    Attributes:
        title: a name for reports.
        robot: the robot model.
        curve: the Cartesian curve.
        cartesian_knots: knots on the curve, (n, 2) [m].
        joint_knots: their joint angles, (n, 2) [rad].
        limits: the limits (SI).
        lower_bounds: eq. 4.17 lower bound of each interval [s].
        samples_per_span: torque/tip sampling of the optimisers' evaluation.
        recheck_samples_per_span: sampling of the independent re-check.
        config: the config it came from (None when built by hand).
    """

    title: str
    robot: RobotModel
    curve: CurvePath
    cartesian_knots: np.ndarray
    joint_knots: np.ndarray
    limits: Limits
    lower_bounds: np.ndarray
    samples_per_span: int = 16
    recheck_samples_per_span: int = 64
    config: Config | None = None

    @property
    def n_intervals(self) -> int:
        """Number of knot intervals n - 1."""
        return len(self.joint_knots) - 1

    def evaluator(self) -> ConstraintEvaluator:
        """The optimisers' constraint evaluation."""
        return ConstraintEvaluator(self.joint_knots, self.limits, self.robot,
                                   samples_per_span=self.samples_per_span)

    def recheck_evaluator(self) -> ConstraintEvaluator:
        """The independent re-check: finer sampling, Pinocchio frame accelerations."""
        return ConstraintEvaluator(self.joint_knots, self.limits, self.robot,
                                   samples_per_span=self.recheck_samples_per_span,
                                   tip_method="pinocchio")

    def intervals(self, value: float | Sequence[float], field: str = "optimizer.initial"
                  ) -> np.ndarray:
        """Expand an interval setting (one value, or one per interval) to an array [s].

        Raises:
            ConfigError: wrong length or a value <= 0, naming ``field``.
        """
        arr = np.atleast_1d(np.asarray(value, dtype=float))
        n = self.n_intervals
        if arr.size == 1:
            arr = np.full(n, float(arr[0]))
        if arr.size != n:
            raise ConfigError(f"{field}: {arr.size} intervals given, but the path has "
                              f"{n + 1} knots, so {n} intervals are needed", arr.tolist(),
                              field=field)
        if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
            raise ConfigError(f"{field}: every interval must be > 0 s, got {arr.tolist()}",
                              arr.tolist(), field=field)
        return arr


def _deg_pairs(pairs) -> tuple:
    if pairs is None:
        return (None, None)
    return tuple(None if p is None else (math.radians(p[0]), math.radians(p[1])) for p in pairs)


def limits_from_config(config: Config, robot: RobotModel, scara_limits: dict | None = None
                       ) -> Limits:
    """SI limits from the config's ``[limits]`` (user units), SCARA.DAT and, if asked, the URDF.

    Precedence: a ``[limits]`` entry, then SCARA.DAT's value, then (``from_urdf = true``) the
    URDF's position/velocity/effort limits.
    """
    lc = config.limits
    values: dict[str, object] = {}
    urdf = robot.urdf_limits() if lc.from_urdf else None
    for name in ("position", "velocity", "acceleration", "jerk", "torque"):
        given = getattr(lc, name)
        if given is None and scara_limits is not None:
            given = [tuple(p) for p in scara_limits[name]]
        if given is not None:
            values[name] = tuple(given) if name == "torque" else _deg_pairs(given)
        elif urdf is not None and name in urdf:
            values[name] = tuple(urdf[name])
    tip = lc.tip_acceleration
    if tip is None and scara_limits is not None:
        tip = scara_limits["tip_acceleration"]
    return Limits(tip_acceleration=tip, **values)


def build_problem(config: Config) -> Problem:
    """Build the robot, the curve, the knots and the limits of a config.

    Raises:
        RobopathError: an :class:`~robopath.exceptions.InputError` naming the culprit (URDF,
            joint, curve field, unreachable or singular knot...).
    """
    rc = config.robot
    scara_limits = None
    if rc.scara_dat is not None:
        from .robot.scara_dat import read_scara_dat

        dat = read_scara_dat(rc.scara_dat)
        payload = rc.payload if rc.payload else dat.payload
        robot = RobotModel(rc.scara_dat, payload=payload, urdf_xml=dat.urdf(),
                           tip_offset=rc.tip_offset)
        scara_limits = dat.limits_dict()
    else:
        robot = RobotModel(rc.urdf, joints=rc.joints, tip=rc.tip, locked=rc.locked,
                           locked_units="user",
                           payload=rc.payload, tip_offset=rc.tip_offset)
    pc = config.path
    curve = make_curve(pc.curve, pc.points, order=pc.order)
    # Explicit knots are the points themselves; a curve is sampled into `samples` knots.
    knots = curve.knots() if pc.curve == "knots" else curve.knots(pc.samples)
    joint_knots = robot.inverse_kinematics(knots, elbow=rc.elbow)
    limits = limits_from_config(config, robot, scara_limits)
    return Problem(config.title, robot, curve, np.asarray(knots, dtype=float), joint_knots, limits,
                   interval_lower_bounds(joint_knots, limits),
                   config.evaluation.samples_per_span,
                   config.evaluation.recheck_samples_per_span, config)


def _recheck(problem: Problem, h: np.ndarray) -> tuple[np.ndarray, Evaluation]:
    """Re-check ``h`` independently; stretch it by a hair if the finer check needs it."""
    checker = problem.recheck_evaluator()
    ev = checker.evaluate(h)
    if ev.feasible or ev.violation > 0.02:
        return h, ev
    scaled = scale_to_feasible(h, checker.violation, max_scale=1.01, rel_tol=1e-9)
    if scaled is None:
        return h, ev
    h2 = scaled[0] if scaled[1] >= 1 else h
    return h2, checker.evaluate(h2)


def check(problem: Problem, intervals: float | Sequence[float]) -> PlanResult:
    """Evaluate every constraint for given knot intervals (``robopath check``).

    Args:
        problem: the problem.
        intervals: the knot intervals [s] (one value for all, or one per interval).

    Returns:
        The result; ``feasible`` says whether every limit holds (independent re-check, no
        stretching).
    """
    h = problem.intervals(intervals, field="--intervals")
    ev = problem.recheck_evaluator().evaluate(h)
    return PlanResult.from_evaluation(problem, ev, optimizer=None)


def plan(problem: Problem, method: str | None = None,
         initial: float | Sequence[float] | None = None, *, step: float | None = None,
         tolerance: float | None = None, acceleration: float | None = None,
         escape: bool | None = None, max_evaluations: int | None = None,
         goal: float | None = None) -> PlanResult:
    """Minimise the total time ``T = sum(h)`` subject to every constraint.

    Args:
        problem: the problem.
        method: ``hooke-jeeves`` (the thesis's modified pattern search with goal programming),
            ``slsqp`` (gradient-based, from the initial guess scaled to the feasible boundary) or
            ``hooke-jeeves+slsqp`` (pattern search, then SLSQP from its result). Default: the
            config's.
        initial: initial intervals [s]; default: the config's.
        step: Hooke-Jeeves initial step [s]; default: a tenth of each initial interval.
        tolerance: Hooke-Jeeves final step [s].
        acceleration: Hooke-Jeeves pattern acceleration factor (>= 1).
        escape: use the escape algorithm.
        max_evaluations: evaluation budget.
        goal: the goal on T [s] (Hooke-Jeeves' goal programming, §4.2.2): the pattern search
            stops improving once T <= goal; default: the config's (none).

    Returns:
        The result, re-checked independently.
    """
    oc = problem.config.optimizer if problem.config is not None else None
    method = method or (oc.method if oc else "hooke-jeeves")
    if method not in METHODS:
        raise OptimizerError(f"optimizer.method: {method!r} is not one of {', '.join(METHODS)}",
                             method)
    initial = initial if initial is not None else (oc.initial if oc else 7.0)
    h0 = problem.intervals(initial)
    tolerance = tolerance if tolerance is not None else (oc.tolerance if oc else 1e-3)
    acceleration = acceleration if acceleration is not None else (oc.acceleration if oc else 1.0)
    escape = escape if escape is not None else (oc.escape if oc else True)
    max_evaluations = max_evaluations or (oc.max_evaluations if oc else 20000)
    goal = goal if goal is not None else (oc.goal if oc else None)
    # None: the Hooke-Jeeves default, a tenth of each initial interval.
    step = step if step is not None else (oc.step if oc else None)
    ev = problem.evaluator()
    lower = problem.lower_bounds
    t0 = time.perf_counter()
    info = OptimizerInfo(method=method, initial=h0.tolist())
    h = h0
    if method.startswith("hooke-jeeves"):
        def search(start: np.ndarray):
            return hooke_jeeves(lambda x: float(np.sum(x)), start, violation=ev.violation,
                                violation_batch=ev.screen_batch, step=step,
                                tolerance=tolerance, acceleration=acceleration, lower=lower,
                                goal=goal, escape=escape, max_evaluations=max_evaluations)

        res = search(h0)
        if not res.feasible:
            # The starting-point algorithm ended outside the constraints (the thesis's case 1):
            # "try another starting point": the initial intervals stretched uniformly to the
            # feasible boundary (velocities scale as 1/s, accelerations 1/s^2, jerks 1/s^3).
            stretched = scale_to_feasible(np.maximum(h0, lower), ev.violation)
            if stretched is not None:
                first = res
                res = search(stretched[0])
                res.evaluations += first.evaluations
                res.cycles += first.cycles
                res.start_feasible = False
                res.message = (f"the starting-point search from the initial intervals ended "
                               f"infeasible; restarted from them stretched x{stretched[1]:.4g}: "
                               + res.message)
        h = res.x
        info.cycles, info.evaluations, info.escapes = res.cycles, res.evaluations, res.escapes
        info.start_feasible = res.start_feasible
        info.message = res.message
        info.hooke_jeeves_total = float(np.sum(res.x)) if res.feasible else None
        if not res.feasible:
            info.seconds = time.perf_counter() - t0
            final = problem.recheck_evaluator().evaluate(h)
            return PlanResult.from_evaluation(problem, final, optimizer=info)
    if method in ("slsqp", "hooke-jeeves+slsqp"):
        start = h
        if method == "slsqp":
            scaled = scale_to_feasible(np.maximum(h0, lower), ev.violation)
            if scaled is None:
                info.seconds = time.perf_counter() - t0
                info.message = "no uniform time scale up to 1000x makes the start feasible"
                final = problem.recheck_evaluator().evaluate(h0)
                return PlanResult.from_evaluation(problem, final, optimizer=info)
            start = scaled[0]
        g = slsqp(ev.margin_vector, start, lower)
        info.iterations = g.iterations
        info.evaluations = (info.evaluations or 0) + g.evaluations
        info.message = (info.message + "; " if info.message else "") + f"SLSQP: {g.message}"
        cand = g.x
        # SLSQP ends on the boundary of its sampled constraints: make it feasible for the
        # optimisers' own evaluation (a uniform stretch of at most 1 %), else keep the start.
        if not ev.evaluate(cand).feasible:
            fixed = scale_to_feasible(cand, ev.violation, max_scale=1.01, rel_tol=1e-10)
            cand = fixed[0] if fixed is not None and fixed[1] >= 1 else None
        h = cand if cand is not None and np.sum(cand) <= np.sum(start) else start
    info.seconds = time.perf_counter() - t0
    h, final = _recheck(problem, np.asarray(h, dtype=float))
    return PlanResult.from_evaluation(problem, final, optimizer=info)


def problem_from_file(path: str | Path) -> Problem:
    """Load a config file and build its problem."""
    from .config import load_config

    return build_problem(load_config(path))
