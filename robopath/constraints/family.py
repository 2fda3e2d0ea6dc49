"""The constraint families (thesis §4.3) and their registry: a new constraint is one module.

A family is one constrained quantity. *Exact* families (position, velocity, acceleration, jerk)
are polynomials in time per span, so their extremes are found exactly among a few candidates;
*sampled* families (torque, tip acceleration) have no closed form and are sampled along the
trajectory, their worst samples refined (:class:`~robopath.constraints.ConstraintEvaluator`).
Each family module defines one subclass and registers it with :func:`register`; the evaluator,
the result tables and the gradient optimiser iterate over :func:`families` in registration
order.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np

from .limits import Limits

if TYPE_CHECKING:  # pragma: no cover
    from ..spline import JointSpline

__all__ = ["Family", "ExactFamily", "SampledFamily", "register", "families", "family",
           "constraint_names"]

_REGISTRY: dict[str, "Family"] = {}


class Family:
    """A constrained quantity.

    Attributes:
        name: the name in configs, tables and result JSON (``"velocity"``).
        per_joint: one value per planned joint (else one scalar for the tip).
        sampled: found by sampling (torque, tip acceleration) rather than exactly.
        time_power: stretching every interval by ``s`` divides the quantity by
            ``s ** time_power`` (velocity 1, acceleration 2, jerk 3; 0: a stretch leaves it
            as it is, the position); None: no such law. Torque follows it (2) only without
            gravity: a user of it verifies the stretch it predicts
            (:func:`robopath.optimize.slsqp.stretch_estimate`).
    """

    name: ClassVar[str]
    per_joint: ClassVar[bool] = True
    sampled: ClassVar[bool] = False
    time_power: ClassVar[int | None] = None

    def bounds(self, limits: Limits, n_joints: int) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper limits per column [SI], -inf / +inf where unconstrained."""
        return limits.bounds_arrays(self.name, n_joints)


class ExactFamily(Family):
    """A joint quantity that is a polynomial in time on each span of the spline."""

    def candidates(self, sp: "JointSpline") -> tuple[np.ndarray, np.ndarray]:
        """Every candidate extreme with its time: ``(values (k, J), times (k, J))`` [SI, s]."""
        raise NotImplementedError

    def smooth(self, sp: "JointSpline") -> np.ndarray:
        """Candidate values (k, J) that move smoothly with the intervals (for gradients)."""
        raise NotImplementedError


class SampledFamily(Family):
    """A quantity sampled along the trajectory from the robot model.

    Attributes:
        two_sided: both the minimum and the maximum matter (a magnitude: the maximum only).
    """

    sampled: ClassVar[bool] = True
    two_sided: ClassVar[bool] = True

    def columns(self, robot, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                tip_method: str) -> np.ndarray:
        """The quantity at samples of the joint state, (k, c) [SI]."""
        raise NotImplementedError

    #: The joint-state blocks the quantity is nonlinear in ("q", "v", "a"): the sparse
    #: optimiser's Hessian differences its derivatives along these only.
    second_order: ClassVar[tuple[str, ...]] = ("q", "v", "a")
    #: How :meth:`derivatives` differentiates (reported by the sparse optimiser).
    derivative_method: ClassVar[str] = "central differences of the model"

    def derivative_note(self, robot, tip_method: str) -> str:
        """How :meth:`derivatives` differentiates for ``robot`` (reported with the result)."""
        return self.derivative_method

    def derivatives(self, robot, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                    tip_method: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Partial derivatives of :meth:`columns` with respect to the joint state.

        The default is central differences of :meth:`columns` (one batched call; the joint
        state's chain rule to the intervals is exact, see :mod:`robopath.constraints.sparse`);
        a family with an analytic form overrides it (torque: Pinocchio's RNEA derivatives).

        Args:
            robot: the robot model.
            q, v, a: joint positions, velocities and accelerations, (k, J) [SI].
            tip_method: as for :meth:`columns`.

        Returns:
            ``(d/dq, d/dv, d/da)``, each (k, c, J) [the quantity's units per joint unit].
        """
        q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a))
        k, J = q.shape
        state = [q, v, a]
        out = []
        for which in range(3):
            steps = 1e-6 * np.maximum(1.0, np.abs(state[which]))          # (k, J)
            blocks = [[], [], []]
            for sign in (1.0, -1.0):
                for j in range(J):
                    for i in range(3):
                        x = state[i]
                        if i == which:
                            x = x.copy()
                            x[:, j] += sign * steps[:, j]
                        blocks[i].append(x)
            vals = self.columns(robot, *(np.concatenate(b) for b in blocks), tip_method)
            c = vals.shape[1]
            vals = vals.reshape(2, J, k, c)
            d = (vals[0] - vals[1]) / (2 * steps.T[:, :, None])            # (J, k, c)
            out.append(d.transpose(1, 2, 0))
        return out[0], out[1], out[2]

    def active(self, robot, limits) -> bool:
        """Whether this family applies to ``robot`` under ``limits`` (torque and tip
        acceleration: always, reported even where unconstrained)."""
        return True

    def certified(self, evaluator, sp: "JointSpline"):
        """A certified replacement of the sampled extremes for the re-check, or None (keep the
        refined samples)."""
        return None

    def width(self, n_joints: int) -> int:
        """Number of columns: one per joint, or 1 for a tip quantity."""
        return n_joints if self.per_joint else 1


def register(cls: type[Family]) -> type[Family]:
    """Class decorator: add a family to the registry (in import order)."""
    _REGISTRY[cls.name] = cls()
    return cls


def families() -> list[Family]:
    """Every registered family, in table order."""
    return list(_REGISTRY.values())


def family(name: str) -> Family:
    """The registered family ``name``."""
    return _REGISTRY[name]


def constraint_names() -> tuple[str, ...]:
    """The registered families' names, in table order."""
    return tuple(_REGISTRY)
