"""Plan time on arms other than the thesis's SCARA: a 3R planar arm with a tip orientation
(9 knots) and example-robot-data's ur5 in joint space (8 knots), beside the thesis's Example 1
(9 knots) timed in the same run.

Run: .venv/bin/python benchmarks/bench_arms.py
Prints, per case and optimiser, the median wall time of ``build_problem`` (IK included) and of
``plan`` over several repeats, T and the feasibility of the re-checked result.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from importlib.metadata import distribution
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the command line does

from robopath.config import config_from_dict, load_config  # noqa: E402
from robopath.data import config_path  # noqa: E402
from robopath.planner import build_problem, plan  # noqa: E402

ROBOTS = Path(distribution("example-robot-data").locate_file("cmeel.prefix/share")) / \
    "example-robot-data/robots"


def three_r_urdf(folder: Path) -> Path:
    """A horizontal 3R arm (0.5, 0.4, 0.15 m links) with masses and inertias."""
    def link(name, length, mass):
        return (f'<link name="{name}"><inertial><origin xyz="{length / 2} 0 0"/>'
                f'<mass value="{mass}"/><inertia ixx="0.001" iyy="0.001" '
                f'izz="{mass * length ** 2 / 12:.6f}" ixy="0" ixz="0" iyz="0"/></inertial></link>')

    def joint(name, parent, child, x):
        return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/>'
                f'<child link="{child}"/><origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>'
                '<limit lower="-3.1" upper="3.1" velocity="3" effort="30"/></joint>')

    path = folder / "arm3.urdf"
    path.write_text('<robot name="arm3"><link name="base"/>' + link("l1", 0.5, 2.0)
                    + link("l2", 0.4, 1.5) + link("l3", 0.15, 0.5) + '<link name="tool"/>'
                    + joint("j1", "base", "l1", 0.0) + joint("j2", "l1", "l2", 0.5)
                    + joint("j3", "l2", "l3", 0.4)
                    + '<joint name="tj" type="fixed"><parent link="l3"/><child link="tool"/>'
                    '<origin xyz="0.15 0 0"/></joint></robot>')
    return path


def configs(folder: Path) -> dict:
    arm3 = {
        "robot": {"urdf": str(three_r_urdf(folder)), "joints": ["j1", "j2", "j3"]},
        "path": {"curve": "bezier", "points": [[0.55, 0.35], [0.7, 0.1], [0.45, -0.2],
                                               [0.2, -0.45]], "samples": 9,
                 "orientation": "tangent"},
        "limits": {"velocity": [[-90, 90]] * 3, "acceleration": [[-200, 200]] * 3,
                   "jerk": [[-1000, 1000]] * 3, "torque": [[-40, 40], [-20, 20], [-5, 5]]},
        "optimizer": {"initial": 1.0},
    }
    ur5 = {
        "robot": {"urdf": str(ROBOTS / "ur_description/urdf/ur5_robot.urdf")},
        "path": {"curve": "joints", "points": [
            [0, -90, 90, 0, 90, 0], [20, -80, 80, 10, 80, 10], [40, -70, 60, 20, 70, 20],
            [60, -60, 50, 10, 60, 30], [50, -50, 40, 0, 50, 20], [30, -60, 50, -10, 60, 10],
            [10, -80, 70, -5, 80, 0], [0, -90, 90, 0, 90, 0]]},
        "limits": {"from_urdf": True, "jerk": [[-500, 500]] * 6},
        "optimizer": {"initial": 1.0},
    }
    return {"Example 1 Bezier (SCARA, 9 knots)": load_config(config_path("example1_bezier.toml")),
            "3R + tangent orientation (9 knots)": config_from_dict(arm3),
            "ur5 joint space (6 joints, 8 knots)": config_from_dict(ur5)}


def median_time(func, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = func()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        rows = []
        for name, cfg in configs(Path(tmp)).items():
            t_build, problem = median_time(lambda: build_problem(cfg), 5)
            for method in ("slsqp", "hooke-jeeves"):
                t_plan, res = median_time(lambda: plan(problem, method=method), 3)
                rows.append((name, method, t_build, t_plan, res.total_time, res.feasible))
    print(f"{'case':38s} {'method':13s} {'build [s]':>9s} {'plan [s]':>9s} {'T [s]':>8s} feasible")
    for name, method, tb, tp, total, ok in rows:
        print(f"{name:38s} {method:13s} {tb:9.4f} {tp:9.3f} {total:8.4f} {ok}")


if __name__ == "__main__":
    main()
