"""Joint paths from files: ``path.points_file`` for ``curve = "joints"``.

A motion planner's or a CAD tool's output is a list of joint waypoints. robopath reads them
from

* a CSV file whose first line is exactly the planned joints' names (the planner checks them
  against the robot: :func:`check_header`), then one row of numbers per waypoint, or
* an NPY array (NumPy's ``.npy``), one row per waypoint and one column per planned joint, in
  planned-joint order,

in the config's units (degrees for revolute joints and metres for prismatic ones, or SI under
``unit_system = "si"``), at most :data:`~robopath.config_reader.MAX_POINTS` rows. Messages
number the waypoints from 1 (row 1 is the first after a CSV's header) and give the file's line.
Blank lines are skipped.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Sequence

from .config_reader import MAX_POINTS, PLAIN_NUMBER, ConfigReader
from .exceptions import ConfigError

__all__ = ["read_points_file", "check_header"]

FIELD = "path.points_file"


def read_points_file(rd: ConfigReader, path: Path) -> tuple[list[list[float]], list[str] | None]:
    """The waypoints of a CSV or NPY file, and the CSV's header (None for NPY).

    Args:
        rd: the config's reader (its file names every message).
        path: the file (resolved).

    Raises:
        ConfigError: a missing or unreadable file, another suffix, a bad header or value, rows
            of different lengths, none or more than :data:`MAX_POINTS` rows.
    """
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".npy"):
        raise rd.fail(FIELD, f"{path.name}: expected a .csv or .npy file", str(path))
    if not path.is_file():
        raise rd.fail(FIELD, f"{path} is not a file", str(path))
    try:
        rows, header = (_read_csv(rd, path) if suffix == ".csv" else (_read_npy(rd, path), None))
    except OSError as err:
        raise rd.fail(FIELD, f"cannot read {path} ({err.strerror or err})", str(path)) from None
    if not rows:
        raise rd.fail(FIELD, f"{path.name}: no waypoints", str(path))
    return rows, header


def _read_csv(rd: ConfigReader, path: Path) -> tuple[list[list[float]], list[str]]:
    rows: list[list[float]] = []
    header: list[str] | None = None
    with open(path, newline="", encoding="utf-8-sig") as f:
        try:
            reader = csv.reader(f)
            for record in reader:
                line = reader.line_num
                if not any(cell.strip() for cell in record):
                    continue
                if header is None:
                    header = [cell.strip() for cell in record]
                    _header_problem(rd, path, header)
                    continue
                row = len(rows) + 1
                if len(rows) >= MAX_POINTS:
                    raise rd.fail(FIELD, f"{path.name}: more than {MAX_POINTS} waypoints "
                                  f"(row {row}, line {line})", row)
                if len(record) != len(header):
                    raise rd.fail(FIELD, f"{path.name} row {row} (line {line}): {len(record)} "
                                  f"values, but the header names {len(header)} joints", row)
                rows.append([_number(rd, path, cell, row, line, name)
                             for cell, name in zip(record, header)])
        except UnicodeDecodeError:
            raise rd.fail(FIELD, f"{path.name}: not a UTF-8 text file", str(path)) from None
        except csv.Error as err:
            raise rd.fail(FIELD, f"{path.name}: not a CSV file ({err})", str(path)) from None
    if header is None:
        raise rd.fail(FIELD, f"{path.name}: empty (expected a header of the planned joints' "
                      "names, then one row per waypoint)", str(path))
    return rows, header


def _header_problem(rd: ConfigReader, path: Path, header: list[str]) -> None:
    for k, name in enumerate(header, start=1):
        if not name:
            raise rd.fail(FIELD, f"{path.name}: header column {k} is empty (expected the "
                          "planned joints' names)", header)
        try:
            float(name)
        except ValueError:
            continue
        raise rd.fail(FIELD, f"{path.name}: the first line is {','.join(header)!r}: expected a "
                      "header of the planned joints' names before the waypoints", header)
    if len(set(header)) != len(header):
        twice = next(n for n in header if header.count(n) > 1)
        raise rd.fail(FIELD, f"{path.name}: header names joint {twice!r} twice", header)


def _number(rd: ConfigReader, path: Path, cell: str, row: int, line: int, name: str) -> float:
    value = float(cell) if PLAIN_NUMBER.fullmatch(cell.strip()) else math.nan
    if not math.isfinite(value):
        raise rd.fail(FIELD, f"{path.name} row {row} (line {line}), joint {name!r}: "
                      f"{cell.strip()!r} is not a finite number", cell)
    return value


def _read_npy(rd: ConfigReader, path: Path) -> list[list[float]]:
    import numpy as np

    try:
        array = np.load(path, mmap_mode="r", allow_pickle=False)
    except (ValueError, EOFError) as err:   # an object array, not an NPY file, empty
        raise rd.fail(FIELD, f"{path.name}: not a numeric NPY array ({str(err) or 'empty'})",
                      str(path)) from None
    if array.ndim != 2 or array.shape[1] == 0:
        raise rd.fail(FIELD, f"{path.name}: an array of shape {array.shape}; expected one row "
                      "per waypoint and one column per planned joint", list(array.shape))
    if array.shape[0] > MAX_POINTS:
        raise rd.fail(FIELD, f"{path.name}: {array.shape[0]} waypoints (at most {MAX_POINTS})",
                      array.shape[0])
    if array.dtype.kind not in "iuf":
        raise rd.fail(FIELD, f"{path.name}: an array of {array.dtype} values; expected numbers",
                      str(array.dtype))
    values = np.asarray(array, dtype=float)
    bad = np.argwhere(~np.isfinite(values))
    if len(bad):
        row, col = (int(i) for i in bad[0])
        raise rd.fail(FIELD, f"{path.name} row {row + 1}, column {col + 1}: {values[row, col]} "
                      "is not a finite number", row + 1)
    return values.tolist()


def check_header(header: Sequence[str] | None, joint_names: Sequence[str], where: str,
                 file: str) -> None:
    """Refuse a CSV whose header is not exactly the planned joints' names, in order.

    Args:
        header: the CSV's header (None: an NPY file, whose columns are in planned-joint
            order by definition).
        joint_names: the planned joints.
        where: the config file (for the message).
        file: the points file's name.

    Raises:
        ConfigError: naming the missing, unknown or misplaced joints.
    """
    if header is None or list(header) == list(joint_names):
        return
    expected = ",".join(joint_names)
    unknown = [n for n in header if n not in joint_names]
    missing = [n for n in joint_names if n not in header]
    if unknown or missing:
        what = "; ".join(([f"not planned: {', '.join(unknown)}"] if unknown else []) +
                         ([f"missing: {', '.join(missing)}"] if missing else []))
    else:
        what = "the columns are in another order"
    raise ConfigError(f"{where}: {FIELD}: {file}: the header must be exactly the planned "
                      f"joints' names, in order: {expected} ({what})", list(header), field=FIELD)
