"""Throughput of ``robopath sweep``: cases per second, locally with 1 and 2 workers and on a
two-worker Dask cluster (a scheduler and two worker processes on 127.0.0.1), and the Dask
engine's overhead per case over the local pool's, all in one run.

Run: .venv/bin/python benchmarks/bench_sweep.py [--cases 1000]
The cases are Example 1's Bezier path (9 knots, SLSQP) with the payload swept over
``--cases`` values in [0, 5] kg (a ``random`` axis), each sweep into a fresh folder.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from robopath.data import config_path  # noqa: E402
from robopath.sweep import load_sweep, run_sweep  # noqa: E402


def write_sweep(folder: Path, cases: int) -> Path:
    base = config_path("example1_bezier.toml").read_text()
    base = base.replace('urdf = "../urdf/scara.urdf"',
                        f'urdf = "{config_path("example1_bezier.toml").parent.parent}/urdf/scara.urdf"')
    base = base.replace('method = "hooke-jeeves"', 'method = "slsqp"')
    (folder / "base.toml").write_text(base)
    path = folder / "sweep.toml"
    path.write_text('base = "base.toml"\nmode = "grid"\n[[axis]]\nkey = "robot.payload"\n'
                    f'random = {{low = 0.0, high = 5.0, count = {cases}, seed = 1}}\n')
    return path


def timed(sweep, out: Path, **kw) -> float:
    t0 = time.perf_counter()
    report = run_sweep(sweep, out, quiet=True, **kw)
    dt = time.perf_counter() - t0
    assert report.ran == len(sweep.cases) and not report.interrupted
    return dt


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--cases", type=int, default=1000)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        sweep = load_sweep(write_sweep(tmp, args.cases))
        rows = []
        for name, kw in (("local, 1 worker", dict(jobs=1)), ("local, 2 workers", dict(jobs=2))):
            rows.append((name, timed(sweep, tmp / name.replace(" ", "_"), **kw)))
        from distributed import LocalCluster

        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster:
            rows.append(("dask, 2 workers", timed(sweep, tmp / "dask", engine="dask",
                                                  address=cluster.scheduler_address)))
    n = args.cases
    print(f"{n} cases of Example 1 (9 knots, SLSQP)")
    print(f"{'engine':18s} {'seconds':>8s} {'cases/s':>8s}")
    for name, dt in rows:
        print(f"{name:18s} {dt:8.2f} {n / dt:8.1f}")
    local2, dask2 = rows[1][1], rows[2][1]
    print(f"Dask overhead per case over the local 2-worker pool: {1e3 * (dask2 - local2) / n:.2f} ms")


if __name__ == "__main__":
    main()
