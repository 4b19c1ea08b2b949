"""The one job runner: independent jobs (plain functions of plain data) run inline, on a
local pool of processes, or on a Dask cluster, behind one small interface.

``runner.submit(fn, *args)`` returns a future (``.result()``), ``runner.as_completed(fs)``
yields them as they finish; a runner is a context manager that waits for its jobs on exit.
The pool uses ``spawn`` (a JSBSim FDM is never shared with a forked child) and one job per
process at a time. A job's :class:`~ailc.errors.AILCError` reaches the caller as an
AILCError with the same text (subclasses with extra constructor arguments do not cross a
process boundary). Results do not depend on the runner: every job gets all it needs in its
arguments.

Dask (:class:`DaskRunner`) is an optional dependency (``pip install -e '.[dask]'``),
imported only when asked for. ``local[:N]`` starts a ``LocalCluster`` of N worker
processes with one thread each, its scheduler on 127.0.0.1 and no dashboard (Dask talks
TCP, so this is the one place the tool opens a socket, on the loopback interface and only
when asked); any other address is an existing scheduler's (``tcp://host:8786``), whose
workers need this package installed.
"""

from __future__ import annotations

import concurrent.futures
import logging
import multiprocessing
import os
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any, Callable, Iterable

from .errors import AILCError

__all__ = ["InlineRunner", "PoolRunner", "DaskRunner", "make_runner", "default_workers"]


def _call(fn: Callable, *args) -> Any:
    """Run ``fn(*args)``; an AILCError leaves as a plain AILCError with the same text."""
    try:
        return fn(*args)
    except AILCError as err:
        raise AILCError(str(err)) from None


class _Deferred(Future):
    """A job that runs in this process when its result is first asked for (or when
    :meth:`InlineRunner.as_completed` reaches it), so that a caller sees each job finish."""

    def __init__(self, fn: Callable, args: tuple):
        super().__init__()
        self._job = (fn, args)

    def run(self) -> None:
        if self._job is None:
            return
        fn, args = self._job
        self._job = None
        try:
            self.set_result(_call(fn, *args))
        except Exception as err:
            self.set_exception(err)

    def result(self, timeout=None):
        self.run()
        return super().result(timeout)


class InlineRunner:
    """Runs each job in this process, one at a time, when its result is asked for."""

    workers = 1
    engine = "inline (this process)"

    def submit(self, fn: Callable, *args) -> Future:
        return _Deferred(fn, args)

    def as_completed(self, futures: Iterable[Future]):
        for f in list(futures):
            f.run()
            yield f

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


class PoolRunner:
    """Runs jobs on ``workers`` spawned processes of this machine."""

    def __init__(self, workers: int):
        self.workers = workers
        self._pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))

    def submit(self, fn: Callable, *args) -> Future:
        return self._pool.submit(_call, fn, *args)

    def as_completed(self, futures: Iterable[Future]):
        return concurrent.futures.as_completed(list(futures))

    @property
    def engine(self) -> str:
        return f"local process pool, {self.workers} workers"

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._pool.shutdown(wait=True, cancel_futures=exc[0] is not None)
        return False


class DaskRunner:
    """Runs jobs on a Dask distributed cluster: ``address`` is ``local`` or ``local:N`` (a
    LocalCluster started here) or an existing scheduler's address."""

    def __init__(self, address: str):
        try:
            import distributed       # deferred (Dask): an optional dependency, asked for
        except ImportError:
            raise AILCError("--dask needs Dask, an optional dependency: pip install -e '.[dask]'") from None
        self._distributed = distributed
        self._cluster = None
        self.address = address
        if address == "local" or address.startswith("local:"):
            n = address.partition(":")[2]
            if n and not (n.isdigit() and int(n) >= 1):
                raise AILCError(f"--dask {address}: N must be a positive integer (local:N)")
            n_workers = int(n) if n else default_workers()
            self._cluster = distributed.LocalCluster(
                n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                dashboard_address=None, silence_logs=logging.ERROR)
            self._client = distributed.Client(self._cluster)
        else:
            try:
                self._client = distributed.Client(address, timeout="10s")
            except (OSError, TimeoutError) as err:
                raise AILCError(f"--dask {address}: no Dask scheduler answers there ({err})") from None
        self.workers = max(1, len(self._client.scheduler_info()["workers"]))

    @property
    def engine(self) -> str:
        where = "a LocalCluster" if self._cluster is not None else f"the scheduler at {self.address}"
        return f"Dask, {where}, {self.workers} workers"

    def submit(self, fn: Callable, *args):
        return self._client.submit(_call, fn, *args, pure=False)

    def as_completed(self, futures):
        return self._distributed.as_completed(list(futures))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        return False


def default_workers() -> int:
    """The number of cores of this machine."""
    return os.cpu_count() or 1


def make_runner(workers: int | None = None, *, useful: int | None = None, dask: str | None = None):
    """A runner with ``workers`` processes (default: the cores, at most ``useful``); inline
    when that is one; on Dask when ``dask`` names a cluster (:class:`DaskRunner`)."""
    if dask is not None:
        return DaskRunner(dask)
    n = default_workers() if workers is None else workers
    if useful is not None:
        n = min(n, useful)
    return InlineRunner() if n < 2 else PoolRunner(n)
