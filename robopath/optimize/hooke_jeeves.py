"""Modified Hooke–Jeeves pattern search with goal programming (thesis section 4.2).

ROBOPATH's optimiser of the intervals ``h_i`` (Yildirim 1989, section 4.3), generic: it minimises
any ``objective(x)`` subject to constraints summarised by ``violation(x)``. As in the thesis:

* **Local exploration** (section 4.2.1): the variables are changed in rotation, one at a time, by
  ``+step`` and ``-step``; the first improvement is kept and the next variable is perturbed from
  it (classical Hooke and Jeeves 1961). Each variable's last successful direction is tried first.
* **Pattern move** (eq. 4.1): after a successful exploration from base ``b_k`` to ``b_{k+1}`` the
  temporary base ``x_t = b_{k+1} + a (b_{k+1} - b_k)`` (``a = acceleration >= 1``) is explored; if
  that gives a point better than ``b_{k+1}`` it becomes the new base and the pattern repeats, else
  the search returns to ``b_{k+1}`` and explores there. When the exploration around the base fails
  every step is multiplied by ``reduction``; the search stops when every step is below
  ``tolerance``.
* **Goal programming** (section 4.2.2): a test point is compared with the base point by priorities.
  Priority 1 is the constraints (the lower ``violation`` wins: a feasible point beats any
  infeasible one, which is the thesis's "if the test point is out of constraints, local exploration
  or pattern move is not successful"); priority 2 is the objective's deviation from its ``goal``,
  ``max(0, f - goal)`` (``f`` itself when there is no goal). An improvement must be strict, by a
  relative margin of ``1e-12``, so flat plateaus cannot make the search cycle.
* **Escape algorithm** (section 4.2.2.1): plain pattern search gets stuck on the boundary of the
  constraints away from the optimum (every axis move either violates a constraint or worsens the
  objective). When the steps fall below the tolerance at a feasible base point that is on such a
  boundary (a test point of the last exploration was infeasible, or a bound stopped it), the base
  is perturbed by ``+escape_step`` and by ``-escape_step`` along each variable ``x_i`` in turn
  (first the directions whose exploratory probe stayed feasible, then those that broke a
  constraint), and a pattern search (steps reset to ``escape_step``, no further escapes, the same
  lexicographic rule, so the perturbed point may be infeasible) is run over the *other* variables
  from there, ``x_i`` held at its perturbed value, until it finds a point strictly better than the
  base, or has halved its steps ``escape_depth`` times, or has used ``escape_evaluations``
  evaluations. When no variable escapes, the perturbation is retried at the next of
  ``escape_scales`` (default: a quarter of it). The first escape point found is adopted ("no other
  escape is done because this algorithm is only to find the approximate acceleration
  direction"): the main search restarts from it, with the steps reset to ``escape_step`` and a
  pattern move along ``escape point - old base``, and the escape algorithm runs again when it is
  stuck again, trying the variable and sign that escaped last time first. It stops when no
  variable gives an escape. Holding ``x_i`` fixed is our reading of "perturbate an escape step
  along a variable and search": a search that may move ``x_i`` too walks straight back to the
  base. Interior optima (nothing blocked) never trigger escapes.
* **Starting-point algorithm** (section 4.2.2.2): an infeasible start (``inside = 0``) is first
  moved, by exploration only (no acceleration), until a feasible point is reached
  (``inside = 1``); the constrained search then starts afresh from that point. If this search
  converges while still infeasible (the thesis's case 1) the result says so, and the caller can
  try another start.

Every distinct point is evaluated at most once, memoised on its coordinates. From an infeasible
base, ``violation`` is evaluated first (constraints before the objective). From a feasible base a
test point is accepted only if it is feasible *and* better, so its (cheap) objective is looked at
first and its (costly) constraints only when the objective is better: the same decisions as
checking the constraints first, with about half the constraint evaluations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, NamedTuple

import numpy as np

from ..exceptions import OptimizerError
from .registry import Outcome, register
from .scaling import scale_to_feasible
from .settings import Settings

__all__ = ["HookeJeevesResult", "hooke_jeeves", "run", "DEFAULT_STEP_FRACTION",
           "DEFAULT_ESCAPE_FRACTION"]

#: Default initial step of variable i: ``max(DEFAULT_STEP_FRACTION * |x0_i|, 10 * tolerance)``.
DEFAULT_STEP_FRACTION = 0.1
#: Default escape step of variable i: ``max(DEFAULT_ESCAPE_FRACTION * step_i, 10 * tolerance)``.
DEFAULT_ESCAPE_FRACTION = 0.25
#: Relative margin by which a point must beat another to count as an improvement.
_REL_EPS = 1e-12


@dataclass
class HookeJeevesResult:
    """What :func:`hooke_jeeves` found.

    Attributes:
        x: best point found.
        fun: the objective there.
        feasible: whether ``violation(x) == 0``.
        violation: the total constraint violation at ``x`` (0 when feasible).
        cycles: base-point updates (the thesis's "13 cycles"): the starting-point search's,
            the main search's and one per successful escape (not those inside escape attempts).
        evaluations: distinct points whose constraints were evaluated (once per point).
        objective_evaluations: distinct points whose objective was evaluated (more than
            ``evaluations``: from a feasible base a test point whose objective is not better
            is rejected without evaluating its constraints).
        escapes: number of successful escapes.
        start_feasible: whether the (clipped) starting point was feasible.
        history: the objective at the base point after each cycle (``len(history) == cycles``).
        message: why the search stopped.
        status: ``"converged"`` (every step below the tolerance), ``"budget"``
            (``max_evaluations`` reached) or ``"failed"`` (no feasible point found).
    """

    x: np.ndarray
    fun: float
    feasible: bool
    violation: float
    cycles: int
    evaluations: int
    escapes: int
    start_feasible: bool
    history: list[float] = field(default_factory=list)
    message: str = ""
    objective_evaluations: int = 0
    status: str = "converged"


class _Value(NamedTuple):
    violation: float
    fun: float


class _BudgetExhausted(Exception):
    """Raised inside the search when it has asked for ``max_evaluations`` distinct points."""


class _Search:
    """The state of one :func:`hooke_jeeves` run (evaluation cache, counters, settings)."""

    def __init__(self, objective: Callable, violation: Callable | None, lower: np.ndarray,
                 upper: np.ndarray, goal: float | None, tolerance: float, acceleration: float,
                 reduction: float, max_evaluations: int) -> None:
        self.objective = objective
        self.violation = violation
        self.lower = lower
        self.upper = upper
        self.goal = goal
        self.tolerance = tolerance
        self.acceleration = acceleration
        self.reduction = reduction
        self.max_evaluations = max_evaluations
        self.cache: dict[tuple[float, ...], _Value] = {}
        self.fcache: dict[tuple[float, ...], float] = {}
        self.violation_batch: Callable | None = None
        self.visited: set[tuple[float, ...]] = set()
        self.visits = 0  # distinct points asked for by the search: prefetching does not count
        self.prefetch_window = 4
        self.lazy = True
        self.best_x: np.ndarray | None = None
        self.best: _Value | None = None
        self.cycles = 0
        self.history: list[float] = []
        self.signs = np.ones(len(lower))
        self.infeasible_moves: set[tuple[int, float]] = set()
        self.escape_depth: int | None = None
        self.escape_budget: int | None = None

    # -- evaluation -------------------------------------------------------------------------
    def clip(self, x: np.ndarray) -> np.ndarray:
        return np.minimum(np.maximum(x, self.lower), self.upper)

    def prefetch(self, x: np.ndarray, value: _Value, steps: np.ndarray, order: list[int]) -> None:
        """Evaluate in one batch the test points the exploration from ``x`` will ask for next.

        These are the points of the variables in ``order``, both directions, that
        :meth:`trial` would send to the constraints if no move were accepted (from a feasible
        ``x``, only those whose objective is better). The exploration then finds them in the
        cache; a move accepted on the way makes the rest stale, and they are prefetched again
        from the new point. The decisions are exactly those of evaluating one point at a time.
        """
        points, keys = [], []
        feasible = value.violation == 0.0
        for i in order[:self.prefetch_window]:
            # From a feasible point the second direction is rarely needed (its objective is
            # usually worse, and such points are never sent to the constraints).
            signs = (self.signs[i],) if feasible else (self.signs[i], -self.signs[i])
            for sign in signs:
                trial = x.copy()
                trial[i] = min(max(x[i] + sign * steps[i], self.lower[i]), self.upper[i])
                if trial[i] == x[i]:
                    continue
                key = tuple(trial.tolist())
                if key in self.cache or key in keys:
                    continue
                if feasible and not self.better(_Value(0.0, self.objective_value(trial, key)),
                                                value):
                    continue
                points.append(trial)
                keys.append(key)
        if len(points) < 2:
            return  # nothing to gain over the one-point path
        values = np.asarray(self.violation_batch(np.array(points)), dtype=float).reshape(-1)
        for point, key, v in zip(points, keys, values):
            if not math.isnan(v):  # NaN: left for ``violation`` when the search asks for it
                self.store(point, key, float(v))

    def store(self, x: np.ndarray, key: tuple[float, ...], v: float) -> _Value:
        """Record a point's violation (checked) and objective in the cache."""
        if math.isnan(v):
            v = math.inf
        elif v < 0.0:
            raise OptimizerError(f"violation(x) must be >= 0, got {v} at x = {x.tolist()}", v)
        value = _Value(v, self.objective_value(x, key))
        self.cache[key] = value
        if key in self.visited:
            self.note_best(x, value)
        return value

    def note_best(self, x: np.ndarray, value: _Value) -> None:
        """Track the best point the search has asked for (returned if the budget runs out)."""
        if self.best is None or self.better(value, self.best):
            self.best, self.best_x = value, x.copy()

    def evaluate(self, x: np.ndarray) -> _Value:
        key = tuple(x.tolist())
        if key not in self.visited:  # a point the search itself asks for (not a prefetch)
            if self.visits >= self.max_evaluations:
                raise _BudgetExhausted
            self.visited.add(key)
            self.visits += 1
        value = self.cache.get(key)
        if value is not None:
            self.note_best(x, value)
            return value
        v = 0.0 if self.violation is None else float(self.violation(x.copy()))
        return self.store(x, key, v)

    def objective_value(self, x: np.ndarray, key: tuple[float, ...] | None = None) -> float:
        """The objective at ``x`` (memoised; no constraint evaluation)."""
        key = tuple(x.tolist()) if key is None else key
        f = self.fcache.get(key)
        if f is None:
            f = float(self.objective(x.copy()))
            if math.isnan(f):
                f = math.inf
            self.fcache[key] = f
        return f

    def trial(self, x: np.ndarray, current: _Value) -> _Value | None:
        """Evaluate a test point against the current point, constraints only when they matter.

        From a feasible current point a test point is accepted only if it is feasible and its
        objective is better; when the objective is not better nothing the constraints say can
        change that, so they are not evaluated and None is returned. (The decisions are those of
        checking the constraints first, as the thesis does, with fewer costly evaluations.)
        """
        if self.lazy and current.violation == 0.0 and self.violation is not None:
            key = tuple(x.tolist())
            if key not in self.cache and not self.better(_Value(0.0, self.objective_value(x, key)),
                                                         current):
                return None
        return self.evaluate(x)

    @property
    def evaluations(self) -> int:
        return len(self.cache)

    @property
    def objective_evaluations(self) -> int:
        return len(self.fcache)

    # -- goal programming comparison ---------------------------------------------------------
    def better(self, a: _Value, b: _Value) -> bool:
        """Whether ``a`` is strictly better than ``b``: priority 1 violation, priority 2 goal."""
        if a.violation < b.violation * (1.0 - _REL_EPS):
            return True
        if a.violation > b.violation * (1.0 + _REL_EPS):
            return False
        fa, fb = a.fun, b.fun
        if self.goal is not None:  # deviation max(0, f - goal), ordered like max(f, goal)
            fa, fb = max(fa, self.goal), max(fb, self.goal)
        if fb == math.inf:
            return fa < math.inf
        return fa < fb - _REL_EPS * abs(fb)

    def report(self, x: np.ndarray, value) -> None:
        """A new feasible base point: kept for an interrupted run's result
        (:func:`robopath.interrupt.report_best`; nothing outside one)."""
        if value.violation == 0.0:
            from .. import interrupt

            interrupt.report_best(x, "hooke-jeeves")

    def record(self, value: _Value) -> None:
        self.cycles += 1
        self.history.append(value.fun)

    # -- the moves ---------------------------------------------------------------------------
    def explore(self, x: np.ndarray, value: _Value, steps: np.ndarray, order: list[int],
                stop_when_feasible: bool) -> tuple[np.ndarray, _Value, bool]:
        """One local exploration around ``x``.

        Returns the point reached, its value and whether the exploration was blocked (a test
        point was infeasible while ``x`` was feasible, or a bound stopped a move).
        """
        x = x.copy()
        blocked = False
        self.infeasible_moves = set()
        if self.violation_batch is not None:
            self.prefetch(x, value, steps, order)
        for position, i in enumerate(order):
            first = self.signs[i]
            for sign in (first, -first):
                trial = x.copy()
                trial[i] = min(max(x[i] + sign * steps[i], self.lower[i]), self.upper[i])
                if trial[i] == x[i]:
                    blocked = True
                    continue
                trial_value = self.trial(trial, value)
                if trial_value is None:  # feasible base, objective not better: rejected
                    continue
                if self.better(trial_value, value):
                    x, value = trial, trial_value
                    self.signs[i] = sign  # the successful direction is tried first next time
                    if self.violation_batch is not None and position + 1 < len(order):
                        self.prefetch(x, value, steps, order[position + 1:])
                    break
                if trial_value.violation > 0.0 and value.violation == 0.0:
                    blocked = True
                    self.infeasible_moves.add((i, sign))
            if stop_when_feasible and value.violation == 0.0:
                break
        return x, value, blocked

    def search(self, x: np.ndarray, value: _Value, steps: np.ndarray, *, accelerate: bool,
               order: list[int], record: bool, stop_when_feasible: bool = False,
               previous: np.ndarray | None = None,
               target: _Value | None = None) -> tuple[np.ndarray, _Value, bool]:
        """Pattern search from ``x`` until every step is below the tolerance.

        Args:
            x, value: the starting base point and its value.
            steps: initial exploratory steps (copied).
            accelerate: make pattern moves (eq. 4.1); without, exploration only.
            order: the order in which the variables are perturbed.
            record: count base updates as cycles of the result.
            stop_when_feasible: return as soon as a feasible point is reached (starting-point
                algorithm).
            previous: a previous base point; if given, the search begins with a pattern move
                along ``x - previous``.
            target: return as soon as the base point is better than this value (escape
                searches stop when they have found an escape point).

        Returns:
            The final base point, its value and whether the last (failed) exploration around it
            was blocked by a constraint or a bound.
        """
        steps = np.array(steps, dtype=float)
        base, base_value = x, value
        prev = previous if accelerate else None
        reductions = 0
        budget = None if target is None or self.escape_budget is None else \
            self.visits + self.escape_budget
        while True:
            if budget is not None and self.visits >= budget:
                return base, base_value, False  # this escape attempt has used its evaluations
            if prev is not None:
                temp = self.clip(base + self.acceleration * (base - prev))
                cand, cand_value, _ = self.explore(temp, self.evaluate(temp), steps, order, False)
                if self.better(cand_value, base_value):
                    prev, base, base_value = base, cand, cand_value
                    self.report(base, base_value)
                    if record:
                        self.record(base_value)
                    if target is not None and self.better(base_value, target):
                        return base, base_value, False
                    continue
                prev = None  # the pattern overstepped: return to the best base and explore
            new, new_value, blocked = self.explore(base, base_value, steps, order,
                                                   stop_when_feasible)
            if self.better(new_value, base_value):
                if record:
                    self.record(new_value)
                if accelerate:
                    prev = base
                base, base_value = new, new_value
                self.report(base, base_value)
                if stop_when_feasible and base_value.violation == 0.0:
                    return base, base_value, False
                if target is not None and self.better(base_value, target):
                    return base, base_value, False
                continue
            if float(np.max(steps)) < self.tolerance or (target is not None and reductions ==
                                                         self.escape_depth):
                return base, base_value, blocked
            steps *= self.reduction
            reductions += 1


def _as_vector(value, n: int, name: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise OptimizerError(f"{name} must be a number or a sequence of {n} numbers, got {value!r}",
                             value) from exc
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise OptimizerError(f"{name} must be a number or a sequence of {n} numbers (one per "
                             f"variable), got shape {arr.shape}", value)
    return arr


def _check_positive(value, name: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError) as exc:
        raise OptimizerError(f"{name} must be a positive number, got {value!r}", value) from exc
    if not (math.isfinite(number) and number > 0.0):
        raise OptimizerError(f"{name} must be a positive finite number, got {value!r}", value)
    return number


def hooke_jeeves(objective: Callable[[np.ndarray], float], x0, *,
                 violation: Callable[[np.ndarray], float] | None = None, step=None,
                 tolerance: float = 1e-3, acceleration: float = 1.0, reduction: float = 0.5,
                 lower=None, upper=None, goal: float | None = None, escape: bool = True,
                 escape_step=None, escape_depth: int | None = 2,
                 escape_scales: tuple[float, ...] = (1.0, 0.25),
                 escape_evaluations: int | None = -1, max_evaluations: int = 20000,
                 violation_batch: Callable[[np.ndarray], np.ndarray] | None = None,
                 rng: np.random.Generator | int | None = None) -> HookeJeevesResult:
    """Minimise ``objective`` subject to ``violation(x) == 0`` by the modified pattern search.

    Args:
        objective: ``objective(x) -> float``, to be minimised (NaN counts as +inf).
        x0: starting point (sequence of n numbers); clipped to the bounds.
        violation: ``violation(x) -> float >= 0``, 0 when every constraint holds, otherwise a
            measure of how far outside they are (e.g. the sum of scaled constraint excesses); NaN
            counts as +inf. ``None``: unconstrained. It is called before ``objective``.
        step: initial exploratory step, a number or one per variable (> 0). Default:
            ``max(0.1 * |x0_i|, 10 * tolerance)``.
        tolerance: the search stops when every step is below it (> 0).
        acceleration: the pattern-move factor ``a`` of eq. 4.1 (>= 1).
        reduction: the step multiplier after a failed exploration (0 < reduction < 1).
        lower, upper: bounds (numbers or one per variable; ``None``: unbounded). Every test
            point is clipped to them, like the thesis's lower bound on each interval (eq. 4.17).
        goal: the objective's goal (priority 2 is the deviation ``max(0, f - goal)``). Once a
            point meets the goal, other points meeting it are not better, so the search stops
            improving the objective there (goal programming seeks the goal, not beyond it). When
            the objective is above the goal everywhere the goal changes nothing. ``None``:
            plain minimisation.
        escape: use the escape algorithm (see the module docstring) when a feasible base point
            is stuck on the boundary of the constraints or bounds (a test point of the last
            exploration was infeasible or clipped). Interior optima are plain Hooke–Jeeves
            results. ``False``: classical constrained pattern search.
        escape_step: the escape perturbation, a number or one per variable (> 0); it is also
            the initial step of the escape searches and of the search restarted from an escape
            point. Default: ``max(0.25 * step_i, 10 * tolerance)``, a quarter of the initial
            step (a smaller escape step ends closer to a boundary optimum but needs more,
            costlier escapes).
        escape_depth: how many times an escape search may halve (``reduction``) its steps
            before the escape along that variable is given up (``None``: down to the
            tolerance, the most thorough and by far the costliest).
        escape_scales: multipliers of ``escape_step`` tried in turn when no variable escapes
            at the previous one (e.g. ``(1.0, 0.25)``: a finer escape before giving up).
        escape_evaluations: the most constraint evaluations one escape attempt (one variable,
            one sign, one scale) may use before it is given up; ``-1`` (default) means
            ``20 * n`` for n variables, ``None`` no limit. Most attempts fail, and a failing
            attempt otherwise runs its whole search: on the thesis's 27 runs this budget cuts
            the evaluations by a quarter with the same results (a budget of ``12 * n`` cuts
            them by 45 % but loses one run's escape).
        violation_batch: optional ``violation_batch(X) -> array`` for many points at once
            (rows of ``X``), equal to ``violation`` row by row, or NaN for a row it leaves to
            ``violation`` (e.g. one whose full check is costly). Each exploration then
            evaluates the next test points it will need (up to 4 variables ahead) in one call:
            the same search, faster where one batched call costs less than several single
            ones; prefetched points that a move makes stale count as evaluations.
        max_evaluations: the most distinct points the search may ask for (>= 1; prefetched
            points do not count, so the search is the same with or without
            ``violation_batch``); the best point so far is
            returned when it is reached.
        rng: ``None`` (the thesis's fixed order) or a seed/``numpy.random.Generator`` that
            shuffles the order in which the escape algorithm tries the variables.

    Returns:
        A :class:`HookeJeevesResult`.

    Raises:
        OptimizerError: a setting is invalid (the message names it and ``.value`` holds it), or
            ``violation`` returned a negative number.

    Note:
        The thesis's starting-point algorithm searches an infeasible start "toward the direction
        minimizing the objective functions without acceleration ... without considering
        constraints" and switches to the constrained search when a test point gets inside. For
        problems whose objective pulls away from the feasible region (minimum time: shorter
        intervals violate the velocity limits) that search never gets inside, so this
        implementation follows the goal-programming priorities instead: outside the constraints
        the exploration (still without acceleration) minimises the violation first and the
        objective only among points of equal violation. The constrained search then restarts,
        with the initial steps, from the first feasible point reached.
    """
    if not callable(objective):
        raise OptimizerError(f"objective must be callable, got {objective!r}", objective)
    if violation is not None and not callable(violation):
        raise OptimizerError(f"violation must be callable or None, got {violation!r}", violation)
    try:
        x_start = np.array(x0, dtype=float)
    except (TypeError, ValueError) as exc:
        raise OptimizerError(f"x0 must be a sequence of numbers, got {x0!r}", x0) from exc
    if x_start.ndim == 0:
        x_start = x_start.reshape(1)
    if x_start.ndim != 1 or x_start.size == 0:
        raise OptimizerError(f"x0 must be a non-empty 1-D sequence of numbers, got shape "
                             f"{x_start.shape}", x0)
    if not np.all(np.isfinite(x_start)):
        raise OptimizerError(f"x0 must be finite, got {x_start.tolist()}", x0)
    n = x_start.size

    tolerance = _check_positive(tolerance, "tolerance")
    try:
        acceleration = float(acceleration)
    except (TypeError, ValueError) as exc:
        raise OptimizerError(f"acceleration must be a number >= 1, got {acceleration!r}",
                             acceleration) from exc
    if not (math.isfinite(acceleration) and acceleration >= 1.0):
        raise OptimizerError(f"acceleration must be a finite number >= 1 (eq. 4.1), got "
                             f"{acceleration!r}", acceleration)
    try:
        reduction = float(reduction)
    except (TypeError, ValueError) as exc:
        raise OptimizerError(f"reduction must be a number in (0, 1), got {reduction!r}",
                             reduction) from exc
    if not 0.0 < reduction < 1.0:
        raise OptimizerError(f"reduction must be in (0, 1), got {reduction!r}", reduction)
    if isinstance(max_evaluations, bool) or not isinstance(max_evaluations, (int, np.integer)) \
            or max_evaluations < 1:
        raise OptimizerError(f"max_evaluations must be an integer >= 1, got {max_evaluations!r}",
                             max_evaluations)
    if goal is not None:
        try:
            goal = float(goal)
        except (TypeError, ValueError) as exc:
            raise OptimizerError(f"goal must be a number or None, got {goal!r}", goal) from exc
        if math.isnan(goal):
            raise OptimizerError("goal must not be NaN", goal)

    lo = np.full(n, -np.inf) if lower is None else _as_vector(lower, n, "lower")
    hi = np.full(n, np.inf) if upper is None else _as_vector(upper, n, "upper")
    if np.any(np.isnan(lo)) or np.any(np.isnan(hi)):
        raise OptimizerError("lower and upper must not contain NaN", (lower, upper))
    if np.any(lo > hi):
        raise OptimizerError(f"lower must not exceed upper, got lower = {lo.tolist()} and "
                             f"upper = {hi.tolist()}", (lower, upper))

    if step is None:
        steps = np.maximum(DEFAULT_STEP_FRACTION * np.abs(x_start), 10.0 * tolerance)
    else:
        steps = _as_vector(step, n, "step")
        if not np.all(np.isfinite(steps) & (steps > 0.0)):
            raise OptimizerError(f"step must be positive and finite, got {steps.tolist()}", step)
    if escape_step is None:
        escape_steps = np.maximum(DEFAULT_ESCAPE_FRACTION * steps, 10.0 * tolerance)
    else:
        escape_steps = _as_vector(escape_step, n, "escape_step")
        if not np.all(np.isfinite(escape_steps) & (escape_steps > 0.0)):
            raise OptimizerError(f"escape_step must be positive and finite, got "
                                 f"{escape_steps.tolist()}", escape_step)
    if rng is not None and not isinstance(rng, np.random.Generator):
        try:
            rng = np.random.default_rng(rng)
        except (TypeError, ValueError) as exc:
            raise OptimizerError(f"rng must be None, a seed or a numpy Generator, got {rng!r}",
                                 rng) from exc

    if escape_depth is not None and (isinstance(escape_depth, bool) or
                                     not isinstance(escape_depth, (int, np.integer)) or
                                     escape_depth < 0):
        raise OptimizerError(f"escape_depth must be None or an integer >= 0, got "
                             f"{escape_depth!r}", escape_depth)
    try:
        escape_scales = tuple(float(v) for v in escape_scales)
    except (TypeError, ValueError) as exc:
        raise OptimizerError(f"escape_scales must be a sequence of positive numbers, got "
                             f"{escape_scales!r}", escape_scales) from exc
    if not escape_scales or not all(math.isfinite(v) and v > 0 for v in escape_scales):
        raise OptimizerError(f"escape_scales must be a non-empty sequence of positive numbers, "
                             f"got {escape_scales!r}", escape_scales)
    state = _Search(objective, violation, lo, hi, goal, tolerance, acceleration, reduction,
                    int(max_evaluations))
    state.escape_depth = escape_depth
    if violation_batch is not None and not callable(violation_batch):
        raise OptimizerError(f"violation_batch must be callable or None, got {violation_batch!r}",
                             violation_batch)
    state.violation_batch = violation_batch if violation is not None else None
    if escape_evaluations == -1:
        escape_evaluations = 20 * n
    if escape_evaluations is not None and (isinstance(escape_evaluations, bool) or
                                           not isinstance(escape_evaluations, (int, np.integer))
                                           or escape_evaluations < 1):
        raise OptimizerError(f"escape_evaluations must be None, -1 or an integer >= 1, got "
                             f"{escape_evaluations!r}", escape_evaluations)
    state.escape_budget = escape_evaluations
    order = list(range(n))
    escapes = 0
    start_feasible = False
    message = ""
    status = "converged"
    try:
        base = state.clip(x_start)
        value = state.evaluate(base)
        start_feasible = value.violation == 0.0
        if not start_feasible:  # starting-point algorithm: inside = 0
            base, value, _ = state.search(base, value, steps, accelerate=False, order=order,
                                          record=True, stop_when_feasible=True)
        if value.violation > 0.0:
            status = "failed"
            message = (f"no feasible point found: the starting-point search converged at "
                       f"violation {value.violation:.6g} (steps below tolerance {tolerance:g}); "
                       f"try another starting point")
        else:
            base, value, blocked = state.search(base, value, steps, accelerate=True,
                                                order=order, record=True)
            last = None  # the (variable, sign) of the last successful escape
            while escape and blocked:  # escape algorithm (4.2.2.1)
                variables = list(range(n)) if rng is None else [int(i) for i in rng.permutation(n)]
                # Directions whose exploratory probe stayed feasible (but was worse) lead off the
                # boundary: they are tried first; those whose probe broke a constraint last.
                stuck = state.infeasible_moves
                moves = [(i, sign) for i in variables for sign in (1.0, -1.0)]
                moves.sort(key=lambda m: m in stuck)
                if last is not None and last in moves:  # the last escape's direction first
                    moves.remove(last)
                    moves.insert(0, last)
                escaped = False
                for scale in escape_scales:
                    esc = escape_steps * scale
                    for i, sign in moves:
                        trial = base.copy()
                        trial[i] = min(max(base[i] + sign * esc[i], lo[i]), hi[i])
                        if trial[i] == base[i]:
                            continue
                        # search the other variables, x_i held at its perturbed value, until a
                        # point better than the base (an escape point) is found or the steps
                        # run out
                        end, end_value, _ = state.search(
                            trial, state.evaluate(trial), esc, accelerate=True,
                            order=[j for j in order if j != i], record=False, target=value)
                        if state.better(end_value, value):
                            escapes += 1
                            last = (i, sign)
                            state.record(end_value)
                            previous, base, value = base, end, end_value
                            # restart from the escape point, accelerating along the escape
                            # direction
                            base, value, blocked = state.search(
                                base, value, esc, accelerate=True, order=order,
                                record=True, previous=previous)
                            escaped = True
                            break
                    if escaped:
                        break
                if not escaped:  # no variable gives an escape, at any escape scale
                    break
            message = (f"converged: every step below tolerance {tolerance:g} after {state.cycles} "
                       f"cycles and {escapes} escapes")
    except _BudgetExhausted:
        base, value = state.best_x, state.best
        where = "at a feasible point" if value.violation == 0.0 else \
            f"before a feasible point was found (violation {value.violation:.6g})"
        message = f"stopped: max_evaluations = {max_evaluations} reached {where}"
        status = "budget"

    return HookeJeevesResult(
        x=np.array(base, dtype=float), fun=float(value.fun), feasible=value.violation == 0.0,
        violation=float(value.violation), cycles=state.cycles, evaluations=state.evaluations,
        escapes=escapes, start_feasible=start_feasible, history=list(state.history),
        message=message, objective_evaluations=state.objective_evaluations, status=status)


# ------------------------------------------------------------------------------ the method
@register("hooke-jeeves", rank=10)
def run(ev, h0: np.ndarray, lower: np.ndarray, settings: Settings) -> Outcome:
    """The thesis's method on a constraint evaluator: minimise ``sum(h)`` from ``h0``.

    When the starting-point algorithm ends outside the constraints (the thesis's case 1), the
    search "tries another starting point": the initial intervals stretched uniformly to the
    feasible boundary (velocities scale as 1/s, accelerations 1/s^2, jerks 1/s^3).
    """
    def search(start: np.ndarray) -> HookeJeevesResult:
        return hooke_jeeves(lambda x: float(np.sum(x)), start, violation=ev.violation,
                            violation_batch=ev.screen_batch, step=settings.step,
                            tolerance=settings.tolerance, acceleration=settings.acceleration,
                            lower=lower, goal=settings.goal, escape=settings.escape,
                            max_evaluations=settings.max_evaluations)

    res = search(h0)
    if not res.feasible:
        stretched = scale_to_feasible(np.maximum(h0, lower), ev.violation)
        if stretched is not None:
            first = res
            res = search(stretched[0])
            res.evaluations += first.evaluations
            res.cycles += first.cycles
            res.start_feasible = False
            res.message = (f"the starting-point search from the initial intervals ended "
                           f"infeasible; restarted from them stretched x{stretched[1]:.4g}: "
                           + res.message)
    return Outcome(res.x, bool(res.feasible), cycles=res.cycles, evaluations=res.evaluations,
                   escapes=res.escapes, start_feasible=res.start_feasible,
                   hooke_jeeves_total=float(np.sum(res.x)) if res.feasible else None,
                   message=res.message, status=res.status)
