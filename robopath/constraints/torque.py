"""Joint torque (eq. 4.15): Pinocchio's RNEA on the robot model, gravity included; sampled."""

from __future__ import annotations

from .family import SampledFamily, register

__all__ = ["Torque"]


@register
class Torque(SampledFamily):
    """Joint torque [N m] (force [N] for a prismatic joint)."""

    name = "torque"

    def columns(self, robot, q, v, a, tip_method):
        return robot.torques(q, v, a)
