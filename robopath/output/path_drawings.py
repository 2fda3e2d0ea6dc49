"""Drawings in the arm's plane: the path with its control polygon and numbered knots, the
timed tip's deviation from it, the obstacles, the path of a non-planar arm in 3-D, and the arm
at every knot (the thesis's Figs 6.1, 6.2 and 6.23).

matplotlib is imported lazily, inside the functions: importing this module does not import it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from .canvas import knot_label_indices, legend_outside

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from ..curves import Path as CurvePath

__all__ = ["plot_path", "plot_path_3d", "plot_arm", "draw_obstacles", "draw_deviation",
           "curve_points", "arm_points", "Geometry2R"]


def draw_deviation(ax: "Axes", data: dict[str, Any], traj: dict[str, Any]) -> None:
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


def curve_points(curve: "CurvePath | str | None", control_points: np.ndarray,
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
        number_knots: write the knot numbers next to the knots (on a long path only some:
            :func:`~robopath.output.canvas.knot_label_indices`).
        axis_labels: the names of the plane's axes (``("x", "z")`` for an arm in the xz plane).

    Returns:
        ``ax``.
    """
    ctrl = np.zeros((0, 2))
    if control_points is not None and len(control_points):
        ctrl = np.asarray(control_points, dtype=float)[:, :2]
    kn = np.asarray(knots, dtype=float)[:, :2]
    pts = curve_points(curve, ctrl, kn, samples)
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
        offsets = _knot_label_offsets(kn)
        for i in knot_label_indices(len(kn)):
            (x, y), (dx, dy) = kn[i], offsets[i]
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
    """The tip's path of a non-planar arm in 3-D (world frame), with its numbered knots (on a
    long path only some: :func:`~robopath.output.canvas.knot_label_indices`).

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
    for i in knot_label_indices(len(kn)):
        x, y, z = kn[i]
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


class Geometry2R:
    """A minimal planar 2R arm (origin, link lengths, offsets), for results without a URDF."""

    def __init__(self, l1: float, l2: float, origin: Sequence[float] = (0.0, 0.0),
                 offset1: float = 0.0, offset2: float = 0.0) -> None:
        self.origin = np.asarray(origin, dtype=float)
        self.l1, self.l2 = float(l1), float(l2)
        self.offset1, self.offset2 = float(offset1), float(offset2)


def arm_points(robot: Any, theta: np.ndarray) -> np.ndarray:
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
    first knot (dark) to the last (yellow) and numbered at the tip (on a long path only some
    tips: :func:`~robopath.output.canvas.knot_label_indices`). The poses are one
    :class:`~matplotlib.collections.LineCollection` (its segments are the poses, in knot
    order), the inner joints one scatter.

    Args:
        ax: the Axes (set to equal aspect).
        robot: a :class:`robopath.robot.RobotModel` (the tip from its forward kinematics), or
            any object with the planar geometry's ``origin``, ``l1``, ``l2``, ``offset1``,
            ``offset2`` (such as :class:`robopath.robot.PlanarGeometry`).
        joint_knots_deg: joint values at the knots, (n, J) [deg; m for prismatic joints].
        cartesian_knots: the Cartesian knots, (n, 2) [m], drawn as dots (optional).
        path_points: the path densely sampled, (k, 2) [m], drawn underneath (optional).
        number_knots: write the knot numbers next to the tips.
        axis_labels: the names of the plane's axes.
        joint_units: "deg" or "m" per joint (default: all degrees).

    Returns:
        ``ax``.
    """
    from matplotlib import colormaps
    from matplotlib.collections import LineCollection

    vals = np.asarray(joint_knots_deg, dtype=float)
    units = list(joint_units) if joint_units else ["deg"] * vals.shape[1]
    theta = np.where(np.array(units) == "m", vals, np.radians(vals))
    if not hasattr(robot, "joint_points"):
        theta = theta[:, :2]
    chain = arm_points(robot, theta)
    base, tip = chain[0, 0], chain[:, -1]
    inner = chain[:, 1:-1]
    n = len(theta)
    cmap = colormaps["viridis"]
    colors = cmap(0.9 * np.arange(n) / max(n - 1, 1))
    if path_points is not None:
        pp = np.asarray(path_points, dtype=float)[:, :2]
        ax.plot(pp[:, 0], pp[:, 1], color="0.6", lw=3.0, alpha=0.6, zorder=1, label="path")
    if cartesian_knots is not None:
        ck = np.asarray(cartesian_knots, dtype=float)[:, :2]
        ax.plot(ck[:, 0], ck[:, 1], "o", color="tab:orange", mec="black", mew=0.5, ms=5,
                zorder=4, label="knots")
    # Every pose in one collection, every inner joint in one scatter: two artists whatever n.
    ax.add_collection(LineCollection(chain, colors=colors, linewidths=1.8, alpha=0.9, zorder=2,
                                     label="arm at the knots (dark = first)"),
                      autolim=True)
    ax.autoscale_view()
    if inner.shape[1]:
        ax.scatter(inner[:, :, 0].ravel(), inner[:, :, 1].ravel(), s=4.5 ** 2, marker="o",
                   facecolors="white", edgecolors=np.repeat(colors, inner.shape[1], axis=0),
                   linewidths=1.2, zorder=3, label="joints 2..")
    if number_knots:
        reach = max(float(np.max(np.hypot(*(tip - base).T))), 1e-9)
        for i in knot_label_indices(n):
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
    legend_outside(ax)
    return ax
