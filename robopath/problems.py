"""The problem the optimisers solve: a robot, its knots and its limits, in SI units.

:func:`robopath.planner.build_problem` makes one from a config; :func:`robopath.planner.plan`
optimises it and :mod:`robopath.knots` chooses its knots for ``path.max_deviation``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .config import Config
from .constraints import ConstraintEvaluator, Limits
from .curves import Path as CurvePath
from .exceptions import ConfigError
from .robot import Arm

if TYPE_CHECKING:  # pragma: no cover
    from .deviation import CurveNearest

__all__ = ["Problem", "MIN_INTERVAL", "MAX_INTERVAL"]


#: Intervals given by a user (initial guesses, ``check``) must lie in this range [s]: outside
#: it the spline's arithmetic overflows (1e-300 s) or the trajectory means nothing.
MIN_INTERVAL, MAX_INTERVAL = 1e-6, 1e6


@dataclass
class Problem:
    """Everything the optimiser needs, in SI units.

    Attributes:
        title: a name for reports.
        robot: the robot model.
        curve: the Cartesian curve (None for a joint-space path).
        cartesian_knots: the tip at each knot, (n, 2) plane coordinates [m] (world (n, 3) for a
            joint path on a non-planar arm).
        joint_knots: the joint knots, (n, J) [rad, m].
        limits: the limits (SI).
        lower_bounds: eq. 4.17 lower bound of each interval [s].
        samples_per_span: torque/tip sampling of the optimisers' evaluation.
        recheck_samples_per_span: sampling of the independent re-check.
        config: the config it came from (None when built by hand).
        orientation_knots: the tip's planned orientation at each knot [rad], or None.
        notes: console notes on implicit choices (locked joints, mimics, elbow).
        boundary: ``"clamped"`` or ``"rest"`` (two virtual knots: one more interval at each
            end, so :attr:`n_intervals` is ``len(joint_knots) + 1``).
        knot_params: the curve parameter of each knot (None for explicit knots or a joint path).
        nearest_finder: the designed curve's nearest-point finder (:meth:`nearest` builds it
            on first use; the knot selection's rounds share one).
    """

    title: str
    robot: Arm
    curve: CurvePath | None
    cartesian_knots: np.ndarray
    joint_knots: np.ndarray
    limits: Limits
    lower_bounds: np.ndarray
    samples_per_span: int = 16
    recheck_samples_per_span: int = 64
    config: Config | None = None
    orientation_knots: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)
    boundary: str = "clamped"
    knot_params: np.ndarray | None = None
    nearest_finder: CurveNearest | None = field(default=None, repr=False)

    @property
    def n_intervals(self) -> int:
        """Number of knot intervals: n - 1, or n + 1 with the two virtual knots of "rest"."""
        return len(self.joint_knots) - 1 + (2 if self.boundary == "rest" else 0)

    def nearest(self) -> CurveNearest | None:
        """The designed curve's nearest-point finder (built once, :attr:`nearest_finder`; None
        for a joint path)."""
        if self.curve is None:
            return None
        if self.nearest_finder is None:
            from .deviation import SAMPLES_PER_SPAN, CurveNearest

            self.nearest_finder = CurveNearest(self.curve,
                                               queries=self.n_intervals * SAMPLES_PER_SPAN)
        return self.nearest_finder

    def evaluator(self, samples_per_span: int | None = None) -> ConstraintEvaluator:
        """The optimisers' constraint evaluation (``samples_per_span``: default the problem's)."""
        spans = self.samples_per_span if samples_per_span is None else samples_per_span
        return ConstraintEvaluator(self.joint_knots, self.limits, self.robot,
                                   samples_per_span=spans, boundary=self.boundary,
                                   limited_only=True)

    def recheck_evaluator(self) -> ConstraintEvaluator:
        """The independent re-check: finer sampling, Pinocchio frame accelerations."""
        return ConstraintEvaluator(self.joint_knots, self.limits, self.robot,
                                   samples_per_span=self.recheck_samples_per_span,
                                   tip_method="pinocchio", certify=True, boundary=self.boundary)

    def intervals(self, value: float | Sequence[float], field: str = "optimizer.initial"
                  ) -> np.ndarray:
        """Expand an interval setting (one value, or one per interval) to an array [s].

        Raises:
            ConfigError: wrong length or a value <= 0, naming ``field``.
        """
        if isinstance(value, (str, bytes, bool)) or (
                isinstance(value, (list, tuple)) and any(isinstance(v, (str, bytes, bool))
                                                         for v in value)):
            raise ConfigError(f"{field}: expected a number or a list of numbers [s], got "
                              f"{value!r}", value, field=field)
        try:
            arr = np.atleast_1d(np.asarray(value, dtype=float))
        except (TypeError, ValueError):
            raise ConfigError(f"{field}: expected a number or a list of numbers [s], got "
                              f"{value!r}"[:300], value, field=field) from None
        if arr.ndim != 1:
            raise ConfigError(f"{field}: expected a number or a flat list of numbers [s], got "
                              f"an array of shape {arr.shape}", value, field=field)
        n = self.n_intervals
        if arr.size == 1:
            arr = np.full(n, float(arr[0]))
        if arr.size != n:
            raise ConfigError(f"{field}: {arr.size} intervals given, but the path has "
                              f"{n + 1} knots, so {n} intervals are needed", arr.tolist(),
                              field=field)
        if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
            raise ConfigError(f"{field}: every interval must be > 0 s, got {arr.tolist()}",
                              arr.tolist(), field=field)
        if np.any(arr < MIN_INTERVAL) or np.any(arr > MAX_INTERVAL):
            bad = float(arr[(arr < MIN_INTERVAL) | (arr > MAX_INTERVAL)][0])
            raise ConfigError(f"{field}: every interval must be between {MIN_INTERVAL:g} s and "
                              f"{MAX_INTERVAL:g} s, got {bad:g} s", bad, field=field)
        return arr
