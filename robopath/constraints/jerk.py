"""Joint jerk (eq. 4.14): constant on each span."""

from __future__ import annotations

import numpy as np

from ..units import derivative
from .family import ExactFamily, Panel, SpanRows, register

__all__ = ["Jerk", "span_rows"]


@register
class Jerk(ExactFamily):
    """Joint jerk [rad/s^3, m/s^3]."""

    name = "jerk"

    magnitudes = {"deg": (1e-3, 1e10), "m": (1e-5, 1e8)}
    order = 40
    dimension = derivative(3)
    time_power = 3
    derivative_order = 3
    screened = False    # bang-bang at an optimum, smooth at a start (Family.screened)
    must_allow_zero = True
    scara_dat = True
    plot = Panel("joint_jerks.png", "jerks", 4, "joint jerk", steps=True)

    def candidates(self, sp):
        return sp.jerk, np.repeat(sp.times[:-1, None], sp.n_joints, axis=1)

    def smooth(self, sp):
        return sp.jerk

    def batch_extremes(self, batch):
        return batch.jerk.min(axis=1), batch.jerk.max(axis=1)

    def sparse_rows(self):
        return [SpanRows("span", span_rows, hessian=lambda *x: span_rows(*x, hessian=True))]


def span_rows(hi, p0, p1, w0, w1, hessian: bool = False):
    """The jerk of one joint on one span, ``(W_i+1 - W_i) / h_i``, with its derivatives.

    Returns:
        ``(values (r,), derivatives (r, 5))`` in ``(h, P_i, P_i+1, W_i, W_i+1)``, or with
        ``hessian`` the local Hessians (r, 5, 5) [SI].
    """
    dw = w1 - w0
    if hessian:
        H = np.zeros((len(hi), 5, 5))
        H[:, 0, 0] = 2 * dw / hi ** 3
        H[:, 0, 3] = H[:, 3, 0] = 1 / hi ** 2
        H[:, 0, 4] = H[:, 4, 0] = -1 / hi ** 2
        return H
    d = np.zeros((len(hi), 5))
    d[:, 0] = -dw / hi ** 2
    d[:, 3], d[:, 4] = -1 / hi, 1 / hi
    return dw / hi, d
