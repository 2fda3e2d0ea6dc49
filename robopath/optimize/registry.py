"""The optimisers by name: each minimises T = sum(h) over the knot intervals.

A method is a function ``run(evaluator, h0, lower, settings) -> Outcome`` registered under its
name with :func:`register`; the names and their order are
:data:`robopath.optimize.settings.METHODS` (configs, the command line and the planner read them
there), and ``settings`` is a :class:`~robopath.optimize.settings.Settings`. The evaluator is a
:class:`~robopath.constraints.ConstraintEvaluator` (the optimisers' own sampling); the planner
re-checks the outcome independently.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .settings import METHODS

__all__ = ["Outcome", "register", "get", "method_names"]


@dataclass
class Outcome:
    """What a method returns.

    Attributes:
        h: the best intervals found [s] (the start where nothing better was found).
        feasible: whether the method's own evaluation finds ``h`` feasible.
        cycles, evaluations, escapes, iterations: counts (None where not applicable).
        start_feasible: whether the initial intervals were feasible.
        hooke_jeeves_total: T reached by the pattern search [s], for the hybrid.
        message: why it stopped.
    """

    h: np.ndarray
    feasible: bool = True
    cycles: int | None = None
    evaluations: int | None = None
    escapes: int | None = None
    iterations: int | None = None
    start_feasible: bool | None = None
    hooke_jeeves_total: float | None = None
    message: str = ""
    extra: dict = field(default_factory=dict)


Method = Callable[..., Outcome]
_REGISTRY: dict[str, Method] = {}


def register(name: str) -> Callable[[Method], Method]:
    """Decorator: register an optimiser under ``name``, one of
    :data:`~robopath.optimize.settings.METHODS` (ValueError for another)."""
    if name not in METHODS:
        raise ValueError(f"{name!r} is not in robopath.optimize.settings.METHODS")

    def deco(fn: Method) -> Method:
        _REGISTRY[name] = fn
        return fn
    return deco


def get(name: str) -> Method:
    """The optimiser registered as ``name`` (KeyError if none)."""
    return _REGISTRY[name]


def method_names() -> tuple[str, ...]:
    """The registered names, in :data:`~robopath.optimize.settings.METHODS`' order."""
    return tuple(n for n in METHODS if n in _REGISTRY)
