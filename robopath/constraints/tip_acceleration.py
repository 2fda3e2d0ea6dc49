"""The tip's linear acceleration magnitude (eq. 4.16); sampled."""

from __future__ import annotations

import numpy as np

from ..units import fixed
from .family import Panel, SampledFamily, register

__all__ = ["TipAcceleration"]


@register
class TipAcceleration(SampledFamily):
    """Magnitude of the tip's linear (classical) acceleration [m/s^2]."""

    name = "tip_acceleration"

    magnitudes = {"*": (1e-6, 1e6)}
    order = 60
    dimension = fixed("m/s^2")
    time_power = 2
    per_joint = False
    two_sided = False
    limit_kind = "upper"
    scara_dat = True
    report_method = "closed-form"
    plot = Panel("tip_acceleration.png", "end-effector acceleration", 6, "tip acceleration")

    def columns(self, robot, q, v, a, tip_method):
        acc = robot.tip_acceleration(q, v, a, method=tip_method)
        return np.linalg.norm(acc, axis=1)[:, None]

    def derivative_note(self, robot, tip_method):
        g = robot.geometry
        if tip_method == "closed-form" and g is not None and g.two_link is not None:
            return "analytic (eq. 2.46)"
        return self.derivative_method

    def derivatives(self, robot, q, v, a, tip_method):
        # Analytic for the closed-form 2R (d|x| = x.dx / |x|), central differences otherwise.
        parts = robot.tip_acceleration_derivatives(q, v, a) if tip_method == "closed-form" \
            else None
        if parts is None:
            return super().derivatives(robot, q, v, a, tip_method)
        acc = robot.tip_acceleration(q, v, a, method=tip_method)
        norm = np.maximum(np.linalg.norm(acc, axis=1), 1e-300)
        unit = acc / norm[:, None]
        return tuple(np.einsum("kd,kdj->kj", unit, p)[:, None, :] for p in parts)
