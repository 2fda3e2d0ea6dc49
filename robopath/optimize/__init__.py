"""Optimisers of the knot intervals: the thesis's Hooke-Jeeves, SLSQP."""

from .hooke_jeeves import HookeJeevesResult, hooke_jeeves
from .slsqp import GradientResult, scale_to_feasible, slsqp

__all__ = ["hooke_jeeves", "HookeJeevesResult", "slsqp", "GradientResult", "scale_to_feasible"]
