"""Optimisers of the knot intervals, by name: the thesis's Hooke-Jeeves, SLSQP, and the hybrid.

Each registers itself in :mod:`robopath.optimize.registry` on import; :data:`METHODS` lists them.
"""

from . import hooke_jeeves as _hooke_jeeves  # noqa: F401  (registers "hooke-jeeves")
from . import slsqp as _slsqp  # noqa: F401  (registers "slsqp", "hooke-jeeves+slsqp")
from . import ipopt as _ipopt  # noqa: F401  (registers "ipopt")
from . import auto as _auto  # noqa: F401  (registers "auto")
from .hooke_jeeves import HookeJeevesResult, hooke_jeeves
from .registry import Outcome, Settings, get, method_names
from .slsqp import GradientResult, scale_to_feasible, slsqp

#: Every optimiser's name, from the registry (``hooke-jeeves``, ``slsqp``, ``hooke-jeeves+slsqp``).
METHODS = method_names()

__all__ = ["hooke_jeeves", "HookeJeevesResult", "slsqp", "GradientResult", "scale_to_feasible",
           "METHODS", "Settings", "Outcome", "get", "method_names"]
