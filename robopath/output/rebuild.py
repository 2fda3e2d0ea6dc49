"""Rebuilding from a result JSON: loading and validating it, its robot, trajectory and curve."""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import ConfigError, RobopathError, RobopathWarning
from ..results import CSV_SAMPLES_PER_SPAN, sample_spline
from ..units import to_si, to_user
from ..spline import JointSpline

__all__ = ["load_result", "robot_from_result", "trajectory_from_result", "curve_from_result",
           "result_joints"]


def load_result(path: str | Path) -> dict[str, Any]:
    """Read a result JSON written by ``plan`` or ``check``.

    Raises:
        ConfigError: missing file, not JSON, or not a robopath result (names the file and key).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark is accepted
        data = json.loads(text, parse_constant=_no_constant)
    except FileNotFoundError:
        raise ConfigError(f"result file not found: {path}", str(path), file=str(path)) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, ValueError) as err:
        raise ConfigError(f"{path}: not a readable result JSON ({err})", str(path),
                          file=str(path)) from None
    except RecursionError:
        raise ConfigError(f"{path}: the JSON is nested too deeply to read", str(path),
                          file=str(path)) from None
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

    def numbers(key: str, shape_text: str, width: int | None) -> np.ndarray:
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
        return arr

    h = numbers("intervals", "a list of knot intervals [s]", None)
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
    _check_robot(data, n, bad)
    _check_constraints(data, n, bad)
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
    if data.get("obstacles") is not None:
        from ..config import _obstacles, _Reader

        try:
            _obstacles(_Reader(path), data["obstacles"])
        except ConfigError as err:
            raise ConfigError(err.message, err.value, field=err.field, file=str(path)) from None
    return data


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
    for key in ("tip", "plane"):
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
    if "planar" in desc and not isinstance(desc["planar"], bool):
        raise bad("robot", "robot.planar: expected true or false")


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
    from ..robot import RobotModel

    urdf = Path(desc["urdf"])
    kwargs = dict(joints=desc.get("joints"), tip=desc.get("tip"),
                  tip_offset=desc.get("tip_offset"), payload=desc.get("payload", 0.0),
                  locked=desc.get("locked") or None, locked_units="user",
                  plane=desc.get("plane"), gravity=desc.get("gravity"),
                  require_planar=bool(desc.get("planar", True)))
    if desc.get("scara_dat") or urdf.suffix.upper() == ".DAT":
        from ..robot.scara_dat import read_scara_dat

        robot = RobotModel(urdf, urdf_xml=read_scara_dat(urdf).urdf(),
                           payload=kwargs["payload"], tip_offset=kwargs["tip_offset"],
                           plane=kwargs["plane"], gravity=kwargs["gravity"])
    else:
        robot = RobotModel(urdf, **kwargs)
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

        attach_obstacles(robot, data["obstacles"])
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
        The columns of :meth:`PlanResult.sample`, plus ``knot_times`` [s], ``joint_knots`` (n, J)
        [deg], ``cartesian_knots`` (n, 2) [m], ``limits`` (the result's ``constraints``) and
        ``robot`` (the model, or None).
    """
    names, units = result_joints(data)
    knots = to_si(np.asarray(data["joint_knots_deg"], dtype=float), "position", units)
    h = np.asarray(data["intervals"], dtype=float)
    sp = JointSpline.fit(knots, h)
    if robot is None:
        try:
            robot = robot_from_result(data)
        except ConfigError as err:
            if err.field in ("joint_names", "joint_units"):  # the file contradicts itself
                raise
            warnings.warn(f"torques and tip acceleration left out: the result's robot cannot be "
                          f"rebuilt ({err.message})", RobopathWarning, stacklevel=2)
            robot = None
        except RobopathError as err:  # plots still work without torques: say why they are missing
            warnings.warn(f"torques and tip acceleration left out: the result's robot cannot be "
                          f"rebuilt ({err.message})", RobopathWarning, stacklevel=2)
            robot = None
    cols = sample_spline(sp, per_span, robot, units)
    if robot is not None and getattr(robot, "clearance_model", None) is not None:
        cols["clearance"] = robot.clearance_model.distances(sp(cols["time"]))
    cols["knot_times"] = sp.times
    cols["joint_knots"] = to_user(knots, "position", units)
    cols["joint_names"], cols["joint_units"] = names, units
    cols["cartesian_knots"] = np.asarray(data["cartesian_knots"], dtype=float)
    cols["limits"] = data.get("constraints", {})
    cols["robot"] = robot
    cols["spline"] = sp
    return cols


def curve_from_result(data: dict[str, Any]):
    """The designed curve of a result, rebuilt from its kind and control points, or None.

    None for explicit knots (``curve = "knots"``) and when the curve cannot be rebuilt. The curve
    is accepted only if it reproduces the result's Cartesian knots; the B-spline order is taken
    from ``path.order`` when the result records it, else orders 4, 3, 2, 5, ... are tried.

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
        orders = ([int(given)] if given else []) + [4, 3, 2] + list(range(5, len(pts) + 1))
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
