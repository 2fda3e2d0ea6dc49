"""Figures of a planned trajectory (the thesis's chapter 6 plots, section 5.7 outputs 1-7).

:func:`plot_result` turns a result JSON (as loaded by :func:`robopath.results.load_result`) into
PNG files:

===========================  =====================================================================
``joint_positions.png``      joint angles [deg], one subplot per joint (Figs 6.3-6.4, 6.12-6.13)
``joint_velocities.png``     joint velocities [deg/s] (Figs 6.14-6.15)
``joint_accelerations.png``  joint accelerations [deg/s^2] (Figs 6.16-6.17)
``joint_jerks.png``          joint jerks [deg/s^3], piecewise constant (Figs 6.18-6.19)
``joint_torques.png``        joint torques [N m] (Figs 6.5, 6.20-6.21); needs the robot
``tip_acceleration.png``     end-effector acceleration magnitude [m/s^2] (Fig. 6.22); robot needed
``path.png``                 the Cartesian path, its control polygon and numbered knots (Fig. 6.1)
``arm_top_view.png``         the arm drawn at every knot over the path (Figs 6.2, 6.23)
``overview.png``             a 2 x 3 grid of all quantities, every joint, for a one-glance look
===========================  =====================================================================

The per-joint figures draw the limits as red dashed horizontal lines ("lower limit",
"upper limit"), the knot times as light vertical lines (numbered along the top axis) and annotate
the extreme values. A limit far outside the curve's range (more than 60 % of the data span beyond
it, such as a 20 N m torque limit for a 0.8 N m torque) is still drawn but left off the visible
range so the curve stays readable; its legend entry then says "(off scale)".

This module writes the figure set; what it draws lives by concept: the panels against time in
:mod:`robopath.output.quantity_panels`, the drawings in the plane in
:mod:`robopath.output.path_drawings`, the Agg canvas in :mod:`robopath.output.canvas`. Their
helpers :func:`plot_joint_quantity`, :func:`plot_tip_acceleration`, :func:`plot_clearance`,
:func:`plot_path`, :func:`plot_arm` and :func:`draw_obstacles` are importable from here too; they
draw on given matplotlib Axes, for composing figures in notebooks::

    import matplotlib.pyplot as plt
    from robopath.output import load_result, trajectory_from_result
    from robopath.output.plots import plot_joint_quantity

    traj = trajectory_from_result(load_result("result.json"))
    fig, axes = plt.subplots(2, 1, sharex=True)
    plot_joint_quantity(axes, traj, "acceleration")

matplotlib is imported lazily, inside the functions: importing this module does not import it.
:func:`plot_result` renders on :class:`matplotlib.figure.Figure` objects with the Agg canvas, so
it never touches pyplot or the global backend (safe in notebooks and without a display).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .canvas import JOINT_COLORS, KNOT_COLOR, LIMIT_COLOR  # noqa: F401 - importable from here
from .canvas import legend_outside, new_figure, save_png
from .path_drawings import (
    Geometry2R,
    arm_points,
    curve_points,
    draw_deviation,
    draw_obstacles,
    plot_arm,
    plot_path,
    plot_path_3d,
)
from ..constraints import families
from .quantity_panels import (
    QUANTITIES,
    knot_numbers_on_top,
    plot_clearance,
    plot_joint_quantity,
    plot_tip_acceleration,
    plot_tip_quantity,
)
from .rebuild import curve_from_result, trajectory_from_result

__all__ = [
    "QUANTITIES",
    "PLOT_FILES",
    "plot_files",
    "plot_result",
    "plot_joint_quantity",
    "plot_tip_acceleration",
    "plot_path",
    "plot_arm",
    "plot_clearance",
    "draw_obstacles",
]



def plot_files() -> dict[str, str]:
    """The file name of each figure :func:`plot_result` can write, in writing order: every
    constraint family's panel (in the order of ROBOPATH's outputs), then the path, the arm and
    the overview."""
    panels = sorted((f for f in families() if f.plot is not None),
                    key=lambda f: (f.plot.output, f.order))
    return {**{f.name: f.plot.file for f in panels}, "path": "path.png",
            "arm": "arm_top_view.png", "overview": "overview.png"}


#: :func:`plot_files` as this module loaded (the families then registered).
PLOT_FILES: dict[str, str] = plot_files()

_PER_JOINT_SIZE = (10.0, 6.0)


# ------------------------------------------------------------------------------ plot_result
def _arm_model(data: dict[str, Any], traj: dict[str, Any], knots: np.ndarray) -> Any:
    """What to draw the arm with: the robot model, else a 2R arm from the link lengths.

    The 2R fallback (origin 0, zero offsets) is used only if it reproduces the Cartesian knots.
    """
    if traj.get("robot") is not None:
        return traj["robot"]
    lengths = (data.get("robot") or {}).get("link_lengths")
    if not lengths or len(lengths) < 2:
        return None
    geom = Geometry2R(lengths[0], lengths[1])
    theta = np.radians(np.asarray(traj["joint_knots"], dtype=float))[:, :2]
    tip = arm_points(geom, theta)[:, -1]
    scale = geom.l1 + geom.l2
    if tip.shape == knots.shape and np.max(np.abs(tip - knots)) <= 1e-6 * scale:
        return geom
    return None


def plot_result(data: dict[str, Any], out: str | Path, robot: Any = None,
                dpi: int = 120) -> list[Path]:
    """Write the figures of a result as PNG files (see the module docstring for the list).

    Torque and tip-acceleration figures need the robot model (``robot``, or rebuilt from the
    result's ``robot`` entry); without it they are not written. The arm's top view needs the
    robot or, failing that, the result's ``robot.link_lengths`` (used only when they reproduce
    the knots); without either it is not written. Every file is written atomically.

    Args:
        data: a result JSON, as loaded by :func:`robopath.results.load_result`.
        out: the output folder (created if missing).
        robot: the :class:`robopath.robot.RobotModel`, if already loaded.
        dpi: resolution of the PNG files.

    Returns:
        The paths written, in the order of :data:`PLOT_FILES`.

    Raises:
        OutputError: the folder cannot be created or written.
        KeyError: ``data`` lacks ``intervals``, ``joint_knots_deg`` or ``cartesian_knots``.
    """
    out = Path(out)
    traj = trajectory_from_result(data, robot=robot)
    title = str(data.get("title") or "robopath result")
    total = float(data.get("total_time", np.sum(np.asarray(data["intervals"], dtype=float))))
    heading = f"{title}: T = {total:.4f} s"
    knots = np.asarray(traj["cartesian_knots"], dtype=float)[:, :2]
    n_joints = np.asarray(traj["position"]).shape[1]
    written: list[Path] = []

    files = plot_files()
    panels = [f for f in families() if f.plot is not None and f.name in traj]
    for fam in sorted(panels, key=lambda f: (f.plot.output, f.order)):
        drawing = fam.plot.drawing or ("joints" if fam.per_joint else "tip")
        if drawing == "joints":
            fig = new_figure(_PER_JOINT_SIZE if n_joints <= 2 else (10.0, 3.0 * n_joints))
            axes = fig.subplots(n_joints, 1, sharex=True, squeeze=False)[:, 0]
            plot_joint_quantity(axes, traj, fam.name)
            fig.suptitle(f"Optimum joint {fam.plot.title} - {heading}", fontsize=12)
        else:
            fig = new_figure(_PER_JOINT_SIZE)
            ax = fig.subplots()
            if drawing == "clearance":
                plot_clearance(ax, traj, data)
                title = "Clearance to the obstacles"
            else:
                plot_tip_quantity(ax, traj, fam.name)
                title = f"Optimum {fam.plot.title}"
            knot_numbers_on_top(ax, np.asarray(traj["knot_times"], dtype=float))
            fig.suptitle(f"{title} - {heading}", fontsize=12)
        written.append(save_png(fig, out / files[fam.name], dpi))

    kind = (data.get("curve") or "path").strip().lower()
    labels = tuple((data.get("robot") or {}).get("plane_labels") or ("x", "y"))
    obstacles = data.get("obstacles") or []
    axes_world = (data.get("robot") or {}).get("plane_axes")
    knots3 = np.asarray(traj["cartesian_knots"], dtype=float)
    fig = new_figure(_PER_JOINT_SIZE)
    if knots3.shape[1] == 3:
        # A joint path on a non-planar arm: the tip's path in 3-D.
        ax = fig.add_subplot(projection="3d")
        tip_path = traj["tip"] if "tip" in traj and np.shape(traj["tip"])[1] == 3 else knots3
        plot_path_3d(ax, knots3, tip_path)
        ax.set_title(f"End-effector path (joint knots, world frame) - {heading}", fontsize=12)
        written.append(save_png(fig, out / files["path"], dpi))
        curve = None
    else:
        curve = curve_from_result(data)
        ctrl = data.get("control_points") or []
        if kind in ("knots", "joints"):
            ctrl = []  # the "control points" are the knots themselves
        ax = fig.subplots()
        if kind == "joints" and "tip" in traj:
            curve_pts = np.asarray(traj["tip"], dtype=float)
            ax.plot(curve_pts[:, 0], curve_pts[:, 1], color="0.6", lw=1.0, zorder=1,
                    label="tip along the trajectory")
        plot_path(ax, ctrl, knots, curve, axis_labels=labels)
        draw_deviation(ax, data, traj)
        if obstacles and axes_world is not None:
            draw_obstacles(ax, obstacles, *axes_world)
            ax.legend(loc="best", fontsize=8, framealpha=0.9)
        ax.set_title(f"End-effector path ({kind}) in the ({labels[0]}, {labels[1]}) plane - "
                     f"{heading}", fontsize=12)
        written.append(save_png(fig, out / files["path"], dpi))

    arm = _arm_model(data, traj, knots) if knots3.shape[1] == 2 else None
    if arm is not None:
        fig = new_figure(_PER_JOINT_SIZE)
        ax = fig.subplots()
        dense = curve_points(curve, np.zeros((0, 2)), knots, 400)
        plot_arm(ax, arm, traj["joint_knots"], knots, path_points=dense, axis_labels=labels,
                 joint_units=traj.get("joint_units"))
        if obstacles and axes_world is not None:
            draw_obstacles(ax, obstacles, *axes_world)
            legend_outside(ax)
        ax.set_title(f"The arm at the knots, ({labels[0]}, {labels[1]}) plane - {heading}",
                     fontsize=12)
        written.append(save_png(fig, out / files["arm"], dpi))

    # The overview: every family with an overview panel that the trajectory has, and the
    # always-reported ones it lacks (the robot's: torque, tip acceleration) as placeholders.
    shown = [f for f in families() if f.plot is not None and f.plot.overview
             and (f.name in traj or f.reported_unlimited)]
    fig = new_figure((16.0, 9.0) if len(shown) <= 6 else (16.0, 13.5))
    grid = fig.subplots(max(2, -(-len(shown) // 3)), 3)
    for ax in grid.ravel()[len(shown):]:
        ax.set_axis_off()
    for ax, fam in zip(grid.ravel(), shown):
        if fam.name not in traj:
            ax.text(0.5, 0.5, f"no {fam.label}\n(robot model not available)",
                    ha="center", va="center", transform=ax.transAxes, color="0.4")
            ax.set_title(fam.plot.title if fam.per_joint else fam.label, fontsize=10)
            ax.set_axis_off()
        elif not fam.per_joint:
            plot_tip_quantity(ax, traj, fam.name, annotate=False)
            ax.set_title(fam.label, fontsize=10)
            ax.legend(loc="best", fontsize=7, framealpha=0.9)
        else:
            plot_joint_quantity(ax, traj, fam.name)
    fig.suptitle(f"Overview - {heading}", fontsize=13)
    written.append(save_png(fig, out / files["overview"], dpi))
    return written
