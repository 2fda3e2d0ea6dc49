"""Joint position (eq. 4.3): cubic per span, extremes at the knots or where the velocity is zero."""

from __future__ import annotations

import numpy as np

from ..span import local_state
from ..units import POSITION
from .family import ExactFamily, Panel, SpanRows, register

__all__ = ["Position", "quadratic_roots", "root_rows"]


def quadratic_roots(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Real roots of a x^2 + b x + c elementwise (NaN where none); linear when a is ~0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - 4 * a * c
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
        small = np.abs(a) <= 1e-12 * (np.abs(b) + np.abs(c) + 1e-300)
        qq = -0.5 * (b + np.copysign(sq, b))
        r1 = np.where(small, -c / b, qq / a)
        r2 = np.where(small, np.nan, c / qq)
    return r1, r2


@register
class Position(ExactFamily):
    """Joint position [rad, m]."""

    name = "position"

    magnitudes = {"deg": (0.0, 1e6), "m": (0.0, 1e4)}
    order = 10
    dimension = POSITION
    time_power = 0
    derivative_order = 0
    scara_dat = True
    from_urdf = True
    toppra = "path"                 # TOPP-RA follows the path: its positions are given
    plot = Panel("joint_positions.png", "positions", 1, "joint angle",
                 linear_axis="joint position", mixed_axis="joint position", knots=True)
    #: The batched check bounds each span by its knots widened by max |velocity| x h (a
    #: rigorous bound); the exact extremes are taken where that bound reaches a limit.
    batch_bound = True

    def batch_extremes(self, batch):
        vmin, vmax = batch.velocity_range()
        reach = np.maximum(vmax, -vmin) * batch.H[:, :, None]
        k = batch.knots
        kmax, kmin = np.maximum(k[:-1], k[1:]), np.minimum(k[:-1], k[1:])
        return (kmin - reach).min(axis=1), (kmax + reach).max(axis=1)

    def sparse_rows(self):
        # Per span and joint, the largest and the smallest position over the span, at the
        # velocity's roots: each row follows the smaller (root0) or the larger (root1) one.
        return [SpanRows("root0", lambda *x: root_rows(*x, larger=False),
                         hessian=lambda *x: root_rows(*x, larger=False, hessian=True)),
                SpanRows("root1", lambda *x: root_rows(*x, larger=True),
                         hessian=lambda *x: root_rows(*x, larger=True, hessian=True))]

    def candidates(self, sp):
        J = sp.n_joints
        tk = np.repeat(sp.times[:, None], J, axis=1)
        span_start = np.repeat(sp.times[:-1, None], J, axis=1)
        a0, jerk, v0, q0 = sp.acc[:-1], sp.jerk, sp.vel[:-1], sp.knots[:-1]
        hh = sp.h[:, None]
        pos, pos_t = [sp.knots], [tk]
        for root in quadratic_roots(0.5 * jerk, a0, v0):
            inside = (root > 0) & (root < hh)
            r = np.where(inside, root, 0.0)
            pos.append(np.where(inside, q0 + r * (v0 + r * (a0 / 2 + r * jerk / 6)), q0))
            pos_t.append(span_start + r)
        return np.concatenate(pos), np.concatenate(pos_t)

    def smooth(self, sp):
        a0, jerk, v0 = sp.acc[:-1], sp.jerk, sp.vel[:-1]
        hh = sp.h[:, None]
        pos = [sp.knots]
        # Where the velocity has no real root, both candidates sit at the vertex of its
        # parabola (where the roots meet as they vanish): continuous in the intervals.
        with np.errstate(divide="ignore", invalid="ignore"):
            vertex = np.where(np.abs(jerk) > 1e-300, -a0 / jerk, 0.0)
        # Each candidate follows one root continuously, the smaller or the larger: the
        # roots' own order swaps with the sign of a0, which would make each candidate jump to
        # the other root as a knot acceleration crosses zero.
        r0, r1 = quadratic_roots(0.5 * jerk, a0, v0)
        both = ~(np.isnan(r0) | np.isnan(r1))
        for root in (np.where(both, np.minimum(r0, r1), r0),
                     np.where(both, np.maximum(r0, r1), r1)):
            r = np.clip(np.where(np.isnan(root), vertex, root), 0.0, hh)
            pos.append(sp.knots[:-1] + r * (v0 + r * (a0 / 2 + r * jerk / 6)))
        return np.concatenate(pos)


def root_rows(hi, p0, p1, w0, w1, larger: bool, hessian: bool = False):
    """The position of one joint on one span at a root of its velocity, with its derivatives.

    Each row follows one root continuously, the smaller (``larger=False``) or the larger
    fraction of the span; where the velocity has no real root the position is taken at the
    velocity's vertex, whose motion is added by the chain rule. At an interior root the
    position's derivative along the span vanishes, so the derivative at a fixed fraction is
    exact (the envelope theorem).

    Args:
        hi, p0, p1, w0, w1: each row's span variables (r,) [s, rad, rad/s^2].
        larger: follow the larger root.
        hessian: return the local Hessians (r, 5, 5) instead: the fixed-fraction second
            derivatives and, for a moving interior root, the envelope's term
            ``-F_ps F_ps^T / F_ss``; central differences of the exact gradient at the vertex.

    Returns:
        ``(values (r,), derivatives (r, 5))`` in ``(h, P_i, P_i+1, W_i, W_i+1)``, or the
        Hessians [SI].
    """
    dw = w0 - w1
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(np.abs(dw) > 1e-300, w0 / dw, 0.0)
    a2, a1 = -hi * dw / 2, hi * w0
    r0, r1 = quadratic_roots(a2, a1, (p1 - p0) / hi - hi * (2 * w0 + w1) / 6)
    # quadratic_roots' own order swaps with the sign of the linear coefficient (h w0): as w0
    # crosses zero each row would jump to the other root.
    both = ~(np.isnan(r0) | np.isnan(r1))
    root = np.where(both, np.maximum(r0, r1), r1) if larger else \
        np.where(both, np.minimum(r0, r1), r0)
    none = np.isnan(root)
    raw = np.where(none, vertex, root)
    s = np.clip(raw, 0.0, 1.0)
    inside = (raw > 0) & (raw < 1)
    moving = inside & ~none
    at_vertex = inside & none
    st = local_state(hi, p0[:, None], p1[:, None], w0[:, None], w1[:, None], s)
    if not hessian:
        d = st.dq[:, 0].copy()
        if np.any(at_vertex):
            # f = F(s_v(p), p): + F_s ds_v/dp, F_s = h v(s_v), s_v = w0 / (w0 - w1).
            Fs = hi * st.v[:, 0]
            with np.errstate(divide="ignore", invalid="ignore"):
                d[:, 3] += np.where(at_vertex, Fs * (-w1) / dw ** 2, 0.0)
                d[:, 4] += np.where(at_vertex, Fs * w0 / dw ** 2, 0.0)
        return st.q[:, 0], d
    r = len(hi)
    u = 1.0 - s
    H = np.zeros((r, 5, 5))
    c0, c1 = (u ** 3 - u) / 6.0, (s ** 3 - s) / 6.0
    H[:, 0, 0] = 2 * (w0 * c0 + w1 * c1)
    H[:, 0, 3] = H[:, 3, 0] = 2 * hi * c0
    H[:, 0, 4] = H[:, 4, 0] = 2 * hi * c1
    # F_s = h v(s), F_ss = h^2 a(s); F_ps = h dv/dp (+ v for h, which is 0 at a root).
    Fss = hi ** 2 * st.a[:, 0]
    Fps = hi[:, None] * st.dv[:, 0]
    Fps[:, 0] += st.v[:, 0]
    H += envelope(Fps, Fss, moving)
    if np.any(at_vertex):
        # The position at the velocity's vertex: central differences of the exact gradient
        # (forward ones were off by 3e-6 of the largest entry: their O(step) error).
        # All ten moved copies of the rows in one call.
        k = np.flatnonzero(at_vertex)
        nk = len(k)
        local = [hi[k], p0[k], p1[k], w0[k], w1[k]]
        steps = [1e-6 * np.maximum(np.abs(local[t]), 1e-3 if t == 0 else 1.0)
                 for t in range(5)]
        moved = [np.tile(x, 10) for x in local]
        for t in range(5):
            moved[t][2 * t * nk:(2 * t + 1) * nk] += steps[t]
            moved[t][(2 * t + 1) * nk:(2 * t + 2) * nk] -= steps[t]
        d_all = root_rows(*moved, larger=larger)[1].reshape(10, nk, 5)
        for t in range(5):
            H[k, :, t] = (d_all[2 * t] - d_all[2 * t + 1]) / (2 * steps[t][:, None])
        H[k] = 0.5 * (H[k] + H[k].transpose(0, 2, 1))
    return H


def envelope(Fps: np.ndarray, Fss: np.ndarray, moving: np.ndarray) -> np.ndarray:
    """The envelope's Hessian term ``-F_ps F_ps^T / F_ss`` (r, 5, 5) where a row's fraction
    moves with the variables (``moving``; zero elsewhere)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where((moving & (np.abs(Fss) > 1e-300))[:, None, None],
                        -Fps[:, :, None] * Fps[:, None, :] / np.where(
                            np.abs(Fss) > 1e-300, Fss, 1.0)[:, None, None], 0.0)
