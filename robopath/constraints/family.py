"""The constraint families (thesis §4.3) and their registry: a new constraint is one module.

A family is one constrained quantity, and its module declares everything about it, on its class:
its name and label, its units per joint kind in user units and in SI (a
:class:`~robopath.units.Dimension`), the shape of its ``[limits]`` entry and how that entry is
parsed and validated (and whether SCARA.DAT or the URDF give it), how a uniform stretch of the
intervals scales it, how it is found on a trajectory (exactly, or by sampling), its rows in the
sparse programme with their derivatives, its CSV columns, its table rows and JSON entry, its
figure, and its equivalent in TOPP-RA. The rest of robopath iterates :func:`families`.

*Exact* families (position, velocity, acceleration, jerk) are polynomials in time per span, so
their extremes are found exactly among a few candidates; *sampled* families (torque, tip
acceleration, ...) have no closed form and are sampled along the trajectory, their worst samples
refined (:class:`~robopath.constraints.ConstraintEvaluator`). Each family module defines one
subclass and registers it with :func:`register`; the package imports every family module it
holds (:mod:`robopath.constraints`), and everything iterates over :func:`families` in table
order (each family's ``order``).

This module imports NumPy and :mod:`robopath.units` only, so that the config reader can take
the families' names and parsers from the registry without loading the pipeline.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Iterator, Sequence

import numpy as np

from .. import units as _units

if TYPE_CHECKING:  # pragma: no cover
    from ..spline import JointSpline, SplineBatch

__all__ = ["Family", "ExactFamily", "SampledFamily", "SpanRows", "Panel", "ByFamily", "register",
           "unregister", "families", "family", "constraint_names", "finite_or_none",
           "LIMIT_KINDS"]

_REGISTRY: dict[str, "Family"] = {}

#: The shapes of a ``[limits]`` entry: ``pairs`` (a [lower, upper] pair per planned joint, or
#: [] for none), ``upper`` (one positive upper bound: the tip's acceleration), ``lower`` (one
#: non-negative lower bound: the clearance).
LIMIT_KINDS = ("pairs", "upper", "lower")


@dataclass(frozen=True)
class Panel:
    """A family's figure in the result's figure set (:mod:`robopath.output`).

    Attributes:
        file: the PNG's name (``joint_velocities.png``).
        title: the quantity in the figure's title, plural (``velocities``).
        output: ROBOPATH's output number (thesis §5.6), the order of the figure set.
        axis: the axis label before the unit (``joint velocity``).
        linear_axis: the label where every joint is prismatic (``joint force``; default:
            ``axis``).
        mixed_axis: the label for revolute and prismatic joints together (default: ``axis``).
        steps: drawn as steps, one value per span (the jerk: constant on each span).
        knots: the knot values are marked on the curve (the position).
        overview: the family has a panel in the overview figure.
        drawing: how output draws it: ``"joints"`` (a panel per joint), ``"tip"`` (one
            curve), or the name of a special drawing output knows (``"clearance"``: with the
            nearest link and obstacle).
    """

    file: str
    title: str
    output: int
    axis: str = ""
    linear_axis: str = ""
    mixed_axis: str = ""
    steps: bool = False
    knots: bool = False
    overview: bool = True
    drawing: str = ""


@dataclass(frozen=True)
class SpanRows:
    """One kind of row of an exact family in the sparse programme: the quantity on one span.

    Every row depends on one span's own variables ``(h_i, P_i, P_i+1, W_i, W_i+1)`` of one
    joint (:func:`robopath.span.local_state`). The programme scales the rows by the limit's
    magnitude and places them.

    Attributes:
        where: a label of the rows (``knot``, ``vertex``, ``root0``...).
        first: the first span with a row of this kind (velocity at the knots: 1, the end
            knots being at rest).
        local: ``(hi, p0, p1, w0, w1) -> (values (r,), derivatives (r, 5))`` [SI].
        hessian: ``(hi, p0, p1, w0, w1) -> (r, 5, 5)`` second derivatives, or None: central
            differences of ``local``'s derivatives.
    """

    where: str
    local: Any
    first: int = 0
    hessian: Any = None

    def hessians(self, hi, p0, p1, w0, w1) -> np.ndarray:
        """The rows' local Hessians (r, 5, 5) [SI]: :attr:`hessian`, else central differences."""
        if self.hessian is not None:
            return self.hessian(hi, p0, p1, w0, w1)
        local = [np.asarray(x, dtype=float) for x in (hi, p0, p1, w0, w1)]
        r = len(local[0])
        H = np.zeros((r, 5, 5))
        for t in range(5):
            step = 1e-6 * np.maximum(np.abs(local[t]), 1e-3 if t == 0 else 1.0)
            up = [x.copy() for x in local]
            down = [x.copy() for x in local]
            up[t] += step
            down[t] -= step
            H[:, :, t] = (self.local(*up)[1] - self.local(*down)[1]) / (2 * step[:, None])
        return 0.5 * (H + H.transpose(0, 2, 1))


class Family:
    """A constrained quantity: every member below is declared by each family's class.

    Attributes:
        name: the name in configs, tables and result JSON (``"velocity"``).
        order: its place in tables, CSV columns and the figure set (:func:`families` sorts
            by it; the joint quantities 10-50, the tip's from 60).
        label: the name in words (``"tip acceleration"``).
        dimension: its units per joint kind, user and SI (:mod:`robopath.units`).
        per_joint: one value per planned joint (else one scalar for the tip).
        sampled: found by sampling (torque, tip acceleration) rather than exactly.
        two_sided: both the minimum and the maximum matter (a magnitude: the maximum only).
        time_power: stretching every interval by ``s`` divides the quantity by
            ``s ** time_power`` (velocity 1, acceleration 2, jerk 3; 0: a stretch leaves it
            as it is, the position); None: no such law. Torque follows it (2) only without
            gravity: a user of it verifies the stretch it predicts
            (:func:`robopath.optimize.common.stretch_estimate`).
        limit_kind: the shape of its ``[limits]`` entry (:data:`LIMIT_KINDS`).
        must_allow_zero: a ``pairs`` limit must contain zero (a trajectory starts at rest).
        scara_dat: SCARA.DAT (thesis §5.6) gives this limit.
        from_urdf: ``limits.from_urdf = true`` fills it from the URDF.
        default_lower: the lower limit of a ``lower`` entry when not given (clearance: 0).
        toppra: the name of its equivalent constraint in TOPP-RA, or None (``compare``).
        csv: it has CSV columns (sampled along the trajectory).
        plot: its figure, or None.
        optimiser_margin: the optimisers hold the quantity this far inside a lower limit
            [its SI unit] (clearance: the certified re-check is exact to a tolerance only).
        margin_scale: the least scale its margins are measured in [its SI unit].
        refine_within: refine its sampled extremes within this of the limit [its SI unit].
        reported_unlimited: evaluated and reported even where not limited (the joint
            quantities, torque, tip acceleration); else only where limited.
        magnitudes: the least and the largest magnitude of a non-zero limit, in user units,
            per joint kind (``"deg"``: revolute, ``"m"``: prismatic; ``"*"``: a tip quantity):
            physical values only (a velocity limit of 1e-12 deg/s would ask for 1e14 s, one of
            1e308 for intervals below any clock's). None: no range.
        screened: the sparse optimiser may leave its rows that are far from their limits at
            a start close to the optimum out of the programme it solves, checking them at its
            result (:func:`robopath.optimize.ipopt.solve_screened`): its value there predicts
            its value at the optimum. Not the jerk, the highest derivative, which an optimum
            switches between its limits over many spans where a start is smooth.
    """

    name: ClassVar[str]
    order: ClassVar[int] = 100
    label: ClassVar[str] = ""
    dimension: ClassVar[_units.Dimension]
    per_joint: ClassVar[bool] = True
    sampled: ClassVar[bool] = False
    two_sided: ClassVar[bool] = True
    time_power: ClassVar[int | None] = None
    limit_kind: ClassVar[str] = "pairs"
    must_allow_zero: ClassVar[bool] = False
    scara_dat: ClassVar[bool] = False
    from_urdf: ClassVar[bool] = False
    default_lower: ClassVar[float | None] = None
    toppra: ClassVar[str | None] = None
    csv: ClassVar[bool] = True
    plot: ClassVar[Panel | None] = None
    optimiser_margin: ClassVar[float] = 0.0
    margin_scale: ClassVar[float] = 0.0
    refine_within: ClassVar[float] = 0.0
    reported_unlimited: ClassVar[bool] = True
    magnitudes: ClassVar[dict[str, tuple[float, float]] | None] = None
    screened: ClassVar[bool] = True

    # ------------------------------------------------------------------ units
    def unit(self, joint_units: str = "deg", system: str = "user") -> str:
        """The unit for a joint of kind ``"deg"`` or ``"m"`` (a tip quantity: its one unit)."""
        return self.dimension.unit(joint_units, system)

    def to_user(self, values: Any, joint_units: Sequence[str] | str = "deg",
                system: str = "user") -> np.ndarray:
        """SI values to ``system`` (per column for a sequence of joint kinds)."""
        return _units.to_user(values, self.name, joint_units, system)

    def display_label(self, joint_name: str | None = None, joint_units: str = "deg",
                      system: str = "user") -> str:
        """The row label of tables and violations: ``velocity joint1 [deg/s]``."""
        who = self.label if joint_name is None else f"{self.name} {joint_name}"
        return f"{who} [{self.unit(joint_units, system)}]"

    # ------------------------------------------------------------------ limits
    def limit_problem(self, lower: float | None, upper: float | None,
                      joint_unit: str | None = None, system: str = "user") -> str | None:
        """What makes a limit impossible or unphysical, in the words every source prints after
        its location (a config key, a SCARA.DAT line, a URDF joint); None if it is sound.

        Args:
            lower, upper: the limit in user units (None: that side not limited; a tip
                quantity's magnitude is ``upper``, the clearance's ``lower``).
            joint_unit: ``"deg"`` or ``"m"`` (the joint's kind): the magnitudes are checked
                against :attr:`magnitudes` (None: not checked).
            system: the unit system of ``lower`` and ``upper`` (``"user"`` or ``"si"``); the
                message speaks it.
        """
        what = f"{'an' if self.label[:1] in 'aeiou' else 'a'} {self.label} limit"
        if lower is not None and upper is not None and not lower < upper:
            return f"lower {lower:g} must be below upper {upper:g}"
        if self.must_allow_zero and not ((lower is None or lower < 0) and
                                         (upper is None or upper > 0)):
            shown = ", ".join("none" if v is None else f"{v:g}" for v in (lower, upper))
            return (f"{what} must allow zero (lower < 0 < upper): got [{shown}]; "
                    "the arm is at rest where the path starts and ends, so no timing meets it")
        if self.limit_kind == "upper" and upper is not None and upper <= 0:
            return f"{what} must be > 0: got {upper:g}; no motion meets it"
        if self.limit_kind == "lower" and lower is not None and lower < 0:
            return f"{what} must be >= 0: got {lower:g}"
        ranges = self.magnitudes or {}
        key = "*" if not self.per_joint else joint_unit
        if key not in ranges:
            return None
        factor = self.dimension.scale(joint_unit or "deg", system) / \
            self.dimension.scale(joint_unit or "deg")          # user units to ``system``
        floor, ceiling = (factor * x for x in ranges[key])
        unit = self.unit(joint_unit or "deg", system)
        for v in (lower, upper):
            if v is None or v == 0.0:
                continue
            if abs(v) < floor or abs(v) > ceiling:
                side = "below the floor" if abs(v) < floor else "above the ceiling"
                return (f"{what} of {v:g} {unit} is {side} of physical values (robopath takes "
                        f"magnitudes from {floor:g} to {ceiling:g} {unit})")
        return None

    def parse_limit(self, reader: Any, field: str, value: Any) -> Any:
        """Validate a ``[limits]`` entry in user units (the config's reader reports errors).

        Returns:
            A list of ``(lower, upper)`` or None per joint, or one number.
        """
        if self.limit_kind == "pairs":
            return reader.joint_limits(field, value, family=self)
        number = reader.number(field, value)
        problem = self.limit_problem(None, number) if self.limit_kind == "upper" else \
            self.limit_problem(number, None)
        if problem:
            raise reader.fail(field, problem, number)
        return number

    def si_limit(self, value: Any, joint_units: Sequence[str], system: str = "user") -> Any:
        """A parsed ``[limits]`` entry (in ``system``: the thesis's units, or ``"si"``) as the
        SI entry of :class:`Limits`."""
        if value is None:
            return None
        if self.limit_kind != "pairs":     # a tip quantity: one unit whatever the joints
            return float(_units.to_si(float(value), self.name, "*", system))
        return tuple(None if p is None else tuple(
            float(v) for v in _units.to_si(np.asarray(p, dtype=float), self.name, u, system))
            for p, u in zip(value, joint_units))

    def check_limit(self, value: Any) -> Any:
        """Validate and normalise an SI entry of :class:`Limits` (``ValueError`` if bad)."""
        if self.limit_kind != "pairs":
            if value is None:
                return None
            value = float(value)
            if math.isnan(value):
                raise ValueError(f"limits.{self.name}: {value} is not a number")
            return value
        if value is None:
            return ()
        out = tuple(None if b is None else (float(b[0]), float(b[1])) for b in value)
        for b in out:
            if b is not None and not (np.isfinite(b[0]) and np.isfinite(b[1]) and b[0] < b[1]):
                raise ValueError(f"limits.{self.name}: {b} is not a finite [lower, upper] pair "
                                 "with lower < upper")
        return out

    def default_limit(self) -> Any:
        """The SI entry when not limited."""
        return () if self.limit_kind == "pairs" else None

    def bounds(self, limits: Any, n_joints: int) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper limits per column [SI], -inf / +inf where unconstrained."""
        value = limits.get(self.name)
        if self.limit_kind == "pairs":
            return limits.bounds_arrays(self.name, n_joints)
        if self.limit_kind == "upper":
            return np.array([-np.inf]), np.array([np.inf if value is None else float(value)])
        low = self.default_lower if value is None else float(value)
        return np.array([-np.inf if low is None else low]), np.array([np.inf])

    def limited(self, limits: Any) -> bool:
        """Whether ``limits`` constrain this family (a ``lower`` entry always is)."""
        value = limits.get(self.name)
        if self.limit_kind == "pairs":
            return value is not None and any(b is not None for b in value)
        return value is not None or self.default_lower is not None

    def width(self, n_joints: int) -> int:
        """Number of columns: one per joint, or 1 for a tip quantity."""
        return n_joints if self.per_joint else 1

    # ------------------------------------------------------------------ the trajectory
    def sample(self, spline: "JointSpline", t: np.ndarray, state: tuple, robot: Any
               ) -> np.ndarray | None:
        """The quantity at the times ``t``, (k, width) [SI], or None (not available here)."""
        raise NotImplementedError

    # ------------------------------------------------------------------ reports
    def csv_columns(self, joint_names: Sequence[str], joint_units: Sequence[str],
                    system: str = "user") -> list[str]:
        """The CSV column names: ``<joint>_<name>_<unit>`` per joint, or ``<name>_<unit>``."""
        if not self.per_joint:
            return [f"{self.name}_{_units.csv_unit(self.name, 'deg', system)}"]
        return [f"{n}_{self.name}_{_units.csv_unit(self.name, u, system)}"
                for n, u in zip(joint_names, joint_units)]

    def json_entry(self, v: Any, joint_units: Sequence[str],
                   system: str = "user") -> dict[str, Any]:
        """The result JSON's ``constraints[name]`` entry from its values (user units; the
        summary table's in ``system``)."""
        if not self.per_joint:
            def u(x: float) -> float:
                return float(self.to_user(x, "*", system))

            entry: dict[str, Any] = {"max": u(v.max[0]),
                                     "upper": finite_or_none(u(v.upper[0]))}
            if self.two_sided and v.min is not None:
                entry = {"min": u(v.min[0]), **entry,
                         "lower": finite_or_none(u(v.lower[0]))}
            return entry

        def f(x: float, j: int) -> float | None:
            # 12 significant digits: the limits come back from radians without binary noise
            # (239.99999999999997 -> 240.0); far below any physical precision.
            if not math.isfinite(x):
                return None
            return float(f"{float(self.to_user(x, joint_units[j], system)):.12g}")

        return {key: [f(x, j) for j, x in enumerate(getattr(v, key))]
                for key in ("min", "max", "lower", "upper")}

    def table_rows(self, entry: dict[str, Any], v: Any, joint_names: Sequence[str],
                   joint_units: Sequence[str], system: str = "user"
                   ) -> list[tuple[str, Any, Any, Any, Any, int]]:
        """The summary table's rows: ``(label, min, max, lower, upper, digits)`` in ``system``.

        Args:
            entry: the family's JSON entry in ``system`` (:meth:`json_entry`).
            v: its :class:`~robopath.constraints.ConstraintValues`.
            joint_names, joint_units: the planned joints' names and kinds.
            system: the unit system (``"user"``: the thesis's; ``"si"``).
        """
        if not self.per_joint:
            return [(self.display_label(system=system), entry.get("min"), entry.get("max"),
                     entry.get("lower"), entry.get("upper"), 3)]
        # Radians need two more decimals than degrees for the same resolution (1e-5 rad is
        # 6e-4 deg).
        return [(self.display_label(joint_names[j], joint_units[j], system), entry["min"][j],
                 entry["max"][j], entry["lower"][j], entry["upper"][j],
                 5 if system == "si" and self.dimension.angular and joint_units[j] != "m"
                 else 3)
                for j in range(len(entry["max"]))]

    def binding_name(self, joint_name: str | None) -> str:
        """How :meth:`PlanResult.binding` names a column (``acceleration joint2``)."""
        return self.name if not self.per_joint or joint_name is None else \
            f"{self.name} {joint_name}"

    def violation_lines(self, v: Any, joint_names: Sequence[str],
                        joint_units: Sequence[str], system: str = "user") -> list[str]:
        """One line per violated limit in ``system``'s units (``velocity of joint1: max ... >
        ...``; the thesis's units by default)."""
        out = []
        n = len(v.max)
        for j in range(n):
            if not self.per_joint:
                label, u = self.label, self.unit("*", system)
                conv = (lambda x: float(self.to_user(x, "*", system)))
            else:
                label = f"{self.name} of {joint_names[j]}"
                u = self.unit(joint_units[j], system)
                conv = (lambda x, uu=joint_units[j]: float(self.to_user(x, uu, system)))
            if v.max[j] > v.upper[j]:
                t = "" if v.t_max is None else f" at t = {v.t_max[j]:.4g} s"
                out.append(f"{label}: max {conv(v.max[j]):.6g} {u} > upper limit "
                           f"{conv(v.upper[j]):.6g} {u}{t}")
            if v.min is not None and v.min[j] < v.lower[j]:
                t = "" if v.t_min is None else f" at t = {v.t_min[j]:.4g} s"
                out.append(f"{label}: min {conv(v.min[j]):.6g} {u} < lower limit "
                           f"{conv(v.lower[j]):.6g} {u}{t}{self.violation_detail(v)}")
        return out

    def violation_detail(self, v: Any) -> str:
        """Words added to a violated lower limit's line (clearance: which link and obstacle)."""
        return ""

    def json_extra(self, v: Any) -> dict[str, Any] | None:
        """A top-level entry of the result JSON under the family's name beside its
        ``constraints`` entry (clearance: the certified minimum, where and what), or None."""
        return None


def finite_or_none(x: float) -> float | None:
    """``x`` as a float, or None where it is not finite (JSON's null for an absent limit)."""
    return float(x) if math.isfinite(x) else None


class ExactFamily(Family):
    """A joint quantity that is a polynomial in time on each span of the spline.

    Attributes:
        derivative_order: the quantity is this time derivative of the joint position.
        batch_bound: :meth:`batch_extremes` gives an outer bound, not the extremes: where the
            bound alone reaches a limit the evaluator takes the exact candidates.
        knot_bounds: in the sparse programme the quantity's limits bound the knot
            accelerations ``W`` themselves (its extremes are the knot values: acceleration).
    """

    derivative_order: ClassVar[int] = 0
    batch_bound: ClassVar[bool] = False
    knot_bounds: ClassVar[bool] = False

    def candidates(self, sp: "JointSpline") -> tuple[np.ndarray, np.ndarray]:
        """Every candidate extreme with its time: ``(values (k, J), times (k, J))`` [SI, s]."""
        raise NotImplementedError

    def smooth(self, sp: "JointSpline") -> np.ndarray:
        """Candidate values (k, J) that move smoothly with the intervals (for gradients)."""
        raise NotImplementedError

    def batch_extremes(self, batch: "SplineBatch") -> tuple[np.ndarray, np.ndarray]:
        """Minima and maxima (B, J) over many sets of intervals at once (the optimisers' hot
        path, :meth:`ConstraintEvaluator.violation_batch`). The default fits each set's spline
        and takes :meth:`candidates`; a family with a batched closed form overrides it."""
        lows, highs = [], []
        for b in range(batch.size):
            cand = self.candidates(batch.spline(b))[0]
            lows.append(cand.min(axis=0))
            highs.append(cand.max(axis=0))
        return np.stack(lows), np.stack(highs)

    def sparse_rows(self) -> list[SpanRows]:
        """The family's rows in the sparse programme (none: the programme cannot hold it)."""
        return []

    def sample(self, spline, t, state, robot):
        return spline(t, self.derivative_order)


class SampledFamily(Family):
    """A quantity sampled along the trajectory from the robot model.

    Attributes:
        second_order: the joint-state blocks the quantity is nonlinear in ("q", "v", "a"):
            the sparse optimiser's Hessian differences its derivatives along these only.
        derivative_method: how :meth:`derivatives` differentiates (reported by the sparse
            optimiser).
        report_method: the ``tip_method`` of the values written to CSV and plots
            (``"pinocchio"``: the reference; ``"closed-form"``: the 2R formula where it exists).
    """

    sampled: ClassVar[bool] = True
    report_method: ClassVar[str] = "pinocchio"
    second_order: ClassVar[tuple[str, ...]] = ("q", "v", "a")
    derivative_method: ClassVar[str] = "central differences of the model"

    def columns(self, robot, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                tip_method: str) -> np.ndarray:
        """The quantity at samples of the joint state, (k, c) [SI]."""
        raise NotImplementedError

    def sample(self, spline, t, state, robot):
        if robot is None:
            return None
        return self.columns(robot, *state, self.report_method)

    def derivative_note(self, robot, tip_method: str) -> str:
        """How :meth:`derivatives` differentiates for ``robot`` (reported with the result)."""
        return self.derivative_method

    def derivatives(self, robot, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                    tip_method: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Partial derivatives of :meth:`columns` with respect to the joint state.

        The default is central differences of :meth:`columns` (one batched call; the joint
        state's chain rule to the intervals is exact, see :mod:`robopath.optimize.programme`);
        a family with an analytic form overrides it (torque: Pinocchio's RNEA derivatives).

        Args:
            robot: the robot model.
            q, v, a: joint positions, velocities and accelerations, (k, J) [SI].
            tip_method: as for :meth:`columns`.

        Returns:
            ``(d/dq, d/dv, d/da)``, each (k, c, J) [the quantity's units per joint unit].
        """
        q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a))
        k, J = q.shape
        state = [q, v, a]
        out = []
        for which in range(3):
            steps = 1e-6 * np.maximum(1.0, np.abs(state[which]))          # (k, J)
            blocks = [[], [], []]
            for sign in (1.0, -1.0):
                for j in range(J):
                    for i in range(3):
                        x = state[i]
                        if i == which:
                            x = x.copy()
                            x[:, j] += sign * steps[:, j]
                        blocks[i].append(x)
            vals = self.columns(robot, *(np.concatenate(b) for b in blocks), tip_method)
            c = vals.shape[1]
            vals = vals.reshape(2, J, k, c)
            d = (vals[0] - vals[1]) / (2 * steps.T[:, :, None])            # (J, k, c)
            out.append(d.transpose(1, 2, 0))
        return out[0], out[1], out[2]

    def active(self, robot, limits) -> bool:
        """Whether this family applies to ``robot`` under ``limits``: always where it is
        :attr:`reported_unlimited` (torque, tip acceleration), else where limited (an
        unlimited tip speed or power would cost every evaluation and mean nothing)."""
        return self.reported_unlimited or self.limited(limits)

    def certified(self, evaluator, sp: "JointSpline"):
        """A certified replacement of the sampled extremes for the re-check, or None (keep the
        refined samples)."""
        return None


class ByFamily(Mapping):
    """A mapping from constraint family names to entries, read as items or attributes
    (``limits.velocity``): the base of the SI :class:`~robopath.constraints.Limits` and of the
    config's :class:`~robopath.config.LimitsConfig`. The entries live in ``_values``."""

    _values: dict[str, Any]

    def __getitem__(self, name: str) -> Any:
        return self._values[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no entry {name!r}") from None

    def _unknown(self, name: str) -> TypeError:
        return TypeError(f"limits: no constraint family {name!r} (known: "
                         f"{', '.join(f.name for f in families())})")


def register(cls: type[Family]) -> type[Family]:
    """Class decorator: add a family to the registry, with its units."""
    if not cls.label:
        cls.label = cls.name.replace("_", " ")
    if cls.limit_kind not in LIMIT_KINDS:
        raise ValueError(f"{cls.__name__}.limit_kind: {cls.limit_kind!r} is not one of "
                         f"{LIMIT_KINDS}")
    _units.register_quantity(cls.name, cls.dimension)
    _REGISTRY[cls.name] = cls()
    return cls


def unregister(name: str) -> None:
    """Remove family ``name`` from the registry (a family a test defined), with its units."""
    _REGISTRY.pop(name, None)
    _units.unregister_quantity(name)


def families() -> list[Family]:
    """Every registered family, in table order (by :attr:`Family.order`, then name)."""
    return sorted(_REGISTRY.values(), key=lambda f: (f.order, f.name))


def family(name: str) -> Family:
    """The registered family ``name``."""
    return _REGISTRY[name]


def constraint_names() -> tuple[str, ...]:
    """The registered families' names, in table order."""
    return tuple(f.name for f in families())
