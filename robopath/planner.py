"""The pipeline: config -> path -> knots -> joints -> spline -> constraints -> optimiser -> result.

:func:`build_problem` turns a validated :class:`~robopath.config.Config` into a :class:`Problem`
(:mod:`robopath.problems`: robot model, curve, Cartesian and joint knots, limits in SI,
eq. 4.17 lower bounds; the knots from :mod:`robopath.knots`, which also chooses them for
``path.max_deviation``, given :func:`plan_on_knots`);
:func:`plan` minimises ``T = sum(h)`` with the chosen optimiser and :func:`check` evaluates given
intervals. Both return a :class:`~robopath.results.PlanResult` whose ``feasible`` flag comes from an
independent re-check: a new evaluation with a four times finer torque/tip sampling and Pinocchio's
own frame accelerations (the optimisers use the closed-form 2R tip acceleration). An optimiser
result that fails the re-check by a hair (it ends on the constraint boundary, and the finer
sampling may see a peak 1e-6 higher) is stretched by the smallest uniform time scale that passes
it; one that fails otherwise is reported infeasible, never feasible.
"""

from __future__ import annotations

import os
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .config import Config, ConfigReader, fixed_knots_refusal
from .constraints import Evaluation, Limits, families, family, interval_lower_bounds
from .feasibility import prove_feasible_knots
from .curves import make_curve
from .exceptions import ConfigError
from .knots import INITIAL_KNOTS, orientation_knots, plan_within_deviation
from .optimize import get as get_method
from .optimize.registry import run_entry
from .optimize.scaling import scale_to_feasible, stretch_estimate
from .optimize.settings import OPTION_NAMES, Settings, check_option
from .problems import Problem
from .results import OptimizerInfo, PlanResult
from .robot import RobotModel, build_robot
from .obstacles import in_degrees as obstacles_in_degrees
from .units import to_si
from .waypoints import check_header

__all__ = ["Problem", "build_problem", "plan", "plan_on_knots", "resolve_settings", "check",
           "limits_from_config", "interrupted_result"]


#: The shortest knot interval robopath plans [s] (the optimisers' lower bound where eq. 4.17
#: gives less; a result with intervals at it says so in a note).
INTERVAL_FLOOR = 1e-3


def limits_from_config(config: Config, robot: RobotModel, scara_limits: dict | None = None
                       ) -> Limits:
    """SI limits from the config's ``[limits]`` (user units), SCARA.DAT and, if asked, the URDF.

    Precedence: a ``[limits]`` entry, then SCARA.DAT's value (for the families SCARA.DAT
    gives), then (``from_urdf = true``) the URDF's position/velocity/effort limits. Every
    per-joint entry has one pair per planned joint. Each family converts its own entry.

    Raises:
        ConfigError: an entry's pair count differs from the number of planned joints.
    """
    lc = config.limits
    values: dict[str, object] = {}
    urdf = robot.urdf_limits() if lc.from_urdf else None
    n = robot.n_joints
    source = f"{config.source or 'config'}"
    for fam in families():
        given = lc[fam.name]
        where = f"{source}: limits.{fam.name}"
        system = config.system      # SCARA.DAT's limits are in its own (the thesis's) units
        if given is None and scara_limits is not None and fam.scara_dat:
            system = "user"
            # The file's limits pass the same checks as a config's, in the same words after
            # the location (its line).
            raw = scara_limits[fam.name]
            where = f"{scara_limits['source']}: line {scara_limits['lines'][fam.name]}"
            _check_limit(fam, raw if fam.limit_kind == "pairs" else [(None, raw)],
                         robot.joint_units, where, ", joint {j}")
            rd = ConfigReader(config.robot.scara_dat)
            given = fam.parse_limit(rd, f"SCARA.DAT {fam.label} limits",
                                    [list(p) for p in raw] if fam.limit_kind == "pairs" else raw)
        if given is not None and fam.limit_kind == "pairs" and len(given) != n:
            raise ConfigError(
                f"{config.source or 'config'}: limits.{fam.name}: {len(given)} pair(s) given, "
                f"but {n} joints are planned ({', '.join(robot.joint_names)}); give one "
                "[lower, upper] per planned joint ([] for none)", given,
                field=f"limits.{fam.name}", file=None if config.source is None else
                str(config.source))
        if given is not None:
            if fam.limit_kind == "pairs":
                _check_limit(fam, given, robot.joint_units, where, "[{i}]", system=system)
            values[fam.name] = fam.si_limit(given, robot.joint_units, system)
        elif urdf is not None and fam.from_urdf and fam.name in urdf:
            values[fam.name] = tuple(urdf[fam.name])
            user = [None if b is None else tuple(
                float(v) for v in fam.to_user(np.asarray(b), u, config.system))
                for b, u in zip(values[fam.name], robot.joint_units)]
            _check_limit(fam, user, robot.joint_units,
                         f"{robot.urdf_path or 'URDF'}: joint", " {name} <limit>",
                         robot.joint_names, suffix="; set limits." + fam.name + " instead",
                         system=config.system)
        elif fam.limit_kind == "pairs":
            values[fam.name] = (None,) * n
    return Limits(**values)




def _check_limit(fam, pairs, joint_units, where: str, joint: str, names=None,
                 suffix: str = "", system: str = "user") -> None:
    """Refuse a limit no timing meets or no arm has (:meth:`Family.limit_problem`), from any
    source, in the same words after its location.

    Args:
        fam: the family.
        pairs: per joint ``(lower, upper)`` or None (a tip quantity: one pair), user units.
        joint_units: per joint ``"deg"`` or ``"m"``.
        where: the location: ``FILE: limits.velocity``, ``FILE: line 5``, ``URDF: joint``.
        joint: appended per joint: ``{i}`` (0-based), ``{j}`` (1-based) and ``{name}``.
        names: the joints' names (for ``{name}``).
        suffix: appended to the message.
        system: the unit system of ``pairs`` (``"user"``: the thesis's, or ``"si"``).

    Raises:
        ConfigError: the first unsound limit.
    """
    for i, pair in enumerate(pairs):
        if pair is None:
            continue
        unit = joint_units[i] if fam.per_joint and i < len(joint_units) else None
        problem = fam.limit_problem(pair[0], pair[1], unit, system)
        if problem:
            at = joint.format(i=i, j=i + 1, name=names[i] if names else "") if fam.per_joint \
                else ""
            raise ConfigError(f"{where}{at}: {problem}{suffix}", list(pair),
                              field=where.split(": ", 1)[-1] + at)


def robot_from_config(config: Config):
    """The robot model of a config, and its SCARA.DAT limits (or None).

    Raises:
        RobopathError: the URDF or SCARA.DAT cannot be read, or the robot keys (joints, tip,
            locked joints, plane) do not fit it.
    """
    rc = config.robot
    joint_path = config.path.curve == "joints"
    robot, scara = build_robot(rc.scara_dat if rc.scara_dat is not None else rc.urdf,
                               scara_dat=rc.scara_dat is not None, joints=rc.joints,
                               tip=rc.tip, locked=rc.locked, locked_units=config.system,
                               payload=rc.payload, tip_offset=rc.tip_offset,
                               plane=rc.plane, gravity=rc.gravity, all_joints=joint_path,
                               require_planar=not joint_path)
    robot.angle_unit = "rad" if config.unit_system == "si" else "deg"    # its messages
    return robot, scara


def _massless(config: Config, robot: RobotModel, limits: Limits) -> list[str]:
    """Torque-limited planned joints that move no mass: exit 2 where the joint's whole subtree
    is massless (its torque is 0 whatever the timing: the limit would be met by no physics),
    a note where its own body is (its torque comes from the links further out only)."""
    massless = getattr(robot, "massless", {}) or {}
    lower, upper = family("torque").bounds(limits, robot.n_joints)
    notes = []
    for k, how in sorted(massless.items()):
        name = robot.joint_names[k]
        if not (np.isfinite(lower[k]) or np.isfinite(upper[k])):
            if how == "whole":
                notes.append(f"joint {name} moves no mass (no link from it outwards has an "
                             "<inertial> with mass): its torque is reported as 0")
            continue
        if how == "whole":
            given = config.limits["torque"] is not None
            where = f"limits.torque[{k}]" if given else \
                f"{config.robot.scara_dat}: line 8" if config.robot.scara_dat is not None \
                else f"limits.from_urdf: joint {name}'s <limit effort>"
            raise ConfigError(
                f"{config.source or 'config'}: {where}: joint {name} moves no mass "
                f"(no link from it outwards has an <inertial> with mass in {robot.urdf_path}): "
                "its torque is 0 whatever the timing; give the links their inertials, or "
                f"leave joint {name} unlimited (" + ("[]" if given else "limits.torque with "
                                                     "[] for it") + ")", name,
                field=f"limits.torque[{k}]" if given else "limits.from_urdf")
        notes.append(f"joint {name}'s own link has no mass in the URDF (no <inertial>): its "
                     "torque comes from the links further out only")
    return notes


def _notes(config: Config, robot: RobotModel) -> list[str]:
    """Console notes on what the config left implicit: locked joints and mimics."""
    notes = []
    if robot.locked:
        parts = []
        for name, value in robot.locked_user.items():
            origin = "robot.locked" if name in config.robot.locked else "default"
            unit = robot.locked_units[name]
            if unit == "deg" and config.unit_system == "si":
                value, unit = float(np.radians(value)), "rad"
            parts.append(f"{name} at {value:g} {unit} ({origin})")
        default = "" if config.robot.joints else " (the default: " + (
            "every movable joint" if config.path.curve == "joints" else
            "the first two movable joints") + "; set robot.joints to plan others)"
        notes.append(f"planned joints: {', '.join(robot.joint_names)}{default}; locked: "
                     f"{', '.join(parts)}; their holding torques are reported (locked_joints)")
    for m in robot.mimics.values():
        state = "locked with it" if m.joint in robot.locked_mimics else "moves with it"
        notes.append(f"mimic joint {m.joint} follows {m.directing} (x{m.multiplier:g} "
                     f"{m.offset:+g}); {state}")
    return notes


def _refuse_degenerate(problem: "Problem") -> None:
    """A problem whose minimum time is 0 is not optimised (exit 2), never "solved" by a floor.

    Raises:
        ConfigError: the joints do not move (a zero-length path), or no limit bounds the time
            (no velocity, acceleration, jerk, torque or tip limit: any T > 0 is feasible).
    """
    config, limits = problem.config, problem.limits
    where = f"{config.source or 'config'}" if config is not None else "the problem"
    if np.max(np.abs(np.diff(problem.joint_knots, axis=0))) < 1e-12:
        raise ConfigError(f"{where}: path.points: the path has zero length (the joints do not "
                          "move between the knots): there is no motion to time", None,
                          field="path.points")
    # A family bounds the time when a stretch changes it (its time_power) and it is limited.
    timing = [f for f in families() if f.time_power]
    if not any(f.limited(limits) for f in timing):
        names = [f.label for f in timing]
        raise ConfigError(f"{where}: limits: no {', '.join(names[:-1])} or {names[-1]} limit "
                          "bounds the time, so any T > 0 would do; give at least one (or "
                          "limits.from_urdf = true)", None, field="limits")


def _attach_obstacles(config: Config, robot: RobotModel, joint_knots: np.ndarray,
                      knots: np.ndarray, limits: Limits) -> list[str]:
    """Give the robot its clearance model; a knot closer than the limit is exit 2. Returns
    the note on the obstacles out of reach (none: empty)."""
    from .robot.collision import attach_obstacles

    limit = 0.0 if limits.clearance is None else float(limits.clearance)
    model = attach_obstacles(robot, obstacles_in_degrees(config.obstacles, config.system), limit)
    for i, q in enumerate(joint_knots):
        c = model.closest(q)
        if c.min < limit:
            where = ", ".join(f"{v:.4f}" for v in np.atleast_1d(knots[i]))
            what = (f"inside {c.obstacle_label} (penetration {-c.min:.4g} m)" if c.min < 0 else
                    f"{c.min:.4g} m from {c.obstacle_label}, closer than limits.clearance = "
                    f"{limit:g} m" if limit > 0 else f"touching {c.obstacle_label}")
            raise ConfigError(f"{config.source or 'config'}: knot {i + 1} at ({where}) m: link "
                              f"{c.link!r} is {what}", i + 1, field="obstacles")
    if not model.skipped:
        return []
    n, total = len(model.skipped), len(config.obstacles)
    return [f"{n} of {total} obstacles are out of the arm's reach (no point of it comes within "
            f"{model.skipped_distance:.4g} m of them, beyond limits.clearance = {limit:g} m): "
            f"left out; the clearance is to the nearest of the other {total - n}"]


def _check_knot_selection(config: Config) -> None:
    """``path.max_deviation`` chooses the knots: refuse what needs fixed knots (also after
    command-line overrides such as ``--curve``, which skip the config's own checks)."""
    pc = config.path
    if pc.max_deviation is None:
        return
    where = f"{config.source or 'config'}: path.max_deviation"
    refusal = fixed_knots_refusal(pc.curve)
    if refusal:
        raise ConfigError(f"{where}: {refusal}", pc.max_deviation, field="path.max_deviation")
    oc = config.optimizer
    if oc.starts > 1:
        raise ConfigError(f"{where}: with optimizer.starts = {oc.starts}: each start would choose "
                          "its own knots; use one start (or fixed path.samples)", oc.starts,
                          field="path.max_deviation")
    if isinstance(oc.initial, (list, tuple)) and len(oc.initial) != 1:
        raise ConfigError(f"{where}: optimizer.initial gives {len(oc.initial)} intervals, but the "
                          "knot count is chosen while planning; give one interval for all",
                          oc.initial, field="optimizer.initial")


def build_problem(config: Config, knot_params: np.ndarray | None = None) -> Problem:
    """Build the robot, the curve, the knots and the limits of a config.

    Args:
        config: the config.
        knot_params: the knots' curve parameters (default: ``path.samples`` uniform ones; with
            ``path.max_deviation``, the first of :mod:`robopath.knots`' rounds).

    Raises:
        RobopathError: an :class:`~robopath.exceptions.InputError` naming the culprit (URDF,
            joint, curve field, unreachable or singular knot, a limit entry whose pair count
            does not match the planned joints...).
    """
    _check_knot_selection(config)
    rc = config.robot
    robot, scara_limits = robot_from_config(config)
    pc = config.path
    limits = limits_from_config(config, robot, scara_limits)
    notes = _notes(config, robot) + _massless(config, robot, limits)
    orientation = None
    if pc.curve == "joints":
        pts = np.asarray(pc.points, dtype=float)
        where = config.source or "config"
        name = "path.points_file" if pc.points_file else "path.points"
        if pc.points_file:
            check_header(pc.points_header, robot.joint_names, where, Path(pc.points_file).name)
        if pts.shape[1] != robot.n_joints:
            raise ConfigError(
                f"{where}: {name}: {pts.shape[1]} column(s) per knot, but "
                f"{robot.n_joints} joints are planned ({', '.join(robot.joint_names)}); give one "
                f"value per planned joint [{'rad' if config.unit_system == 'si' else 'deg'} or m]",
                pts.shape[1], field=name)
        if len(pts) < 2:
            raise ConfigError(f"{where}: {name}: a joint path needs at least 2 knots, got "
                              f"{len(pts)}", len(pts), field=name)
        joint_knots = to_si(pts, "position", robot.joint_units, config.system)
        knots = robot.forward_kinematics(joint_knots)
        curve = None
    else:
        curve = make_curve(pc.curve, pc.points, order=pc.order)
        # Explicit knots are the points themselves; a curve is sampled into `samples` knots.
        if pc.curve == "knots":
            knots, params = curve.knots(), None
        else:
            if knot_params is not None:
                params = np.asarray(knot_params, dtype=float)
            else:
                count = pc.samples if pc.max_deviation is None else INITIAL_KNOTS
                params = curve.knot_parameters(count)
            knots = curve(params)
        if robot.n_joints < 3 and pc.orientation not in (None, "free"):
            raise ConfigError(f"{config.source or 'config'}: path.orientation: a tip orientation "
                              f"needs 3 or more planned joints; {', '.join(robot.joint_names)} "
                              "can only place the tip", pc.orientation, field="path.orientation")
        orientation = orientation_knots(config, curve, params, len(knots))
        joint_knots = robot.inverse_kinematics(knots, elbow=rc.elbow, orientation=orientation,
                                               position_limits=limits.position)
        if rc.elbow == "auto" and (robot.elbow_used or "positive") != "positive":
            notes.append(f"robot.elbow = \"auto\": the positive branch does not fit the position "
                         f"limits; planning on the {robot.elbow_used} branch")
    if config.obstacles:
        notes += _attach_obstacles(config, robot, joint_knots, knots, limits)
    elif config.limits.clearance is not None:
        notes.append("limits.clearance is set but there are no [[obstacles]]: nothing to clear")
    lower = interval_lower_bounds(joint_knots, limits, floor=INTERVAL_FLOOR,
                                  boundary=pc.boundary)
    problem = Problem(config.title, robot, curve, np.asarray(knots, dtype=float), joint_knots,
                      limits, lower, config.evaluation.samples_per_span,
                      config.evaluation.recheck_samples_per_span, config,
                      orientation_knots=orientation, notes=notes, boundary=pc.boundary,
                      knot_params=None if curve is None or curve.fixed_knots else params)
    # The path deviation's nearest-point finder, now rather than after an interrupt (on a long
    # path its KD tree loads scipy.spatial: 0.3 s that an interrupted run's result must not wait).
    problem.nearest()
    return problem


def _recheck(problem: Problem, h: np.ndarray) -> tuple[np.ndarray, Evaluation]:
    """Re-check ``h`` independently; stretch it by a hair if the finer check needs it."""
    checker = problem.recheck_evaluator()
    ev = checker.evaluate(h)
    if ev.feasible or ev.violation > 0.02:
        return h, ev
    scaled = scale_to_feasible(h, checker.violation, max_scale=1.01, rel_tol=1e-9,
                               estimate=stretch_estimate(ev))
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
         goal: float | None = None, starts: int | None = None,
         seed: int | None = None, time_limit: float | None = None,
         feasibility_time_limit: float | None = None) -> PlanResult:
    """Minimise the total time ``T = sum(h)`` subject to every constraint.

    Args:
        problem: the problem.
        method: ``auto`` (SLSQP on short paths, IPOPT on long ones), ``hooke-jeeves`` (the
            thesis's modified pattern search with goal programming), ``slsqp`` (gradient-based,
            from the initial guess scaled to the feasible boundary), ``ipopt`` (the sparse
            programme with exact derivatives) or ``hooke-jeeves+slsqp`` (pattern search, then
            SLSQP from its result). Default: the config's (``auto``). The result records the
            method that ran and the request (``optimizer.method``, ``optimizer.requested``).
        initial: initial intervals [s]; default: the config's.
        step: Hooke-Jeeves initial step [s]; default: a tenth of each initial interval.
        tolerance: Hooke-Jeeves final step [s].
        acceleration: Hooke-Jeeves pattern acceleration factor (>= 1).
        escape: use the escape algorithm.
        max_evaluations: evaluation budget.
        goal: the goal on T [s] (Hooke-Jeeves' goal programming, §4.2.2): the pattern search
            stops improving once T <= goal; default: the config's (none).
        starts: multi-start count (default: the config's, 1): the initial intervals and
            ``starts - 1`` variations of them, each interval multiplied by a factor drawn
            log-uniformly in [1/3, 3] (``seed``); run in parallel worker processes from the
            command line (:data:`PARALLEL_STARTS`), in turn otherwise and inside a daemonic
            process such as a Dask worker; the best re-checked result is kept and every
            start's T reported (``optimizer.starts``).
        seed: the extra starts' random seed (default: the config's, 0).
        time_limit: the optimisation's wall-time budget [s] (default: the config's, none):
            the knot-selection rounds, the starts and each optimiser run end by it, with the
            best feasible point found and ``optimizer.status = "budget"``.
        feasibility_time_limit: how long the optimisers may search for a first feasible
            point [s] (default: the config's, 60 s): none by then is an infeasible result
            with its violated limits (``optimizer.status = "budget"``).

    Returns:
        The result, re-checked independently.
    """
    given = {name: value for name, value in locals().items() if name != "problem"}
    settings = resolve_settings(problem, given)
    config = problem.config
    from .interrupt import time_limit

    # optimizer.time_limit bounds the knot-selection rounds and the starts together (each
    # optimiser run ends at the earlier of its own limit and this one).
    with time_limit(settings.time_limit, enforce=False):
        if config is not None and config.path.max_deviation is not None:
            # Each round plans from the config's initial intervals (a cold start on its knots).
            return plan_within_deviation(problem,
                                         replace(settings, initial=config.optimizer.initial),
                                         plan_on_knots, build_problem)
        return plan_on_knots(problem, settings)


def resolve_settings(problem: Problem, given: Mapping[str, Any]) -> Settings:
    """The plan's options: those given (not None), else the config's, else the defaults.

    Args:
        problem: the problem (its config's ``[optimizer]`` table, if any).
        given: the :class:`~robopath.optimize.settings.Settings` fields given, None for "not
            given" (an explicit 0 is a value: it is used, or refused).

    Returns:
        The settings (``max_evaluations`` may still be None: :func:`plan_on_knots` scales it
        with each problem's intervals).

    Raises:
        OptimizerError: a given value the config would refuse (``optimizer.<name>: ...``).
    """
    unknown = set(given) - set(OPTION_NAMES)
    if unknown:
        raise TypeError(f"not plan options: {', '.join(sorted(unknown))}")
    for name, value in given.items():
        check_option(name, value)
    base = problem.config.optimizer if problem.config is not None else Settings()
    return replace(base, **{name: value for name, value in given.items() if value is not None})


def plan_on_knots(problem: Problem, settings: Settings) -> PlanResult:
    """:func:`plan` on the problem's own knots (no knot selection), with resolved settings.

    Args:
        problem: the problem.
        settings: the options (:func:`resolve_settings`); ``max_evaluations`` None: 20000 x
            max(1, intervals / 8).

    Returns:
        The result, re-checked independently.
    """
    for option in OPTION_NAMES:
        check_option(option, getattr(settings, option))
    method = settings.method
    h0 = problem.intervals(settings.initial)
    _refuse_degenerate(problem)
    prove_feasible_knots(problem)     # what the knots alone rule out: before any evaluation
    if settings.starts > 1:
        return _multi_start(problem, settings, h0)
    if settings.max_evaluations is None:     # scaled with n; 20000 for the thesis
        budget = int(20000 * max(1.0, problem.n_intervals / 8))
        settings = replace(settings, max_evaluations=budget)
    ev = problem.evaluator()
    t0 = time.perf_counter()
    from .interrupt import time_limit

    search = settings.feasibility_time_limit
    with time_limit(search, enforce=False, until_feasible=True,
                    label=f"optimizer.feasibility_time_limit = {search:g} s"):
        out = get_method(method)(ev, h0, problem.lower_bounds, settings)
    info = OptimizerInfo(method=out.extra.get("ran", method), initial=h0.tolist(),
                         cycles=out.cycles, evaluations=out.evaluations, escapes=out.escapes,
                         iterations=out.iterations, start_feasible=out.start_feasible,
                         hooke_jeeves_total=out.hooke_jeeves_total, message=out.message,
                         requested=method, status=out.status, runs=out.runs or None)
    info.seconds = time.perf_counter() - t0
    if not out.feasible:
        final = problem.recheck_evaluator().evaluate(out.h)
        return PlanResult.from_evaluation(problem, final, optimizer=info)
    _, final = _recheck(problem, np.asarray(out.h, dtype=float))
    if not final.feasible and _only_certified_failed(final):
        # The certified clearance found a dip the optimiser's sampling missed: optimise again
        # from the same start with a four times finer sampling (once), and keep the better.
        finer = problem.evaluator(samples_per_span=4 * problem.samples_per_span)
        again = get_method(method)(finer, h0, problem.lower_bounds, settings)
        info.evaluations = (info.evaluations or 0) + (again.evaluations or 0)
        info.message += "; re-optimised on a 4x finer sampling (the certified clearance " \
                        "found a dip between the samples)"
        info.seconds = time.perf_counter() - t0
        if again.feasible:
            _, final2 = _recheck(problem, np.asarray(again.h, dtype=float))
            if final2.feasible:
                final = final2
                info.status = again.status      # the answer is the finer run's
    result = PlanResult.from_evaluation(problem, final, optimizer=info)
    _note_floor(result, problem)
    return result


def _note_floor(result: PlanResult, problem: Problem) -> None:
    """Say where intervals sit at the 1 ms floor on an interval (eq. 4.17's lower bounds never
    go below it): the limits would allow a faster motion than robopath plans."""
    h = np.asarray(result.intervals, dtype=float)
    at = int(np.sum(h <= INTERVAL_FLOOR * (1 + 1e-9)))
    if at and result.feasible:
        result.notes.append(
            f"{at} of {len(h)} knot intervals are at robopath's 1 ms floor on an interval "
            f"({INTERVAL_FLOOR:g} s): the limits would allow a faster motion than planned")


#: Run a multi-start's starts in parallel worker processes. The command line turns it on; from
#: Python it is off by default, since spawned workers re-import the caller's main module, which
#: then needs the ``if __name__ == "__main__":`` guard.
PARALLEL_STARTS = False


def start_points(h0: np.ndarray, starts: int, seed: int, lower: np.ndarray) -> list[np.ndarray]:
    """The multi-start points: ``h0``, then variations of it (each interval times a factor
    log-uniform in [1/3, 3]), never below the eq. 4.17 lower bounds."""
    rng = np.random.default_rng(seed)
    out = [np.asarray(h0, dtype=float)]
    for _ in range(starts - 1):
        out.append(np.maximum(h0 * np.exp(rng.uniform(-np.log(3), np.log(3), len(h0))),
                              lower))
    return out


def _one_start(problem: Problem, settings: Settings) -> tuple:
    """One start of a multi-start: its intervals, T (None: infeasible), evaluations, method,
    status and message."""
    res = plan_on_knots(problem, settings)
    opt = res.optimizer
    return (res.intervals.tolist(), res.total_time if res.feasible else None,
            opt.evaluations or 0 if opt else 0, opt.method if opt else settings.method,
            opt.status if opt else "failed", opt.message if opt else "")


def _plan_one_start(config: Config, settings: Settings) -> tuple:
    """A worker: one start of a multi-start (rebuilds the problem from its config)."""
    return _one_start(build_problem(config), settings)


def _multi_start(problem: Problem, settings: Settings, h0: np.ndarray) -> PlanResult:
    """Run every start, keep the best feasible result (re-checked); report every start's T."""
    import multiprocessing

    from .executor import open_executor, run_all

    t0 = time.perf_counter()
    method, starts, seed = settings.method, settings.starts, settings.seed
    points = start_points(h0, starts, seed, problem.lower_bounds)
    from .interrupt import remaining_time

    # Worker processes get what is left of the plan's time limit.
    left = remaining_time()
    if left is None:
        left = settings.time_limit     # plan_on_knots called directly: the settings' own
    each = [replace(settings, initial=p.tolist(), starts=1,
                    time_limit=None if left is None else max(left, 1e-6)) for p in points]
    parallel = PARALLEL_STARTS and problem.config is not None and \
        not multiprocessing.current_process().daemon
    if parallel:
        payloads = [(problem.config, one) for one in each]
        jobs = min(starts, os.cpu_count() or 1)
        found: list[tuple | None] = [None] * starts
        with open_executor("local", jobs) as executor:
            for i, out in run_all(_plan_one_start, payloads, executor):
                found[i] = out
    else:
        found = [_one_start(problem, one) for one in each]
    totals = [f[1] for f in found]
    feasible = [i for i, T in enumerate(totals) if T is not None]
    best = min(feasible, key=lambda i: totals[i]) if feasible else 0
    h = np.asarray(found[best][0], dtype=float)
    final = problem.recheck_evaluator().evaluate(h)
    others = [run_entry(f[3], f[4], f[1], f[5], start=i + 1)
              for i, f in enumerate(found) if i != best]
    info = OptimizerInfo(method=found[best][3], initial=h0.tolist(), requested=method,
                         evaluations=int(sum(f[2] for f in found)),
                         message=f"{starts} starts (seed {seed}); best from start {best + 1}"
                                 + ("" if feasible else "; none feasible")
                                 + f": {found[best][5]}",
                         starts=totals, status=found[best][4], runs=others)
    info.seconds = time.perf_counter() - t0
    result = PlanResult.from_evaluation(problem, final, optimizer=info)
    _note_floor(result, problem)
    return result


def interrupted_result(problem: Problem, h: np.ndarray, method: str | None = None
                       ) -> PlanResult:
    """The result of an interrupted plan: the best feasible intervals its optimiser reported
    (:func:`robopath.interrupt.report_best`), independently re-checked, marked
    ``interrupted``.

    Args:
        problem: the problem the intervals belong to (with ``path.max_deviation``: the knot
            selection's current round; its deviation bound is not yet met).
        h: the intervals [s].
        method: the optimiser that reported them (default: what ``auto`` runs, or the
            config's method).
    """
    oc = problem.config.optimizer if problem.config is not None else None
    requested = (oc or Settings()).method
    if method is None:
        from .optimize.auto import choose

        method = choose(problem.n_intervals,
                        problem.robot.dynamics2r is not None) \
            if requested == "auto" else requested
    try:
        initial = problem.intervals(oc.initial).tolist() if oc else np.asarray(h).tolist()
    except ConfigError:        # a per-interval initial of another knot count
        initial = np.asarray(h).tolist()
    # Stretched by a hair if the finer re-check needs it; quickly (the process is being
    # stopped): three fixed stretches, not a bisection.
    h = np.asarray(h, dtype=float)
    checker = problem.recheck_evaluator()
    final = checker.evaluate(h)
    for stretch in (1e-5, 1e-4, 1e-3):
        if final.feasible or final.violation > 0.02:
            break
        again = checker.evaluate(h * (1 + stretch))
        if again.feasible:
            h, final = h * (1 + stretch), again
    info = OptimizerInfo(method=method, initial=initial, requested=requested,
                         message="interrupted: the best feasible point reported so far",
                         status="interrupted")
    result = PlanResult.from_evaluation(problem, final, optimizer=info)
    result.interrupted = True
    if problem.config is not None and problem.config.path.max_deviation is not None:
        result.notes.append(
            f"interrupted while choosing the knots: path.max_deviation = "
            f"{problem.config.path.max_deviation:g} m is not yet met by these "
            f"{len(problem.joint_knots)} knots")
    return result


def _only_certified_failed(ev: Evaluation) -> bool:
    """Whether the only violated constraint of a re-check is the certified clearance."""
    bad = [v.name for v in ev.values.values() if np.any(v.margin < 0)]
    return bad == ["clearance"]


def problem_from_file(path: str | Path) -> Problem:
    """Load a config file and build its problem."""
    from .config import load_config

    return build_problem(load_config(path))
