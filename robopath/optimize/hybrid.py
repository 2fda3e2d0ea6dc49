"""``method = "hooke-jeeves+slsqp"``: the thesis's pattern search, then SLSQP from its result.

The pattern search (:func:`robopath.optimize.hooke_jeeves.run`) finds a feasible point near the
boundary from any start; SLSQP (:func:`robopath.optimize.slsqp.refine`) then walks along the
boundary with exact gradients. The result's ``hooke_jeeves_total`` is the pattern search's T.
"""

from __future__ import annotations

import numpy as np

from .hooke_jeeves import run as run_hooke_jeeves
from .registry import Outcome, register, run_record
from .settings import Settings
from .size import check_size
from .slsqp import refine

__all__ = ["run"]


@register("hooke-jeeves+slsqp", rank=30)
def run(ev, h0: np.ndarray, lower: np.ndarray, settings: Settings) -> Outcome:
    """The pattern search, then SLSQP from its result (at most
    :data:`~robopath.optimize.size.MAX_INTERVALS` intervals)."""
    check_size(len(h0), "hooke-jeeves+slsqp")
    out = run_hooke_jeeves(ev, h0, lower, settings)
    if not out.feasible:
        return out
    first = run_record("hooke-jeeves", out)   # the answer's status is SLSQP's; this one listed
    out = refine(ev, out.h, lower, out)
    out.runs.append(first)
    return out
