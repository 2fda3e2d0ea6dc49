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

The helpers :func:`plot_joint_quantity`, :func:`plot_tip_acceleration`, :func:`plot_path` and
:func:`plot_arm` draw on given matplotlib Axes, for composing figures in notebooks::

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

import io
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ..units import to_user
from .files import write_atomic
from .rebuild import curve_from_result, trajectory_from_result

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..curves import Path as CurvePath

__all__ = [
    "QUANTITIES",
    "PLOT_FILES",
    "plot_result",
    "plot_joint_quantity",
    "plot_tip_acceleration",
    "plot_path",
    "plot_arm",
    "plot_clearance",
    "draw_obstacles",
]

#: Joint quantities: column name -> (axis label with unit, unit, plural title word).
QUANTITIES: dict[str, tuple[str, str, str]] = {
    "position": ("joint angle [deg]", "deg", "positions"),
    "velocity": ("joint velocity [deg/s]", "deg/s", "velocities"),
    "acceleration": ("joint acceleration [deg/s²]", "deg/s²", "accelerations"),
    "jerk": ("joint jerk [deg/s³]", "deg/s³", "jerks"),
    "torque": ("joint torque [N m]", "N m", "torques"),
}

_LINEAR_UNITS = {"position": "m", "velocity": "m/s", "acceleration": "m/s²", "jerk": "m/s³",
                 "torque": "N"}

#: File name of each figure written by :func:`plot_result`, in writing order.
PLOT_FILES: dict[str, str] = {
    "position": "joint_positions.png",
    "velocity": "joint_velocities.png",
    "acceleration": "joint_accelerations.png",
    "jerk": "joint_jerks.png",
    "torque": "joint_torques.png",
    "tip_acceleration": "tip_acceleration.png",
    "clearance": "clearance.png",
    "path": "path.png",
    "arm": "arm_top_view.png",
    "overview": "overview.png",
}

#: Joint line colours (red is kept for the limits).
JOINT_COLORS = ("tab:blue", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive",
                "tab:cyan", "tab:gray")
LIMIT_COLOR = "tab:red"
KNOT_COLOR = "0.55"

_PER_JOINT_SIZE = (10.0, 6.0)
# A limit farther than this fraction of the data span beyond the data is left off the view.
_NEAR_LIMIT = 0.6
# Padding of the view around the data, as a fraction of the data span.
_PAD = 0.18

_TIP_LABEL = "tip acceleration [m/s²]"


# ---------------------------------------------------------------------------------- helpers
def _joint_color(j: int) -> str:
    return JOINT_COLORS[j % len(JOINT_COLORS)]


def _is_axes(obj: Any) -> bool:
    """Whether ``obj`` is a single matplotlib Axes (not a sequence or array of them)."""
    return hasattr(obj, "plot") and hasattr(obj, "get_lines")


def _limit(limits: dict[str, Any], name: str, key: str, j: int | None) -> float | None:
    """One limit value in user units, or None when unconstrained or missing."""
    entry = (limits or {}).get(name) or {}
    value = entry.get(key)
    if value is None:
        return None
    if j is not None:
        if not isinstance(value, (list, tuple)) or j >= len(value):
            return None
        value = value[j]
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _fmt(value: float) -> str:
    """A number for labels: 5 significant digits, binary noise removed (239.99999999999997)."""
    return f"{float(value):.5g}"


def _range_text(bounds: dict[str, float]) -> str:
    """``{"lower": -200, "upper": 200}`` -> "±200"; one-sided -> "lower -240" / "upper 240"."""
    lo, hi = bounds.get("lower"), bounds.get("upper")
    if lo is not None and hi is not None:
        return f"±{_fmt(hi)}" if math.isclose(lo, -hi, rel_tol=1e-9, abs_tol=1e-12) else \
            f"{_fmt(lo)} to {_fmt(hi)}"
    return f"lower {_fmt(lo)}" if lo is not None else f"upper {_fmt(hi)}"


def _view(lo: float, hi: float, limits: Sequence[float]) -> tuple[tuple[float, float], set[int]]:
    """The y range for data in [lo, hi] and the limits near enough to show.

    Returns:
        ``((bottom, top), shown)`` where ``shown`` holds the indices of ``limits`` inside the
        view.
    """
    span = hi - lo
    if not span > 0:
        span = max(abs(hi), abs(lo), 1.0) * 0.1
    bottom, top = lo - _PAD * span, hi + _PAD * span
    shown = set()
    for i, value in enumerate(limits):
        if lo - _NEAR_LIMIT * span <= value <= hi + _NEAR_LIMIT * span:
            shown.add(i)
            bottom = min(bottom, value - 0.5 * _PAD * span)
            top = max(top, value + 0.5 * _PAD * span)
    return (bottom, top), shown


def _legend_outside(ax: "Axes") -> None:
    """The legend to the right of the axes (never over the curves or the limit lines)."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8,
              framealpha=0.9)


def _knot_lines(ax: "Axes", knot_times: np.ndarray, label: bool) -> None:
    """Light vertical lines at the knot times."""
    for i, t in enumerate(knot_times):
        ax.axvline(float(t), color=KNOT_COLOR, lw=0.9, alpha=0.6, zorder=0,
                   label="knot times" if (label and i == 0) else None)


def _knot_numbers_on_top(ax: "Axes", knot_times: np.ndarray) -> None:
    """Number the knots (1, 2, ...) on a secondary x axis along the top of ``ax``."""
    sec = ax.secondary_xaxis("top")
    sec.set_xticks([float(t) for t in knot_times],
                   labels=[str(i + 1) for i in range(len(knot_times))])
    sec.tick_params(labelsize=8, colors="0.35", length=3)
    sec.set_xlabel("knot", fontsize=8, color="0.35", labelpad=2)


def _annotate_extremes(ax: "Axes", t: np.ndarray, y: np.ndarray, unit: str, color: str,
                       kinds: Sequence[str] = ("max", "min"),
                       edges: np.ndarray | None = None) -> None:
    """Mark and label the maximum and/or the minimum of a curve.

    The one-line label sits beside the point, on the side towards the middle of the time axis,
    just above a maximum and just below a minimum, so it stays inside the axes.

    Args:
        ax: the Axes.
        t: sample times [s] (with ``edges``: the middles of the spans).
        y: the values at ``t`` (with ``edges``: one constant value per span).
        unit: the unit for the label.
        color: the label's colour.
        kinds: which extremes to label.
        edges: span boundaries [s] for a piecewise-constant quantity (the jerk): the label then
            names the span's time range instead of an instant.
    """
    t_mid = 0.5 * (float(t[0]) + float(t[-1])) if edges is None else \
        0.5 * (float(edges[0]) + float(edges[-1]))
    for kind in kinds:
        idx = int(np.argmax(y)) if kind == "max" else int(np.argmin(y))
        dy, va = (3, "bottom") if kind == "max" else (-3, "top")
        tx, ty = float(t[idx]), float(y[idx])
        ha = "left" if tx <= t_mid else "right"
        where = f"t = {tx:.3f} s" if edges is None else \
            f"t = {float(edges[idx]):.3f}-{float(edges[idx + 1]):.3f} s"
        ax.plot([tx], [ty], marker="o", ms=5, mfc="white", mec=color, mew=1.3, zorder=4)
        ax.annotate(f"{kind} {_fmt(ty)} {unit} at {where}", (tx, ty),
                    xytext=(7 if ha == "left" else -7, dy), textcoords="offset points",
                    ha=ha, va=va, fontsize=8, color=color, zorder=5,
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))


def _joint_name(traj: dict[str, Any], j: int) -> str:
    names = traj.get("joint_names")
    return str(names[j]) if names and j < len(names) else f"joint {j + 1}"


def _joint_unit(traj: dict[str, Any], j: int) -> str:
    units = traj.get("joint_units")
    return str(units[j]) if units and j < len(units) else "deg"


def _quantity_label(name: str, units: Sequence[str]) -> tuple[str, str]:
    """Axis label and unit of a joint quantity for joints of the given units."""
    ylabel, unit, _ = QUANTITIES[name]
    kinds = set(units)
    if kinds == {"m"}:
        unit = _LINEAR_UNITS[name]
        ylabel = ylabel.split("[")[0].replace("angle", "position").replace("torque", "force") + \
            f"[{unit}]"
    elif kinds == {"deg", "m"}:
        unit = f"{unit} | {_LINEAR_UNITS[name]}"
        ylabel = ylabel.split("[")[0].replace("angle", "position") + f"[{unit}]"
    return ylabel, unit


def _jerk_steps(traj: dict[str, Any], spline: Any, j: int) -> np.ndarray:
    """Joint j's constant jerk per span in user units (deg/s³ or m/s³)."""
    return to_user(np.asarray(spline.jerk, dtype=float)[:, j], "jerk", _joint_unit(traj, j))


def _joint_series(traj: dict[str, Any], name: str, j: int) -> tuple[np.ndarray, np.ndarray]:
    """Sampled (t, y) of one joint's quantity."""
    return np.asarray(traj["time"], dtype=float), np.asarray(traj[name], dtype=float)[:, j]


def _draw_joint_curve(ax: "Axes", traj: dict[str, Any], name: str, j: int, color: str,
                      label: str) -> None:
    """Draw one joint's curve; the jerk as exact steps when the spline is available."""
    spline = traj.get("spline")
    if name == "jerk" and spline is not None and getattr(spline, "jerk", None) is not None:
        edges = np.asarray(traj["knot_times"], dtype=float)
        ax.stairs(_jerk_steps(traj, spline, j), edges, baseline=None,
                  color=color, lw=1.8, label=label)
        return
    t, y = _joint_series(traj, name, j)
    ax.plot(t, y, color=color, lw=1.8, label=label)


# --------------------------------------------------------------------------- public helpers
def plot_joint_quantity(axes: "Axes | Sequence[Axes]", traj: dict[str, Any], name: str, *,
                        limits: bool = True, knots: bool = True,
                        annotate: bool = True) -> list["Axes"]:
    """Plot one joint quantity against time, with its limits and the knot times.

    Args:
        axes: one Axes per joint (a sequence or array; one subplot per joint), or a single Axes
            to draw every joint on it (limits then dashed in red when every joint has the same
            ones, else in the joint's colour; no annotations).
        traj: a trajectory from :func:`robopath.results.trajectory_from_result` (or a dict with
            at least ``time`` and the column ``name``; ``knot_times``, ``joint_knots``,
            ``limits`` and ``spline`` are used when present).
        name: ``position``, ``velocity``, ``acceleration``, ``jerk`` or ``torque`` (or
            ``tip_acceleration``, which is passed to :func:`plot_tip_acceleration`).
        limits: draw the lower and upper limits (dashed lines labelled "lower/upper limit").
        knots: mark the knot times with light vertical lines (and the knot positions on the
            position curves); per-joint axes also number the knots along the top of the first.
        annotate: label the extreme values (per-joint axes only).

    Returns:
        The Axes drawn on, one per joint (a one-element list for a single Axes).

    Raises:
        KeyError: ``traj`` has no column ``name`` (for example ``torque`` without a robot).
        ValueError: ``name`` is not a joint quantity, or fewer Axes than joints.
    """
    if name == "tip_acceleration":
        ax = axes if _is_axes(axes) else list(np.ravel(np.asarray(axes, dtype=object)))[0]
        return [plot_tip_acceleration(ax, traj, limits=limits, knots=knots, annotate=annotate)]
    if name not in QUANTITIES:
        raise ValueError(f"unknown quantity {name!r}; expected one of {', '.join(QUANTITIES)}")
    if name not in traj:
        raise KeyError(f"the trajectory has no {name!r} column"
                       + (" (torques need the robot model)" if name == "torque" else ""))
    ylabel, unit, _ = QUANTITIES[name]
    values = np.asarray(traj[name], dtype=float)
    n_joints = values.shape[1]
    t = np.asarray(traj["time"], dtype=float)
    knot_times = np.asarray(traj.get("knot_times", []), dtype=float)
    lims = traj.get("limits") or {}

    if _is_axes(axes):
        return [_plot_joints_combined(axes, traj, name, limits, knots)]

    ax_list = list(np.ravel(np.asarray(axes, dtype=object)))
    if len(ax_list) < n_joints:
        raise ValueError(f"{name}: {n_joints} joints but {len(ax_list)} Axes")
    for j in range(n_joints):
        ax = ax_list[j]
        color = _joint_color(j)
        y = values[:, j]
        ylabel, unit = _quantity_label(name, [_joint_unit(traj, j)])
        _draw_joint_curve(ax, traj, name, j, color, _joint_name(traj, j))
        if knots and knot_times.size:
            _knot_lines(ax, knot_times, label=True)
            if name == "position" and "joint_knots" in traj:
                ax.plot(knot_times, np.asarray(traj["joint_knots"], dtype=float)[:, j], "o",
                        ms=4.5, color=color, zorder=3, label="knots")
        bounds = []
        if limits:
            for key, text in (("lower", "lower limit"), ("upper", "upper limit")):
                value = _limit(lims, name, key, j)
                if value is not None:
                    bounds.append((value, text))
        (bottom, top), shown = _view(float(y.min()), float(y.max()), [b[0] for b in bounds])
        for i, (value, text) in enumerate(bounds):
            off = "" if i in shown else " (off scale)"
            ax.axhline(value, color=LIMIT_COLOR, ls="--", lw=1.3,
                       label=f"{text} {_fmt(value)} {unit}{off}")
        ax.set_ylim(bottom, top)
        if annotate:
            spline = traj.get("spline")
            if name == "jerk" and spline is not None and knot_times.size >= 2:
                steps = _jerk_steps(traj, spline, j)
                mids = 0.5 * (knot_times[:-1] + knot_times[1:])
                _annotate_extremes(ax, mids, steps, unit, color, edges=knot_times)
            else:
                _annotate_extremes(ax, t, y, unit, color)
        ax.set_xlim(float(t[0]), float(t[-1]))
        ax.set_ylabel(ylabel)
        ax.set_title(_joint_name(traj, j), fontsize=10, loc="left")
        ax.grid(True, axis="y", alpha=0.35)
        _legend_outside(ax)
    if knots and knot_times.size:
        _knot_numbers_on_top(ax_list[0], knot_times)
    ax_list[n_joints - 1].set_xlabel("time [s]")
    return ax_list[:n_joints]


def _plot_joints_combined(ax: "Axes", traj: dict[str, Any], name: str, limits: bool,
                          knots: bool) -> "Axes":
    """Every joint of one quantity on a single Axes (the overview's panels)."""
    values = np.asarray(traj[name], dtype=float)
    ylabel, unit = _quantity_label(name, [_joint_unit(traj, j) for j in range(values.shape[1])])
    knot_times = np.asarray(traj.get("knot_times", []), dtype=float)
    t = np.asarray(traj["time"], dtype=float)
    lims = traj.get("limits") or {}
    bounds: list[tuple[float, int, str]] = []
    for j in range(values.shape[1]):
        _draw_joint_curve(ax, traj, name, j, _joint_color(j), _joint_name(traj, j))
        if limits:
            for key in ("lower", "upper"):
                value = _limit(lims, name, key, j)
                if value is not None:
                    bounds.append((value, j, key))
    if knots and knot_times.size:
        _knot_lines(ax, knot_times, label=False)
    (bottom, top), shown = _view(float(values.min()), float(values.max()),
                                 [b[0] for b in bounds])
    # The same limits for every joint: one red pair; otherwise dashed in each joint's colour.
    per_key = {key: {v for v, _, k in bounds if k == key} for key in ("lower", "upper")}
    counts = {key: sum(1 for _, _, k in bounds if k == key) for key in per_key}
    shared = all(counts[k] in (0, values.shape[1]) and len(per_key[k]) <= 1 for k in per_key)
    labelled: set[Any] = set()
    off_scale: dict[str, dict[str, float]] = {}
    for i, (value, j, key) in enumerate(bounds):
        if shared and j > 0:
            continue
        if i not in shown:
            off_scale.setdefault("all joints" if shared else f"J{j + 1}", {})[key] = value
        tag = "all joints" if shared else j
        label = None
        if i in shown and tag not in labelled:
            labelled.add(tag)
            label = "limits (all joints)" if shared else f"{_joint_name(traj, j)} limits"
        ax.axhline(value, color=LIMIT_COLOR if shared else _joint_color(j), ls="--", lw=1.1,
                   alpha=0.9, label=label)
    ax.set_ylim(bottom, top)
    ax.set_xlim(float(t[0]), float(t[-1]))
    if off_scale:
        # A legend entry without a handle, so it never collides with the legend or the curves.
        ax.plot([], [], ls="none", label=f"off-scale limits [{unit}]:\n"
                + ", ".join(f"{who} {_range_text(v)}" for who, v in off_scale.items()))
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(QUANTITIES[name][2], fontsize=10)
    ax.grid(True, axis="y", alpha=0.35)
    ax.legend(loc="best", fontsize=7, framealpha=0.9)
    return ax


def plot_tip_acceleration(ax: "Axes", traj: dict[str, Any], *, limits: bool = True,
                          knots: bool = True, annotate: bool = True) -> "Axes":
    """Plot the end-effector acceleration magnitude against time (Fig. 6.22).

    Args:
        ax: the Axes.
        traj: a trajectory with a ``tip_acceleration`` column (needs the robot model).
        limits: draw the upper limit (red dashed).
        knots: mark the knot times.
        annotate: label the maximum.

    Returns:
        ``ax``.

    Raises:
        KeyError: ``traj`` has no ``tip_acceleration`` column.
    """
    if "tip_acceleration" not in traj:
        raise KeyError("the trajectory has no 'tip_acceleration' column (it needs the robot model)")
    t = np.asarray(traj["time"], dtype=float)
    y = np.asarray(traj["tip_acceleration"], dtype=float)
    knot_times = np.asarray(traj.get("knot_times", []), dtype=float)
    color = "tab:blue"
    ax.plot(t, y, color=color, lw=1.8, label="|tip acceleration|")
    if knots and knot_times.size:
        _knot_lines(ax, knot_times, label=True)
    upper = _limit(traj.get("limits") or {}, "tip_acceleration", "upper", None) if limits else None
    (bottom, top), shown = _view(0.0, float(y.max()), [] if upper is None else [upper])
    if upper is not None:
        off = "" if 0 in shown else " (off scale)"
        ax.axhline(upper, color=LIMIT_COLOR, ls="--", lw=1.3,
                   label=f"upper limit {_fmt(upper)} m/s²{off}")
    ax.set_ylim(0.0 if float(y.min()) >= 0.0 else bottom, top)
    ax.set_xlim(float(t[0]), float(t[-1]))
    if annotate:
        _annotate_extremes(ax, t, y, "m/s²", color, kinds=("max",))
    ax.set_xlabel("time [s]")
    ax.set_ylabel(_TIP_LABEL)
    ax.grid(True, axis="y", alpha=0.35)
    _legend_outside(ax)
    return ax


def plot_clearance(ax: "Axes", traj: dict[str, Any], data: dict[str, Any] | None = None, *,
                   knots: bool = True) -> "Axes":
    """The least distance between the arm and the obstacles against time, with its limit.

    Args:
        ax: the Axes.
        traj: a trajectory with a ``clearance`` column (needs the robot and the obstacles).
        data: the result JSON, for the certified minimum and its link and obstacle (optional).
        knots: mark the knot times.

    Returns:
        ``ax``.

    Raises:
        KeyError: ``traj`` has no ``clearance`` column.
    """
    if "clearance" not in traj:
        raise KeyError("the trajectory has no 'clearance' column (it needs obstacles)")
    t = np.asarray(traj["time"], dtype=float)
    y = np.asarray(traj["clearance"], dtype=float)
    ax.plot(t, y, color="tab:blue", lw=1.8, label="least distance, arm to obstacles")
    knot_times = np.asarray(traj.get("knot_times", []), dtype=float)
    if knots and knot_times.size:
        _knot_lines(ax, knot_times, label=True)
    lower = _limit(traj.get("limits") or {}, "clearance", "lower", None)
    if lower is not None:
        ax.axhline(lower, color=LIMIT_COLOR, ls="--", lw=1.3,
                   label=f"clearance limit {_fmt(lower)} m")
    ax.axhline(0.0, color="black", lw=0.8)
    cl = (data or {}).get("clearance")
    if cl:
        ax.plot([cl["time"]], [cl["min"]], "v", color=LIMIT_COLOR, ms=8, zorder=5,
                label=f"min {_fmt(cl['min'])} m at {_fmt(cl['time'])} s ({cl['link']}, "
                      f"obstacle {cl['obstacle']}; certified)")
    ax.set_xlim(float(t[0]), float(t[-1]))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("clearance [m]")
    ax.grid(True, axis="y", alpha=0.35)
    _legend_outside(ax)
    return ax


def _draw_deviation(ax: "Axes", data: dict[str, Any], traj: dict[str, Any]) -> None:
    """The timed tip's path over the designed curve, and where it strays furthest from it."""
    dev = data.get("path_deviation")
    if not isinstance(dev, dict) or "tip" not in traj or np.shape(traj["tip"])[1] != 2:
        return
    tip = np.asarray(traj["tip"], dtype=float)
    t = np.asarray(traj["time"], dtype=float)
    ax.plot(tip[:, 0], tip[:, 1], color="tab:green", lw=1.0, ls="--", zorder=2.5,
            label=f"tip on the timed trajectory (max deviation {1e3 * dev['max']:.3g} mm, "
                  f"RMS {1e3 * dev['rms']:.3g} mm)")
    k = int(np.argmin(np.abs(t - float(dev["time"]))))
    ax.plot([tip[k, 0]], [tip[k, 1]], "D", color="tab:red", ms=6, zorder=6,
            label=f"largest deviation, t = {float(dev['time']):.3f} s")
    ax.legend(loc="best", fontsize=8, framealpha=0.9)


def draw_obstacles(ax: "Axes", obstacles: Sequence[dict[str, Any]], e1: Sequence[float],
                   e2: Sequence[float]) -> None:
    """Draw obstacles projected onto the plane (e1, e2): their outlines, hatched, named."""
    from matplotlib.patches import Polygon
    from scipy.spatial import ConvexHull

    from ..obstacles import label, surface_points

    basis = np.stack([np.asarray(e1, dtype=float), np.asarray(e2, dtype=float)])
    for i, ob in enumerate(obstacles):
        pts = surface_points(ob) @ basis.T
        try:
            hull = pts[ConvexHull(pts).vertices]
        except Exception:  # noqa: BLE001 - a degenerate projection: draw the points' span
            hull = pts
        ax.add_patch(Polygon(hull, closed=True, fc="0.8", ec="0.3", hatch="//", lw=1.0,
                             alpha=0.8, zorder=1.5, label="obstacles" if i == 0 else None))
        centre = hull.mean(axis=0)
        ax.annotate(label(ob.get("name"), i), centre, ha="center", va="center", fontsize=8,
                    color="0.15")


def _curve_points(curve: "CurvePath | str | None", control_points: np.ndarray,
                  knots: np.ndarray, samples: int) -> np.ndarray:
    """Dense points of the path: the curve sampled, or the polyline through the knots."""
    if isinstance(curve, str):
        if curve.strip().lower() == "knots":
            curve = None
        else:
            from ..curves import make_curve

            curve = make_curve(curve, control_points)
    if curve is None:
        return knots
    s0, s1 = curve.path_interval
    return np.asarray(curve(np.linspace(s0, s1, samples)), dtype=float)[:, :2]


def _knot_label_offsets(knots: np.ndarray, points: float = 14.0) -> list[tuple[float, float]]:
    """Offsets [points] of the knot numbers: to the left of the direction of travel."""
    out = []
    n = len(knots)
    for i in range(n):
        a = knots[max(i - 1, 0)]
        b = knots[min(i + 1, n - 1)]
        d = b - a
        norm = float(np.hypot(*d))
        if norm == 0.0:
            out.append((0.0, points))
            continue
        nx, ny = -d[1] / norm, d[0] / norm
        out.append((nx * points, ny * points))
    return out


def plot_path(ax: "Axes", control_points: Any, knots: Any,
              curve: "CurvePath | str | None" = None, *, samples: int = 400,
              number_knots: bool = True, axis_labels: Sequence[str] = ("x", "y")) -> "Axes":
    """Plot a Cartesian path with its control polygon and numbered knots (Fig. 6.1).

    Args:
        ax: the Axes (set to equal aspect).
        control_points: the curve's control points, (m, 2) [m] (for ``knots`` paths, the knots).
        knots: the Cartesian knots, (n, 2) [m], numbered 1..n.
        curve: a :class:`robopath.curves.Path` to sample densely, a curve kind for
            :func:`robopath.curves.make_curve` (``"bezier"``, ``"parabolic"``; ``"bspline"``
            uses order 4), or None / ``"knots"`` for the polyline through the knots.
        samples: points of the dense curve.
        number_knots: write the knot numbers next to the knots.
        axis_labels: the names of the plane's axes (``("x", "z")`` for an arm in the xz plane).

    Returns:
        ``ax``.
    """
    ctrl = np.zeros((0, 2))
    if control_points is not None and len(control_points):
        ctrl = np.asarray(control_points, dtype=float)[:, :2]
    kn = np.asarray(knots, dtype=float)[:, :2]
    pts = _curve_points(curve, ctrl, kn, samples)
    label = "path (polyline through the knots)" if pts is kn else "path"
    ax.plot(pts[:, 0], pts[:, 1], color="tab:blue", lw=2.0, label=label, zorder=2)
    if len(ctrl):
        ax.plot(ctrl[:, 0], ctrl[:, 1], ls="--", color="0.4", lw=1.0, marker="s", ms=6,
                mfc="white", mec="0.25", label="control polygon", zorder=3)
        for i, (x, y) in enumerate(ctrl):
            ax.annotate(f"P{i}", (x, y), xytext=(7, -4), textcoords="offset points",
                        fontsize=9, color="0.25", ha="left", va="top", style="italic")
    ax.plot(kn[:, 0], kn[:, 1], "o", color="tab:orange", mec="black", mew=0.6, ms=6,
            label="knots", zorder=4)
    if number_knots:
        for i, ((x, y), (dx, dy)) in enumerate(zip(kn, _knot_label_offsets(kn))):
            ax.annotate(str(i + 1), (x, y), xytext=(dx, dy), textcoords="offset points",
                        ha="center", va="center", fontsize=10, fontweight="bold",
                        color="black", zorder=5,
                        bbox=dict(boxstyle="circle,pad=0.2", fc="white", ec="tab:orange",
                                  lw=1.0, alpha=0.9))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"{axis_labels[0]} [m]")
    ax.set_ylabel(f"{axis_labels[1]} [m]")
    ax.grid(True, alpha=0.35)
    ax.legend(loc="best", fontsize=8, framealpha=0.9)
    return ax


def plot_path_3d(ax: Any, knots: Any, tip_path: Any) -> Any:
    """The tip's path of a non-planar arm in 3-D (world frame), with its numbered knots.

    Args:
        ax: a 3-D Axes (``projection="3d"``).
        knots: the tip at the knots, (n, 3) [m].
        tip_path: the tip densely sampled along the trajectory, (k, 3) [m].

    Returns:
        ``ax``.
    """
    kn = np.asarray(knots, dtype=float)
    pp = np.asarray(tip_path, dtype=float)
    ax.plot(pp[:, 0], pp[:, 1], pp[:, 2], color="tab:blue", lw=2.0, label="tip path")
    ax.scatter(kn[:, 0], kn[:, 1], kn[:, 2], color="tab:orange", edgecolor="black", s=30,
               label="knots", depthshade=False)
    for i, (x, y, z) in enumerate(kn):
        ax.text(x, y, z, f" {i + 1}", fontsize=9, fontweight="bold")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    span = np.ptp(np.vstack([pp, kn]), axis=0).max() or 1.0
    centre = 0.5 * (np.vstack([pp, kn]).max(axis=0) + np.vstack([pp, kn]).min(axis=0))
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - 0.6 * span, c + 0.6 * span)
    ax.legend(loc="upper left", fontsize=8)
    return ax


class _Geometry2R:
    """A minimal planar 2R arm (origin, link lengths, offsets), for results without a URDF."""

    def __init__(self, l1: float, l2: float, origin: Sequence[float] = (0.0, 0.0),
                 offset1: float = 0.0, offset2: float = 0.0) -> None:
        self.origin = np.asarray(origin, dtype=float)
        self.l1, self.l2 = float(l1), float(l2)
        self.offset1, self.offset2 = float(offset1), float(offset2)


def _arm_points(robot: Any, theta: np.ndarray) -> np.ndarray:
    """The arm's polyline at each pose, (n, J + 1, 2) [m]: the planned joints, then the tip.

    A :class:`robopath.robot.RobotModel` gives them by forward kinematics (any number of
    joints); a bare 2R geometry (origin, link lengths, offsets) by its closed form.
    """
    if hasattr(robot, "joint_points"):
        return np.asarray(robot.joint_points(theta), dtype=float)
    geom = getattr(robot, "geometry", robot)
    origin = np.asarray(geom.origin, dtype=float)[:2]
    a1 = theta[:, 0] + geom.offset1
    elbow = origin + geom.l1 * np.stack([np.cos(a1), np.sin(a1)], axis=1)
    a2 = a1 + theta[:, 1] + geom.offset2
    tip = elbow + geom.l2 * np.stack([np.cos(a2), np.sin(a2)], axis=1)
    return np.stack([np.repeat(origin[None], len(theta), axis=0), elbow, tip], axis=1)


def plot_arm(ax: "Axes", robot: Any, joint_knots_deg: Any, cartesian_knots: Any = None, *,
             path_points: Any = None, number_knots: bool = True,
             axis_labels: Sequence[str] = ("x", "y"),
             joint_units: Sequence[str] | None = None) -> "Axes":
    """Top view of the arm at every knot, over its path (Figs 6.2 and 6.23).

    Each pose is drawn as the polyline through the planned joints to the tip, coloured from the
    first knot (dark) to the last (yellow) and numbered at the tip.

    Args:
        ax: the Axes (set to equal aspect).
        robot: a :class:`robopath.robot.RobotModel` (the tip from its forward kinematics), or
            any object with the planar geometry's ``origin``, ``l1``, ``l2``, ``offset1``,
            ``offset2`` (such as :class:`robopath.robot.PlanarGeometry`).
        joint_knots_deg: joint values at the knots, (n, J) [deg; m for prismatic joints].
        cartesian_knots: the Cartesian knots, (n, 2) [m], drawn as dots (optional).
        path_points: the path densely sampled, (k, 2) [m], drawn underneath (optional).
        number_knots: write the knot number next to each tip.
        axis_labels: the names of the plane's axes.
        joint_units: "deg" or "m" per joint (default: all degrees).

    Returns:
        ``ax``.
    """
    from matplotlib import colormaps

    vals = np.asarray(joint_knots_deg, dtype=float)
    units = list(joint_units) if joint_units else ["deg"] * vals.shape[1]
    theta = np.where(np.array(units) == "m", vals, np.radians(vals))
    if not hasattr(robot, "joint_points"):
        theta = theta[:, :2]
    chain = _arm_points(robot, theta)
    base, tip = chain[0, 0], chain[:, -1]
    inner = chain[:, 1:-1]
    n = len(theta)
    cmap = colormaps["viridis"]
    colors = [cmap(0.9 * i / max(n - 1, 1)) for i in range(n)]
    if path_points is not None:
        pp = np.asarray(path_points, dtype=float)[:, :2]
        ax.plot(pp[:, 0], pp[:, 1], color="0.6", lw=3.0, alpha=0.6, zorder=1, label="path")
    if cartesian_knots is not None:
        ck = np.asarray(cartesian_knots, dtype=float)[:, :2]
        ax.plot(ck[:, 0], ck[:, 1], "o", color="tab:orange", mec="black", mew=0.5, ms=5,
                zorder=4, label="knots")
    for i in range(n):
        ax.plot(chain[i, :, 0], chain[i, :, 1], "-", color=colors[i], lw=1.8, alpha=0.9,
                zorder=2, label="arm at the knots (dark = first)" if i == 0 else None)
        ax.plot(inner[i, :, 0], inner[i, :, 1], "o", ms=4.5, mfc="white", mec=colors[i],
                mew=1.2, zorder=3, label="joints 2.." if i == 0 else None)
    if number_knots:
        reach = max(float(np.max(np.hypot(*(tip - base).T))), 1e-9)
        for i in range(n):
            d = tip[i] - base
            norm = float(np.hypot(*d))
            u = d / norm if norm > 1e-9 * reach else np.array([0.0, 1.0])
            ax.annotate(str(i + 1), tip[i], xytext=(u[0] * 13, u[1] * 13),
                        textcoords="offset points", ha="center", va="center", fontsize=9,
                        fontweight="bold", color="black", zorder=5,
                        bbox=dict(boxstyle="circle,pad=0.2", fc="white", ec=colors[i], lw=1.4,
                                  alpha=0.9))
    ax.plot([base[0]], [base[1]], marker="^", ms=12, color="black", zorder=6, ls="none",
            label="base (joint 1)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"{axis_labels[0]} [m]")
    ax.set_ylabel(f"{axis_labels[1]} [m]")
    ax.grid(True, alpha=0.35)
    _legend_outside(ax)
    return ax


# ------------------------------------------------------------------------------ plot_result
def _new_figure(figsize: tuple[float, float]) -> "Figure":
    """A Figure on the Agg canvas (no pyplot, no global backend change)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: "Figure", path: Path, dpi: int) -> Path:
    """Render ``fig`` to PNG bytes and write them atomically."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return write_atomic(path, buf.getvalue())


def _arm_model(data: dict[str, Any], traj: dict[str, Any], knots: np.ndarray) -> Any:
    """What to draw the arm with: the robot model, else a 2R arm from the link lengths.

    The 2R fallback (origin 0, zero offsets) is used only if it reproduces the Cartesian knots.
    """
    if traj.get("robot") is not None:
        return traj["robot"]
    lengths = (data.get("robot") or {}).get("link_lengths")
    if not lengths or len(lengths) < 2:
        return None
    geom = _Geometry2R(lengths[0], lengths[1])
    theta = np.radians(np.asarray(traj["joint_knots"], dtype=float))[:, :2]
    tip = _arm_points(geom, theta)[:, -1]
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

    for name in ("position", "velocity", "acceleration", "jerk", "torque"):
        if name not in traj:
            continue
        fig = _new_figure(_PER_JOINT_SIZE if n_joints <= 2 else (10.0, 3.0 * n_joints))
        axes = fig.subplots(n_joints, 1, sharex=True, squeeze=False)[:, 0]
        plot_joint_quantity(axes, traj, name)
        fig.suptitle(f"Optimum joint {QUANTITIES[name][2]} - {heading}", fontsize=12)
        written.append(_save(fig, out / PLOT_FILES[name], dpi))

    if "clearance" in traj:
        fig = _new_figure(_PER_JOINT_SIZE)
        ax = fig.subplots()
        plot_clearance(ax, traj, data)
        _knot_numbers_on_top(ax, np.asarray(traj["knot_times"], dtype=float))
        fig.suptitle(f"Clearance to the obstacles - {heading}", fontsize=12)
        written.append(_save(fig, out / PLOT_FILES["clearance"], dpi))

    if "tip_acceleration" in traj:
        fig = _new_figure(_PER_JOINT_SIZE)
        ax = fig.subplots()
        plot_tip_acceleration(ax, traj)
        _knot_numbers_on_top(ax, np.asarray(traj["knot_times"], dtype=float))
        fig.suptitle(f"Optimum end-effector acceleration - {heading}", fontsize=12)
        written.append(_save(fig, out / PLOT_FILES["tip_acceleration"], dpi))

    kind = (data.get("curve") or "path").strip().lower()
    labels = tuple((data.get("robot") or {}).get("plane_labels") or ("x", "y"))
    obstacles = data.get("obstacles") or []
    axes_world = (data.get("robot") or {}).get("plane_axes")
    knots3 = np.asarray(traj["cartesian_knots"], dtype=float)
    fig = _new_figure(_PER_JOINT_SIZE)
    if knots3.shape[1] == 3:
        # A joint path on a non-planar arm: the tip's path in 3-D.
        ax = fig.add_subplot(projection="3d")
        tip_path = traj["tip"] if "tip" in traj and np.shape(traj["tip"])[1] == 3 else knots3
        plot_path_3d(ax, knots3, tip_path)
        ax.set_title(f"End-effector path (joint knots, world frame) - {heading}", fontsize=12)
        written.append(_save(fig, out / PLOT_FILES["path"], dpi))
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
        _draw_deviation(ax, data, traj)
        if obstacles and axes_world is not None:
            draw_obstacles(ax, obstacles, *axes_world)
            ax.legend(loc="best", fontsize=8, framealpha=0.9)
        ax.set_title(f"End-effector path ({kind}) in the ({labels[0]}, {labels[1]}) plane - "
                     f"{heading}", fontsize=12)
        written.append(_save(fig, out / PLOT_FILES["path"], dpi))

    arm = _arm_model(data, traj, knots) if knots3.shape[1] == 2 else None
    if arm is not None:
        fig = _new_figure(_PER_JOINT_SIZE)
        ax = fig.subplots()
        dense = _curve_points(curve, np.zeros((0, 2)), knots, 400)
        plot_arm(ax, arm, traj["joint_knots"], knots, path_points=dense, axis_labels=labels,
                 joint_units=traj.get("joint_units"))
        if obstacles and axes_world is not None:
            draw_obstacles(ax, obstacles, *axes_world)
            _legend_outside(ax)
        ax.set_title(f"The arm at the knots, ({labels[0]}, {labels[1]}) plane - {heading}",
                     fontsize=12)
        written.append(_save(fig, out / PLOT_FILES["arm"], dpi))

    fig = _new_figure((16.0, 9.0))
    grid = fig.subplots(2, 3)
    panels = ["position", "velocity", "acceleration", "jerk", "torque", "tip_acceleration"]
    for ax, name in zip(grid.ravel(), panels):
        if name not in traj:
            ax.text(0.5, 0.5, f"no {name.replace('_', ' ')}\n(robot model not available)",
                    ha="center", va="center", transform=ax.transAxes, color="0.4")
            ax.set_title(QUANTITIES[name][2] if name in QUANTITIES else "tip acceleration",
                         fontsize=10)
            ax.set_axis_off()
        elif name == "tip_acceleration":
            plot_tip_acceleration(ax, traj, annotate=False)
            ax.set_title("tip acceleration", fontsize=10)
            ax.legend(loc="best", fontsize=7, framealpha=0.9)
        else:
            plot_joint_quantity(ax, traj, name)
    fig.suptitle(f"Overview - {heading}", fontsize=13)
    written.append(_save(fig, out / PLOT_FILES["overview"], dpi))
    return written
