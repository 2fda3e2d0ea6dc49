"""Running many plans: a local process pool or a Dask cluster, behind one executor interface.

:func:`run_all` maps a picklable function over payloads and yields ``(index, result)`` as they
complete, on any :class:`concurrent.futures.Executor`: a local ``ProcessPoolExecutor`` (spawned
workers, one BLAS thread each) or Dask's (``distributed.Client.get_executor()``, whose futures
are ``concurrent.futures`` futures). The sweep and the thesis reproduction use it.

On Ctrl-C (KeyboardInterrupt) pending work is cancelled and the workers are stopped at once
(a local pool's processes are terminated; a local Dask cluster's worker processes are stopped
within 0.1 s, killed if need be, then the cluster is closed), so nothing outlives robopath;
results already yielded are the caller's to keep. Workers never see Ctrl-C themselves: a local
pool's ignore SIGINT from their start, a local Dask cluster's are forked from a fork server
started with SIGINT ignored; distributed's log lines are kept off the terminal.

Warnings a worker raises while it works are not printed by the worker: they travel back with
the result and are raised again here, so they reach the user the parent's way (``robopath:
warning: ...``, one line, each once) instead of as raw Python warnings from every process.
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing
import os
import pickle
import threading
import time
import warnings
from concurrent.futures import (FIRST_COMPLETED, BrokenExecutor, CancelledError, Executor,
                                ProcessPoolExecutor, wait)
from typing import Any, Callable, Iterator, Sequence

from . import interrupt as _interrupt
from .exceptions import ConfigError, RobopathWarning, WorkerLostError

__all__ = ["CONNECT_TIMEOUT", "DaskExecutor", "ENGINES", "WORKER_WAIT", "open_executor",
           "run_all"]

ENGINES = ("local", "dask")
_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


@contextlib.contextmanager
def _child_environment(**extra: str) -> Iterator[None]:
    """Spawned workers inherit one BLAS thread (the problems are tiny: threads in several
    processes on few cores only fight each other), and the variables ``extra``."""
    values = {**{k: "1" for k in _THREAD_VARS}, **extra}
    saved = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextlib.contextmanager
def _quiet_dask_logs() -> Iterator[None]:
    """distributed's log lines (workers cancelled, closing) kept off the terminal here; the
    workers get the same through ``DASK_LOGGING__DISTRIBUTED`` (``critical``: a worker whose
    heartbeat finds the scheduler gone while robopath stops logs that at ERROR level, a
    traceback per worker; a case's own error comes back through its future)."""
    import logging

    logger = logging.getLogger("distributed")
    level = logger.level
    logger.setLevel(logging.CRITICAL)   # a lost scheduler is robopath's one line, not a log
    try:
        yield
    finally:
        logger.setLevel(level)


@contextlib.contextmanager
def open_executor(engine: str = "local", jobs: int | None = None,
                  address: str | None = None) -> Iterator[Executor | None]:
    """An executor for ``engine``; None for a local run with one job (in this process).

    Args:
        engine: ``"local"`` (a process pool) or ``"dask"`` (the ``distributed`` scheduler at
            ``address``, or a local cluster of ``jobs`` worker processes on 127.0.0.1).
        jobs: worker processes (default: one per core; for a Dask cluster at ``address``:
            its own workers).
        address: a running Dask scheduler, ``tcp://HOST:PORT`` (dask only).

    Raises:
        ConfigError: an unknown engine, ``--address`` without dask, or ``distributed`` missing
            (with the install command).
    """
    if engine not in ENGINES:
        raise ConfigError(f"--engine: {engine!r} is not one of {', '.join(ENGINES)}", engine,
                          field="--engine")
    if jobs is not None and jobs < 1:
        raise ConfigError(f"--jobs: must be >= 1, got {jobs}", jobs, field="--jobs")
    if engine == "local":
        if address is not None:
            raise ConfigError("--address: only with --engine dask", address, field="--address")
        n = jobs or os.cpu_count() or 1
        if n == 1:
            yield None
            return
        with _child_environment():
            pool = ProcessPoolExecutor(max_workers=n,
                                       mp_context=multiprocessing.get_context("spawn"),
                                       initializer=_watch_parent, initargs=(os.getpid(),))
        try:
            yield pool
        except BaseException:
            _terminate(pool)
            raise
        else:
            pool.shutdown(wait=True)
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ConfigError("--engine dask needs the 'dask' extra: .venv/bin/pip install "
                          "'robopath[dask]' (or: pip install distributed)", engine,
                          field="--engine") from None
    cluster = None
    stopping = False
    with _quiet_dask_logs():
        try:
            if address is None:
                cluster = _start_local_cluster(_own_cluster_class(LocalCluster),
                                               jobs or os.cpu_count() or 1)
                client = Client(cluster)
            else:
                check_address(address)
                timeout = connect_timeout()
                try:
                    client = Client(address, timeout=timeout)
                except (OSError, TimeoutError) as err:
                    raise ConfigError(f"--address: cannot reach the Dask scheduler at "
                                      f"{address} ({err})", address, field="--address") from None
                except Exception as err:  # noqa: BLE001 - whatever a non-scheduler answers
                    raise ConfigError(f"--address: {address} is not a Dask scheduler (its "
                                      f"answer: {type(err).__name__}: {_short(err)})", address,
                                      field="--address") from None
            executor = DaskExecutor(client, address or cluster.scheduler_address,
                                    worker_wait(), watching=address is not None)
            try:
                yield executor
            except BaseException as err:  # Ctrl-C, SIGTERM, an error: stop now, not after
                stopping = isinstance(err, KeyboardInterrupt)   # the plans
                with contextlib.suppress(Exception):
                    executor.shutdown(wait=False)   # every pending future cancelled at once
                if cluster is not None:
                    _stop_workers_now(cluster)
                raise
            finally:
                client.close()
        finally:
            if cluster is not None:
                try:
                    cluster.close()
                finally:
                    _stop_forkserver()
                    global STOPPED_LOCAL_CLUSTER
                    STOPPED_LOCAL_CLUSTER = STOPPED_LOCAL_CLUSTER or stopping


#: Set once an interrupted run has stopped robopath's own local Dask cluster (its workers
#: and fork server gone): ``robopath.__main__`` then ends the process without the
#: interpreter's exit hooks.
STOPPED_LOCAL_CLUSTER = False

#: How long ``--address`` may take to answer as a Dask scheduler [s] (then exit 2);
#: ``ROBOPATH_CONNECT_TIMEOUT`` (0.5 to 600 s) sets another.
CONNECT_TIMEOUT = 10.0

#: How long a Dask run waits with no worker in the cluster, or with its scheduler unreachable,
#: before it stops with :class:`~robopath.exceptions.WorkerLostError` [s] (the finished results
#: kept); ``ROBOPATH_WORKER_WAIT`` (0.5 to 3600 s) sets another. A worker killed outright is
#: seen at once (its connection closes: a warning line, and Dask runs its cases again on the
#: others); a worker whose host falls silent is dropped by the scheduler after its
#: ``distributed.scheduler.worker-ttl`` (Dask's default: 5 minutes).
WORKER_WAIT = 30.0

#: How often a Dask run asks the scheduler for its workers [s].
WATCH_INTERVAL = 1.0


def _seconds_from_env(name: str, default: float, low: float, high: float) -> float:
    text = os.environ.get(name)
    if text is None:
        return default
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not low <= value <= high:
        raise ConfigError(f"{name}: expected seconds from {low:g} to {high:g}, got {text!r}",
                          text, field=name)
    return value


def connect_timeout() -> float:
    """:data:`CONNECT_TIMEOUT`, or ``ROBOPATH_CONNECT_TIMEOUT`` [s].

    Raises:
        ConfigError: the variable is not a number from 0.5 to 600.
    """
    return _seconds_from_env("ROBOPATH_CONNECT_TIMEOUT", CONNECT_TIMEOUT, 0.5, 600)


def worker_wait() -> float:
    """:data:`WORKER_WAIT`, or ``ROBOPATH_WORKER_WAIT`` [s].

    Raises:
        ConfigError: the variable is not a number from 0.5 to 3600.
    """
    return _seconds_from_env("ROBOPATH_WORKER_WAIT", WORKER_WAIT, 0.5, 3600)


class DaskExecutor(Executor):
    """Dask's executor (``Client.get_executor``) with a watch on the cluster's workers.

    :func:`run_all` calls :meth:`watch` while it waits: a worker that leaves is one warning
    line (Dask runs its cases again on the others); no worker at all, or no answer from the
    scheduler, for :func:`worker_wait` seconds raises
    :class:`~robopath.exceptions.WorkerLostError`.
    """

    def __init__(self, client: Any, address: str, wait_s: float, watching: bool = True) -> None:
        self.client = client
        self.address = address
        self.wait_s = wait_s
        #: Whether :func:`run_all` watches the workers (an external cluster's; robopath's own
        #: local cluster's workers are its children, restarted by their nannies).
        self.watching = watching
        self._inner = client.get_executor(pure=False)
        self._known: set[str] = (self._workers() or set()) if watching else set()
        self._since_ok = time.monotonic()      # last time the cluster had a worker
        self._last_poll = -math.inf

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any):  # noqa: D102
        return self._inner.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:  # noqa: D102
        self._inner.shutdown(wait=wait)

    def _workers(self) -> set[str] | None:
        """The scheduler's workers now, or None when it does not answer within 2 s (or
        ``wait_s``, if shorter)."""
        try:
            info = self.client.sync(self.client.scheduler.identity, n_workers=-1,
                                    callback_timeout=min(self.wait_s, 2.0))
        except Exception:  # noqa: BLE001 - a lost scheduler: a timeout or a closed comm
            return None
        return set((info or {}).get("workers", {}))

    def watch(self) -> None:
        """Look at the cluster (at most every :data:`WATCH_INTERVAL` seconds).

        Raises:
            WorkerLostError: no worker, or no scheduler, for ``wait_s`` seconds.
        """
        now = time.monotonic()
        if now - self._last_poll < WATCH_INTERVAL:
            return
        self._last_poll = now
        workers = self._workers()
        if workers is None:
            gone = []
        else:
            gone, self._known = sorted(self._known - workers), workers
        if gone:
            rest = (f"its cases run again on the {len(workers)} other"
                    f"{'s' if len(workers) > 1 else ''}" if workers else
                    f"no worker is left (the run stops after {self.wait_s:g} s without one)")
            warnings.warn(f"the Dask worker{'s' if len(gone) > 1 else ''} {', '.join(gone)} "
                          f"left the cluster at {self.address}; {rest}", RobopathWarning,
                          stacklevel=2)
        if workers:
            self._since_ok = now
            return
        if now - self._since_ok >= self.wait_s:
            what = "no answer from its scheduler" if workers is None else "no worker"
            raise WorkerLostError(f"the Dask cluster at {self.address} has had {what} for "
                                  f"{self.wait_s:g} s (ROBOPATH_WORKER_WAIT)", self.address)

    @staticmethod
    def case_lost(err: BaseException) -> str | None:
        """Why a case's future failed without running to its end (Dask's ``KilledWorker``: the
        case was running on each of the workers that died, as many times as Dask allows), or
        None for any other error."""
        if type(err).__name__ != "KilledWorker":
            return None
        return ("its worker process died each time it ran (a crash or out of memory in this "
                "case; Dask's distributed.scheduler.allowed-failures)")


def check_address(address: str) -> None:
    """Refuse an ``--address`` that is not ``tcp://HOST:PORT`` (or ``tls://``) before any
    connection is tried.

    Raises:
        ConfigError: (field ``--address``) another scheme, no host, or no port in 1-65535.
    """
    from urllib.parse import urlsplit

    shape = "expected tcp://HOST:PORT (or tls://HOST:PORT), e.g. tcp://127.0.0.1:8786"
    try:
        parts = urlsplit(address)
        port = parts.port
    except ValueError:      # a port out of range or not a number
        parts, port = None, None
    if parts is None or parts.scheme not in ("tcp", "tls") or not parts.hostname or \
            port is None or not 1 <= port <= 65535 or parts.path not in ("", "/"):
        raise ConfigError(f"--address: {address!r}: {shape}", address, field="--address")


def _short(err: BaseException, limit: int = 160) -> str:
    text = " ".join(str(err).split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _own_cluster_class(local_cluster: type) -> type:
    """``LocalCluster`` with a registry of its own: distributed's exit hook (which closes every
    cluster it knows, waiting for one still starting up) leaves robopath's alone; robopath
    closes its cluster itself, and the worker processes exit with robopath."""
    import weakref

    return type("RobopathLocalCluster", (local_cluster,), {"_instances": weakref.WeakSet()})


def _forkserver_ignoring_ctrl_c() -> None:
    """Start multiprocessing's fork server with SIGINT ignored (main thread only).

    Processes forked from it (the Dask worker processes, see :func:`_start_local_cluster`)
    inherit the ignored SIGINT, so Ctrl-C in a terminal (sent to the whole process group)
    reaches robopath alone, which stops them itself, without a traceback from each. Only the
    fork server's own start (a few milliseconds) runs with Ctrl-C ignored here. The server
    also carries the environment of its start: one BLAS thread, distributed's log level.
    """
    import signal
    import threading
    from multiprocessing import forkserver

    if threading.current_thread() is not threading.main_thread():
        return
    with _child_environment(DASK_LOGGING__DISTRIBUTED="critical"):
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        # SIGTERM too: a service manager stops a process tree by signalling the whole group,
        # and nannies whose workers die of it restart them; robopath stops them itself.
        previous_term = signal.signal(signal.SIGTERM, signal.SIG_IGN)
        try:
            forkserver.ensure_running()
        finally:
            signal.signal(signal.SIGINT, previous)
            signal.signal(signal.SIGTERM, previous_term)


def _stop_forkserver() -> None:
    """Stop the fork server of :func:`_forkserver_ignoring_ctrl_c` once its cluster is closed
    (it would otherwise stay until robopath exits; the next cluster starts it again)."""
    from multiprocessing import forkserver

    with contextlib.suppress(Exception):
        forkserver._forkserver._stop()  # noqa: SLF001 - no public way to stop it


def _start_local_cluster(local_cluster: Callable[..., Any], n: int) -> Any:
    """A local Dask cluster of ``n`` one-thread worker processes that Ctrl-C does not reach.

    The worker processes are forked from a fork server that ignores SIGINT
    (:func:`_forkserver_ignoring_ctrl_c`). The cluster starts in a helper thread and the main
    thread waits interruptibly: Ctrl-C during the start-up (about 1.3 s) propagates at once
    (the helper then closes the cluster it made; its processes also exit by themselves when
    robopath does).
    """
    import threading

    import dask

    _forkserver_ignoring_ctrl_c()
    box: dict[str, Any] = {}
    lock = threading.Lock()

    def start() -> None:
        try:
            with _child_environment(DASK_LOGGING__DISTRIBUTED="critical"), \
                    dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}):
                cluster = local_cluster(n_workers=n, threads_per_worker=1, processes=True,
                                        host="127.0.0.1", dashboard_address=None)
        except BaseException as err:  # noqa: BLE001 - handed to the main thread
            box["error"] = err
            return
        with lock:
            box["cluster"] = cluster
            abandoned = box.get("abandoned", False)
        if abandoned:  # the run was interrupted while the cluster started
            _stop_workers_now(cluster)
            with contextlib.suppress(Exception):
                cluster.close()
            _stop_forkserver()

    helper = threading.Thread(target=start, name="robopath-dask-start", daemon=True)
    helper.start()
    try:
        while helper.is_alive():
            helper.join(0.01)
    except BaseException:
        with lock:
            box["abandoned"] = True
            cluster = box.get("cluster")
        if cluster is not None:  # made just now: close it here
            _stop_workers_now(cluster)
            with contextlib.suppress(Exception):
                cluster.close()
            _stop_forkserver()
        raise
    if "error" in box:
        raise box["error"]
    return box["cluster"]


def _stop_workers_now(cluster: Any, grace: float = 0.1) -> None:
    """Stop a local Dask cluster's worker processes within ``grace`` [s] (killed if they do not
    stop), instead of letting each finish its running plan first, as ``cluster.close()``
    would (a second or more)."""
    import asyncio

    async def close_all() -> None:
        await asyncio.gather(*(w.close(timeout=grace) for w in list(cluster.workers.values())),
                             return_exceptions=True)

    with _quiet_dask_logs(), contextlib.suppress(Exception):
        cluster.sync(close_all, callback_timeout=10 * grace + 1.0)


def _watch_parent(parent: int) -> None:
    """In a worker: ignore Ctrl-C (the parent stops its workers itself, without a traceback
    from each) and exit at once when the parent process is gone (spawned workers otherwise
    outlive a killed parent)."""
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # a warning outside a task (none is expected) as the parent would show it, on one line
    warnings.formatwarning = _one_line_warning

    def watch() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, daemon=True, name="robopath-watch-parent").start()


def _one_line_warning(message, category, *args, **kwargs) -> str:  # noqa: ARG001
    return f"robopath: warning: {message}\n"


def _category(category: type[Warning]) -> type[Warning]:
    """A warning class the parent can unpickle (by reference), else UserWarning."""
    try:
        pickle.loads(pickle.dumps(category))
    except Exception:  # noqa: BLE001 - a class defined where the parent cannot find it
        return UserWarning
    return category


def _call(fn: Callable[..., Any], args: tuple) -> tuple[Any, list[tuple[str, type]]]:
    """In a worker: ``fn(*args)`` and the warnings it raised, as (message, category) pairs,
    for :func:`run_all` to raise again in the parent (the worker prints none)."""
    with warnings.catch_warnings(record=True) as caught:
        result = fn(*args)
    return result, [(str(w.message), _category(w.category)) for w in caught]


def _quiet_cancelled_futures() -> None:
    """Python 3.11's pool manager thread, finding its workers killed, sets an exception on every
    pending future and raises ``InvalidStateError`` (a traceback on stderr) for those already
    cancelled (a race of CPython 3.11's): that one error of that thread is dropped."""
    from concurrent.futures import InvalidStateError

    previous = threading.excepthook
    if getattr(previous, "robopath_filter", False):
        return

    def hook(args) -> None:
        if isinstance(args.exc_value, InvalidStateError) and args.exc_traceback is not None \
                and "terminate_broken" in "".join(
                    f.name for f in __import__("traceback").extract_tb(args.exc_traceback)):
            return
        previous(args)

    hook.robopath_filter = True
    threading.excepthook = hook


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Stop a local pool now: cancel what is pending and kill its worker processes."""
    _quiet_cancelled_futures()
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for proc in procs:
        with contextlib.suppress(Exception):
            proc.terminate()
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        with contextlib.suppress(Exception):
            proc.join(timeout=1.0)
            if proc.is_alive():
                proc.kill()


def run_all(fn: Callable[..., Any], payloads: Sequence[tuple], executor: Executor | None,
            on_lost: Callable[[int, str], Any] | None = None) -> Iterator[tuple[int, Any]]:
    """Run ``fn(*payload)`` for every payload; yield ``(index, result)`` as each completes.

    An exception raised by ``fn`` propagates (callers that want one row per failure catch
    inside ``fn``). With ``executor=None`` everything runs here, in order. The warnings ``fn``
    raises in a worker are raised again here (module docstring).

    Args:
        fn: a picklable function.
        payloads: its arguments, one tuple per call.
        executor: from :func:`open_executor`, or None.
        on_lost: ``on_lost(index, why)`` gives the result of a call whose worker died under it
            each time it ran (a :class:`DaskExecutor`'s ``KilledWorker``); without it that
            is a :class:`~robopath.exceptions.WorkerLostError`.

    Raises:
        WorkerLostError: a local pool's worker died, or a Dask cluster lost all its workers
            (:data:`WORKER_WAIT`).
    """
    if executor is None:
        for i, p in enumerate(payloads):
            yield i, fn(*p)
        return
    futures = {executor.submit(_call, fn, tuple(p)): i for i, p in enumerate(payloads)}
    pending = set(futures)
    dask = isinstance(executor, DaskExecutor)
    watch = executor.watch if dask and executor.watching else None
    try:
        while pending:
            _interrupt.check()  # a run asked to stop (multi-start inside a plan's thread)
            done, pending = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
            for fut in done:
                try:
                    result, caught = fut.result()
                except BrokenExecutor as err:   # a local worker died: the pool is gone
                    raise WorkerLostError(f"a worker process was lost ({type(err).__name__})",
                                          err) from None
                except CancelledError:
                    if not dask:
                        raise
                    # Dask's client cancels every future when it loses its scheduler.
                    raise WorkerLostError(f"the Dask scheduler at {executor.address} was lost "
                                          "(the client cancelled the cases still to run)",
                                          executor.address) from None
                except Exception as err:
                    why = DaskExecutor.case_lost(err) if dask else None
                    if why is None:
                        raise
                    if on_lost is None:
                        raise WorkerLostError(why, err) from None
                    result, caught = on_lost(futures[fut], why), []
                for message, category in caught:
                    warnings.warn(message, category, stacklevel=1)
                yield futures[fut], result
            if watch is not None and pending:
                watch()
    finally:
        for fut in pending:
            fut.cancel()
