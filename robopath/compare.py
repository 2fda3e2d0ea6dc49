"""robopath beside TOPP-RA on the same path: ``robopath compare`` and :func:`compare`.

TOPP-RA (Pham & Pham 2018; the ``toppra`` package, the optional ``compare`` extra) finds the
time-optimal parametrisation of a *fixed geometric path* under velocity, acceleration and
torque limits. It has no jerk, tip-acceleration, tip-speed or clearance limit, so its T is a
lower bound on ours only where those do not bind, and its acceleration jumps at every grid
point: its jerk is unbounded in principle and, sampled at 1 kHz, far above a jerk limit.

The path given to TOPP-RA is its native input, a dense joint-space path:

- a Cartesian curve (``bezier``, ``bspline``, ``parabolic``): the designed curve's inverse
  kinematics at :data:`GRIDPOINTS` + 1 uniform samples of its parameter (the config's elbow,
  the same branch as the planned knots, and the config's tip orientation), interpolated by
  ``toppra.SplineInterpolator`` and solved on those grid points;
- explicit knots (``knots``) and joint paths (``joints``): the joint knots interpolated by
  ``SplineInterpolator`` over their index (the knots are the whole design: a ``knots`` path's
  polyline has corners where a time-optimal parametrisation must stop), solved on
  :data:`GRIDPOINTS` + 1 uniform grid points of the index.

Ours is :func:`robopath.planner.plan` with the config's method (or ``method``), every limit of
the config. Both start and end at rest. TOPP-RA's jerk is measured on its own trajectory sampled
at :data:`JERK_RATE` (the difference of consecutive accelerations over the sample step); ours
is exact, the spline's constant jerk per span.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .constraints import families, family
from .exceptions import InputError, KinematicsError, RobopathError
from .units import to_user, unit

if TYPE_CHECKING:  # pragma: no cover
    from .config import Config
    from .planner import Problem
    from .results import PlanResult

__all__ = ["Comparison", "compare", "require_toppra", "GRIDPOINTS", "JERK_RATE", "TOPPRA_VERSION",
           "INSTALL_HINT", "TOPPRA_CONSTRAINTS", "not_in_toppra"]

#: Grid intervals of the TOPP-RA problem (1001 grid points, the dense IK's samples).
GRIDPOINTS = 1000
#: Sample rate at which TOPP-RA's trajectory is differenced for its jerk [Hz].
JERK_RATE = 1000.0
#: The TOPP-RA release the ``compare`` extra pins.
TOPPRA_VERSION = "0.6.10"
#: How to install the extra (the message of a missing ``toppra``).
INSTALL_HINT = (f".venv/bin/pip install 'robopath[compare]' (or: pip install "
                f"toppra=={TOPPRA_VERSION})")
#: The TOPP-RA constraints robopath builds, by the name a family declares as its ``toppra``
#: equivalent (:attr:`robopath.constraints.family.Family.toppra`); ``"path"``: held by the path
#: itself (the joint positions).
TOPPRA_CONSTRAINTS = ("velocity", "acceleration", "torque")


def in_toppra() -> list[str]:
    """The families whose limits are given to TOPP-RA, in table order."""
    return [f.name for f in families() if f.toppra in TOPPRA_CONSTRAINTS]


def not_in_toppra(limits: Any, robot: Any) -> list[str]:
    """The families limited in ``limits`` that TOPP-RA has no counterpart for."""
    return [f.name for f in families() if f.toppra is None and f.limited(limits)
            and (not f.sampled or f.active(robot, limits))]


def require_toppra() -> Any:
    """The ``toppra`` module (its ``algorithm`` and ``constraint`` submodules imported).

    Raises:
        InputError: toppra is not installed; the message gives the install command.
    """
    try:
        import toppra
        import toppra.algorithm
        import toppra.constraint
    except ImportError as err:
        raise InputError(f"robopath compare needs TOPP-RA, the 'compare' extra, which is not "
                         f"installed ({err}); install it with {INSTALL_HINT}", "toppra") from None
    return toppra


def _toppra_version() -> str | None:
    try:
        from importlib.metadata import version

        return version("toppra")
    except Exception:  # noqa: BLE001 - a source checkout without metadata
        return None


@dataclass
class Comparison:
    """robopath's trajectory and TOPP-RA's on the same path (SI inside).

    Attributes:
        title: the problem's name.
        config: the config file (None when built from a Config without a file, or a Problem).
        joint_names: the planned joints.
        joint_units: ``"deg"`` or ``"m"`` per joint (the user units of reports).
        ours: our planned result (every limit of the config).
        ours_seconds: wall time of our plan, re-check included [s].
        toppra_total_time: TOPP-RA's T [s].
        toppra_seconds: wall time of TOPP-RA (path, constraints, solve, trajectory) [s].
        ik_seconds: wall time of the dense inverse kinematics (0 for a knot or joint path) [s].
        toppra_path: how the path was given to TOPP-RA (one sentence).
        gridpoints: TOPP-RA's grid points.
        t: TOPP-RA's trajectory sampled at ``JERK_RATE``: times (k,) [s].
        q: positions (k, J) [rad, m].
        v: velocities (k, J) [rad/s, m/s].
        a: accelerations (k, J) [rad/s^2, m/s^2].
        toppra_jerk_max: TOPP-RA's largest jerk per joint (1 kHz differences) [rad/s^3, m/s^3].
        toppra_jerk_min: its most negative jerk per joint [rad/s^3, m/s^3].
        jerk_step: the sample step of those differences [s].
        ours_jerk_max: our largest jerk per joint (exact) [rad/s^3, m/s^3].
        ours_jerk_min: our most negative jerk per joint [rad/s^3, m/s^3].
        limits: the velocity, acceleration, jerk and torque limits, ``{name: (lower, upper)}``
            arrays per joint [SI], +-inf where unconstrained.
        not_in_toppra: our limits the config sets that TOPP-RA has no counterpart for (jerk and
            tip acceleration are always named).
        toppra_version: the installed toppra's version.
        knot_mismatch: the largest difference between the dense IK at the knots' curve
            parameters and the planned joint knots [rad, m] (0: the same path; None where the
            knots' parameters are not known).
        notes: remarks (a mismatch, a limit TOPP-RA could not use).
    """

    title: str
    config: str | None
    joint_names: list[str]
    joint_units: list[str]
    ours: "PlanResult"
    ours_seconds: float
    toppra_total_time: float
    toppra_seconds: float
    ik_seconds: float
    toppra_path: str
    gridpoints: int
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    toppra_jerk_max: np.ndarray
    toppra_jerk_min: np.ndarray
    jerk_step: float
    ours_jerk_max: np.ndarray
    ours_jerk_min: np.ndarray
    limits: dict[str, tuple[np.ndarray, np.ndarray]]
    not_in_toppra: list[str]
    toppra_version: str | None = None
    knot_mismatch: float | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def ours_total_time(self) -> float:
        """Our T [s]."""
        return self.ours.total_time

    @property
    def ratio(self) -> float:
        """T(robopath) / T(TOPP-RA) [-]."""
        return self.ours_total_time / self.toppra_total_time

    @property
    def method(self) -> str:
        """The optimiser that ran for ours."""
        return self.ours.optimizer.method if self.ours.optimizer is not None else "check"

    @staticmethod
    def _peak(jmax: np.ndarray, jmin: np.ndarray) -> np.ndarray:
        return np.maximum(np.abs(jmax), np.abs(jmin))

    def jerk_factor(self, jmax: np.ndarray, jmin: np.ndarray) -> np.ndarray:
        """How many times the jerk limit a jerk range reaches, per joint (NaN: no limit).

        Returns:
            ``max(jmax / upper, jmin / lower)`` per joint [-]: 1 on the limit, > 1 beyond it.
        """
        lo, up = self.limits["jerk"]
        with np.errstate(divide="ignore", invalid="ignore"):
            f_up = np.where(np.isfinite(up) & (up > 0), jmax / up, np.nan)
            f_lo = np.where(np.isfinite(lo) & (lo < 0), jmin / lo, np.nan)
        out = np.fmax(f_up, f_lo)
        return out

    def ours_within_jerk_limit(self, rel_tol: float = 1e-6) -> bool:
        """Whether our exact jerk keeps every jerk limit (to ``rel_tol`` of it)."""
        f = self.jerk_factor(self.ours_jerk_max, self.ours_jerk_min)
        return bool(np.all(~np.isfinite(f) | (f <= 1 + rel_tol)))

    def to_dict(self) -> dict[str, Any]:
        """The comparison as JSON data, joint quantities in the config's unit system (deg or m
        based; rad under ``unit_system = "si"``, recorded as ``unit_system``).

        Keys: ``title``, ``config``, ``joint_names``, ``joint_units``, ``robopath`` and
        ``toppra`` (each ``total_time`` [s], ``seconds`` [s], ``jerk`` {``max``, ``min``,
        ``peak``, ``factor``} per joint), ``ratio`` (ours / TOPP-RA), ``jerk_limit``
        {``lower``, ``upper``}, ``limits_in_toppra``, ``limits_not_in_toppra``, ``notes`` and
        ``units``.
        """
        u = self.joint_units
        system = self.ours.system

        def user(x: np.ndarray, q: str, digits: int = 17) -> list[float | None]:
            return [float(f"{v:.{digits}g}") if math.isfinite(v) else None
                    for v in to_user(x, q, u, system)]

        def jerk(jmax: np.ndarray, jmin: np.ndarray) -> dict[str, Any]:
            return {"max": user(jmax, "jerk"), "min": user(jmin, "jerk"),
                    "peak": user(self._peak(jmax, jmin), "jerk"),
                    "factor": [float(f) if math.isfinite(f) else None
                               for f in self.jerk_factor(jmax, jmin)]}

        lo, up = self.limits["jerk"]
        ours = self.ours
        return {
            "schema": 1,
            "title": self.title,
            "config": self.config,
            "joint_names": list(self.joint_names),
            "joint_units": list(u),
            "unit_system": self.ours.unit_system,
            "robopath": {"total_time": self.ours_total_time, "seconds": self.ours_seconds,
                         "method": self.method, "feasible": bool(ours.feasible),
                         "knots": int(len(ours.joint_knots)) - (
                             2 if ours.path.get("boundary") == "rest" else 0),
                         "boundary": ours.path.get("boundary", "clamped"),
                         "jerk": jerk(self.ours_jerk_max, self.ours_jerk_min),
                         "jerk_within_limit": self.ours_within_jerk_limit()},
            "toppra": {"total_time": self.toppra_total_time, "seconds": self.toppra_seconds,
                       "ik_seconds": self.ik_seconds, "gridpoints": self.gridpoints,
                       "path": self.toppra_path, "version": self.toppra_version,
                       "jerk_sample_rate": JERK_RATE, "jerk_sample_step": self.jerk_step,
                       "jerk": jerk(self.toppra_jerk_max, self.toppra_jerk_min),
                       "peak_velocity": user(np.abs(self.v).max(axis=0), "velocity"),
                       "peak_acceleration": user(np.abs(self.a).max(axis=0), "acceleration"),
                       "knot_mismatch": self.knot_mismatch},
            "ratio": self.ratio,
            # 12 digits: the limits come back from radians without binary noise (60, not
            # 59.99999999999999), as in the result JSON.
            "jerk_limit": {"lower": user(lo, "jerk", 12), "upper": user(up, "jerk", 12)},
            "limits_in_toppra": [k for k in in_toppra()
                                 if np.any(np.isfinite(np.concatenate(self.limits[k])))],
            "limits_not_in_toppra": list(self.not_in_toppra),
            "notes": list(self.notes),
            "units": {"time": "s", "jerk": [unit("jerk", x, system) for x in u],
                      "velocity": [unit("velocity", x, system) for x in u],
                      "acceleration": [unit("acceleration", x, system) for x in u]},
        }

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON text (a non-finite number is null)."""
        return json.dumps(self.to_dict(), indent=2, allow_nan=False) + "\n"

    def summary(self) -> str:
        """The console report: both T, the ratio, the jerks against the limit, the caveats."""
        d = self.to_dict()
        r, tp = d["robopath"], d["toppra"]
        state = "feasible" if r["feasible"] else "NOT feasible"
        lines = [
            f"{self.title}: robopath T = {r['total_time']:.6f} s, TOPP-RA T = "
            f"{tp['total_time']:.6f} s, ratio {d['ratio']:.6f} "
            f"(robopath {100 * (d['ratio'] - 1):+.3f} %)",
            f"robopath: {r['method']}, {r['knots']} knots"
            f"{' (+2 virtual: at rest)' if r['boundary'] == 'rest' else ''}, {state}, every "
            f"limit of the config, {r['seconds']:.3f} s",
            f"TOPP-RA {tp['version'] or '?'}: {tp['gridpoints']} grid points, limits "
            f"{', '.join(d['limits_in_toppra']) or 'none'}, {tp['seconds']:.3f} s "
            f"(+ {tp['ik_seconds']:.3f} s dense IK)",
            "TOPP-RA has no jerk or tip-acceleration limit" + (
                f": the config's {_and([x.replace('_', '-') for x in self.not_in_toppra])} "
                f"limit{'s' if len(self.not_in_toppra) > 1 else ''} bind"
                f"{'' if len(self.not_in_toppra) > 1 else 's'} robopath only"
                if self.not_in_toppra else ""),
            f"jerk (TOPP-RA: its trajectory sampled at {JERK_RATE:g} Hz; robopath: exact)",
        ]
        head = ["joint", "unit", "limit", "robopath", "x limit", "TOPP-RA", "x limit"]
        rows = []
        lo, up = d["jerk_limit"]["lower"], d["jerk_limit"]["upper"]
        for j, name in enumerate(self.joint_names):
            if lo[j] is None and up[j] is None:
                lim = "-"
            elif lo[j] is not None and up[j] is not None and abs(lo[j] + up[j]) < 1e-9 * abs(up[j]):
                lim = f"{up[j]:.6g}"
            else:
                lim = f"{_g(lo[j])}..{_g(up[j])}"
            rf, tf = r["jerk"]["factor"][j], tp["jerk"]["factor"][j]
            rows.append([name, d["units"]["jerk"][j], lim, f"{r['jerk']['peak'][j]:.6g}",
                         "-" if rf is None else f"{rf:.4f}", f"{tp['jerk']['peak'][j]:.6g}",
                         "-" if tf is None else f"{tf:.1f}"])
        widths = [max(len(x) for x in col) for col in zip(head, *rows)]
        lines.append("  " + "  ".join(h.ljust(w) if i < 2 else h.rjust(w)
                                      for i, (h, w) in enumerate(zip(head, widths))))
        for row in rows:
            lines.append("  " + "  ".join(c.ljust(w) if i < 2 else c.rjust(w)
                                          for i, (c, w) in enumerate(zip(row, widths))))
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)


def _and(words: list[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


def _g(x: float | None) -> str:
    return "-inf" if x is None else f"{x:.6g}"


def _problem(config_or_problem: Any) -> tuple["Problem", str | None]:
    from .config import Config, load_config
    from .planner import Problem, build_problem

    if isinstance(config_or_problem, Problem):
        cfg = config_or_problem.config
        src = None if cfg is None or cfg.source is None else str(cfg.source)
        return config_or_problem, src
    if isinstance(config_or_problem, (str, Path)):
        config_or_problem = load_config(config_or_problem)
    if isinstance(config_or_problem, Config):
        src = None if config_or_problem.source is None else str(config_or_problem.source)
        return build_problem(config_or_problem), src
    raise TypeError(f"compare() takes a Config, a Problem or a config file, got "
                    f"{type(config_or_problem).__name__}")


def _dense_path(problem: "Problem", grid: int) -> tuple[np.ndarray, np.ndarray, str, float,
                                                       float | None]:
    """TOPP-RA's path: the parameters and joint values ``SplineInterpolator`` goes through.

    Returns:
        ``(ss, qs, description, ik_seconds, knot_mismatch)``: the interpolation's parameters
        and joint values (for knot and joint paths the knots over their index), a sentence
        saying which, the dense IK's wall time [s] and the mismatch at the knots [rad, m].
    """
    robot, curve, cfg = problem.robot, problem.curve, problem.config
    if curve is None or curve.kind == "knots":
        qs = np.asarray(problem.joint_knots, dtype=float)
        what = "joint" if curve is None else "explicit"
        return (np.arange(len(qs), dtype=float), qs,
                f"the {len(qs)} {what} knots' joint values interpolated over their index "
                "(toppra.SplineInterpolator)", 0.0, 0.0)
    s0, s1 = curve.path_interval
    ss = np.linspace(s0, s1, grid + 1)
    elbow = cfg.robot.elbow if cfg is not None else "positive"
    if elbow == "auto":  # the branch the planned knots took
        elbow = robot.elbow_used or "auto"
    orientation = None
    if problem.orientation_knots is not None:
        if cfg is not None:
            from .knots import orientation_knots

            orientation = orientation_knots(cfg, curve, ss, len(ss))
        else:
            params = problem.knot_params if problem.knot_params is not None else \
                np.linspace(s0, s1, len(problem.orientation_knots))
            orientation = np.interp(ss, params, problem.orientation_knots)
    t0 = time.perf_counter()
    used = robot.elbow_used
    try:
        qs = robot.inverse_kinematics(curve(ss), elbow=elbow,
                                      previous=np.asarray(problem.joint_knots[0], dtype=float),
                                      orientation=orientation,
                                      position_limits=problem.limits.position)
    except KinematicsError as err:  # between the knots the curve left the arm's reach...
        where = cfg.source if cfg is not None and cfg.source is not None else "the problem"
        raise type(err)(f"{where}: TOPP-RA's path, the designed curve's inverse kinematics at "
                        f"{grid + 1} samples (a 'knot' here is one of those samples): "
                        f"{err.message}", err.value) from None
    finally:
        if used is not None:
            robot.elbow_used = used  # the planned knots' branch stays the robot's record
    ik_seconds = time.perf_counter() - t0
    mismatch = None
    if problem.knot_params is not None:
        # The dense IK interpolated at the knots' parameters against the planned knots.
        from scipy.interpolate import CubicSpline

        dense = CubicSpline(ss, qs, axis=0)(problem.knot_params)
        mismatch = float(np.max(np.abs(dense - problem.joint_knots)))
    return (ss, qs, f"the designed {curve.kind} curve's inverse kinematics at {grid + 1} uniform "
            "samples of its parameter (toppra.SplineInterpolator)", ik_seconds, mismatch)


def _pairs(limits: Any, name: str, n: int) -> tuple[np.ndarray, np.ndarray]:
    lo, up = limits.bounds_arrays(name, n)
    return np.asarray(lo, dtype=float), np.asarray(up, dtype=float)


def compare(config_or_problem: "Config | Problem | str | Path", method: str | None = None, *,
            gridpoints: int = GRIDPOINTS) -> Comparison:
    """Plan a config's path with robopath and with TOPP-RA, side by side.

    Args:
        config_or_problem: a :class:`~robopath.config.Config`, a config file, or a built
            :class:`~robopath.planner.Problem`.
        method: our optimiser (default: the config's ``optimizer.method``).
        gridpoints: TOPP-RA's grid intervals (``gridpoints + 1`` grid points; the dense IK's
            samples of a Cartesian curve).

    Returns:
        The comparison: both T, the ratio, both jerks, TOPP-RA's trajectory at 1 kHz.

    Raises:
        InputError: toppra is not installed (the message gives the install command), a bad
            config, or no velocity, acceleration or torque limit for TOPP-RA to use.
        RobopathError: TOPP-RA found no parametrisation (a torque limit that gravity alone
            breaks on the path, for example).
    """
    toppra = require_toppra()
    from .planner import plan

    if isinstance(gridpoints, bool) or not isinstance(gridpoints, int) or gridpoints < 2:
        raise InputError(f"gridpoints: must be an integer >= 2, got {gridpoints!r}", gridpoints)
    problem, source = _problem(config_or_problem)
    robot, limits = problem.robot, problem.limits
    n = robot.n_joints
    lims = {k: _pairs(limits, k, n) for k in ["jerk", *in_toppra()]}
    usable = [k for k in in_toppra() if np.any(np.isfinite(np.concatenate(lims[k])))]
    kinds = {family(k).toppra: k for k in usable}        # TOPP-RA's constraint -> family
    where = source or "the problem"
    if not usable:
        raise InputError(f"{where}: limits: TOPP-RA needs a velocity, acceleration or torque "
                         "limit to bound the time; the config gives none", None)

    t0 = time.perf_counter()
    ours = plan(problem, method=method)
    ours_seconds = time.perf_counter() - t0

    ss, qs, what, ik_seconds, mismatch = _dense_path(problem, gridpoints)
    notes: list[str] = []
    if mismatch is not None and mismatch > 1e-6:
        notes.append(f"the dense IK differs from the planned knots by up to {mismatch:.3g} "
                     "(rad or m): the two paths are not quite the same")

    toppra.setup_logging("WARNING")
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    t0 = time.perf_counter()
    path = toppra.SplineInterpolator(ss, qs)
    grid = np.linspace(ss[0], ss[-1], gridpoints + 1)
    cons = []
    if "velocity" in kinds:
        cons.append(constraint.JointVelocityConstraint(np.column_stack(lims[kinds["velocity"]])))
    if "acceleration" in kinds:
        cons.append(constraint.JointAccelerationConstraint(
            np.column_stack(lims[kinds["acceleration"]])))
    if "torque" in kinds:
        lo, up = lims[kinds["torque"]]
        big = 1e12  # an unlimited joint's torque: far beyond any arm's
        tau = np.column_stack([np.where(np.isfinite(lo), lo, -big),
                               np.where(np.isfinite(up), up, big)])
        cons.append(constraint.JointTorqueConstraint(
            lambda q, qd, qdd: robot.torques(q, qd, qdd), tau, np.zeros(n)))
    try:
        inst = algo.TOPPRA(cons, path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
        traj = inst.compute_trajectory(0, 0)
    except (ValueError, ArithmeticError, RuntimeError, np.linalg.LinAlgError) as err:
        raise RobopathError(f"{where}: TOPP-RA failed on this path: {err}", None) from None
    if traj is None:
        raise RobopathError(f"{where}: TOPP-RA found no time parametrisation of the path within "
                            f"the {', '.join(usable)} limits (a limit broken at rest?)", None)
    duration = float(traj.duration)
    # 1 kHz (at most 1e7 steps: beyond 10000 s the step grows; jerk_step says so).
    steps = min(max(2, int(round(duration * JERK_RATE))), 10_000_000)
    tt = np.linspace(0.0, duration, steps + 1)
    q = np.asarray(traj(tt), dtype=float).reshape(len(tt), n)
    v = np.asarray(traj(tt, 1), dtype=float).reshape(len(tt), n)
    a = np.asarray(traj(tt, 2), dtype=float).reshape(len(tt), n)
    toppra_seconds = time.perf_counter() - t0
    step = float(tt[1] - tt[0])
    jerk = np.diff(a, axis=0) / step

    sp = ours.spline
    not_in = not_in_toppra(limits, robot)
    return Comparison(
        title=problem.title, config=source, joint_names=list(robot.joint_names),
        joint_units=list(robot.joint_units), ours=ours, ours_seconds=ours_seconds,
        toppra_total_time=duration, toppra_seconds=toppra_seconds, ik_seconds=ik_seconds,
        toppra_path=what, gridpoints=gridpoints + 1, t=tt, q=q, v=v, a=a,
        toppra_jerk_max=jerk.max(axis=0), toppra_jerk_min=jerk.min(axis=0), jerk_step=step,
        ours_jerk_max=sp.jerk.max(axis=0), ours_jerk_min=sp.jerk.min(axis=0), limits=lims,
        not_in_toppra=not_in, toppra_version=_toppra_version(), knot_mismatch=mismatch,
        notes=notes)
