"""How large a problem the SLSQP methods take: :func:`check_size` refuses one before any work.

SciPy's SLSQP solves a dense QP in Fortran code that holds the interpreter (Ctrl-C waits for
it) and holds the whole constraint Jacobian: the methods built on it take at most
:data:`MAX_INTERVALS` intervals (:func:`check_size`, also asked by the knot selection before
each round) and :data:`MEMORY_LIMIT` bytes (:func:`check_memory`).
"""

from __future__ import annotations

import os

from ..exceptions import OptimizerError

__all__ = ["MAX_INTERVALS", "MEMORY_LIMIT", "check_size", "check_memory"]


#: The most intervals the SLSQP methods take. SciPy's SLSQP solves its dense QP in Fortran code
#: that holds the interpreter, so Ctrl-C waits for the call to return: on Example 1 its longest
#: call took 0.16 s at 64 intervals, 0.67 s at 99 and 1.5 s at 129 (it grows as n^3). Beyond
#: this, ``auto`` / ``ipopt`` reach the same T 20 to 100 times faster.
MAX_INTERVALS = 80


def check_size(n: int, method: str = "slsqp", source: str | None = None) -> None:
    """Refuse an SLSQP method on more than :data:`MAX_INTERVALS` intervals (before any work).

    Args:
        n: the intervals.
        method: the requested method.
        source: what gave the intervals, the message's start (default: the method).

    Raises:
        OptimizerError: naming the method, the intervals, the limit and what to use instead.
    """
    if n > MAX_INTERVALS:
        start = source if source is not None else f"optimizer.method = \"{method}\":"
        raise OptimizerError(
            f"{start} {n} intervals; \"{method}\" takes at most {MAX_INTERVALS}: SLSQP's "
            "dense QP would run for seconds at a time inside SciPy's Fortran code, where Ctrl-C "
            "cannot stop it; use optimizer.method = \"auto\" or \"ipopt\" (the same T, 20 to "
            "100 times faster on long paths)", n)


#: The most memory SLSQP's dense problem may take [bytes] (and at most half of the machine's).
MEMORY_LIMIT = 4 * 2 ** 30


def check_memory(m: int, n: int) -> None:
    """Refuse an SLSQP problem whose dense matrices would not fit, before allocating them.

    SciPy's SLSQP holds the m x n constraint Jacobian and its least-squares workspace
    (about 2 (m + n) (n + 1) doubles) and finite-difference copies of the constraints.

    Raises:
        OptimizerError: naming the estimate, the limit and what to change.
    """
    need = 8 * (2 * (m + n) * (n + 1) + 4 * m)
    try:
        avail = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not on Linux
        avail = 2 * MEMORY_LIMIT
    limit = min(MEMORY_LIMIT, avail // 2)
    if need > limit:
        raise OptimizerError(
            f"path.samples: SLSQP on {n} intervals with {m} constraint functions needs about "
            f"{need / 2 ** 30:.1f} GiB (the limit is {limit / 2 ** 30:.1f} GiB); use fewer "
            "samples, or optimizer.method = \"hooke-jeeves\"", n)
