"""``robopath sweep``: design studies over many variants of one config, locally or on Dask.

A sweep file (TOML)::

    base = "example1_bezier.toml"     # a config, relative to the sweep file
    mode = "grid"                     # grid: every combination of the axes; zip: side by side
    title = "payload and motor"       # optional

    [[axis]]
    key = "robot.payload"             # any config key; an element by 0-based index:
    values = [0.0, 1.0, 2.0]          #   "path.points[2][0]", "limits.torque[1]"
    [[axis]]
    key = "limits.torque[1][1]"
    range = [6.0, 10.0, 2.0]          # start, stop (included when on the step), step
    [[axis]]
    key = "path.points[2][1]"
    random = {low = 0.7, high = 0.9, count = 4, seed = 1}

A whole value may be swept too (``key = "robot.urdf"`` with other URDFs, paths relative to the
sweep file, or example-robot-data's robots by name, ``"erd:NAME"``; ``key = "path.curve"``
with curve names). Every case is validated before any runs
(a bad key, an empty axis or a value of the wrong type is exit 2 naming the axis).

Each case is identified by its resolved config (a hash of it, with absolute paths): its result
goes to ``DIR/cases/<id>/result.json`` and its row to ``DIR/cases/<id>/row.json`` (written last:
a case is finished when its row exists). A re-run skips finished cases (failed ones only with
``retry_failed``), so a sweep interrupted by Ctrl-C or a lost worker resumes where it stopped.
``DIR/sweep.csv`` (and ``sweep.parquet`` when pyarrow is installed) holds one row per case: the
axis values, total_time, feasible, binding, path_deviation, clearance, seconds, the result file
and the error message of a failed case.
"""

from __future__ import annotations

import copy
import csv
import hashlib
import io
import json
import marshal
import math
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from .exceptions import ConfigError, RobopathError, WorkerLostError
from .interrupt import Terminated
from .robot import erd

__all__ = ["Axis", "Sweep", "SweepCase", "SweepReport", "load_sweep", "run_sweep", "run_case",
           "COLUMNS"]

#: The columns of sweep.csv after the axes.
COLUMNS = ("total_time", "feasible", "binding", "path_deviation", "clearance", "seconds",
           "result", "error")
_PATH_KEYS = {"robot.urdf", "robot.scara_dat", "path.points_file"}
#: The keys that name the robot's own files (a sweep over one checks each case's robot).
_ROBOT_FILE_KEYS = {"robot.urdf", "robot.scara_dat"}
#: The config's file names: (section, key).
_FILE_KEYS = (("robot", "urdf"), ("robot", "scara_dat"), ("path", "points_file"))
_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")


@dataclass(frozen=True)
class Axis:
    """One swept key.

    Attributes:
        key: the config key (``path.points[2][0]``).
        values: its values, in order.
        index: the axis's 0-based position in the sweep file.
    """

    key: str
    values: tuple
    index: int

    @property
    def label(self) -> str:
        """How messages name it: ``axis 1 (robot.payload)``."""
        return f"axis {self.index + 1} ({self.key})"

    def unit(self, joint_units: Sequence[str] | None = None, joints_curve: bool = False,
             unit_system: str = "deg") -> str | None:
        """The unit of this axis's values (:func:`robopath.config_units.key_unit`)."""
        from .config_units import key_unit

        return key_unit(self.key, joint_units, joints_curve, unit_system)

    def axis_label(self, joint_units: Sequence[str] | None = None,
                   joints_curve: bool = False, unit_system: str = "deg") -> str:
        """``robot.payload [kg]`` (the key alone where there is no unit)."""
        unit = self.unit(joint_units, joints_curve, unit_system)
        return self.key if not unit else f"{self.key} [{unit}]"

    def covers(self, field: str | None) -> bool:
        """Whether an error's ``field`` is this axis's key, inside it or above it."""
        return bool(field) and (field == self.key or field.startswith(self.key) or
                                self.key.startswith(field))


def _case_text(axes: list[Axis], values) -> str:
    """A case as messages show it: ``robot.payload = 1.0, path.points[2][1] = 0.8``."""
    return ", ".join(f"{a.key} = {v!r}" for a, v in zip(axes, values))


@dataclass
class SweepCase:
    """One variant: the axis values and the resolved config data."""

    values: tuple
    data: dict[str, Any]
    id: str


@dataclass
class Sweep:
    """A validated sweep file.

    Attributes:
        path: the sweep file.
        base: the base config file.
        mode: ``grid`` or ``zip``.
        axes: the axes.
        cases: every case, validated.
        title: a name for figures.
    """

    path: Path
    base: Path
    mode: str
    axes: list[Axis]
    cases: list[SweepCase]
    title: str


@dataclass
class SweepReport:
    """What a sweep did.

    Attributes:
        rows: one dict per case, in case order.
        ran: how many cases ran now (the others were finished before).
        seconds: wall time [s].
        interrupted: stopped (Ctrl-C, SIGTERM, a lost worker) before every case ran.
        terminated: stopped by SIGTERM.
        lost: why a worker was lost, if one was.
        files: the files written (csv, parquet, figures).
    """

    rows: list[dict[str, Any]]
    ran: int
    seconds: float
    interrupted: bool = False
    files: list[Path] = field(default_factory=list)
    terminated: bool = False
    lost: str | None = None

    def failed_lines(self, sweep: "Sweep", shown: int = 20) -> list[str]:
        """The cases that failed with an error, for stderr (empty: none did): a heading, then
        one ``  - key = value, ...: error`` line each (the first ``shown``)."""
        failed = [(case, r) for case, r in zip(sweep.cases, self.rows)
                  if r is not None and r.get("error")]
        if not failed:
            return []
        lines = [f"robopath: {len(failed)} of {len(sweep.cases)} cases failed with an error:"]
        for case, r in failed[:shown]:
            error = " ".join(str(r["error"]).split())
            lines.append(f"  - {_case_text(sweep.axes, case.values)}: {error}")
        if len(failed) > shown:
            lines.append(f"  ... and {len(failed) - shown} more (sweep.csv, column error)")
        return lines


# ------------------------------------------------------------------------------ the file
def _tokens(key: str) -> list[str | int]:
    out: list[str | int] = []
    pos = 0
    for part in key.split("."):
        if not part:
            raise ValueError("an empty part")
        matched = 0
        for m in _TOKEN.finditer(part):
            if m.start() != matched:
                raise ValueError(f"cannot read {part!r}")
            out.append(m.group(1) if m.group(1) is not None else int(m.group(2)))
            matched = m.end()
        if matched != len(part) or isinstance(out[pos], int):
            raise ValueError(f"cannot read {part!r}")
        pos = len(out)
    return out


def _set(data: dict[str, Any], tokens: list[str | int], value: Any, axis: Axis) -> None:
    """Set ``data[tokens...] = value``: dict keys may be new, list indices must exist."""
    from .config import config_keys

    node: Any = data
    section = ""
    for k, tok in enumerate(tokens[:-1]):
        nxt = tokens[k + 1]
        if isinstance(tok, str):
            if not isinstance(node, dict):
                raise ConfigError(f"{axis.label}: {tok!r} is not a table here", axis.key)
            if k == 0 and tok not in config_keys(""):
                valid = ", ".join(sorted(config_keys("")))
                raise ConfigError(f"{axis.label}: unknown config section {tok!r} (valid: "
                                  f"{valid})", axis.key, field=axis.key)
            section = tok if k == 0 else section
            if tok not in node:
                if isinstance(nxt, int):
                    raise ConfigError(f"{axis.label}: the base config has no {tok!r} list to "
                                      "index", axis.key, field=axis.key)
                node[tok] = {}
            node = node[tok]
        else:
            if not isinstance(node, list) or tok >= len(node):
                size = len(node) if isinstance(node, list) else 0
                raise ConfigError(f"{axis.label}: index {tok} is out of range (the base config "
                                  f"has {size} there)", axis.key, field=axis.key)
            node = node[tok]
    last = tokens[-1]
    if isinstance(last, str):
        if not isinstance(node, dict):
            raise ConfigError(f"{axis.label}: {last!r} is not a table here", axis.key)
        section = section if len(tokens) > 1 else ""
        valid = config_keys(section)
        if len(tokens) == 2 and last not in valid:
            raise ConfigError(f"{axis.label}: unknown key {last!r} in [{section}] (valid: "
                              f"{', '.join(sorted(valid))})", axis.key, field=axis.key)
        node[last] = value
    else:
        if not isinstance(node, list) or last >= len(node):
            size = len(node) if isinstance(node, list) else 0
            raise ConfigError(f"{axis.label}: index {last} is out of range (the base config has "
                              f"{size} there)", axis.key, field=axis.key)
        node[last] = value


def _put(data: dict[str, Any], tokens: list[str | int], value: Any) -> bool:
    """:func:`_set` without its checks, on a path known to be valid (False: it is not here)."""
    node: Any = data
    try:
        for tok in tokens[:-1]:
            node = node.setdefault(tok, {}) if isinstance(tok, str) else node[tok]
        if isinstance(tokens[-1], str) and not isinstance(node, dict) or \
                isinstance(tokens[-1], int) and not isinstance(node, list):
            return False
        node[tokens[-1]] = value
    except (KeyError, IndexError, TypeError, AttributeError):
        return False
    return True


def _axis_values(rd_fail: Callable[..., ConfigError], i: int, entry: Any) -> tuple:
    if not isinstance(entry, dict):
        raise rd_fail(f"axis {i + 1}", f"expected a table with key and values, got {entry!r}")
    key = entry.get("key")
    if not isinstance(key, str) or not key:
        raise rd_fail(f"axis {i + 1}", "key: missing (a config key such as robot.payload)")
    label = f"axis {i + 1} ({key})"
    given = [k for k in ("values", "range", "random") if k in entry]
    unknown = set(entry) - {"key", "values", "range", "random"}
    if unknown:
        raise rd_fail(label, f"unknown field {sorted(unknown)[0]!r} (valid: key, values, range, "
                      "random)")
    if len(given) != 1:
        raise rd_fail(label, "give exactly one of values, range, random")
    kind = given[0]
    spec = entry[kind]
    if kind == "values":
        if not isinstance(spec, list) or not spec:
            raise rd_fail(label, "values: expected a non-empty list")
        return tuple(spec)

    def number(x: Any, what: str) -> float:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise rd_fail(label, f"{what}: expected a finite number, got {x!r}")
        return float(x)

    if kind == "range":
        if not isinstance(spec, list) or len(spec) != 3:
            raise rd_fail(label, "range: expected [start, stop, step]")
        start, stop, step = (number(x, "range") for x in spec)
        if step <= 0 or stop < start:
            raise rd_fail(label, f"range: expected start <= stop and step > 0, got {spec}")
        count = int(math.floor((stop - start) / step + 1e-9)) + 1
        if count > 100000:
            raise rd_fail(label, f"range: {count} values (at most 100000)")
        return tuple(float(f"{start + k * step:.12g}") for k in range(count))
    if not isinstance(spec, dict) or set(spec) - {"low", "high", "count", "seed"} or \
            not {"low", "high", "count"} <= set(spec):
        raise rd_fail(label, "random: expected {low, high, count, seed}")
    low, high = number(spec["low"], "random.low"), number(spec["high"], "random.high")
    count, seed = spec["count"], spec.get("seed", 0)
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= 100000:
        raise rd_fail(label, f"random.count: expected a whole number 1..100000, got {count!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise rd_fail(label, f"random.seed: expected a whole number >= 0, got {seed!r}")
    if high < low:
        raise rd_fail(label, f"random: low {low:g} must not exceed high {high:g}")
    rng = np.random.default_rng(seed)
    return tuple(float(v) for v in rng.uniform(low, high, count))


def _absolute(data: dict[str, Any], folder: Path) -> None:
    """Make the config's file paths absolute (relative to ``folder``)."""
    for section, key in _FILE_KEYS:
        table = data.get(section)
        if not isinstance(table, dict):
            continue
        if key == "urdf" and erd.is_erd(table.get(key)):  # example-robot-data's file
            table[key] = str(erd.resolve(table[key]))
        elif isinstance(table.get(key), str) and not Path(table[key]).is_absolute():
            table[key] = str((folder / table[key]).resolve())


def file_digest(path: str | Path) -> str | None:
    """The SHA-256 (hex) of a file's contents, or None when it cannot be read."""
    digest = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                digest.update(chunk)
    except OSError:
        return None
    return digest.hexdigest()


def case_id(data: dict[str, Any], digests: dict[str, str | None] | None = None) -> str:
    """The id of a resolved config: the first 16 hex digits of the SHA-256 of its canonical
    JSON and of the contents of the files it names (``robot.urdf``, ``robot.scara_dat``,
    ``path.points_file``), so that a file edited in place makes new cases (a re-run plans
    them again).

    Args:
        data: the case's config (absolute file paths).
        digests: a cache of :func:`file_digest` by path (many cases share one URDF).
    """
    digests = {} if digests is None else digests
    files = {}
    for section, key in _FILE_KEYS:
        table = data.get(section)
        name = table.get(key) if isinstance(table, dict) else None
        if isinstance(name, str) and name:
            if name not in digests:
                digests[name] = file_digest(name)
            files[key] = digests[name]
    text = json.dumps({"config": data, "files": files}, sort_keys=True, separators=(",", ":"),
                      default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


#: The most cases a sweep may have (checked before any case is built).
MAX_CASES = 100000
#: Up to this many cases, every case's config is validated before the first runs; above it,
#: every value of every axis once (grid: the others at their first values; zip: the first case
#: holding it), and each combination in its own case (an invalid one is that case's error
#: row): 100 000 cases load in seconds.
CHECK_EVERY_CASE = 1000


def load_sweep(path: str | Path, max_cases: int = MAX_CASES) -> Sweep:
    """Read and validate a sweep file and its cases' configs (:data:`CHECK_EVERY_CASE`).

    Raises:
        ConfigError: naming the file and the axis (or field) at fault.
    """
    from .config import config_from_dict, load_config

    path = Path(path)
    from .config import read_toml_text

    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"sweep file not found: {path}", str(path), file=str(path)) from None
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path}: cannot read the sweep file ({err})", str(path),
                          file=str(path)) from None
    doc = read_toml_text(text, path)

    def fail(where: str, message: str) -> ConfigError:
        return ConfigError(f"{path}: {where}: {message}", where, field=where, file=str(path))

    unknown = set(doc) - {"base", "mode", "axis", "title"}
    if unknown:
        raise fail(sorted(unknown)[0], "unknown key (valid: base, mode, title, [[axis]])")
    if not isinstance(doc.get("base"), str):
        raise fail("base", "missing: the config to vary, relative to the sweep file")
    try:
        base = (path.parent / doc["base"]).resolve()
    except (OSError, RuntimeError) as err:
        raise fail("base", f"cannot resolve {doc['base']!r} ({err})") from None
    base_config = load_config(base)  # the base must be valid itself
    mode = doc.get("mode", "grid")
    if mode not in ("grid", "zip"):
        raise fail("mode", f"{mode!r} is not grid or zip")
    entries = doc.get("axis")
    if not isinstance(entries, list) or not entries:
        raise fail("axis", "missing: give at least one [[axis]] with key and values")
    axes = []
    for i, entry in enumerate(entries):
        values = _axis_values(fail, i, entry)
        key = entry["key"]
        try:
            _tokens(key)
        except ValueError as err:
            raise fail(f"axis {i + 1} ({key})", f"not a config key ({err})") from None
        if key in _PATH_KEYS:
            try:
                values = tuple(str(erd.resolve(v, key)) if key == "robot.urdf" and erd.is_erd(v)
                               else str((path.parent / v).resolve()) if isinstance(v, str) else v
                               for v in values)
            except ConfigError as err:  # an unknown example-robot-data robot
                raise fail(f"axis {i + 1} ({key})", err.message) from None
        axes.append(Axis(key, values, i))
    if mode == "zip" and len({len(a.values) for a in axes}) > 1:
        sizes = ", ".join(f"{a.label}: {len(a.values)}" for a in axes)
        raise fail("mode", f"zip needs axes of equal length ({sizes})")
    count = len(axes[0].values) if mode == "zip" else int(np.prod([len(a.values) for a in axes]))
    if count > max_cases:
        raise fail("axis", f"{count} cases (at most {max_cases})")
    base_data = read_toml_text(base.read_text(encoding="utf-8"), base)
    _absolute(base_data, base.parent)
    combos = list(zip(*(a.values for a in axes))) if mode == "zip" else \
        list(__import__("itertools").product(*(a.values for a in axes)))
    cases = []
    digests: dict[str, str | None] = {}
    robots: dict[tuple, None] = {}
    frozen = marshal.dumps(base_data)    # a deep copy per case, ten times faster than deepcopy

    tokens = [_tokens(a.key) for a in axes]

    checked = [False]     # _set's checks passed once: the others take the same paths

    def case_data(values: tuple) -> dict[str, Any]:
        data = marshal.loads(frozen)
        for axis, toks, value in zip(axes, tokens, values):
            value = value if isinstance(value, (int, float, str)) else copy.deepcopy(value)
            if checked[0] and _put(data, toks, value):
                continue
            try:
                _set(data, toks, value, axis)
            except ConfigError as err:
                raise ConfigError(f"{path}: {err.message}", err.value, field=axis.key,
                                  file=str(path)) from None
        checked[0] = True
        return data

    def validate(values: tuple, data: dict[str, Any], varied: Axis | None = None) -> None:
        try:
            config = config_from_dict(data, base)
        except ConfigError as err:
            axis = varied if varied is not None and varied.covers(err.field) else \
                next((a for a in axes if a.covers(err.field)), None)
            where = axis.label if axis else "a case"
            raise ConfigError(f"{path}: {where}: the case {_case_text(axes, values)} is not a "
                              "valid config: "
                              f"{err.message}", values, field=axis.key if axis else None,
                              file=str(path)) from None
        if not any(a.key in _ROBOT_FILE_KEYS for a in axes):   # the base robot, every case
            _check_robot(config, axes, values, robots, path)

    robots: dict[tuple, None] = {}
    if count > CHECK_EVERY_CASE and mode == "grid":  # each axis value once, with the other
        first = combos[0]                             # axes at their first values: a real case
        for a in axes:
            for value in dict.fromkeys(json.dumps(v, sort_keys=True) for v in a.values):
                values = tuple(json.loads(value) if b is a else first[b.index] for b in axes)
                validate(values, case_data(values), a)
    elif count > CHECK_EVERY_CASE:   # zip: the first case in which each value appears
        firsts: dict[int, Axis] = {}
        for a in axes:
            seen: set[str] = set()
            for k, v in enumerate(a.values):
                text = json.dumps(v, sort_keys=True)
                if text not in seen:
                    seen.add(text)
                    firsts.setdefault(k, a)
        for k, a in sorted(firsts.items()):
            validate(combos[k], case_data(combos[k]), a)
    cases = []
    digests: dict[str, str | None] = {}
    for values in combos:
        data = case_data(values)
        if count <= CHECK_EVERY_CASE:
            validate(values, data)
        cases.append(SweepCase(tuple(values), data, case_id(data, digests)))
    return Sweep(path, base, mode, axes, cases, str(doc.get("title") or base_config.title))


def _check_robot(config, axes: list[Axis], values: tuple, seen: dict[tuple, None],
                 path: Path) -> None:
    """Build each distinct robot of the sweep on the base's URDF or SCARA.DAT once (with its
    planned, locked and tip names, its plane): keys that do not fit it
    (``robot.locked.joint9``) are a bad sweep file before any case runs, not a sweep of failed
    cases. (A sweep over ``robot.urdf`` plans each file in its case: a broken one is that case's
    error, retried with ``--retry-failed`` once fixed.)"""
    rc = config.robot
    key = (str(rc.urdf), str(rc.scara_dat), tuple(rc.joints or ()), rc.tip,
           tuple(sorted(rc.locked.items())), str(rc.plane), tuple(rc.tip_offset or ()),
           str(rc.gravity), config.path.curve == "joints")
    if key in seen:
        return
    seen[key] = None
    from .planner import robot_from_config

    try:
        robot_from_config(config)
    except RobopathError as err:
        robot_axes = [a for a in axes if a.key.startswith("robot.")]
        axis = next((a for a in robot_axes if a.covers(getattr(err, "field", None))),
                    robot_axes[0] if robot_axes else None)
        where = axis.label if axis else "base"
        raise ConfigError(f"{path}: {where}: the case {_case_text(axes, values)} does not fit "
                          "its robot: "
                          f"{err.message}", values, field=axis.key if axis else "base",
                          file=str(path)) from None


# ------------------------------------------------------------------------------ one case
def run_case(data: dict[str, Any], source: str, target: str | None = None) -> dict[str, Any]:
    """Plan one case (in a worker): its row, and its result JSON text under ``"_result"``
    (with ``target``, the file it will be written to: portable like a plan's, with the URDF's
    relative path and SHA-256, so that a later edit of the URDF is noticed).

    Errors become the row's ``error`` (never an exception): a failed case is a row.
    """
    t0 = time.perf_counter()
    row: dict[str, Any] = {k: None for k in COLUMNS}
    try:
        from .config import config_from_dict
        from .planner import build_problem, plan

        problem = build_problem(config_from_dict(data, source))
        result = plan(problem)
        d = result.to_dict()
        row.update(total_time=d["total_time"], feasible=d["feasible"],
                   binding="; ".join(d.get("binding", [])),
                   path_deviation=(d.get("path_deviation") or {}).get("max"),
                   clearance=(d.get("clearance") or {}).get("min"))
        if target is None:
            row["_result"] = result.to_json()
        else:   # as a plan's: the URDF's path relative to the file and its SHA-256
            from .output.files import portable_json

            row["_result"] = portable_json(result, Path(target))
    except RobopathError as err:
        row.update(feasible=False, error=err.message)
    except Exception as err:  # noqa: BLE001 - one case's crash is its row, never the sweep's
        row.update(feasible=False, error=f"{type(err).__name__}: {err}")
    row["seconds"] = time.perf_counter() - t0
    return row


def _lost_row(index: int, why: str) -> dict[str, Any]:  # noqa: ARG001 - run_all's on_lost
    """The row of a case whose worker died under it each time it ran (Dask's KilledWorker)."""
    row: dict[str, Any] = {k: None for k in COLUMNS}
    row.update(feasible=False, error=why)
    return row


# ------------------------------------------------------------------------------ the sweep
def _table_text(sweep: Sweep, rows: list[dict[str, Any]]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([a.key for a in sweep.axes] + list(COLUMNS))
    for case, row in zip(sweep.cases, rows):
        if row is None:
            continue
        cells = [json.dumps(v) if not isinstance(v, (int, float, str)) else v for v in case.values]
        for key in COLUMNS:
            v = row.get(key)
            cells.append("" if v is None else (f"{v:.9g}" if isinstance(v, float) else v))
        w.writerow(cells)
    return buf.getvalue()


def _write_tables(sweep: Sweep, rows: list, out: Path) -> list[Path]:
    from .output.files import write_atomic

    written = [write_atomic(out / "sweep.csv", _table_text(sweep, rows))]
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return written
    done = [(c, r) for c, r in zip(sweep.cases, rows) if r is not None]
    cols = {a.key: [str(c.values[a.index]) if not isinstance(c.values[a.index], (int, float))
                    else c.values[a.index] for c, _ in done] for a in sweep.axes}
    for key in COLUMNS:
        cols[key] = [r.get(key) for _, r in done]
    buf = io.BytesIO()
    pq.write_table(pa.table(cols), buf)
    written.append(write_atomic(out / "sweep.parquet", buf.getvalue()))
    return written


def run_sweep(sweep: Sweep, out: Path, engine: str = "local", address: str | None = None,
              jobs: int | None = None, retry_failed: bool = False, quiet: bool = False,
              on_row: Callable[[int, dict], None] | None = None) -> SweepReport:
    """Run every unfinished case of ``sweep``; write the rows, the table and the figures.

    Args:
        sweep: the sweep.
        out: the output folder.
        engine: ``local`` or ``dask`` (:mod:`robopath.executor`).
        address: a Dask scheduler (dask only).
        jobs: worker processes.
        retry_failed: run again the cases whose row has an error.
        quiet: no progress bar.
        on_row: called with (case index, row) after each row is written (tests, notebooks).

    Returns:
        The report (``interrupted`` after Ctrl-C: the finished rows are kept and written).
    """
    from .executor import open_executor, run_all
    from .output.files import write_atomic

    t0 = time.perf_counter()
    rows: list[dict[str, Any] | None] = [None] * len(sweep.cases)
    todo = []
    for i, case in enumerate(sweep.cases):
        done = out / "cases" / case.id / "row.json"
        if done.is_file():
            try:
                row = json.loads(done.read_text(encoding="utf-8"))
            except (OSError, json.JSONDecodeError):
                row = None
            if isinstance(row, dict) and (not retry_failed or not row.get("error")):
                rows[i] = row
                continue
        todo.append(i)
    progress = None
    if not quiet and todo:   # on stderr (robopath.progress), as reproduce's
        from .progress import Progress

        progress = Progress("sweep", total=len(todo))
        progress.start()
    interrupted = False
    terminated, lost = False, None
    last_table = time.perf_counter()
    try:
        with open_executor(engine, jobs, address) as executor:
            payloads = [(sweep.cases[i].data, str(sweep.base),
                         str((out / "cases" / sweep.cases[i].id / "result.json").absolute()))
                        for i in todo]
            for k, row in run_all(run_case, payloads, executor, on_lost=_lost_row):
                i = todo[k]
                case = sweep.cases[i]
                folder = out / "cases" / case.id
                text = row.pop("_result", None)
                if text is not None:
                    write_atomic(folder / "result.json", text)
                    row["result"] = str(Path("cases") / case.id / "result.json")
                row["values"] = list(case.values)
                write_atomic(folder / "row.json", json.dumps(row) + "\n")
                rows[i] = row
                if on_row is not None:
                    on_row(i, row)
                if progress is not None:
                    progress.advance(case.id)
                if time.perf_counter() - last_table > 2.0:
                    _write_tables(sweep, rows, out)
                    last_table = time.perf_counter()
    except KeyboardInterrupt as err:
        interrupted = True
        terminated = isinstance(err, Terminated)   # SIGTERM (robopath.interrupt)
    except WorkerLostError as err:  # the workers are gone: keep every finished row
        interrupted = True
        lost = err.message
    finally:
        if progress is not None:
            ran = sum(1 for i in todo if rows[i] is not None)
            progress.stop(f"{ran} of {len(todo)} cases in {time.perf_counter() - t0:.1f} s"
                          + (" (stopped)" if interrupted else ""))
    files = _write_tables(sweep, rows, out)
    if not interrupted:
        try:
            from .output.sweep_plots import plot_sweep

            files += plot_sweep(sweep, rows, out)
        except RobopathError:
            raise
    report = SweepReport([r for r in rows], sum(1 for i in todo if rows[i] is not None),
                         time.perf_counter() - t0, interrupted, files, terminated, lost)
    return report
