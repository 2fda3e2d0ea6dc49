"""Timings of robopath.robot on the thesis's SCARA (a script, not a test).

Run: ``.venv/bin/python benchmarks/bench_robot.py [--samples 1000] [--repeat 7]``

Prints the best of ``--repeat`` timeit runs for:

- one bare ``pinocchio.rnea`` call on the reduced model (``RobotModel.model`` / ``.data``);
- ``RobotModel.torques`` on ``--samples`` states (one ``rneaInParallel`` call);
- a Python loop of ``pinocchio.rnea`` over the same states, for comparison;
- ``RobotModel.tip_acceleration`` on ``--samples`` states, ``method="pinocchio"`` (one frame
  acceleration per sample) and ``method="closed-form"`` (vectorised eq. 2.46).
"""

from __future__ import annotations

import argparse
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin

from robopath.robot import RobotModel

SCARA_URDF = Path(__file__).resolve().parents[1] / "urdf" / "scara.urdf"


def best(stmt, number: int, repeat: int) -> float:
    """Best time of one execution of ``stmt`` [s], over ``repeat`` runs of ``number`` calls."""
    return min(timeit.repeat(stmt, number=number, repeat=repeat)) / number


def fmt(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:9.2f} us"
    return f"{seconds * 1e3:9.3f} ms"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    n, repeat = args.samples, args.repeat

    robot = RobotModel(SCARA_URDF, payload=1.5)
    model, data = robot.model, robot.data
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (n, 2))
    qd = rng.uniform(-3.0, 3.0, (n, 2))
    qdd = rng.uniform(-5.0, 5.0, (n, 2))
    q0, v0, a0 = q[0].copy(), qd[0].copy(), qdd[0].copy()

    # Sanity: the paths timed agree.
    tau = robot.torques(q, qd, qdd)
    loop = np.array([pin.rnea(model, data, q[i], qd[i], qdd[i]) for i in range(n)])
    assert np.allclose(tau, loop, atol=1e-12, rtol=0)
    acc_pin = robot.tip_acceleration(q, qd, qdd, method="pinocchio")
    acc_cf = robot.tip_acceleration(q, qd, qdd, method="closed-form")
    assert np.allclose(acc_pin, acc_cf, atol=1e-12, rtol=0)

    t_rnea = best(lambda: pin.rnea(model, data, q0, v0, a0), number=20000, repeat=repeat)
    t_torques = best(lambda: robot.torques(q, qd, qdd), number=20, repeat=repeat)
    t_loop = best(lambda: [pin.rnea(model, data, q[i], qd[i], qdd[i]) for i in range(n)],
                  number=5, repeat=repeat)
    t_acc_pin = best(lambda: robot.tip_acceleration(q, qd, qdd, method="pinocchio"),
                     number=5, repeat=repeat)
    t_acc_cf = best(lambda: robot.tip_acceleration(q, qd, qdd, method="closed-form"),
                    number=200, repeat=repeat)

    print(f"robopath.robot benchmarks: {robot!r}")
    print(f"pinocchio {pin.__version__}, numpy {np.__version__}, {n} samples, "
          f"best of {repeat} repeats")
    print(f"  pin.rnea, one call                          {fmt(t_rnea)}")
    print(f"  pin.rnea, Python loop over {n:5d} samples    {fmt(t_loop)}"
          f"   ({fmt(t_loop / n).strip()} per sample)")
    print(f"  RobotModel.torques, {n:5d} samples           {fmt(t_torques)}"
          f"   ({fmt(t_torques / n).strip()} per sample)")
    print(f"  tip_acceleration pinocchio, {n:5d} samples   {fmt(t_acc_pin)}"
          f"   ({fmt(t_acc_pin / n).strip()} per sample)")
    print(f"  tip_acceleration closed-form, {n:5d} samples {fmt(t_acc_cf)}"
          f"   ({fmt(t_acc_cf / n).strip()} per sample)")
    print(f"  closed-form speed-up over pinocchio          {t_acc_pin / t_acc_cf:9.1f} x")


if __name__ == "__main__":
    main()
