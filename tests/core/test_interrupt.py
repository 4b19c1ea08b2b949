"""Signals that arrive while C code calls back into Python (ailc.core.interrupt.from_c) are delivered
again once the callback returned, as one re-delivery however many arrive in a row."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from ailc.core import interrupt


def _callback(n_signals: int) -> None:
    for _ in range(n_signals):
        os.kill(os.getpid(), signal.SIGINT)  # handled at the next bytecode: inside this callback
        time.sleep(0.001)


interrupt.from_c(_callback)


def test_signals_in_a_callback_are_delivered_once_after_it(monkeypatch):
    started = []

    class CountingTimer(threading.Timer):
        def start(self):
            started.append(self)
            super().start()

    monkeypatch.setattr(interrupt.threading, "Timer", CountingTimer)
    with pytest.raises(interrupt.Interrupted) as err:
        with interrupt.signals_as_exceptions():
            _callback(5)  # nothing is raised in here
            returned = True
            time.sleep(2.0)  # the re-delivered signal lands here
    assert returned and err.value.exit_code == 130
    assert len(started) == 1  # five signals, one re-delivery
