"""Joint velocity (eq. 4.11): quadratic per span, extremes at the knots or where the
acceleration crosses zero."""

from __future__ import annotations

import numpy as np

from .family import ExactFamily, register

__all__ = ["Velocity"]


@register
class Velocity(ExactFamily):
    """Joint velocity [rad/s, m/s]."""

    name = "velocity"
    time_power = 1

    def candidates(self, sp):
        J = sp.n_joints
        tk = np.repeat(sp.times[:, None], J, axis=1)
        span_start = np.repeat(sp.times[:-1, None], J, axis=1)
        a0, a1, jerk, v0 = sp.acc[:-1], sp.acc[1:], sp.jerk, sp.vel[:-1]
        hh = sp.h[:, None]
        crossing = a0 * a1 < 0
        with np.errstate(divide="ignore", invalid="ignore"):
            tau = np.where(crossing, a0 / (a0 - a1) * hh, 0.0)
        vbar = np.where(crossing, v0 + a0 * tau + 0.5 * jerk * tau ** 2, v0)
        return np.concatenate([sp.vel, vbar]), np.concatenate([tk, span_start + tau])

    def smooth(self, sp):
        a0, a1, jerk, v0 = sp.acc[:-1], sp.acc[1:], sp.jerk, sp.vel[:-1]
        hh = sp.h[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            tau = np.where(np.abs(a0 - a1) > 1e-300, a0 / (a0 - a1), 0.0)
        tau = np.clip(tau, 0.0, 1.0) * hh
        vbar = v0 + a0 * tau + 0.5 * jerk * tau ** 2
        return np.concatenate([sp.vel, vbar])
