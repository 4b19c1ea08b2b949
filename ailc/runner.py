"""The one job runner: independent jobs (plain functions of plain data) run inline or on a
local pool of processes, behind one small interface.

``runner.submit(fn, *args)`` returns a :class:`concurrent.futures.Future`; a runner is a
context manager that waits for its jobs on exit. The pool uses ``spawn`` (a JSBSim FDM is
never shared with a forked child) and one job per process at a time. A job's
:class:`~ailc.errors.AILCError` reaches the caller as an AILCError with the same text
(subclasses with extra constructor arguments do not cross a process boundary). Results do
not depend on the runner: every job gets all it needs in its arguments.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any, Callable

from .errors import AILCError

__all__ = ["InlineRunner", "PoolRunner", "make_runner", "default_workers"]


def _call(fn: Callable, *args) -> Any:
    """Run ``fn(*args)``; an AILCError leaves as a plain AILCError with the same text."""
    try:
        return fn(*args)
    except AILCError as err:
        raise AILCError(str(err)) from None


class InlineRunner:
    """Runs each job at once, in this process."""

    workers = 1

    def submit(self, fn: Callable, *args) -> Future:
        f: Future = Future()
        try:
            f.set_result(_call(fn, *args))
        except Exception as err:
            f.set_exception(err)
        return f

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

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._pool.shutdown(wait=True, cancel_futures=exc[0] is not None)
        return False


def default_workers() -> int:
    """The number of cores of this machine."""
    return os.cpu_count() or 1


def make_runner(workers: int | None = None, *, useful: int | None = None):
    """A runner with ``workers`` processes (default: the cores, at most ``useful``); inline
    when that is one."""
    n = default_workers() if workers is None else workers
    if useful is not None:
        n = min(n, useful)
    return InlineRunner() if n < 2 else PoolRunner(n)
