"""How large a problem the SLSQP methods take: :func:`check_size` refuses one before any work.

SciPy's SLSQP solves a dense QP in Fortran code that holds the interpreter (Ctrl-C waits for
it) and holds the whole constraint Jacobian: the methods built on it take at most
:data:`MAX_INTERVALS` intervals (:func:`check_size`, also asked by the knot selection before
each round) and :data:`MEMORY_LIMIT` bytes (:func:`check_memory`).
"""

from __future__ import annotations

import os

from ..exceptions import OptimizerError

__all__ = ["MAX_INTERVALS", "MEMORY_LIMIT", "check_size", "check_memory", "available_memory",
           "check_sparse_memory", "BYTES_PER_NONZERO"]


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
    avail, what = available_memory()
    limit = min(MEMORY_LIMIT, avail // 2)
    if need > limit:
        raise OptimizerError(
            f"path.samples: SLSQP on {n} intervals with {m} constraint functions needs about "
            f"{need / 2 ** 30:.1f} GiB (the limit is {limit / 2 ** 30:.1f} GiB, half of the "
            f"{what}); use fewer samples, or optimizer.method = \"auto\" or \"ipopt\"", n)


def _read_int(path: str) -> int | None:
    try:
        with open(path, encoding="ascii") as fh:
            text = fh.read().split()[0]
    except (OSError, IndexError):
        return None
    return int(text) if text.isdigit() else None


def available_memory() -> tuple[int, str]:
    """The memory this process may still allocate [bytes], and what bounds it: the least of
    the machine's available memory (``MemAvailable``), the address-space limit (``RLIMIT_AS``)
    less the process's virtual size, and its cgroup's limit (v2 ``memory.max``, v1
    ``memory.limit_in_bytes``) less the cgroup's usage."""
    found: list[tuple[int, str]] = []
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    found.append((int(line.split()[1]) * 1024, "machine's available memory"))
    except (OSError, ValueError, IndexError):
        pass
    if not found:
        try:
            found.append((os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"),
                          "machine's memory"))
        except (ValueError, OSError, AttributeError):  # pragma: no cover - not on Linux
            found.append((2 * MEMORY_LIMIT, "assumed memory"))
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft != resource.RLIM_INFINITY:
            with open("/proc/self/statm", encoding="ascii") as fh:
                size = int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
            found.append((max(soft - size, 0), f"address-space limit (RLIMIT_AS, "
                                                f"{soft / 2 ** 30:.2f} GiB) less this "
                                                "process's size"))
    except (ImportError, OSError, ValueError):  # pragma: no cover - not on Linux
        pass
    cgroup = _cgroup_room()
    if cgroup is not None:
        found.append((cgroup, "cgroup's memory limit less its usage"))
    return min(found)


def _cgroup_room() -> int | None:
    """What this process's cgroup (and each cgroup above it) still allows [bytes]: its limit
    less its usage, reclaimable page cache (``inactive_file``) not counted; None: no limit."""
    try:
        with open("/proc/self/cgroup", encoding="ascii") as fh:
            lines = fh.read().splitlines()
    except OSError:
        return None
    rooms = []
    for line in lines:
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        v2 = parts[0] == "0" and parts[1] == ""
        if not v2 and "memory" not in parts[1].split(","):
            continue
        base = "/sys/fs/cgroup" if v2 else "/sys/fs/cgroup/memory"
        rel = parts[2].strip("/")
        while True:     # this cgroup, then each one above it
            folder = os.path.join(base, rel) if rel else base
            limit = _read_int(os.path.join(folder, "memory.max" if v2 else
                                           "memory.limit_in_bytes"))
            usage = _read_int(os.path.join(folder, "memory.current" if v2 else
                                           "memory.usage_in_bytes"))
            if limit is not None and limit < 2 ** 60:
                inactive = 0
                try:
                    with open(os.path.join(folder, "memory.stat"), encoding="ascii") as fh:
                        for stat_line in fh:
                            key, _, value = stat_line.partition(" ")
                            if key in ("inactive_file", "total_inactive_file"):
                                inactive = int(value)
                                break
                except (OSError, ValueError):
                    pass
                rooms.append(max(limit - max((usage or 0) - inactive, 0), 0))
            if not rel:
                break
            rel = os.path.dirname(rel)
    return min(rooms) if rooms else None


#: The memory IPOPT (MUMPS's factor, CasADi's and IPOPT's copies) takes per non-zero of the
#: constraint Jacobian and the Lagrangian Hessian [bytes]: measured on Example 1 as the peak
#: resident size's growth, 300 B per non-zero from 257 to 1025 knots and 680 B from 1025 to
#: 2049 (MUMPS's fill-in grows faster than the non-zeros), so a margin above both.
BYTES_PER_NONZERO = 1024


def check_sparse_memory(nonzeros: int, n: int) -> int:
    """Refuse an IPOPT problem that would not fit, before IPOPT allocates anything.

    Args:
        nonzeros: the Jacobian's and the Hessian's non-zeros.
        n: the intervals.

    Returns:
        The estimate [bytes].

    Raises:
        OptimizerError: naming the estimate, what bounds the memory and what to change.
    """
    need = BYTES_PER_NONZERO * nonzeros
    avail, what = available_memory()
    if need > avail:
        raise OptimizerError(
            f"path.samples: IPOPT on {n} intervals ({nonzeros} non-zeros in its Jacobian and "
            f"Hessian) needs about {need / 2 ** 20:.0f} MiB, but only {avail / 2 ** 20:.0f} MiB "
            f"can be allocated (the {what}); plan fewer knots (path.samples, or a larger "
            "path.max_deviation)", need)
    return need
