"""Robot models (thesis ch. 2): the only package that imports Pinocchio, coal and yourdfpy."""

from .model import PlanarGeometry, RobotModel, load_robot

__all__ = ["RobotModel", "PlanarGeometry", "load_robot"]
