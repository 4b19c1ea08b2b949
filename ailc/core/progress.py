"""What a command is doing, on stderr: a phase line before each wait, and progress with an honest
estimate of what is left. The one mechanism of the command line and the API.

- :func:`phase` says, in one line, what is about to take a while (loading an aircraft, trimming,
  linearising, designing a baseline, writing a report; :mod:`ailc.kernels.jit` says when numba compiles).
- :class:`Progress` reports a campaign's trials, :class:`Count` a command's jobs (cases, points,
  searches), each with the time left estimated from the pace *after* the start-up (the first
  trial, the first job of each worker: those include imports and compiling, so an estimate from
  them is far too long).
- Nothing is said unless switched on: the command line switches it on for a command without
  ``--quiet`` (:func:`showing`), the API for a call with ``progress=True``. The worker processes a
  command starts (:mod:`ailc.batch.runner`) inherit the switch through the environment variable
  :data:`ENV` (the pid of the process that switched it on); a worker says only the phases every
  worker goes through alone (``workers=True``: numba compiling its kernels), as
  ``worker PID: ...``.
- On a terminal a progress line is rewritten in place (at most ten times a second); elsewhere (a
  pipe, a log file) every line is a plain line, a progress line at most every
  :data:`LOG_EVERY` s besides the first, the last and a diverged one, so that a log reads as a list.

Plain lines, no progress-bar library: what is shown is a count, a pace and an estimate, which a
line says as well as a bar; rich or tqdm would add a dependency (and tqdm's own rate estimate
counts the start-up in, the fault this module avoids).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import time

from ailc.core.errors import AILCError

__all__ = ["ENV", "LOG_EVERY", "showing", "shown", "phase", "write_line", "Pace", "Progress", "Count"]

#: the environment variable that carries the switch to worker processes (the switching pid)
ENV = "AILC_PROGRESS"
#: seconds between two progress lines when stderr is not a terminal
LOG_EVERY = 5.0
#: seconds between two rewrites of an in-place line on a terminal
_TTY_EVERY = 0.1

_state = {"open": False}  # an in-place line is on the terminal, not yet ended


def _owner() -> str | None:
    return os.environ.get(ENV) or None


def shown() -> bool:
    """Whether phases are said in this process (a worker: only the ``workers=True`` ones)."""
    return _owner() is not None


def _in_worker() -> bool:
    owner = _owner()
    return owner is not None and owner != str(os.getpid())


@contextlib.contextmanager
def showing(on: bool):
    """Say phases (``on``) or nothing, in this process and the workers it starts, for the block;
    what was in force before is restored after it. ``on`` (a command's ``progress``) is True or False."""
    if not isinstance(on, bool):
        raise AILCError(f"progress: True or False, got {on!r}")
    before = os.environ.get(ENV)
    if on:
        os.environ[ENV] = str(os.getpid())
    else:
        os.environ.pop(ENV, None)
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(ENV, None)
        else:
            os.environ[ENV] = before


def _tty() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


def write_line(text: str, in_place: bool = False, ends: bool = True) -> None:
    """Write ``text`` on stderr as a line of its own; ``in_place`` (on a terminal): over the line
    written in place before, left open for the next one to rewrite unless it ``ends``. A line left
    open is ended before any other."""
    if in_place:
        sys.stderr.write("\r" + text.ljust(110) + ("\n" if ends else ""))
    else:
        sys.stderr.write(("\n" if _state["open"] else "") + text + "\n")
    _state["open"] = in_place and not ends
    sys.stderr.flush()


def phase(text: str, *, workers: bool = False) -> None:
    """Say ``text`` (what is about to take a while) on a line of its own, when phases are shown
    (:func:`showing`); in a worker process only when ``workers`` (a wait every worker has alone)."""
    if not shown():
        return
    if _in_worker():
        if workers:
            write_line(f"worker {os.getpid()}: {text}")
        return
    write_line(text)


class Pace:
    """The time left, from when items finished: ``workers`` items run at a time, so the first
    ``workers`` to finish include the start-up (imports, compiling) and only the spans after them
    measure the pace. After n > workers items, one item takes (t_n - t_(n - m workers)) / (m
    workers) of wall time, m the most whole rounds there are; left = that x the items left."""

    def __init__(self, workers: int = 1):
        self.workers = max(1, int(workers))
        self.times: list[float] = []

    def done(self, now: float | None = None) -> None:
        """One more item finished (at ``now``, s of ``time.perf_counter``)."""
        self.times.append(time.perf_counter() if now is None else now)

    def left(self, remaining: int) -> float | None:
        """Seconds left for ``remaining`` items, None before the pace is known."""
        n, w = len(self.times), self.workers
        if n <= w or remaining <= 0:
            return 0.0 if remaining <= 0 and n else None
        span = w * ((n - 1) // w)
        per = (self.times[-1] - self.times[-1 - span]) / span
        return per * remaining


def _left_text(left: float | None) -> str:
    if left is None:
        return ""
    if left < 1.0:
        return ", less than a second left"
    return f", about {_duration(left)} left"


def _duration(s: float) -> str:
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"


class Progress:
    """A ``progress(k, K, row)`` callback for :func:`ailc.flying.campaign.run_campaign`: trial k of K,
    max|z1|, rms z1 and max|u| (rad), the time so far and the time left (from the trials after
    the first: :class:`Pace`).

    At most one line every ``every`` s (default: 0.1 s rewritten in place on a terminal,
    :data:`LOG_EVERY` otherwise), plus the first trial, the last one and a diverged one. With a
    ``label`` (several processes writing to one terminal) plain lines, each prefixed ``label:``.
    """

    def __init__(self, quiet: bool = False, every: float | None = None, label: str = ""):
        self.quiet, self.label = quiet, label
        self.in_place = _tty() and not label
        self.every = _TTY_EVERY if self.in_place else (LOG_EVERY if every is None else every)
        self.t0, self.last = time.perf_counter(), -math.inf
        self.pace = Pace(1)

    def __call__(self, k: int, K: int, row: dict) -> None:
        now = time.perf_counter()
        self.pace.done(now)
        if self.quiet:
            return
        final = k == K or bool(row["diverged"])
        if not (final or len(self.pace.times) == 1) and now - self.last < self.every:
            return
        self.last = now
        left = None if final else self.pace.left(K - k)
        msg = (
            f"{self.label + ': ' if self.label else ''}trial {k}/{K}  "
            f"max|z1| = {row['max_abs_z1']:.4g} rad  rms z1 = {row['rms_z1']:.3g} rad  "
            f"max|u| = {row['max_abs_u']:.3g} rad  ({now - self.t0:.1f} s{_left_text(left)})"
            + ("  DIVERGED" if row["diverged"] else "")
        )
        write_line(msg, in_place=self.in_place, ends=final)


class Count:
    """A ``progress(done, total, failed=0, new=None)`` callback for a command's jobs: ``done`` of
    ``total`` ``what`` (``failed`` of them failed), the time so far and the time left, the pace
    measured from the ``new`` jobs of this run (default ``done``) on ``workers`` processes
    (:class:`Pace`). At most one line every ``every`` s (default :data:`LOG_EVERY`; on a terminal
    1 s), and the last."""

    def __init__(
        self, label: str, what: str, *, workers: int = 1, quiet: bool = False, every: float | None = None
    ):
        self.label, self.what, self.quiet = label, what, quiet
        self.every = (1.0 if _tty() else LOG_EVERY) if every is None else every
        self.t0, self.last = time.perf_counter(), -math.inf
        self.pace = Pace(workers)

    def __call__(self, done: int, total: int, failed: int = 0, new: int | None = None) -> None:
        now = time.perf_counter()
        for _ in range((done if new is None else new) - len(self.pace.times)):
            self.pace.done(now)
        if self.quiet or (done < total and now - self.last < self.every):
            return
        self.last = now
        left = None if done >= total else self.pace.left(total - done)
        failures = f", {failed} failed" if failed else ""
        write_line(
            f"{self.label}: {done}/{total} {self.what}{failures} ({now - self.t0:.0f} s{_left_text(left)})"
        )
