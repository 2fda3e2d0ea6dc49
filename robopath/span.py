"""The cubic spline on one span, from that span's own variables (the sparse programme's view).

On span ``i`` at fraction ``s`` (``tau = s h_i``), with ``c0 = ((1-s)^3 - (1-s))/6`` and
``c1 = (s^3 - s)/6``::

    q(s)   = P_i (1-s) + P_i+1 s + h_i^2 (W_i c0 + W_i+1 c1)
    q'(s)  = (P_i+1 - P_i) / h_i + h_i (W_i (1 - 3 (1-s)^2) + W_i+1 (3 s^2 - 1)) / 6
    q''(s) = W_i (1-s) + W_i+1 s

with ``P`` the knot positions and ``W`` the knot accelerations (eq. 3.27-3.29). The exact
families' sparse rows (:class:`~robopath.constraints.family.SpanRows`) and the programme
(:mod:`robopath.optimize.programme`) evaluate the spline here, with its partial derivatives.
NumPy only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SpanState", "local_state", "span_state"]


@dataclass
class SpanState:
    """The joint state at fractions of spans, with its partial derivatives.

    Every array has a leading (r,) axis of points, then the joint axis J where there is one.

    Attributes:
        span: the span of each point (r,).
        s: the fraction of each point in its span (r,) [-].
        q, v, a: positions, velocities, accelerations (r, J) [SI].
        dq, dv, da: their derivatives with respect to the span's local variables
            ``(h, P_i, P_i+1, W_i, W_i+1)``: (r, J, 5); the h column holds ``d/dh_i``.
    """

    span: np.ndarray
    s: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    dq: np.ndarray
    dv: np.ndarray
    da: np.ndarray


def local_state(hi: np.ndarray, p0: np.ndarray, p1: np.ndarray, w0: np.ndarray,
                w1: np.ndarray, s: np.ndarray, derivatives: bool = True) -> SpanState:
    """Evaluate the spline on one span per point, from that span's own variables.

    Args:
        hi: each point's span interval (r,) [s].
        p0, p1: the span's knot positions at its start and end (r, J).
        w0, w1: the span's knot accelerations (r, J).
        s: fraction per point (r,), or (r, J) for a per-joint fraction.
        derivatives: also compute the partial derivatives.

    Returns:
        The state (``span`` is None).
    """
    hh = hi[:, None]
    ss = s if np.ndim(s) == 2 else np.asarray(s)[:, None]
    u = 1.0 - ss
    c0, c1 = (u ** 3 - u) / 6.0, (ss ** 3 - ss) / 6.0
    d0, d1 = (1.0 - 3.0 * u ** 2) / 6.0, (3.0 * ss ** 2 - 1.0) / 6.0
    bend = w0 * c0 + w1 * c1
    slope = (p1 - p0) / hh
    tilt = w0 * d0 + w1 * d1
    q = p0 * u + p1 * ss + hh ** 2 * bend
    v = slope + hh * tilt
    a = w0 * u + w1 * ss
    dq = dv = da = None
    if derivatives:
        shape = q.shape + (5,)
        dq, dv, da = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        ones = np.ones_like(q)
        dq[..., 0], dq[..., 1], dq[..., 2] = 2 * hh * bend, u * ones, ss * ones
        dq[..., 3], dq[..., 4] = hh ** 2 * c0 * ones, hh ** 2 * c1 * ones
        dv[..., 0] = -slope / hh + tilt
        dv[..., 1], dv[..., 2] = -ones / hh, ones / hh
        dv[..., 3], dv[..., 4] = hh * d0 * ones, hh * d1 * ones
        da[..., 3], da[..., 4] = u * ones, ss * ones
    return SpanState(None, np.asarray(s), q, v, a, dq, dv, da)


def span_state(h: np.ndarray, P: np.ndarray, W: np.ndarray, span: np.ndarray, s: np.ndarray,
               derivatives: bool = True) -> SpanState:
    """Evaluate the spline (module docstring) at fraction ``s`` of span ``span``.

    Args:
        h: intervals (m,) [s].
        P: knot positions (m+1, J).
        W: knot accelerations (m+1, J).
        span: span index per point (r,).
        s: fraction per point (r,), or (r, J) for a per-joint fraction.
        derivatives: also compute the partial derivatives.

    Returns:
        The state.
    """
    st = local_state(h[span], P[span], P[span + 1], W[span], W[span + 1], s, derivatives)
    st.span = span
    return st
