"""``method = "auto"``, the default: the fastest method that reaches the best T for the problem.

Measured on the thesis's paths (``benchmarks/bench_optimizers.py``, docs/optimisation.md):
SLSQP and IPOPT reach the same T (to 1e-6 relative) wherever SLSQP finishes; SLSQP (exact
gradients, a dense QP) is the faster below about 16 intervals (9 knots: 0.04 s against 0.08 s,
IPOPT's fixed cost being CasADi's set-up and its Hessian; 13 knots 0.06-0.07 s against
0.09-0.10 s), the two are even at 17 knots, and IPOPT's sparse programme is far ahead beyond
(65 knots: 0.3 s against 4 s). So ``auto`` runs SLSQP up to :data:`SLSQP_UP_TO` intervals and
IPOPT beyond (:data:`SLSQP_UP_TO_GENERAL` for arms without the 2R closed form).
The result records the method that ran (``optimizer.method``) beside the request
(``optimizer.requested = "auto"``).
"""

from __future__ import annotations

import numpy as np

from .ipopt import run as run_ipopt
from .registry import Outcome, register
from .settings import Settings
from .slsqp import run as run_slsqp

__all__ = ["SLSQP_UP_TO", "SLSQP_UP_TO_GENERAL", "choose", "run"]

#: The most intervals ``auto`` gives to SLSQP (IPOPT above), for an arm with the closed-form
#: 2R dynamics (the SCARA and every planar two-revolute arm).
SLSQP_UP_TO = 12
#: The same for other arms: IPOPT's Hessian then calls Pinocchio per sample from Python, and a
#: review measured SLSQP faster at the same T on a UR5 joint path (14 knots: 1.3 s against
#: 3.4 s; 25 knots: 4.8 s against 10.0 s), with SLSQP's earlier finite-difference gradients
#: (not measured again since its exact gradients).
SLSQP_UP_TO_GENERAL = 30


def choose(n_intervals: int, closed_form: bool = True) -> str:
    """The method ``auto`` runs for a problem of ``n_intervals`` intervals (``closed_form``:
    the arm has the identified 2R dynamics)."""
    limit = SLSQP_UP_TO if closed_form else SLSQP_UP_TO_GENERAL
    return "slsqp" if n_intervals <= limit else "ipopt"


@register("auto", rank=50)
def run(ev, h0: np.ndarray, lower: np.ndarray, settings: Settings) -> Outcome:
    """SLSQP on short paths, IPOPT on long ones (module docstring)."""
    name = choose(len(h0), ev.robot is None or ev.robot.dynamics2r is not None)
    # Only auto falls back to another method (the pattern search for a start, SLSQP after
    # IPOPT), and the message says so; a method asked for by name never does.
    out = (run_slsqp if name == "slsqp" else run_ipopt)(ev, h0, lower, settings, fallback=True)
    out.extra.setdefault("ran", name)
    return out
