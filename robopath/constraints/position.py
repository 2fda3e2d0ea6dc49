"""Joint position (eq. 4.3): cubic per span, extremes at the knots or where the velocity is zero."""

from __future__ import annotations

import numpy as np

from .family import ExactFamily, register

__all__ = ["Position", "quadratic_roots"]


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
    time_power = 0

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
