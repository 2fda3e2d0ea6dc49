"""The surface every figure shares: a matplotlib Figure on the Agg canvas (no pyplot, no
global backend change), its layout (computed once), its PNG file (written atomically), the
colours, the legend's place and which knots are numbered.

A figure is drawn once per file: :func:`save_png` runs a layout engine's layout once and then
switches the engine off (matplotlib's own ``savefig`` with a layout engine draws twice), and
:func:`fit_layout` places a grid of subplots from their decorations' measured sizes without
any layout engine at all (the figures of a result use it: constrained layout's tick and text
extents took most of their time).

matplotlib is imported inside the functions: importing this module does not import it.
"""

from __future__ import annotations

import contextvars
import gc
import io
import os
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Iterator, Sequence

import numpy as np

from .atomic import write_atomic

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.text import Text

__all__ = ["new_figure", "drawing_into", "save_png", "drawing_style", "fit_layout",
           "legend_outside", "mark_above", "knot_label_indices", "draw_files",
           "figure_processes", "can_fork", "PROCESSES", "JOINT_COLORS", "LIMIT_COLOR",
           "KNOT_COLOR", "MAX_KNOT_LABELS"]

#: Joint line colours (red is kept for the limits).
JOINT_COLORS = ("tab:blue", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive",
                "tab:cyan", "tab:gray")
#: The limits' colour.
LIMIT_COLOR = "tab:red"
#: The knot times' colour (light grey).
KNOT_COLOR = "0.55"
#: The most knot numbers written on one axis or path (:func:`knot_label_indices`).
MAX_KNOT_LABELS = 30

# The group id marking a legend placed beside its axes (fit_layout keeps room for it).
_OUTSIDE = "robopath-legend-outside"
# The group id marking a text drawn above its axes (fit_layout keeps room for it).
_ABOVE = "robopath-text-above"
# The zlib level of the PNG files: level 6 (PIL's default) took 1.4 times as long for files
# 5-10 % smaller.
_PNG_COMPRESSION = 3
# The rc settings of drawing_style.
_STYLE = {"text.hinting": "no_hinting", "text.hinting_factor": 1}


#: A Figure the next :func:`new_figure` clears and returns instead of a new one
#: (:func:`drawing_into`).
_TARGET: contextvars.ContextVar["Figure | None"] = contextvars.ContextVar("robopath_target",
                                                                         default=None)


@contextmanager
def drawing_into(fig: "Figure") -> Iterator[None]:
    """Make the next :func:`new_figure` call clear and return ``fig`` (its canvas, size and
    resolution kept: a notebook's live ipympl figure redrawn in place) instead of a new
    Figure."""
    token = _TARGET.set(fig)
    try:
        yield
    finally:
        _TARGET.reset(token)


def new_figure(figsize: tuple[float, float], dpi: float = 100.0,
               layout: str | None = "constrained") -> "Figure":
    """A Figure on the Agg canvas (no pyplot, no global backend change).

    Args:
        figsize: (width, height) [inch].
        dpi: resolution [dots per inch]; give the PNG file's, so that the layout is measured
            at the resolution the file is drawn at.
        layout: a matplotlib layout engine (``"constrained"``; run once by :func:`save_png`),
            or None for a figure placed by :func:`fit_layout` or ``subplots_adjust``.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    target = _TARGET.get()
    if target is not None:            # drawing_into: that figure, emptied, once
        _TARGET.set(None)
        target.clear()
        target.set_layout_engine(layout or "none")
        if not hasattr(target.canvas, "get_renderer"):   # a bare Figure(): the Agg canvas
            FigureCanvasAgg(target)
        return target

    fig = Figure(figsize=figsize, dpi=dpi, layout=layout or "none")
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: "Figure", path: str | Path, dpi: int) -> Path:
    """Render ``fig`` to PNG bytes (one draw) and write them atomically.

    A figure with a layout engine has its layout computed once, at ``dpi``, and the engine is
    then switched off, so the file is drawn once (``savefig`` would draw it twice). An opaque
    figure is written as an RGB PNG (no alpha channel: smaller and quicker to compress).

    Args:
        fig: the figure.
        path: the PNG file.
        dpi: resolution [dots per inch].

    Returns:
        The path written.
    """
    import matplotlib
    from PIL import Image

    if fig.dpi != dpi:
        fig.set_dpi(dpi)
    engine = fig.get_layout_engine()
    if engine is not None:
        engine.execute(fig)
        # No engine at all: drawing with any, even the "none" placeholder, draws twice.
        with matplotlib.rc_context({"figure.autolayout": False,
                                    "figure.constrained_layout.use": False}):
            fig.set_layout_engine(None)
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())
    image = Image.fromarray(rgba[..., :3] if np.all(rgba[..., 3] == 255) else rgba)
    buf = io.BytesIO()
    image.save(buf, format="png", compress_level=_PNG_COMPRESSION, dpi=(dpi, dpi))
    return write_atomic(path, buf.getvalue())


@contextmanager
def drawing_style() -> Iterator[None]:
    """The settings a result's figures are measured and drawn with: text without hinting
    (FreeType's auto-hinter, matplotlib's default, took half of the text's drawing time;
    the glyphs differ by a fraction of a pixel)."""
    import matplotlib

    with matplotlib.rc_context(_STYLE):
        yield


def legend_outside(ax: "Axes") -> None:
    """The legend to the right of the axes (never over the curves or the limit lines);
    :func:`fit_layout` keeps room for it."""
    legend = ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                       fontsize=8, framealpha=0.9)
    legend.set_gid(_OUTSIDE)


def knot_label_indices(n: int, most: int = MAX_KNOT_LABELS) -> np.ndarray:
    """Which of ``n`` knots to number: all of them up to ``most``; beyond, evenly spaced ones.

    A long path is numbered at knot 1, at the multiples of a round step (1, 2 or 5 times a
    power of ten, the smallest that keeps at most ``most`` numbers) and at knot ``n``; a
    multiple closer than three quarters of a step to the first or the last knot is left out
    (their numbers would overlap).

    Args:
        n: the number of knots.
        most: the most numbers (at least 2).

    Returns:
        The 0-based indices of the knots to number, increasing, first and last included.
    """
    n = int(n)
    if n <= max(int(most), 2):
        return np.arange(max(n, 0))
    scale = 1
    while True:
        for base in (1, 2, 5):
            step = base * scale
            numbers = np.arange(step, n, step)
            numbers = numbers[(numbers - 1 >= 0.75 * step) & (n - numbers >= 0.75 * step)]
            if len(numbers) + 2 <= most:
                return np.concatenate([[0], numbers - 1, [n - 1]]).astype(int)
        scale *= 10


def _titles(ax: "Axes") -> list["Text"]:
    """The axes' titles (left, centre, right) with a text, and its texts marked as reaching
    above it (:func:`mark_above`)."""
    from matplotlib.text import Text

    own = {id(t) for t in ax.texts}
    return [c for c in ax.get_children()
            if isinstance(c, Text) and c.get_visible() and c.get_text()
            and (id(c) not in own or c.get_gid() == _ABOVE)]


def mark_above(text: "Text") -> "Text":
    """Mark a text drawn above its axes (the word over the knot numbers), so that
    :func:`fit_layout` keeps room for it; returns ``text``."""
    text.set_gid(_ABOVE)
    return text


def _label_size(text: "Text", renderer: Any) -> tuple[float, float]:
    """The (width, height) of an axis label or a title, (0, 0) without text [px]."""
    if not text.get_visible() or not text.get_text():
        return 0.0, 0.0
    bb = text.get_window_extent(renderer)
    return bb.width, bb.height


def _text_size(axis: Any, text: str, like: "Text", renderer: Any) -> tuple[float, float]:
    """The (width, height) of ``text`` in the font of ``like`` [px], through matplotlib's
    text-layout cache (drawing the tick labels then measures them again for free)."""
    from matplotlib.text import Text

    probe = Text(0.0, 0.0, text, fontproperties=like.get_fontproperties(),
                 rotation=like.get_rotation())
    probe.set_figure(axis.get_figure(root=False))
    bb = probe.get_window_extent(renderer)
    return bb.width, bb.height


def _tick_side(axis: Any, renderer: Any, across: bool) -> tuple[float, float]:
    """How far an axis's ticks and tick labels reach out of the axes, and how much further
    its label does [px].

    Measured from the formatted tick labels and the font of the axis's first tick, without
    updating the ticks (drawing does that). ``across``: the labels' widths count (a y axis),
    else their height (an x axis).
    """
    tick = axis.get_major_ticks(1)[0]
    shown = next((t for t in (tick.label1, tick.label2) if t.get_visible()), None)
    scale = axis.get_figure(root=True).dpi / 72.0
    reach = tick.get_tick_padding() * scale
    if shown is not None:
        lo, hi = sorted(axis.get_view_interval())
        locs = [v for v in axis.get_majorticklocs() if lo <= v <= hi]
        texts = axis.get_major_formatter().format_ticks(locs) or ["0"]
        if across:  # the widest: a longest one (digits are as wide as each other), signed
            widest = max(texts, key=lambda t: (len(t), sum(c in "-−+" for c in t)))
            extent = _text_size(axis, widest, shown, renderer)[0]
        else:
            extent = _text_size(axis, "lp", shown, renderer)[1]  # one line's height
        reach += tick.get_pad() * scale + extent
    w, h = _label_size(axis.label, renderer)
    return reach, (axis.labelpad * scale + (w if across else h)) if (w or h) else 0.0


def _above(ax: "Axes", renderer: Any) -> float:
    """How far the axes' titles, its texts marked by :func:`mark_above` and a secondary x
    axis on top reach above it [px]."""
    top = ax.bbox.y1
    reach = [t.get_window_extent(renderer).y1 - top for t in _titles(ax)]
    for child in ax.child_axes:
        if child.get_visible() and child.xaxis.get_visible() and \
                child.xaxis.get_ticks_position() == "top":
            reach.append(sum(_tick_side(child.xaxis, renderer, across=False)))
    return max([0.0, *reach])


def _axis_side(axis: Any, renderer: Any, sides: dict[int, float]) -> float:
    """How far an x axis reaches below its axes, a y axis left of them [px]; the ticks' part
    is kept in ``sides`` (by the axis's id) for :func:`_place_labels`."""
    ax = axis.axes
    if not ax.axison or not axis.get_visible():
        sides[id(axis)] = 0.0
        return 0.0
    ticks, label = _tick_side(axis, renderer, across=axis is ax.yaxis)
    sides[id(axis)] = ticks
    return ticks + label


def _right(ax: "Axes", renderer: Any) -> float:
    """How far a legend placed beside the axes (:func:`legend_outside`) reaches right [px]."""
    legend = ax.get_legend()
    if legend is None or legend.get_gid() != _OUTSIDE:
        return 0.0
    return max(legend.get_window_extent(renderer).x1 - ax.bbox.x1, 0.0)


def fit_layout(fig: "Figure", axes: Any, header: "Text | None" = None, *,
               pad: float = 6.0) -> None:
    """Place a grid of subplots once, from the measured sizes of their decorations.

    One pass, no layout engine and no draw: the titles, a secondary x axis on top, the tick
    labels and axis labels, and the legends beside the axes (:func:`legend_outside`) are
    measured; the margins and the gaps between rows and columns are then set (by
    ``subplots_adjust``) so that none overlaps another or leaves the figure. The rows are
    placed first (the y tick labels depend on the axes' height), then the columns (measured
    again once an equal aspect has been applied to their width: it changes the data limits,
    hence the tick labels). The axis labels are then put beside the tick labels at fixed
    coordinates (``set_label_coords``: drawing does not measure the tick labels again for
    them). Titles are expected at fixed positions (``set_title(..., y=1.0)``): an
    automatically placed title moves at drawing time.

    Args:
        fig: the figure (without a layout engine).
        axes: its subplots as a (rows, cols) grid (``fig.subplots(..., squeeze=False)``; a
            single Axes or a 1-D sequence is one column).
        header: the figure's title (the Text ``fig.suptitle`` returned), kept clear of.
        pad: the gap between decorations, and to the figure's edge [points].
    """
    import matplotlib

    grid = np.asarray(axes, dtype=object)
    grid = grid.reshape(-1, 1) if grid.ndim < 2 else grid
    rows, cols = grid.shape
    # Measured from the default places: a figure laid out before (a reused one) gets the same
    # layout as a new one (some extents are rounded to whole pixels where they are drawn).
    fig.subplots_adjust(**{k: matplotlib.rcParams[f"figure.subplot.{k}"]
                           for k in ("left", "right", "top", "bottom", "wspace", "hspace")})
    renderer = fig.canvas.get_renderer()
    width, height = fig.bbox.width, fig.bbox.height
    gap = pad * fig.dpi / 72.0
    shown = [[ax for ax in grid[r] if ax.get_visible()] for r in range(rows)]

    sides: dict[int, float] = {}  # the ticks' reach, by axis (_axis_side)
    above = [max([_above(ax, renderer) for ax in row] or [0.0]) for row in shown]
    below = [max([_axis_side(ax.xaxis, renderer, sides) for ax in row] or [0.0])
             for row in shown]
    top = above[0] + gap
    if header is not None and header.get_text():
        top += height - header.get_window_extent(renderer).y0
    bottom = below[-1] + gap
    between = max([below[r] + above[r + 1] + gap for r in range(rows - 1)] or [0.0])
    cell = max((height - top - bottom - (rows - 1) * between) / rows, 0.1 * height / rows)
    fig.subplots_adjust(top=1.0 - top / height, bottom=bottom / height,
                        hspace=between / cell if rows > 1 else 0.0)

    columns = [[ax for ax in grid[:, c] if ax.get_visible()] for c in range(cols)]
    aspect = [ax for ax in fig.axes if ax.get_aspect() != "auto"]
    placed = None
    for _ in range(2 if aspect else 1):  # again once the aspect fits the new width
        for ax in aspect:
            ax.apply_aspect()
        left_of = [max([_axis_side(ax.yaxis, renderer, sides) for ax in col] or [0.0])
                   for col in columns]
        right_of = [max([_right(ax, renderer) for ax in col] or [0.0]) for col in columns]
        margins = (left_of[0] + gap, right_of[-1] + gap,
                   max([right_of[c] + left_of[c + 1] + gap for c in range(cols - 1)] or [0.0]))
        if placed is not None and all(new <= old + 0.5 for new, old in zip(margins, placed)):
            break
        left, right, between = placed = margins
        cell = max((width - left - right - (cols - 1) * between) / cols, 0.1 * width / cols)
        fig.subplots_adjust(left=left / width, right=1.0 - right / width,
                            wspace=between / cell if cols > 1 else 0.0)
    for ax in grid.ravel():
        if ax.get_visible() and ax.axison:
            _place_labels(ax, sides)


def _place_labels(ax: "Axes", sides: dict[int, float]) -> None:
    """Put the x axis's label below its tick labels and the y axis's left of them, where
    drawing would (``labelpad`` away; ``sides``: the ticks' reach by axis, as measured), at
    fixed coordinates: drawing then skips measuring every tick label again to place them."""
    scale = ax.get_figure(root=True).dpi / 72.0
    if ax.xaxis.get_label_position() == "bottom" and id(ax.xaxis) in sides:
        reach = sides[id(ax.xaxis)] + ax.xaxis.labelpad * scale
        ax.xaxis.set_label_coords(0.5, -reach / ax.bbox.height)
    if ax.yaxis.get_label_position() == "left" and id(ax.yaxis) in sides:
        reach = sides[id(ax.yaxis)] + ax.yaxis.labelpad * scale
        ax.yaxis.set_label_coords(-reach / ax.bbox.width, 0.5)


# ------------------------------------------------------------------------- two processes
#: The most processes a set of figures is drawn in (:func:`draw_files`); 1 draws every figure
#: in the calling process. The environment variable ``ROBOPATH_FIGURE_PROCESSES`` overrides it.
PROCESSES = 2

_ENV = "ROBOPATH_FIGURE_PROCESSES"
# The copy's start in job weights (about seconds): its first figure copies the pages it writes.
_FORK_COST = 0.2
# Seconds a figure process has to end after it is asked to stop (it stops at its next Python
# instruction: a figure's draw, about 0.1 s), before it is killed.
_STOP_GRACE = 0.5


def figure_processes() -> int:
    """How many processes :func:`draw_files` may use.

    Returns:
        :data:`PROCESSES`, or the environment variable ``ROBOPATH_FIGURE_PROCESSES`` (1 or 2).

    Raises:
        ConfigError: the variable is set to something else (names it).
    """
    value = os.environ.get(_ENV, "").strip()
    if not value:
        return int(PROCESSES)
    if value not in ("1", "2"):
        from ..exceptions import ConfigError

        raise ConfigError(f"environment variable {_ENV}: {value!r} is not 1 or 2 (the "
                          "processes that draw a result's figures)", value, field=_ENV)
    return int(value)


def can_fork() -> bool:
    """Whether a second process may draw figures: a forked copy of this one, on Linux, only
    from a process that runs no other Python thread (a thread holding a lock at the fork
    would leave the copy stuck), is no worker of a process pool, and may use two CPUs."""
    import multiprocessing
    import threading

    if figure_processes() < 2 or not sys.platform.startswith("linux") or \
            not hasattr(os, "fork"):
        return False
    if threading.active_count() != 1 or multiprocessing.parent_process() is not None:
        return False
    try:    # every thread of the process, Python's or not (pytest-xdist's, a library's)
        if len(os.listdir("/proc/self/task")) != 1:
            return False
    except OSError:
        return False
    return len(os.sched_getaffinity(0)) >= 2


def _split(weights: Sequence[float]) -> tuple[list[int], list[int]]:
    """Two runs of consecutive jobs, of about equal weight (the copy's starting
    :data:`_FORK_COST` behind): (this process's, the other's). Consecutive, so that jobs that
    share a figure (:func:`robopath.output.plots.plot_result`'s per-joint ones) stay in one
    process."""
    total = float(sum(weights))
    cut = min(range(len(weights) + 1),
              key=lambda k: max(sum(weights[:k]) + _FORK_COST, total - sum(weights[:k])))
    return list(range(cut, len(weights))), list(range(cut))


def draw_files(jobs: Sequence[tuple[float, Callable[[], Path]]]) -> list[Path]:
    """Run figure jobs, each drawing one figure and writing its file, in two processes when
    that is possible (:func:`can_fork`) and pays (three jobs or more).

    The jobs are split in two runs of consecutive jobs of about equal weight; the first runs
    in a forked copy of this process (no pickling: it has the figures' data already), which
    reports the paths it wrote, or the error a job raised (raised again here), through a pipe. A copy that ends without a
    report has its jobs run here. An interrupt here stops the copy (its files are written
    atomically: none is left half-written).

    Args:
        jobs: (weight, job) pairs: the job's relative cost and a function that draws a figure,
            writes it and returns the path written.

    Returns:
        The paths, in the order of ``jobs``.
    """
    if len(jobs) < 3 or not can_fork():
        return [job() for _, job in jobs]
    import signal

    mine, theirs = _split([w for w, _ in jobs])
    parent = os.getpid()
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        read_fd, write_fd = os.pipe()
    except OSError:                       # no descriptors left: draw them all here
        return [job() for _, job in jobs]
    # Ctrl-C and SIGTERM are held while the process forks: the copy installs its own handlers
    # before it takes them (a signal then never runs the caller's handlers in the copy), the
    # caller gets a held one as soon as the fork is over.
    held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    # Frozen, the objects so far are never scanned by the copy's garbage collector, whose
    # first full pass would otherwise write to (and so copy) nearly every page it shares.
    gc.freeze()
    try:
        pid = os.fork()
    except OSError:                       # no memory for a copy: draw them all here
        pid = -1
    finally:
        if os.getpid() == parent:
            gc.unfreeze()
    if pid == 0:  # pragma: no cover - the copy (its coverage is not collected)
        os.close(read_fd)
        _child([jobs[i][1] for i in theirs], write_fd, held)
    os.close(write_fd)
    if pid < 0:
        os.close(read_fd)
        signal.pthread_sigmask(signal.SIG_SETMASK, held)
        return [job() for _, job in jobs]
    signal.pthread_sigmask(signal.SIG_SETMASK, held)
    paths: dict[int, Path] = {}
    try:
        for i in mine:
            paths[i] = jobs[i][1]()
        report = _report(read_fd, pid)
    except BaseException:
        _stop(pid)
        raise
    finally:
        os.close(read_fd)
    if report is None:  # the copy died without a word: draw its share here
        report = ("ok", [str(jobs[i][1]()) for i in theirs])
    status, value = report
    if status != "ok":
        raise value
    paths.update((i, Path(p)) for i, p in zip(theirs, value))
    return [paths[i] for i in range(len(jobs))]


def _child(jobs: Sequence[Callable[[], Path]], write_fd: int,
           held: Any) -> None:  # pragma: no cover
    """The forked copy: run ``jobs``, write the report to ``write_fd`` and end the process
    (never returning into the caller's frames). It ends when its parent does (Linux's
    parent-death signal) and takes Ctrl-C and SIGTERM, held at the fork (``held``: the
    signal mask before), only once its own handlers are installed."""
    import pickle
    import signal

    running = [True]

    def interrupted(signum: int, frame: Any) -> None:
        if running[0]:  # a job is being run: stop it (write_atomic removes its temporary)
            raise KeyboardInterrupt

    code = 0
    try:
        signal.signal(signal.SIGTERM, interrupted)
        signal.signal(signal.SIGINT, interrupted)
        _die_with_parent()
        signal.pthread_sigmask(signal.SIG_SETMASK, held)
        try:
            report: tuple[str, Any] = ("ok", [str(job()) for job in jobs])
        except BaseException as err:  # noqa: BLE001 - handed to the parent
            report = ("error", err)
        running[0] = False
        try:
            data = pickle.dumps(report)
        except Exception:  # noqa: BLE001 - an error that does not pickle: its message
            from ..exceptions import RobopathError

            err = report[1]
            data = pickle.dumps(("error", RobopathError(f"{type(err).__name__}: {err}")))
        with os.fdopen(write_fd, "wb") as fh:
            fh.write(data)
    except BaseException:  # noqa: BLE001 - nothing may escape into the caller's frames
        code = 1
    finally:
        running[0] = False
        os._exit(code)


def _report(read_fd: int, pid: int) -> tuple[str, Any] | None:
    """The copy's report, once it has ended; None if it ended without one."""
    import pickle

    chunks = []
    while True:
        chunk = os.read(read_fd, 1 << 16)
        if not chunk:
            break
        chunks.append(chunk)
    os.waitpid(pid, 0)
    try:
        return pickle.loads(b"".join(chunks)) if chunks else None
    except Exception:  # noqa: BLE001 - a truncated report: as if there were none
        return None


def _die_with_parent() -> None:  # pragma: no cover - in the copy
    """Linux: this process gets SIGKILL when its parent ends (``PR_SET_PDEATHSIG``), so a
    figure copy never outlives robopath; elsewhere nothing."""
    import ctypes
    import signal

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)     # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _stop(pid: int) -> None:
    """Ask the copy to stop, wait for it (killing it after a grace period); it is reaped on
    every way out, a second Ctrl-C included."""
    import signal
    import time

    try:
        os.kill(pid, signal.SIGTERM)
        deadline = time.monotonic() + _STOP_GRACE
        while time.monotonic() < deadline:
            if os.waitpid(pid, os.WNOHANG)[0]:
                return
            time.sleep(0.01)
    except (ChildProcessError, ProcessLookupError):
        return
    finally:
        try:
            if not os.waitpid(pid, os.WNOHANG)[0]:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
        except (ChildProcessError, ProcessLookupError):
            pass
