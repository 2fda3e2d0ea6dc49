"""Constraints on a joint trajectory (thesis §4.3): one module per family, a registry, the evaluator.

The families register themselves on import, in table order: position, velocity, acceleration,
jerk (exact), torque, tip acceleration, tip speed, clearance (sampled). A new constraint is one module with a
:class:`~robopath.constraints.family.Family` subclass decorated with
:func:`~robopath.constraints.family.register`, imported here.
"""

from . import position, velocity, acceleration, jerk, torque, tip_acceleration  # noqa: F401
from . import tip_speed, clearance  # noqa: F401  (the imports register the families, in order)
from .evaluator import ConstraintEvaluator
from .family import Family, constraint_names, families, family, register
from .limits import JOINT_CONSTRAINTS, Limits, interval_lower_bounds, limit_scale
from .values import ConstraintValues, Evaluation

#: Every constraint's name, in table order (from the registry).
CONSTRAINTS = constraint_names()

__all__ = ["CONSTRAINTS", "JOINT_CONSTRAINTS", "ConstraintEvaluator", "ConstraintValues",
           "Evaluation", "Limits", "interval_lower_bounds", "limit_scale", "Family", "families",
           "family", "register"]
