"""Limits on the planned joints and the tip (SI units), and the scale excesses are measured in."""

from __future__ import annotations

from typing import Any

import numpy as np

from .family import ByFamily, families, family

__all__ = ["Bound", "Limits", "limit_scale", "ScaledLimits", "interval_lower_bounds"]

Bound = tuple[float, float] | None


class Limits(ByFamily):
    """Limits on the planned joints, SI units, keyed by constraint family name.

    Every registered family has an entry (:mod:`robopath.constraints.family`): for a per-joint
    family (position [rad], velocity [rad/s], acceleration, jerk, torque [N m], ...) a tuple of
    ``(lower, upper)`` or None per joint, ``()`` where none is given; for a tip family one
    number or None (tip acceleration [m/s^2], tip speed [m/s], clearance [m]). Entries read as
    attributes too (``limits.velocity``). Immutable: :meth:`replace` makes a changed copy.

    Args:
        **entries: SI entries by family name; the others are unconstrained.

    Raises:
        TypeError: a name that is no registered family.
        ValueError: an entry that is not a finite ``lower < upper`` pair.
    """

    def __init__(self, **entries: Any) -> None:
        known = {f.name: f for f in families()}
        unknown = sorted(set(entries) - set(known))
        if unknown:
            raise self._unknown(unknown[0])
        values = {name: f.check_limit(entries[name]) if name in entries else f.default_limit()
                  for name, f in known.items()}
        object.__setattr__(self, "_values", values)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("Limits is immutable: use replace()")

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Limits) and other._values == self._values

    def __hash__(self) -> int:
        return hash(tuple(self._values.items()))

    def __reduce__(self):
        return (_rebuild_limits, (dict(self._values),))

    def __repr__(self) -> str:
        given = {k: v for k, v in self._values.items()
                 if v not in ((), None) and not (isinstance(v, tuple) and
                                                 all(b is None for b in v))}
        return f"Limits({', '.join(f'{k}={v!r}' for k, v in given.items())})"

    def replace(self, **changes: Any) -> "Limits":
        """A copy with some entries replaced."""
        return Limits(**{**self._values, **changes})

    def joint(self, name: str) -> tuple[Bound, ...]:
        """The per-joint bounds of constraint ``name``."""
        return self._values.get(name, ())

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


def _rebuild_limits(values: dict[str, Any]) -> Limits:
    """Unpickle: every entry, or a TypeError naming a family this process has not registered
    (a limit is never dropped on the way to a worker)."""
    return Limits(**values)


def interval_lower_bounds(knots: np.ndarray, limits: Limits, floor: float = 1e-3,
                          boundary: str = "clamped") -> np.ndarray:
    """Lower bound of each knot interval from the velocity limits (eq. 4.17, Lin et al. 1983).

    ``h'_i = max_j |theta_j,i+1 - theta_j,i| / VC_j`` with ``VC_j`` the velocity limit in the
    direction of the motion; ``floor`` where no joint has a velocity limit.

    Args:
        knots: joint knots, (n, J) [rad].
        limits: the limits.
        floor: smallest interval returned [s].
        boundary: ``"rest"``: the two virtual knots split the first and last spans, and each
            half keeps the floor only (eq. 4.17 bounds a span by its own displacement, which
            is not known before).

    Returns:
        (n-1,) [s], or (n+1,) at rest.
    """
    if boundary == "rest":
        inner = interval_lower_bounds(knots, limits, floor)
        return np.concatenate([[floor] * 2, inner[1:-1], [floor] * 2]) if len(inner) > 1 \
            else np.full(3, floor)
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
        self.raw_lower, self.raw_upper = np.asarray(lower), np.asarray(upper)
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
