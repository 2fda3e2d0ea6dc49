"""Running many plans: a local process pool or a Dask cluster, behind one executor interface.

:func:`run_all` maps a picklable function over payloads and yields ``(index, result)`` as they
complete, on any :class:`concurrent.futures.Executor`: a local ``ProcessPoolExecutor`` (spawned
workers, one BLAS thread each) or Dask's (``distributed.Client.get_executor()``, whose futures
are ``concurrent.futures`` futures). The sweep and the thesis reproduction use it.

On Ctrl-C (KeyboardInterrupt) pending work is cancelled and the workers are stopped at once
(a local pool's processes are terminated; a local Dask cluster is closed), so nothing outlives
robopath; results already yielded are the caller's to keep.

Warnings a worker raises while it works are not printed by the worker: they travel back with
the result and are raised again here, so they reach the user the parent's way (``robopath:
warning: ...``, one line, each once) instead of as raw Python warnings from every process.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import pickle
import time
import warnings
from concurrent.futures import FIRST_COMPLETED, Executor, ProcessPoolExecutor, wait
from typing import Any, Callable, Iterator, Sequence

from . import interrupt as _interrupt
from .exceptions import ConfigError

__all__ = ["ENGINES", "open_executor", "run_all"]

ENGINES = ("local", "dask")
_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


@contextlib.contextmanager
def _single_threaded_children() -> Iterator[None]:
    """Spawned workers inherit one BLAS thread (the problems are tiny: threads in several
    processes on few cores only fight each other)."""
    saved = {k: os.environ.get(k) for k in _THREAD_VARS}
    os.environ.update({k: "1" for k in _THREAD_VARS})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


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
        with _single_threaded_children():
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
    try:
        if address is None:
            with _single_threaded_children():
                cluster = LocalCluster(n_workers=jobs or os.cpu_count() or 1,
                                       threads_per_worker=1, processes=True, host="127.0.0.1",
                                       dashboard_address=None)
            client = Client(cluster)
        else:
            try:
                client = Client(address, timeout=10)
            except (OSError, TimeoutError) as err:
                raise ConfigError(f"--address: cannot reach the Dask scheduler at {address} "
                                  f"({err})", address, field="--address") from None
        try:
            yield client.get_executor(pure=False)
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()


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


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Stop a local pool now: cancel what is pending and kill its worker processes."""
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


def run_all(fn: Callable[..., Any], payloads: Sequence[tuple], executor: Executor | None
            ) -> Iterator[tuple[int, Any]]:
    """Run ``fn(*payload)`` for every payload; yield ``(index, result)`` as each completes.

    An exception raised by ``fn`` propagates (callers that want one row per failure catch
    inside ``fn``). With ``executor=None`` everything runs here, in order. The warnings ``fn``
    raises in a worker are raised again here (module docstring).
    """
    if executor is None:
        for i, p in enumerate(payloads):
            yield i, fn(*p)
        return
    futures = {executor.submit(_call, fn, tuple(p)): i for i, p in enumerate(payloads)}
    pending = set(futures)
    try:
        while pending:
            _interrupt.check()  # a run asked to stop (multi-start inside a plan's thread)
            done, pending = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
            for fut in done:
                result, caught = fut.result()
                for message, category in caught:
                    warnings.warn(message, category, stacklevel=1)
                yield futures[fut], result
    finally:
        for fut in pending:
            fut.cancel()
