"""The files a result is written as beside its figures: one module per file, and a registry.

Each module of this package registers one file with :func:`register`: its name in the output
folder (``result.json``), its rank (the writing order) and a writer ``(result, target, robot) ->
str | bytes`` giving the file's content (``target``: where it will be written, for paths
relative to it; ``robot``: the model, for torques and the tip, or None).
:func:`robopath.output.files.write_result_files` writes every registered file, atomically, into
``plan --out``'s folder; the package imports every module it holds, so a new file is one new
module here (docs/architecture.md).
"""

from __future__ import annotations

import importlib
import pkgutil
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


for _module in sorted(m.name for m in pkgutil.iter_modules(__path__)):
    importlib.import_module(f".{_module}", __name__)     # registers its file
