"""Constraints on a joint trajectory (thesis §4.3)."""

from .evaluator import (CONSTRAINTS, JOINT_CONSTRAINTS, ConstraintEvaluator, ConstraintValues,
                        Evaluation, Limits, interval_lower_bounds, limit_scale)

__all__ = ["CONSTRAINTS", "JOINT_CONSTRAINTS", "ConstraintEvaluator", "ConstraintValues",
           "Evaluation", "Limits", "interval_lower_bounds", "limit_scale"]
