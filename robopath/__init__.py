"""robopath: minimum-time trajectories for robot arms along paths.

A rebuild of ROBOPATH (Y. Yildirim, *Optimization of Polynomial Trajectories for Robotic
Manipulators*, Oregon State University, 1989) on Pinocchio, NumPy and SciPy.

The Python API, ``import robopath as rp``. Every value is given in the config's user units,
exactly as a TOML config gives it (m, deg, s, N m, kg, deg/s, deg/s^2, deg/s^3, m/s^2; m and N
for prismatic joints), or in SI with ``unit_system="si"`` (rad, rad/s, ...); SI is used
inside::

    r = rp.plan("configs/example1_bezier.toml")              # a config file
    r = rp.plan(urdf="urdf/scara.urdf", curve="bezier", samples=9,
                points=[[-0.8, 0.5], [-0.45, 0.1], [0.1, 0.8], [0.5, 0.3], [0.8, 0.55]],
                limits={"acceleration": [[-90, 90], [-70, 70]], "jerk": [[-60, 60], [-60, 60]]})
    r.total_time, r.feasible, r.binding()   # T [s], the independent re-check, the limits hit
    r.show()                                # the summary table (an HTML table in a notebook)
    r.to_json(), r.to_csv()                 # the result JSON, the sampled trajectory (CSV)

Entry points:
    plan(source=None, /, **keys)       plan a minimum-time trajectory -> PlanResult
    check(source, intervals)           evaluate given knot intervals [s] -> PlanResult
    problem(source=None, /, **keys)    build the Problem (robot, knots, SI limits) only
    load_config(path)                  read and validate a TOML config -> Config
    config_from_dict(data)             validate a config dict (the TOML's tables) -> Config
    plot(result, out_dir)              write the PNG figures -> [Path]
    figures(result, kinds=None)        the same figures as matplotlib Figures -> {kind: Figure}
                                       (one: ``result.figure(kind)``)
    robot_model(urdf, **robot_keys)    the arm's model before any path (geometry, FK, torques)
    curve(kind, points)                a designed curve, callable on its parameter
    scara_urdf()                       the thesis's SCARA URDF shipped with robopath
    animate(result, html_path)         a self-contained meshcat HTML page -> Path (no path:
                                       the live viewer; ``inline=True``: for a notebook cell)
    viewer()                           a live viewer kept open: ``v.show(result)`` per plan
    sweep(sweep_file_or_dict, out_dir) a design study over config keys -> SweepReport
    compare(config)                    the same path by TOPP-RA (no jerk limit) beside ours
    reference(config)                  the least time along the designed curve itself (an
                                       estimate with its error) -> Reference
    sample_every(result, dt)           the trajectory at a fixed rate (t, q, v, a) for a controller
                                       (``sample``: its deprecated old name)
    Config, Problem, PlanResult        the config (user units), the problem (SI), the result
    RobopathError, InputError, ConfigError, ...   the exceptions (bad input: InputError)

``source`` is a config file (the keywords override its values), a config dict, a Config, a
Problem or a result. The command line: ``robopath --help``. The guide: docs/api.md.

Importing robopath is light (the exceptions only): the pipeline (NumPy, Pinocchio) loads on
the first use of an entry point, and matplotlib and meshcat only in ``plot`` and ``animate``.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import Any

__version__ = "0.1.0"

from .exceptions import (  # noqa: F401
    ConfigError,
    CurveError,
    ElbowError,
    FrameNameError,
    InputError,
    JointNameError,
    KinematicsError,
    NotPlanarError,
    OptimizerError,
    OutputError,
    RobopathError,
    RobopathWarning,
    RobotModelError,
    SingularKnotError,
    UnreachableKnotError,
    URDFError,
)

#: The entry points loaded on first use: name -> the submodule that defines it.
_LAZY = {"plan": "api", "check": "api", "problem": "api", "plot": "api", "animate": "api",
         "load_config": "config", "config_from_dict": "config", "Config": "config",
         "Problem": "planner", "PlanResult": "results", "sample": "sampling",
         "sample_every": "sampling", "figures": "api", "robot_model": "api", "curve": "api",
         "viewer": "api",
         "scara_urdf": "data"}

__all__ = [
    "plan", "check", "problem", "load_config", "config_from_dict", "plot", "animate", "sweep",
    "compare", "reference", "sample_every", "sample", "figures", "viewer", "robot_model",
    "curve", "scara_urdf",
    "Config", "Problem", "PlanResult",
    "RobopathError", "RobopathWarning", "InputError", "ConfigError", "CurveError", "URDFError",
    "RobotModelError", "JointNameError", "FrameNameError", "NotPlanarError", "KinematicsError",
    "UnreachableKnotError", "SingularKnotError", "ElbowError", "OptimizerError", "OutputError",
    "__version__",
]


#: Submodules that are entry points too: calling the module calls this function.
_CALLABLE_MODULES = {"sweep": ("api", "sweep"), "compare": ("compare", "compare"),
                     "reference": ("reference", "reference")}


class _CallableModule(types.ModuleType):
    """A submodule that is an entry point too (``rp.sweep(...)``: :func:`robopath.api.sweep`)."""

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        """Call the entry point of this submodule's name (see :data:`_CALLABLE_MODULES`)."""
        module, function = _CALLABLE_MODULES[self.__name__.rpartition(".")[2]]
        return getattr(importlib.import_module(f".{module}", __name__), function)(*args, **kwargs)


class _Package(types.ModuleType):
    """The ``robopath`` package: the entry points load on first use, and ``rp.sweep`` is both
    the submodule and the entry point.

    A function named ``sweep`` cannot be a package attribute beside the submodule
    ``robopath.sweep`` (importing the submodule rebinds the name, and ``import robopath.sweep
    as m`` would bind the function), so the submodule itself is made callable.
    """

    def __getattr__(self, name: str) -> Any:
        """Load an entry point on first use (as PEP 562), so ``import robopath`` stays light."""
        module = _LAZY.get(name)
        if module is None:
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f".{module}", __name__), name)
        self.__dict__[name] = value
        return value

    def __dir__(self) -> list[str]:
        return sorted(set(self.__dict__) | set(__all__))


def _callable_submodule(name: str) -> property:
    """The package attribute ``name``: the submodule, made callable (imported on first use)."""

    def get(self: types.ModuleType) -> types.ModuleType:
        module = importlib.import_module(f".{name}", __name__)
        if type(module) is types.ModuleType:
            module.__class__ = _CallableModule
        return module

    def set_(self: types.ModuleType, value: Any) -> None:
        # The import system binds the submodule here after importing it; the getter finds it
        # in sys.modules anyway.
        pass

    function = ".".join(_CALLABLE_MODULES[name])
    return property(get, set_, doc=f"The robopath.{name} module; calling it runs "
                                    f"robopath.{function}.")


for _name in _CALLABLE_MODULES:
    setattr(_Package, _name, _callable_submodule(_name))
del _name

sys.modules[__name__].__class__ = _Package
