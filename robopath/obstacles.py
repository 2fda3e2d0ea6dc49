"""Obstacles as the user gives them (``[[obstacles]]``): shapes, sizes, poses, and their outlines.

Pure NumPy, shared by the config (validation), the robot's collision model (coal shapes in
:mod:`robopath.robot.collision`) and the outputs (drawing). Sizes and positions are metres,
``rpy`` degrees (URDF convention: ``R = Rz(yaw) Ry(pitch) Rx(roll)``); cylinder and capsule axes
are the local z axis, and a capsule's length excludes its caps, as coal counts it.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

__all__ = ["SHAPES", "SIZE_TEXT", "rpy_matrix", "surface_points", "label", "in_degrees"]

#: Obstacle shapes and the number of values in their ``size``.
SHAPES = {"box": 3, "sphere": 1, "cylinder": 2, "capsule": 2}
#: What ``size`` means per shape [m].
SIZE_TEXT = {"box": "[x, y, z] edge lengths", "sphere": "[radius]",
             "cylinder": "[radius, length]", "capsule": "[radius, length]"}


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """Rotation matrix of roll, pitch, yaw [rad]: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), \
        math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def surface_points(obstacle: dict[str, Any], n: int = 24) -> np.ndarray:
    """Points on (or spanning) an obstacle's surface in the world frame, (k, 3) [m].

    Their convex hull is the obstacle (boxes exactly; round shapes to ``n`` points a circle).

    Args:
        obstacle: a user-unit obstacle dict (``shape``, ``size``, ``position``, ``rpy`` [deg]).
        n: points per circle.
    """
    shape, size = obstacle["shape"], [float(v) for v in obstacle["size"]]
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    if shape == "box":
        hx, hy, hz = (0.5 * v for v in size)
        local = np.array([[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1)
                          for sz in (-1, 1)])
    elif shape == "sphere":
        r = size[0]
        el = np.linspace(-np.pi / 2, np.pi / 2, n // 2 + 1)
        local = np.array([[r * math.cos(e) * math.cos(t), r * math.cos(e) * math.sin(t),
                           r * math.sin(e)] for e in el for t in a])
    else:
        r, length = size
        ring = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
        if shape == "cylinder":
            local = np.vstack([np.column_stack([ring, np.full(n, z)])
                               for z in (-length / 2, length / 2)])
        else:  # capsule: the cylinder's rings and the two hemispheres
            el = np.linspace(0.0, np.pi / 2, n // 4 + 1)
            caps = [np.column_stack([np.cos(e) * ring, np.full(n, s * (length / 2 + r * math.sin(e)))])
                    for s in (-1, 1) for e in el]
            local = np.vstack(caps)
    rot = rpy_matrix([math.radians(float(v)) for v in obstacle.get("rpy") or (0, 0, 0)])
    return local @ rot.T + np.asarray(obstacle["position"], dtype=float)


def in_degrees(obstacles: Sequence[dict[str, Any]], system: str = "user"
               ) -> list[dict[str, Any]]:
    """The obstacles with ``rpy`` in degrees, as everything past the config takes them (the
    collision model, the result JSON, the drawings).

    Args:
        obstacles: validated obstacle dicts, ``rpy`` in ``system``'s angle unit.
        system: ``"si"`` (``unit_system = "si"``: ``rpy`` in radians) or the thesis's
            (``"user"``/``"deg"``: already degrees; the list is returned as it is).
    """
    if system != "si":
        return list(obstacles)
    return [{**ob, "rpy": [math.degrees(float(v)) for v in ob.get("rpy") or (0, 0, 0)]}
            for ob in obstacles]


def label(name: str | None, index: int) -> str:
    """How messages and figures name an obstacle: its name, else ``obstacle <index>``.

    Args:
        name: the obstacle's ``name`` (None or empty: unnamed).
        index: its 0-based index in the config's ``[[obstacles]]``.
    """
    return name or f"obstacle {index}"
