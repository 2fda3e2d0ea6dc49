"""The closed-form dynamics of a planar arm of two revolute joints: the optimisers' fast path.

For two revolute joints on parallel axes (any offsets, axis signs, locked links, payload,
gravity in any direction), the torques are linear in nine base parameters (the thesis's eq.
2.45 in a regressor form)::

    tau = Y(q, v, a) pi,   pi = (a, b, c, d, e, g1, g2, g3, g4)

with the mass matrix ``M11 = a + 2 (b cos q2 + c sin q2)``, ``M12 = d + sig (b cos q2 + c sin q2)``,
``M22 = e`` (``sig = +-1``: whether the axes point the same way), the Coriolis and centrifugal
terms from its Christoffel symbols, and gravity ``g1 cos q1 + g2 sin q1 + g3 cos(q1 + sig q2) +
g4 sin(q1 + sig q2)`` (the second pair also acting on joint 2, times ``sig``).

The parameters are identified from Pinocchio's RNEA on the model itself (least squares on
random states) and the fit is verified on other random states: it is used only where it
reproduces RNEA to 1e-10 relative (so never for an arm it does not describe, e.g. a mimic
joint that moves a third link). The independent re-check always uses Pinocchio. Vectorised, it
is about a hundred times faster than RNEA called per sample from Python, and it has analytic
first derivatives (the sparse optimiser's torque rows).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

__all__ = ["TwoLinkDynamics", "identify"]


def _regressor(q: np.ndarray, v: np.ndarray, a: np.ndarray, sig: float) -> np.ndarray:
    """Y (k, 2, 9) of the module docstring."""
    q1, q2 = q[:, 0], q[:, 1]
    v1, v2 = v[:, 0], v[:, 1]
    a1, a2 = a[:, 0], a[:, 1]
    c2, s2 = np.cos(q2), np.sin(q2)
    cg, sg = np.cos(q1 + sig * q2), np.sin(q1 + sig * q2)
    Y = np.zeros((len(q), 2, 9))
    Y[:, 0, 0] = a1
    Y[:, 0, 1] = 2 * c2 * a1 + sig * c2 * a2 - 2 * s2 * v1 * v2 - sig * s2 * v2 ** 2
    Y[:, 0, 2] = 2 * s2 * a1 + sig * s2 * a2 + 2 * c2 * v1 * v2 + sig * c2 * v2 ** 2
    Y[:, 0, 3] = a2
    Y[:, 0, 5], Y[:, 0, 6], Y[:, 0, 7], Y[:, 0, 8] = np.cos(q1), np.sin(q1), cg, sg
    Y[:, 1, 1] = sig * c2 * a1 + s2 * v1 ** 2
    Y[:, 1, 2] = sig * s2 * a1 - c2 * v1 ** 2
    Y[:, 1, 3] = a1
    Y[:, 1, 4] = a2
    Y[:, 1, 7], Y[:, 1, 8] = sig * cg, sig * sg
    return Y


class TwoLinkDynamics:
    """Identified closed-form dynamics of a planar 2R arm (module docstring).

    Attributes:
        params: the nine base parameters.
        sig: +1 when the two axes point the same way, -1 when opposite.
        residual: the verification's largest relative error against RNEA [-].
    """

    def __init__(self, params: np.ndarray, sig: float, residual: float) -> None:
        self.params = np.asarray(params, dtype=float)
        self.sig = float(sig)
        self.residual = float(residual)

    def torques(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Joint torques (k, 2) [N m] at the states (k, 2)."""
        return _regressor(q, v, a, self.sig) @ self.params

    def derivatives(self, q: np.ndarray, v: np.ndarray, a: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(dtau/dq, dtau/dv, dtau/da)``, each (k, 2, 2): ``[s, i, j] = d tau_i / d x_j``."""
        a_, b, c, d, e, g1, g2, g3, g4 = self.params
        sig = self.sig
        q1, q2 = q[:, 0], q[:, 1]
        v1, v2 = v[:, 0], v[:, 1]
        a1, a2 = a[:, 0], a[:, 1]
        c2, s2 = np.cos(q2), np.sin(q2)
        cg, sg = np.cos(q1 + sig * q2), np.sin(q1 + sig * q2)
        k = len(q)
        beta = -b * s2 + c * c2                   # d/dq2 of (b c2 + c s2)
        dbeta = -b * c2 - c * s2                  # d beta / dq2
        gra = -g3 * sg + g4 * cg                  # d/dq1 of g3 cg + g4 sg
        dM = np.zeros((k, 2, 2))
        dM[:, 0, 0] = 2 * (b * c2 + c * s2) + a_
        dM[:, 0, 1] = dM[:, 1, 0] = d + sig * (b * c2 + c * s2)
        dM[:, 1, 1] = e
        dq = np.zeros((k, 2, 2))
        # tau1 = M11 a1 + M12 a2 + 2 beta v1 v2 + sig beta v2^2 + g1 c1 + g2 s1 + g3 cg + g4 sg
        dq[:, 0, 0] = -g1 * np.sin(q1) + g2 * np.cos(q1) + gra
        dq[:, 0, 1] = 2 * beta * a1 + sig * beta * a2 + (2 * v1 * v2 + sig * v2 ** 2) * dbeta \
            + sig * gra
        # tau2 = M21 a1 + e a2 - beta v1^2 + sig (g3 cg + g4 sg)
        dq[:, 1, 0] = sig * gra
        dq[:, 1, 1] = sig * beta * a1 - dbeta * v1 ** 2 + gra     # sig * sig = 1
        dv = np.zeros((k, 2, 2))
        dv[:, 0, 0] = 2 * beta * v2
        dv[:, 0, 1] = 2 * beta * v1 + 2 * sig * beta * v2
        dv[:, 1, 0] = -2 * beta * v1
        return dq, dv, dM


def identify(rnea: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray], sig: float,
             tolerance: float = 1e-10, seed: int = 0) -> TwoLinkDynamics | None:
    """Fit the closed form to ``rnea`` and verify it, or None where it does not describe it.

    Args:
        rnea: the reference torques (k, 2) of states (k, 2) each.
        sig: the axes' relative sign (+1 or -1).
        tolerance: the largest relative error accepted on the verification states [-].
        seed: the random states' seed.
    """
    rng = np.random.default_rng(seed)

    def states(n: int):
        return (rng.uniform(-np.pi, np.pi, (n, 2)), rng.uniform(-3, 3, (n, 2)),
                rng.uniform(-10, 10, (n, 2)))

    q, v, a = states(40)
    Y = _regressor(q, v, a, sig).reshape(-1, 9)
    tau = rnea(q, v, a).reshape(-1)
    params, *_ = np.linalg.lstsq(Y, tau, rcond=None)
    q, v, a = states(40)
    ref = rnea(q, v, a)
    fit = _regressor(q, v, a, sig) @ params
    scale = max(float(np.max(np.abs(ref))), 1e-12)
    residual = float(np.max(np.abs(fit - ref))) / scale
    if not np.isfinite(residual) or residual > tolerance:
        return None
    return TwoLinkDynamics(params, sig, residual)
