"""The optimisers by name: each minimises T = sum(h) over the knot intervals.

A method is a function ``run(evaluator, h0, lower, settings) -> Outcome`` registered under its
name with :func:`register`; configs, the command line and the planner read the names from
:data:`METHODS`. The evaluator is a :class:`~robopath.constraints.ConstraintEvaluator` (the
optimisers' own sampling); the planner re-checks the outcome independently.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

__all__ = ["Settings", "Outcome", "register", "get", "method_names"]


@dataclass(frozen=True)
class Settings:
    """Optimiser settings (the ``[optimizer]`` table).

    Attributes:
        step: Hooke-Jeeves initial step [s] (None: a tenth of each initial interval).
        tolerance: Hooke-Jeeves final step [s].
        acceleration: Hooke-Jeeves pattern acceleration factor (>= 1).
        escape: use the escape algorithm.
        max_evaluations: evaluation budget.
        goal: the goal on T [s] (goal programming), or None.
    """

    step: float | None = None
    tolerance: float = 1e-3
    acceleration: float = 1.0
    escape: bool = True
    max_evaluations: int = 20000
    goal: float | None = None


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
_REGISTRY: dict[str, tuple[int, Method]] = {}


def register(name: str, rank: int = 100) -> Callable[[Method], Method]:
    """Decorator: register an optimiser under ``name`` (``rank`` orders :func:`method_names`)."""
    def deco(fn: Method) -> Method:
        _REGISTRY[name] = (rank, fn)
        return fn
    return deco


def get(name: str) -> Method:
    """The optimiser registered as ``name`` (KeyError if none)."""
    return _REGISTRY[name][1]


def method_names() -> tuple[str, ...]:
    """The registered names, by rank (the thesis's method first)."""
    return tuple(sorted(_REGISTRY, key=lambda n: (_REGISTRY[n][0], n)))
