"""Outputs: files, rebuilding from a result JSON, the result summary, plots, animation.

The only package that imports matplotlib and meshcat (lazily, inside the functions).

Importing it registers the result's renderers (:func:`robopath.results.register_renderer`):
``"show"``, the summary of :meth:`robopath.results.PlanResult.show`
(:func:`robopath.output.tables.show_summary`), and ``"rosbag"``, ``"ros_yaml"``
(:mod:`robopath.output.ros`: :meth:`~robopath.results.PlanResult.to_rosbag`), and
``"figures"``, the matplotlib Figures of :meth:`~robopath.results.PlanResult.figure`
(:func:`robopath.output.plots.figures_of`, imported when first asked: matplotlib is not loaded
before).
"""

from typing import Any, Collection

from ..results import register_renderer
from . import ros  # noqa: F401 - registers the result's "rosbag" and "ros_yaml" renderers
from . import tables  # noqa: F401 - registers the result's "show" renderer
from .files import write_atomic, write_result_files
from .rebuild import curve_from_result, load_result, robot_from_result, trajectory_from_result


def result_figures(result: Any, kinds: Collection[str] | None = None, robot: Any = None,
                   dpi: int = 100, into: Any = None) -> dict[str, Any]:
    """The result's figures as matplotlib Figures (:func:`robopath.output.plots.figures_of`
    on its JSON): ``{key: Figure}``; ``robot``: its model, if loaded (else rebuilt); ``into``:
    a Figure to draw the one kind into (cleared, its canvas kept)."""
    from .plots import figures_of

    return figures_of(result.to_dict(), robot=robot, dpi=dpi, figures=kinds, into=into)


register_renderer("figures", result_figures)

__all__ = ["write_atomic", "write_result_files", "load_result", "robot_from_result",
           "trajectory_from_result", "curve_from_result", "result_figures"]
