"""Panels of a trajectory against time: each limited quantity with its limits, the knot times
and its extreme values (the thesis's Figs 6.3-6.5, 6.12-6.22).

Each constraint family declares its panel (:class:`robopath.constraints.family.Panel`: its
file, title, axis label, whether it is drawn as steps or with the knots marked) and its units;
this module draws them. The per-joint quantities (position, velocity, acceleration, jerk,
torque, power, ...) are drawn by :func:`plot_joint_quantity`, one subplot per joint or every
joint on one Axes; a tip quantity (the end-effector acceleration, the tip speed) by
:func:`plot_tip_quantity`, and the clearance to the obstacles by :func:`plot_clearance`.

Limits are red dashed horizontal lines ("lower limit", "upper limit"), the knot times light
vertical lines (numbered along the top axis). A limit far outside the curve's range (more than
60 % of the data span beyond it) is still drawn but left off the visible range so the curve
stays readable; its legend entry then says "(off scale)".

It draws on the caller's Axes; matplotlib is imported inside the functions that need its
classes (importing this module does not import it).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ..constraints import families, family
from .canvas import (JOINT_COLORS, KNOT_COLOR, LIMIT_COLOR, knot_label_indices, legend_outside,
                     mark_above)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

__all__ = ["QUANTITIES", "joint_quantities", "pretty_unit", "plot_joint_quantity",
           "plot_tip_quantity", "plot_tip_acceleration", "plot_clearance", "knot_numbers_on_top",
           "KNOT_AXIS_HEIGHT"]


def pretty_unit(unit: str) -> str:
    """A unit for figures: ``deg/s^2`` -> ``deg/s²``."""
    return unit.replace("^2", "²").replace("^3", "³").replace("^4", "⁴")


def joint_quantities() -> dict[str, tuple[str, str, str]]:
    """The per-joint families with a panel: name -> (axis label with the revolute unit, that
    unit, the plural title word), in table order."""
    out = {}
    for fam in families():
        if fam.per_joint and fam.plot is not None:
            unit = pretty_unit(fam.unit("deg"))
            out[fam.name] = (f"{fam.plot.axis} [{unit}]", unit, fam.plot.title)
    return out


#: The per-joint quantities with a panel when this module loaded (:func:`joint_quantities`).
QUANTITIES: dict[str, tuple[str, str, str]] = joint_quantities()

# A limit farther than this fraction of the data span beyond the data is left off the view.
_NEAR_LIMIT = 0.6
# Padding of the view around the data, as a fraction of the data span.
_PAD = 0.18
# The knot numbers' font size, tick length, tick-to-number and number-to-"knot" gaps
# [points], and their colour.
_KNOT_FONT, _KNOT_TICK, _KNOT_TICK_PAD, _KNOT_LABEL_PAD = 8.0, 3.0, 2.0, 1.0
_KNOT_INK = "0.35"
#: The height the knot numbers along the top of an axes take (:func:`knot_numbers_on_top`):
#: the ticks, the numbers, the word "knot" and their gaps [points].
KNOT_AXIS_HEIGHT = _KNOT_TICK + _KNOT_TICK_PAD + 2 * 1.2 * _KNOT_FONT + _KNOT_LABEL_PAD
# The gap between an axes' top (or its knot numbers) and its title [points].
_TITLE_PAD = 6.0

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


def _knot_lines(ax: "Axes", knot_times: np.ndarray, label: bool) -> None:
    """Light vertical lines at the knot times, spanning the axes' height: one
    :class:`~matplotlib.collections.LineCollection` holding one path (the lines separated by
    NaN), whatever the number of knots, snapped to the pixels as single lines are (matplotlib
    leaves a path of over 1024 vertices unsnapped, and unsnapped it draws a third slower)."""
    from matplotlib.collections import LineCollection

    t = np.asarray(knot_times, dtype=float)
    x = np.repeat(t, 3)
    y = np.tile([0.0, 1.0, np.nan], len(t))  # x: data, y: axes fraction (bottom to top)
    ax.add_collection(LineCollection([np.column_stack([x, y])],
                                     transform=ax.get_xaxis_transform(), colors=KNOT_COLOR,
                                     linewidths=0.9, alpha=0.6, zorder=0, snap=True,
                                     label="knot times" if label else "_knot times"),
                      autolim=False)


def knot_numbers_on_top(ax: "Axes", knot_times: np.ndarray) -> None:
    """Number the knots (1, 2, ...) along the top of ``ax``, over short ticks, under the word
    "knot"; on a long path only some of them (at most
    :data:`~robopath.output.canvas.MAX_KNOT_LABELS`, evenly spaced, the first and the last
    always: :func:`~robopath.output.canvas.knot_label_indices`).

    The numbers are texts at the knot times (x in data, y at the axes' top), the ticks one
    marker line: a few artists, not a secondary axis. They take :data:`KNOT_AXIS_HEIGHT`
    above the axes: a title above them needs that much more padding.
    """
    times = np.asarray(knot_times, dtype=float)
    shown = knot_label_indices(len(times))
    where = ax.get_xaxis_transform()  # x: data, y: axes fraction
    ax.plot(times[shown], np.ones(len(shown)), transform=where, ls="none", marker=2,
            ms=_KNOT_TICK, mew=0.8, color=_KNOT_INK, clip_on=False, label="_knot ticks")
    for i in shown:
        ax.annotate(str(i + 1), (float(times[i]), 1.0), xycoords=where,
                    xytext=(0.0, _KNOT_TICK + _KNOT_TICK_PAD), textcoords="offset points",
                    ha="center", va="bottom", fontsize=_KNOT_FONT, color=_KNOT_INK)
    mark_above(ax.annotate(
        "knot", (0.5, 1.0), xycoords="axes fraction",
        xytext=(0.0, _KNOT_TICK + _KNOT_TICK_PAD + 1.2 * _KNOT_FONT + _KNOT_LABEL_PAD),
        textcoords="offset points", ha="center", va="bottom", fontsize=_KNOT_FONT,
        color=_KNOT_INK))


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


def _system(traj: dict[str, Any]) -> str:
    """The :mod:`robopath.units` system of a trajectory's columns (``"user"`` or ``"si"``)."""
    return "si" if traj.get("unit_system") == "si" else "user"


def _quantity_label(name: str, units: Sequence[str], system: str = "user") -> tuple[str, str]:
    """Axis label and unit of a joint quantity for joints of the given units."""
    fam = family(name)
    panel = fam.plot
    kinds = set(units)
    if kinds == {"m"}:
        unit, axis = pretty_unit(fam.unit("m", system)), panel.linear_axis or panel.axis
    elif kinds == {"deg", "m"}:
        unit = f"{pretty_unit(fam.unit('deg', system))} | {pretty_unit(fam.unit('m', system))}"
        axis = panel.mixed_axis or panel.axis
    else:
        unit, axis = pretty_unit(fam.unit("deg", system)), panel.axis
    return f"{axis} [{unit}]", unit


def _span_steps(traj: dict[str, Any], spline: Any, name: str, j: int) -> np.ndarray:
    """Joint j's value per span of a quantity drawn as steps (the jerk), the columns' units."""
    fam = family(name)
    mids = 0.5 * (spline.times[:-1] + spline.times[1:])
    return fam.to_user(fam.sample(spline, mids, None, None)[:, j], _joint_unit(traj, j),
                       _system(traj))


def _joint_series(traj: dict[str, Any], name: str, j: int) -> tuple[np.ndarray, np.ndarray]:
    """Sampled (t, y) of one joint's quantity."""
    return np.asarray(traj["time"], dtype=float), np.asarray(traj[name], dtype=float)[:, j]


def _draw_joint_curve(ax: "Axes", traj: dict[str, Any], name: str, j: int, color: str,
                      label: str) -> None:
    """Draw one joint's curve; a stepped quantity (the jerk) as exact steps when the spline is
    available."""
    spline = traj.get("spline")
    if family(name).plot.steps and spline is not None:
        edges = np.asarray(traj["knot_times"], dtype=float)
        ax.stairs(_span_steps(traj, spline, name, j), edges, baseline=None,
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
        name: a per-joint family with a panel (``position``, ``velocity``, ...; a tip
            family, such as ``tip_acceleration``, is passed to :func:`plot_tip_quantity`).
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
    quantities = joint_quantities()
    fam = family(name) if name in {f.name for f in families()} else None
    if fam is not None and not fam.per_joint and fam.plot is not None:
        ax = axes if _is_axes(axes) else list(np.ravel(np.asarray(axes, dtype=object)))[0]
        return [plot_tip_quantity(ax, traj, name, limits=limits, knots=knots,
                                  annotate=annotate)]
    if name not in quantities:
        raise ValueError(f"unknown quantity {name!r}; expected one of {', '.join(quantities)}")
    if name not in traj:
        raise KeyError(f"the trajectory has no {name!r} column"
                       + (f" ({fam.label} needs the robot model)" if fam.sampled else ""))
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
        ylabel, unit = _quantity_label(name, [_joint_unit(traj, j)], _system(traj))
        _draw_joint_curve(ax, traj, name, j, color, _joint_name(traj, j))
        if knots and knot_times.size:
            _knot_lines(ax, knot_times, label=True)
            if fam.plot.knots and "joint_knots" in traj:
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
            if fam.plot.steps and spline is not None and knot_times.size >= 2:
                steps = _span_steps(traj, spline, name, j)
                mids = 0.5 * (knot_times[:-1] + knot_times[1:])
                _annotate_extremes(ax, mids, steps, unit, color, edges=knot_times)
            else:
                _annotate_extremes(ax, t, y, unit, color)
        ax.set_xlim(float(t[0]), float(t[-1]))
        ax.set_ylabel(ylabel)
        numbered = j == 0 and knots and knot_times.size
        ax.set_title(_joint_name(traj, j), fontsize=10, loc="left", y=1.0,
                     pad=_TITLE_PAD + (KNOT_AXIS_HEIGHT if numbered else 0.0))
        ax.grid(True, axis="y", alpha=0.35)
        legend_outside(ax)
    if knots and knot_times.size:
        knot_numbers_on_top(ax_list[0], knot_times)
    ax_list[n_joints - 1].set_xlabel("time [s]")
    return ax_list[:n_joints]


def _plot_joints_combined(ax: "Axes", traj: dict[str, Any], name: str, limits: bool,
                          knots: bool) -> "Axes":
    """Every joint of one quantity on a single Axes (the overview's panels)."""
    values = np.asarray(traj[name], dtype=float)
    ylabel, unit = _quantity_label(name, [_joint_unit(traj, j) for j in range(values.shape[1])],
                                   _system(traj))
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
    ax.set_title(family(name).plot.title, fontsize=10, y=1.0, pad=_TITLE_PAD)
    ax.grid(True, axis="y", alpha=0.35)
    ax.legend(loc="best", fontsize=7, framealpha=0.9)
    return ax


def plot_tip_quantity(ax: "Axes", traj: dict[str, Any], name: str, *, limits: bool = True,
                      knots: bool = True, annotate: bool = True) -> "Axes":
    """Plot a tip quantity against time (the end-effector acceleration magnitude: Fig. 6.22).

    Args:
        ax: the Axes.
        traj: a trajectory with the column ``name`` (a sampled family: needs the robot model).
        name: a tip family with a panel (``tip_acceleration``, ``tip_speed``).
        limits: draw its limits (red dashed).
        knots: mark the knot times.
        annotate: label the maximum (and the minimum of a two-sided quantity).

    Returns:
        ``ax``.

    Raises:
        KeyError: ``traj`` has no column ``name``.
    """
    fam = family(name)
    if name not in traj:
        raise KeyError(f"the trajectory has no {name!r} column (it needs the robot model)")
    t = np.asarray(traj["time"], dtype=float)
    y = np.asarray(traj[name], dtype=float)
    knot_times = np.asarray(traj.get("knot_times", []), dtype=float)
    unit = pretty_unit(fam.unit())
    color = "tab:blue"
    ax.plot(t, y, color=color, lw=1.8, label=f"|{fam.label}|" if not fam.two_sided else
            fam.label)
    if knots and knot_times.size:
        _knot_lines(ax, knot_times, label=True)
    bounds = []
    if limits:
        for key, text in (("lower", "lower limit"), ("upper", "upper limit")):
            value = _limit(traj.get("limits") or {}, name, key, None)
            if value is not None:
                bounds.append((value, text))
    low = float(y.min()) if fam.two_sided else 0.0
    (bottom, top), shown = _view(low, float(y.max()), [b[0] for b in bounds])
    for i, (value, text) in enumerate(bounds):
        off = "" if i in shown else " (off scale)"
        ax.axhline(value, color=LIMIT_COLOR, ls="--", lw=1.3,
                   label=f"{text} {_fmt(value)} {unit}{off}")
    ax.set_ylim(0.0 if not fam.two_sided and float(y.min()) >= 0.0 else bottom, top)
    ax.set_xlim(float(t[0]), float(t[-1]))
    if annotate:
        _annotate_extremes(ax, t, y, unit, color,
                           kinds=("min", "max") if fam.two_sided else ("max",))
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{fam.plot.axis} [{unit}]")
    ax.grid(True, axis="y", alpha=0.35)
    legend_outside(ax)
    return ax


def plot_tip_acceleration(ax: "Axes", traj: dict[str, Any], *, limits: bool = True,
                          knots: bool = True, annotate: bool = True) -> "Axes":
    """Plot the end-effector acceleration magnitude against time (Fig. 6.22):
    :func:`plot_tip_quantity` of ``tip_acceleration``."""
    return plot_tip_quantity(ax, traj, "tip_acceleration", limits=limits, knots=knots,
                             annotate=annotate)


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
    legend_outside(ax)
    return ax
