"""The sparse optimiser: its programme's derivatives, the 2R closed form, IPOPT and ``auto``.

Every reference is computed here, independently of the code under test's own derivatives:

1. the Jacobian of :meth:`SparseTiming.evaluate` against central differences of its own row
   values, per row kind (spline equations, position, velocity, jerk, and the sampled torque,
   tip acceleration, tip speed and clearance), at random points off the spline manifold, with
   and without payload, clamped and at rest;
2. the Hessian of ``lam^T g`` against central differences of ``J(x)^T lam``, per row kind;
3. :meth:`SparseTiming.reduced`: the rows as functions of the intervals alone (the spline refitted
   through :meth:`SparseTiming.point`) against central differences in ``h``;
4. the identified 2R closed form against Pinocchio's RNEA and ``computeRNEADerivatives`` (SCARA
   with payload, vertical arms with gravity in the plane, opposite axes), its absence on a 3R arm,
   and the finite-difference fallback on a model with a mimic joint;
5. ``plan(method="ipopt")`` against SLSQP, ``auto``'s choice, rest boundaries and clearance;
6. an interrupted IPOPT run: the KeyboardInterrupt propagates at once with the best feasible
   intervals, the solver stops without flooding stderr, and the process exits cleanly.
"""

from __future__ import annotations

import copy
import math
import signal
import subprocess
import sys
import textwrap
import threading
import time
import tomllib

import numpy as np
import pytest
from scipy import sparse

from conftest import CONFIGS, ROOT, URDF
from robopath.config import config_from_dict
from robopath.constraints.family import family
from robopath.optimize.programme import SparseTiming
from robopath.interrupt import run_interruptible
from robopath.optimize import auto
from robopath.planner import build_problem, check, plan
from robopath.robot import RobotModel

# The fixture of tests/test_obstacles.py: a box whose near face is 2 cm beyond Example 1's
# curve where the unconstrained optimum's tip bulges most.
_CP = np.array([-0.75121496, 0.45299198])
_NORMAL = np.array([-0.62526426, -0.7804131])
_FIX_XY = _CP + _NORMAL * (0.0275 + 0.02)
FIXTURE = {"shape": "box", "size": [0.04, 0.06, 0.1],
           "position": [float(_FIX_XY[0]), float(_FIX_XY[1]), -0.07],
           "rpy": [0.0, 0.0, math.degrees(math.atan2(_NORMAL[1], _NORMAL[0]))],
           "name": "fixture"}

TIP_SPEED = 0.6        # [m/s]: a finite limit, so that the tip-speed rows exist


def example1(samples=9, payload=0.0, boundary="clamped", tip_speed=None, obstacles=None,
             clearance=None) -> dict:
    data = tomllib.loads((CONFIGS / "example1_bezier.toml").read_text())
    data["robot"]["urdf"] = str(URDF)
    data["robot"]["payload"] = payload
    data["path"]["samples"] = samples
    data["path"]["boundary"] = boundary
    if tip_speed is not None:
        data["limits"]["tip_speed"] = tip_speed
    if obstacles:
        data["obstacles"] = copy.deepcopy(obstacles)
    if clearance is not None:
        data["limits"]["clearance"] = clearance
    return data


def problem_of(**kw):
    return build_problem(config_from_dict(example1(**kw)))


# ============================================================================================
# 1-3. The programme's derivatives

KINDS = ["spline", "position", "velocity", "jerk", "sampled:torque", "sampled:tip_acceleration",
         "sampled:tip_speed", "sampled:clearance"]
CASES = [("clamped", 0.0), ("clamped", 2.5), ("rest", 0.0), ("rest", 2.5)]
FD_STEP = 1e-6          # central differences of the row values (relative to max(1, |x|))
HESS_STEP = 1e-5        # central differences of J^T lam


def row_kinds(nlp: SparseTiming) -> np.ndarray:
    kinds = np.empty(nlp.ng, dtype=object)
    for b in nlp.blocks:
        if b["kind"] == "exact":      # an exact family's rows: named by the family
            kinds[b["rows"]] = b["family"].name
        else:
            kinds[b["rows"]] = b["kind"] + (":" + b["family"].name if "family" in b else "")
    return kinds


def dense_hessian(nlp: SparseTiming, x: np.ndarray, lam: np.ndarray) -> np.ndarray:
    vals = nlp.hessian(x, lam)
    upper = sparse.csc_matrix((vals, (nlp.hess_rows, nlp.hess_cols)),
                              shape=(nlp.nx, nlp.nx)).toarray()
    assert np.all(np.tril(upper, -1) == 0)           # the upper triangle only
    return upper + np.triu(upper, 1).T


def mixed_error(a: np.ndarray, ref: np.ndarray) -> float:
    """The largest ``|a - ref| / max(1, |ref|)`` (relative where |ref| > 1, else absolute);
    the rows are scaled by their limits, so that entries are O(1)."""
    if a.size == 0:
        return 0.0
    return float(np.max(np.abs(a - ref) / np.maximum(1.0, np.abs(ref))))


def tighten_gjk(model, tolerance=1e-12) -> None:
    for req in model.gdata.distanceRequests:
        req.gjk_tolerance = tolerance


class Case:
    """A programme at a random point off the spline manifold, with central differences."""

    def __init__(self, boundary: str, payload: float, seed: int = 5) -> None:
        self.problem = problem_of(samples=5, payload=payload, boundary=boundary,
                                  tip_speed=TIP_SPEED, obstacles=[FIXTURE], clearance=0.01)
        # The distances to 1e-12 m (hpp-fcl's default GJK tolerance, 1e-6, leaves them ~1e-7 m
        # off: test_clearance_distances_can_be_differenced), so that differences of them
        # check the sparse programme's chain rule, not the distance solver's noise.
        tighten_gjk(self.problem.robot.clearance_model)
        self.nlp = nlp = SparseTiming(self.problem.evaluator())
        self.kinds = row_kinds(nlp)
        rng = np.random.default_rng(seed)
        self.h = self.problem.intervals(7.0) * rng.uniform(0.3, 0.6, nlp.m)
        x = nlp.point(self.h)
        free = nlp.lbx != nlp.ubx
        # Off the manifold: noise on every free variable (h, W, the virtual knots at rest).
        x = x + free * rng.normal(0.0, 1e-2, nlp.nx) * np.maximum(np.abs(x), 0.1)
        x[:nlp.m] = np.maximum(x[:nlp.m], 0.5)
        self.x = x
        # IPOPT holds the fixed variables (the knots' positions, the accelerations at rest)
        # at their bounds: the derivatives compared are those in the free ones.
        self.free = free
        self.g, _ = nlp.evaluate(x)
        self.J = nlp.jacobian(x).toarray()
        self.Jfd = np.zeros_like(self.J)
        for k in range(nlp.nx):
            d = FD_STEP * max(1.0, abs(x[k]))
            xp, xm = x.copy(), x.copy()
            xp[k] += d
            xm[k] -= d
            self.Jfd[:, k] = (nlp.evaluate(xp)[0] - nlp.evaluate(xm)[0]) / (2 * d)
        # dJ/dx_k for every free k (ng, nx, nx), for the Hessian checks: central differences
        # at two steps, extrapolated (Richardson: truncation error O(d^4), so that a step
        # large enough for the differenced families' noise stays accurate for the others).
        def central(k, d):
            xp, xm = x.copy(), x.copy()
            xp[k] += d
            xm[k] -= d
            return (nlp.jacobian(xp).toarray() - nlp.jacobian(xm).toarray()) / (2 * d)

        self.dJ = np.zeros((nlp.ng, nlp.nx, nlp.nx))
        for k in np.flatnonzero(free):
            d = HESS_STEP * max(1.0, abs(x[k]))
            self.dJ[:, :, k] = (4 * central(k, d / 2) - central(k, d)) / 3


_CASES: dict = {}


def case(boundary: str, payload: float) -> Case:
    key = (boundary, payload)
    if key not in _CASES:
        _CASES[key] = Case(boundary, payload)
    return _CASES[key]


@pytest.mark.parametrize("boundary,payload", CASES)
def test_every_row_kind_is_present_and_off_the_manifold(boundary, payload):
    c = case(boundary, payload)
    nlp = c.nlp
    assert sorted(set(c.kinds)) == sorted(KINDS)
    assert list(c.kinds[:nlp.n_eq]) == ["spline"] * nlp.n_eq
    # The point really is off the spline manifold (the spline rows' residuals are not zero) and
    # the structure is the sparse one: the Jacobian's nonzeros lie on (rows, cols).
    assert np.abs(c.g[:nlp.n_eq]).max() > 1e-3
    outside = np.ones_like(c.Jfd, dtype=bool)
    outside[nlp.rows, nlp.cols] = False
    assert np.abs(c.Jfd[outside]).max(initial=0.0) < 1e-8      # rounding only
    assert np.abs(c.Jfd[~outside]).max() > 1.0
    if boundary == "rest":
        assert nlp.m == c.problem.n_intervals == 6
        assert np.all(nlp.lbx[nlp.iW[[0, -1]]] == 0) and np.all(nlp.ubx[nlp.iW[[0, -1]]] == 0)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("boundary,payload", CASES)
def test_jacobian_matches_central_differences(boundary, payload, kind):
    c = case(boundary, payload)
    rows = c.kinds == kind
    assert rows.any()
    err = mixed_error(c.J[rows][:, c.free], c.Jfd[rows][:, c.free])
    print(f"jacobian {boundary} payload={payload} {kind}: {err:.2e} "
          f"(max |J| {np.abs(c.Jfd[rows]).max():.3g})")
    assert np.abs(c.Jfd[rows]).max() > 1e-3                 # a real derivative is compared
    assert err < 1e-6, err


@pytest.mark.parametrize("boundary,payload", [("clamped", 0.0), ("rest", 0.0)])
def test_position_rows_are_continuous_as_a_knot_acceleration_changes_sign(boundary, payload):
    """Each position row follows one root of the span's velocity: the rows must not swap
    roots when the span's starting acceleration (the velocity's linear coefficient) crosses
    zero, which the optimiser's iterates do at every inflection of a joint."""
    c = case(boundary, payload)
    nlp = c.nlp
    rows = c.kinds == "position"
    jumps = []
    # At rest the end spans start (end) with W = 0 fixed: where the other knot's W is zero too,
    # the span's velocity is constant and its rows sit at a span end either way (a knot
    # position, bounded by the variables' bounds): not compared.
    inner = range(2, nlp.N - 2) if nlp.rest else range(1, nlp.N - 1)
    for k in inner:
        for j in range(nlp.J):
            col = nlp.iW[k, j]
            if nlp.lbx[col] == nlp.ubx[col]:
                continue
            lo, up = c.x.copy(), c.x.copy()
            lo[col], up[col] = -1e-10, 1e-10
            jumps.append(np.abs(nlp.evaluate(up)[0] - nlp.evaluate(lo)[0])[rows].max())
    print(f"position rows' largest change as W crosses 0 ({boundary}): {max(jumps):.2e}")
    assert len(jumps) >= 4
    assert max(jumps) < 1e-6         # the rows' derivatives (< 200) times the 2e-10 step


# Exact second derivatives for the spline equations and the joint rows; forward differences of
# the exact gradients (and, for tip speed and clearance, differences of differences) for the
# sampled rows.
NORMS = ("sampled:tip_acceleration", "sampled:tip_speed")
HESS_TOLERANCE = {"spline": 1e-6, "jerk": 1e-6, "position": 1e-6, "velocity": 1e-6,
                  "sampled:torque": 1e-4, "sampled:tip_acceleration": 1e-3,
                  "sampled:tip_speed": 1e-3, "sampled:clearance": 1e-3}


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("boundary,payload", CASES)
def test_hessian_matches_differences_of_the_jacobian(boundary, payload, kind):
    c = case(boundary, payload)
    rng = np.random.default_rng(11)
    rows = c.kinds == kind
    if kind in NORMS:
        # A magnitude's curvature grows as 1 / |x| towards zero (at rest, the ends): the rows
        # that matter are those near their limits.
        rows &= c.g > 0.1 * c.g[rows].max()
    assert rows.sum() >= 5
    lam = np.where(rows, rng.normal(size=c.nlp.ng), 0.0)
    H = dense_hessian(c.nlp, c.x, lam)
    Hfd = np.einsum("r,rij->ij", lam, c.dJ)
    Hfd = 0.5 * (Hfd + Hfd.T)
    free = np.ix_(c.free, c.free)
    H, Hfd = H[free], Hfd[free]
    scale = np.abs(Hfd).max()
    err = float(np.abs(H - Hfd).max() / scale)
    print(f"hessian {boundary} payload={payload} {kind}: {err:.2e} (max |H| {scale:.3g})")
    assert scale > 1e-3
    assert err < HESS_TOLERANCE[kind], err


def test_clearance_distances_can_be_differenced():
    """The clearance model's distances are exact enough to difference (GJK tolerance 1e-12):
    independent of the query order, and their differences unchanged by a tighter GJK."""
    problem = problem_of(samples=9, obstacles=[FIXTURE], clearance=0.01)
    robot, fam = problem.robot, family("clearance")
    rng = np.random.default_rng(4)
    q = problem.joint_knots[[0, 1, 2]].repeat(10, axis=0) + rng.normal(0.0, 0.05, (30, 2))
    zero = np.zeros_like(q)
    d_default = robot.clearance_model.distances(q)
    one_by_one = np.array([robot.clearance_model.distances(q[i:i + 1])[0]
                           for i in range(len(q))])
    dq_default = fam.derivatives(robot, q, zero, zero, "closed-form")[0][:, 0]
    tighten_gjk(robot.clearance_model)
    dq = fam.derivatives(robot, q, zero, zero, "closed-form")[0][:, 0]
    err = np.abs(dq_default - dq).max() / np.abs(dq).max()
    print(f"clearance derivative with the default GJK tolerance: {err:.2e} relative; "
          f"distances query-order dependent by {np.abs(d_default - one_by_one).max():.1e} m")
    assert np.abs(d_default - one_by_one).max() < 1e-10
    assert err < 1e-4


@pytest.mark.parametrize("boundary,payload", [("clamped", 2.5), ("rest", 0.0)])
def test_reduced_derivative_is_the_total_derivative_in_the_intervals(boundary, payload):
    c = case(boundary, payload)
    nlp, h = c.nlp, c.h
    vals, jac = nlp.reduced(h)
    x = nlp.point(h)
    g, _ = nlp.evaluate(x)
    np.testing.assert_allclose(g[:nlp.n_eq], 0.0, atol=1e-9)            # on the manifold
    np.testing.assert_array_equal(vals, np.concatenate([g[nlp.n_eq:], x[nlp.iW.reshape(-1)]]))
    assert jac.shape == (len(vals), nlp.m)
    fd = np.zeros_like(jac)
    for k in range(nlp.m):
        d = FD_STEP * h[k]
        hp, hm = h.copy(), h.copy()
        hp[k] += d
        hm[k] -= d
        fd[:, k] = (nlp.reduced(hp)[0] - nlp.reduced(hm)[0]) / (2 * d)
    kinds = np.concatenate([c.kinds[nlp.n_eq:], np.full(nlp.N * nlp.J, "acceleration")])
    for kind in sorted(set(kinds)):
        rows = kinds == kind
        err = mixed_error(jac[rows], fd[rows])
        print(f"reduced {boundary} {kind}: {err:.2e}")
        assert err < 1e-6, (kind, err)
    # The implicit part matters: the fixed-W partial derivative alone is far off.
    Jx = nlp.jacobian(x).toarray()[nlp.n_eq:, :nlp.m]
    assert mixed_error(Jx, fd[:len(Jx)]) > 1e-2


# ============================================================================================
# 4. The identified 2R closed form

def _inertial(lc, mass, inertia):
    return (f'<inertial><origin xyz="{lc} 0.01 0.02"/><mass value="{mass}"/>'
            f'<inertia ixx="0.002" iyy="{inertia}" izz="{inertia}" ixy="0.0001" ixz="0" '
            'iyz="0"/></inertial>')


_LIMIT = '<limit lower="-6.2" upper="6.2" velocity="10" effort="500"/>'


def chain_urdf(axes, name="arm", origin2="0.5 0 0", base="0 0.1 0.3"):
    """A serial chain of revolute joints with the given axes (a third link for 3 axes)."""
    links = [_inertial(0.25, 3.0, 0.06), _inertial(0.2, 2.0, 0.03), _inertial(0.1, 1.0, 0.01)]
    origins = [base, origin2, "0.4 0 0"]
    parts = ['<?xml version="1.0"?>', f'<robot name="{name}">', '<link name="base"/>']
    parent = "base"
    for i, axis in enumerate(axes):
        parts += [f'<joint name="j{i + 1}" type="revolute"><parent link="{parent}"/>'
                  f'<child link="l{i + 1}"/><origin xyz="{origins[i]}"/><axis xyz="{axis}"/>'
                  f'{_LIMIT}</joint>', f'<link name="l{i + 1}">{links[i]}</link>']
        parent = f"l{i + 1}"
    parts += [f'<joint name="tip_joint" type="fixed"><parent link="{parent}"/>'
              '<child link="tip"/><origin xyz="0.3 0 0"/></joint>', '<link name="tip"/>',
              "</robot>"]
    return "\n".join(parts)


MIMIC_M, MIMIC_C = -0.5, 0.1


def mimic_urdf():
    """j1, j2 about z and j3 = -0.5 j2 + 0.1 (a mimic joint moving a third link)."""
    text = chain_urdf(["0 0 1", "0 0 1", "0 0 1"], name="mimic_arm", base="0 0 0")
    return text.replace(f'<axis xyz="0 0 1"/>{_LIMIT}</joint>\n<link name="l3">',
                        f'<axis xyz="0 0 1"/>{_LIMIT}<mimic joint="j2" multiplier="{MIMIC_M}" '
                        f'offset="{MIMIC_C}"/></joint>\n<link name="l3">')


def random_states(n, seed=3):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-np.pi, np.pi, (n, 2)), rng.uniform(-3, 3, (n, 2)),
            rng.uniform(-10, 10, (n, 2)))


def assert_closed_form_is_rnea(robot, n=60):
    d2 = robot.dynamics2r
    assert d2 is not None
    assert d2.residual < 1e-10
    q, v, a = random_states(n)
    ref = robot.torques(q, v, a)
    fast = robot.torques(q, v, a, method="closed-form")
    scale = np.abs(ref).max()
    assert scale > 1.0
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-10 * scale)
    pin_d = robot.torque_derivatives(q, v, a, method="pinocchio")
    cf_d = robot.torque_derivatives(q, v, a, method="closed-form")
    assert robot.torque_derivative_method == "pinocchio"
    for name, p, c in zip(("dq", "dv", "da"), pin_d, cf_d):
        s = max(np.abs(p).max(), 1.0)
        err = np.abs(c - p).max() / s
        print(f"2R closed form vs computeRNEADerivatives {name}: {err:.2e} (max {s:.3g})")
        assert err < 1e-9, (name, err)
    # The single-sample form too.
    np.testing.assert_allclose(robot.torques(q[0], v[0], a[0], method="closed-form"), ref[0],
                               rtol=0, atol=1e-10 * scale)
    return d2


def test_closed_form_2r_is_rnea_on_the_scara_with_payload():
    light = problem_of(payload=0.0).robot
    heavy = problem_of(payload=2.5).robot
    d_light = assert_closed_form_is_rnea(light)
    d_heavy = assert_closed_form_is_rnea(heavy)
    assert d_heavy.sig == 1.0
    # The payload changes the identified parameters (it is in them, not ignored).
    assert np.abs(d_heavy.params - d_light.params).max() > 0.1
    # Horizontal SCARA: no gravity torque about its vertical axes.
    q, v, a = random_states(10)
    np.testing.assert_allclose(heavy.torques(q, 0 * v, 0 * a, method="closed-form"), 0.0,
                               atol=1e-9)


@pytest.mark.parametrize("axes,sig", [(["0 1 0", "0 1 0"], 1.0), (["0 1 0", "0 -1 0"], -1.0)])
def test_closed_form_2r_is_rnea_with_gravity_in_the_plane(tmp_path, axes, sig):
    path = tmp_path / "vertical.urdf"
    path.write_text(chain_urdf(axes, name="vertical"))
    robot = RobotModel(path, plane="xz")
    d2 = assert_closed_form_is_rnea(robot)
    assert d2.sig == sig
    # Gravity acts in the plane: holding torques at rest, and the closed form has them.
    q, v, a = random_states(20)
    hold = robot.torques(q, 0 * v, 0 * a)
    assert np.abs(hold).max() > 5.0
    np.testing.assert_allclose(robot.torques(q, 0 * v, 0 * a, method="closed-form"), hold,
                               atol=1e-9)
    assert np.abs(d2.params[5:]).max() > 1.0          # gravity parameters identified


def test_no_closed_form_for_three_joints_or_spatial_axes(tmp_path):
    path = tmp_path / "three.urdf"
    path.write_text(chain_urdf(["0 0 1"] * 3, name="three", base="0 0 0"))
    robot = RobotModel(path, joints=["j1", "j2", "j3"])
    assert robot.n_joints == 3 and robot.dynamics2r is None
    rng = np.random.default_rng(2)
    q, v, a = (rng.uniform(-2, 2, (5, 3)) for _ in range(3))
    # "closed-form" falls back to RNEA.
    np.testing.assert_array_equal(robot.torques(q, v, a, method="closed-form"),
                                  robot.torques(q, v, a))
    note = family("torque").derivative_note(robot, "closed-form")
    assert note == "Pinocchio's computeRNEADerivatives"
    # Two revolute joints on perpendicular axes (a non-planar arm): no closed form either.
    path = tmp_path / "perpendicular.urdf"
    path.write_text(chain_urdf(["0 0 1", "0 1 0"], name="perpendicular"))
    spatial = RobotModel(path, require_planar=False)
    assert spatial.n_joints == 2 and not spatial.planar and spatial.dynamics2r is None
    q, v, a = random_states(5)
    np.testing.assert_array_equal(spatial.torques(q, v, a, method="closed-form"),
                                  spatial.torques(q, v, a))


def test_mimic_joint_falls_back_to_finite_differences(tmp_path):
    path = tmp_path / "mimic.urdf"
    path.write_text(mimic_urdf())
    robot = RobotModel(path, joints=["j1", "j2"], plane="xy", gravity=[0.0, -9.81, 0.0])
    assert set(robot.followers) == {"j3"}
    # Two planned revolute joints, but the mimic moves a third link: no 2R closed form.
    assert robot.dynamics2r is None
    assert robot.torque_derivative_method == "finite differences"
    note = family("torque").derivative_note(robot, "closed-form")
    assert "central differences" in note and "mimic" in note
    q, v, a = random_states(8)
    dq, dv, da = robot.torque_derivatives(q, v, a)
    assert robot.torque_derivative_method == "finite differences"
    # Against an independent central difference of the torques with a different step.
    for which, got in enumerate((dq, dv, da)):
        for j in range(2):
            step = 1e-5
            up = [q.copy(), v.copy(), a.copy()]
            dn = [q.copy(), v.copy(), a.copy()]
            up[which][:, j] += step
            dn[which][:, j] -= step
            ref = (robot.torques(*up) - robot.torques(*dn)) / (2 * step)
            np.testing.assert_allclose(got[:, :, j], ref, rtol=0,
                                       atol=1e-6 * max(1.0, np.abs(ref).max()))
    # The sparse programme reports it.
    cfg = {"robot": {"urdf": str(path), "plane": "xy", "gravity": [0.0, -9.81, 0.0]},
           "path": {"curve": "knots", "points": [[0.95, 0.1], [0.8, 0.35], [0.6, 0.5]]},
           "limits": {"velocity": [[-90, 90], [-90, 90]], "torque": [[-60, 60], [-30, 30]]},
           "optimizer": {"method": "slsqp", "initial": 1.0}}
    pb = build_problem(config_from_dict(cfg))
    nlp = SparseTiming(pb.evaluator())
    assert nlp.derivative_notes["torque"] == note


# ============================================================================================
# 5. IPOPT and auto

@pytest.fixture(scope="module")
def ex17():
    problem = problem_of(samples=17)
    t0 = time.perf_counter()
    ip = plan(problem, method="ipopt")
    t_ip = time.perf_counter() - t0
    t0 = time.perf_counter()
    sl = plan(problem, method="slsqp")
    t_sl = time.perf_counter() - t0
    print(f"17 knots: ipopt T = {ip.total_time:.9f} s in {t_ip:.2f} s, "
          f"slsqp T = {sl.total_time:.9f} s in {t_sl:.2f} s")
    return problem, ip, sl


def test_ipopt_matches_slsqp_on_example1_at_17_knots(ex17):
    problem, ip, sl = ex17
    assert problem.n_intervals == 16
    assert ip.feasible, ip.violations
    assert sl.feasible, sl.violations
    assert ip.optimizer.method == "ipopt" and ip.optimizer.requested == "ipopt"
    assert "x3: Solve_Succeeded" in ip.optimizer.message
    assert ip.total_time <= sl.total_time * (1 + 1e-4), (ip.total_time, sl.total_time)
    assert ip.total_time == pytest.approx(5.8427, abs=1e-3)
    # The independent re-check, again from the intervals alone.
    again = check(problem, ip.intervals)
    assert again.feasible, again.violations
    assert again.total_time == pytest.approx(ip.total_time, rel=1e-12)


def test_auto_runs_slsqp_on_short_paths_and_ipopt_on_long_ones(ex17):
    assert auto.choose(12) == "slsqp" and auto.choose(13) == "ipopt"
    problem, ip, _ = ex17
    res = plan(problem, method="auto")
    assert res.optimizer.method == "ipopt" and res.optimizer.requested == "auto"
    assert res.feasible
    assert res.total_time == pytest.approx(ip.total_time, rel=1e-9)
    short = problem_of(samples=9)
    res9 = plan(short, method="auto")
    assert short.n_intervals == 8
    assert res9.optimizer.method == "slsqp" and res9.optimizer.requested == "auto"
    assert res9.feasible
    assert res9.total_time == pytest.approx(5.8549, abs=1e-3)
    assert res9.to_dict()["optimizer"]["method"] == "slsqp"


def test_ipopt_at_rest():
    problem = problem_of(samples=9, boundary="rest")
    res = plan(problem, method="ipopt")
    assert res.feasible, res.violations
    assert res.optimizer.method == "ipopt"
    assert len(res.intervals) == problem.n_intervals == 10
    sp = res.spline
    ends = np.array([0.0, sp.duration])
    np.testing.assert_allclose(sp(ends, 1), 0.0, atol=1e-9)
    np.testing.assert_allclose(sp(ends, 2), 0.0, atol=1e-9)
    ref = plan(problem, method="slsqp")
    assert res.total_time <= ref.total_time * (1 + 1e-4), (res.total_time, ref.total_time)
    assert check(problem, res.intervals).feasible


def test_ipopt_with_an_obstacle_certifies_the_clearance():
    problem = problem_of(samples=9, obstacles=[FIXTURE], clearance=0.01)
    t0 = time.perf_counter()
    res = plan(problem, method="ipopt")
    seconds = time.perf_counter() - t0
    ref = plan(problem, method="slsqp")
    print(f"obstacle: ipopt T = {res.total_time:.6f} s in {seconds:.2f} s, "
          f"slsqp T = {ref.total_time:.6f} s; {res.optimizer.message}")
    assert res.feasible, res.violations
    assert res.optimizer.method == "ipopt"
    cl = res.to_dict()["clearance"]
    assert cl["lower"] == pytest.approx(0.01)
    assert cl["bound"] >= 0.01 and cl["min"] >= cl["bound"]
    assert cl["link"] == "link3" and cl["obstacle"] == "fixture"
    # The clearance binds: IPOPT's samples hold it, the refined minimum between them dipped
    # below, and a uniform stretch cannot mend a geometric limit: the clearance rows are
    # tightened and IPOPT solves again (it used to keep the scaled start, T = 13.27 s).
    assert "clearance tightened" in res.optimizer.message
    assert res.total_time <= ref.total_time * (1 + 1e-4), (res.total_time, ref.total_time)
    assert res.total_time == pytest.approx(6.20, abs=0.01)
    # Densely, independently of the certified bound.
    sp = res.spline
    t = np.linspace(0.0, sp.duration, 8001)
    assert problem.robot.clearance_model.distances(sp(t)).min() >= 0.01 - 1e-6


# ============================================================================================
# 6. Interrupting IPOPT

def _plan_threads():
    return [t for t in threading.enumerate() if t.name == "robopath-plan"]


def test_interrupted_ipopt_stops_at_once_with_the_best_feasible_intervals(capfd):
    problem = problem_of(samples=2049)    # a plan of 2 s or more (800 knots: under one)
    assert problem.n_intervals == 2048
    raised = {}

    def handler(signum, frame):
        raised["t"] = time.perf_counter()
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, handler)
    t0 = time.perf_counter()
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.7)
        with pytest.raises(KeyboardInterrupt) as info:
            run_interruptible(lambda: plan(problem, method="ipopt"))
        caught = time.perf_counter()
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)
    delay = caught - raised["t"]
    # The worker thread ends soon after (IPOPT asked to stop).
    while _plan_threads() and time.perf_counter() - caught < 5.0:
        time.sleep(0.01)
    stopped = time.perf_counter() - caught
    best = info.value.robopath_best
    err = capfd.readouterr().err
    with capfd.disabled():
        print(f"interrupt after {raised['t'] - t0:.2f} s: propagated in {delay * 1e3:.2f} ms, "
              f"worker stopped in {stopped:.2f} s, best T = {np.sum(best):.4f} s, "
              f"stderr {len(err)} chars")
    assert delay < 1.0
    assert not _plan_threads(), "the planning thread still runs"
    assert stopped < 2.0
    assert best is not None and len(best) == 2048
    # Feasible intervals: the optimisers' evaluation and the independent re-check agree.
    assert problem.evaluator().violation(best) == 0.0
    assert check(problem, best).feasible
    # Stopping is quiet: no CasADi traceback or dump of the solver's inputs.
    assert "Traceback" not in err and "Input 0" not in err, err[:2000]


def test_interrupted_ipopt_process_exits_cleanly(tmp_path):
    """The interrupt is the last thing the process does: it must exit normally, not abort in
    IPOPT's C++ code while the interpreter shuts down."""
    script = textwrap.dedent(f"""
        import signal, sys, time
        sys.path[:0] = [{str(ROOT)!r}, {str(ROOT / "tests")!r}]   # this checkout's robopath
        from test_sparse import problem_of
        from robopath.interrupt import run_interruptible
        from robopath.planner import plan
        problem = problem_of(samples=2049)   # 2 s or more (800 knots: under one)
        def handler(signum, frame):
            raise KeyboardInterrupt
        signal.signal(signal.SIGALRM, handler)
        signal.setitimer(signal.ITIMER_REAL, 0.7)
        try:
            run_interruptible(lambda: plan(problem, method="ipopt"))
        except KeyboardInterrupt as err:
            import robopath
            print("interrupted", sum(err.robopath_best), robopath.__file__)
    """)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=60, cwd=tmp_path)
    print(f"subprocess: rc {proc.returncode} in {time.perf_counter() - t0:.2f} s, "
          f"stderr {len(proc.stderr)} chars")
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.startswith("interrupted "), proc.stdout
    assert proc.stdout.split()[-1] == str(ROOT / "robopath" / "__init__.py")
    assert "terminate called" not in proc.stderr and "FATAL" not in proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr[-2000:]


# ============================================================================================
# 7. SLSQP on the programme's rows in the intervals alone, the predicted stretch, the grid

def test_slsqp_with_exact_gradients_reaches_the_finite_difference_optimum():
    """SLSQP on the reduced rows with their exact Jacobian (what the method runs) and SLSQP on
    the evaluator's margin vector with forward differences (what it ran before) reach the
    same T on Example 1; the exact one needs a fraction of the evaluations."""
    from robopath.optimize.scaling import scale_to_feasible
    from robopath.optimize.slsqp import exact_margins, slsqp

    problem = problem_of(samples=9)
    ev = problem.evaluator()
    start = scale_to_feasible(problem.intervals(7.0), ev.violation)[0]
    exact = slsqp(None, start, problem.lower_bounds, jacobian=exact_margins(ev), trust=3.0)
    fd = slsqp(ev.margin_vector, start, problem.lower_bounds, trust=3.0)
    print(f"exact: T = {exact.fun:.10f} s, {exact.evaluations} evaluations; finite "
          f"differences: T = {fd.fun:.10f} s, {fd.evaluations} evaluations")
    assert exact.fun == pytest.approx(fd.fun, rel=1e-8)
    assert exact.fun == pytest.approx(5.8549, abs=1e-4)
    assert exact.evaluations * 5 < fd.evaluations
    # The margins are >= 0 at the result (to SLSQP's tolerance) and one is ~0: it binds.
    margins, jac = exact_margins(ev)(exact.x)
    assert margins.min() > -1e-6 and margins.min() < 1e-6
    assert jac.shape == (len(margins), problem.n_intervals)


@pytest.mark.parametrize("boundary", ["clamped", "rest"])
def test_exact_margins_jacobian_matches_central_differences(boundary):
    from robopath.optimize.slsqp import exact_margins

    problem = problem_of(samples=9, boundary=boundary, payload=2.5)
    f = exact_margins(problem.evaluator())
    h = problem.intervals(1.0) * np.random.default_rng(5).uniform(0.7, 1.4, problem.n_intervals)
    vals, jac = f(h)
    fd = np.zeros_like(jac)
    for k in range(len(h)):
        d = FD_STEP * h[k]
        hp, hm = h.copy(), h.copy()
        hp[k] += d
        hm[k] -= d
        fd[:, k] = (f(hp)[0] - f(hm)[0]) / (2 * d)
    err = mixed_error(jac, fd)
    print(f"exact margins, {boundary}: {err:.2e}")
    assert err < 1e-6


def test_predicted_stretch_is_the_feasible_boundary():
    """Without gravity every quantity scales as a power of the stretch: the prediction is the
    boundary itself (feasible just above, infeasible just below)."""
    from robopath.optimize.scaling import scale_to_feasible, stretch_estimate

    problem = problem_of(samples=9, payload=2.5)
    ev = problem.evaluator()
    for h in (problem.intervals(7.0), problem.intervals(0.3)):
        s = stretch_estimate(ev.evaluate(h))
        assert s is not None
        assert ev.violation(s * (1 + 1e-9) * h) == 0.0
        assert ev.violation(s * (1 - 1e-7) * h) > 0.0
        bisected = scale_to_feasible(h, ev.violation, rel_tol=1e-9)[1]
        assert s == pytest.approx(bisected, rel=2e-9)


def test_predicted_stretch_is_verified_where_gravity_breaks_the_law(tmp_path):
    """A vertical 2R arm: gravity torques do not scale with the stretch, so where the torque
    binds the prediction fails its check and the bisection's scale is returned."""
    from robopath.optimize.scaling import scale_evaluated, scale_to_feasible, stretch_estimate

    urdf = tmp_path / "vertical.urdf"
    urdf.write_text(chain_urdf(["0 1 0", "0 1 0"], name="vertical"), encoding="utf-8")
    cfg = example1(samples=9)
    cfg["robot"] = {"urdf": str(urdf), "elbow": "positive", "plane": "xz"}
    cfg["path"]["points"] = [[0.5, 0.3], [0.45, 0.6], [0.1, 0.8], [-0.3, 0.6], [-0.5, 0.35]]
    cfg["limits"] = {"velocity": [[-200, 200], [-150, 150]], "torque": [[-60, 60], [-30, 30]]}
    problem = build_problem(config_from_dict(cfg))
    ev = problem.evaluator()
    h = problem.intervals(7.0)
    s = stretch_estimate(ev.evaluate(h))
    got = scale_evaluated(ev, h, rel_tol=1e-9)[1]
    ref = scale_to_feasible(h, ev.violation, rel_tol=1e-9)[1]
    print(f"vertical 2R: predicted {s}, found {got}, bisection {ref}")
    assert s is not None and abs(s - got) > 1e-3 * got        # the law failed here
    assert got == pytest.approx(ref, rel=2e-9)
    assert ev.violation(got * h) == 0.0 and ev.violation(got * (1 - 1e-8) * h) > 0.0


def test_the_programme_grid_is_as_dense_in_time_as_an_eight_span_path():
    from robopath.optimize.programme import grid_samples

    assert grid_samples(16, 8) == 16 and grid_samples(16, 12) == 11
    assert grid_samples(16, 32) == 4 and grid_samples(16, 256) == 4
    assert grid_samples(16, 256, dense=True) == 16 and grid_samples(3, 64) == 3
    assert SparseTiming(problem_of(samples=65).evaluator()).samples == 4
    with_obstacle = problem_of(samples=65, obstacles=[FIXTURE], clearance=0.01)
    assert SparseTiming(with_obstacle.evaluator()).samples == 16


def test_the_sparse_grid_reaches_the_full_grid_optimum(monkeypatch):
    """65 knots: 4 samples per span in the programme (its default there) and the evaluator's
    16 give the same T."""
    import robopath.optimize.programme as sparse_mod

    problem = problem_of(samples=65)
    coarse = plan(problem, method="ipopt")
    monkeypatch.setattr(sparse_mod, "grid_samples", lambda s, m, dense=False: s)
    full = plan(problem, method="ipopt")
    print(f"65 knots: T = {coarse.total_time:.9f} s (4 per span), {full.total_time:.9f} s (16)")
    assert coarse.feasible and full.feasible
    assert coarse.total_time == pytest.approx(full.total_time, rel=1e-6)
