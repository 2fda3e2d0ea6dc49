"""``trajectory.csv``: the trajectory sampled 50 times per interval (:meth:`PlanResult.to_csv`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ...results import PlanResult
from .registry import register

__all__ = ["trajectory_csv"]


@register("trajectory.csv", rank=20)
def trajectory_csv(result: PlanResult, target: Path, robot: Any = None) -> str:
    """The sampled trajectory's CSV text (with the robot: torques, power, the tip)."""
    return result.to_csv(robot)
