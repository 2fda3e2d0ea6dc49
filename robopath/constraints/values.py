"""The outcome of a constraint evaluation: extremes per constraint, margins, violations."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..spline import JointSpline
from .limits import limit_scale

__all__ = ["ConstraintValues", "Evaluation"]


@dataclass
class ConstraintValues:
    """Extremes of one constrained quantity over a trajectory.

    Attributes:
        name: the constraint (``velocity``, ``tip_acceleration``...).
        min: smallest value reached per joint (for tip_acceleration: None).
        max: largest value reached per joint (tip_acceleration: one magnitude).
        lower: lower limit per joint, -inf where none.
        upper: upper limit per joint, +inf where none.
        t_min: time of each minimum [s].
        t_max: time of each maximum [s].
        info: family-specific details (clearance: the link, the obstacle, the certified bound).
    """

    name: str
    min: np.ndarray | None
    max: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    t_min: np.ndarray | None = None
    t_max: np.ndarray | None = None
    info: dict = field(default_factory=dict)

    @property
    def margin(self) -> np.ndarray:
        """Signed margin to the nearer limit per joint (negative = violated), the quantity's units."""
        up = self.upper - self.max
        if self.min is None:
            return up
        return np.minimum(up, self.min - self.lower)

    @property
    def relative_excess(self) -> np.ndarray:
        """Excess over each limit divided by the limits' scale (:func:`limit_scale`; 0 if held)."""
        scale = limit_scale(self.lower, self.upper)
        up = np.where(np.isfinite(self.upper), np.maximum(0.0, self.max - self.upper), 0.0)
        if self.min is not None:
            up = up + np.where(np.isfinite(self.lower), np.maximum(0.0, self.lower - self.min), 0.0)
        return up / scale


@dataclass
class Evaluation:
    """The constraint evaluation of one set of knot intervals.

    Attributes:
        h: the knot intervals [s].
        spline: the joint spline.
        values: one :class:`ConstraintValues` per constraint (all six, constrained or not).
    """

    h: np.ndarray
    spline: JointSpline
    values: dict[str, ConstraintValues] = field(default_factory=dict)

    @property
    def total_time(self) -> float:
        """T = sum of the intervals [s]."""
        return float(np.sum(self.h))

    @property
    def violation(self) -> float:
        """Sum over constraints and joints of the relative excess over the limits (0 = feasible)."""
        return float(sum(np.sum(v.relative_excess) for v in self.values.values()))

    @property
    def feasible(self) -> bool:
        """Every limit holds."""
        return all(np.all(v.margin >= 0) for v in self.values.values())  # NaN: infeasible

    def violations(self) -> list[str]:
        """One line per violated limit, e.g. ``acceleration joint 2: max 71.2 > upper 70`` (SI)."""
        out = []
        for v in self.values.values():
            for j in range(len(v.max)):
                label = v.name if v.min is None else f"{v.name} joint {j + 1}"
                if v.max[j] > v.upper[j]:
                    out.append(f"{label}: max {v.max[j]:.6g} > upper {v.upper[j]:.6g}")
                if v.min is not None and v.min[j] < v.lower[j]:
                    out.append(f"{label}: min {v.min[j]:.6g} < lower {v.lower[j]:.6g}")
        return out
