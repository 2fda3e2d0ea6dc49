"""The sparse optimiser: IPOPT (as bundled by CasADi) on the banded programme of
:mod:`robopath.optimize.programme`, with exact first and second derivatives.

The variables are the intervals, knot positions and knot accelerations; the spline equations
are sparse equality constraints, so the Jacobian is banded and IPOPT's sparse linear algebra
(MUMPS) factorises it in time linear in the knots. The Hessian of the Lagrangian is supplied
too (:meth:`~robopath.optimize.programme.SparseTiming.hessian`): IPOPT's limited-memory
quasi-Newton alternative needed 14 to 350 iterations on Example 1.

The start is the initial intervals scaled uniformly to the feasible boundary (as for SLSQP),
then stretched by :data:`START_PUSH` (IPOPT, an interior-point method, is slow from a point
where constraints are active). IPOPT solves for the rows near their bounds at the unstretched
start only, and checks the others at its result (:func:`solve_screened`). CasADi calls back
into Python for the constraint values with their Jacobian and for the Hessian
(:class:`casadi.Callback` objects declared with their sparsity, passed as ``jac_g`` and
``hess_lag``, writing into CasADi's buffers: building a DM from 30 000 values took 1-2 ms a
call), and after every iteration into
:class:`_Progress`, which records the best feasible iterate (reported for an interrupted run)
and asks IPOPT to stop when the run is interrupted (IPOPT itself ignores SIGINT).

The result is made feasible for the optimisers' own evaluation (IPOPT ends on the boundary of
its tolerances) by a uniform stretch of at most 1 %, then re-checked by the planner like every
other method's. A stretch cannot mend a geometric limit (the clearance: scaling time leaves the
path in joint space as it is), and the evaluation refines the sampled extremes between the
programme's samples: where a refined extreme breaks its limit although the samples hold it, the
rows of that quantity are tightened by twice the difference and IPOPT solves again from its
result (:func:`tighten`, at most :data:`MAX_RESOLVES` times).

A run still inside IPOPT when the interpreter exits (an interrupted run's worker thread, which
the caller no longer waits for) is asked to stop at its next iteration and waited for
(:func:`_wait_at_exit`): the interpreter's shutdown would otherwise stop that thread inside
IPOPT's C++ code and abort the process ("terminate called without an active exception").
"""

from __future__ import annotations

import atexit
import threading
import time
from contextlib import contextmanager

import numpy as np

from .. import interrupt as _interrupt
from ..exceptions import OptimizerError
from .hooke_jeeves import run as run_hooke_jeeves
from .registry import Outcome, register, run_record
from .scaling import make_feasible, scale_evaluated
from .settings import Settings
from .size import MAX_INTERVALS as SLSQP_MAX_INTERVALS
from .size import check_sparse_memory
from .slsqp import NO_FEASIBLE_START, refine

__all__ = ["solve", "run", "tighten"]

#: IPOPT's options (CasADi's "ipopt." prefix is added). The tolerances are on the scaled rows.
IPOPT_OPTIONS = {
    "hessian_approximation": "exact",
    "tol": 1e-9,
    "acceptable_tol": 1e-7,
    "constr_viol_tol": 1e-9,
    "mu_strategy": "monotone",
    "max_iter": 3000,
    "print_level": 0,
    "sb": "yes",
}


#: Runs in progress (in any thread), and whether the interpreter is exiting.
_RUNS = threading.Condition()
_state = {"running": 0, "exiting": False}


@contextmanager
def _running():
    with _RUNS:
        _state["running"] += 1
    try:
        yield
    finally:
        with _RUNS:
            _state["running"] -= 1
            _RUNS.notify_all()


def _wait_at_exit(timeout: float = 10.0) -> None:
    """At the interpreter's exit: ask every run still in progress (a daemon thread's) to stop
    at IPOPT's next iteration and wait for it to leave IPOPT (module docstring)."""
    with _RUNS:
        _state["exiting"] = True
        _RUNS.wait_for(lambda: _state["running"] == 0, timeout)


atexit.register(_wait_at_exit)


def _casadi():
    try:
        import casadi
    except ImportError as err:  # pragma: no cover - a core dependency
        raise OptimizerError("optimizer.method = \"ipopt\" needs CasADi (pip install casadi)",
                             "ipopt") from err
    return casadi


def _read(buffer) -> np.ndarray:
    """A copy of a CasADi input buffer's nonzeros (CasADi reuses the buffer); None (an input
    CasADi did not give) reads as no values."""
    if buffer is None:
        return np.zeros(0)
    return np.frombuffer(buffer, dtype=np.float64).copy()


def _write(buffer, values: np.ndarray) -> None:
    """Values into a CasADi output buffer (its nonzeros, column-major), without a DM; None: an
    output CasADi did not ask for."""
    if buffer is not None:
        np.frombuffer(buffer, dtype=np.float64)[:] = values


def solve(nlp, x0: np.ndarray, max_iterations: int | None = None, best_h=None,
          options: dict | None = None, whole=None) -> dict:
    """Run IPOPT on ``nlp`` (a :class:`~robopath.optimize.programme.SparseTiming`) from ``x0``.

    Args:
        nlp: the sparse programme.
        x0: the start (variables).
        max_iterations: IPOPT's iteration cap.
        best_h: called with each feasible iterate's intervals that improves on the best so far.
        options: IPOPT options over :data:`IPOPT_OPTIONS`.
        whole: the programme ``nlp`` was screened from (:meth:`SparseTiming.screened`): an
            iterate is feasible only where it holds every row of this one.

    Returns:
        ``x``, ``status`` (IPOPT's), ``iterations``, ``best`` (the best feasible iterate's
        variables, or None), ``stopped`` (the run was interrupted).
    """
    ca = _casadi()
    nx, ng = nlp.nx, nlp.ng
    jac_sparsity = ca.Sparsity(ng, nx, nlp.colptr.tolist(), nlp.rows.tolist())
    keep: list = []

    class _Buffered(ca.Callback):
        """A callback that reads and writes CasADi's buffers (``eval_buffer``), no DMs."""

        def has_eval_buffer(self) -> bool:
            return True

    class _Jacobian(_Buffered):
        def __init__(self) -> None:
            ca.Callback.__init__(self)
            self.construct("robopath_jac_g", {"enable_fd": False})

        def get_n_in(self) -> int:
            return 2

        def get_n_out(self) -> int:
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(nx, 1) if i == 0 else ca.Sparsity.dense(ng, 1)

        def get_sparsity_out(self, i):
            return jac_sparsity

        def eval_buffer(self, arg, res) -> int:
            _, vals = nlp.evaluate(_read(arg[0]), check=False)
            _write(res[0], vals)
            return 0

    class _Rows(_Buffered):
        def __init__(self) -> None:
            ca.Callback.__init__(self)
            self.construct("robopath_g", {"enable_fd": False})

        def get_n_in(self) -> int:
            return 1

        def get_n_out(self) -> int:
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(nx, 1)

        def get_sparsity_out(self, i):
            return ca.Sparsity.dense(ng, 1)

        def eval_buffer(self, arg, res) -> int:
            g, _ = nlp.evaluate(_read(arg[0]), check=False)
            _write(res[0], g)
            return 0

        def has_jacobian(self) -> bool:
            return True

        def get_jacobian(self, name, inames, onames, opts):
            keep.append(_Jacobian())         # CasADi holds no reference to a Python callback
            return keep[-1]

        def has_jac_sparsity(self, oind, iind) -> bool:
            return True

        def get_jac_sparsity(self, oind, iind, symmetric):
            return jac_sparsity

    hess_sparsity = ca.Sparsity(nx, nx, nlp.hess_colptr.tolist(), nlp.hess_rows.tolist()) \
        if nlp.exact_hessian else None

    class _Hessian(_Buffered):
        """[x, p, lam_f, lam_g] -> the Lagrangian's Hessian, upper triangle (CasADi's
        ``hess_lag`` signature)."""

        def __init__(self) -> None:
            ca.Callback.__init__(self)
            self.construct("robopath_hess_l", {"enable_fd": False})

        def get_n_in(self) -> int:
            return 4

        def get_n_out(self) -> int:
            return 1

        def get_name_in(self, i):
            return ("x", "p", "lam_f", "lam_g")[i]

        def get_name_out(self, i):
            return "triu_hess_gamma_x_x"

        def get_sparsity_in(self, i):
            return [ca.Sparsity.dense(nx, 1), ca.Sparsity(0, 1), ca.Sparsity.dense(1, 1),
                    ca.Sparsity.dense(ng, 1)][i]

        def get_sparsity_out(self, i):
            return hess_sparsity

        def eval_buffer(self, arg, res) -> int:
            _write(res[0], nlp.hessian(_read(arg[0]), _read(arg[3]), check=False))
            return 0

    class _JacG(_Buffered):
        """[x, p] -> [g, jac_g_x] (CasADi's ``jac_g`` signature)."""

        def __init__(self) -> None:
            ca.Callback.__init__(self)
            self.construct("robopath_jac_g_x", {"enable_fd": False})

        def get_n_in(self) -> int:
            return 2

        def get_n_out(self) -> int:
            return 2

        def get_name_in(self, i):
            return ("x", "p")[i]

        def get_name_out(self, i):
            return ("g", "jac_g_x")[i]

        def get_sparsity_in(self, i):
            return [ca.Sparsity.dense(nx, 1), ca.Sparsity(0, 1)][i]

        def get_sparsity_out(self, i):
            return [ca.Sparsity.dense(ng, 1), jac_sparsity][i]

        def eval_buffer(self, arg, res) -> int:
            g, vals = nlp.evaluate(_read(arg[0]), check=False)
            _write(res[0], g)
            _write(res[1], vals)
            return 0

    jac_cb = _JacG()
    keep.append(jac_cb)
    hess_cb = None
    if nlp.exact_hessian:
        hess_cb = _Hessian()
        keep.append(hess_cb)
    progress = _Progress(nlp, ca, best_h, whole)
    rows = _Rows()
    x = ca.MX.sym("x", nx)
    opts = {f"ipopt.{k}": v for k, v in {**IPOPT_OPTIONS, **(options or {})}.items()}
    if max_iterations is not None:
        opts["ipopt.max_iter"] = int(max_iterations)
    opts.update({"print_time": False, "iteration_callback": progress,
                 "error_on_fail": False, "jac_g": jac_cb})
    if hess_cb is not None:
        opts["hess_lag"] = hess_cb
    m = nlp.m
    f = ca.sum1(x[:m])
    solver = ca.nlpsol("robopath_ipopt", "ipopt", {"x": x, "f": f, "g": rows(x)}, opts)
    res = solver(x0=x0, lbx=nlp.lbx, ubx=nlp.ubx, lbg=nlp.lbg, ubg=nlp.ubg)
    stats = solver.stats()
    keep.clear()
    for T, cand in progress.candidates:
        # A screened programme's feasible iterates not checked during the run, best first:
        # the first that holds every row of the whole one and improves on the best checked.
        if T < progress.best_T and whole.holds(cand, check=False):
            progress.adopt(cand, T)
            break
    return {"x": np.asarray(res["x"]).reshape(-1), "status": str(stats.get("return_status")),
            "iterations": int(stats.get("iter_count", 0)), "best": progress.best,
            "stopped": progress.stopped}


#: Rows within this much (scaled: a fraction of their limit) of a bound at the start, or beyond
#: it, are in the programme IPOPT solves; the others are checked at its result
#: (:func:`solve_screened`). On Example 1 at 1025 knots, 1370 of 19457 inequality rows are
#: within 0.5 of a bound at the optimum, all the jerk's and position's.
SCREEN_MARGIN = 0.5
#: Screened solves, at most (the first and those with rows added), before the whole programme
#: is solved.
SCREEN_ROUNDS = 4
#: IPOPT's options when it solves again from its own result with rows added.
RESOLVE_OPTIONS = {"mu_init": 1e-5, "bound_push": 1e-5, "bound_frac": 1e-5}


def solve_screened(nlp, x0: np.ndarray, max_iterations: int | None = None, best_h=None,
                   options: dict | None = None, screen_at: np.ndarray | None = None) -> dict:
    """:func:`solve` on the rows of ``nlp`` that can matter, checking the others.

    The rows near or beyond a bound at ``screen_at`` (:data:`SCREEN_MARGIN`; a start close to
    the optimum, before any stretch) are solved for, from ``x0``; at the result every row of
    ``nlp`` is evaluated, and where one left out breaks its bound (by more than IPOPT's
    ``constr_viol_tol``) the rows near a bound there are added and IPOPT solves again from its
    result: at most :data:`SCREEN_ROUNDS` screened solves, then the whole programme; the
    solves share ``max_iterations`` (a screened result that breaks a left-out row when they
    are used up is reported as ``Maximum_Iterations_Exceeded``, never as converged). At a
    converged result every row holds as it would without screening (a stopped run's point is
    made feasible and re-checked by the caller); the linear algebra and the callbacks work on
    the rows kept only (the KKT system of Example 1 at 1025 knots shrinks from 44 000 to 8 000
    unknowns). Without ``screen_at`` the whole programme is solved.

    Returns:
        :func:`solve`'s dictionary, its iterations summed over the solves, and
        ``screened_out`` (the rows left out of the last solve) and ``solves``.
    """
    if screen_at is None:
        keep = np.ones(nlp.ng, dtype=bool)
    else:
        keep = nlp.near(nlp.evaluate(screen_at, check=False)[0], SCREEN_MARGIN)
    x, iterations = x0, 0
    tol = IPOPT_OPTIONS["constr_viol_tol"]
    for round_ in range(SCREEN_ROUNDS + 1):
        if round_ == SCREEN_ROUNDS:
            keep[:] = True
        sub = nlp if keep.all() else nlp.screened(keep)
        left = None if max_iterations is None else max(max_iterations - iterations, 1)
        res = solve(sub, x, left, best_h, options, whole=None if sub is nlp else nlp)
        if sub is not nlp:
            nlp.evaluations += sub.evaluations
        iterations += res["iterations"]
        res["screened_out"], res["solves"] = sub.screened_out, round_ + 1
        if res["stopped"] or sub is nlp:
            break
        g, _ = nlp.evaluate(res["x"], check=False)
        with np.errstate(invalid="ignore"):
            broken = ~keep & ((g > nlp.ubg + tol) | (g < nlp.lbg - tol))
        if not broken.any():
            break
        if left is not None and iterations >= max_iterations:
            res["status"] = "Maximum_Iterations_Exceeded"     # a left-out row is broken
            break
        keep |= nlp.near(g, SCREEN_MARGIN)
        x = res["x"]
        options = {**(options or {}), **RESOLVE_OPTIONS}
    res["iterations"] = iterations
    return res


#: A screened programme's feasible iterate that improves on the best is checked on every row
#: of the whole programme at once if none was in this long [s] (evaluating the whole cost 2 ms
#: at 1025 knots), else kept, with at most this many others, for the check at the end.
CHECK_WHOLE_EVERY = 0.2
MAX_CANDIDATES = 8


class _Progress:
    """IPOPT's iteration callback: the best feasible iterate, and a stop when interrupted."""

    def __new__(cls, nlp, ca, best_h, whole=None):
        class Callback(ca.Callback):
            def __init__(self) -> None:
                ca.Callback.__init__(self)
                self.best = None
                self.best_T = np.inf
                self.candidates: list = []
                self.checked_at = -np.inf
                self.stopped = False
                self.construct("robopath_progress", {})

            def adopt(self, x: np.ndarray, T: float) -> None:
                """``x`` (T [s]) is the best feasible iterate: kept and reported."""
                self.best, self.best_T = x, T
                if best_h is not None:
                    best_h(x[:nlp.m].copy())

            def get_n_in(self) -> int:
                return ca.nlpsol_n_out()

            def get_n_out(self) -> int:
                return 1

            def get_name_in(self, i):
                return ca.nlpsol_out(i)

            def get_name_out(self, i):
                return "ret"

            def get_sparsity_in(self, i):
                name = ca.nlpsol_out(i)
                if name == "f":
                    return ca.Sparsity.dense(1)
                if name in ("x", "lam_x"):
                    return ca.Sparsity.dense(nlp.nx)
                if name in ("g", "lam_g"):
                    return ca.Sparsity.dense(nlp.ng)
                return ca.Sparsity(0, 0)

            def eval(self, arg):
                x = np.asarray(arg[0]).reshape(-1)
                g = np.asarray(arg[2]).reshape(-1)
                T = float(np.sum(x[:nlp.m]))
                if T < self.best_T and nlp.violation(g) <= 1e-7 and \
                        np.all(x >= nlp.lbx - 1e-9) and np.all(x <= nlp.ubx + 1e-9):
                    now = time.perf_counter()
                    if whole is not None and now - self.checked_at < CHECK_WHOLE_EVERY:
                        # Checked on every row at the end (the best few only).
                        self.candidates = sorted(self.candidates + [(T, x.copy())],
                                                 key=lambda c: c[0])[:MAX_CANDIDATES]
                    else:
                        self.checked_at = now
                        if whole is None or whole.holds(x, check=False):
                            self.adopt(x.copy(), T)
                try:
                    _interrupt.check()
                    if _state["exiting"]:
                        raise _interrupt.Stopped()
                except _interrupt.Stopped:
                    self.stopped = True
                    return [1]                 # IPOPT: user requested stop
                return [0]

        return Callback()


#: IPOPT starts from the feasible scaled start stretched by these factors, in turn, until one
#: converges. A start on the feasible boundary (x1) has its binding constraints' slacks at zero;
#: from there IPOPT's first steps overshoot far into infeasibility and it needed 27-460
#: iterations on Example 1 (9-257 knots, uniform or chosen by path.max_deviation); from x3
#: (velocities at 1/3 of the start's, jerks at 1/27) 16-33. Measured in
#: benchmarks/bench_optimizers.py.
START_PUSH = (3.0, 1.5, 6.0)
#: Where IPOPT converges from none of its starts, SLSQP refines its best point on problems of at
#: most this many intervals (SLSQP's own limit).
SLSQP_FALLBACK_UP_TO = SLSQP_MAX_INTERVALS
#: IPOPT's iteration cap from each start.
ITERATIONS_PER_START = 300


@register("ipopt", rank=40)
def run(ev, h0: np.ndarray, lower: np.ndarray, settings: Settings,
        fallback: bool = False) -> Outcome:
    """IPOPT on the sparse programme, from the initial intervals scaled to the feasible
    boundary.

    Args:
        ev, h0, lower, settings: as every method's.
        fallback: ``auto``'s: the pattern search's starting point where no uniform scale
            works, and SLSQP from IPOPT's best point where IPOPT converges from no start
            (both said in the message). Without, IPOPT reports its own failure (status
            ``failed`` or ``budget``).
    """
    with _running():
        return _run(ev, h0, lower, settings, fallback)


#: IPOPT's return statuses that mean a budget ran out (not a failure of the method).
BUDGET_STATUSES = ("Maximum_Iterations_Exceeded", "Maximum_CpuTime_Exceeded",
                   "Maximum_WallTime_Exceeded")


def _run(ev, h0: np.ndarray, lower: np.ndarray, settings: Settings,
         fallback: bool) -> Outcome:
    from .programme import SparseTiming

    scaled = scale_evaluated(ev, np.maximum(h0, lower))
    prefix = ""
    runs = []
    if scaled is None:
        if not fallback:
            return Outcome(np.maximum(h0, lower), False, status="failed",
                           message=NO_FEASIBLE_START.format(method="ipopt"))
        # No uniform time scale helps (a geometric constraint: the clearance): the pattern
        # search's starting-point algorithm, then IPOPT from its result.
        outcome = run_hooke_jeeves(ev, h0, lower, settings)
        outcome.extra["ran"] = "hooke-jeeves+ipopt"
        if not outcome.feasible:
            return outcome
        runs.append(run_record("hooke-jeeves", outcome))
        start = np.asarray(outcome.h, dtype=float)
        prefix = ("no uniform time scale up to 1000x makes the start feasible; auto started "
                  "from the pattern search's result: " + outcome.message + "; ")
    else:
        start = scaled[0]
        outcome = Outcome(start)
    report = (lambda h: _interrupt.report_best(h, "ipopt"))
    report(start)
    nlp = SparseTiming(ev)
    check_sparse_memory(nlp.nnz + nlp.hess_nnz, nlp.m)   # before IPOPT allocates
    # The intervals keep the problem's lower bounds (eq. 4.17) inside IPOPT too.
    nlp.lbx[:nlp.m] = np.maximum(nlp.lbx[:nlp.m], lower)
    tried = []
    finished = []
    converged = False
    screened_out = 0
    iterations = 0
    for push in START_PUSH:
        res = solve_screened(nlp, nlp.point(np.maximum(start * push, lower)),
                             max_iterations=ITERATIONS_PER_START, best_h=report,
                             screen_at=nlp.point(start))
        _interrupt.check()
        iterations += res["iterations"]
        screened_out = res["screened_out"]
        tried.append(f"x{push:g}: {res['status']}, {res['iterations']} iterations" +
                     (f" in {res['solves']} solves" if res["solves"] > 1 else ""))
        finished.append((_finish(ev, nlp, start, lower, res), res))
        if res["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level"):
            converged = True
            break
    # The best of the starts tried (the last one need not be).
    h, res = min(finished, key=lambda f: float(np.sum(f[0])))
    statuses = [r["status"] for _, r in finished]
    status = "converged" if converged else \
        "budget" if all(st in BUDGET_STATUSES for st in statuses) else "failed"
    if not converged and np.array_equal(h, start):
        tried.append("the result is the scaled start, not an optimum")
    if not converged and fallback and len(h) <= SLSQP_FALLBACK_UP_TO:
        # auto: IPOPT did not converge from any start: SLSQP from the best point it reached.
        report(h)
        again = refine(ev, h, lower, Outcome(h))
        tried.append(f"auto then ran SLSQP from the best: {again.message}")
        ipopt_run = Outcome(h, True, status=status, message="; ".join(tried[:-1]))
        if np.sum(again.h) < np.sum(h):
            h = np.asarray(again.h, dtype=float)
            outcome.extra["ran"] = outcome.extra.get("ran", "ipopt") + "+slsqp"
            runs.append(run_record("ipopt", ipopt_run))
            status = again.status
        else:
            runs.append(run_record("slsqp", again))
    tightened: list[str] = []
    for _ in range(MAX_RESOLVES):
        # A limit the stretch could not mend (module docstring): tighten its rows, again.
        if np.sum(h) <= 1.011 * np.sum(np.maximum(res["x"][:nlp.m], lower)):
            break
        names = tighten(nlp, ev, np.maximum(res["x"][:nlp.m], lower))
        if not names:
            break
        tightened += names
        res = solve_screened(nlp, res["x"], max_iterations=ITERATIONS_PER_START, best_h=report,
                             options=RESOLVE_OPTIONS, screen_at=res["x"])
        _interrupt.check()
        iterations += res["iterations"]
        tried.append(f"again with {', '.join(dict.fromkeys(names))} tightened: "
                     f"{res['status']}, {res['iterations']} iterations")
        better = _finish(ev, nlp, start, lower, res)
        if np.sum(better) < np.sum(h):
            h = better
    outcome.iterations = iterations
    outcome.evaluations = (outcome.evaluations or 0) + nlp.evaluations
    notes = "; ".join(f"{k}: {v}" for k, v in nlp.derivative_notes.items())
    if screened_out:
        tried.append(f"{screened_out} of the {nlp.ng - nlp.n_eq} inequality rows were far "
                     "from their bounds and checked at the result only")
    outcome.message = prefix + "IPOPT from the scaled start " + "; ".join(tried) + \
        (f" (derivatives: {notes})" if notes else "")
    outcome.h = h
    outcome.feasible = True
    outcome.status = status
    outcome.runs = runs
    return outcome


#: The most times :func:`run` solves again with tightened rows (module docstring).
MAX_RESOLVES = 3


def _finish(ev, nlp, start: np.ndarray, lower: np.ndarray, res: dict) -> np.ndarray:
    """IPOPT's result made feasible for ``ev`` (:func:`~robopath.optimize.scaling.make_feasible`,
    else the start): its final point, or where that breaks the programme's rows its best
    feasible iterate too, whichever is the better."""
    out = make_feasible(ev, start, np.maximum(res["x"][:nlp.m], lower))
    if res["best"] is not None and not nlp.holds(res["x"]):
        alt = make_feasible(ev, start, np.maximum(res["best"][:nlp.m], lower))
        if np.sum(alt) < np.sum(out):
            out = alt
    return out


def tighten(nlp, ev, h: np.ndarray) -> list[str]:
    """Tighten the programme's sampled rows whose refined extreme breaks its limit at ``h``.

    The evaluation refines each sampled extreme between the grid's samples; the programme's
    rows are the samples. Where the refined extreme is beyond its limit, the bound of every row
    of that column moves inward by twice the refined extreme's excess over the samples' (and
    1e-9 of the row's scale).

    Returns:
        The families whose rows were tightened (once per column and side).
    """
    g, _ = nlp.evaluate(nlp.point(h))
    values = ev.evaluate(h).values
    names = []
    for b in nlp.blocks:
        if b["kind"] != "sampled":
            continue
        fam, c, rows, scale = b["family"], int(b["col"][0]), b["rows"], b["scale"]
        v = values[fam.name]
        if np.isfinite(v.upper[c]) and v.max[c] > v.upper[c]:
            beyond = max(v.max[c] - float(g[rows].max()) * scale, 0.0)
            nlp.ubg[rows] -= 2 * beyond / scale + 1e-9
            names.append(fam.name)
        if v.min is not None and np.isfinite(v.lower[c]) and v.min[c] < v.lower[c]:
            beyond = max(float(g[rows].min()) * scale - v.min[c], 0.0)
            nlp.lbg[rows] += 2 * beyond / scale + 1e-9
            names.append(fam.name)
    return names
