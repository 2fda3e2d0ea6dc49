"""The registry of a result's files (:mod:`robopath.output.exports`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

__all__ = ["ResultFile", "register", "result_files"]


@dataclass(frozen=True)
class ResultFile:
    """One file of a result.

    Attributes:
        name: its name in the output folder.
        rank: its place in the writing order.
        write: ``(result, target, robot) -> str | bytes``, the file's content.
    """

    name: str
    rank: int
    write: Callable[[Any, Path, Any], str | bytes]


_FILES: dict[str, ResultFile] = {}


def register(name: str, rank: int = 100) -> Callable:
    """Decorator: register a writer ``(result, target, robot) -> str | bytes`` as file ``name``."""
    def deco(fn: Callable[[Any, Path, Any], str | bytes]) -> Callable:
        _FILES[name] = ResultFile(name, rank, fn)
        return fn
    return deco


def result_files() -> list[ResultFile]:
    """Every registered file, in writing order."""
    return sorted(_FILES.values(), key=lambda f: (f.rank, f.name))
