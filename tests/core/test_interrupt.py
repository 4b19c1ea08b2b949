"""A signal is recorded where it lands and raised at a safe point (ailc.core.interrupt): never inside a
callback where Python drops the exception (a weakref's, the garbage collector's, one C code calls), and
never lost: at the latest, the block raises it when it ends."""

from __future__ import annotations

import gc
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import weakref

import pytest
from conftest import REPO

from ailc.batch.runner import PoolRunner
from ailc.core import interrupt
from ailc.core.interrupt import Interrupted, check, signals_as_exceptions


def _callback(n_signals: int) -> None:
    for _ in range(n_signals):
        os.kill(os.getpid(), signal.SIGINT)  # handled at the next bytecode: inside this callback
        time.sleep(0.001)


interrupt.from_c(_callback)


@pytest.fixture(autouse=True)
def _handlers_back():
    old = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield
    for s, h in old.items():
        signal.signal(s, h)


class _Thing:
    pass


def _weakref_fires(sig: int) -> None:
    """A weakref callback runs (as the garbage collector would run it) and the signal lands in it."""
    t = _Thing()
    weakref.ref(t, lambda _: signal.raise_signal(sig))
    ref = weakref.ref(t, lambda _: signal.raise_signal(sig))
    del t
    assert ref() is None


def test_signals_in_a_callback_from_c_are_raised_at_the_next_safe_point():
    with pytest.raises(Interrupted) as err:
        with signals_as_exceptions():
            _callback(5)  # five in a registered callback: none raised in there
            returned = True
            check()
            raise AssertionError("check() did not raise")  # pragma: no cover
    assert returned and err.value.exit_code == 130


@pytest.mark.parametrize("sig,code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_inside_a_weakref_callback_is_not_lost(sig, code, capsys):
    # before: the handler raised inside the callback, Python printed "Exception ignored in" and
    # dropped it: the loop ran to its end
    laps = 0
    with pytest.raises(Interrupted) as err:
        with signals_as_exceptions():
            for laps in range(1000):
                if laps == 3:
                    _weakref_fires(sig)
                check()
    assert err.value.exit_code == code and laps == 3
    assert "Exception ignored" not in capsys.readouterr().err


def test_a_signal_inside_a_garbage_collector_callback_is_not_lost(capsys):
    def on_gc(phase, info):
        if phase == "start":
            signal.raise_signal(signal.SIGTERM)

    gc.callbacks.append(on_gc)
    try:
        with pytest.raises(Interrupted) as err:
            with signals_as_exceptions():
                gc.collect()
                gc.callbacks.remove(on_gc)
                check()
    finally:
        if on_gc in gc.callbacks:
            gc.callbacks.remove(on_gc)
    assert err.value.exit_code == 143
    assert "Exception ignored" not in capsys.readouterr().err


def test_a_signal_no_safe_point_took_is_raised_when_the_block_ends_and_says_so():
    with pytest.raises(Interrupted) as err:
        with signals_as_exceptions():
            signal.raise_signal(signal.SIGTERM)
            done = True  # the block's work goes on to its end
    assert done and err.value.exit_code == 143
    assert "had done its work first" in err.value.message


def test_a_second_signal_raises_at_once_with_the_first_ones_status():
    with pytest.raises(Interrupted) as err:
        with signals_as_exceptions():
            signal.raise_signal(signal.SIGTERM)
            after_first = True
            signal.raise_signal(signal.SIGINT)
            raise AssertionError("the second signal did not raise")  # pragma: no cover
    assert after_first and err.value.exit_code == 143


def test_an_error_after_a_signal_ends_the_command_as_interrupted():
    with pytest.raises(Interrupted) as err:
        with signals_as_exceptions():
            signal.raise_signal(signal.SIGINT)
            raise ValueError("what the signal's arrival led to")
    assert err.value.exit_code == 130 and isinstance(err.value.__cause__, ValueError)


def test_a_pool_job_waited_for_takes_a_signal_at_once():
    threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
    t0 = time.monotonic()
    with pytest.raises(Interrupted):
        with signals_as_exceptions(), PoolRunner(2) as runner:
            runner.submit(time.sleep, 60).result()  # the pool's own wait took it only at the end
    assert time.monotonic() - t0 < 20


_CHURN = textwrap.dedent(
    """
    import sys, weakref
    import ailc.flying.campaign as c
    from ailc.cli import main

    fly = c.SampledTrial.__call__

    class Thing:
        pass

    def churning(*a, **k):  # weakref callbacks run all the time, as they do inside a search
        for _ in range(20000):
            weakref.ref(Thing(), lambda _: None)
        return fly(*a, **k)

    c.SampledTrial.__call__ = churning
    sys.exit(main(sys.argv[1:]))
    """
)


def test_sigterm_to_a_run_whose_trials_churn_weakref_callbacks_ends_it_with_143(tmp_path):
    import copy

    import yaml
    from conftest import SMALL

    s = copy.deepcopy(SMALL)
    s["time"]["T"], s["trials"], s["traces"] = 0.5, 100000, {"keep": []}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(s))
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen(
        [sys.executable, "-c", _CHURN, "run", "s.yaml", "--out", "D", "--quiet"],
        cwd=tmp_path,
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    csv = tmp_path / "D" / "trials.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not csv.exists() or csv.read_bytes().count(b"\n") < 3):
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 143, err
    assert "Traceback" not in err and "Exception ignored" not in err
    assert "are saved. Continue with: ailc run --resume D" in err
