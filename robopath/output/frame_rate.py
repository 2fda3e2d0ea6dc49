"""The animation's frame-rate limits and their check (``robopath animate --fps``,
:func:`robopath.animate`'s ``fps``): one place for both shells.

An HTML page of :data:`MAX_FRAMES` frames is about 40 MB.
"""

from __future__ import annotations

from typing import Any, Sequence

from ..exceptions import ConfigError

__all__ = ["MAX_FPS", "MAX_FRAMES", "check_frame_rate"]

#: Most frames per second of an animation [1/s].
MAX_FPS = 240.0
#: Most frames of an animation.
MAX_FRAMES = 20000


def check_frame_rate(fps: Any, intervals: Sequence[float], option: str = "fps") -> None:
    """Refuse a frame rate outside (0, :data:`MAX_FPS`] or one that makes more than
    :data:`MAX_FRAMES` frames over the trajectory.

    Args:
        fps: the frame rate [1/s] (a number; a bool is refused).
        intervals: the trajectory's knot intervals [s] (their sum is T).
        option: the setting's name in the messages (``"fps"``, ``"--fps"``).

    Raises:
        ConfigError: a bad ``fps``, naming ``option`` (its ``field``).
    """
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not (0 < fps <= MAX_FPS):
        raise ConfigError(f"{option}: must be > 0 and at most {MAX_FPS:g}, got {fps!r}", fps,
                          field=option)
    duration = float(sum(intervals))
    if duration * fps > MAX_FRAMES:
        raise ConfigError(f"{option}: {fps:g} frames per second over T = {duration:.4g} s make "
                          f"{duration * fps:.0f} frames (at most {MAX_FRAMES}); lower {option}",
                          fps, field=option)
