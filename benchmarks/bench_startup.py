"""Start-up: ``robopath plan`` on Example 1 from the shell beside the bare imports it needs.

The reference, timed in the same run (interleaved, best of N): ``python -c "import numpy,
pinocchio, scipy.optimize"``. Target (issue #20): ``robopath plan configs/example1_bezier.toml
--optimizer slsqp --quiet`` at most 0.2 s above it. Also ``robopath check`` (one evaluation),
``robopath --version`` and the imports of ``robopath.cli``.

Usage: .venv/bin/python benchmarks/bench_startup.py [N]
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "configs" / "example1_bezier.toml"
RUNS = {
    "reference: import numpy, pinocchio, scipy.optimize":
        [sys.executable, "-c", "import numpy, pinocchio, scipy.optimize"],
    "robopath --version": [sys.executable, "-m", "robopath", "--version"],
    "robopath plan (Example 1, slsqp, --quiet)":
        [sys.executable, "-m", "robopath", "plan", str(CONFIG), "--optimizer", "slsqp",
         "--quiet"],
    "robopath check (Example 1, --intervals 1)":
        [sys.executable, "-m", "robopath", "check", str(CONFIG), "--intervals", "1", "--quiet"],
}


def main(n: int = 7) -> None:
    # As on a user's machine: Python caches the compiled modules (this sandbox sets
    # PYTHONDONTWRITEBYTECODE, which would compile robopath's ~90 modules on every start);
    # the first round writes the cache and is not counted.
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    for argv in RUNS.values():
        subprocess.run(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    times: dict[str, list[float]] = {k: [] for k in RUNS}
    for _ in range(n):
        for name, argv in RUNS.items():
            t0 = time.perf_counter()
            subprocess.run(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            times[name].append(time.perf_counter() - t0)
    ref = min(times[next(iter(RUNS))])
    print(f"{'command':<52} {'best [s]':>9} {'median [s]':>11} {'- reference [s]':>16}")
    for name, ts in times.items():
        ts = sorted(ts)
        print(f"{name:<52} {ts[0]:9.3f} {ts[len(ts) // 2]:11.3f} {ts[0] - ref:16.3f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 7)
