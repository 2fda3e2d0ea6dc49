"""Reading a config's values: the checks that name the file and the field in every message.

Shared by the config reader (:mod:`robopath.config`), the joint-path files
(:mod:`robopath.waypoints`) and the SCARA.DAT reader of the planner.
"""

from __future__ import annotations

import difflib
import math
import re
from pathlib import Path
from typing import Any

from .exceptions import ConfigError

__all__ = ["ConfigReader", "MAX_TITLE", "MAX_SAMPLES", "MAX_POINTS", "PLAIN_NUMBER"]

#: A number as text where robopath reads text (command-line options, CSV cells): plain
#: decimals only, no "1_0", "nan", "inf", "true" or other digits than 0-9.
PLAIN_NUMBER = re.compile(r"[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?")

#: Bounds on sizes a user gives (beyond them robopath would only exhaust memory or the screen).
MAX_TITLE, MAX_SAMPLES, MAX_POINTS = 200, 5000, 10000


class ConfigReader:
    """Validation helpers that name the file and field in every message."""

    def __init__(self, file: Path | None, angle: str = "deg") -> None:
        self.file = file
        #: The unit of angles in its messages: ``"deg"``, or ``"rad"`` under
        #: ``unit_system = "si"``.
        self.angle = angle

    def fail(self, field_name: str, message: str, value: Any = None) -> ConfigError:
        where = f"{self.file}: " if self.file else ""
        return ConfigError(f"{where}{field_name}: {message}", value, field=field_name,
                           file=None if self.file is None else str(self.file))

    def number(self, name: str, value: Any, *, positive: bool = False,
               nonnegative: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(name, f"expected a number, got {value!r}", value)
        value = float(value)
        if not math.isfinite(value):
            raise self.fail(name, f"must be finite, got {value}", value)
        if positive and value <= 0:
            raise self.fail(name, f"must be > 0, got {value:g}", value)
        if nonnegative and value < 0:
            raise self.fail(name, f"must be >= 0, got {value:g}", value)
        return value

    def integer(self, name: str, value: Any, minimum: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(name, f"expected a whole number, got {value!r}", value)
        if value < minimum:
            raise self.fail(name, f"must be >= {minimum}, got {value}", value)
        return value

    def string(self, name: str, value: Any, choices: tuple[str, ...] | None = None) -> str:
        if not isinstance(value, str):
            raise self.fail(name, f"expected a string, got {value!r}", value)
        if choices is not None and value not in choices:
            close = difflib.get_close_matches(value, choices, n=1, cutoff=0.5)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise self.fail(name, f"{value!r} is not one of {', '.join(choices)}{hint}", value)
        return value

    def boolean(self, name: str, value: Any) -> bool:
        if not isinstance(value, bool):
            raise self.fail(name, f"expected true or false, got {value!r}", value)
        return value

    def file_path(self, name: str, value: Any) -> Path:
        value = self.string(name, value)
        path = Path(value)
        if not path.is_absolute() and self.file is not None:
            path = self.file.parent / path
        try:
            return path.resolve()
        except (OSError, RuntimeError) as err:  # a symlink loop
            raise self.fail(name, f"cannot resolve {value!r} ({err})", value) from None

    def points(self, name: str, value: Any, joints: bool = False) -> list[list[float]]:
        what = f"joint knots, one row per knot [{self.angle} or m]" if joints else \
            "[x, y] points [m]"
        if not isinstance(value, list) or not value:
            raise self.fail(name, f"expected a list of {what}, got {value!r}", value)
        if len(value) > MAX_POINTS:
            raise self.fail(name, f"{len(value)} points (at most {MAX_POINTS})", len(value))
        out = []
        width = None
        for i, p in enumerate(value):
            if joints:
                if not isinstance(p, list) or not p:
                    raise self.fail(f"{name}[{i}]", "expected a row of joint values "
                                    f"[{self.angle} or m], got {p!r}", p)
                if width is not None and len(p) != width:
                    raise self.fail(f"{name}[{i}]", f"{len(p)} joint values, but knot 1 has "
                                    f"{width}", p)
                width = len(p)
            elif not isinstance(p, list) or len(p) != 2:
                raise self.fail(f"{name}[{i}]", f"expected an [x, y] pair [m], got {p!r}", p)
            out.append([self.number(f"{name}[{i}][{j}]" if joints else f"{name}[{i}]", c)
                        for j, c in enumerate(p)])
        return out

    def joint_limits(self, name: str, value: Any, family: Any
                     ) -> list[tuple[float, float] | None]:
        """A ``[[lower, upper], ...]`` entry, one pair (or [] for none) per planned joint;
        each pair passes ``family``'s :meth:`~robopath.constraints.family.Family.limit_problem`
        (lower below upper; zero inside where the family needs it)."""
        shape = "[[lower, upper], [lower, upper], ...] (one pair per planned joint)"
        if not isinstance(value, list) or not value:
            raise self.fail(name, f"expected {shape}, got {value!r}", value)
        out: list[tuple[float, float] | None] = []
        for j, pair in enumerate(value):
            label = f"{name}[{j}]"
            if pair == []:
                out.append(None)
                continue
            if not isinstance(pair, list) or len(pair) != 2:
                raise self.fail(label, f"expected [lower, upper] for joint {j + 1}, got {pair!r}",
                                pair)
            lower, upper = (self.number(label, v) for v in pair)
            problem = family.limit_problem(lower, upper)
            if problem:
                raise self.fail(label, problem, pair)
            out.append((lower, upper))
        return out
