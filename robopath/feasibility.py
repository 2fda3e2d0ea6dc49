"""Provable infeasibility: what the knots alone show no timing can meet, refused before any
optimiser evaluation (exit 2, naming the knot, the joint and the limit).

:func:`prove_feasible_knots` runs in :func:`robopath.planner.plan_on_knots` before the optimiser,
on every problem whatever the limits' source (config, SCARA.DAT, URDF, API):

* **a knot outside a joint's position limits**: the spline passes through every knot;
* **rest boundaries** (``path.boundary = "rest"``): the arm is still at the first and the last
  knot (zero velocity and acceleration), so its joint torques there are those of holding it
  against gravity (RNEA at rest, payload included); beyond the torque limit no timing helps;
* **intervals longer than robopath plans**: the velocity limits' lower bound on an interval
  (eq. 4.17) beyond :data:`MAX_INTERVAL` (the limit result files are read back with).

Ranges that exclude zero and unphysical magnitudes are refused where the limits are read
(:meth:`robopath.constraints.family.Family.limit_problem`).
"""

from __future__ import annotations

import numpy as np

from .constraints import family
from .exceptions import ConfigError

__all__ = ["prove_feasible_knots", "MAX_INTERVAL"]

#: The longest knot interval robopath plans [s] (result files with longer ones are refused).
MAX_INTERVAL = 1e6


def prove_feasible_knots(problem) -> None:
    """Refuse a problem whose knots alone show that no timing meets its limits.

    Args:
        problem: the problem (:class:`robopath.problems.Problem`).

    Raises:
        ConfigError: the first such knot: its 1-based number, the joint, its value and the
            limit, in user units.
    """
    config = problem.config
    where = f"{config.source or 'config'}" if config is not None else "the problem"
    robot, limits = problem.robot, problem.limits
    knots = np.asarray(problem.joint_knots, dtype=float)   # the real knots (not "rest"'s virtual)
    names, units = list(robot.joint_names), list(robot.joint_units)
    joint_path = problem.curve is None
    field = "path.points"
    pos = family("position")
    lower, upper = pos.bounds(limits, knots.shape[1])
    bad = (knots < lower - 1e-9) | (knots > upper + 1e-9)
    if np.any(bad):
        k, j = (int(v) for v in np.argwhere(bad)[0])
        system = config.system if config is not None else "user"
        user = float(pos.to_user(knots[k][j], units[j], system))
        lo, hi = (float(v) for v in pos.to_user(np.array([lower[j], upper[j]]), units[j],
                                                 system))
        unit = pos.unit(units[j], system)
        origin = f"path.points[{k}]" if joint_path else "the path"
        raise ConfigError(
            f"{where}: knot {k + 1}: joint {names[j]} at {user:.6g} {unit} is outside its "
            f"position limit [{lo:g}, {hi:g}] {unit} (limits.position or the URDF's); the "
            f"spline passes through every knot, so no timing meets it: move {origin}",
            float(user), field=f"path.points[{k}]" if joint_path else field)
    if problem.boundary == "rest" and robot is not None:
        _hold_still(problem, knots[[0, -1]], (0, len(knots) - 1), where)
    h_low = np.asarray(problem.lower_bounds, dtype=float)
    if np.any(h_low > MAX_INTERVAL):
        i = int(np.argmax(h_low))
        raise ConfigError(
            f"{where}: limits.velocity: interval {i + 1} needs at least {h_low[i]:.3g} s at "
            f"these velocity limits (eq. 4.17), beyond the {MAX_INTERVAL:g} s robopath plans: "
            "raise the velocity limits or shorten the path", float(h_low[i]),
            field="limits.velocity")


def _hold_still(problem, q: np.ndarray, index: tuple[int, int], where: str) -> None:
    """Rest boundaries: the torque holding the arm still at the end knots within its limit."""
    torque = family("torque")
    if not torque.limited(problem.limits):
        return
    robot = problem.robot
    lower, upper = torque.bounds(problem.limits, q.shape[1])
    zero = np.zeros_like(q)
    tau = np.asarray(robot.torques(q, zero, zero), dtype=float)
    bad = (tau < lower) | (tau > upper)
    if np.any(bad):
        r, j = (int(v) for v in np.argwhere(bad)[0])
        unit = torque.unit(robot.joint_units[j])
        lo, hi = lower[j], upper[j]
        raise ConfigError(
            f"{where}: knot {index[r] + 1}: holding the arm still there (path.boundary = "
            f"\"rest\": zero velocity and acceleration) takes {tau[r, j]:.6g} {unit} at joint "
            f"{robot.joint_names[j]}, beyond its torque limit [{lo:g}, {hi:g}] {unit}: no timing "
            "meets it", float(tau[r, j]), field="limits.torque")
