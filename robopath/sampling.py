"""The trajectory at a fixed rate, for a controller: ``robopath plan --dt`` and
:func:`sample_every` (``rp.sample_every``; ``sample`` is its deprecated old name).

The planned joint spline is evaluated at ``t = 0, dt, 2 dt, ...`` (each time computed as
``k * dt``, never accumulated) and at the final time ``T`` as the last row, so the controller's
table ends exactly where the trajectory ends (at rest). Where ``T`` is a multiple of ``dt`` (to
1e-9 of ``dt``) the last sample *is* ``T``: no near-duplicate row.

Values are SI inside (:class:`SampledTrajectory`'s ``t``, ``q``, ``v``, ``a``; its
``joint_units`` say ``rad`` or ``m``); the files are in the result's unit system (degrees for
revolute joints by default, radians under ``unit_system = "si"``; metres for prismatic ones), with
the columns of the sampled ``trajectory.csv``: ``time_s``, then ``<joint>_position_<unit>`` for
every joint, ``<joint>_velocity_<unit>``..., ``<joint>_acceleration_<unit>``...::

    from robopath.sampling import sample_every

    s = sample_every(result, 0.004)    # 250 Hz
    s.save_npz("trajectory_dt.npz")    # one array per CSV column
    text = s.to_csv()
"""

from __future__ import annotations

import csv
import io
import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .exceptions import ConfigError, OutputError
from .units import UNIT_SYSTEMS, array_unit, csv_unit, to_user, unit

__all__ = ["SampledTrajectory", "sample_every", "sample", "sample_times", "sample_period",
           "MAX_ROWS", "SAMPLED_QUANTITIES"]

#: Most rows a fixed-rate export may have (1e6 rows of 2 joints: about 60 MB of CSV).
MAX_ROWS = 1_000_000
#: The per-joint quantities of a fixed-rate export, in column order.
SAMPLED_QUANTITIES = ("position", "velocity", "acceleration")
#: A last grid time within this fraction of ``dt`` of ``T`` is ``T`` itself.
_END_TOL = 1e-9


@dataclass(frozen=True)
class SampledTrajectory:
    """A trajectory sampled at a fixed period, plus its final time.

    Attributes:
        t: sample times, (k,) [s]: ``0, dt, 2 dt, ...`` and ``T`` last.
        q: joint positions, (k, J) [rad, m].
        v: joint velocities, (k, J) [rad/s, m/s].
        a: joint accelerations, (k, J) [rad/s^2, m/s^2].
        dt: the sample period [s].
        joint_names: the planned joints' URDF names.
        joint_kinds: ``"revolute"`` or ``"prismatic"`` per joint (``"deg"`` and ``"m"``, the
            results' ``joint_units``, are read as these).
        unit_system: the files' units: ``"deg"`` (degrees for revolute joints) or ``"si"``
            (radians); prismatic joints' are metres in both.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    dt: float
    joint_names: list[str]
    joint_kinds: list[str]
    unit_system: str = "deg"

    def __post_init__(self) -> None:
        if self.unit_system not in UNIT_SYSTEMS:
            raise ValueError(f"unit_system: expected 'deg' or 'si', got {self.unit_system!r}")
        kinds = ["prismatic" if k in ("prismatic", "m") else "revolute"
                 for k in self.joint_kinds]
        object.__setattr__(self, "joint_kinds", kinds)

    @property
    def joint_units(self) -> list[str]:
        """The arrays' position unit per joint: ``"rad"`` or ``"m"`` (``q``; ``v`` is per
        second, ``a`` per second squared)."""
        return [array_unit(u) for u in self._kinds()]

    @property
    def file_units(self) -> list[str]:
        """The files' position unit per joint: ``"deg"`` (or ``"rad"`` under SI) or ``"m"``."""
        return [unit("position", u, self.unit_system) for u in self._kinds()]

    def _kinds(self) -> list[str]:
        """``"deg"`` or ``"m"`` per joint (:mod:`robopath.units`' joint kinds)."""
        return ["m" if k == "prismatic" else "deg" for k in self.joint_kinds]

    @property
    def total_time(self) -> float:
        """T, the last sample's time [s]."""
        return float(self.t[-1])

    def __len__(self) -> int:
        """The number of rows (samples)."""
        return int(len(self.t))

    def columns(self) -> dict[str, np.ndarray]:
        """The columns in the files' units (:attr:`unit_system`), named and ordered as in the
        CSV.

        Returns:
            ``{"time_s": (k,), "<joint>_position_<unit>": (k,), ...}``: time [s], then per
            quantity (position, velocity, acceleration) one column per joint [deg, deg/s,
            deg/s^2; rad, rad/s, rad/s^2 under SI; m, m/s, m/s^2].
        """
        system = "si" if self.unit_system == "si" else "user"
        kinds = self._kinds()
        out: dict[str, np.ndarray] = {"time_s": np.asarray(self.t, dtype=float)}
        for key, values in zip(SAMPLED_QUANTITIES, (self.q, self.v, self.a)):
            user = to_user(values, key, kinds, system)
            for j, (name, u) in enumerate(zip(self.joint_names, kinds)):
                out[f"{name}_{key}_{csv_unit(key, u, system)}"] = \
                    np.ascontiguousarray(user[:, j])
        return out

    def to_csv(self) -> str:
        """The samples as CSV text: a header row of :meth:`columns`' names, then one row per
        sample, 12 significant digits (the files' units)."""
        cols = self.columns()
        table = np.column_stack(list(cols.values()))
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(list(cols))
        for row in table:
            w.writerow([f"{x:.12g}" for x in row])
        return buf.getvalue()

    def to_npz_bytes(self) -> bytes:
        """The samples as the bytes of an uncompressed ``.npz`` archive: one float64 array per
        column of :meth:`columns` (same names and units), loadable without pickle."""
        buf = io.BytesIO()
        np.savez(buf, **self.columns())
        return buf.getvalue()

    def save_npz(self, path: str | Path) -> Path:
        """Write :meth:`to_npz_bytes` to exactly ``path`` (no ``.npz`` is appended).

        Args:
            path: the file to write; its folder must exist.

        Returns:
            The path written.

        Raises:
            OutputError: the file cannot be written.
        """
        path = Path(path)
        try:
            path.write_bytes(self.to_npz_bytes())
        except OSError as err:
            raise OutputError(f"cannot write {path}: {err.strerror or err}", str(path)) from None
        return path


def sample_times(total_time: float, dt: float, field: str = "dt",
                 max_rows: int = MAX_ROWS) -> np.ndarray:
    """The fixed-rate times ``0, dt, 2 dt, ... <= T``, then ``T`` (unless the last is ``T``).

    Args:
        total_time: the trajectory's duration T [s], > 0.
        dt: the sample period [s], finite and > 0.
        field: the name of ``dt`` in error messages (``--dt`` on the command line).
        max_rows: the most rows allowed.

    Returns:
        Sorted times, (k,) [s], the first 0 and the last exactly ``total_time``.

    Raises:
        ConfigError: ``dt`` is not a finite number > 0, or gives more than ``max_rows`` rows
            (naming ``field``).
    """
    T = float(total_time)
    try:
        dt = float(dt)
    except (TypeError, ValueError):
        raise ConfigError(f"{field}: {dt!r} is not a number (give the sample period in "
                          "seconds, e.g. 0.004)", dt, field=field) from None
    if not math.isfinite(dt) or dt <= 0:
        raise ConfigError(f"{field}: the sample period must be a finite number > 0 s, got {dt:g}",
                          dt, field=field)
    ratio = T / dt
    if not math.isfinite(ratio) or ratio > max_rows:  # then rows >= floor(ratio) + 1 > max
        raise ConfigError(f"{field}: {dt:g} s over T = {T:.6g} s gives about {ratio + 1:.3g} "
                          f"rows (at most {max_rows}); give a larger {field}", dt, field=field)
    steps = int(math.floor(ratio * (1 + 1e-15)))
    t = np.arange(steps + 1, dtype=float) * dt
    t = t[t <= T + _END_TOL * dt]
    if T - t[-1] > _END_TOL * dt:
        t = np.append(t, T)
    else:
        t[-1] = T
    if len(t) > max_rows:
        raise ConfigError(f"{field}: {dt:g} s over T = {T:.6g} s gives {len(t)} rows (at most "
                          f"{max_rows}); give a larger {field}", dt, field=field)
    return t


def sample_every(result: Any, dt: float, field: str = "dt") -> SampledTrajectory:
    """The result's joint spline at a fixed sample period, its final time included.

    Args:
        result: a :class:`~robopath.results.PlanResult` (anything with ``spline``,
            ``joint_names`` and ``joint_units``; its ``unit_system`` sets the files' units).
        dt: the sample period [s], > 0, giving at most :data:`MAX_ROWS` rows.
        field: the name of ``dt`` in error messages.

    Returns:
        The samples: positions, velocities and accelerations [SI] at ``0, dt, ..., T``.

    Raises:
        ConfigError: a bad ``dt`` (see :func:`sample_times`).
    """
    sp = result.spline
    t = sample_times(sp.duration, dt, field=field)
    q, v, a = sp.state(t)
    return SampledTrajectory(t, q, v, a, float(dt), list(result.joint_names),
                             list(result.joint_units),
                             getattr(result, "unit_system", "deg"))


def sample(result: Any, dt: float, field: str = "dt") -> SampledTrajectory:
    """Deprecated old name of :func:`sample_every` (``PlanResult.sample`` is another thing:
    samples per span, now ``sample_spans``)."""
    warnings.warn("robopath.sample(result, dt) is deprecated: use robopath.sample_every(result, "
                  "dt) (or result.trajectory.sample(dt))", DeprecationWarning, stacklevel=2)
    return sample_every(result, dt, field)


def sample_period(text: str, has_out: bool) -> float:
    """``plan --dt``: a plain decimal number > 0 [s], with ``--out`` given.

    Raises:
        ConfigError: (field ``--dt``) not a number, not > 0, or no ``--out`` folder.
    """
    import math

    from .config_reader import PLAIN_NUMBER
    from .exceptions import ConfigError

    p = str(text).strip()
    if not PLAIN_NUMBER.fullmatch(p):  # plain decimals only: no "nan", "inf", "1_0"
        raise ConfigError(f"--dt: {p!r} is not a number (give the sample period in seconds, "
                          "e.g. --dt 0.004)", text, field="--dt")
    dt = float(p)
    if not math.isfinite(dt) or dt <= 0:
        raise ConfigError(f"--dt: the sample period must be a number > 0 s, got {p}", text,
                          field="--dt")
    if not has_out:
        raise ConfigError("--dt: needs --out DIR, the folder for trajectory_dt.csv and "
                          f"trajectory_dt.npz (at most {MAX_ROWS} rows)", text, field="--dt")
    return dt
