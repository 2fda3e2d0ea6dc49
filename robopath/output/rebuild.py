"""Rebuilding from a result JSON: loading and validating it, its robot, trajectory and curve."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import ConfigError, RobopathError, RobopathWarning
from ..results import CSV_SAMPLES_PER_SPAN, sample_spline
from ..units import UNIT_SYSTEMS, to_si, to_user
from ..spline import JointSpline

__all__ = ["load_result", "robot_from_result", "trajectory_from_result", "curve_from_result",
           "result_joints", "result_intervals"]

#: Largest magnitude of a joint knot [deg or m], a Cartesian knot or a control point [m] in a
#: result file (beyond it the file is not a trajectory of an arm, and the figures overflow).
MAX_COORDINATE = 1e6
#: Longest title a result file may carry [characters] (a config's is at most 200).
MAX_RESULT_TITLE = 1000
#: Largest result file read [bytes]: 64 MiB (a 5000-knot plan of a 2-joint arm writes
#: 0.8 MB; reading a file takes about ten times its size in memory).
MAX_RESULT_BYTES = 64 * 2 ** 20


def load_result(path: str | Path) -> dict[str, Any]:
    """Read a result JSON written by ``plan`` or ``check``.

    Raises:
        ConfigError: missing file, not JSON, or not a robopath result (names the file and key).
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:      # at most the limit and a byte: FIFOs, growing files
            raw = fh.read(MAX_RESULT_BYTES + 1)
        if len(raw) > MAX_RESULT_BYTES:
            raise ConfigError(f"{path}: more than {MAX_RESULT_BYTES / 2 ** 20:.4g} MiB, larger "
                              "than any result robopath writes", str(path), file=str(path))
        text = raw.decode("utf-8-sig")    # a byte-order mark is accepted
        data = json.loads(text, parse_constant=_no_constant)
    except FileNotFoundError:
        raise ConfigError(f"result file not found: {path}", str(path), file=str(path)) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, ValueError) as err:
        raise ConfigError(f"{path}: not a readable result JSON ({err})", str(path),
                          file=str(path)) from None
    except RecursionError:
        raise ConfigError(f"{path}: the JSON is nested too deeply to read", str(path),
                          file=str(path)) from None
    if isinstance(data, dict):
        data["_result_file"] = str(path)   # where the result was read (portable URDF paths)
    schema = data.get("schema", 1) if isinstance(data, dict) else 1
    if not (isinstance(schema, int) and not isinstance(schema, bool) and 1 <= schema <= 2):
        raise ConfigError(f"{path}: schema: {schema!r} is not a result schema this robopath "
                          "reads (1 or 2)", schema, field="schema", file=str(path))
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: not a robopath result (expected a JSON object)", None,
                          file=str(path))
    for key in ("intervals", "joint_knots_deg", "cartesian_knots"):
        if key not in data:
            raise ConfigError(f"{path}: not a robopath result: key {key!r} is missing", key,
                              field=key, file=str(path))

    def bad(key: str, what: str) -> ConfigError:
        return ConfigError(f"{path}: {key}: {what}", data.get(key), field=key, file=str(path))

    def numbers(key: str, shape_text: str, width: int | None,
                bound: float = MAX_COORDINATE) -> np.ndarray:
        flat = data[key]
        while isinstance(flat, list) and flat and isinstance(flat[0], list):
            flat = [x for row in flat for x in (row if isinstance(row, list) else [row])]
        if not isinstance(flat, list) or not all(_is_number(x) for x in flat):
            raise bad(key, f"expected {shape_text} (numbers only)")
        try:
            arr = np.asarray(data[key], dtype=float)
        except (TypeError, ValueError):
            raise bad(key, f"expected {shape_text}") from None
        if (width is None and arr.ndim != 1) or (width is not None and (
                arr.ndim != 2 or arr.shape[1] < 1 or (width > 0 and arr.shape[1] != width))):
            raise bad(key, f"expected {shape_text}")
        if not np.all(np.isfinite(arr)):
            raise bad(key, "values must be finite")
        if np.any(np.abs(arr) > bound):
            raise bad(key, f"a value of {float(np.max(np.abs(arr))):.3g} is beyond "
                      f"{bound:g} (not a trajectory of an arm)")
        return arr

    h = numbers("intervals", "a list of knot intervals [s]", None, bound=np.inf)
    if h.size < 1 or np.any(h < 1e-6) or np.any(h > 1e6):
        raise bad("intervals", "expected at least one interval, every one > 0 s (between "
                  "1e-06 s and 1e+06 s)")
    joints = numbers("joint_knots_deg", "a list of joint values per knot [deg or m]", -1)
    cart = numbers("cartesian_knots", "a list of [x, y] (or [x, y, z]) per knot [m]", -1)
    if cart.shape[1] not in (2, 3):
        raise bad("cartesian_knots", "expected a list of [x, y] (or [x, y, z]) per knot [m]")
    for key, arr in (("joint_knots_deg", joints), ("cartesian_knots", cart)):
        if len(arr) != len(h) + 1:
            raise bad(key, f"{len(arr)} knots for {len(h)} intervals (expected {len(h) + 1})")
    n = joints.shape[1]
    names = data.get("joint_names")
    if names is not None and (not isinstance(names, list) or len(names) != n or
                              not all(isinstance(x, str) for x in names)):
        raise bad("joint_names", f"expected {n} joint names (one per column of joint_knots_deg)")
    units = data.get("joint_units")
    if units is not None and (not isinstance(units, list) or len(units) != n or
                              not all(u in ("deg", "m") for u in units)):
        raise bad("joint_units", f"expected {n} of \"deg\" or \"m\" (one per planned joint)")
    if names is None and n != 2:
        raise bad("joint_names", "missing: a result with other than two joints names them")
    if "unit_system" in data and data["unit_system"] not in UNIT_SYSTEMS:
        raise bad("unit_system", f"expected one of {', '.join(UNIT_SYSTEMS)}, got "
                  f"{_short(data['unit_system'])}")
    _check_robot(data, n, bad)
    _check_constraints(data, n, bad)
    _check_times(data, h, bad)
    _check_path(data, n, len(cart), bad)
    dev = data.get("path_deviation")
    if dev is not None and (not isinstance(dev, dict) or not all(
            _is_number(dev.get(k)) for k in ("max", "rms", "time"))):
        raise bad("path_deviation", "expected {max, rms, time} (m, m, s) or null")
    cl = data.get("clearance")
    if cl is not None and (not isinstance(cl, dict) or not all(
            _is_number(cl.get(k)) for k in ("min", "time")) or not isinstance(cl.get("link"), str)
            or not isinstance(cl.get("obstacle"), (str, int))):
        raise bad("clearance", "expected {min, link, obstacle, time} (m, link name, obstacle "
                  "name or index, s)")
    opt = data.get("optimizer")
    if opt is not None:
        from ..optimize.registry import STATUSES

        if not isinstance(opt, dict):
            raise bad("optimizer", "expected an object (method, status, message, ...) or null")
        if "status" in opt and opt["status"] not in STATUSES:
            raise ConfigError(f"{path}: optimizer.status: {_short(opt['status'])} is not one of "
                              f"{', '.join(STATUSES)}", opt["status"], field="optimizer.status",
                              file=str(path))
    if data.get("obstacles") is not None:
        from ..config import validate_obstacles

        try:
            validate_obstacles(data["obstacles"], path)
        except ConfigError as err:
            raise ConfigError(err.message, err.value, field=err.field, file=str(path)) from None
    return data


def _check_times(data: dict[str, Any], h: np.ndarray, bad) -> None:
    """``total_time`` and ``knot_times`` [s], when present, agree with the intervals."""
    total = float(np.sum(h))
    tol = 1e-9 * max(total, 1.0)
    if "total_time" in data:
        t = data["total_time"]
        if not _is_number(t) or abs(t - total) > max(tol, 1e-6 * total):
            raise bad("total_time", f"expected the sum of the intervals ({total:.6g} s), got "
                      f"{_short(t)}")
    if data.get("knot_times") is not None:
        times = data["knot_times"]
        expected = np.concatenate([[0.0], np.cumsum(h)])
        if not isinstance(times, list) or len(times) != len(expected) or \
                not all(_is_number(x) for x in times):
            raise bad("knot_times", f"expected {len(expected)} times [s] (0 and the running "
                      "sum of the intervals)")
        if np.max(np.abs(np.asarray(times, dtype=float) - expected)) > max(tol, 1e-6 * total):
            raise bad("knot_times", "they do not match the running sum of the intervals")
    if "interrupted" in data and not isinstance(data["interrupted"], bool):
        raise bad("interrupted", "expected true or false")
    if "reference" in data:
        ref = data["reference"]
        if not isinstance(ref, dict) or set(ref) != {"T", "error", "converged", "ratio"} or \
                not all(_is_number(ref[k]) for k in ("T", "error", "ratio")) or \
                not isinstance(ref["converged"], bool) or not ref["T"] > 0 or \
                not ref["error"] >= 0 or abs(ref["ratio"] * ref["T"] - total) > 1e-6 * total:
            raise bad("reference", "expected {T [s] > 0, error [s] >= 0, converged, ratio = "
                      "the plan's T over T}")
    title = data.get("title")
    if title is not None and (not isinstance(title, str) or len(title) > MAX_RESULT_TITLE):
        raise bad("title", f"expected a string of at most {MAX_RESULT_TITLE} characters")


def _check_path(data: dict[str, Any], n: int, knots: int, bad) -> None:
    """``curve``, ``control_points`` and ``path`` (what the path figure and the animation's
    designed curve are rebuilt from)."""
    from ..config import CURVES
    from ..config_reader import MAX_POINTS

    kind = data.get("curve")
    if kind is not None and kind != "" and (
            not isinstance(kind, str) or kind.strip().lower() not in CURVES):
        raise bad("curve", f"expected one of {', '.join(CURVES)}, got {_short(kind)}")
    kind = kind.strip().lower() if isinstance(kind, str) else ""
    ctrl = data.get("control_points")
    if ctrl is not None:
        widths = (n,) if kind == "joints" else (2, 3)
        shape = (f"a list of {n} joint values per knot" if kind == "joints" else
                 "a list of [x, y] (or [x, y, z]) per control point [m]")
        if not isinstance(ctrl, list) or len(ctrl) > MAX_POINTS or not all(
                isinstance(row, list) and len(row) in widths and all(_is_number(x) for x in row)
                for row in ctrl):
            raise bad("control_points", f"expected {shape}, at most {MAX_POINTS} rows (numbers "
                      "only)")
        if len({len(row) for row in ctrl}) > 1:
            raise bad("control_points", f"expected {shape} (rows of one length)")
        if ctrl and float(np.max(np.abs(np.asarray(ctrl, dtype=float)))) > MAX_COORDINATE:
            raise bad("control_points", f"a value beyond {MAX_COORDINATE:g}")
    for key, where in (("order", data), ("path.order", data.get("path"))):
        if not isinstance(where, dict):
            continue
        order = where.get("order")
        if order is not None and (not isinstance(order, int) or isinstance(order, bool) or
                                  not 2 <= order <= max(len(ctrl or []), 2)):
            raise bad(key, f"expected the B-spline order, an integer from 2 to the number of "
                      f"control points ({len(ctrl or [])}), got {_short(order)}")
    path = data.get("path")
    if path is None:
        return
    if not isinstance(path, dict):
        raise bad("path", "expected an object (curve, samples, order, boundary)")
    if path.get("curve") is not None and (not isinstance(path["curve"], str) or
                                          path["curve"].strip().lower() not in CURVES):
        raise bad("path.curve", f"expected one of {', '.join(CURVES)}, got "
                  f"{_short(path['curve'])}")
    boundary = path.get("boundary")
    if boundary is not None and boundary not in ("clamped", "rest"):
        raise bad("path.boundary", f"expected \"clamped\" or \"rest\", got {_short(boundary)}")
    samples = path.get("samples")
    if samples is not None and (not isinstance(samples, int) or isinstance(samples, bool) or
                                not 2 <= samples <= max(MAX_POINTS, knots)):
        raise bad("path.samples", f"expected the number of knots, from 2 to "
                  f"{max(MAX_POINTS, knots)}, got {_short(samples)}")


def _short(value: Any) -> str:
    """A value for a message: its repr, cut to 40 characters."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _no_constant(name: str) -> None:
    """JSON has no NaN or Infinity: a file that holds them is not a robopath result."""
    raise ValueError(f"{name} is not a JSON number")


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x)


def _check_robot(data: dict[str, Any], n: int, bad) -> None:
    """The ``robot`` entry's types and shapes (what :func:`robot_from_result` reads)."""
    desc = data.get("robot")
    if desc is None or desc == {}:
        return
    if not isinstance(desc, dict):
        raise bad("robot", "expected an object describing the robot")
    if not isinstance(desc.get("urdf"), str) or not desc["urdf"]:
        raise bad("robot", "robot.urdf: expected the URDF's path (a string)")
    joints = desc.get("joints")
    if joints is not None and (not isinstance(joints, list) or len(joints) != n or
                               not all(isinstance(j, str) for j in joints)):
        raise bad("robot", f"robot.joints: expected {n} joint names (one per column of "
                  "joint_knots_deg)")
    for key in ("tip", "plane", "name"):
        if desc.get(key) is not None and not isinstance(desc[key], str):
            raise bad("robot", f"robot.{key}: expected a string")
    for key, size in (("tip_offset", 3), ("gravity", 3)):
        v = desc.get(key)
        if v is not None and (not isinstance(v, list) or len(v) != size or
                              not all(_is_number(x) for x in v)):
            raise bad("robot", f"robot.{key}: expected {size} numbers")
    if desc.get("payload") is not None and (not _is_number(desc["payload"]) or
                                            desc["payload"] < 0):
        raise bad("robot", "robot.payload: expected a number >= 0 [kg]")
    locked = desc.get("locked")
    if locked is not None and (not isinstance(locked, dict) or
                               not all(isinstance(k, str) and _is_number(v)
                                       for k, v in locked.items())):
        raise bad("robot", "robot.locked: expected {joint name: position}")
    for key in ("planar", "scara_dat", "all_joints"):
        if desc.get(key) is not None and not isinstance(desc[key], bool):
            raise bad("robot", f"robot.{key}: expected true or false")
    kinds = desc.get("joint_kinds")
    if kinds is not None and (not isinstance(kinds, list) or
                              not all(isinstance(k, str) for k in kinds)):
        raise bad("robot", "robot.joint_kinds: expected a list of joint types")
    labels = desc.get("plane_labels")
    if labels is not None and (not isinstance(labels, list) or len(labels) != 2 or
                               not all(isinstance(x, str) and len(x) <= 40 for x in labels)):
        raise bad("robot", "robot.plane_labels: expected the plane's two axis names")
    axes = desc.get("plane_axes")
    if axes is not None and (not isinstance(axes, list) or len(axes) != 2 or not all(
            isinstance(a, list) and len(a) == 3 and all(_is_number(x) and abs(x) <= 1.0 + 1e-9
                                                        for x in a) for a in axes)):
        raise bad("robot", "robot.plane_axes: expected two unit vectors of 3 numbers")
    lengths = desc.get("link_lengths")
    if lengths is not None and (not isinstance(lengths, list) or not all(
            _is_number(x) and 0 <= x <= MAX_COORDINATE for x in lengths)):
        raise bad("robot", "robot.link_lengths: expected a list of lengths >= 0 [m]")
    reach = desc.get("reach")
    if reach is not None and (not _is_number(reach) or not 0 <= reach <= MAX_COORDINATE):
        raise bad("robot", "robot.reach: expected a length >= 0 [m]")


def _check_constraints(data: dict[str, Any], n: int, bad) -> None:
    """The ``constraints`` table: per joint lists of numbers (or null), tip scalars."""
    table = data.get("constraints")
    if table is None:
        return
    if not isinstance(table, dict):
        raise bad("constraints", "expected an object of constraints")
    for name, entry in table.items():
        if not isinstance(entry, dict):
            raise bad("constraints", f"constraints.{name}: expected an object")
        for key, value in entry.items():
            if key in ("link", "obstacle"):
                continue
            per_joint = isinstance(value, list)
            values = value if per_joint else [value]
            if per_joint and len(values) != n:
                raise bad("constraints", f"constraints.{name}.{key}: expected {n} values")
            if not all(v is None or _is_number(v) for v in values):
                raise bad("constraints", f"constraints.{name}.{key}: expected numbers or null")


def result_joints(data: dict[str, Any]) -> tuple[list[str], list[str]]:
    """The planned joints' names and units of a (loaded) result; wave-1 files: the SCARA's."""
    n = len(data["joint_knots_deg"][0])
    names = data.get("joint_names") or [f"joint{j + 1}" for j in range(n)]
    units = data.get("joint_units") or ["deg"] * n
    return list(names), list(units)


def _find_urdf(data: dict[str, Any], desc: dict[str, Any]) -> Path:
    """The result's URDF: its absolute path, else ``urdf_relative`` from the result file's
    folder (a result copied with its robot to another machine); a file whose SHA-256 differs
    from the one planned with is used with a warning."""
    import hashlib

    urdf = Path(desc["urdf"])
    rel, where = desc.get("urdf_relative"), data.get("_result_file")
    if not urdf.is_file() and isinstance(rel, str) and isinstance(where, str):
        candidate = (Path(where).parent / rel)
        if candidate.is_file():
            urdf = candidate
    want = desc.get("urdf_sha256")
    if isinstance(want, str) and urdf.is_file():
        try:
            got = hashlib.sha256(urdf.read_bytes()).hexdigest()
        except OSError:
            got = want
        if got != want:
            import warnings

            from ..exceptions import RobopathWarning

            warnings.warn(f"robot.urdf: {urdf} is not the file this result was planned with "
                          "(its SHA-256 differs); drawing with it anyway", RobopathWarning,
                          stacklevel=3)
    return urdf


def robot_from_result(data: dict[str, Any]):
    """Rebuild the robot model a result JSON was planned with (its ``robot`` entry).

    Returns:
        A :class:`~robopath.robot.RobotModel`, or None when the result has no robot entry.

    Raises:
        RobopathError: the URDF named in the result cannot be loaded.
    """
    desc = data.get("robot")
    if not desc:
        return None
    from ..robot import build_robot

    urdf = _find_urdf(data, desc)
    try:
        robot, _ = build_robot(urdf, scara_dat=True if desc.get("scara_dat") else None,
                               joints=desc.get("joints"), tip=desc.get("tip"),
                               tip_offset=desc.get("tip_offset"),
                               payload=desc.get("payload", 0.0),
                               locked=desc.get("locked") or None, plane=desc.get("plane"),
                               gravity=desc.get("gravity"),
                               require_planar=bool(desc.get("planar", True)))
    except RobopathError as err:  # name the result's key the robot came from
        if "robot." not in err.message:
            err.message = f"robot.urdf: {err.message}"
            err.args = (err.message,)
        raise
    names = data.get("joint_names")
    units = data.get("joint_units")
    if names is not None and list(names) != list(robot.joint_names):
        raise ConfigError(f"the result's joint_names {names} are not the planned joints "
                          f"{robot.joint_names} of its robot", names, field="joint_names")
    if units is not None and list(units) != list(robot.joint_units):
        raise ConfigError(f"the result's joint_units {units} do not match its robot's joints "
                          f"({robot.joint_units})", units, field="joint_units")
    if data.get("obstacles"):
        from ..robot.collision import attach_obstacles

        # Left out as the plan left them out: by its clearance limit (none recorded: none).
        lower = (data.get("clearance") or {}).get("lower") if isinstance(
            data.get("clearance"), dict) else None
        limit = float(lower) if isinstance(lower, (int, float)) and not isinstance(
            lower, bool) and math.isfinite(lower) else math.inf
        attach_obstacles(robot, data["obstacles"], limit)
    return robot


def trajectory_from_result(data: dict[str, Any], per_span: int = CSV_SAMPLES_PER_SPAN,
                           robot=None) -> dict[str, Any]:
    """Resample a trajectory from its result JSON (for plots and animations).

    The joint spline is rebuilt from ``joint_knots_deg`` and ``intervals``; torques and the tip
    come from the robot (``robot``, or rebuilt from the JSON's ``robot`` entry).

    Args:
        data: a result JSON (as loaded by :func:`load_result`).
        per_span: samples per interval.
        robot: the robot model, if already loaded.

    Returns:
        The columns of :meth:`PlanResult.sample_spans` in the result's ``unit_system``, plus
        ``knot_times`` [s], ``joint_knots`` (n, J) [in the unit system], ``joint_knots_deg``
        (n, J) [deg, m], ``cartesian_knots`` (n, 2) [m], ``limits`` (the result's
        ``constraints``, in the unit system), ``unit_system`` and ``robot`` (the model, or
        None).
    """
    names, units = result_joints(data)
    system = "si" if data.get("unit_system") == "si" else "user"
    knots = to_si(np.asarray(data["joint_knots_deg"], dtype=float), "position", units)
    h = np.asarray(data["intervals"], dtype=float)
    sp = JointSpline.fit(knots, h)
    if robot is None:
        try:
            robot = robot_from_result(data)
        except ConfigError as err:
            if err.field in ("joint_names", "joint_units"):  # the file contradicts itself
                raise
            warnings.warn(f"{_robot_quantities(data)} left out: the result's robot cannot be "
                          f"rebuilt ({err.message})", RobopathWarning, stacklevel=2)
            robot = None
        except RobopathError as err:  # plots still work without torques: say why they are missing
            warnings.warn(f"{_robot_quantities(data)} left out: the result's robot cannot be "
                          f"rebuilt ({err.message})", RobopathWarning, stacklevel=2)
            robot = None
    cols = sample_spline(sp, per_span, robot, units, names=list(data.get("constraints") or {}),
                         system=system)
    if robot is not None and robot.clearance_model is not None:
        cols["clearance"] = robot.clearance_model.distances(sp(cols["time"]))
    cols["knot_times"] = sp.times
    cols["joint_knots"] = to_user(knots, "position", units, system)
    cols["joint_knots_deg"] = to_user(knots, "position", units)
    cols["joint_names"], cols["joint_units"] = names, units
    cols["unit_system"] = "si" if system == "si" else "deg"
    cols["cartesian_knots"] = np.asarray(data["cartesian_knots"], dtype=float)
    cols["limits"] = limits_in(data.get("constraints") or {}, units, system)
    cols["robot"] = robot
    cols["spline"] = sp
    return cols


def limits_in(constraints: dict[str, Any], units: list[str], system: str) -> dict[str, Any]:
    """A result JSON's ``constraints`` (user units) in ``system`` (``"si"``: each joint
    family's values divided by its degrees-per-radian factor; the tip's are the same)."""
    if system != "si":
        return constraints
    from ..constraints import families

    per_joint = {f.name: f for f in families() if f.per_joint}
    out: dict[str, Any] = {}
    for name, entry in constraints.items():
        fam = per_joint.get(name)
        if fam is None or not isinstance(entry, dict):
            out[name] = entry
            continue
        out[name] = {key: [None if x is None else float(to_si(float(x), name, u))
                           for x, u in zip(values, units)]
                     if isinstance(values, list) else values
                     for key, values in entry.items()}
    return out


def _robot_quantities(data: dict[str, Any]) -> str:
    """The quantities of a result that need its robot: its sampled families (and the tip)."""
    from ..constraints import families

    names = [f.label for f in families() if f.sampled and f.csv and
             (f.reported_unlimited or f.name in (data.get("constraints") or {}))]
    return ", ".join(names + ["the tip's path"])


def curve_from_result(data: dict[str, Any]):
    """The designed curve of a result, rebuilt from its kind and control points, or None.

    None for explicit knots (``curve = "knots"``) and when the curve cannot be rebuilt. The curve
    is accepted only if it reproduces the result's Cartesian knots; the B-spline order is taken
    from ``path.order`` when the result records it, else orders 4, 3, 2, 5, ..., 12 are tried.

    Args:
        data: a result JSON.

    Returns:
        A :class:`robopath.curves.Path`, or None.
    """
    from ..curves import make_curve

    kind, ctrl = data.get("curve"), data.get("control_points")
    if not isinstance(kind, str) or kind.strip().lower() == "knots" or not ctrl:
        return None
    knots = np.asarray(data.get("cartesian_knots", []), dtype=float)
    pts = np.asarray(ctrl, dtype=float)
    orders = [4]
    if kind.strip().lower() == "bspline":
        given = data.get("order") or (data.get("path") or {}).get("order")
        # the recorded order (validated on load), else the usual ones (a file without it)
        orders = [given] if given else [4, 3, 2] + list(range(5, min(len(pts), 12) + 1))
    scale = max(float(np.ptp(knots)) if knots.size else 1.0, 1e-9)
    for order in dict.fromkeys(orders):
        try:
            curve = make_curve(kind, pts, order)
            got = np.asarray(curve.knots(len(knots)), dtype=float)[:, :2]
        except Exception:  # noqa: BLE001 - an unusable curve: the caller falls back
            continue
        if got.shape == knots.shape and np.max(np.abs(got - knots)) <= 1e-6 * scale:
            return curve
    return None


def result_intervals(path: str | Path, knots: np.ndarray) -> list[float]:
    """The intervals of the result JSON ``path`` (``check --intervals-from``), refused unless
    the result's knots are ``knots``: the same Cartesian knots to 1e-9 of the path's size (a
    result of another config, or of knots chosen by ``path.max_deviation``, times other
    knots).

    Args:
        path: the result JSON.
        knots: the Cartesian knots of the problem to check, (n, 2 or 3) [m].

    Returns:
        The intervals [s].

    Raises:
        ConfigError: not a result, its intervals not positive numbers, or other knots (names
            the file and ``--intervals-from``).
    """
    path = str(path)
    data = load_result(path)
    try:
        h = np.asarray(data["intervals"], dtype=float).reshape(-1)
        theirs = np.asarray(data["cartesian_knots"], dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{path}: intervals: not a list of numbers", None,
                          field="intervals", file=path) from None
    if not (h.size and np.all(np.isfinite(h)) and np.all(h > 0)):
        raise ConfigError(f"{path}: intervals: every interval must be a finite number > 0 s",
                          None, field="intervals", file=path)
    ours = np.asarray(knots, dtype=float)
    if theirs.shape != ours.shape:
        what = (f"{len(theirs)} knots, this config has {len(ours)}" if len(theirs) != len(ours)
                else f"knots of {theirs.shape[1:] or 'no'} coordinates, this config's have "
                     f"{ours.shape[1:]}")
        raise ConfigError(f"--intervals-from: {path} times {what}", len(theirs),
                          field="--intervals-from", file=path)
    scale = max(1.0, float(np.max(np.abs(ours))) if ours.size else 1.0)
    gap = float(np.max(np.abs(theirs - ours))) if ours.size else 0.0
    if gap > 1e-9 * scale:
        raise ConfigError(f"--intervals-from: {path} times other knots than this config's "
                          f"(they differ by up to {gap:.3g}); check it with the config it was "
                          "planned from", gap, field="--intervals-from", file=path)
    return [float(x) for x in h]
