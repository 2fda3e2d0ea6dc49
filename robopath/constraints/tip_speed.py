"""The tip's speed along the path (process paths: gluing, welding, cutting need a bounded feed)."""

from __future__ import annotations

import numpy as np

from .family import SampledFamily, register

__all__ = ["TipSpeed"]


@register
class TipSpeed(SampledFamily):
    """Magnitude of the tip's linear velocity, ``|J(q) qdot|`` [m/s] (upper limit only)."""

    name = "tip_speed"
    time_power = 1
    second_order = ("q", "v")       # no acceleration in it
    per_joint = False
    two_sided = False

    def active(self, robot, limits) -> bool:
        # Only where limited: an unlimited tip speed costs every evaluation and means nothing.
        return limits.tip_speed is not None and hasattr(robot, "tip_velocity")

    def bounds(self, limits, n_joints):
        speed = limits.tip_speed
        return np.array([-np.inf]), np.array([np.inf if speed is None else float(speed)])

    def columns(self, robot, q, v, a, tip_method):
        return np.linalg.norm(robot.tip_velocity(q, v), axis=1)[:, None]
