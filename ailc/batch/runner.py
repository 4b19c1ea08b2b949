"""The one job runner: independent jobs (plain functions of plain data) run inline, on a
local pool of processes, or on a Dask cluster, behind one small interface.

``runner.submit(fn, *args)`` returns a future (``.result()``), ``runner.as_completed(fs)``
yields them as they finish; a runner is a context manager that waits for its jobs on exit.
The pool uses ``spawn`` (a JSBSim FDM is never shared with a forked child) and one job per
process at a time. Its workers die with the command: each asks the system for a signal when its
parent dies (Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)``; elsewhere a thread that watches the
parent's pid, twice a second), so that even a SIGKILL of the command leaves no worker behind;
they ignore Ctrl-C (the command takes it) and are ended by the command when it is interrupted or
fails, instead of finishing the jobs in flight. A job's :class:`~ailc.core.errors.AILCError` reaches
the caller as an AILCError with the same text (subclasses with extra constructor arguments do not cross a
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
import ctypes
import logging
import multiprocessing
import os
import signal
import sys
import threading
import time
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any, Callable, Iterable, cast

from ailc.core.errors import AILCError
from ailc.core.interrupt import check as check_interrupt

__all__ = ["InlineRunner", "PoolRunner", "DaskRunner", "make_runner", "default_workers"]

#: how often a wait for jobs looks whether a signal arrived (s): the longest a Ctrl-C waits
_POLL_S = 0.1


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
        self._job: tuple[Callable, tuple] | None = (fn, args)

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


class _Waited(Future):
    """A pool job's future whose :meth:`result` takes a signal while it waits (the pool's own
    waits only once the job ends: :mod:`ailc.core.interrupt` raises at safe points)."""

    def __init__(self, inner: Future):
        super().__init__()
        self._inner = inner
        inner.add_done_callback(self._copy)

    def _copy(self, inner: Future) -> None:
        if self.done():
            return
        if inner.cancelled():
            self.cancel()
            self.set_running_or_notify_cancel()
        elif inner.exception() is not None:
            self.set_exception(inner.exception())
        else:
            self.set_result(inner.result())

    def cancel(self) -> bool:
        return self._inner.cancel() and super().cancel()

    def result(self, timeout=None):
        while timeout is None and not self.done():
            concurrent.futures.wait([self], timeout=_POLL_S)
            check_interrupt()
        return super().result(timeout)


class InlineRunner:
    """Runs each job in this process, one at a time, when its result is asked for."""

    workers = 1
    engine = "inline (this process)"

    def submit(self, fn: Callable, *args) -> Future:
        return _Deferred(fn, args)

    def as_completed(self, futures: Iterable[Future]):
        for f in list(futures):
            check_interrupt()
            cast(_Deferred, f).run()  # (the futures its submit made)
            yield f

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


#: Linux's prctl option: the signal a process gets when its parent (the thread that made it) ends
_PR_SET_PDEATHSIG = 1
#: how often a worker without prctl looks at its parent's pid (s)
_WATCH_S = 0.5


def _die_with(parent: int) -> None:
    """A pool worker's initializer: ignore Ctrl-C (the parent takes it and ends the workers) and
    die when process ``parent`` does, however it ends (module docstring)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    armed = False
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            armed = libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
        except (OSError, AttributeError):
            armed = False
    if os.getppid() != parent:  # the parent died before the signal was asked for
        os._exit(1)
    if not armed:
        threading.Thread(target=_watch, args=(parent,), daemon=True, name="ailc-parent-watch").start()


def _watch(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(_WATCH_S)
    os._exit(1)


class PoolRunner:
    """Runs jobs on ``workers`` spawned processes of this machine. Jobs are submitted from the
    thread that made the runner (with prctl, a worker dies when the thread that spawned it ends)."""

    def __init__(self, workers: int):
        self.workers = workers
        self._pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_die_with,
            initargs=(os.getpid(),),
        )

    def submit(self, fn: Callable, *args) -> Future:
        return _Waited(self._pool.submit(_call, fn, *args))

    def as_completed(self, futures: Iterable[Future]):
        """The futures as they finish; a signal is raised while waiting (:data:`_POLL_S`)."""
        left = set(futures)
        while left:
            done, left = concurrent.futures.wait(
                left, timeout=_POLL_S, return_when=concurrent.futures.FIRST_COMPLETED
            )
            check_interrupt()
            yield from done

    @property
    def engine(self) -> str:
        return f"local process pool, {self.workers} workers"

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if exc[0] is not None:  # interrupted or failed: the jobs in flight are not waited for
            self.terminate()
        self._pool.shutdown(wait=True, cancel_futures=exc[0] is not None)
        return False

    def terminate(self) -> None:
        """End the workers now (SIGTERM); their jobs in flight are lost (a sweep flies them again
        on resume)."""
        for p in list((getattr(self._pool, "_processes", None) or {}).values()):
            try:
                p.terminate()
            except (OSError, AttributeError, ValueError):
                pass


class DaskRunner:
    """Runs jobs on a Dask distributed cluster: ``address`` is ``local`` or ``local:N`` (a
    LocalCluster started here) or an existing scheduler's address."""

    def __init__(self, address: str):
        try:
            import distributed  # deferred (Dask): an optional dependency, asked for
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
                n_workers=n_workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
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
        """The futures as they finish; a signal is raised while waiting (:data:`_POLL_S`)."""
        ac = self._distributed.as_completed(list(futures))
        while not ac.is_empty():
            batch = ac.next_batch(block=False)
            check_interrupt()
            if not batch:
                time.sleep(_POLL_S)
            yield from batch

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
    if n >= 2 and not _main_importable():
        sys.stderr.write(
            "warning: the jobs run in this process (workers 1): spawned workers cannot import a "
            "program read from standard input (python -); save it to a file to use more workers\n"
        )
        n = 1
    return InlineRunner() if n < 2 else PoolRunner(n)


def _main_importable() -> bool:
    """Whether a spawned worker can import this process's ``__main__`` as it must: a module
    (``python -m``), a file, or none (the interpreter, ``python -c``, a notebook); not a program
    read from standard input, whose ``__file__`` names no file (the pool then breaks)."""
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    return getattr(main, "__spec__", None) is not None or path is None or os.path.isfile(path)
