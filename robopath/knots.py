"""The knots (the pipeline's second step): fixed, or chosen to hold ``path.max_deviation``.

The thesis samples a fixed number of knots on the curve (``path.samples``, uniform in the curve's
parameter). Between knots the tip follows the joint spline, not the designed curve, and how far
it strays depends on the timing too (the spline's shape in joint space depends on the
intervals). With ``path.max_deviation`` robopath chooses the knots instead:

1. plan on :data:`INITIAL_KNOTS` uniform knots;
2. predict the deviation of each span with the current timing, splitting each planned interval
   in two where a knot is inserted (the tip's distance from the curve, sampled at
   :data:`SAMPLES_PER_SPAN` points per span, to the curve's nearest point);
3. insert a knot at the parameter midpoint of every span whose predicted deviation exceeds
   :data:`PREDICT_FRACTION` of the bound, and repeat 2-3 until none does;
4. plan again on the new knots, from the config's initial intervals (a cold start: IPOPT,
   an interior-point method, converged worse from the near-optimal split intervals);
5. measure the planned trajectory's deviation (the result's ``path_deviation``, an independent
   dense sampling): done if it holds, else insert knots in the spans that break it and go back
   to 4 (at most :data:`MAX_ROUNDS` plans).

More than :data:`MAX_KNOTS` knots is refused (exit 2: the bound is too tight for the curve
and the limits). The result's ``notes`` record the rounds and the knot count.

The module sits below the planner (config -> path -> knots -> joints -> ... -> result): the
planner asks it for the knot count, the knots' orientations (:func:`orientation_knots`) and,
with ``path.max_deviation``, for :func:`plan_within_deviation`, to which it hands its own
``plan_on_knots`` and ``build_problem``; this module imports neither.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Callable

import numpy as np

from .config import Config
from .curves import Path as CurvePath
from .curves import make_curve
from .exceptions import ConfigError
from .optimize.registry import run_entry
from .optimize.settings import Settings
from .optimize.size import check_size
from .problems import Problem
from .results import PlanResult
from .spline import JointSpline
from .units import angle_to_rad

__all__ = ["INITIAL_KNOTS", "MAX_KNOTS", "MAX_ROUNDS", "plan_within_deviation",
           "span_deviation", "orientation_knots"]

#: Uniform knots of the first plan (the thesis's count).
INITIAL_KNOTS = 9
#: The most knots chosen.
MAX_KNOTS = 1025
#: The most plans (the first included).
MAX_ROUNDS = 6
#: Spans are split until their predicted deviation is below this fraction of the bound.
PREDICT_FRACTION = 0.7
#: Points per span of the deviation measurement.
SAMPLES_PER_SPAN = 33


def span_deviation(problem: Problem, joint_knots: np.ndarray, h: np.ndarray,
                   nearest) -> np.ndarray:
    """The largest distance of the tip from the designed curve in each real knot interval [m].

    Args:
        problem: a problem of the same robot and curve (its boundary is used).
        joint_knots: the joint knots (n, J) [rad, m].
        h: the intervals [s] (n - 1, or n + 1 at rest).
        nearest: the curve's :class:`~robopath.deviation.CurveNearest`.

    Returns:
        (n - 1,) [m].
    """
    sp = JointSpline.fit_rest(joint_knots, h) if problem.boundary == "rest" else \
        JointSpline.fit(joint_knots, h)
    t = sp.sample_times(SAMPLES_PER_SPAN)
    d = nearest.distance(problem.robot.forward_kinematics(sp(t)))
    span = np.clip(np.searchsorted(sp.times, t, side="right") - 1, 0, len(sp.h) - 1)
    n_real = len(joint_knots) - 1
    real = span if problem.boundary != "rest" else np.clip(span - 1, 0, n_real - 1)
    out = np.zeros(n_real)
    np.maximum.at(out, real, d)
    return out


def _split(problem: Problem, params: np.ndarray, h: np.ndarray, bad: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray]:
    """Insert a knot at the parameter midpoint of each real interval in ``bad``; split its
    planned time in two (the virtual spans of "rest" keep theirs)."""
    rest = problem.boundary == "rest"
    n_real = len(params) - 1
    if rest:   # real interval i <- spans: 0 -> (0, 1), n_real - 1 -> (last two), else i + 1
        real_h = np.concatenate([[h[0] + h[1]], h[2:-2], [h[-2] + h[-1]]]) if n_real > 1 \
            else np.array([h.sum()])
    else:
        real_h = h
    new_p, new_h = [params[0]], []
    for i in range(n_real):
        if bad[i]:
            new_p += [0.5 * (params[i] + params[i + 1]), params[i + 1]]
            new_h += [real_h[i] / 2, real_h[i] / 2]
        else:
            new_p.append(params[i + 1])
            new_h.append(real_h[i])
    new_h = np.asarray(new_h)
    if rest:
        f0 = h[0] / (h[0] + h[1]) if n_real > 1 else 0.5
        f1 = h[-1] / (h[-2] + h[-1]) if n_real > 1 else 0.5
        first, last = new_h[0], new_h[-1]
        new_h = np.concatenate([[first * f0, first * (1 - f0)], new_h[1:-1],
                                [last * (1 - f1), last * f1]]) if len(new_h) > 1 else \
            np.array([first * f0, first * (1 - f0 - f1), first * f1])
    return np.asarray(new_p), new_h


def plan_within_deviation(problem: Problem, settings: Settings,
                          plan_on_knots: Callable[[Problem, Settings], PlanResult],
                          build_problem: Callable[..., Problem]) -> PlanResult:
    """Plan with knots chosen to keep the tip within ``path.max_deviation`` (module docstring).

    Args:
        problem: the problem built from the config (its first, uniform knots).
        settings: the plan's options (each round plans with them).
        plan_on_knots: plans a problem on its own knots
            (:func:`robopath.planner.plan_on_knots`).
        build_problem: builds the problem of a config at given knot parameters
            (:func:`robopath.planner.build_problem`).

    Returns:
        The :class:`~robopath.results.PlanResult` of the final knots.

    Raises:
        ConfigError: more than :data:`MAX_KNOTS` knots would be needed (``path.max_deviation``).
    """
    from . import interrupt

    config = problem.config
    method = settings.method
    bound = float(config.path.max_deviation)
    nearest = problem.nearest()
    t0 = time.perf_counter()
    params = np.asarray(problem.knot_params, dtype=float)
    current = dataclasses.replace(problem)     # the caller's problem stays as it was
    history = []
    rounds: list[dict] = []
    out_of_time = False
    best_feasible = None
    result = None
    h = None
    # The rounds share optimizer.time_limit (a plan's deadline when planner.plan set one):
    # each optimiser run stops by it, and no round starts after it.
    with interrupt.time_limit(settings.time_limit, enforce=False):
        for round_ in range(MAX_ROUNDS):
            # Intervals reported from now on belong to this round's knots (an interrupted run
            # writes them with this problem).
            interrupt.begin(current, method)
            interrupt.doing(stage=f"knot selection round {round_ + 1}")
            if method in ("slsqp", "hooke-jeeves+slsqp"):
                check_size(current.n_intervals, method,
                           f"path.max_deviation = {bound:g} m: the knots chosen for it give")
            if result is not None and result.optimizer is not None:   # the earlier rounds, listed
                opt = result.optimizer
                rounds.append(run_entry(opt.method, opt.status,
                                        result.total_time if result.feasible else None, opt.message,
                                        round=round_, knots=len(result.joint_knots)))
            result = plan_on_knots(current, settings)
            if result.feasible:
                best_feasible = result
            h = np.asarray(result.intervals, dtype=float)
            measured = result.path_deviation.max if result.path_deviation is not None else 0.0
            history.append((len(params), measured))
            if measured <= bound or round_ == MAX_ROUNDS - 1:
                break
            if interrupt.remaining_time() == 0.0:  # optimizer.time_limit: no round more
                out_of_time = True
                break
            # Insert where the planned trajectory breaks the bound, then wherever the prediction
            # with split intervals still comes within PREDICT_FRACTION of it.
            dev = span_deviation(current, current.joint_knots, h, nearest)
            bad = dev > bound
            while True:
                if len(params) + int(bad.sum()) > MAX_KNOTS:
                    raise ConfigError(
                        f"{config.source or 'config'}: path.max_deviation = {bound:g} m needs more "
                        f"than {MAX_KNOTS} knots on this curve (with {len(params)} knots the tip "
                        f"strays {float(dev.max()):.3g} m); allow a larger deviation",
                        bound, field="path.max_deviation")
                params, h = _split(current, params, h, bad)
                joint = _joint_knots(current, config, params)
                dev = span_deviation(current, joint, h, nearest)
                bad = dev > PREDICT_FRACTION * bound
                if not np.any(bad):
                    break
            current = build_problem(config, knot_params=params)
            current.nearest_finder = nearest     # one curve finder for every round
    note = ("path.max_deviation = %g m: knots chosen in %d plan(s): %s; %.2f s" % (
        bound, len(history), ", ".join(f"{n} knots -> {d * 1e3:.4g} mm" for n, d in history),
        time.perf_counter() - t0))
    if out_of_time and not result.feasible and best_feasible is not None:
        result = best_feasible          # the last round ran out before a feasible point
    if result.optimizer is not None and rounds:
        mine = len(result.joint_knots)
        result.optimizer.runs = [r for r in rounds if r["knots"] != mine] + \
            (result.optimizer.runs or [])
    if out_of_time:
        result.optimizer.status = "budget"
        result.optimizer.message += (f"; optimizer.time_limit reached while choosing the knots: "
                                     f"path.max_deviation = {bound:g} m is not met by these "
                                     f"{len(result.joint_knots)} knots")
        result.notes.append(note)
        return result
    if history[-1][1] > bound:
        raise ConfigError(
            f"{config.source or 'config'}: path.max_deviation = {bound:g} m: after {MAX_ROUNDS} "
            f"plans ({note.split(': ', 1)[1]}) the tip still strays {history[-1][1]:.3g} m; "
            "allow a larger deviation", bound, field="path.max_deviation")
    result.notes.append(note)
    if result.path_deviation is not None and result.path_deviation.orientation_max is not None:
        result.notes.append(
            "path.max_deviation bounds the tip's position only: its orientation strays up to "
            + (f"{result.path_deviation.orientation_max:.3g} rad" if config.system == "si" else
               f"{np.degrees(result.path_deviation.orientation_max):.3g} deg")
            + " from the planned one")
    return result


def _joint_knots(problem: Problem, config, params: np.ndarray) -> np.ndarray:
    """The joint knots at curve parameters ``params`` (the problem's IK settings)."""
    knots = problem.curve(params)
    orientation = None
    if problem.orientation_knots is not None:
        orientation = orientation_knots(config, problem.curve, params, len(knots))
    return problem.robot.inverse_kinematics(knots, elbow=config.robot.elbow,
                                            orientation=orientation,
                                            position_limits=problem.limits.position)


#: [m/rad]: how the angles of a per-point orientation ride along with the control points.
_ANGLE_SCALE = 1e-7


def orientation_knots(config: Config, curve: CurvePath, knots_param: np.ndarray | None,
                      n_knots: int) -> np.ndarray | None:
    """The tip's orientation at each knot [rad], unwrapped, or None (free: ``path.orientation``
    unset or ``"free"``).

    Args:
        config: the config (its ``path.orientation``, ``curve`` and ``order``).
        curve: the designed curve.
        knots_param: the knots' curve parameters (None for explicit knots: their index).
        n_knots: the number of knots.

    Raises:
        ConfigError: ``"tangent"`` where the curve has no tangent (a zero derivative).
    """
    pc = config.path
    o = pc.orientation
    if o is None or o == "free":
        return None
    if o == "tangent":
        s = knots_param if knots_param is not None else np.arange(n_knots, dtype=float)
        if curve.fixed_knots:
            pts = np.asarray(curve.points, dtype=float)
            d = np.gradient(pts, axis=0)
        else:
            d = np.asarray(curve(s, 1), dtype=float)
        bad = np.flatnonzero(np.hypot(d[:, 0], d[:, 1]) < 1e-12)
        if bad.size:
            raise ConfigError(f"path.orientation = \"tangent\": the path has no tangent at knot "
                              f"{int(bad[0]) + 1} (zero derivative)", "tangent",
                              field="path.orientation")
        return np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    if isinstance(o, list):
        angles = np.asarray(o, dtype=float)
        angles = np.unwrap(angles if config.system == "si" else np.radians(angles))
        if curve.fixed_knots:
            return angles
        # Blended by the curve's own basis: the angle rides along as a third coordinate,
        # scaled so small that it cannot move a parabolic blend's chords (which depend on the
        # points' distances); Bezier and B-spline bases do not depend on the points at all.
        eps = _ANGLE_SCALE
        pts = np.column_stack([np.asarray(curve.points, dtype=float)[:, :2], eps * angles])
        blended = make_curve(pc.curve, pts, order=pc.order)
        values = np.asarray(blended(knots_param), dtype=float)
        drift = float(np.max(np.abs(values[:, :2] - np.asarray(curve(knots_param))[:, :2])))
        assert drift < 1e-9, drift  # the angle did not move the path
        return values[:, 2] / eps
    return np.full(n_knots, angle_to_rad(float(o), config.system))
