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
import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .. import interrupt as _interrupt


__all__ = ["Outcome", "register", "get", "method_names", "STATUSES", "run_record", "run_entry"]

#: ``optimizer.status``: the optimiser met its own convergence test; it ran out of a budget
#: (iterations, evaluations or ``optimizer.time_limit``: the best point found, not a proven
#: optimum); it failed (the solver's reason in ``message``); or the run was interrupted.
STATUSES = ("converged", "budget", "failed", "interrupted")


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
        status: one of :data:`STATUSES`, of the run that produced ``h``.
        runs: the other runs of a composite method (the pattern search before SLSQP, a
            fallback), each :func:`run_record`, in order.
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
    status: str = "converged"
    runs: list = field(default_factory=list)


def run_entry(method: str, status: str, total_time: float | None, message: str,
              **more) -> dict:
    """One run of a composite optimisation, for ``optimizer.runs``: its method, status,
    T [s] (None where infeasible), message and any ``more`` fields (a round, a start)."""
    return {**more, "method": method, "status": status, "total_time": total_time,
            "message": message}


def run_record(method: str, outcome: Outcome, **more) -> dict:
    """:func:`run_entry` of an :class:`Outcome`."""
    total = float(np.sum(outcome.h)) if outcome.feasible else None
    return run_entry(method, outcome.status, total, outcome.message, **more)


Method = Callable[..., Outcome]
_REGISTRY: dict[str, Method] = {}
_RANKS: dict[str, int] = {}


def register(name: str, rank: int = 100) -> Callable[[Method], Method]:
    """Decorator: register an optimiser under ``name`` (``optimizer.method``); ``rank`` orders
    the names in lists and messages (the thesis's method first)."""
    _RANKS[name] = rank

    def deco(fn: Method) -> Method:
        @functools.wraps(fn)
        def run(evaluator, h0, lower, settings, **kwargs) -> Outcome:
            # The progress display says which method runs (the hybrid's, auto's, in turn).
            _interrupt.doing(method=name, knots=len(evaluator.knots))
            # Enforced inside the run: its own budget, or (inf) the plan's that enclose it.
            own = getattr(settings, "time_limit", None)
            with _interrupt.time_limit(math.inf if own is None else own) as limit:
                try:
                    out = fn(evaluator, h0, lower, settings, **kwargs)
                except _interrupt.TimeLimitReached:
                    if limit is None:     # pragma: no cover - raised only under a limit
                        raise
                    out = _out_of_time(limit, np.maximum(np.asarray(h0, dtype=float), lower))
            if out.status not in STATUSES:   # pragma: no cover - a method's own bug
                raise ValueError(f"optimizer {name}: status {out.status!r} not in {STATUSES}")
            return out

        _REGISTRY[name] = run
        return run
    return deco


def _out_of_time(limit, start: np.ndarray) -> Outcome:
    """The outcome of a run stopped by ``optimizer.time_limit`` (or
    ``optimizer.feasibility_time_limit``): the best feasible point reported within it, or
    (none) the start, infeasible."""
    seconds = limit.reached_by().label
    if limit.best is not None:
        return Outcome(np.asarray(limit.best, dtype=float), True, status="budget",
                       evaluations=limit.evaluations,
                       message=f"stopped: {seconds} reached; the best feasible point found by "
                               "then (not a proven optimum)")
    return Outcome(start, False, status="budget", evaluations=limit.evaluations,
                   message=f"stopped: {seconds} reached before a feasible point was found")


def get(name: str) -> Method:
    """The optimiser registered as ``name`` (KeyError if none)."""
    return _REGISTRY[name]


def method_names() -> tuple[str, ...]:
    """The registered names, by rank."""
    return tuple(sorted(_REGISTRY, key=lambda n: (_RANKS.get(n, 100), n)))
