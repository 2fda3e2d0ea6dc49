"""Figures of a sweep: T against one axis, a heatmap of two, a workspace map of control points.

- one numeric axis: ``sweep.png``, T against the axis, feasible cases as dots, infeasible ones
  as red crosses (at the T they reached), failed ones as ticks on the axis;
- two axes: ``sweep.png``, a heatmap of T (grid mode), infeasible or failed cells hatched;
- axes on control-point coordinates (``path.points[i][0]`` / ``[1]``): ``sweep_workspace.png``,
  the swept control point's positions in the plane coloured by T, over the base path.

matplotlib is imported inside the functions.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Protocol, Sequence

import numpy as np

from .canvas import new_figure, save_png

__all__ = ["plot_sweep", "SweepDesign"]

_POINT = re.compile(r"^path\.points\[(\d+)\]\[([01])\]$")
#: The figures' size [inch] and resolution [dots per inch].
_SIZE, _DPI = (9.0, 5.5), 110


class SweepDesign(Protocol):
    """What the figures read of a sweep (:class:`robopath.sweep.Sweep` is one; the sweep
    module is above the output layer, so it is not imported here).

    Attributes:
        title: the sweep's title.
        mode: ``"grid"`` or ``"zip"``.
        axes: the swept axes, each with ``key`` (a dotted config key) and ``values``.
        cases: the cases, each with ``values`` (one per axis) and ``data`` (its config dict).
    """

    title: str
    mode: str
    axes: Sequence[Any]
    cases: Sequence[Any]


def _numeric(values: Sequence[Any]) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _joint_units(rows: Sequence[dict[str, Any] | None], out: Path) -> list[str] | None:
    """The planned joints' units ("deg"/"m") from the first case's result file (None: none)."""
    import json

    for r in rows:
        name = (r or {}).get("result")
        if not isinstance(name, str):
            continue
        try:
            units = json.loads((out / name).read_text(encoding="utf-8")).get("joint_units")
        except (OSError, ValueError, AttributeError):
            continue
        if isinstance(units, list) and all(u in ("deg", "m") for u in units):
            return units
    return None


def plot_sweep(sweep: SweepDesign, rows: Sequence[dict[str, Any] | None], out: Path) -> list[Path]:
    """Write the sweep's figures (module docstring); returns the paths written."""
    out = Path(out)
    written: list[Path] = []
    units = _joint_units(rows, out)
    joints_curve = bool(sweep.cases) and (sweep.cases[0].data.get("path") or {}).get(
        "curve") == "joints"
    system = (sweep.cases[0].data.get("unit_system") if sweep.cases else None) or "deg"

    def label(axis: Any) -> str:      # robot.payload [kg]
        return axis.axis_label(units, joints_curve, system)
    T = np.array([np.nan if r is None or r.get("total_time") is None else r["total_time"]
                  for r in rows], dtype=float)
    ok = np.array([bool(r and r.get("feasible")) for r in rows])
    failed = np.array([bool(r and r.get("error")) for r in rows])
    axes = sweep.axes
    title = f"{sweep.title}: {len(rows)} cases"
    if len(axes) == 1 and _numeric(axes[0].values):
        x = np.array([c.values[0] for c in sweep.cases], dtype=float)
        fig = new_figure(_SIZE)
        ax = fig.subplots()
        order = np.argsort(x)
        ax.plot(x[order][ok[order]], T[order][ok[order]], "-o", color="tab:blue",
                label="feasible")
        bad = ~ok & ~failed & np.isfinite(T)
        if bad.any():
            ax.plot(x[bad], T[bad], "x", color="tab:red", ms=9, mew=2, label="infeasible")
        if failed.any():
            ax.plot(x[failed], np.full(failed.sum(), np.nanmin(T) if np.isfinite(T).any() else 0),
                    "|", color="0.3", ms=14, label="failed (see sweep.csv)")
        ax.set_xlabel(label(axes[0]))
        ax.set_ylabel("T [s]")
        ax.grid(True, alpha=0.35)
        ax.legend()
        ax.set_title(title)
        written.append(save_png(fig, out / "sweep.png", _DPI))
    elif len(axes) == 2 and sweep.mode == "grid":
        a, b = axes
        grid = T.reshape(len(a.values), len(b.values))
        good = ok.reshape(grid.shape)
        fig = new_figure(_SIZE)
        ax = fig.subplots()
        shown = np.where(good, grid, np.nan)
        im = ax.imshow(shown.T, origin="lower", aspect="auto", cmap="viridis")
        for i in range(grid.shape[0]):
            for j in range(grid.shape[1]):
                if not good[i, j]:
                    ax.add_patch(_hatch(i, j))
                text = "" if not np.isfinite(grid[i, j]) else f"{grid[i, j]:.3f}"
                ax.text(i, j, text, ha="center", va="center", fontsize=8,
                        color="white" if good[i, j] else "black")
        ax.set_xticks(range(len(a.values)), [_fmt(v) for v in a.values], rotation=30)
        ax.set_yticks(range(len(b.values)), [_fmt(v) for v in b.values])
        ax.set_xlabel(label(a))
        ax.set_ylabel(label(b))
        fig.colorbar(im, ax=ax, label="T [s] (feasible cases; hatched: infeasible or failed)")
        ax.set_title(title)
        written.append(save_png(fig, out / "sweep.png", _DPI))
    points = {}
    for axis in axes:
        m = _POINT.match(axis.key)
        if m:
            points.setdefault(int(m.group(1)), {})[int(m.group(2))] = axis
    if points:
        written.append(_workspace(sweep, T, ok, points, out / "sweep_workspace.png", title))
    return written


def _hatch(i: int, j: int):
    from matplotlib.patches import Rectangle

    return Rectangle((i - 0.5, j - 0.5), 1, 1, fill=False, hatch="xx", ec="tab:red", lw=0)


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    text = str(v)
    return text if len(text) <= 18 else "..." + text[-15:]


def _workspace(sweep: SweepDesign, T: np.ndarray, ok: np.ndarray, points: dict, path: Path,
               title: str) -> Path:
    """Each swept control point's positions, coloured by T, over the base path's points."""
    base_pts = np.asarray(sweep.cases[0].data["path"]["points"], dtype=float)
    fig = new_figure(_SIZE)
    ax = fig.subplots()
    ax.plot(base_pts[:, 0], base_pts[:, 1], "s--", color="0.5", mfc="white",
            label="control points (first case)")
    sc = None
    for idx, coords in points.items():
        xy = np.array([[c.data["path"]["points"][idx][0], c.data["path"]["points"][idx][1]]
                       for c in sweep.cases], dtype=float)
        sc = ax.scatter(xy[ok, 0], xy[ok, 1], c=T[ok], cmap="viridis", s=50, zorder=3,
                        label=f"P{idx}, feasible")
        if (~ok).any():
            ax.scatter(xy[~ok, 0], xy[~ok, 1], marker="x", color="tab:red", s=50, zorder=3,
                       label=f"P{idx}, infeasible or failed")
    if sc is not None and ok.any():
        fig.colorbar(sc, ax=ax, label="T [s]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("e1 [m]")
    ax.set_ylabel("e2 [m]")
    ax.grid(True, alpha=0.35)
    ax.legend(fontsize=8)
    ax.set_title(title + " - workspace map")
    return save_png(fig, path, _DPI)
