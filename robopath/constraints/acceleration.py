"""Joint acceleration (eq. 4.13): linear per span, so its extremes are at the knots."""

from __future__ import annotations

import numpy as np

from ..units import derivative
from .family import ExactFamily, Panel, register

__all__ = ["Acceleration"]


@register
class Acceleration(ExactFamily):
    """Joint acceleration [rad/s^2, m/s^2]."""

    name = "acceleration"

    magnitudes = {"deg": (1e-3, 1e8), "m": (1e-5, 1e6)}
    order = 30
    dimension = derivative(2)
    time_power = 2
    derivative_order = 2
    must_allow_zero = True
    scara_dat = True
    toppra = "acceleration"
    plot = Panel("joint_accelerations.png", "accelerations", 3, "joint acceleration")
    #: Linear in time on a span: the extremes are the knot accelerations W themselves, which
    #: the sparse programme bounds as variables.
    knot_bounds = True

    def batch_extremes(self, batch):
        return batch.acc.min(axis=1), batch.acc.max(axis=1)

    def candidates(self, sp):
        return sp.acc, np.repeat(sp.times[:, None], sp.n_joints, axis=1)

    def smooth(self, sp):
        return sp.acc
