"""Ctrl-C and SIGTERM as one exception, raised where Python code can take it: at a safe point.

Inside :func:`signals_as_exceptions`, SIGINT and SIGTERM do not raise where they land (a signal
handler runs between any two bytecodes, also inside a weakref or garbage-collection callback,
where Python prints "Exception ignored in ..." and drops the exception, or inside a function C
code calls back, such as JSBSim's logger, where C++ would turn it into a SystemError): the
handler only records the signal. It is raised as :class:`Interrupted` (a KeyboardInterrupt
whose ``exit_code`` is 130 or 143) at the next safe point, :func:`check`, which the loops that
wait call (the campaign's trial loop, the job runner's waits); and, should none come, when the
block ends, so that a signal is never lost, only delayed. ``finally`` blocks then run, atomic
writes remove their temporary files and the command exits with the status the signal means.

A second signal while the first waits for its safe point raises at once (where it lands,
unless inside a registered callback: :func:`from_c`): what a user who presses Ctrl-C twice
means. Once one was raised, later signals are ignored (the command is already ending).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from contextlib import contextmanager

__all__ = [
    "Interrupted",
    "from_c",
    "signals_as_exceptions",
    "check",
    "pending",
    "CALLBACKS",
    "exit_at_once_while_starting",
]

#: code objects of Python functions that C code calls back; a signal is never raised inside them
CALLBACKS: set = set()
#: the signals received inside the block, in order (the first decides the exit status)
_RECEIVED: list[int] = []
#: set once :class:`Interrupted` was raised: later signals are ignored
_RAISED: list[int] = []


class Interrupted(KeyboardInterrupt):
    """The command was interrupted by signal ``signum``; it exits with 128 + signum."""

    def __init__(self, signum: int = signal.SIGINT):
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)
        self.exit_code = 128 + self.signum


def from_c(*functions) -> None:
    """Register functions (or every method of a class) that C code calls back."""
    for fn in functions:
        if isinstance(fn, type):
            CALLBACKS.update(v.__code__ for v in vars(fn).values() if hasattr(v, "__code__"))
        else:
            CALLBACKS.add(fn.__code__)


def _inside_callback(frame) -> bool:
    """True when ``frame`` (or one of the few frames above it) is a registered callback's."""
    for _ in range(8):
        if frame is None:
            return False
        if frame.f_code in CALLBACKS:
            return True
        frame = frame.f_back
    return False


def _starting(signum, frame):
    """A signal while the command line's modules are imported (before :func:`signals_as_exceptions`
    takes signals): nothing was done yet; end at once, in one line."""
    os.write(2, b"interrupted while starting; nothing was done\n")
    os._exit(128 + signum)


def exit_at_once_while_starting() -> None:
    """When this process is the ``ailc`` command (``ailc ...`` or ``python -m ailc ...``; never a
    program that imports ailc as a library), make SIGINT and SIGTERM end it at once, in one line,
    until :func:`signals_as_exceptions` takes them: the second or so of imports before it, where
    Python's default would print a KeyboardInterrupt traceback."""
    argv = list(getattr(sys, "orig_argv", sys.argv))  # (the interpreter's own: python -m ailc)
    m = argv.index("-m") if "-m" in argv else -2
    name = os.path.basename(sys.argv[0]) if sys.argv else ""
    command_line = argv[m + 1 : m + 2] == ["ailc"] or name in ("ailc", "ailc.exe")
    if command_line and threading.current_thread() is threading.main_thread():
        for s in (signal.SIGINT, signal.SIGTERM):
            if signal.getsignal(s) in (signal.default_int_handler, signal.SIG_DFL):
                signal.signal(s, _starting)


def pending() -> int | None:
    """The signal received and not raised yet (None: none)."""
    return _RECEIVED[0] if _RECEIVED and not _RAISED else None


def check() -> None:
    """A safe point: raise :class:`Interrupted` if a signal arrived and was not raised yet."""
    signum = pending()
    if signum is not None:
        _RAISED.append(signum)
        raise Interrupted(signum)


def _handler(signum, frame):
    if _RAISED:
        return
    _RECEIVED.append(signum)
    if len(_RECEIVED) == 1 or _inside_callback(frame):
        return  # recorded: raised at the next safe point (:func:`check`) or when the block ends
    _RAISED.append(_RECEIVED[0])  # a second signal: at once (the first one's status)
    raise Interrupted(_RECEIVED[0])


@contextmanager
def signals_as_exceptions():
    """SIGINT and SIGTERM raise :class:`Interrupted` inside the block (main thread only), at its
    safe points (:func:`check`), at once on a second signal, and at the latest when the block
    ends (a signal that arrived and was not raised: the block's work is done, but the command
    was asked to end, and says so). Once one was raised, later ones are ignored, also after the
    block (the process is ending: a second Ctrl-C must not turn its orderly end into a traceback)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _RECEIVED.clear()
    _RAISED.clear()
    old = {s: signal.signal(s, _handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    except KeyboardInterrupt:
        raise
    except BaseException as err:
        if _RECEIVED:  # the signal, not what happened after it arrived, is why the command ends
            _RAISED.append(_RECEIVED[0])
            raise Interrupted(_RECEIVED[0]) from err
        raise
    else:
        if _RECEIVED:  # no safe point took it, or a callback swallowed its raise: not lost
            _RAISED.append(_RECEIVED[0])
            late = Interrupted(_RECEIVED[0])
            late.message = (  # (what the command line prints)
                f"interrupted ({late}) as the command ended; it had done its work first"
            )
            raise late
    finally:
        for s, h in old.items():
            signal.signal(s, signal.SIG_IGN if _RECEIVED else h)
        _RECEIVED.clear()  # (outside the block no check raises: a later block starts afresh)
        _RAISED.clear()
