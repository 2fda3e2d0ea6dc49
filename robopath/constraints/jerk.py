"""Joint jerk (eq. 4.14): constant on each span."""

from __future__ import annotations

import numpy as np

from .family import ExactFamily, register

__all__ = ["Jerk"]


@register
class Jerk(ExactFamily):
    """Joint jerk [rad/s^3, m/s^3]."""

    name = "jerk"
    time_power = 3

    def candidates(self, sp):
        return sp.jerk, np.repeat(sp.times[:-1, None], sp.n_joints, axis=1)

    def smooth(self, sp):
        return sp.jerk
