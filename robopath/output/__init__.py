"""Outputs: files, rebuilding from a result JSON, tables, plots, animation.

The only package that imports matplotlib and meshcat (lazily, inside the functions).
"""

from .files import write_atomic, write_result_files
from .rebuild import curve_from_result, load_result, robot_from_result, trajectory_from_result

__all__ = ["write_atomic", "write_result_files", "load_result", "robot_from_result",
           "trajectory_from_result", "curve_from_result"]
