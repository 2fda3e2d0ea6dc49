"""Joint acceleration (eq. 4.13): linear per span, so its extremes are at the knots."""

from __future__ import annotations

import numpy as np

from .family import ExactFamily, register

__all__ = ["Acceleration"]


@register
class Acceleration(ExactFamily):
    """Joint acceleration [rad/s^2, m/s^2]."""

    name = "acceleration"
    time_power = 2

    def candidates(self, sp):
        return sp.acc, np.repeat(sp.times[:, None], sp.n_joints, axis=1)

    def smooth(self, sp):
        return sp.acc
