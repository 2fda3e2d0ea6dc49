"""The optimisers by name: each minimises T = sum(h) over the knot intervals.

A method is a function ``run(evaluator, h0, lower, settings) -> Outcome`` registered under its
name with :func:`register`, in a module of this package (the package imports every module it
holds, so a new optimiser is one new module: docs/architecture.md); :func:`method_names` lists
them in their ``rank`` (configs, the command line and the planner read them there), and
``settings`` is a :class:`~robopath.optimize.settings.Settings`. The evaluator is a
:class:`~robopath.constraints.ConstraintEvaluator` (the optimisers' own sampling); the planner
re-checks the outcome independently.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .. import interrupt as _interrupt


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
_RANKS: dict[str, int] = {}


def register(name: str, rank: int = 100) -> Callable[[Method], Method]:
    """Decorator: register an optimiser under ``name`` (``optimizer.method``); ``rank`` orders
    the names in lists and messages (the thesis's method first)."""
    _RANKS[name] = rank

    def deco(fn: Method) -> Method:
        @functools.wraps(fn)
        def run(evaluator, *args, **kwargs) -> Outcome:
            # The progress display says which method runs (the hybrid's, auto's, in turn).
            _interrupt.doing(method=name, knots=len(evaluator.knots))
            return fn(evaluator, *args, **kwargs)

        _REGISTRY[name] = run
        return run
    return deco


def get(name: str) -> Method:
    """The optimiser registered as ``name`` (KeyError if none)."""
    return _REGISTRY[name]


def method_names() -> tuple[str, ...]:
    """The registered names, by rank."""
    return tuple(sorted(_REGISTRY, key=lambda n: (_RANKS.get(n, 100), n)))
