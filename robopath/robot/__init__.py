"""Robot models (thesis ch. 2): the only package that imports Pinocchio, coal and yourdfpy.

:class:`Arm` is the protocol the rest of robopath relies on; :class:`RobotModel` implements it
for any serial URDF arm (N planned joints, mimic joints, locked joints), with the closed-form
2R (thesis eq. 2.27-2.36) and 3R-with-orientation inverse kinematics as fast paths.
:func:`build_robot` is the one place a robot description (a URDF or SCARA.DAT) becomes a model;
the visual geometry is plain data (:mod:`robopath.robot.visuals`) that ``robopath.output`` draws.
"""

from .arm import Arm
from .build import build_robot, is_scara_dat
from .model import RobotModel, load_robot, package_dirs
from .plane import PlanarGeometry, TwoLink

__all__ = ["Arm", "RobotModel", "PlanarGeometry", "TwoLink", "build_robot", "is_scara_dat",
           "load_robot", "package_dirs"]
