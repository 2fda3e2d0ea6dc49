"""Uniform time scaling of the knot intervals: the optimisers' shared start and finish.

Stretching every interval by ``s`` divides velocities by ``s``, accelerations by ``s^2`` and
jerks by ``s^3`` (positions stay), so a large enough ``s`` satisfies every kinematic limit, and
(without gravity) every torque and tip limit. The methods start from the initial intervals
scaled to the feasible boundary (:func:`scale_to_feasible`, the scale predicted by
:func:`stretch_estimate` and verified), the gradient methods' results are made feasible by a
stretch of at most 1 % (:func:`make_feasible`), and the planner's re-check stretches by a hair.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

__all__ = ["stretch_estimate", "scale_to_feasible", "scale_evaluated", "make_feasible",
           "back_towards"]


def stretch_estimate(evaluation) -> float | None:
    """The uniform stretch at which every limit of an evaluation is just met, predicted.

    A stretch of every interval by ``s`` divides each quantity by ``s ** p``, its family's
    :attr:`~robopath.constraints.family.Family.time_power` (velocity 1, acceleration and torque
    without gravity 2, jerk 3), so each limit is met from ``s = (value / limit) ** (1 / p)``
    on; the largest such ``s`` is the prediction. Callers verify it
    (:func:`scale_to_feasible`): torques with gravity do not follow the law.

    Args:
        evaluation: an :class:`~robopath.constraints.values.Evaluation` of some intervals.

    Returns:
        ``s`` [-], or None where no stretch can help (a quantity a stretch leaves as it is,
        the position or the clearance, breaks its limit), a family has no law, or nothing moves.
    """
    from ..constraints.family import family

    s = 0.0
    for name, v in evaluation.values.items():
        p = family(name).time_power
        sides = [(v.max, v.upper, 1.0)] + ([(v.min, v.lower, -1.0)] if v.min is not None else [])
        for value, limit, sign in sides:
            # As ``sign * value / s^p <= sign * limit``.
            value = sign * np.asarray(value, dtype=float)
            limit = sign * np.asarray(limit, dtype=float)
            on = np.isfinite(limit)
            if not np.any(on):
                continue
            if p is None:
                return None
            if p == 0:
                if np.any(on & (value > limit + 1e-12 * np.abs(limit))):
                    return None
                continue
            if np.any(on & (limit <= 0)):
                return None          # a limit a stretch moves away from, or onto zero: no law
            ratio = np.where(on & (value > 0), value / np.where(on, limit, 1.0), 0.0)
            s = max(s, float(np.max(ratio)) ** (1.0 / p))
    return s if s > 0 and np.isfinite(s) else None


def scale_to_feasible(h: np.ndarray, violation: Callable[[np.ndarray], float],
                      max_scale: float = 1e3, rel_tol: float = 1e-6,
                      estimate: float | None = None) -> tuple[np.ndarray, float] | None:
    """The smallest uniform scale ``s >= 1`` at which ``s h`` is feasible (None up to ``max_scale``).

    When ``h`` is already feasible it is shrunk instead: the smallest ``s <= 1`` that stays
    feasible is returned (bisection; feasibility is assumed monotone in ``s``).

    Args:
        h: knot intervals [s].
        violation: total violation of a set of intervals (0 = feasible).
        max_scale: largest scale tried [-].
        rel_tol: relative precision of ``s``.
        estimate: a predicted ``s`` (:func:`stretch_estimate`): taken when ``s (1 + 1e-9)``
            is feasible and ``s (1 - rel_tol)`` is not (two evaluations instead of the
            bisection's 20 to 60), else the bisection runs.

    Returns:
        ``(s h, s)`` or None.
    """
    h = np.asarray(h, dtype=float)
    if estimate is not None and 1e-3 <= estimate and estimate * (1 + 1e-9) <= max_scale:
        top = estimate * (1 + 1e-9)
        if violation(top * h) == 0 and violation(estimate * (1 - rel_tol) * h) > 0:
            return top * h, top
    if violation(h) == 0:
        lo, hi = 1e-3, 1.0                     # hi feasible
        if violation(lo * h) == 0:
            return lo * h, lo
    else:
        # Doubling up to max_scale, the last step to max_scale itself (a stretch of at most
        # 1 % is at most 1 %).
        lo, hi = 1.0, min(2.0, max_scale)
        while violation(hi * h) > 0:
            if hi >= max_scale:
                return None
            lo, hi = hi, min(hi * 2, max_scale)
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        if violation(mid * h) == 0:
            hi = mid
        else:
            lo = mid
    return hi * h, hi


def scale_evaluated(ev, h: np.ndarray, **kw) -> tuple[np.ndarray, float] | None:
    """:func:`scale_to_feasible` for an evaluator, with the stretch predicted from its
    evaluation of ``h`` (:func:`stretch_estimate`)."""
    h = np.asarray(h, dtype=float)
    return scale_to_feasible(h, ev.violation, estimate=stretch_estimate(ev.evaluate(h)), **kw)


def make_feasible(ev, start: np.ndarray, cand: np.ndarray) -> np.ndarray:
    """A gradient method's result made feasible for ``ev``, or the feasible ``start``.

    A gradient method ends on the boundary of its constraints (within its tolerances): its
    result is stretched uniformly by at most 1 % until ``ev`` finds it feasible; where a
    stretch cannot help (a geometric constraint), the step from ``start`` is shortened
    instead. The start is kept if that is not better.
    """
    cand = np.asarray(cand, dtype=float)
    if not ev.evaluate(cand).feasible:
        fixed = scale_evaluated(ev, cand, max_scale=1.01, rel_tol=1e-10)
        if fixed is not None and fixed[1] >= 1 and ev.evaluate(fixed[0]).feasible:
            cand = fixed[0]
        else:
            cand = back_towards(start, cand, lambda h: 0.0 if ev.evaluate(h).feasible else 1.0)
    return cand if cand is not None and np.sum(cand) <= np.sum(start) else start


def back_towards(start: np.ndarray, cand: np.ndarray, violation, steps: int = 30
                  ) -> np.ndarray | None:
    """The feasible point nearest ``cand`` on the segment from the feasible ``start`` to it.

    A uniform stretch cannot mend a geometric constraint (the clearance: scaling time leaves the
    path in joint space unchanged), so the step from the start is shortened instead (bisection
    on its length; feasibility is assumed to hold near the start).
    """
    lo, hi = 0.0, 1.0        # lo: feasible fraction of the step, hi: infeasible
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if violation(start + mid * (cand - start)) == 0:
            lo = mid
        else:
            hi = mid
    return start + lo * (cand - start) if lo > 0 else None
