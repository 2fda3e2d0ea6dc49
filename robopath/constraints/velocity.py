"""Joint velocity (eq. 4.11): quadratic per span, extremes at the knots or where the
acceleration crosses zero."""

from __future__ import annotations

import numpy as np

from ..span import local_state
from ..units import derivative
from .family import ExactFamily, Panel, SpanRows, register
from .position import envelope

__all__ = ["Velocity"]


@register
class Velocity(ExactFamily):
    """Joint velocity [rad/s, m/s]."""

    name = "velocity"

    magnitudes = {"deg": (1e-3, 1e6), "m": (1e-5, 1e4)}
    order = 20
    dimension = derivative(1)
    time_power = 1
    derivative_order = 1
    must_allow_zero = True
    scara_dat = True
    from_urdf = True
    toppra = "velocity"
    plot = Panel("joint_velocities.png", "velocities", 2, "joint velocity")

    def batch_extremes(self, batch):
        vmin, vmax = batch.velocity_range()
        return vmin.min(axis=1), vmax.max(axis=1)

    def sparse_rows(self):
        # At the inner knots (the end knots are at rest by the spline equations) and at
        # each span's acceleration zero (the vertex), clipped to the span.
        return [SpanRows("knot", lambda *x: vertex_rows(*x, at_knot=True), first=1,
                         hessian=lambda *x: vertex_rows(*x, at_knot=True, hessian=True)),
                SpanRows("vertex", vertex_rows,
                         hessian=lambda *x: vertex_rows(*x, hessian=True))]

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


def vertex_rows(hi, p0, p1, w0, w1, at_knot: bool = False, hessian: bool = False):
    """The velocity of one joint on one span at its start or where its acceleration is zero.

    Args:
        hi, p0, p1, w0, w1: each row's span variables (r,) [s, rad, rad/s^2].
        at_knot: at the span's start (fraction 0), else at the acceleration's zero (the
            velocity's vertex) clipped to the span, where its derivative along the span
            vanishes (the derivative at a fixed fraction is then exact).
        hessian: return the local Hessians (r, 5, 5) instead (with the envelope's term where
            the vertex moves).

    Returns:
        ``(values (r,), derivatives (r, 5))`` in ``(h, P_i, P_i+1, W_i, W_i+1)``, or the
        Hessians [SI].
    """
    r = len(hi)
    dw = w0 - w1
    if at_knot:
        s = np.zeros(r)
        moving = np.zeros(r, dtype=bool)
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            vertex = np.where(np.abs(dw) > 1e-300, w0 / dw, 0.0)
        s = np.clip(vertex, 0.0, 1.0)
        moving = (vertex > 0) & (vertex < 1)
    st = local_state(hi, p0[:, None], p1[:, None], w0[:, None], w1[:, None], s)
    if not hessian:
        return st.v[:, 0], st.dv[:, 0].copy()
    u = 1.0 - s
    H = np.zeros((r, 5, 5))
    d0, d1 = (1.0 - 3.0 * u ** 2) / 6.0, (3.0 * s ** 2 - 1.0) / 6.0
    H[:, 0, 0] = 2 * (p1 - p0) / hi ** 3
    H[:, 0, 1] = H[:, 1, 0] = 1 / hi ** 2
    H[:, 0, 2] = H[:, 2, 0] = -1 / hi ** 2
    H[:, 0, 3] = H[:, 3, 0] = d0
    H[:, 0, 4] = H[:, 4, 0] = d1
    # F_s = h a(s), F_ss = h (w1 - w0); F_ps = (a(s), 0, 0, h (1-s), h s).
    Fss = -hi * dw
    Fps = np.zeros((r, 5))
    Fps[:, 0] = st.a[:, 0]
    Fps[:, 3], Fps[:, 4] = hi * u, hi * s
    return H + envelope(Fps, Fss, moving)
