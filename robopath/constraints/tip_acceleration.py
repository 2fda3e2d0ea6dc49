"""The tip's linear acceleration magnitude (eq. 4.16); sampled."""

from __future__ import annotations

import numpy as np

from .family import SampledFamily, register

__all__ = ["TipAcceleration"]


@register
class TipAcceleration(SampledFamily):
    """Magnitude of the tip's linear (classical) acceleration [m/s^2]."""

    name = "tip_acceleration"
    per_joint = False
    two_sided = False

    def bounds(self, limits, n_joints):
        tip = limits.tip_acceleration
        return np.array([-np.inf]), np.array([np.inf if tip is None else float(tip)])

    def columns(self, robot, q, v, a, tip_method):
        acc = robot.tip_acceleration(q, v, a, method=tip_method)
        return np.linalg.norm(acc, axis=1)[:, None]
