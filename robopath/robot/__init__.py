"""Robot models (thesis ch. 2): the only package that imports Pinocchio and coal.

:class:`Arm` is the protocol the rest of robopath relies on; :class:`RobotModel` implements it
for any serial URDF arm (N planned joints, mimic joints, locked joints), with the closed-form
2R (thesis eq. 2.27-2.36) and 3R-with-orientation inverse kinematics as fast paths.
:func:`build_robot` is the one place a robot description (a URDF or SCARA.DAT) becomes a model;
the visual geometry is plain data (:mod:`robopath.robot.visuals`) that ``robopath.output`` draws.

Importing this package is light: Pinocchio loads with the first use of a name that needs it
(so that :mod:`robopath.config` can validate a plane with :mod:`robopath.robot.plane`, which is
NumPy only).
"""

from __future__ import annotations

import importlib
from typing import Any

_NAMES = {"Arm": "arm", "build_robot": "build", "is_scara_dat": "build", "RobotModel": "model",
          "load_robot": "model", "package_dirs": "model", "PlanarGeometry": "plane",
          "TwoLink": "plane"}

__all__ = ["Arm", "RobotModel", "PlanarGeometry", "TwoLink", "build_robot", "is_scara_dat",
           "load_robot", "package_dirs"]


def __getattr__(name: str) -> Any:
    if name in _NAMES:
        return getattr(importlib.import_module(f".{_NAMES[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
