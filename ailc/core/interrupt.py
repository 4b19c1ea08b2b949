"""Ctrl-C and SIGTERM as one exception, raised where Python code can take it.

Inside :func:`signals_as_exceptions`, SIGINT and SIGTERM raise :class:`Interrupted` (a
KeyboardInterrupt whose ``exit_code`` is 130 or 143), so ``finally`` blocks run, atomic writes
remove their temporary files and the command exits with the status the signal means. A
signal that arrives while a Python function called back from C code runs (JSBSim's logger:
:func:`from_c`) is not raised there, where the C++ caller would turn it into a SystemError,
but delivered again a moment later, once the C code has returned.
"""

from __future__ import annotations

import os
import signal
import threading
from contextlib import contextmanager

__all__ = ["Interrupted", "from_c", "signals_as_exceptions", "CALLBACKS"]

#: code objects of Python functions that C code calls back; a signal is not raised inside them
CALLBACKS: set = set()
#: s to wait before delivering a deferred signal again
_AGAIN_S = 0.01
#: set once a signal was raised: later ones are ignored (the command is already ending)
_RAISED: list[int] = []
#: set while a deferred signal waits to be delivered again: more signals inside a callback join it
_PENDING: list[int] = []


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


def _handler(signum, frame):
    if _RAISED:
        return
    if _inside_callback(frame):
        if not _PENDING:  # (one re-delivery at a time: signals in a row must not nest handlers
            _PENDING.append(signum)  # until the callback's frame is out of _inside_callback's sight)
            timer = threading.Timer(_AGAIN_S, _again, (signum,))
            timer.daemon = True
            timer.start()
        return
    _RAISED.append(signum)
    raise Interrupted(signum)


def _again(signum: int) -> None:
    """Deliver a deferred signal again (from the timer's thread)."""
    _PENDING.clear()
    os.kill(os.getpid(), signum)


@contextmanager
def signals_as_exceptions():
    """SIGINT and SIGTERM raise :class:`Interrupted` inside the block (main thread only); once
    one was raised, later ones are ignored, also after the block (the process is ending: a
    second Ctrl-C must not turn its orderly end into a traceback)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _RAISED.clear()
    _PENDING.clear()
    old = {s: signal.signal(s, _handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, signal.SIG_IGN if _RAISED else h)
