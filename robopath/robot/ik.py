"""Numerical inverse kinematics for planar arms: damped least squares with a null-space rule.

Used where no closed form applies (prismatic joints, mimic joints, more joints than the task
has coordinates). The task is the tip's plane position, plus its orientation when one is asked
for. Every solve ends with undamped Gauss-Newton steps, so a converged knot meets the task to
machine precision; the caller checks FK(IK) to 1e-9 m and 1e-9 rad and names a knot that fails.

Redundancy (``orientation = "free"`` on 3+ joints, or more joints than 3) is resolved by a
deterministic rule: among the joint vectors that put the tip on the knot, the one that
minimises

    1/2 |q - q_ref|^2 + 1/2 w sum_j ((q_j - mid_j) / half_range_j)^2

(``w`` = :data:`LIMIT_WEIGHT`, the sum over the joints with position limits), by gradient
projection onto the task's null space. ``q_ref`` is the middle of the joint ranges at the first
knot (0 where a joint has no limits) and the previous knot's solution after it: the least joint
motion from knot to knot, kept away from the joint limits.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

__all__ = ["solve", "LIMIT_WEIGHT"]

#: Weight of the keep-away-from-limits term of the redundancy rule [-].
LIMIT_WEIGHT = 0.01

Residual = Callable[[np.ndarray], np.ndarray]
Jacobian = Callable[[np.ndarray], np.ndarray]


def solve(residual: Residual, jacobian: Jacobian, q0: np.ndarray, *, q_ref: np.ndarray | None,
          mid: np.ndarray, half_range: np.ndarray, max_iter: int = 200,
          tol: float = 1e-13) -> tuple[np.ndarray, float]:
    """Solve ``residual(q) = 0`` from ``q0``; with redundancy, minimise the module's cost.

    Args:
        residual: target minus task value, (m,) [m, rad].
        jacobian: d task / d q, (m, n).
        q0: the start, (n,) [rad or m].
        q_ref: the reference of the redundancy rule (None: no null-space motion).
        mid: middle of each joint's range (n,) (used where ``half_range`` is finite).
        half_range: half of each joint's range (n,), inf where unlimited.
        max_iter: iteration budget.
        tol: residual norm at which the solve stops.

    Returns:
        ``(q, |residual(q)|)``.
    """
    q = np.asarray(q0, dtype=float).copy()
    n = q.size
    weight = np.where(np.isfinite(half_range), LIMIT_WEIGHT / np.where(
        np.isfinite(half_range), half_range, 1.0) ** 2, 0.0)
    lam = 1e-2
    r = residual(q)
    err = float(np.linalg.norm(r))
    for _ in range(max_iter):
        J = jacobian(q)
        m = J.shape[0]
        JJt = J @ J.T
        dq = J.T @ np.linalg.solve(JJt + lam * lam * np.eye(m), r)
        if q_ref is not None and n > m:
            grad = (q - q_ref) + weight * (q - mid)
            pinv = np.linalg.pinv(J)
            dq -= (np.eye(n) - pinv @ J) @ grad
        step = float(np.linalg.norm(dq))
        if step > 0.5:
            dq *= 0.5 / step
        q_new = q + dq
        r_new = residual(q_new)
        err_new = float(np.linalg.norm(r_new))
        if err_new < err or err_new < 1e-10 or q_ref is not None:
            q, r = q_new, r_new
            moved = step
            err = err_new
            lam = max(lam * 0.3, 1e-9)
        else:
            lam = min(lam * 10.0, 1e3)
            moved = 0.0
        if err < tol and (q_ref is None or n <= m or moved < 1e-11):
            break
    # Polish: undamped minimum-norm Gauss-Newton steps.
    for _ in range(5):
        if err < tol:
            break
        q = q + np.linalg.lstsq(jacobian(q), r, rcond=None)[0]
        r = residual(q)
        err = float(np.linalg.norm(r))
    return q, err
