"""Config files (TOML): reading and validating the contract's keys, in user units.

The user-facing units are the thesis's (SCARA.DAT): metres, degrees, seconds, newton-metres,
kilograms, deg/s, deg/s^2, deg/s^3, m/s^2; or, with the top-level ``unit_system = "si"``, SI:
radians, rad/s, rad/s^2, rad/s^3 for revolute joints and for every angle (orientations,
obstacles' ``rpy``), the rest unchanged. :func:`load_config` checks every key, type and shape
and raises one :class:`~robopath.exceptions.ConfigError` naming the file and field; the values stay
as written, in the config's unit system (:attr:`Config.unit_system`), in :class:`Config` and are
converted to SI by the planner.

Paths inside a config are relative to the config file.
"""

from __future__ import annotations

import difflib
import tomllib
from dataclasses import Field, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from .config_reader import MAX_SAMPLES, MAX_TITLE, ConfigReader
from .curves import CURVE_KINDS, curve_class
from .exceptions import ConfigError
from .obstacles import SHAPES as OBSTACLE_SHAPES, SIZE_TEXT
from .constraints.family import ByFamily, families as _families
from .optimize import METHODS
from .optimize.settings import OPTION_NAMES, Settings
from .robot import erd, memory
from .units import UNIT_SYSTEMS
from .waypoints import read_points_file

__all__ = ["Config", "RobotConfig", "PathConfig", "LimitsConfig", "OptimizerConfig",
           "EvaluationConfig", "load_config", "config_from_dict", "config_keys",
           "fixed_knots_refusal", "CURVES",
           "METHODS", "ConfigReader", "validate_obstacles", "parse_obstacles"]


#: Curves through Cartesian points in the arm's plane (from robopath.curves).
CARTESIAN_CURVES = CURVE_KINDS
#: Every ``path.curve``: the Cartesian ones and joint-space knots.
CURVES = CARTESIAN_CURVES + ("joints",)
ELBOWS = ("auto", "positive", "negative")
#: The ``[limits]`` entries given per planned joint (the registry's per-joint families).
JOINT_LIMITS = tuple(f.name for f in _families() if f.limit_kind == "pairs")

_KEYS: dict[str, set[str]] = {
    "": {"title", "unit_system", "robot", "path", "limits", "optimizer", "evaluation",
         "obstacles"},
    "obstacles": {"shape", "size", "position", "rpy", "name"},
    "robot": {"urdf", "scara_dat", "joints", "tip", "tip_offset", "locked", "payload", "elbow",
              "plane", "gravity"},
    "path": {"curve", "points", "points_file", "samples", "order", "orientation", "boundary",
             "max_deviation"},
    "limits": {"from_urdf"},           # and every constraint family's name (config_keys)
    "optimizer": set(OPTION_NAMES),
    "evaluation": {"samples_per_span", "recheck_samples_per_span"},
}


def fixed_knots_refusal(curve: str) -> str | None:
    """Why ``path.max_deviation`` cannot choose the knots of ``curve`` (a joint path, or a kind
    whose points are its knots), or None where it can."""
    if curve != "joints" and not curve_class(curve).fixed_knots:
        return None
    chosen = [k for k in CURVE_KINDS if not curve_class(k).fixed_knots]
    return (f"curve = \"{curve}\" fixes its own knots; max_deviation chooses knots on a "
            f"{', '.join(chosen[:-1])} or {chosen[-1]} curve")


def config_keys(section: str) -> set[str]:
    """The keys a config section takes (``""``: the top level); ``limits``: every registered
    constraint family's name (:mod:`robopath.constraints.family`) and ``from_urdf``; an
    unknown section: none."""
    keys = set(_KEYS.get(section, ()))
    if section == "limits":
        keys |= {f.name for f in _families()}
    return keys


@dataclass
class RobotConfig:
    """``[robot]``: the arm.

    Attributes:
        urdf: URDF file (absolute, resolved against the config's folder; for "erd:NAME",
            example-robot-data's file of that robot: :mod:`robopath.robot.erd`).
        scara_dat: the thesis's data file instead of a URDF (absolute).
        joints: the planned joints, root to tip; None: every movable joint for
            ``curve = "joints"``, else the first two movable joints.
        tip: tip frame; None: the chain's last frame.
        tip_offset: offset of the tip point in the tip frame [m].
        locked: positions of the other movable joints [m or deg].
        payload: point mass at the tip [kg]; None: not given (0, or SCARA.DAT's m3). An
            explicit 0 always wins.
        elbow: sign of the second planned joint at the first knot: positive | negative |
            auto (the branch that fits the position limits, positive where both fit).
        plane: the arm's plane by two world axes ("xy", "xz", "x-z"...); None: automatic.
        gravity: gravity in the world frame [m/s^2]; None: (0, 0, -9.81).
    """

    urdf: Path | None = None
    scara_dat: Path | None = None
    joints: list[str] | None = None
    tip: str | None = None
    tip_offset: list[float] | None = None
    locked: dict[str, float] = field(default_factory=dict)
    payload: float | None = None
    elbow: str = "auto"
    plane: str | None = None
    gravity: list[float] | None = None


@dataclass
class PathConfig:
    """``[path]``: the Cartesian curve.

    Attributes:
        curve: bezier | bspline | parabolic | knots | joints.
        points: control points (or the knots themselves) [m]; for "joints" the joint knots,
            one column per planned joint [deg or m].
        points_file: for "joints": the CSV or NPY file the knots were read from
            (:mod:`robopath.waypoints`), resolved; None: given as ``points``.
        points_header: that CSV's header (the planned joints' names, checked by the
            planner); None for NPY or ``points``.
        samples: Cartesian knots generated on the curve.
        order: B-spline order k.
        orientation: the tip's orientation for 3+ planned joints: "free" | "tangent" | a
            constant angle [deg] | one angle per control point [deg]; None: not given ("free").
        boundary: "clamped" (zero end velocity, the thesis) | "rest" (zero end velocity and
            acceleration: two virtual knots in the first and last spans).
        max_deviation: the largest distance the timed tip may stray from the designed curve
            [m]: the knots are then chosen (:mod:`robopath.knots`) instead of ``samples``
            fixed ones; None: the fixed knots.
    """

    curve: str = "bezier"
    points: list[list[float]] = field(default_factory=list)
    points_file: str | None = None
    points_header: list[str] | None = None
    samples: int = 9
    order: int = 4
    orientation: str | float | list[float] | None = None
    boundary: str = "clamped"
    max_deviation: float | None = None


#: The largest robot.tip_offset coordinate accepted [m] (a tool longer than a building is a typo).
MAX_TIP_OFFSET = 100.0
#: The most ``[[obstacles]]`` a config (or a result file) may give; those out of the arm's
#: reach cost next to nothing (:mod:`robopath.robot.collision`), each within it a distance
#: query per sample.
MAX_OBSTACLES = 10000

#: The smallest path.max_deviation accepted [m] (the knots' own accuracy is 1e-9 m).
MIN_DEVIATION = 1e-7


class LimitsConfig(ByFamily):
    """``[limits]`` in user units, one entry per constraint family; None = not constrained.

    The entries are the registered families' (:mod:`robopath.constraints.family`): for a
    per-joint family (position [deg], velocity [deg/s], acceleration [deg/s^2], jerk
    [deg/s^3], torque [N m]; m, m/s, ..., N for prismatic joints) a list of ``(lower, upper)``
    or None per joint; for a tip family one number (tip_acceleration [m/s^2], tip_speed
    [m/s], clearance [m]: None there means 0, no contact, when there are obstacles). Read and
    set them as attributes (``cfg.limits.acceleration``) or items.

    Args:
        from_urdf: fill position, velocity and torque limits not given here from the URDF.
        **entries: user-unit entries by family name.

    Raises:
        TypeError: a name that is no registered family.
    """

    def __init__(self, from_urdf: bool = False, **entries: Any) -> None:
        object.__setattr__(self, "_values", {f.name: None for f in _families()})
        self.from_urdf = from_urdf
        for name, value in entries.items():
            setattr(self, name, value)

    def __setattr__(self, name: str, value: Any) -> None:
        if name == "from_urdf":
            object.__setattr__(self, name, value)
        elif name in self._values:
            self._values[name] = value
        else:
            raise self._unknown(name)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, LimitsConfig) and other._values == self._values and \
            other.from_urdf == self.from_urdf

    def __getstate__(self) -> dict[str, Any]:
        return {"values": dict(self._values), "from_urdf": self.from_urdf}

    def __setstate__(self, state: dict[str, Any]) -> None:
        known = {f.name for f in _families()}
        unknown = sorted(set(state["values"]) - known)
        if unknown:                 # never drop a limit on the way to a worker
            raise self._unknown(unknown[0])
        object.__setattr__(self, "_values", dict(state["values"]))
        object.__setattr__(self, "from_urdf", state["from_urdf"])

    def __repr__(self) -> str:
        given = ", ".join(f"{k}={v!r}" for k, v in self._values.items() if v is not None)
        return f"LimitsConfig({given}{', ' if given else ''}from_urdf={self.from_urdf})"

    def copy(self) -> "LimitsConfig":
        """A copy (the entries' lists are shared: they are replaced, never changed in place)."""
        return LimitsConfig(self.from_urdf, **self._values)


#: ``[optimizer]``: the plan's options, one :class:`~robopath.optimize.settings.Settings` (its
#: fields are the table's keys and its defaults the table's; each is read as its field says).
OptimizerConfig = Settings


@dataclass
class EvaluationConfig:
    """``[evaluation]``: sampling of torque and tip acceleration.

    Attributes:
        samples_per_span: points per knot interval in the optimiser's evaluation.
        recheck_samples_per_span: points per interval in the independent re-check.
    """

    samples_per_span: int = 16
    recheck_samples_per_span: int = 64


@dataclass
class Config:
    """A whole config.

    Attributes:
        source: the config file (None when built from a dict).
        title: a name for reports.
        unit_system: ``"deg"`` (the thesis's units) or ``"si"``: the units of every angular
            value in the config (joint values and limits of revolute joints, orientations,
            obstacles' ``rpy``) and of the result's tables, CSV, plots and arrays
            (:data:`robopath.units.UNIT_SYSTEMS`).
        robot: ``[robot]``.
        path: ``[path]``.
        limits: ``[limits]``.
        optimizer: ``[optimizer]``.
        evaluation: ``[evaluation]``.
    """

    source: Path | None
    title: str
    robot: RobotConfig
    path: PathConfig
    limits: LimitsConfig
    optimizer: OptimizerConfig
    evaluation: EvaluationConfig
    obstacles: list[dict[str, Any]] = field(default_factory=list)
    unit_system: str = "deg"

    @property
    def system(self) -> str:
        """The :mod:`robopath.units` system of the config's values (``"user"`` or ``"si"``)."""
        return "si" if self.unit_system == "si" else "user"

    def with_overrides(self, **changes: Any) -> "Config":
        """A copy with some fields of the sections replaced: ``with_overrides(curve="bspline")``."""
        cfg = replace(self, robot=replace(self.robot), path=replace(self.path),
                      limits=self.limits.copy(), optimizer=replace(self.optimizer),
                      evaluation=replace(self.evaluation))
        for key, value in changes.items():
            for section in (cfg.path, cfg.optimizer, cfg.robot, cfg.limits, cfg.evaluation):
                if hasattr(section, key):
                    setattr(section, key, value)
                    break
            else:
                raise KeyError(key)
        return cfg


def check_keys(rd: ConfigReader, section: str, table: dict[str, Any]) -> None:
    """Refuse a key of ``table`` that ``section`` does not have, suggesting the closest."""
    valid = config_keys(section)
    for key in table:
        if key not in valid:
            name = f"{section}.{key}" if section else key
            close = difflib.get_close_matches(key, sorted(valid), n=1, cutoff=0.5)
            hint = f"; did you mean {close[0]!r}?" if close else \
                f"; valid keys: {', '.join(sorted(valid))}"
            raise rd.fail(name, f"unknown key{hint}", key)


def _table(reader: ConfigReader, data: dict[str, Any], key: str) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise reader.fail(key, f"expected a [{key}] table, got {value!r}", value)
    check_keys(reader, key, value)
    return value


def config_from_dict(data: dict[str, Any], source: str | Path | None = None) -> Config:
    """Validate a parsed config.

    Args:
        data: the TOML document as a dict.
        source: the file it came from (for messages and relative paths).

    Returns:
        The config, in user units.

    Raises:
        ConfigError: naming the file and field.
    """
    file = None if source is None else Path(source).resolve()
    rd = ConfigReader(file)
    check_keys(rd, "", data)
    title = data.get("title", file.stem if file else "robopath")
    title = rd.string("title", title)
    if len(title) > MAX_TITLE:
        raise rd.fail("title", f"{len(title)} characters (at most {MAX_TITLE})", title[:40])
    unit_system = rd.string("unit_system", data["unit_system"], UNIT_SYSTEMS) \
        if "unit_system" in data else "deg"
    rd.angle = "rad" if unit_system == "si" else "deg"

    rt = _table(rd, data, "robot")
    robot = RobotConfig()
    if "urdf" in rt and memory.is_memory(rt["urdf"]):   # a model from memory (rp.plan(model=))
        memory.urdf_text(rt["urdf"])
        robot.urdf = Path(rt["urdf"])
    elif "urdf" in rt:  # a path, or an example-robot-data robot by name ("erd:NAME")
        robot.urdf = erd.resolve(rt["urdf"], "robot.urdf", rd.file) if erd.is_erd(rt["urdf"]) \
            else rd.file_path("robot.urdf", rt["urdf"])
    if "scara_dat" in rt:
        robot.scara_dat = rd.file_path("robot.scara_dat", rt["scara_dat"])
    if robot.urdf is None and robot.scara_dat is None:
        raise rd.fail("robot.urdf", "missing: give robot.urdf (or robot.scara_dat)")
    if "joints" in rt:
        joints = rt["joints"]
        if not isinstance(joints, list) or not joints or \
                not all(isinstance(j, str) for j in joints):
            raise rd.fail("robot.joints", f"expected a list of joint names (root to tip), got "
                          f"{joints!r}", joints)
        robot.joints = list(joints)
    if "tip" in rt:
        robot.tip = rd.string("robot.tip", rt["tip"])
    if "tip_offset" in rt:
        off = rt["tip_offset"]
        if not isinstance(off, list) or len(off) != 3:
            raise rd.fail("robot.tip_offset", f"expected [x, y, z] [m], got {off!r}", off)
        robot.tip_offset = [rd.number(f"robot.tip_offset[{i}]", v) for i, v in enumerate(off)]
        if max(abs(v) for v in robot.tip_offset) > MAX_TIP_OFFSET:
            raise rd.fail("robot.tip_offset", f"{robot.tip_offset} m: each coordinate within "
                          f"{MAX_TIP_OFFSET:g} m", robot.tip_offset)
    if "locked" in rt:
        locked = rt["locked"]
        if not isinstance(locked, dict):
            raise rd.fail("robot.locked", f"expected a table of joint = position, got {locked!r}",
                          locked)
        robot.locked = {k: rd.number(f"robot.locked.{k}", v) for k, v in locked.items()}
    if "payload" in rt:
        robot.payload = rd.number("robot.payload", rt["payload"], nonnegative=True)
    if "elbow" in rt:
        robot.elbow = rd.string("robot.elbow", rt["elbow"], ELBOWS)
    if "plane" in rt:
        from .robot.plane import parse_plane

        robot.plane = rd.string("robot.plane", rt["plane"])
        try:
            parse_plane(robot.plane)
        except ValueError as err:
            raise rd.fail("robot.plane", str(err), robot.plane) from None
    if "gravity" in rt:
        grav = rt["gravity"]
        if not isinstance(grav, list) or len(grav) != 3:
            raise rd.fail("robot.gravity", f"expected [gx, gy, gz] [m/s^2], got {grav!r}", grav)
        robot.gravity = [rd.number(f"robot.gravity[{i}]", v) for i, v in enumerate(grav)]

    pt = _table(rd, data, "path")
    path = PathConfig()
    if "curve" in pt:
        path.curve = rd.string("path.curve", pt["curve"], CURVES)
    if "points_file" in pt:
        if path.curve != "joints":
            raise rd.fail("path.points_file", "reads joint waypoints: only with curve = "
                          f"\"joints\" (this path's curve is {path.curve!r})", pt["points_file"])
        if "points" in pt:
            raise rd.fail("path.points_file", "give path.points or path.points_file, not both",
                          pt["points_file"])
        file_ = rd.file_path("path.points_file", pt["points_file"])
        path.points, path.points_header = read_points_file(rd, file_)
        path.points_file = str(file_)
    elif "points" not in pt:
        raise rd.fail("path.points", "missing: give the control points [[x, y], ...] [m]" +
                      (" (or path.points_file)" if path.curve == "joints" else ""))
    else:
        path.points = rd.points("path.points", pt["points"], joints=path.curve == "joints")
    if "samples" in pt:
        path.samples = rd.integer("path.samples", pt["samples"], 2)
        if path.samples > MAX_SAMPLES:
            raise rd.fail("path.samples", f"{path.samples} knots (at most {MAX_SAMPLES})",
                          path.samples)
    if "max_deviation" in pt:
        path.max_deviation = rd.number("path.max_deviation", pt["max_deviation"], positive=True)
        if "samples" in pt:
            raise rd.fail("path.max_deviation", "give path.samples (fixed knots) or "
                          "path.max_deviation (knots chosen to hold it), not both",
                          path.max_deviation)
        refusal = fixed_knots_refusal(path.curve)
        if refusal:
            raise rd.fail("path.max_deviation", refusal, path.max_deviation)
        if path.max_deviation < MIN_DEVIATION:
            raise rd.fail("path.max_deviation", f"{path.max_deviation:g} m is below "
                          f"{MIN_DEVIATION:g} m", path.max_deviation)
    if "order" in pt:
        path.order = rd.integer("path.order", pt["order"], 2)
    if "boundary" in pt:
        path.boundary = rd.string("path.boundary", pt["boundary"], ("clamped", "rest"))
    if "orientation" in pt:
        o = pt["orientation"]
        if path.curve == "joints":
            raise rd.fail("path.orientation", "a joint-space path (curve = \"joints\") has no tip "
                          "orientation to plan", o)
        if isinstance(o, str):
            path.orientation = rd.string("path.orientation", o, ("free", "tangent"))
        elif isinstance(o, list):
            if len(o) != len(path.points):
                raise rd.fail("path.orientation", f"{len(o)} angles for {len(path.points)} "
                              "control points (give one per point, or one angle for all)", o)
            path.orientation = [rd.number(f"path.orientation[{i}]", v) for i, v in enumerate(o)]
        else:
            path.orientation = rd.number("path.orientation", o)

    lt = _table(rd, data, "limits")
    limits = LimitsConfig()
    for fam in _families():          # each family parses and validates its own entry
        if fam.name in lt:
            setattr(limits, fam.name, fam.parse_limit(rd, f"limits.{fam.name}", lt[fam.name]))
    if "from_urdf" in lt:
        limits.from_urdf = rd.boolean("limits.from_urdf", lt["from_urdf"])

    ot = _table(rd, data, "optimizer")
    opt = OptimizerConfig()
    for option in fields(OptimizerConfig):
        if option.name in ot:
            setattr(opt, option.name, _read_option(rd, option, ot[option.name]))

    et = _table(rd, data, "evaluation")
    ev = EvaluationConfig()
    if "samples_per_span" in et:
        ev.samples_per_span = rd.integer("evaluation.samples_per_span", et["samples_per_span"], 3)
        if ev.samples_per_span > 1000:
            raise rd.fail("evaluation.samples_per_span", "at most 1000", ev.samples_per_span)
    if "recheck_samples_per_span" in et:
        ev.recheck_samples_per_span = rd.integer("evaluation.recheck_samples_per_span",
                                                 et["recheck_samples_per_span"], 3)
        if ev.recheck_samples_per_span > 4000:
            raise rd.fail("evaluation.recheck_samples_per_span", "at most 4000",
                          ev.recheck_samples_per_span)
    obstacles = parse_obstacles(rd, data.get("obstacles", []))
    return Config(file, title, robot, path, limits, opt, ev, obstacles, unit_system)


def validate_obstacles(value: Any, file: str | Path | None = None) -> list[dict[str, Any]]:
    """Validate an ``[[obstacles]]`` list as a config's (a result JSON's ``obstacles`` too).

    Args:
        value: the obstacle tables: shape, size [m], position [m], rpy [deg], name.
        file: the file they came from, named in the messages.

    Returns:
        The obstacles, completed (``rpy`` and ``name`` default to zeros and None).

    Raises:
        ConfigError: naming the file and the field (``obstacles[1].size``).
    """
    return parse_obstacles(ConfigReader(None if file is None else Path(file)), value)


def parse_obstacles(rd: ConfigReader, value: Any) -> list[dict[str, Any]]:
    """Validate ``[[obstacles]]``: shape, size [m], position [m], rpy [deg], name."""
    if not isinstance(value, list):
        raise rd.fail("obstacles", f"expected [[obstacles]] tables, got {value!r}", value)
    if len(value) > MAX_OBSTACLES:
        raise rd.fail("obstacles", f"{len(value)} obstacles (at most {MAX_OBSTACLES})",
                      len(value))
    out = []
    names = set()
    for i, ob in enumerate(value):
        key = f"obstacles[{i}]"
        if not isinstance(ob, dict):
            raise rd.fail(key, f"expected a table with shape, size and position, got {ob!r}", ob)
        for k in ob:
            if k not in _KEYS["obstacles"]:
                close = difflib.get_close_matches(k, sorted(_KEYS["obstacles"]), n=1, cutoff=0.5)
                hint = f"; did you mean {close[0]!r}?" if close else \
                    f"; valid keys: {', '.join(sorted(_KEYS['obstacles']))}"
                raise rd.fail(f"{key}.{k}", f"unknown key{hint}", k)
        for k in ("shape", "size", "position"):
            if k not in ob:
                raise rd.fail(f"{key}.{k}", "missing", None)
        shape = rd.string(f"{key}.shape", ob["shape"], tuple(OBSTACLE_SHAPES))
        size = ob["size"]
        count, what = OBSTACLE_SHAPES[shape], SIZE_TEXT[shape]
        if not isinstance(size, list) or len(size) != count:
            raise rd.fail(f"{key}.size", f"a {shape} takes {what} [m], got {size!r}", size)
        size = [rd.number(f"{key}.size[{j}]", v, positive=True) for j, v in enumerate(size)]
        pos = ob["position"]
        if not isinstance(pos, list) or len(pos) != 3:
            raise rd.fail(f"{key}.position", f"expected [x, y, z] [m], got {pos!r}", pos)
        pos = [rd.number(f"{key}.position[{j}]", v) for j, v in enumerate(pos)]
        rpy = ob.get("rpy", [0.0, 0.0, 0.0])
        if not isinstance(rpy, list) or len(rpy) != 3:
            raise rd.fail(f"{key}.rpy", f"expected [roll, pitch, yaw] [{rd.angle}], got {rpy!r}",
                          rpy)
        rpy = [rd.number(f"{key}.rpy[{j}]", v) for j, v in enumerate(rpy)]
        name = rd.string(f"{key}.name", ob["name"]) if "name" in ob else None
        if name is not None:
            if not name.strip():
                raise rd.fail(f"{key}.name", "must not be empty", name)
            if name in names:
                raise rd.fail(f"{key}.name", f"{name!r} names another obstacle too", name)
            names.add(name)
        out.append({"shape": shape, "size": size, "position": pos, "rpy": rpy, "name": name})
    return out


def _read_option(rd: ConfigReader, option: Field, value: Any) -> Any:
    """Validate an ``[optimizer]`` entry as its :class:`OptimizerConfig` field's metadata says
    (:mod:`robopath.optimize.settings`)."""
    name, check = f"optimizer.{option.name}", option.metadata
    kind = check["kind"]
    if kind == "method":
        return rd.string(name, value, METHODS)
    if kind == "intervals":
        return parse_initial(value, rd, name)
    if kind == "boolean":
        return rd.boolean(name, value)
    if kind == "number":
        number = rd.number(name, value, positive=check.get("positive", False))
        if "at_least" in check and number < check["at_least"]:
            raise rd.fail(name, f"must be >= {check['at_least']:g} ({check['why']}), got "
                          f"{number:g}", number)
        return number
    if kind == "integer":
        whole = rd.integer(name, value, check["minimum"])
        if "maximum" in check and whole > check["maximum"]:
            raise rd.fail(name, f"at most {check['maximum']}", whole)
        return whole
    raise TypeError(f"{name}: no reader for an option of kind {kind!r}")


def parse_initial(value: Any, reader: ConfigReader | None = None,
                  name: str = "optimizer.initial") -> float | list[float]:
    """Validate an initial-interval setting: one positive number or a list of them [s]."""
    rd = reader or ConfigReader(None)
    if isinstance(value, list):
        if not value:
            raise rd.fail(name, "expected a number or a non-empty list of intervals [s]", value)
        return [rd.number(f"{name}[{i}]", v, positive=True) for i, v in enumerate(value)]
    return rd.number(name, value, positive=True)


def load_config(path: str | Path) -> Config:
    """Read and validate a TOML config.

    Args:
        path: the config file.

    Returns:
        The config.

    Raises:
        ConfigError: missing file, TOML syntax error (with its line), or any invalid field.
    """
    path = Path(path)
    return config_from_dict(read_config_file(path), path)


def read_config_file(path: str | Path) -> dict[str, Any]:
    """A config file's TOML as a dict, not yet validated (the file and syntax errors of
    :func:`load_config`).

    Raises:
        ConfigError: missing or unreadable file, or a TOML syntax error (with its line).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"config file not found: {path}", str(path), file=str(path)) from None
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path}: cannot read the config ({err})", str(path),
                          file=str(path)) from None
    return read_toml_text(text, path)


def read_toml_text(text: str, path: Path) -> dict[str, Any]:
    """Parse TOML text from ``path``: a UTF-8 byte-order mark is accepted (and said nothing
    about); syntax errors and absurd nesting are one :class:`ConfigError` naming the file.

    Raises:
        ConfigError: not TOML, or nested deeper than Python can parse.
    """
    if text.startswith("\ufeff"):
        text = text[1:]
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{path}: TOML syntax error: {err}", str(err), file=str(path)) from None
    except RecursionError:
        raise ConfigError(f"{path}: the TOML is nested too deeply to read", None,
                          file=str(path)) from None
