"""The files of ``robopath compare``: the overlay figure ``compare.png`` and ``compare.json``.

``compare.png`` has one row per planned joint and two columns, the joint velocity and the joint
acceleration against time: robopath's trajectory (solid), TOPP-RA's (its trajectory sampled at
1 kHz, solid in another colour) and the limits (dashed). Each trajectory runs over its own
duration, so the shorter T of TOPP-RA shows as its curves ending first.

matplotlib is imported lazily, inside the functions, and renders on an Agg canvas (no pyplot).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..units import to_user, unit
from .atomic import write_atomic
from .canvas import new_figure, save_png


__all__ = ["COMPARE_FILES", "plot_comparison", "write_comparison"]

#: The files ``robopath compare --out DIR`` writes into DIR.
COMPARE_FILES = ("compare.json", "compare.png")

_OURS, _TOPPRA, _LIMIT = "#1f77b4", "#d62728", "#555555"
#: Most points of a drawn TOPP-RA curve (every n-th 1 kHz sample beyond it).
_MAX_POINTS = 20000
#: Samples per interval of our spline in the figure.
_PER_SPAN = 50


def plot_comparison(comparison: Any, path: str | Path, dpi: int = 100) -> Path:
    """Draw both trajectories' joint velocities and accelerations and write the PNG.

    Args:
        comparison: the result of :func:`robopath.compare.compare`.
        path: the PNG file (written atomically).
        dpi: resolution [dots per inch].

    Returns:
        The path written.
    """
    c = comparison
    units = c.joint_units
    system = c.ours.system            # the config's unit system (deg or SI)
    n = len(c.joint_names)
    sp = c.ours.spline
    t_ours = sp.sample_times(_PER_SPAN)
    _, v_ours, a_ours = sp.state(t_ours)
    stride = max(1, int(np.ceil(len(c.t) / _MAX_POINTS)))
    t_tp = c.t[::stride]
    series = {"velocity": (v_ours, c.v[::stride]), "acceleration": (a_ours, c.a[::stride])}

    fig = new_figure((11.0, 2.6 * n + 0.8))
    axes = np.atleast_2d(fig.subplots(n, 2, sharex=True, squeeze=False))
    for col, name in enumerate(("velocity", "acceleration")):
        ours, theirs = series[name]
        lo, up = c.limits[name]
        for j in range(n):
            ax = axes[j, col]
            u = units[j]
            ax.plot(t_ours, to_user(ours[:, j], name, u, system), color=_OURS, lw=1.4,
                    label=f"robopath ({c.method}), T = {c.ours_total_time:.4g} s")
            ax.plot(t_tp, to_user(theirs[:, j], name, u, system), color=_TOPPRA, lw=1.0,
                    label=f"TOPP-RA, T = {c.toppra_total_time:.4g} s")
            first = True
            for bound in (lo[j], up[j]):
                if np.isfinite(bound):
                    ax.axhline(float(to_user(bound, name, u, system)), color=_LIMIT, ls="--",
                               lw=1.0,
                               label="limit" if first else None)
                    first = False
            ax.set_ylabel(f"{c.joint_names[j]} {name} [{unit(name, u, system)}]")
            ax.grid(alpha=0.3)
            if j == 0:
                ax.set_title("joint velocities" if name == "velocity" else
                             "joint accelerations")
                if col == 0:
                    ax.legend(fontsize=8, loc="best")
            if j == n - 1:
                ax.set_xlabel("time [s]")
    fig.suptitle(f"{c.title}: robopath T = {c.ours_total_time:.4f} s, TOPP-RA T = "
                 f"{c.toppra_total_time:.4f} s (ratio {c.ratio:.4f}); TOPP-RA has no jerk or "
                 "tip-acceleration limit", fontsize=10)
    return save_png(fig, path, dpi)


def write_comparison(comparison: Any, folder: str | Path,
                     plots: bool = True) -> list[Path]:
    """Write ``compare.png`` (unless ``plots`` is false), then ``compare.json``, into
    ``folder``, each atomically (the JSON last: a failure leaves no JSON without its figure).

    Args:
        comparison: the comparison.
        folder: the output folder (created if missing).
        plots: draw ``compare.png`` too.

    Returns:
        The paths written.
    """
    folder = Path(folder)
    written = [plot_comparison(comparison, folder / "compare.png")] if plots else []
    written.append(write_atomic(folder / "compare.json", comparison.to_json()))
    return written
