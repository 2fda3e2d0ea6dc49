"""The plan's options and their defaults, in one place: the ``[optimizer]`` table.

:class:`Settings` is the single source of the options: the config's ``[optimizer]`` table
(:class:`robopath.config.OptimizerConfig` is this class; its keys are the fields, each read as
its field's :attr:`dataclasses.Field.metadata` says), the keywords of
:func:`robopath.planner.plan` and :func:`robopath.plan`, and what the optimisers receive.
The optimisers' names are the registry's (:func:`robopath.optimize.registry.method_names`).

Pure Python (no NumPy, no SciPy): the config reads it without loading the optimisers' libraries.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field, fields
from typing import Any

from ..exceptions import OptimizerError

__all__ = ["Settings", "OPTION_NAMES", "check_option"]

def _option(default: Any, kind: str, **check: Any) -> Any:
    """A field of :class:`Settings`: its default, how a config value is read (``kind``:
    ``method``, ``intervals``, ``number``, ``integer`` or ``boolean``) and its range
    (``positive``; ``minimum``, ``maximum`` for integers; ``at_least`` with ``why`` for
    numbers)."""
    return field(default=default, metadata={"kind": kind, **check})


@dataclass
class Settings:
    """The plan's options (the ``[optimizer]`` table), with their defaults.

    Attributes:
        method: auto (the default: SLSQP on short paths, IPOPT on long ones, see
            :mod:`robopath.optimize.auto`) | hooke-jeeves (the thesis's) | slsqp | ipopt |
            hooke-jeeves+slsqp.
        initial: initial interval(s) [s]: one value for every interval, or one per interval.
        step: Hooke-Jeeves initial step [s] (None: a tenth of each initial interval).
        tolerance: Hooke-Jeeves final step [s].
        acceleration: Hooke-Jeeves pattern acceleration factor a >= 1 (eq. 4.1).
        escape: use the escape algorithm (§4.2.2.1).
        max_evaluations: Hooke-Jeeves' evaluation budget (None: 20000 x max(1, intervals / 8),
            so the thesis's 8-interval runs keep 20000 and longer paths get more; the planner
            gives the optimisers the number).
        goal: the goal on T for goal programming [s]: the pattern search stops improving once
            T <= goal (None: as short as it can).
        starts: multi-start count: the initial intervals, then starts - 1 random variations of
            them (seeded by ``seed``); the best result is kept.
        seed: the random seed of the extra starts.
        time_limit: the optimisation's wall-time budget [s] (None: none): a run still going
            then stops with status ``"budget"`` and the best feasible point it has found; it
            bounds each optimiser run, and a plan's knot-selection rounds and starts together.
        feasibility_time_limit: the time the optimisers of one problem (a knot-selection
            round, a start) may search for a first feasible point [s]: a search that has found
            none by then stops (status ``"budget"``) and the plan is infeasible, its violated
            limits listed (exit 3). Off once a feasible point is found.
    """

    method: str = _option("auto", "method")
    initial: float | list[float] = _option(7.0, "intervals")
    step: float | None = _option(None, "number", positive=True)
    tolerance: float = _option(1e-3, "number", positive=True)
    acceleration: float = _option(1.0, "number", at_least=1.0, why="eq. 4.1")
    escape: bool = _option(True, "boolean")
    max_evaluations: int | None = _option(None, "integer", minimum=1, maximum=10 ** 8)
    goal: float | None = _option(None, "number", positive=True)
    starts: int = _option(1, "integer", minimum=1, maximum=1000)
    seed: int = _option(0, "integer", minimum=0)
    time_limit: float | None = _option(None, "number", positive=True)
    feasibility_time_limit: float = _option(60.0, "number", positive=True)


#: The options' names, in the table's order (the config's keys, the planner's keywords).
OPTION_NAMES: tuple[str, ...] = tuple(f.name for f in fields(Settings))
_FIELDS = {f.name: f for f in fields(Settings)}


def check_option(name: str, value: Any) -> None:
    """Refuse a value given to the planner directly that the config would refuse by its range
    (the types are the caller's: NumPy numbers are taken, and a value that is no number is
    left to the optimiser). None (not given) always passes.

    Args:
        name: the option (a :class:`Settings` field).
        value: its value.

    Raises:
        OptimizerError: ``optimizer.<name>: <why>``, the config's words (``must be >= 1, got 0``).
    """
    if value is None:
        return
    check = _FIELDS[name].metadata
    kind = check["kind"]
    why = None
    if kind == "method":
        from .registry import method_names      # filled when the package loaded

        if value not in method_names():
            why = f"{value!r} is not one of {', '.join(method_names())}"
    elif not isinstance(value, numbers.Real) or isinstance(value, bool):
        pass
    elif kind == "integer":
        if value < check["minimum"]:
            why = f"must be >= {check['minimum']}, got {value}"
        elif "maximum" in check and value > check["maximum"]:
            why = f"at most {check['maximum']}"
    elif kind == "number":
        if check.get("positive") and value <= 0:
            why = f"must be > 0, got {value:g}"
        elif "at_least" in check and value < check["at_least"]:
            why = f"must be >= {check['at_least']:g} ({check['why']}), got {value:g}"
    if why is not None:
        raise OptimizerError(f"optimizer.{name}: {why}", value)
