"""Constraints on a joint trajectory (thesis §4.3): a module per family, a registry, the evaluator.

Every module of this package other than the machinery below is a constraint family: a
:class:`~robopath.constraints.family.Family` subclass decorated with
:func:`~robopath.constraints.family.register`. The package imports each of them, so a new
constraint is one new module here and nothing else (docs/architecture.md). The families come
in table order (their ``order``): position, velocity, acceleration, jerk (exact), torque, ...,
tip acceleration, tip speed, clearance (sampled).

Importing this package is light (NumPy only): the family modules and the limits load at once,
the evaluator (SciPy's LAPACK through :mod:`robopath.spline`) on first use of its names.
"""

from __future__ import annotations

import importlib
import pkgutil
from typing import Any

from .family import Family, constraint_names, families, family, register
from .limits import Limits, interval_lower_bounds, limit_scale

#: The modules of this package that are not constraint families.
MACHINERY = ("family", "limits", "evaluator", "values")

for _module in sorted(m.name for m in pkgutil.iter_modules(__path__)):
    if _module not in MACHINERY:
        importlib.import_module(f".{_module}", __name__)   # registers its family

#: Every constraint's name, in table order (from the registry, as the package loads).
CONSTRAINTS = constraint_names()

_LAZY = {"ConstraintEvaluator": "evaluator", "ConstraintValues": "values",
         "Evaluation": "values"}

__all__ = ["CONSTRAINTS", "MACHINERY", "ConstraintEvaluator", "ConstraintValues", "Evaluation",
           "Limits", "interval_lower_bounds", "limit_scale", "Family", "families", "family",
           "register"]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
