"""The tip's speed along the path (process paths: gluing, welding, cutting need a bounded feed)."""

from __future__ import annotations

import numpy as np

from ..units import fixed
from .family import Panel, SampledFamily, register

__all__ = ["TipSpeed"]


@register
class TipSpeed(SampledFamily):
    """Magnitude of the tip's linear velocity, ``|J(q) qdot|`` [m/s] (upper limit only)."""

    name = "tip_speed"

    magnitudes = {"*": (1e-6, 1e4)}
    order = 70
    dimension = fixed("m/s")
    time_power = 1
    second_order = ("q", "v")       # no acceleration in it
    per_joint = False
    two_sided = False
    limit_kind = "upper"
    plot = Panel("tip_speed.png", "tip speed", 8, "tip speed")
    reported_unlimited = False

    def columns(self, robot, q, v, a, tip_method):
        return np.linalg.norm(robot.tip_velocity(q, v), axis=1)[:, None]
