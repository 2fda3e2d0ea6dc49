"""Results: the :class:`PlanResult` dataclass, the contract's result JSON, the sampled CSV.

Values inside a result are SI; :meth:`PlanResult.to_dict` converts to the user's units (degrees,
deg/s, deg/s^2, deg/s^3, N m, m/s^2) for the JSON of ``../shared/contract.md``. Every file is
written atomically: to a temporary file in the same folder, then renamed over the target, so an
interrupted run never leaves a half-written file.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .constraints import CONSTRAINTS, Evaluation
from .exceptions import ConfigError, OutputError, RobopathError, RobopathWarning
from .spline import JointSpline

if TYPE_CHECKING:  # pragma: no cover
    from .planner import Problem

__all__ = ["OptimizerInfo", "PlanResult", "write_atomic", "load_result", "CSV_SAMPLES_PER_SPAN"]

#: Rows of the trajectory CSV per knot interval (both ends included; knots are never repeated).
CSV_SAMPLES_PER_SPAN = 50
_ANGULAR = ("position", "velocity", "acceleration", "jerk")


@dataclass
class OptimizerInfo:
    """How a trajectory was optimised.

    Attributes:
        method: hooke-jeeves | slsqp | hooke-jeeves+slsqp.
        initial: the initial intervals [s].
        cycles: Hooke-Jeeves cycles (base-point updates).
        evaluations: constraint evaluations.
        escapes: successful Hooke-Jeeves escapes.
        iterations: SLSQP iterations.
        seconds: wall time of the optimisation [s].
        start_feasible: whether the initial intervals were feasible.
        hooke_jeeves_total: T reached by the pattern search [s] (before any SLSQP refinement).
        message: why the optimiser stopped.
    """

    method: str
    initial: list[float]
    cycles: int | None = None
    evaluations: int | None = None
    escapes: int | None = None
    iterations: int | None = None
    seconds: float = 0.0
    start_feasible: bool | None = None
    hooke_jeeves_total: float | None = None
    message: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The contract's ``optimizer`` object (plus extra keys)."""
        out: dict[str, Any] = {"method": self.method, "initial": self.initial,
                               "cycles": self.cycles or 0, "evaluations": self.evaluations or 0,
                               "seconds": self.seconds}
        for key in ("escapes", "iterations", "start_feasible", "hooke_jeeves_total"):
            value = getattr(self, key)
            if value is not None:
                out[key] = value
        out["message"] = self.message
        return out


def _num(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass
class PlanResult:
    """A planned (or checked) trajectory.

    Attributes:
        title: the problem's name.
        intervals: knot intervals [s].
        feasible: every limit holds, by the independent re-check.
        cartesian_knots: (n, 2) [m].
        joint_knots: (n, 2) [rad].
        evaluation: the re-check's constraint evaluation.
        optimizer: how it was optimised (None for ``check``).
        robot: a description of the robot (name, URDF, joints, tip, link lengths, payload).
        control_points: the curve's control points [m].
        curve: the curve kind.
        violations: one line per violated limit (user units).
    """

    title: str
    intervals: np.ndarray
    feasible: bool
    cartesian_knots: np.ndarray
    joint_knots: np.ndarray
    evaluation: Evaluation
    optimizer: OptimizerInfo | None
    robot: dict[str, Any] = field(default_factory=dict)
    control_points: list[list[float]] = field(default_factory=list)
    curve: str = ""
    violations: list[str] = field(default_factory=list)
    path: dict[str, Any] = field(default_factory=dict)

    @property
    def total_time(self) -> float:
        """T [s]."""
        return float(np.sum(self.intervals))

    @property
    def spline(self) -> JointSpline:
        """The joint spline [rad]."""
        return self.evaluation.spline

    @classmethod
    def from_evaluation(cls, problem: "Problem", ev: Evaluation,
                        optimizer: OptimizerInfo | None) -> "PlanResult":
        """Assemble a result from a problem and its re-check."""
        r = problem.robot
        g = r.geometry
        robot = {"name": r.name, "urdf": str(r.urdf_path), "joints": r.joint_names,
                 "tip": r.tip_name, "tip_offset": r.tip_offset, "payload": r.payload,
                 "locked": r.locked_user, "link_lengths": [g.l1, g.l2],
                 "scara_dat": r.urdf_path.suffix.upper() == ".DAT" or (
                     problem.config is not None and problem.config.robot.scara_dat is not None),
                 "plane_axes": [g.e1.tolist(), g.e2.tolist()]}
        path = {"curve": problem.curve.kind, "samples": len(problem.cartesian_knots)}
        if getattr(problem.curve, "order", None) is not None and problem.curve.kind == "bspline":
            path["order"] = int(problem.curve.order)
        return cls(problem.title, np.asarray(ev.h, dtype=float), bool(ev.feasible),
                   problem.cartesian_knots, problem.joint_knots, ev, optimizer, robot,
                   np.asarray(problem.curve.points).tolist(), problem.curve.kind,
                   _user_violations(ev), path)

    def constraint_table(self) -> dict[str, dict[str, Any]]:
        """The contract's ``constraints`` object: extremes and limits per joint, user units."""
        out: dict[str, dict[str, Any]] = {}
        for name in CONSTRAINTS:
            v = self.evaluation.values.get(name)
            if v is None:
                continue
            conv = math.degrees if name in _ANGULAR else float

            def f(x: float, conv=conv) -> float:
                # 12 significant digits: the limits come back from radians without binary noise
                # (239.99999999999997 -> 240.0); far below any physical precision.
                return float(f"{conv(x):.12g}")

            if name == "tip_acceleration":
                out[name] = {"max": float(v.max[0]), "upper": _num(v.upper[0])}
                continue
            out[name] = {"min": [f(x) for x in v.min], "max": [f(x) for x in v.max],
                         "lower": [None if not math.isfinite(x) else f(x) for x in v.lower],
                         "upper": [None if not math.isfinite(x) else f(x) for x in v.upper]}
        return out

    def to_dict(self) -> dict[str, Any]:
        """The contract's result JSON (plus extra keys: title, curve, robot, knot times...)."""
        out: dict[str, Any] = {
            "total_time": self.total_time,
            "intervals": self.intervals.tolist(),
            "feasible": self.feasible,
            "cartesian_knots": np.asarray(self.cartesian_knots).tolist(),
            "joint_knots_deg": np.degrees(self.joint_knots).tolist(),
            "constraints": self.constraint_table(),
        }
        if self.optimizer is not None:
            out["optimizer"] = self.optimizer.to_dict()
        out["violations"] = self.violations
        out["knot_times"] = self.spline.times.tolist()
        out["title"] = self.title
        out["curve"] = self.curve
        out["control_points"] = self.control_points
        out["path"] = self.path
        out["robot"] = self.robot
        out["units"] = {"time": "s", "length": "m", "angle": "deg", "velocity": "deg/s",
                        "acceleration": "deg/s^2", "jerk": "deg/s^3", "torque": "N m",
                        "tip_acceleration": "m/s^2"}
        return out

    def to_json(self) -> str:
        """The result JSON text."""
        return json.dumps(self.to_dict(), indent=2) + "\n"

    def sample(self, per_span: int = CSV_SAMPLES_PER_SPAN, robot=None) -> dict[str, np.ndarray]:
        """The trajectory sampled at ``per_span`` points per interval (user units).

        Args:
            per_span: samples per interval, both ends included.
            robot: the :class:`~robopath.robot.RobotModel` for torques and tip data (optional).

        Returns:
            Columns: ``time`` [s], ``position``/``velocity``/``acceleration``/``jerk`` (k, J)
            [deg...], and with a robot ``torque`` (k, J) [N m], ``tip`` (k, 2) [m] and
            ``tip_acceleration`` (k,) [m/s^2].
        """
        return _sample_spline(self.spline, per_span, robot)

    def to_csv(self, robot=None, per_span: int = CSV_SAMPLES_PER_SPAN) -> str:
        """The sampled trajectory as CSV text (see :meth:`sample`)."""
        cols = self.sample(per_span, robot)
        header = ["time_s"]
        parts = [cols["time"][:, None]]
        units = {"position": "deg", "velocity": "deg_s", "acceleration": "deg_s2",
                 "jerk": "deg_s3", "torque": "Nm"}
        for key in ("position", "velocity", "acceleration", "jerk", "torque"):
            if key in cols:
                header += [f"joint{j + 1}_{key}_{units[key]}" for j in range(cols[key].shape[1])]
                parts.append(cols[key])
        if "tip" in cols:
            header += ["tip_x_m", "tip_y_m", "tip_acceleration_m_s2"]
            parts += [cols["tip"], cols["tip_acceleration"][:, None]]
        table = np.hstack(parts)
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(header)
        for row in table:
            w.writerow([f"{x:.9g}" for x in row])
        return buf.getvalue()


def _sample_spline(sp: JointSpline, per_span: int, robot=None) -> dict[str, np.ndarray]:
    """Columns of a sampled trajectory in user units (see :meth:`PlanResult.sample`)."""
    t = sp.sample_times(per_span)
    q, v, a = sp.state(t)
    cols = {"time": t, "position": np.degrees(q), "velocity": np.degrees(v),
            "acceleration": np.degrees(a), "jerk": np.degrees(sp(t, 3))}
    if robot is not None:
        cols["torque"] = robot.torques(q, v, a)
        cols["tip"] = robot.forward_kinematics(q)
        acc = robot.tip_acceleration(q, v, a, method="closed-form")
        cols["tip_acceleration"] = np.linalg.norm(acc, axis=1)
    return cols


def _user_violations(ev: Evaluation) -> list[str]:
    out = []
    units = {"position": "deg", "velocity": "deg/s", "acceleration": "deg/s^2",
             "jerk": "deg/s^3", "torque": "N m", "tip_acceleration": "m/s^2"}
    for v in ev.values.values():
        f = math.degrees if v.name in _ANGULAR else float
        for j in range(len(v.max)):
            label = v.name.replace("_", " ") + ("" if v.min is None else f" of joint {j + 1}")
            u = units[v.name]
            if v.max[j] > v.upper[j]:
                t = "" if v.t_max is None else f" at t = {v.t_max[j]:.4g} s"
                out.append(f"{label}: max {f(v.max[j]):.6g} {u} > upper limit "
                           f"{f(v.upper[j]):.6g} {u}{t}")
            if v.min is not None and v.min[j] < v.lower[j]:
                t = "" if v.t_min is None else f" at t = {v.t_min[j]:.4g} s"
                out.append(f"{label}: min {f(v.min[j]):.6g} {u} < lower limit "
                           f"{f(v.lower[j]):.6g} {u}{t}")
    return out
