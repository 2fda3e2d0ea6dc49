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

from .registry import ResultFile, register, result_files

__all__ = ["ResultFile", "register", "result_files"]


for _module in sorted(m.name for m in pkgutil.iter_modules(__path__)):
    if _module != "registry":
        importlib.import_module(f".{_module}", __name__)     # registers its file
