"""Limits on the planned joints and the tip (SI units), and the scale excesses are measured in."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..units import JOINT_QUANTITIES

__all__ = ["Bound", "Limits", "JOINT_CONSTRAINTS", "limit_scale", "ScaledLimits",
           "interval_lower_bounds"]

#: The per-joint limit entries, in table order (the one list: :data:`robopath.units.JOINT_QUANTITIES`).
JOINT_CONSTRAINTS = JOINT_QUANTITIES

Bound = tuple[float, float] | None


@dataclass(frozen=True)
class Limits:
    """Limits on the planned joints, SI units; ``None`` means not constrained.

    Attributes:
        position: ``(lower, upper)`` or None per joint [rad].
        velocity: per joint [rad/s].
        acceleration: per joint [rad/s^2].
        jerk: per joint [rad/s^3].
        torque: per joint [N m].
        tip_acceleration: bound on the magnitude of the tip's linear acceleration [m/s^2].
        tip_speed: bound on the tip's speed along the path [m/s].
        clearance: the least distance between the arm and the obstacles [m] (used only when
            the robot has obstacles; None there means 0, no contact).
    """

    position: tuple[Bound, ...] = (None, None)
    velocity: tuple[Bound, ...] = (None, None)
    acceleration: tuple[Bound, ...] = (None, None)
    jerk: tuple[Bound, ...] = (None, None)
    torque: tuple[Bound, ...] = (None, None)
    tip_acceleration: float | None = None
    clearance: float | None = None
    tip_speed: float | None = None

    def __post_init__(self) -> None:
        for name in JOINT_CONSTRAINTS:
            value = getattr(self, name)
            if value is None:
                value = (None, None)
            value = tuple(None if b is None else (float(b[0]), float(b[1])) for b in value)
            for b in value:
                if b is not None and not (np.isfinite(b[0]) and np.isfinite(b[1]) and b[0] < b[1]):
                    raise ValueError(f"limits.{name}: {b} is not a finite [lower, upper] pair "
                                     "with lower < upper")
            object.__setattr__(self, name, value)

    def joint(self, name: str) -> tuple[Bound, ...]:
        """The per-joint bounds of constraint ``name``."""
        return getattr(self, name)

    def bounds_arrays(self, name: str, n_joints: int) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of ``name`` as arrays, -inf/+inf where unconstrained.

        Raises:
            ValueError: the entry gives limits, but not one entry per joint.
        """
        b = self.joint(name)
        if len(b) != n_joints and any(x is not None for x in b):
            raise ValueError(f"limits.{name}: {len(b)} entries for {n_joints} joints (give one "
                             "(lower, upper) or None per planned joint)")
        lower = np.array([-np.inf if (j >= len(b) or b[j] is None) else b[j][0]
                          for j in range(n_joints)])
        upper = np.array([np.inf if (j >= len(b) or b[j] is None) else b[j][1]
                          for j in range(n_joints)])
        return lower, upper


def interval_lower_bounds(knots: np.ndarray, limits: Limits, floor: float = 1e-3) -> np.ndarray:
    """Lower bound of each knot interval from the velocity limits (eq. 4.17, Lin et al. 1983).

    ``h'_i = max_j |theta_j,i+1 - theta_j,i| / VC_j`` with ``VC_j`` the velocity limit in the
    direction of the motion; ``floor`` where no joint has a velocity limit.

    Args:
        knots: joint knots, (n, J) [rad].
        limits: the limits.
        floor: smallest interval returned [s].

    Returns:
        (n-1,) [s].
    """
    knots = np.asarray(knots, dtype=float)
    dq = np.diff(knots, axis=0)
    lower, upper = limits.bounds_arrays("velocity", knots.shape[1])
    vmax = np.where(dq >= 0, upper[None, :], -lower[None, :])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(np.isfinite(vmax) & (vmax > 0), np.abs(dq) / vmax, 0.0)
    return np.maximum(ratio.max(axis=1), floor)


def limit_scale(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The magnitude relative excesses and margins are measured in, per joint.

    The larger finite magnitude of a joint's two bounds (so a one-sided limit such as
    ``[-10, 0]`` N m is measured in 10 N m, never divided by its zero bound); 1 where neither
    bound is finite and non-zero.
    """
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    mags = np.maximum(np.where(np.isfinite(lower), np.abs(lower), 0.0),
                      np.where(np.isfinite(upper), np.abs(upper), 0.0))
    return np.where(mags > 0, mags, 1.0)


class ScaledLimits:
    """Limits prepared for fast relative-excess sums (infinite limits contribute nothing)."""

    def __init__(self, lower: np.ndarray, upper: np.ndarray) -> None:
        scale = limit_scale(lower, upper)
        self.lower = np.where(np.isfinite(lower), lower, -1e300)
        self.upper = np.where(np.isfinite(upper), upper, 1e300)
        self.inv_lower = np.where(np.isfinite(lower), 1 / scale, 0.0)
        self.inv_upper = np.where(np.isfinite(upper), 1 / scale, 0.0)

    def excess(self, mins: np.ndarray, maxs: np.ndarray, rows: int | None = None) -> np.ndarray:
        """Relative excesses ``(max(0, max - upper) + max(0, lower - min)) / scale``."""
        sl = slice(None) if rows is None else slice(0, rows)
        out = np.maximum(maxs - self.upper[sl], 0.0) * self.inv_upper[sl] + \
            np.maximum(self.lower[sl] - mins, 0.0) * self.inv_lower[sl]
        return np.where(np.isnan(out), np.inf, out)

    def near(self, mins: np.ndarray, maxs: np.ndarray, fraction: float,
             absolute: np.ndarray | float = 0.0) -> bool:
        """Whether an extreme comes within ``fraction`` of a finite limit (or within
        ``absolute``, per column, where that is wider)."""
        up = self.upper - np.maximum(fraction * np.abs(self.upper), absolute)
        low = self.lower + np.maximum(fraction * np.abs(self.lower), absolute)
        return bool(np.any((maxs > up) & (self.inv_upper > 0)) or
                    np.any((mins < low) & (self.inv_lower > 0)))
