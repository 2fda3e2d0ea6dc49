"""Outputs: files, rebuilding from a result JSON, the result summary, plots, animation.

The only package that imports matplotlib and meshcat (lazily, inside the functions).

Importing it registers the result's renderers (:func:`robopath.results.register_renderer`):
``"show"``, the summary of :meth:`robopath.results.PlanResult.show`
(:func:`robopath.output.tables.show_summary`), and ``"rosbag"``, ``"ros_yaml"``
(:mod:`robopath.output.ros`: :meth:`~robopath.results.PlanResult.to_rosbag`).
"""

from . import ros  # noqa: F401 - registers the result's "rosbag" and "ros_yaml" renderers
from . import tables  # noqa: F401 - registers the result's "show" renderer
from .files import write_atomic, write_result_files
from .rebuild import curve_from_result, load_result, robot_from_result, trajectory_from_result

__all__ = ["write_atomic", "write_result_files", "load_result", "robot_from_result",
           "trajectory_from_result", "curve_from_result"]
