"""Optimisers of the knot intervals, by name: the thesis's Hooke-Jeeves, SLSQP, IPOPT, the
hybrid and ``auto``.

The options are :mod:`robopath.optimize.settings` (pure Python); each method registers itself
in :mod:`robopath.optimize.registry` on import, and the package imports every module it holds
(so a new optimiser is one module). Importing the package loads no SciPy optimiser and no
CasADi: each method imports its solver when it first runs. The
modules, lowest first: :mod:`~robopath.optimize.settings`, :mod:`~robopath.optimize.registry`
(the outcome), :mod:`~robopath.optimize.scaling` (uniform time scaling),
:mod:`~robopath.optimize.size` (SLSQP's size limits), :mod:`~robopath.optimize.hooke_jeeves`,
:mod:`~robopath.optimize.slsqp`, :mod:`~robopath.optimize.hybrid`,
:mod:`~robopath.optimize.ipopt`, :mod:`~robopath.optimize.auto`.
"""

import importlib
import pkgutil

from .hooke_jeeves import HookeJeevesResult, hooke_jeeves
from .registry import Outcome, get, method_names
from .scaling import scale_to_feasible, stretch_estimate
from .settings import Settings
from .slsqp import GradientResult, slsqp

#: The modules of this package that hold no optimiser (the programme loads SciPy's sparse
#: algebra: the methods that use it import it when they run).
MACHINERY = ("programme", "registry", "scaling", "settings", "size")

for _module in sorted(m.name for m in pkgutil.iter_modules(__path__)):
    if _module not in MACHINERY:
        importlib.import_module(f".{_module}", __name__)   # each method module registers itself

#: Every optimiser's name, by rank (the thesis's method first; ``auto``, the default, runs
#: SLSQP on short paths and IPOPT on long ones).
METHODS: tuple[str, ...] = method_names()

__all__ = ["hooke_jeeves", "HookeJeevesResult", "slsqp", "GradientResult", "scale_to_feasible",
           "stretch_estimate", "METHODS", "Settings", "Outcome", "get", "method_names"]
