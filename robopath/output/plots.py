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
"upper limit"), the knot times as light vertical lines (numbered along the top axis; on a long
path at most 30 of them, evenly spaced, the first and the last always) and annotate the extreme
values. A limit far outside the curve's range (more than 60 % of the data span beyond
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
it never touches pyplot or the global backend (safe in notebooks and without a display). Each
figure is laid out once from its measured decorations and drawn once; the knot lines are one
collection per Axes and the arm's poses one, whatever the number of knots; on Linux the set
is split between this process and a forked copy of it when that is safe
(:func:`robopath.output.canvas.draw_files`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Collection

import numpy as np

from ..exceptions import InputError
from ..results import CSV_SAMPLES_PER_SPAN
from .canvas import JOINT_COLORS, KNOT_COLOR, LIMIT_COLOR  # noqa: F401 - importable from here
from .canvas import (draw_files, drawing_into, drawing_style, fit_layout, legend_outside,
                     new_figure, save_png)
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

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = [
    "QUANTITIES",
    "PLOT_FILES",
    "plot_files",
    "plot_result",
    "figures_of",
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
# The figures sample the trajectory as the CSV does (CSV_SAMPLES_PER_SPAN per span), but at
# about this many instants at most on a long path (20 per span at 1025 knots: a figure is
# 1200 pixels wide), and never fewer than _LEAST_PER_SPAN per span.
_MOST_SAMPLES, _LEAST_PER_SPAN = 20_000, 16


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
    theta = np.radians(np.asarray(traj.get("joint_knots_deg", traj["joint_knots"]),
                                   dtype=float))[:, :2]
    tip = arm_points(geom, theta)[:, -1]
    scale = geom.l1 + geom.l2
    if tip.shape == knots.shape and np.max(np.abs(tip - knots)) <= 1e-6 * scale:
        return geom
    return None


def _chosen(figures: Collection[str] | None) -> set[str] | None:
    """The figures asked for, checked against :func:`plot_files` (None: every one)."""
    if figures is None:
        return None
    names = {figures} if isinstance(figures, str) else set(figures)
    files = plot_files()
    unknown = sorted(str(name) for name in names - set(files))
    if unknown:
        raise InputError(f"unknown figure {', '.join(map(repr, unknown))}; the figures are "
                         f"{', '.join(files)}", unknown[0])
    return names


def plot_result(data: dict[str, Any], out: str | Path, robot: Any = None, dpi: int = 120,
                figures: Collection[str] | None = None) -> list[Path]:
    """Write the figures of a result as PNG files (see the module docstring for the list).

    Torque and tip-acceleration figures need the robot model (``robot``, or rebuilt from the
    result's ``robot`` entry); without it they are not written. The arm's top view needs the
    robot or, failing that, the result's ``robot.link_lengths`` (used only when they reproduce
    the knots); without either it is not written. Every file is written atomically, each
    figure drawn once (its layout measured once, no layout engine); on a long path the knot
    lines are one artist per Axes, at most :data:`~robopath.output.canvas.MAX_KNOT_LABELS`
    knots are numbered and the curves are sampled at about 20 000 instants (50 per interval,
    as in the CSV, up to 400 intervals; at least 16).

    Args:
        data: a result JSON, as loaded by :func:`robopath.results.load_result`.
        out: the output folder (created if missing).
        robot: the :class:`robopath.robot.RobotModel`, if already loaded.
        dpi: resolution of the PNG files [dots per inch].
        figures: the figures to write, keys of :func:`plot_files` (``{"overview"}`` for the
            one-glance figure alone); None: every one.

    Returns:
        The paths written, in the order of :data:`PLOT_FILES` (a figure asked for but not
        drawable, such as the torques without a robot, is not written).

    Raises:
        InputError: ``figures`` names a figure that :func:`plot_files` does not list.
        OutputError: the folder cannot be created or written.
        KeyError: ``data`` lacks ``intervals``, ``joint_knots_deg`` or ``cartesian_knots``.
    """
    chosen = _chosen(figures)
    spans = max(len(data["intervals"]), 1)
    traj = trajectory_from_result(data, robot=robot, per_span=min(
        CSV_SAMPLES_PER_SPAN, max(_LEAST_PER_SPAN, -(-_MOST_SAMPLES // spans))))
    with drawing_style():
        return _write_figures(data, traj, Path(out), dpi,
                              (lambda name: True) if chosen is None else chosen.__contains__)


def figures_of(data: dict[str, Any], robot: Any = None, dpi: int = 100,
               figures: Collection[str] | None = None, into: "Figure | None" = None
               ) -> dict[str, "Figure"]:
    """The figures of a result as matplotlib Figures, the same as :func:`plot_result`'s PNG
    files (``result.figure(kind)``, ``rp.figures(result)``).

    Args:
        data: a result JSON (a result's ``to_dict()``, or as :func:`load_result` loads it).
        robot: the robot model, if already loaded (else rebuilt from ``data``).
        dpi: the Figures' resolution [dots per inch].
        figures: the figures wanted, keys of :func:`plot_files` or its files' stems
            (``"velocity"`` or ``"joint_velocities"``); None: every one.
        into: draw the one figure asked for into this Figure (cleared; its canvas, size and
            resolution kept), instead of a new one: a notebook's figure updated in place.

    Returns:
        ``{key: Figure}`` in :func:`plot_files` order (a figure not drawable, such as the
        torques without a robot, is absent). Each Figure has its own Agg canvas; none is
        registered with pyplot.

    Raises:
        InputError: an unknown figure name, or ``into`` with other than one figure.
    """
    chosen = _chosen(_keys(figures))
    if into is not None and (chosen is None or len(chosen) != 1):
        raise InputError("a figure drawn into a given Figure must be one kind, got "
                         f"{'every one' if chosen is None else sorted(chosen)}", figures)
    spans = max(len(data["intervals"]), 1)
    traj = trajectory_from_result(data, robot=robot, per_span=min(
        CSV_SAMPLES_PER_SPAN, max(_LEAST_PER_SPAN, -(-_MOST_SAMPLES // spans))))
    wanted = (lambda name: True) if chosen is None else chosen.__contains__
    with drawing_style():
        if into is None:
            return {name: draw() for name, (_, draw) in
                    _drawers(data, traj, dpi, wanted, None).items()}
        # A per-joint figure drawn into the same Figure again keeps its Axes (emptied of the
        # last drawing: a third of the time, :func:`_joint_sheet`) if the Figure is as this
        # left it; anything else (another kind, what a user added) clears it.
        sheets = {}
        if getattr(into, "_robopath_drawn", None) == _fingerprint(into):
            sheets = {n: s for n, s in getattr(into, "_robopath_sheets", {}).items()
                      if s[0] is into and all(ax in into.axes for ax in s[1].ravel())}
        out = {}
        for name, (_, draw) in _drawers(data, traj, into.dpi, wanted, sheets).items():
            with drawing_into(into):
                out[name] = draw()
        into._robopath_sheets = sheets if len(into.axes) == sum(
            s[1].size for s in sheets.values()) else {}
        into._robopath_drawn = _fingerprint(into)
        return out


def _fingerprint(fig: "Figure") -> tuple:
    """What a Figure holds beyond robopath's own curves: its children, each Axes' scales,
    artists, insets and tables (a redraw reuses the Axes only while it is unchanged)."""
    return (tuple(id(c) for c in fig.get_children()),
            tuple((ax.get_xscale(), ax.get_yscale(), tuple(map(id, ax.artists)),
                   tuple(map(id, ax.child_axes)), tuple(map(id, ax.tables)))
                  for ax in fig.axes))


def _keys(figures: Collection[str] | None) -> Collection[str] | None:
    """Figure names as :func:`plot_files`' keys (a file's stem, ``joint_velocities``, too)."""
    if figures is None:
        return None
    names = [figures] if isinstance(figures, str) else list(figures)
    stems = {Path(file).stem: key for key, file in plot_files().items()}
    return [stems.get(str(n), n) for n in names]


def _write_figures(data: dict[str, Any], traj: dict[str, Any], out: Path, dpi: int,
                   wanted: Callable[[str], bool]) -> list[Path]:
    """Draw and write the figures ``wanted`` accepts (by :func:`plot_files` key), each job
    weighted by its cost for :func:`~robopath.output.canvas.draw_files` (two processes)."""
    files = plot_files()
    sheets: dict[Any, Any] = {}  # the per-joint figure, reused (_joint_sheet)
    return draw_files([(weight, lambda name=name, draw=draw: save_png(draw(), out / files[name],
                                                                      dpi))
                       for name, (weight, draw) in _drawers(data, traj, dpi, wanted,
                                                            sheets).items()])


def _drawers(data: dict[str, Any], traj: dict[str, Any], dpi: int,
             wanted: Callable[[str], bool], sheets: dict[Any, Any] | None
             ) -> dict[str, tuple[float, Callable[[], "Figure"]]]:
    """Each figure ``wanted`` accepts that can be drawn: ``{key: (weight, draw)}``. The weight
    is its cost for :func:`~robopath.output.canvas.draw_files`: about the seconds each took at
    120 dpi, 9 knots, and their growth with the knots (``k``, in thousands: the knot lines, the
    poses). ``sheets``: the per-joint figure shared by the joint panels (emptied for each,
    :func:`_joint_sheet`); None: each its own."""
    title = str(data.get("title") or "robopath result")
    total = float(data.get("total_time", np.sum(np.asarray(data["intervals"], dtype=float))))
    heading = f"{title}: T = {total:.4f} s"
    n_joints = np.asarray(traj["position"]).shape[1]
    k = len(traj["knot_times"]) / 1000.0
    jobs: dict[str, tuple[float, Callable[[], "Figure"]]] = {}

    def job(weight: float, name: str, draw: Callable[[], "Figure"]) -> None:
        jobs[name] = (weight, draw)

    panels = [f for f in families() if f.plot is not None and f.name in traj and wanted(f.name)]
    for fam in sorted(panels, key=lambda f: (f.plot.output, f.order)):
        per_joint = (fam.plot.drawing or ("joints" if fam.per_joint else "tip")) == "joints"
        job(0.3 + 0.075 * n_joints if per_joint else 0.35 + 0.25 * k, fam.name,
            lambda fam=fam: _panel_figure(fam, traj, data, heading, dpi,
                                          {} if sheets is None else sheets))
    knots3 = np.asarray(traj["cartesian_knots"], dtype=float)
    planar = knots3.shape[1] == 2
    curve = curve_from_result(data) if planar and (wanted("path") or wanted("arm")) else None
    if wanted("path"):
        job(0.5 + 0.15 * k, "path", lambda: _path_figure(data, traj, curve, heading, dpi))
    arm = _arm_model(data, traj, knots3[:, :2]) if planar and wanted("arm") else None
    if arm is not None:
        job(0.4 + 0.4 * k, "arm", lambda: _arm_figure(data, traj, arm, curve, heading, dpi))
    if wanted("overview"):
        job(0.25 * len(_overview_families(traj)) * (1.0 + 0.3 * k), "overview",
            lambda: _overview_figure(traj, heading, dpi))
    return jobs


def _panel_figure(fam: Any, traj: dict[str, Any], data: dict[str, Any], heading: str,
                  dpi: int, sheets: dict[Any, Any]) -> "Figure":
    """One family's figure: a subplot per joint (on the figure of :func:`_joint_sheet`), or
    the tip quantity or the clearance."""
    drawing = fam.plot.drawing or ("joints" if fam.per_joint else "tip")
    n_joints = np.asarray(traj["position"]).shape[1]
    if drawing == "joints":
        fig, axes = _joint_sheet(sheets, n_joints, dpi)
        plot_joint_quantity(axes[:, 0], traj, fam.name)
        header = fig.suptitle(f"Optimum joint {fam.plot.title} - {heading}", fontsize=12)
    else:
        fig = new_figure(_PER_JOINT_SIZE, dpi, layout=None)
        axes = fig.subplots(squeeze=False)
        ax = axes[0, 0]
        if drawing == "clearance":
            plot_clearance(ax, traj, data)
            title = "Clearance to the obstacles"
        else:
            plot_tip_quantity(ax, traj, fam.name)
            title = f"Optimum {fam.plot.title}"
        knot_numbers_on_top(ax, np.asarray(traj["knot_times"], dtype=float))
        header = fig.suptitle(f"{title} - {heading}", fontsize=12)
    fit_layout(fig, axes, header)
    return fig


def _joint_sheet(sheets: dict[Any, Any], n_joints: int, dpi: int) -> tuple["Figure", Any]:
    """The Figure and its (n_joints, 1) Axes for a per-joint quantity, emptied.

    Made once per :func:`plot_result` (per process) and emptied of what the last quantity
    drew for the next: its Axes, their ticks and the tick labels' text layouts are kept, a
    third of such a figure's time.
    """
    if n_joints not in sheets:
        fig = new_figure(_PER_JOINT_SIZE if n_joints <= 2 else (10.0, 3.0 * n_joints), dpi,
                         layout=None)
        sheets[n_joints] = fig, fig.subplots(n_joints, 1, sharex=True, squeeze=False)
        return sheets[n_joints]
    fig, axes = sheets[n_joints]
    for ax in axes.ravel():
        for artist in [*ax.lines, *ax.collections, *ax.patches, *ax.texts, *ax.images]:
            artist.remove()
        if ax.get_legend() is not None:
            ax.get_legend().remove()
        for loc in ("left", "center", "right"):
            ax.set_title("", loc=loc)
        ax.set_xlabel("")
        ax.set_ylabel("")
    return fig, axes


def _path_figure(data: dict[str, Any], traj: dict[str, Any], curve: Any, heading: str,
                 dpi: int) -> "Figure":
    """The Cartesian path: the curve, its control polygon, the numbered knots, the timed
    tip's deviation and the obstacles (a non-planar arm's tip path in 3-D)."""
    knots3 = np.asarray(traj["cartesian_knots"], dtype=float)
    fig = new_figure(_PER_JOINT_SIZE, dpi, layout=None)
    if knots3.shape[1] == 3:
        ax = fig.add_subplot(projection="3d")
        tip_path = traj["tip"] if "tip" in traj and np.shape(traj["tip"])[1] == 3 else knots3
        plot_path_3d(ax, knots3, tip_path)
        ax.set_title(f"End-effector path (joint knots, world frame) - {heading}", fontsize=12)
        return fig
    kind = (data.get("curve") or "path").strip().lower()
    labels = tuple((data.get("robot") or {}).get("plane_labels") or ("x", "y"))
    obstacles = data.get("obstacles") or []
    axes_world = (data.get("robot") or {}).get("plane_axes")
    ctrl = data.get("control_points") or []
    if kind in ("knots", "joints"):
        ctrl = []  # the "control points" are the knots themselves
    axes = fig.subplots(squeeze=False)
    ax = axes[0, 0]
    if kind == "joints" and "tip" in traj:
        curve_pts = np.asarray(traj["tip"], dtype=float)
        ax.plot(curve_pts[:, 0], curve_pts[:, 1], color="0.6", lw=1.0, zorder=1,
                label="tip along the trajectory")
    plot_path(ax, ctrl, knots3, curve, axis_labels=labels)
    draw_deviation(ax, data, traj)
    if obstacles and axes_world is not None:
        draw_obstacles(ax, obstacles, *axes_world)
        ax.legend(loc="best", fontsize=8, framealpha=0.9)
    ax.set_title(f"End-effector path ({kind}) in the ({labels[0]}, {labels[1]}) plane - "
                 f"{heading}", fontsize=12, y=1.0)
    fit_layout(fig, axes)
    return fig


def _arm_figure(data: dict[str, Any], traj: dict[str, Any], arm: Any, curve: Any,
                heading: str, dpi: int) -> "Figure":
    """The arm drawn at every knot over the path, with the obstacles."""
    knots = np.asarray(traj["cartesian_knots"], dtype=float)[:, :2]
    labels = tuple((data.get("robot") or {}).get("plane_labels") or ("x", "y"))
    obstacles = data.get("obstacles") or []
    axes_world = (data.get("robot") or {}).get("plane_axes")
    fig = new_figure(_PER_JOINT_SIZE, dpi, layout=None)
    axes = fig.subplots(squeeze=False)
    ax = axes[0, 0]
    dense = curve_points(curve, np.zeros((0, 2)), knots, 400)
    plot_arm(ax, arm, traj.get("joint_knots_deg", traj["joint_knots"]), knots,
             path_points=dense, axis_labels=labels, joint_units=traj.get("joint_units"))
    if obstacles and axes_world is not None:
        draw_obstacles(ax, obstacles, *axes_world)
        legend_outside(ax)
    ax.set_title(f"The arm at the knots, ({labels[0]}, {labels[1]}) plane - {heading}",
                 fontsize=12, y=1.0)
    fit_layout(fig, axes)
    return fig


def _overview_families(traj: dict[str, Any]) -> list[Any]:
    """The overview's panels: every family with an overview panel that the trajectory has,
    and the always-reported ones it lacks (drawn as placeholders)."""
    return [f for f in families() if f.plot is not None and f.plot.overview
            and (f.name in traj or f.reported_unlimited)]


def _overview_figure(traj: dict[str, Any], heading: str, dpi: int) -> "Figure":
    """Every family with an overview panel that the trajectory has, and the always-reported
    ones it lacks (the robot's: torque, tip acceleration) as placeholders, in a grid."""
    shown = _overview_families(traj)
    fig = new_figure((16.0, 9.0) if len(shown) <= 6 else (16.0, 13.5), dpi, layout=None)
    grid = fig.subplots(max(2, -(-len(shown) // 3)), 3, squeeze=False)
    for ax in grid.ravel()[len(shown):]:
        ax.set_axis_off()
    for ax, fam in zip(grid.ravel(), shown):
        if fam.name not in traj:
            ax.text(0.5, 0.5, f"no {fam.label}\n(robot model not available)",
                    ha="center", va="center", transform=ax.transAxes, color="0.4")
            ax.set_title(fam.plot.title if fam.per_joint else fam.label, fontsize=10, y=1.0)
            ax.set_axis_off()
        elif not fam.per_joint:
            plot_tip_quantity(ax, traj, fam.name, annotate=False)
            ax.set_title(fam.label, fontsize=10, y=1.0)
            ax.legend(loc="best", fontsize=7, framealpha=0.9)
        else:
            plot_joint_quantity(ax, traj, fam.name)
    header = fig.suptitle(f"Overview - {heading}", fontsize=13)
    fit_layout(fig, grid, header)
    return fig
