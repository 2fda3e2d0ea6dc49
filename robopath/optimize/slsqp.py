"""A gradient-based optimiser for the knot intervals, beside the thesis's pattern search.

Minimises ``T = sum(h)`` with SciPy's SLSQP subject to the sparse programme's rows as functions
of the intervals alone, with their exact Jacobian (:func:`exact_margins`; :func:`slsqp` also
takes any margin function, with forward differences). The start is first made feasible by
uniform time scaling (:mod:`robopath.optimize.scaling`): scaling every interval by ``s`` divides
velocities by ``s``, accelerations by ``s^2`` and jerks by ``s^3`` (positions stay), so a large
enough ``s`` satisfies every kinematic limit, and (without gravity) every torque and tip limit;
the scale is predicted (:func:`~robopath.optimize.scaling.stretch_estimate`) and verified. The
SLSQP methods take at most :data:`~robopath.optimize.size.MAX_INTERVALS` intervals (Ctrl-C
cannot interrupt SciPy's Fortran QP; :mod:`robopath.optimize.size`). Where no uniform scale
makes the start feasible, the pattern search's starting-point algorithm moves it first
(:func:`robopath.optimize.hooke_jeeves.run`). SciPy's optimiser is imported on the first run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .hooke_jeeves import run as run_hooke_jeeves
from .registry import Outcome, register, run_record
from .scaling import make_feasible, scale_evaluated
from .settings import Settings
from .size import check_memory, check_size

__all__ = ["GradientResult", "slsqp", "exact_margins", "refine", "run"]

#: The trust box of the method's SLSQP rounds (:func:`slsqp`'s ``trust``).
TRUST = 3.0


@dataclass
class GradientResult:
    """Outcome of :func:`slsqp`.

    Attributes:
        x: the intervals found [s].
        fun: T there [s].
        success: SLSQP's own success flag.
        iterations: SLSQP iterations.
        evaluations: constraint-vector evaluations (with their Jacobian, or each finite
            difference counted).
        message: SLSQP's message.
        seconds: wall time [s].
    """

    x: np.ndarray
    fun: float
    success: bool
    iterations: int
    evaluations: int
    message: str
    seconds: float


def _slsqp_box(margins: Callable[[np.ndarray], np.ndarray], x0: np.ndarray, lower: np.ndarray,
               upper: np.ndarray, max_iterations: int, tolerance: float, count: list[int],
               jacobian: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None):
    """One SciPy SLSQP run in the box [lower, upper]: exact derivatives from ``jacobian``
    (values and Jacobian at once, cached and counted by :func:`slsqp`), else forward
    differences of ``margins``."""
    if jacobian is not None:
        return _minimize(lambda x: jacobian(x)[0], lambda x: jacobian(x)[1], x0, lower, upper,
                         max_iterations, tolerance)
    cache: dict[bytes, np.ndarray] = {}

    def cons(x: np.ndarray) -> np.ndarray:
        key = x.tobytes()
        if key not in cache:
            count[0] += 1
            cache.clear()
            cache[key] = margins(x)
        return cache[key]

    def cons_jac(x: np.ndarray) -> np.ndarray:
        # Forward differences with a step relative to each interval.
        base = cons(x)
        jac = np.empty((len(base), len(x)))
        for i in range(len(x)):
            step = 1e-7 * max(1.0, abs(x[i]))
            xp = x.copy()
            xp[i] += step
            count[0] += 1
            jac[:, i] = (margins(xp) - base) / step
        return jac

    return _minimize(cons, cons_jac, x0, lower, upper, max_iterations, tolerance)


def _minimize(cons, cons_jac, x0, lower, upper, max_iterations: int, tolerance: float):
    """SciPy's SLSQP on ``sum(x)`` in the box, with ``cons(x) >= 0`` and its Jacobian."""
    from scipy.optimize import minimize    # here: the config and the planner load without it

    return minimize(
        lambda x: float(np.sum(x)), np.clip(x0, lower, upper), jac=lambda x: np.ones_like(x),
        method="SLSQP", bounds=list(zip(lower, upper)),
        constraints=[{"type": "ineq", "fun": cons, "jac": cons_jac}],
        options={"maxiter": max_iterations, "ftol": tolerance},
    )


def exact_margins(ev) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """The constraint functions of the sparse programme (its rows on its own grid,
    :func:`~robopath.optimize.programme.grid_samples`) in the intervals alone, with their
    exact Jacobian (:meth:`~robopath.optimize.programme.SparseTiming.reduced`: implicit
    differentiation of the spline equations), as margins ``>= 0`` scaled like
    :meth:`~robopath.constraints.ConstraintEvaluator.margin_vector`'s.

    The rows are the sparse programme's (the extremes of position and velocity per span, the
    jerk per span, the knot accelerations, the sampled families on the programme's grid); a
    family held inside its limit (the clearance's ``optimiser_margin``) is held once more on
    the grid, as in ``margin_vector``.

    Args:
        ev: the optimisers' evaluator.

    Returns:
        ``h -> (margins (r,), d margins / dh (r, n))``, with the attribute ``rows`` (r).
    """
    from .programme import SparseTiming

    nlp = SparseTiming(ev)
    lbg = nlp.lbg[nlp.n_eq:].copy()
    for b in nlp.blocks:
        if b["kind"] == "sampled":
            lbg[b["rows"] - nlp.n_eq] += b["family"].optimiser_margin / b["scale"]
    w = nlp.iW.reshape(-1)
    lb = np.concatenate([lbg, nlp.lbx[w]])
    ub = np.concatenate([nlp.ubg[nlp.n_eq:], nlp.ubx[w]])
    upper = np.isfinite(ub) & (lb < ub)            # fixed accelerations (rest) are no rows
    lower_ = np.isfinite(lb) & (lb < ub)

    def both(h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r, jac = nlp.reduced(np.asarray(h, dtype=float))
        return (np.concatenate([ub[upper] - r[upper], r[lower_] - lb[lower_]]),
                np.vstack([-jac[upper], jac[lower_]]))

    both.rows = int(np.sum(upper) + np.sum(lower_))     # the margins' count, without evaluating
    return both


def slsqp(margins: Callable[[np.ndarray], np.ndarray] | None, x0: np.ndarray, lower: np.ndarray,
          upper: float | np.ndarray = np.inf, max_iterations: int = 200,
          tolerance: float = 1e-9, trust: float = TRUST, rounds: int = 40,
          feasibility: float = 1e-6, prune: float | None = None,
          prune_above: int = 2000, progress: Callable[[np.ndarray], None] | None = None,
          jacobian: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None
          ) -> GradientResult:
    """Minimise ``sum(x)`` subject to ``margins(x) >= 0`` and ``lower <= x <= upper``.

    SciPy's SLSQP linearises the constraints; the trajectory's grow like ``1/h^2`` and ``1/h^3``,
    so a full step from a feasible start can land where the linearisation is meaningless (SLSQP
    then stops on "positive directional derivative for linesearch"). SLSQP is therefore run in a
    moving box ``[x/trust, x*trust]`` (a trust region): each round starts from the previous
    round's result; a round whose result breaks the constraints by more than ``feasibility``
    halves the box instead; the rounds stop when T no longer decreases, or when a round's
    optimum lies off the box's own faces (the box did not bind: it is the problem's optimum).

    Args:
        margins: constraint functions, each >= 0 when satisfied (scaled, dimensionless).
        x0: a feasible start [s].
        lower: lower bounds (eq. 4.17) [s].
        upper: upper bounds [s].
        max_iterations: SLSQP's iteration cap per round.
        tolerance: SLSQP's ``ftol``.
        trust: the box's initial ratio (> 1).
        rounds: the most SLSQP rounds.
        feasibility: the largest scaled constraint violation a round may end with.
        prune: a round leaves out the constraints whose scaled margin exceeds this at its start
            (``None``, the default: keep all). With ``trust = 1.5``, ``1 - 1/1.5^3 = 0.70`` is
            the margin below which a constraint might bind inside the box. It makes a round's
            QP much smaller on long paths (200 knots: 5 iterations in 1.3 s instead of 5.1 s)
            but measured worse optima (50 knots: T = 7.38 s instead of 5.77 s), so it is off.
        prune_above: prune only problems with more constraint functions than this (a small QP
            is cheaper whole: 9 knots have about 850).
        progress: called with each round's accepted point (an interrupted run keeps the best).
        jacobian: ``x -> (margins(x), d margins / dx)``, exact derivatives; ``margins`` may
            then be None, and ``prune`` is not used. Without it: forward differences of
            ``margins``.

    Returns:
        The result (not yet re-checked: the planner does that).
    """
    t0 = time.perf_counter()
    x = np.asarray(x0, dtype=float)
    lower = np.broadcast_to(np.asarray(lower, dtype=float), x.shape).copy()
    upper = np.broadcast_to(np.asarray(upper, dtype=float), x.shape).copy()
    x = np.clip(x, lower, upper)
    count = [0]
    if jacobian is not None:
        # One computation per point, shared by the rounds and their checks.
        exact, last = jacobian, {}

        def jacobian(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            key = y.tobytes()
            if key not in last:
                count[0] += 1
                last.clear()
                last[key] = exact(y)
            return last[key]

        margins = (lambda y: jacobian(y)[0])
        prune = None
    iterations, success, message = 0, False, "no SLSQP round was run"
    for _ in range(rounds):
        # Optionally (prune), constraints far from binding at the round's start are left out of
        # its QP (a value at 1/trust^3 of its limit stays below it when the intervals shrink by
        # 1/trust, and jerks grow as 1/h^3). The round's result is checked on every constraint.
        round_margins = margins
        if prune is not None:  # only then are the margins at the round's start needed
            current = margins(x)
            count[0] += 1
            if len(current) > prune_above:
                keep = current < prune
                if not np.any(keep):
                    keep[np.argmin(current)] = True
                round_margins = (lambda m, k: (lambda y: m(y)[k]))(margins, keep)
        box_lo, box_up = np.maximum(lower, x / trust), np.minimum(upper, x * trust)
        res = _slsqp_box(round_margins, x, box_lo, box_up, max_iterations, tolerance, count,
                         jacobian)
        iterations += int(res.nit)
        message = str(res.message)
        cand = np.asarray(res.x, dtype=float)
        worst = -float(np.min(margins(cand)))
        if jacobian is None:
            count[0] += 1
        if not np.all(np.isfinite(cand)) or worst > feasibility:
            trust = 1.0 + (trust - 1.0) / 2
            if trust < 1.0 + 1e-6:
                break
            continue
        success = bool(res.success)
        if progress is not None and np.sum(cand) < np.sum(x):
            progress(cand)
        # The round's optimum off the box's own (trust) faces is the problem's: no round more.
        free = np.all(((cand > box_lo * (1 + 1e-6)) | (box_lo <= lower)) &
                      ((cand < box_up * (1 - 1e-6)) | (box_up >= upper)))
        if np.sum(cand) >= np.sum(x) - 1e-10 or (free and success):
            if np.sum(cand) < np.sum(x):
                x = cand
            break
        x = cand
    return GradientResult(x, float(np.sum(x)), success, iterations, count[0], message,
                          time.perf_counter() - t0)


# ------------------------------------------------------------------------------ the method
def refine(ev, start: np.ndarray, lower: np.ndarray, outcome: Outcome) -> Outcome:
    """SLSQP from a feasible ``start``; the result is made feasible for ``ev`` or dropped.

    SLSQP ends on the boundary of its sampled constraints: its result is made feasible for the
    optimisers' own evaluation by a uniform stretch of at most 1 %, else the start is kept.
    The outcome's status is SLSQP's: ``converged`` (its success flag), ``budget`` (its
    iteration limit) or ``failed`` (its message; a kept start is said to be one).
    """
    exact = exact_margins(ev)
    check_memory(exact.rows, len(start))
    from .. import interrupt

    interrupt.report_best(start, "slsqp")
    interrupt.doing(method="slsqp")

    def progress(x: np.ndarray) -> None:
        # A round's point holds the sampled margins to 1e-6; the interrupted result is
        # re-checked (and stretched by a hair) before it is written.
        interrupt.report_best(x, "slsqp")

    g = slsqp(None, start, lower, progress=progress, jacobian=exact)
    outcome.iterations = g.iterations
    outcome.evaluations = (outcome.evaluations or 0) + g.evaluations
    outcome.h = make_feasible(ev, start, g.x)
    outcome.feasible = True
    outcome.status = "converged" if g.success else \
        "budget" if "iteration limit" in g.message.lower() else "failed"
    said = f"SLSQP: {g.message}"
    if outcome.status != "converged" and np.array_equal(outcome.h, start):
        said += " (the result is its start point, not an optimum)"
    outcome.message = (outcome.message + "; " if outcome.message else "") + said
    return outcome


#: What an explicitly requested SLSQP (or IPOPT) says where no uniform time scale makes its
#: start feasible: it needs one, and it does not silently run another method to find one.
NO_FEASIBLE_START = ("no uniform time scale up to 1000x makes the initial intervals feasible "
                     "(a limit on the path's geometry, such as the clearance, or one no timing "
                     "meets); {method} needs a feasible start: give feasible "
                     "optimizer.initial intervals, or use method = \"auto\" or "
                     "\"hooke-jeeves+{method}\", whose pattern search looks for one")


@register("slsqp", rank=20)
def run(ev, h0: np.ndarray, lower: np.ndarray, settings: Settings,
        fallback: bool = False) -> Outcome:
    """SLSQP from the initial intervals scaled to the feasible boundary.

    Args:
        ev, h0, lower, settings: as every method's.
        fallback: where no uniform scale makes the start feasible, run the pattern search's
            starting-point algorithm first (``auto`` does, saying so); without, the outcome is
            the start, infeasible, with status ``failed``.
    """
    check_size(len(h0), "slsqp")
    start = np.maximum(h0, lower)
    scaled = scale_evaluated(ev, start)
    if scaled is None:
        if not fallback:
            return Outcome(start, False, status="failed",
                           message=NO_FEASIBLE_START.format(method="slsqp"))
        # No uniform time scale helps (a geometric constraint: the clearance; scaling time
        # leaves the path in joint space as it is): the pattern search's starting-point
        # algorithm moves the intervals one by one instead, and SLSQP refines its result.
        out = run_hooke_jeeves(ev, h0, lower, settings)
        first = run_record("hooke-jeeves", out)
        out.message = ("no uniform time scale up to 1000x makes the start feasible; auto "
                       "started from the pattern search's result: " + out.message)
        out.extra["ran"] = "hooke-jeeves+slsqp"
        if not out.feasible:
            return out
        out = refine(ev, out.h, lower, out)
        out.runs.append(first)
        return out
    return refine(ev, scaled[0], lower, Outcome(scaled[0]))
