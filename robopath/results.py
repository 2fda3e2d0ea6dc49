"""Results: the :class:`PlanResult` dataclass, the contract's result JSON, the sampled CSV.

Values inside a result are SI; :meth:`PlanResult.to_dict` converts to the user's units (degrees
for revolute joints, metres for prismatic ones, N m, m/s^2: :mod:`robopath.units`) for the JSON
of the user contract. Writing files is :mod:`robopath.output.files`' job.

A result is data: it renders nothing itself. Its conveniences for people (:meth:`PlanResult.show`
and any later one) look up a *renderer* by name in this module's registry,
:func:`register_renderer` / :func:`render`, and the output layer fills it: importing
:mod:`robopath.output` (which the API :mod:`robopath.api` and the command line import) registers
``"show"`` (:func:`robopath.output.tables.show_summary`). So this module never imports
:mod:`robopath.output`; without it (the core alone) ``show()`` raises a
:class:`~robopath.exceptions.RobopathError` that says what to import.
"""

from __future__ import annotations

import csv
import io
import json
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Protocol, TextIO

import numpy as np

from .constraints import Evaluation, families, family, limit_scale
from .deviation import path_deviation
from .exceptions import RobopathError
from .obstacles import in_degrees as obstacles_in_degrees
from .spline import JointSpline
from .units import angles_in_degrees as _degrees, to_user

if TYPE_CHECKING:  # pragma: no cover
    from .trajectory import Trajectory

class ProblemLike(Protocol):
    """What :meth:`PlanResult.from_evaluation` reads of a problem (a
    :class:`robopath.planner.Problem`; results sit below the planner and never import it)."""

    title: str
    robot: Any
    config: Any
    curve: Any
    cartesian_knots: np.ndarray
    joint_knots: np.ndarray
    knot_params: np.ndarray | None
    boundary: str
    orientation_knots: np.ndarray | None
    notes: list[str]

    def nearest(self) -> Any:
        """The designed curve's nearest-point finder (None for a joint path)."""


__all__ = ["OptimizerInfo", "PlanResult", "CSV_SAMPLES_PER_SPAN", "SCHEMA_VERSION",
           "register_renderer", "render"]

#: Rows of the trajectory CSV per knot interval (both ends included; knots are never repeated).
CSV_SAMPLES_PER_SPAN = 50
#: Version of the result file's layout (``schema``); files without it are wave-1 (version 1).
SCHEMA_VERSION = 2


@dataclass
class OptimizerInfo:
    """How a trajectory was optimised.

    Attributes:
        method: the method that ran: hooke-jeeves | slsqp | ipopt | hooke-jeeves+slsqp |
            hooke-jeeves+ipopt (``auto`` runs slsqp or ipopt).
        initial: the initial intervals [s].
        cycles: Hooke-Jeeves cycles (base-point updates).
        evaluations: constraint evaluations.
        escapes: successful Hooke-Jeeves escapes.
        iterations: SLSQP iterations.
        seconds: wall time of the optimisation [s].
        start_feasible: whether the initial intervals were feasible.
        hooke_jeeves_total: T reached by the pattern search [s] (before any SLSQP refinement).
        message: why the optimiser stopped.
        requested: the method asked for (``method`` is the one that ran).
        starts: with several starts, the T reached from each (None where infeasible) [s].
        status: ``converged``, ``budget`` (iterations, evaluations or
            ``optimizer.time_limit``: the best point found, not a proven optimum), ``failed``
            (the solver's reason in ``message``) or ``interrupted``: that of the run that
            produced the result (:data:`robopath.optimize.registry.STATUSES`).
        runs: the other runs of a composite optimisation (the pattern search before SLSQP,
            a fallback, the other starts, the earlier knot-selection rounds): each a dict of
            method, status, total_time [s] (None: infeasible), message and where it applies
            ``start`` or ``round`` and ``knots``.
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
    requested: str | None = None
    starts: list[float | None] | None = None
    status: str = "converged"
    runs: list[dict[str, Any]] | None = None

    def warning(self, feasible: bool = True) -> str | None:
        """The one warning line of a status other than ``converged`` (None when converged).

        Args:
            feasible: the result is feasible (else the line ends "the result is infeasible").
        """
        if self.status == "converged":
            return None
        what = {"budget": "ran out of its budget", "failed": "failed",
                "interrupted": "was interrupted"}.get(self.status, self.status)
        end = "the result is not a proven optimum" if feasible else "the result is infeasible"
        return f"the optimiser ({self.method}) {what}: {self.message or 'no message'}; {end}"

    def to_dict(self) -> dict[str, Any]:
        """The contract's ``optimizer`` object (plus extra keys)."""
        out: dict[str, Any] = {"method": self.method, "initial": self.initial,
                               "cycles": self.cycles or 0, "evaluations": self.evaluations or 0,
                               "seconds": self.seconds}
        out["requested"] = self.requested or self.method
        for key in ("escapes", "iterations", "start_feasible", "hooke_jeeves_total", "starts",
                    "runs"):
            value = getattr(self, key)
            if value is not None:
                out[key] = value
        out["status"] = self.status
        out["message"] = self.message
        return out


@dataclass
class PlanResult:
    """A planned (or checked) trajectory.

    Attributes:
        title: the problem's name.
        intervals: knot intervals [s].
        feasible: every limit holds, by the independent re-check.
        cartesian_knots: the tip at each knot, (n, 2) plane or (n, 3) world coordinates [m].
        joint_knots: (n, J) [rad, m].
        evaluation: the re-check's constraint evaluation.
        optimizer: how it was optimised (None for ``check``).
        robot: a description of the robot (name, URDF, joints, tip, plane, payload...).
        control_points: the curve's control points [m] (the joint knots in user units for a
            joint path).
        curve: the curve kind.
        violations: one line per violated limit (user units).
        path: the path's settings (curve, samples, order, orientation).
        joint_names: the planned joints' URDF names.
        joint_units: ``"deg"`` or ``"m"`` per planned joint.
        orientation_knots: the tip's planned orientation per knot [rad], or None.
        locked_joints: ``{name: {"position": user units, "torque": {"min", "max"}}}``.
        notes: the console notes of the problem (implicit choices).
        obstacles: the obstacles (user units: m, deg), as in the config.
        interrupted: written after Ctrl-C or SIGTERM: the best feasible point the optimiser
            had reported, re-checked (JSON ``"interrupted": true``).
        reference: ``plan --reference``'s estimate of the least time along the designed
            curve (:mod:`robopath.reference`): ``{"T" [s], "error" [s], "converged",
            "ratio"}`` (ratio: this plan's T over it); None: not asked for.
        path_deviation: the tip's deviation from the designed curve
            (:class:`~robopath.deviation.PathDeviation`; None for a joint path).
        unit_system: ``"deg"`` or ``"si"``, the config's (:attr:`Config.unit_system`): the
            units of the summary table, the violations, the CSV and :meth:`sample_spans`. The
            attributes that mirror the JSON keep its units: ``control_points`` of a joint
            path, ``locked_joints``, ``obstacles`` and ``path`` in degrees (as their JSON
            keys); the arrays ``intervals``, ``joint_knots``, ``cartesian_knots`` and
            ``orientation_knots`` are SI whatever the system (their units in brackets above).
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
    joint_names: list[str] = field(default_factory=lambda: ["joint1", "joint2"])
    joint_units: list[str] = field(default_factory=lambda: ["deg", "deg"])
    orientation_knots: np.ndarray | None = None
    locked_joints: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    obstacles: list[dict[str, Any]] = field(default_factory=list)
    path_deviation: Any = None
    interrupted: bool = False
    unit_system: str = "deg"
    reference: dict[str, Any] | None = None

    @property
    def system(self) -> str:
        """The :mod:`robopath.units` system of the reports (``"user"`` or ``"si"``)."""
        return "si" if self.unit_system == "si" else "user"

    @property
    def total_time(self) -> float:
        """T [s]."""
        return float(np.sum(self.intervals))

    @property
    def spline(self) -> JointSpline:
        """The joint spline [rad, m]."""
        return self.evaluation.spline

    def to_rosbag(self, folder: str | Path, rate: float = 100.0) -> Path:
        """Write the trajectory as a ROS 2 bag (rosbag2, sqlite3): one
        ``trajectory_msgs/msg/JointTrajectory``, SI, points at the knots and ``rate`` [Hz]
        (:func:`robopath.output.ros.write_rosbag`; needs the ``ros`` extra).

        Returns:
            The bag's folder (it must not exist before).
        """
        return render("rosbag", self, folder, rate)

    def figure(self, kind: str = "overview", *, robot: Any = None, dpi: int = 100,
               fig: Any = None) -> Any:
        """One figure of the result as a matplotlib Figure, the same as the PNG that ``plot``
        writes (the output layer's renderer ``"figures"``; it is not registered with pyplot:
        a notebook cell whose value it is shows it).

        Args:
            kind: ``"overview"``, a constraint family (``"velocity"``, ``"torque"``,
                ``"tip_acceleration"``, ``"clearance"``...), ``"path"`` or ``"arm"``, or the
                PNG's stem (``"joint_velocities"``, ``"arm_top_view"``).
            robot: the robot model for torques and the tip (default: the plan's, when this
                process made it with :func:`robopath.plan`, else rebuilt from the result).
            dpi: resolution [dots per inch].
            fig: draw into this matplotlib Figure instead (cleared first; its canvas, size and
                resolution kept: a notebook's live ``ipympl`` figure updated in place, no new
                figure per change); it is returned.

        Raises:
            InputError: an unknown kind.
            RobopathError: the figure cannot be drawn for this result (the torques without a
                robot model, the arm of a spatial path).
        """
        figs = render("figures", self, [kind], robot, dpi, fig)
        if not figs:
            raise RobopathError(f"figure {kind!r} cannot be drawn for this result: it did not "
                                "evaluate that quantity (no such limit), or the figure needs "
                                "the robot model or a planar path", kind)
        return next(iter(figs.values()))

    def to_ros_yaml(self, rate: float = 100.0) -> str:
        """The ``JointTrajectory`` as the YAML ``ros2 topic pub`` takes
        (:func:`robopath.output.ros.ros_yaml`)."""
        return render("ros_yaml", self, rate)

    @property
    def trajectory(self) -> "Trajectory":
        """The motion as an object, always SI: ``duration`` [s], ``at_time(t)`` (position,
        velocity, acceleration, jerk; ValueError outside [0, T]), ``sample(dt)``
        (:class:`robopath.trajectory.Trajectory`)."""
        from .trajectory import Trajectory

        kinds = ["prismatic" if u == "m" else "revolute" for u in self.joint_units]
        return Trajectory(self.spline, list(self.joint_names), kinds, self.unit_system)

    @classmethod
    def from_evaluation(cls, problem: ProblemLike, ev: Evaluation,
                        optimizer: OptimizerInfo | None) -> "PlanResult":
        """Assemble a result from a problem and its re-check."""
        r = problem.robot
        desc = r.describe()
        robot = {k: desc[k] for k in ("name", "urdf", "joints", "joint_kinds", "tip",
                                      "tip_offset", "payload", "locked", "gravity", "planar",
                                      "plane_axes", "plane_labels", "reach", "link_lengths",
                                      "model_source")
                 if k in desc}
        robot["scara_dat"] = r.urdf_path.suffix.upper() == ".DAT" or (
            problem.config is not None and problem.config.robot.scara_dat is not None)
        if problem.config is not None and problem.config.robot.plane is not None:
            robot["plane"] = problem.config.robot.plane
        if problem.config is not None and problem.config.path.curve == "joints":
            robot["all_joints"] = True
        kind = problem.curve.kind if problem.curve is not None else "joints"
        path: dict[str, Any] = {"curve": kind, "samples": len(problem.cartesian_knots)}
        if problem.curve is not None and problem.curve.uses_order:
            path["order"] = int(problem.curve.order)
        system = problem.config.system if problem.config is not None else "user"
        if problem.config is not None and problem.config.path.orientation is not None:
            path["orientation"] = _degrees(problem.config.path.orientation, system)
        if problem.config is not None and problem.config.path.max_deviation is not None:
            path["max_deviation"] = float(problem.config.path.max_deviation)
        if problem.knot_params is not None and problem.config is not None and \
                problem.config.path.max_deviation is not None:
            path["knot_parameters"] = np.asarray(problem.knot_params, dtype=float).tolist()
        if problem.curve is not None:
            ctrl = np.asarray(problem.curve.points).tolist()
        else:
            ctrl = np.asarray(r.to_user(problem.joint_knots)).tolist()
        locked = {}
        if r.locked:
            t = ev.spline.sample_times(64)
            q, v, a = ev.spline.state(t)
            tau = r.locked_torques(q, v, a)
            for k, (name, value) in enumerate(r.locked_user.items()):
                locked[name] = {"position": value,
                                "unit": r.locked_units[name],
                                "torque": {"min": float(tau[:, k].min()),
                                           "max": float(tau[:, k].max())}}
        joint_knots, cart = problem.joint_knots, problem.cartesian_knots
        if problem.boundary == "rest":  # the knots include the two virtual ones
            joint_knots = ev.spline.knots
            cart = np.asarray(r.forward_kinematics(joint_knots), dtype=float)
            cart[[0, -1]] = problem.cartesian_knots[[0, -1]]
            cart[2:-2] = problem.cartesian_knots[1:-1]
            path["boundary"] = "rest"
        return cls(problem.title, np.asarray(ev.h, dtype=float), bool(ev.feasible),
                   cart, joint_knots, ev, optimizer, robot,
                   ctrl, kind, _user_violations(ev, r.joint_names, r.joint_units, system), path,
                   list(r.joint_names), list(r.joint_units), problem.orientation_knots, locked,
                   list(problem.notes),
                   obstacles_in_degrees(problem.config.obstacles, system)
                   if problem.config is not None else [],
                   path_deviation(problem, ev.spline, problem.nearest()),
                   unit_system="si" if system == "si" else "deg")

    def constraint_table(self, system: str = "user") -> dict[str, dict[str, Any]]:
        """The contract's ``constraints`` object: extremes and limits per joint, user units
        (each family's :meth:`~robopath.constraints.family.Family.json_entry`); ``system =
        "si"``: the same in SI (the summary table of an SI result)."""
        return {f.name: f.json_entry(self.evaluation.values[f.name], self.joint_units, system)
                for f in families() if f.name in self.evaluation.values}

    def binding(self, tolerance: float = 1e-3) -> list[str]:
        """The limits the result sits on: within ``tolerance`` (0.1 %) of the limit's scale.

        Returns:
            Entries such as ``"acceleration joint2 upper"``, ``"tip_acceleration upper"``,
            ``"clearance lower"``, in table order.
        """
        out = []
        for name, v in self.evaluation.values.items():
            fam = family(name)
            scale = limit_scale(v.lower, v.upper)
            for j in range(len(v.max)):
                who = fam.binding_name(self.joint_names[j] if fam.per_joint and
                                       j < len(self.joint_names) else None)
                if np.isfinite(v.upper[j]) and v.upper[j] - v.max[j] <= tolerance * scale[j]:
                    out.append(f"{who} upper")
                if v.min is not None and np.isfinite(v.lower[j]) and \
                        v.min[j] - v.lower[j] <= tolerance * scale[j]:
                    out.append(f"{who} lower")
        return out

    def joint_knots_user(self) -> np.ndarray:
        """The joint knots in user units (deg for revolute joints, m for prismatic)."""
        return to_user(self.joint_knots, "position", self.joint_units)

    def to_dict(self) -> dict[str, Any]:
        """The contract's result JSON (plus extra keys: title, curve, robot, knot times...)."""
        out: dict[str, Any] = {
            "schema": SCHEMA_VERSION,
            "total_time": self.total_time,
            "intervals": self.intervals.tolist(),
            "feasible": self.feasible,
            "cartesian_knots": np.asarray(self.cartesian_knots).tolist(),
            "joint_knots_deg": self.joint_knots_user().tolist(),
            "joint_names": list(self.joint_names),
            "joint_units": list(self.joint_units),
            "constraints": self.constraint_table(),
            "unit_system": self.unit_system,
        }
        if self.orientation_knots is not None:
            out["orientation_knots_deg"] = np.degrees(self.orientation_knots).tolist()
        for fam in families():            # a family's own top-level entry (clearance)
            v = self.evaluation.values.get(fam.name)
            extra = fam.json_extra(v) if v is not None else None
            if extra is not None:
                out[fam.name] = extra
        if self.obstacles:
            out["obstacles"] = self.obstacles
        if self.path.get("boundary") == "rest":
            out["virtual_knots"] = [1, len(self.joint_knots) - 2]
        out["path_deviation"] = None if self.path_deviation is None else \
            self.path_deviation.to_dict()
        out["binding"] = self.binding()
        if self.optimizer is not None:
            out["optimizer"] = self.optimizer.to_dict()
        out["locked_joints"] = self.locked_joints
        out["violations"] = self.violations
        out["knot_times"] = self.spline.times.tolist()
        out["title"] = self.title
        out["curve"] = self.curve
        out["control_points"] = self.control_points
        out["path"] = self.path
        out["robot"] = self.robot
        out["notes"] = self.notes
        if self.interrupted:   # written after Ctrl-C: the best feasible point found so far
            out["interrupted"] = True
        if self.reference is not None:
            out["reference"] = dict(self.reference)
        out["units"] = units_table()
        return out

    def to_json(self) -> str:
        """The result JSON text (standard JSON: a non-finite number is written as null)."""
        return json.dumps(finite_json(self.to_dict()), indent=2, allow_nan=False) + "\n"

    def sample_spans(self, per_span: int = CSV_SAMPLES_PER_SPAN, robot=None
                     ) -> dict[str, np.ndarray]:
        """The trajectory sampled at ``per_span`` points per interval: the CSV's columns, in
        the result's :attr:`unit_system` (a fixed rate instead: :meth:`trajectory`'s
        ``sample(dt)``, SI, or :func:`robopath.sample_every`).

        Args:
            per_span: samples per interval, both ends included.
            robot: the :class:`~robopath.robot.RobotModel` for torques and tip data (optional).

        Returns:
            Columns: ``time`` [s], ``position``/``velocity``/``acceleration``/``jerk`` (k, J)
            [deg, deg/s... or with ``unit_system = "si"`` rad, rad/s...; m, m/s... for
            prismatic joints], and with a robot ``torque`` (k, J) [N m or N], ``tip`` (k, 2
            or 3) [m], ``tip_acceleration`` (k,) [m/s^2] and every other family the result
            evaluated that has CSV columns (tip speed, power where limited).
        """
        return sample_spline(self.spline, per_span, robot, self.joint_units,
                             names=list(self.evaluation.values), system=self.system)

    def sample(self, per_span: int = CSV_SAMPLES_PER_SPAN, robot=None) -> dict[str, np.ndarray]:
        """Deprecated alias of :meth:`sample_spans` (``robopath.sample`` is another thing: a
        fixed rate, now :func:`robopath.sample_every`)."""
        warnings.warn("PlanResult.sample(per_span) is deprecated: use sample_spans(per_span) "
                      "(or trajectory.sample(dt) for a fixed rate)", DeprecationWarning,
                      stacklevel=2)
        return self.sample_spans(per_span, robot)

    def to_csv(self, robot=None, per_span: int = CSV_SAMPLES_PER_SPAN) -> str:
        """The sampled trajectory as CSV text (see :meth:`sample_spans`).

        Columns: ``time_s``, ``<URDF joint name>_<quantity>_<unit>`` per joint and per-joint
        family, then the tip's coordinates named by the plane's axes (``tip_x_m``, ``tip_z_m``;
        world x, y, z for a non-planar arm) and ``<quantity>_<unit>`` per tip family
        (``tip_acceleration_m_s2``).
        """
        cols = self.sample_spans(per_span, robot)
        header = ["time_s"]
        parts = [cols["time"][:, None]]
        csv_families = [f for f in families() if f.name in cols]
        for fam in csv_families:
            if fam.per_joint:
                header += fam.csv_columns(self.joint_names, self.joint_units, self.system)
                parts.append(cols[fam.name])
        if "tip" in cols:
            labels = self.robot.get("plane_labels") if cols["tip"].shape[1] == 2 else None
            labels = labels or (["x", "y"] if cols["tip"].shape[1] == 2 else ["x", "y", "z"])
            header += [f"tip_{lab.replace('-', 'neg')}_m" for lab in labels]
            parts.append(cols["tip"])
        for fam in csv_families:
            if not fam.per_joint:
                header += fam.csv_columns(self.joint_names, self.joint_units, self.system)
                parts.append(cols[fam.name][:, None])
        table = np.hstack(parts)
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(header)
        np.savetxt(buf, table, fmt="%.9g", delimiter=",")      # as f"{x:.9g}", row by row
        return buf.getvalue()

    def show(self, file: TextIO | None = None) -> None:
        """Show the summary that ``robopath plan`` prints: T [s] and feasibility, the
        optimiser, the intervals [s], and a table of every constraint's extremes beside its
        limits (user units: deg, deg/s, ..., N m, m/s^2), the path deviation [mm] and the
        locked joints' holding torques.

        In a Jupyter kernel (and no ``file``) the table is displayed as HTML, with the text as
        its plain form; otherwise the text is printed. The renderer ``"show"`` does it
        (:func:`robopath.output.tables.show_summary`, registered by :mod:`robopath.output`).

        Args:
            file: a text stream to print to (default: standard output).

        Raises:
            RobopathError: no ``"show"`` renderer is registered (neither :mod:`robopath.output`
                nor the API :mod:`robopath.api` has been imported).
        """
        render("show", self, file)

    def _repr_html_(self) -> str | None:
        """The summary as an HTML table, for a notebook cell whose value is the result (the
        renderer ``"html"``; None, the plain repr, where the output layer is not loaded)."""
        if "html" not in _RENDERERS:
            return None
        return render("html", self)


def finite_json(value: Any) -> Any:
    """``value`` with every NaN or infinite float (and NumPy scalar) made JSON: null or a float."""
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_json(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def sample_spline(sp: JointSpline, per_span: int, robot=None,
                  joint_units: list[str] | None = None,
                  names: list[str] | None = None, system: str = "user"
                  ) -> dict[str, np.ndarray]:
    """Columns of a sampled trajectory in ``system`` (see :meth:`PlanResult.sample_spans`).

    Args:
        sp: the joint spline.
        per_span: samples per interval, both ends included.
        robot: the robot model (None: the joint quantities only).
        joint_units: ``"deg"`` or ``"m"`` per joint.
        names: the families to sample beyond those always sampled (every family with CSV
            columns that needs no limit to be evaluated: the joint quantities, torque, tip
            acceleration); a family that needs the robot is sampled only with one.
        system: ``"user"`` (the thesis's units) or ``"si"``.
    """
    units = joint_units or (list(robot.joint_units) if robot is not None else
                            ["deg"] * sp.n_joints)
    t = sp.sample_times(per_span)
    state = sp.state(t)
    cols: dict[str, np.ndarray] = {"time": t}
    wanted = set(names or ())
    for fam in families():
        if not fam.csv or (fam.name not in wanted and not fam.reported_unlimited):
            continue
        values = fam.sample(sp, t, state, robot)
        if values is None:          # a sampled family without the robot
            continue
        cols[fam.name] = fam.to_user(values, units, system) if fam.per_joint else \
            np.asarray(values)[:, 0]
    if robot is not None:
        cols["tip"] = robot.forward_kinematics(state[0])
    return cols


def units_table() -> dict[str, Any]:
    """The result JSON's ``units``: time, length, angle and each family's unit (a revolute
    joint's; ``prismatic``: the linear joints' units in table order)."""
    out: dict[str, Any] = {"time": "s", "length": "m", "angle": "deg"}
    for fam in families():
        if fam.name != "position":
            out[fam.name] = fam.unit("deg")
    out["prismatic"] = ", ".join(fam.unit("m") for fam in families() if fam.per_joint)
    return out


def _user_violations(ev: Evaluation, names: list[str] | None = None,
                     joint_units: list[str] | None = None, system: str = "user") -> list[str]:
    out = []
    for v in ev.values.values():
        n = len(v.max)
        jn = names or [f"joint {j + 1}" for j in range(n)]
        ju = joint_units or ["deg"] * n
        bad = [j for j in range(n) if not np.isfinite(v.max[j]) or
               (v.min is not None and not np.isfinite(v.min[j]))]
        for j in bad:  # an overflow (intervals far too short): never feasible, always listed
            who = v.name if v.min is None else f"{v.name} of {(names or ['?'] * (j + 1))[j]}"
            out.append(f"{who.replace('_', ' ')}: not a finite number (the intervals are too "
                       "short or too long for the arithmetic)")
        out += family(v.name).violation_lines(v, jn, ju, system)
    return out


# ------------------------------------------------------------------ renderers (the output layer)
#: The renderers of a result, by name; the output layer registers them (module docstring).
_RENDERERS: dict[str, Callable[..., Any]] = {}


def register_renderer(name: str, function: Callable[..., Any]) -> None:
    """Register how a result is rendered as ``name`` (a later registration replaces it).

    Args:
        name: the renderer's name (``"show"``: ``function(result, file)`` prints or displays
            the summary).
        function: called as ``function(result, *args, **kwargs)`` by :func:`render`.
    """
    _RENDERERS[name] = function


def render(name: str, result: PlanResult, *args: Any, **kwargs: Any) -> Any:
    """Render ``result`` with the renderer registered as ``name``.

    Returns:
        What the renderer returns.

    Raises:
        RobopathError: no renderer ``name`` is registered (the output layer was not imported).
    """
    function = _RENDERERS.get(name)
    if function is None:
        raise RobopathError(f"no {name!r} renderer for a result is registered: import "
                            "robopath.output (or use the API, import robopath as rp), which "
                            "registers it", name)
    return function(result, *args, **kwargs)
