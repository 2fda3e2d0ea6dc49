"""``method = "auto"``, the default: the fastest method that reaches the best T for the problem.

Measured on the thesis's paths (``benchmarks/bench_optimizers.py``, docs/optimisation.md):
SLSQP and IPOPT reach the same T (to 1e-6 relative) wherever SLSQP finishes; SLSQP's dense QP
is the faster below about a dozen intervals (9 knots: ~0.1 s against ~0.5 s, IPOPT's fixed
cost being its Hessian and CasADi's set-up), IPOPT's sparse programme above it (17 knots
already 2-3x faster, 65 knots ~25x). So ``auto`` runs SLSQP up to :data:`SLSQP_UP_TO`
intervals and IPOPT beyond. The result records the method that ran (``optimizer.method``)
beside the request (``optimizer.requested = "auto"``).
"""

from __future__ import annotations

import numpy as np

from .registry import Outcome, Settings, get, register

__all__ = ["SLSQP_UP_TO", "choose", "run"]

#: The most intervals ``auto`` gives to SLSQP (IPOPT above).
SLSQP_UP_TO = 12


def choose(n_intervals: int) -> str:
    """The method ``auto`` runs for a problem of ``n_intervals`` intervals."""
    return "slsqp" if n_intervals <= SLSQP_UP_TO else "ipopt"


@register("auto", rank=4)
def run(ev, h0: np.ndarray, lower: np.ndarray, settings: Settings) -> Outcome:
    """SLSQP on short paths, IPOPT on long ones (module docstring)."""
    name = choose(len(h0))
    out = get(name)(ev, h0, lower, settings)
    out.extra.setdefault("ran", name)
    return out
