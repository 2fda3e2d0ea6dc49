"""The surface every figure shares: a matplotlib Figure on the Agg canvas (no pyplot, no
global backend change), its PNG file (written atomically), the colours and the legend's place.

matplotlib is imported inside the functions: importing this module does not import it.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING

from .atomic import write_atomic

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["new_figure", "save_png", "legend_outside", "JOINT_COLORS", "LIMIT_COLOR",
           "KNOT_COLOR"]

#: Joint line colours (red is kept for the limits).
JOINT_COLORS = ("tab:blue", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive",
                "tab:cyan", "tab:gray")
#: The limits' colour.
LIMIT_COLOR = "tab:red"
#: The knot times' colour (light grey).
KNOT_COLOR = "0.55"


def new_figure(figsize: tuple[float, float]) -> "Figure":
    """A Figure on the Agg canvas (no pyplot, no global backend change).

    Args:
        figsize: (width, height) [inch].
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: "Figure", path: str | Path, dpi: int) -> Path:
    """Render ``fig`` to PNG bytes and write them atomically.

    Args:
        fig: the figure.
        path: the PNG file.
        dpi: resolution [dots per inch].

    Returns:
        The path written.
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return write_atomic(path, buf.getvalue())


def legend_outside(ax: "Axes") -> None:
    """The legend to the right of the axes (never over the curves or the limit lines)."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8,
              framealpha=0.9)
