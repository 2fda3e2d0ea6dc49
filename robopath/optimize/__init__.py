"""Optimisers of the knot intervals, by name: the thesis's Hooke-Jeeves, SLSQP, IPOPT, the
hybrid and ``auto``.

The names and the options are :mod:`robopath.optimize.settings` (pure Python: the config reads
them there); each method registers itself in :mod:`robopath.optimize.registry` on import. The
modules, lowest first: :mod:`~robopath.optimize.settings`, :mod:`~robopath.optimize.registry`
(the outcome), :mod:`~robopath.optimize.scaling` (uniform time scaling),
:mod:`~robopath.optimize.size` (SLSQP's size limits), :mod:`~robopath.optimize.hooke_jeeves`,
:mod:`~robopath.optimize.slsqp`, :mod:`~robopath.optimize.hybrid`,
:mod:`~robopath.optimize.ipopt`, :mod:`~robopath.optimize.auto`.
"""

from . import hooke_jeeves as _hooke_jeeves  # noqa: F401  (registers "hooke-jeeves")
from . import slsqp as _slsqp  # noqa: F401  (registers "slsqp")
from . import hybrid as _hybrid  # noqa: F401  (registers "hooke-jeeves+slsqp")
from . import ipopt as _ipopt  # noqa: F401  (registers "ipopt")
from . import auto as _auto  # noqa: F401  (registers "auto")
from .hooke_jeeves import HookeJeevesResult, hooke_jeeves
from .registry import Outcome, get, method_names
from .scaling import scale_to_feasible, stretch_estimate
from .settings import METHODS, Settings
from .slsqp import GradientResult, slsqp

__all__ = ["hooke_jeeves", "HookeJeevesResult", "slsqp", "GradientResult", "scale_to_feasible",
           "stretch_estimate", "METHODS", "Settings", "Outcome", "get", "method_names"]
