"""ROS 2 export: the trajectory as one ``trajectory_msgs/msg/JointTrajectory``.

Two forms, both SI (positions [rad] for revolute joints, [m] for prismatic ones, velocities,
accelerations; ``time_from_start`` [s, ns]) whatever the config's units:

- a rosbag2 folder (``plan --ros DIR``, ``r.to_rosbag(DIR)``): sqlite3 storage, one message on
  :data:`TOPIC`, written by the pure-Python ``rosbags`` library (the ``ros`` extra; no ROS
  install needed), bag metadata version :data:`BAG_VERSION` (read back here with ``rosbags``;
  by rosbag2's readers' source, every distribution since Foxy reads it: see BAG_VERSION);
- the message as the YAML that ``ros2 topic pub TOPIC trajectory_msgs/msg/JointTrajectory``
  takes (``plan --ros-yaml FILE``, ``r.to_ros_yaml()``).

The points are the knots plus a fixed rate (default :data:`RATE`, 100 Hz), merged and sorted,
the last at T exactly (the arm at rest); ``effort`` is left empty, the header's stamp zero
("start now" for a controller) and its frame empty.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import ConfigError, OutputError
from ..results import register_renderer

__all__ = ["TOPIC", "RATE", "BAG_VERSION", "MSGTYPE", "points", "write_rosbag", "ros_yaml",
           "check_targets", "write_outputs"]

#: The topic the bag's message is on.
TOPIC = "/robopath/joint_trajectory"
#: The default rate of the points besides the knots [Hz].
RATE = 100.0
#: The message type.
MSGTYPE = "trajectory_msgs/msg/JointTrajectory"
#: The rosbag2 metadata version written (rosbags writes only 8 or 9). 8, not 9: rosbag2's
#: decoders (``yaml.hpp``/``metadata_io.cpp`` on the foxy ... rolling branches) never refuse a
#: newer version and read only the keys of the versions they know, all of which version 8
#: has; version 9's QoS sequence (not a string) breaks Humble's and Iron's readers
#: (ros2/rosbag2#2013). Checked against the readers' source and by the bag's structure
#: (tests/test_trajectory.py), not by running each distribution (no ROS 2 installation here).
BAG_VERSION = 8


_NEEDS_EXTRA = ("--ros needs the 'ros' extra: .venv/bin/pip install 'robopath[ros]' "
                "(or: pip install rosbags)")


def _rate(rate: Any) -> float:
    """``rate`` as a number in (0, 10000] [Hz].

    Raises:
        ConfigError: (field ``--ros-rate``) anything else, shown as given.
    """
    try:
        value = float(rate)
    except (TypeError, ValueError):
        value = math.nan
    if not (math.isfinite(value) and 0 < value <= 1e4):
        raise ConfigError(f"--ros-rate: expected a rate in (0, 10000] Hz, got {rate!r}", rate,
                          field="--ros-rate")
    return value


def _new_bag(folder: str | Path, label: str = "") -> Path:
    """The bag's folder, which must not exist yet.

    Raises:
        OutputError: it exists (``label`` leads the message: ``"--ros: "``).
    """
    folder = Path(folder)
    if folder.exists() or folder.is_symlink():
        raise OutputError(f"{label}{folder} exists; a rosbag2 folder is written new (remove it, "
                          "or name another)", str(folder))
    return folder


def points(result: Any, rate: float = RATE) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                      np.ndarray]:
    """The message's points: times (the knots and ``k / rate``, merged) and the states there.

    Args:
        result: a :class:`~robopath.results.PlanResult`.
        rate: the points' rate besides the knots [Hz], > 0 and at most 10 kHz.

    Returns:
        ``(t, q, v, a)``: (k,) [s] and (k, J) each [SI].

    Raises:
        ConfigError: a bad rate, or more than ``sampling.MAX_ROWS`` points.
    """
    from ..sampling import MAX_ROWS, sample_times

    rate = _rate(rate)
    traj = result.trajectory
    knots = np.asarray(result.evaluation.spline.times, dtype=float)
    grid = sample_times(traj.duration, 1.0 / rate, field="--ros-rate", max_rows=MAX_ROWS)
    t = np.union1d(knots, grid)
    keep = np.concatenate([[True], np.diff(t) > 1e-9])   # a knot on the grid once
    t = t[keep]
    t[-1] = traj.duration
    s = traj.at_time(t)
    return t, s.position, s.velocity, s.acceleration


def _stamp(t: float) -> tuple[int, int]:
    """Seconds and nanoseconds of ``t`` [s] (rounded to the nanosecond)."""
    ns = int(round(t * 1e9))
    return ns // 1_000_000_000, ns % 1_000_000_000


def write_rosbag(result: Any, folder: str | Path, rate: float = RATE) -> Path:
    """Write the trajectory as a rosbag2 folder (module docstring).

    Args:
        result: a :class:`~robopath.results.PlanResult`.
        folder: the bag's folder; it must not exist (written beside it, then moved in).
        rate: the points' rate besides the knots [Hz].

    Returns:
        The folder.

    Raises:
        ConfigError: ``rosbags`` is not installed (with the command that installs it), or a
            bad rate.
        OutputError: the folder exists or cannot be written.
    """
    try:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise ConfigError(_NEEDS_EXTRA, "rosbags", field="--ros") from None
    folder = _new_bag(folder)
    t, q, v, a = points(result, rate)
    store = get_typestore(Stores.ROS2_FOXY)
    msg_t = store.types[MSGTYPE]
    point_t = store.types["trajectory_msgs/msg/JointTrajectoryPoint"]
    header_t = store.types["std_msgs/msg/Header"]
    time_t = store.types["builtin_interfaces/msg/Time"]
    duration_t = store.types["builtin_interfaces/msg/Duration"]
    pts = [point_t(positions=q[k].astype(np.float64), velocities=v[k].astype(np.float64),
                   accelerations=a[k].astype(np.float64), effort=np.zeros(0, dtype=np.float64),
                   time_from_start=duration_t(*_stamp(float(t[k])))) for k in range(len(t))]
    msg = msg_t(header=header_t(stamp=time_t(0, 0), frame_id=""),
                joint_names=list(result.joint_names), points=pts)
    data = store.serialize_cdr(msg, MSGTYPE)
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", suffix=".partial",
                                      dir=folder.parent))
    except OSError as err:
        raise OutputError(f"cannot write {folder}: {err.strerror or err}", str(folder)) from None
    bag = stage / folder.name
    try:
        with Writer(bag, version=BAG_VERSION, storage_plugin=StoragePlugin.SQLITE3) as writer:
            conn = writer.add_connection(TOPIC, MSGTYPE, typestore=store)
            writer.write(conn, 0, data)
        os.replace(bag, folder)       # the finished bag moved in whole
    except OSError as err:
        raise OutputError(f"cannot write {folder}: {err.strerror or err}", str(folder)) from None
    except Exception as err:  # noqa: BLE001 - rosbags' own errors (WriterError...)
        raise OutputError(f"cannot write {folder}: {type(err).__name__}: {err}",
                          str(folder)) from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    return folder


def check_targets(bag: str | Path | None, yaml_file: str | Path | None,
                  rate: str | float | None) -> float:
    """``plan --ros DIR --ros-yaml FILE --ros-rate HZ`` before any work: the bag's folder must
    not exist, the YAML file must be writable, the rate a number in (0, 10000] Hz, and
    ``rosbags`` installed for a bag.

    Returns:
        The rate [Hz].

    Raises:
        ConfigError, OutputError: naming the option.
    """
    from .atomic import check_writable

    value = RATE if rate is None else _rate(rate)
    if rate is not None and bag is None and yaml_file is None:
        raise ConfigError("--ros-rate: needs --ros DIR or --ros-yaml FILE", rate,
                          field="--ros-rate")
    if bag is not None:
        import importlib.util

        if importlib.util.find_spec("rosbags") is None:
            raise ConfigError(_NEEDS_EXTRA, "rosbags", field="--ros")
        bag = _new_bag(bag, "--ros: ")
        check_writable(bag.parent, None, ())
    if yaml_file is not None:
        check_writable(None, Path(yaml_file), ())
    return value


def write_outputs(result: Any, bag: str | Path | None, yaml_file: str | Path | None,
                  rate: float, quiet: bool = False) -> list[str]:
    """``plan --ros`` / ``--ros-yaml``: write them for a feasible result.

    Returns:
        The lines to print: the files written (none with ``quiet``), or why none was (an
        infeasible trajectory is never handed to a controller: a ``robopath: note:`` line).
    """
    if bag is None and yaml_file is None:
        return []
    if not result.feasible:
        return ["robopath: note: --ros/--ros-yaml not written: the trajectory is infeasible"]
    out = []
    if yaml_file is not None:
        from .atomic import write_atomic

        out.append(str(write_atomic(Path(yaml_file), ros_yaml(result, rate))))
    if bag is not None:
        out.append(str(write_rosbag(result, bag, rate)))
    return [] if quiet else out


def _numbers(values: np.ndarray) -> str:
    return "[" + ", ".join(repr(float(x)) for x in values) + "]"


def ros_yaml(result: Any, rate: float = RATE) -> str:
    """The message as ``ros2 topic pub`` takes it (YAML; module docstring).

    Args:
        result: a :class:`~robopath.results.PlanResult`.
        rate: the points' rate besides the knots [Hz].

    Returns:
        The YAML text (every float with all its digits).
    """
    t, q, v, a = points(result, rate)
    names = ", ".join("'" + n.replace("'", "''") + "'" for n in result.joint_names)
    lines = ["header:", "  stamp: {sec: 0, nanosec: 0}", "  frame_id: ''",
             f"joint_names: [{names}]", "points:"]
    for k in range(len(t)):
        sec, nsec = _stamp(float(t[k]))
        lines += [f"- positions: {_numbers(q[k])}", f"  velocities: {_numbers(v[k])}",
                  f"  accelerations: {_numbers(a[k])}", "  effort: []",
                  f"  time_from_start: {{sec: {sec}, nanosec: {nsec}}}"]
    return "\n".join(lines) + "\n"


register_renderer("rosbag", write_rosbag)
register_renderer("ros_yaml", ros_yaml)
