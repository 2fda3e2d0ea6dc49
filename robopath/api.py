"""The Python API: ``import robopath as rp``, then ``rp.plan``, ``rp.check``, ``rp.plot``...

Every value a user passes is in the config's user units, exactly as a TOML config gives it
(metres, degrees for revolute joints, seconds, N m, kg, deg/s, deg/s^2, deg/s^3, m/s^2; metres
and newtons for prismatic joints): the keyword arguments are assembled into a config dict and
validated by :func:`robopath.config.config_from_dict`, so a bad value gets the same message as
in a config file (``robot.payload: must be >= 0, got -1``). SI units are used only inside.

This module is a shell over the pipeline, like :mod:`robopath.cli`: the figures and the
animation (:mod:`robopath.output`, matplotlib, meshcat) are imported only when asked for.
"""

from __future__ import annotations

import copy
import difflib
import tempfile
import warnings
import weakref
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from . import planner as _planner
from .config import _KEYS, Config, config_from_dict, read_config_file
from .exceptions import ConfigError
from .output import tables as _tables  # noqa: F401 - registers PlanResult.show's renderer
from .optimize.settings import OPTION_NAMES
from .planner import Problem, build_problem
from .results import PlanResult, register_renderer
from .units import UNIT_SYSTEMS

if TYPE_CHECKING:  # pragma: no cover
    from .sweep import Sweep, SweepReport

__all__ = ["plan", "check", "problem", "plot", "animate", "sweep", "KEYWORDS"]

#: The flat keyword arguments of :func:`plan` and the config section each one goes to.
_SECTION_OF: dict[str, str] = {key: section for section in ("robot", "path", "optimizer",
                                                             "evaluation")
                               for key in sorted(_KEYS[section])}
#: The optimiser's keywords (the :class:`~robopath.optimize.settings.Settings` fields): the only
#: ones that apply to an already built problem.
_OPTIMIZER_KEYS = frozenset(OPTION_NAMES)
#: Every keyword argument that :func:`plan`, :func:`check` and :func:`problem` take
#: (``hj_acceleration``: ``optimizer.acceleration``, Hooke-Jeeves' pattern acceleration
#: factor; ``acceleration=`` is its deprecated old name).
KEYWORDS: frozenset[str] = frozenset(_SECTION_OF) | {"title", "unit_system", "limits",
                                                     "obstacles", "hj_acceleration", "model",
                                                     "geometry"}
#: Keywords that take one number, and the limit family a dict or list given there suggests.
_NUMBER_KEYS = {"acceleration": "acceleration", "step": None, "tolerance": None, "goal": None,
                "max_evaluations": None, "time_limit": None, "feasibility_time_limit": None,
                "payload": None, "samples": None, "max_deviation": None}

# The problem behind each result made here (by id; the entry goes when the result does), so that
# check(result, ...), plot(result) and animate(result) reuse its problem and robot model.
_PROBLEMS: dict[int, Problem] = {}


def _remember(result: PlanResult, problem_: Problem) -> PlanResult:
    key = id(result)
    _PROBLEMS[key] = problem_
    weakref.finalize(result, _PROBLEMS.pop, key, None)
    return result


def _plain(value: Any) -> Any:
    """A value as TOML would give it: lists for arrays and tuples, str for paths, Python numbers."""
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value


def _check_keywords(function: str, keys: Mapping[str, Any]) -> None:
    """Raise TypeError for a keyword that is not a config key (with the nearest one)."""
    for key in keys:
        if key not in KEYWORDS:
            close = difflib.get_close_matches(key, sorted(KEYWORDS), n=1, cutoff=0.5)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise TypeError(f"{function}() got an unexpected keyword argument {key!r}{hint}")


def _normalise(function: str, keys: Mapping[str, Any], source: Any = None) -> dict[str, Any]:
    """The keywords with ``hj_acceleration`` under its config name, ``acceleration=`` warned
    of (deprecated), a table or list where one number belongs refused with a hint, and
    ``model=`` registered (``urdf=`` beside it resolved as the config resolves it: against
    ``source``'s folder where ``source`` is a file, else the current folder)."""
    keys = dict(keys)
    geometry = keys.pop("geometry", None)
    if geometry is not None and "model" not in keys:
        raise TypeError(f"{function}(): geometry= (a pinocchio.GeometryModel) goes with "
                        "model= (a URDF file brings its own geometry)")
    if "model" in keys:      # a pinocchio.Model or RobotWrapper: robot.urdf = "mem:NAME"
        from .robot import memory

        if "scara_dat" in keys:
            raise TypeError(f"{function}(): give model= (a pinocchio.Model or RobotWrapper) or "
                            "scara_dat= (a file), not both")
        # urdf= beside it: the file the model came from (planned from the file where the
        # model is that file's, else the model, with the file recorded as its source).
        model = keys.pop("model")
        if "urdf" in keys:
            urdf = str(_plain(keys["urdf"]))
            if not urdf.startswith("erd:"):
                base = Path(source).resolve().parent if isinstance(source, (str, Path)) \
                    else Path()
                urdf = str((base / urdf).resolve())
            keys["urdf"] = memory.model_or_file(model, urdf, geometry)
        else:
            keys["urdf"] = memory.register(model, geometry)
    if "hj_acceleration" in keys:
        if "acceleration" in keys:
            raise TypeError(f"{function}(): give hj_acceleration or its old name acceleration, "
                            "not both")
        keys["acceleration"] = keys.pop("hj_acceleration")
    elif "acceleration" in keys and not isinstance(keys["acceleration"],
                                                   (Mapping, list, tuple)):
        warnings.warn(f"{function}(acceleration=...) is Hooke-Jeeves' pattern acceleration "
                      "factor, now named hj_acceleration (the acceleration limits are "
                      "limits={'acceleration': ...})", DeprecationWarning, stacklevel=4)
    for key, value in keys.items():
        if key in _NUMBER_KEYS and isinstance(value, (Mapping, list, tuple)):
            name = "hj_acceleration (acceleration)" if key == "acceleration" else key
            what = "Hooke-Jeeves' pattern acceleration factor, a number >= 1" \
                if key == "acceleration" else "a number"
            hint = f"; did you mean limits={{{key!r}: {value!r}}}?" if _NUMBER_KEYS[key] else ""
            raise ConfigError(f"{function}(): {name} takes {what}, got a "
                              f"{type(value).__name__}{hint}", value, field=key)
    return keys


def _merge(data: dict[str, Any], keys: Mapping[str, Any]) -> dict[str, Any]:
    """The config dict ``data`` with the keyword values put into their sections.

    ``limits`` is merged entry by entry into the source's ``[limits]``; ``obstacles`` and
    ``title`` replace the source's. ``samples`` replaces a source's ``max_deviation`` and the
    other way round (a config may hold only one of them).
    """
    data = copy.deepcopy(data)
    for key, value in keys.items():
        value = _plain(value)
        if key in ("title", "unit_system", "obstacles"):
            data[key] = value
        elif key == "limits":
            table = data.get("limits")
            if isinstance(table, dict) and isinstance(value, dict):
                table.update(value)
            else:
                data["limits"] = value
        else:
            table = data.setdefault(_SECTION_OF[key], {})
            if not isinstance(table, dict):  # config_from_dict names the bad section
                continue
            table[key] = value
            for a, b in (("samples", "max_deviation"), ("max_deviation", "samples"),
                         ("points", "points_file"), ("points_file", "points")):
                if key == a and b not in keys:
                    table.pop(b, None)
    return data


def _read_config_file(path: Path) -> dict[str, Any]:
    """A config file's TOML as a dict (the errors of :func:`robopath.config.load_config`)."""
    return read_config_file(path)


def _optimizer_settings(keys: Mapping[str, Any]) -> dict[str, Any]:
    """The optimiser keywords validated as ``[optimizer]`` entries (same messages), as
    :func:`robopath.planner.plan` takes them."""
    table = {k: _plain(v) for k, v in keys.items()}
    # A minimal config around the [optimizer] table; only its optimizer section is used.
    skeleton = {"robot": {"urdf": "robot.urdf"}, "path": {"points": [[0.0, 0.0]]},
                "optimizer": table}
    oc = config_from_dict(skeleton).optimizer
    return {k: getattr(oc, k) for k in table}


def _split(source: Any, keys: Mapping[str, Any], function: str
           ) -> tuple[Problem, dict[str, Any]]:
    """The problem of ``source`` with ``keys`` applied, and the optimiser settings still to pass
    to :func:`robopath.planner.plan` (for a built problem or a loaded Config)."""
    _check_keywords(function, keys)
    if isinstance(source, (PlanResult, Problem, Config)):   # before a model is registered
        others = sorted(set(keys) - _OPTIMIZER_KEYS - {"hj_acceleration"})
        if others:
            what = type(source).__name__
            raise TypeError(f"{function}(): {', '.join(others)} cannot change a {what}; give the "
                            "config file or a config dict with these keywords instead (only "
                            f"the optimizer's keywords apply to a {what})")
    keys = _normalise(function, keys, source)
    if isinstance(source, (PlanResult, Problem, Config)):
        settings = _optimizer_settings(keys)
        if isinstance(source, PlanResult):
            return problem_of(source), settings
        if isinstance(source, Problem):
            return source, settings
        return build_problem(source), settings
    return build_problem(_config(source, keys)), {}


def _config(source: Any, keys: Mapping[str, Any]) -> Config:
    """A validated config from a file, a dict or keywords alone."""
    if source is None:
        return config_from_dict(_merge({}, keys))
    if isinstance(source, (str, Path)):
        path = Path(source)
        data = _read_config_file(path)
        _same_system(data, keys, path)
        return config_from_dict(_merge(data, keys), path)
    if isinstance(source, Mapping):
        data = _plain(source)
        _same_system(data, keys, None)
        return config_from_dict(_merge(data, keys))
    raise TypeError(f"expected a config file, a config dict, a Config, a Problem or a "
                    f"PlanResult, got {type(source).__name__}")


def _same_system(data: Any, keys: Mapping[str, Any], path: Path | None) -> None:
    """Refuse ``unit_system=`` that differs from the source's own: the source's angles are in
    its system, and another would read them wrongly (200 deg/s as 200 rad/s)."""
    if "unit_system" not in keys or not isinstance(data, dict):
        return
    own = data.get("unit_system", "deg")
    if own not in UNIT_SYSTEMS or keys["unit_system"] not in UNIT_SYSTEMS:
        return                     # config_from_dict names the bad value
    if keys["unit_system"] != own:
        where = f"{path}: " if path is not None else ""
        raise ConfigError(f"{where}unit_system={keys['unit_system']!r}: the config's values are "
                          f"in {own!r} (its unit_system); set unit_system in the config and "
                          "convert its angles there, or leave the keyword out",
                          keys["unit_system"], field="unit_system",
                          file=None if path is None else str(path))


def problem_of(result: PlanResult) -> Problem:
    """The :class:`~robopath.planner.Problem` a result of :func:`plan` or :func:`check` was made
    from (its robot model, knots and SI limits).

    Raises:
        ValueError: the result was not made by :func:`plan` or :func:`check` in this process.
    """
    found = _PROBLEMS.get(id(result))
    if found is None:
        raise ValueError("this PlanResult was not made by robopath.plan or robopath.check in this "
                         "process, so its problem is not known; pass its config instead")
    return found


def problem(source: Any = None, /, **keys: Any) -> Problem:
    """Build a problem (robot model, knots, SI limits) without optimising it.

    Args:
        source: a config file, a config dict (as the TOML), a :class:`~robopath.config.Config`,
            or a result of :func:`plan`/:func:`check` (its problem); None: the keywords alone.
        **keys: the config keys of :func:`plan`, in user units (``model=``, a
            ``pinocchio.Model`` or ``RobotWrapper``, included).

    Returns:
        The problem; ``rp.plan(problem)`` optimises it.

    Raises:
        ConfigError: a bad value, named as in a config file (and every other
            :class:`~robopath.exceptions.InputError` of building the problem).
        TypeError: an unknown keyword.
    """
    if isinstance(source, PlanResult) and not keys:
        return problem_of(source)
    prob, settings = _split(source, keys, "problem")
    if settings:
        raise TypeError(f"problem(): {', '.join(sorted(settings))} are optimizer settings; pass "
                        "them to plan()")
    return prob


def plan(source: Any = None, /, *,
         title: str | None = None, unit_system: str | None = None,
         urdf: str | Path | None = None, scara_dat: str | Path | None = None,
         joints: Sequence[str] | None = None, tip: str | None = None,
         tip_offset: Sequence[float] | None = None, locked: Mapping[str, float] | None = None,
         payload: float | None = None, elbow: str | None = None, plane: str | None = None,
         gravity: Sequence[float] | None = None,
         curve: str | None = None, points: Any = None, samples: int | None = None,
         order: int | None = None, orientation: str | float | Sequence[float] | None = None,
         boundary: str | None = None, max_deviation: float | None = None,
         points_file: str | Path | None = None,
         limits: Mapping[str, Any] | None = None,
         obstacles: Sequence[Mapping[str, Any]] | None = None,
         method: str | None = None, initial: float | Sequence[float] | None = None,
         step: float | None = None, tolerance: float | None = None,
         acceleration: float | None = None, hj_acceleration: float | None = None,
         escape: bool | None = None,
         max_evaluations: int | None = None, goal: float | None = None,
         starts: int | None = None, seed: int | None = None,
         time_limit: float | None = None, feasibility_time_limit: float | None = None,
         model: Any = None, geometry: Any = None,
         samples_per_span: int | None = None,
         recheck_samples_per_span: int | None = None) -> PlanResult:
    """Plan a minimum-time trajectory: ``rp.plan("my.toml")`` or ``rp.plan(urdf=..., points=...)``.

    The keywords are the config's keys (docs/config.md) in its user units, exactly as a TOML
    config gives them; None means "not given" (the config's default, or the source's value).
    They go through :func:`robopath.config.config_from_dict`, so validation and messages are
    those of a config file.

    Args:
        source: a config file (the keywords then override its values), a config dict (as the
            TOML), a :class:`~robopath.config.Config`, a :class:`~robopath.planner.Problem`, or
            a result of :func:`plan` (planned again); None: the keywords alone. A Config, a
            Problem or a result takes only the optimizer's keywords.
        title: a name for reports.
        unit_system: ``"deg"`` (the default: the thesis's units) or ``"si"``: every angular
            value given here and reported (limits and joint values of revolute joints in rad,
            rad/s, ...; orientations and obstacles' ``rpy`` in rad), the summary, the CSV and
            :meth:`~robopath.results.PlanResult.sample_spans`; the result JSON keeps its named
            units and records ``"unit_system"``.
        urdf: the arm's URDF file (relative paths: to the config file, else to the current
            folder).
        scara_dat: the thesis's SCARA.DAT file instead of a URDF.
        model: instead of a file, a ``pinocchio.Model`` built from a URDF, or a
            ``pinocchio.RobotWrapper`` (with ``tip=`` its tool frame): robopath reads it as the
            URDF it came from (:mod:`robopath.robot.from_model`); the result names it
            ``mem:NAME``. With ``urdf=`` beside it (the file it was built from), a model equal
            to the file's is planned from the file (later commands rebuild it, meshes
            included), a changed one as given, the file recorded as its ``model_source``.
        geometry: with ``model=``, its ``pinocchio.GeometryModel`` (clearance to the
            obstacles and the drawings) or a ``(collision, visual)`` pair; a ``RobotWrapper``
            brings its own. Without: clearance takes robopath's automatic capsules, and
            ``animate`` needs the URDF file.
        joints: the planned joints' names, root to tip (default: the first two movable ones;
            every movable joint for ``curve="joints"``).
        tip: the tip frame (default: the chain's last frame).
        tip_offset: the tip point in the tip frame, [x, y, z] [m].
        locked: positions of the other movable joints {name: value} [deg or m].
        payload: a point mass at the tip [kg].
        elbow: ``"positive"``, ``"negative"`` or ``"auto"``: the second planned joint's sign at
            the first knot.
        plane: the arm's plane by two world axes (``"xy"``, ``"x-z"``...; default: automatic).
        gravity: gravity in the world frame, [gx, gy, gz] [m/s^2].
        curve: ``"bezier"``, ``"bspline"``, ``"parabolic"``, ``"knots"`` or ``"joints"``.
        points: the control points [[x, y], ...] [m] (the joint knots [deg or m] for
            ``"joints"``).
        samples: the number of Cartesian knots on the curve.
        order: the B-spline order k.
        orientation: the tool's orientation with 3+ planned joints: ``"free"``,
            ``"tangent"``, an angle [deg] or one angle per control point [deg].
        boundary: ``"clamped"`` (zero end velocity) or ``"rest"`` (zero end velocity and
            acceleration).
        max_deviation: choose the knots so the tip stays within this distance of the curve
            [m] (instead of ``samples`` fixed knots).
        points_file: a joint path's waypoints (``curve = "joints"``) from a CSV (a header of
            the planned joints' names) or NPY file, in place of ``points``.
        limits: the ``[limits]`` table: ``position`` [deg], ``velocity`` [deg/s],
            ``acceleration`` [deg/s^2], ``jerk`` [deg/s^3], ``torque`` [N m] as one
            [lower, upper] pair per planned joint ([] for none; m, m/s... and N for prismatic
            joints), ``tip_acceleration`` [m/s^2], ``tip_speed`` [m/s], ``clearance`` [m],
            ``from_urdf`` (bool). With a config file, merged entry by entry into its limits.
        obstacles: the ``[[obstacles]]`` tables (shape, size [m], position [m], rpy [deg],
            name).
        method: ``"auto"``, ``"hooke-jeeves"``, ``"slsqp"``, ``"ipopt"`` or
            ``"hooke-jeeves+slsqp"``.
        initial: initial interval(s) [s]: one for every interval, or one per interval.
        step: Hooke-Jeeves' initial step [s].
        tolerance: Hooke-Jeeves' final step [s].
        acceleration: deprecated: the old name of ``hj_acceleration`` (a DeprecationWarning).
        hj_acceleration: Hooke-Jeeves' pattern acceleration factor (>= 1,
            ``optimizer.acceleration``; not a limit: the acceleration limits are
            ``limits["acceleration"]``; a table or list here is refused with that hint).
        escape: use Hooke-Jeeves' escape algorithm.
        max_evaluations: the evaluation budget.
        goal: the goal on T [s] (goal programming).
        starts: the number of starts (multi-start).
        seed: the random seed of the extra starts.
        time_limit: the optimisation's wall-time budget [s] (``optimizer.time_limit``): the
            best feasible point found by then, with ``optimizer.status = "budget"``.
        feasibility_time_limit: how long the optimisers may search for a first feasible
            point [s] (``optimizer.feasibility_time_limit``, default 60): none by then is an
            infeasible result listing the violated limits.
        samples_per_span: torque/tip sampling per interval of the optimiser's evaluation.
        recheck_samples_per_span: sampling per interval of the independent re-check.

    Returns:
        The :class:`~robopath.results.PlanResult` (``total_time`` [s], ``feasible``,
        ``binding()``, ``to_json()``, ``to_csv()``, ``show()``...), re-checked independently.

    Raises:
        ConfigError: a bad value, named as in a config file (and every other
            :class:`~robopath.exceptions.InputError`: URDF, joint, unreachable knot...).
        TypeError: a keyword that a Config, a Problem or a result cannot take.

    Example:
        >>> import robopath as rp
        >>> r = rp.plan("configs/example1_bezier.toml", method="slsqp")  # doctest: +SKIP
        >>> round(r.total_time, 3)                                       # doctest: +SKIP
        5.855
    """
    given = {k: v for k, v in locals().items() if k != "source" and v is not None}
    prob, settings = _split(source, given, "plan")
    return _remember(_planner.plan(prob, **settings), prob)


def check(source: Any, intervals: float | Sequence[float] | None = None, /,
          **keys: Any) -> PlanResult:
    """Evaluate every constraint for given knot intervals (``robopath check``).

    Args:
        source: a result of :func:`plan`/:func:`check` (its problem; default intervals: its
            own), a config file, a config dict, a Config or a Problem.
        intervals: the knot intervals [s]: one value for all, or one per interval (required
            unless ``source`` is a result).
        **keys: config keys as for :func:`plan` (user units; ``model=`` included), applied to
            a file or dict source.

    Returns:
        The result; ``feasible`` says whether every limit holds (the independent re-check, no
        stretching); ``violations`` lists the broken ones in user units.

    Raises:
        ConfigError: bad intervals (count, sign, range) or a bad config value.
        TypeError: ``intervals`` missing, or an unknown keyword.
    """
    prob, settings = _split(source, keys, "check")
    if settings:
        raise TypeError(f"check(): {', '.join(sorted(settings))} are optimizer settings; check "
                        "does not optimise")
    if intervals is None:
        if not isinstance(source, PlanResult):
            raise TypeError("check(): give the knot intervals [s] (one value, or one per "
                            "interval)")
        intervals = source.intervals
    h = prob.intervals(_plain(intervals), field="intervals")
    return _remember(_planner.check(prob, h), prob)


def _result_data(result: Any) -> tuple[dict[str, Any], Any]:
    """A result's JSON dict and its robot model (None: rebuilt from the JSON by the outputs)."""
    if isinstance(result, PlanResult):
        found = _PROBLEMS.get(id(result))
        return result.to_dict(), (found.robot if found is not None else None)
    if isinstance(result, (str, Path)):
        from .output.rebuild import load_result

        return load_result(result), None
    if isinstance(result, Mapping):
        return dict(result), None
    raise TypeError(f"expected a PlanResult, a result JSON dict or a result file, got "
                    f"{type(result).__name__}")


def figures(result: Any, kinds: Sequence[str] | str | None = None, *,
            dpi: int = 100) -> dict[str, Any]:
    """A result's figures as matplotlib Figures, the same as the PNGs of :func:`plot`.

    Args:
        result: a :class:`~robopath.results.PlanResult`, a result JSON dict or file.
        kinds: the figures wanted (``"overview"``, a family's name such as ``"velocity"``,
            ``"path"``, ``"arm"``, or a PNG's stem); None: every one.
        dpi: resolution [dots per inch].

    Returns:
        ``{kind: Figure}`` in the order ``plot`` writes them; a figure this result cannot
        have (the torques without a robot model) is absent. The Figures are not registered
        with pyplot: display one as a notebook cell's value, save it with ``savefig``.

    Raises:
        InputError: an unknown kind, or the robot cannot be rebuilt.
    """
    from .output.plots import figures_of

    data, robot = _result_data(result)
    return figures_of(data, robot=robot, dpi=dpi, figures=kinds)


def _figures_with_the_plans_robot(result: PlanResult, kinds: Sequence[str] | None = None,
                                  robot: Any = None, dpi: int = 100,
                                  into: Any = None) -> dict[str, Any]:
    """:meth:`PlanResult.figure`'s renderer: the output layer's, with the robot model of the
    plan that made ``result`` in this process (not rebuilt from the JSON)."""
    from .output import result_figures

    if robot is None:
        found = _PROBLEMS.get(id(result))
        robot = found.robot if found is not None else None
    return result_figures(result, kinds, robot, dpi, into)


register_renderer("figures", _figures_with_the_plans_robot)


def robot_model(urdf: str | Path | None = None, *, scara_dat: str | Path | None = None,
                model: Any = None, geometry: Any = None, joints: Sequence[str] | None = None,
                tip: str | None = None, tip_offset: Sequence[float] | None = None,
                locked: Mapping[str, float] | None = None, payload: float | None = None,
                plane: str | None = None, gravity: Sequence[float] | None = None,
                unit_system: str = "deg", all_joints: bool = False) -> Any:
    """The robot model of an arm, as a config's ``[robot]`` describes it, before any path:
    its planned joints, plane geometry (``robot.geometry``: link lengths, origin, axes), limits,
    forward kinematics and torques (:class:`robopath.robot.RobotModel`).

    Args:
        urdf: the URDF file, or ``"erd:NAME"`` (an example-robot-data robot).
        scara_dat: the thesis's SCARA.DAT instead.
        model: a ``pinocchio.Model`` or ``RobotWrapper`` instead of a file (``geometry``: its
            ``pinocchio.GeometryModel``, as :func:`plan` takes it).
        joints, tip, tip_offset, locked, payload, plane, gravity: the config's ``[robot]`` keys
            (``locked`` in ``unit_system``'s units: deg or rad for revolute joints, m).
        unit_system: ``"deg"`` or ``"si"``.
        all_joints: every movable joint planned by default (as ``curve = "joints"``), and no
            plane required.

    Raises:
        RobopathError: the file cannot be read, or the keys do not fit it (one message).
    """
    keys: dict[str, Any] = {"urdf": urdf, "scara_dat": scara_dat, "model": model,
                            "geometry": geometry,
                            "joints": joints, "tip": tip, "tip_offset": tip_offset,
                            "locked": locked, "payload": payload, "plane": plane,
                            "gravity": gravity}
    keys = _normalise("robot_model", {k: v for k, v in keys.items() if v is not None})
    data = _merge({"unit_system": unit_system,
                   "path": {"points": [[0.0] * 8] if all_joints else [[0.0, 0.0]],
                            "curve": "joints" if all_joints else "bezier"}}, keys)
    return _planner.robot_from_config(config_from_dict(data))[0]


def curve(kind: str, points: Any, order: int = 4) -> Any:
    """A designed curve through or near Cartesian control points (``path.curve``), callable
    on its parameter: ``rp.curve("bezier", pts)(np.linspace(0, 1, 400))`` -> (400, 2) [m].

    Args:
        kind: ``"bezier"``, ``"bspline"``, ``"parabolic"`` or ``"knots"``.
        points: the control points, (m, 2) or (m, 3) [m].
        order: the B-spline's order k.

    Raises:
        CurveError: too few or bad points, an unknown kind.
    """
    from .curves import make_curve

    return make_curve(kind, _plain(points), order=order)


def plot(result: Any, out_dir: str | Path, *, dpi: int = 120) -> list[Path]:
    """Write a result's PNG figures (ROBOPATH's outputs 1-7: joint positions ... tip
    acceleration, the path, the arm's top view, an overview), as ``robopath plot`` does.

    Args:
        result: a :class:`~robopath.results.PlanResult`, a result JSON dict or file.
        out_dir: the folder (created if missing).
        dpi: the figures' resolution [dots per inch].

    Returns:
        The files written.

    Raises:
        OutputError: the folder cannot be written; InputError: the robot cannot be rebuilt.
    """
    from .output.plots import plot_result

    data, robot = _result_data(result)
    return plot_result(data, Path(out_dir), robot=robot, dpi=dpi)


def animate(result: Any, html_path: str | Path | None = None, *, fps: float = 30.0,
            inline: bool = False, height: int = 450, open_browser: bool = False) -> Any:
    """The arm moving along its path on the trajectory's clock (meshcat), as
    ``robopath animate`` does.

    Args:
        result: a :class:`~robopath.results.PlanResult`, a result JSON dict or file.
        html_path: write one self-contained HTML file here (no server); None and not
            ``inline``: serve the animation live on 127.0.0.1 until Ctrl-C.
        fps: frames per second (at most 240, and at most 20000 frames).
        inline: return the page for a Jupyter cell (an ``IPython.display.HTML`` iframe).
        height: the inline view's height [px].
        open_browser: open the file or the live viewer in the default browser.

    Returns:
        The HTML file written; the inline HTML object; None after the live mode.

    Raises:
        ConfigError: a bad ``fps``; InputError: the robot cannot be rebuilt; OutputError: the
            file cannot be written.
    """
    from .output.frame_rate import check_frame_rate

    data, robot = _result_data(result)
    check_frame_rate(fps, data["intervals"])
    from .output import animation

    if inline:
        return animation.inline_html(data, float(fps), robot, height=height)
    return animation.animate_result(data, html=None if html_path is None else Path(html_path),
                                    fps=float(fps), robot=robot, open_browser=open_browser)


def viewer(*, fps: float = 30.0) -> Any:
    """A live MeshCat viewer on ``127.0.0.1`` that stays open: ``v.show(result)`` sends each
    new plan to the same page (``v.url``; in a notebook ``display(v.iframe())`` once), so a
    session loads the viewer once instead of a page per plan
    (:class:`robopath.output.live_viewer.LiveViewer`; ``v.close()`` or the end of the
    process stops it).

    Args:
        fps: frames per second of the animations.
    """
    from .output.frame_rate import check_frame_rate
    from .output.live_viewer import LiveViewer

    check_frame_rate(fps, [1.0])
    return LiveViewer(float(fps), resolve=_result_data)


def _sweep_from_dict(doc: Mapping[str, Any]) -> "Sweep":
    """Validate a sweep given as a dict (the sweep file's keys; paths relative to the current
    folder) with :func:`robopath.sweep.load_sweep`."""
    from .sweep import _PATH_KEYS, load_sweep

    doc = _plain(dict(doc))
    if isinstance(doc.get("base"), str):
        doc["base"] = str(Path(doc["base"]).resolve())
    for axis in doc.get("axis") or []:
        if isinstance(axis, dict) and axis.get("key") in _PATH_KEYS and \
                isinstance(axis.get("values"), list):
            axis["values"] = [str(Path(v).resolve()) if isinstance(v, str) else v
                              for v in axis["values"]]
    import tomli_w

    try:
        text = tomli_w.dumps({str(k): v for k, v in doc.items()})
    except TypeError as err:      # not a TOML value (a set, an object...)
        raise ConfigError(f"a sweep value must be a number, a string, a bool, a list or a "
                          f"table ({err})", None) from None
    with tempfile.TemporaryDirectory(prefix="robopath-sweep-") as folder:
        file = Path(folder) / "sweep.toml"
        file.write_text(text, encoding="utf-8")
        try:
            return load_sweep(file)
        except ConfigError as err:
            message = err.message.replace(str(file), "sweep")
            raise ConfigError(message, err.value, field=err.field) from None


def sweep(source: "str | Path | Mapping[str, Any] | Sweep", out_dir: str | Path | None = None,
          *, engine: str = "local", address: str | None = None, jobs: int | None = None,
          retry_failed: bool = False, quiet: bool = True) -> "SweepReport":
    """Plan every case of a design study (``robopath sweep``; docs/sweep.md).

    Args:
        source: a sweep file (TOML), a dict of the same keys (``base``, ``mode``, ``title``,
            ``axis``: a list of {key, values | range | random}; relative paths to the current
            folder), or a loaded :class:`~robopath.sweep.Sweep`.
        out_dir: the output folder (default for a file: ``<its folder>/<its name>_sweep``;
            required otherwise). A re-run skips the finished cases.
        engine: ``"local"`` (a process pool) or ``"dask"`` (the ``dask`` extra).
        address: a running Dask scheduler, ``tcp://HOST:PORT`` (dask only).
        jobs: worker processes (default: one per core; 1 plans in this process).
        retry_failed: run again the cases that failed before.
        quiet: no progress bar.

    Returns:
        The :class:`~robopath.sweep.SweepReport`: ``rows`` (one dict per case: total_time [s],
        feasible, binding, path_deviation [m], ...), ``files`` (sweep.csv and the figures).

    Raises:
        ConfigError: a bad sweep (naming the axis) or a bad engine, address or jobs.
    """
    from .sweep import Sweep, load_sweep, run_sweep

    if isinstance(source, Sweep):
        study = source
    elif isinstance(source, (str, Path)):
        study = load_sweep(source)
        if out_dir is None:
            path = Path(source)
            out_dir = path.resolve().parent / f"{path.stem}_sweep"
    elif isinstance(source, Mapping):
        study = _sweep_from_dict(source)
    else:
        raise TypeError(f"sweep(): expected a sweep file, a dict or a Sweep, got "
                        f"{type(source).__name__}")
    if out_dir is None:
        raise TypeError("sweep(): give out_dir for a sweep that is not a file")
    return run_sweep(study, Path(out_dir), engine=engine, address=address, jobs=jobs,
                     retry_failed=retry_failed, quiet=quiet)
