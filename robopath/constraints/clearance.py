"""Clearance: the least distance between the arm and the obstacles (thesis ch. 7's future work).

A sampled family (distances by coal on the robot's :class:`~robopath.robot.collision.ClearanceModel`)
with a lower limit, ``[limits] clearance`` (0 by default: no contact). The optimisers see it on
their sampling grid, refined like the torques, against the limit plus :data:`OPTIMISER_MARGIN`;
the independent re-check replaces the samples by a *certified* minimum (:func:`certified_min`):
no point of the arm moves faster than ``V = sum_j |qdot_j| R_j`` (``R_j`` from
:meth:`~robopath.robot.collision.ClearanceModel.lever_arms`, ``|qdot_j|`` the exact velocity
extremes of each span), so the distance is ``V``-Lipschitz in time and on ``[a, b]`` at least
``(d_a + d_b) / 2 - V (b - a) / 2``; sub-intervals are bisected until that bound is within
:data:`CERTIFY_TOLERANCE` of the least distance found. A thin obstacle between two samples is
therefore not missed.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..units import fixed
from .family import Panel, SampledFamily, finite_or_none, register
from .position import Position
from .velocity import Velocity

__all__ = ["Clearance", "certified_min", "OPTIMISER_MARGIN", "CERTIFY_TOLERANCE"]

#: The optimisers hold the clearance this much above its limit [m], so that the certified
#: re-check (exact to CERTIFY_TOLERANCE) finds it held.
OPTIMISER_MARGIN = 1e-4
#: The certified minimum is within this of the true one [m].
CERTIFY_TOLERANCE = 5e-5


def speed_bound(model, spline) -> np.ndarray:
    """Per span, a bound on the speed of every point of the arm [m/s] (module docstring)."""
    vals, _ = Velocity().candidates(spline)    # the knots' velocities, then each span's
    n = len(spline.times)                      # interior extreme (eq. 4.11)
    knots, inner = np.abs(vals[:n]), np.abs(vals[n:])
    vmax = np.maximum(np.maximum(knots[:-1], knots[1:]), inner)
    positions, _ = Position().candidates(spline)
    return vmax @ model.lever_arms(positions)


def certified_min(model, spline, samples_per_span: int = 16, tol: float = CERTIFY_TOLERANCE,
                  max_evaluations: int = 200000):
    """The least distance over the whole trajectory, certified within ``tol`` [m].

    Args:
        model: the :class:`~robopath.robot.collision.ClearanceModel`.
        spline: the timed joint trajectory.
        samples_per_span: the initial sampling per span (both ends included).
        tol: the certified bound is within this of the least distance found [m].
        max_evaluations: a cap on distance queries (the bound then stays as far as reached).

    Returns:
        The least distance found, its certified lower bound, where and when
        (:class:`robopath.robot.collision.Clearance`).
    """
    from ..robot.collision import Clearance as ClearanceResult   # the robot's result type

    t = spline.sample_times(samples_per_span)
    d_all = model.pair_distances(spline(t))
    d = d_all.min(axis=1)
    speed = speed_bound(model, spline)
    i = int(np.argmin(d))
    best, best_t, best_pair = float(d[i]), float(t[i]), int(np.argmin(d_all[i]))
    evaluations = len(t)
    stack = [(float(t[k]), float(t[k + 1]), float(d[k]), float(d[k + 1]))
             for k in range(len(t) - 1)]
    bound = best
    while stack:
        a, b, da, db = stack.pop()
        span = int(np.clip(np.searchsorted(spline.times, 0.5 * (a + b), side="right") - 1, 0,
                           len(spline.h) - 1))
        lb = 0.5 * (da + db) - 0.5 * speed[span] * (b - a)
        if lb >= best - tol or evaluations >= max_evaluations or b - a < 1e-12:
            bound = min(bound, lb)
            continue
        m = 0.5 * (a + b)
        dm_all = model.pair_distances(spline(np.array([m])))[0]
        evaluations += 1
        dm = float(dm_all.min())
        if dm < best:
            best, best_t, best_pair = dm, m, int(np.argmin(dm_all))
        stack.append((a, m, da, dm))
        stack.append((m, b, dm, db))
    arm, k = model.pairs[best_pair]
    ob = model.obstacles[k]
    return ClearanceResult(best, float(min(bound, best)), model.links[arm], ob.key, ob.label,
                           best_t, evaluations)


@register
class Clearance(SampledFamily):
    """The least distance between the arm and the obstacles [m] (lower limit only)."""

    name = "clearance"

    magnitudes = {"*": (0.0, 1e3)}
    order = 80
    dimension = fixed("m")
    time_power = 0
    second_order = ("q",)           # a function of the positions only
    per_joint = False
    two_sided = True
    limit_kind = "lower"
    #: With obstacles and no limit given: no contact.
    default_lower = 0.0
    csv = False                      # a distance query per sample: reported by its minimum
    reported_unlimited = False       # where there are obstacles (active)
    plot = Panel("clearance.png", "clearance", 7, "clearance", overview=False,
                 drawing="clearance")
    optimiser_margin = OPTIMISER_MARGIN
    #: The gradient optimiser measures clearance margins in at least this [m] (a limit of 0 or
    #: 0.1 mm would make its feasibility test sub-nanometre).
    margin_scale = 0.01
    #: The optimisers refine the sampled clearance when it comes within this of its limit [m].
    refine_within = 0.02

    def active(self, robot, limits) -> bool:
        return robot is not None and robot.clearance_model is not None

    def columns(self, robot, q, v, a, tip_method):
        return robot.clearance_model.distances(q)[:, None]

    def certified(self, evaluator, sp):
        res = certified_min(evaluator.robot.clearance_model, sp, evaluator.samples_per_span)
        return res

    def json_entry(self, v, joint_units, system="user"):
        return {"min": float(v.info.get("min", v.min[0])), "max": finite_or_none(v.max[0]),
                "lower": finite_or_none(v.lower[0]), "bound": finite_or_none(v.min[0])}

    def json_extra(self, v):
        if not v.info:
            return None
        info = v.info
        return {"min": info["min"], "link": info["link"], "obstacle": info["obstacle"],
                "time": info["time"], "bound": info["bound"], "lower": finite_or_none(v.lower[0])}

    def table_rows(self, entry, v, joint_names, joint_units, system="user"):
        info = v.info if v is not None else {}
        where = f" ({info['link']} / {info['obstacle_label']})" if info else ""
        return [(f"clearance [m]{where}", entry["min"], None, entry["lower"], None, 4)]

    def violation_lines(self, v, joint_names, joint_units, system="user"):
        if v.min[0] < v.lower[0] and "bound" in v.info and v.info.get("link"):
            # What the certified re-check found: a collision, an approach closer than the
            # limit, or only its certified bound below it.
            from ..robot.collision import clearance_violation

            return [clearance_violation(v.info, float(v.lower[0]))]
        return super().violation_lines(v, joint_names, joint_units, system)

    def violation_detail(self, v: Any) -> str:
        if v.info.get("link"):
            return f" (link {v.info['link']!r} and {v.info['obstacle_label']})"
        return ""
