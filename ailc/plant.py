"""The Plant contract that both the reduced model and the JSBSim bridge honour.

A plant is sampled: :meth:`Plant.reset` puts it in the trial's initial state
(Assumption 5 of the paper) and returns the measured state; every sample the
campaign loop holds one input ``u`` for ``dt`` seconds and reads the measured
state back.

The per-sample call goes through :meth:`Plant.kernel`, which returns
``(step, handle, params)``:

``step(handle, params, u, n, x, telem) -> int``
    advances the plant one sample period ``dt`` with ``u`` (rad, nose-up
    pitch-control deflection) held, writes the measured state
    ``(gamma, alpha, q)`` (rad, rad, rad/s) into ``x`` (shape (3,)) and the
    plant's telemetry into row ``n`` of ``telem`` (shape (N, len(telemetry_labels)),
    in the units given by :attr:`Plant.telemetry_units`), and returns 0, or a
    positive status code that :meth:`Plant.status_message` explains (the
    trial is then marked diverged: an envelope exit, a NaN...).

When :attr:`Plant.jit` is true, ``step`` is a numba-compiled function and the
whole trial runs compiled (see :mod:`ailc.trial`); otherwise the same trial
loop runs as plain Python and calls ``step`` as an ordinary function.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, Callable

import numpy as np

__all__ = ["Plant", "STATE_LABELS", "check_plant"]

#: Labels of the measured state vector, in order; units rad, rad, rad/s.
STATE_LABELS = ("gamma", "alpha", "q")


class Plant(ABC):
    """Abstract sampled plant; see the module docstring for the contract."""

    #: sample period, s
    dt: float
    #: True when :meth:`kernel` returns a numba-compiled step function
    jit: bool = False
    #: names of the telemetry columns written by ``step`` (may be empty)
    telemetry_labels: tuple[str, ...] = ()
    #: units of the telemetry columns, same order
    telemetry_units: tuple[str, ...] = ()
    #: short name used in reports ("reduced", "jsbsim")
    name: str = "plant"
    #: extra per-trial columns that :meth:`trial_metrics` returns (added to trials.csv)
    trial_columns: tuple[str, ...] = ()

    @abstractmethod
    def reset(self) -> np.ndarray:
        """Return the plant to the trial's initial state; return the measured state (3,)."""

    @abstractmethod
    def kernel(self) -> tuple[Callable[..., int], Any, Any]:
        """Return ``(step, handle, params)`` for the per-sample loop (module docstring)."""

    def status_message(self, code: int) -> str:
        """Explain a non-zero status code returned by ``step``."""
        return f"plant status {code}"

    def initial_condition(self) -> np.ndarray | None:
        """The full initial state after the last :meth:`reset`, for the Assumption-5 check.

        None (the default) means the measured initial state says it all; a plant that
        measures deviations from a trim it recomputes at each reset returns the absolute state.
        """
        return None

    def trial_metrics(self, telem: np.ndarray) -> dict:
        """Per-trial figures from the trial's telemetry (N, n_tel), keyed by ``trial_columns``."""
        return {}

    def describe(self) -> dict:
        """Facts about the plant for the report (flight condition, trim, parameters)."""
        return {"plant": self.name}

    def close(self) -> None:
        """Release resources (an FDM, files). Idempotent."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    # Convenience for tests and interactive use; the campaign loop uses kernel().
    def step(self, u: float, n: int = 0, telem: np.ndarray | None = None) -> tuple[np.ndarray, int]:
        """Advance one sample with ``u`` held; return (measured state, status)."""
        step, handle, params = self.kernel()
        x = np.empty(3)
        if telem is None:
            telem = np.empty((n + 1, len(self.telemetry_labels)))
        status = step(handle, params, float(u), n, x, telem)
        return x, int(status)


def check_plant(plant: Plant, n_steps: int = 50, u: float = 0.01) -> None:
    """Check that ``plant`` honours the contract (in the spirit of Gymnasium's ``check_env``).

    Raises ``AssertionError`` naming what failed: reset returns a finite (3,)
    state; ``dt`` is positive; the kernel returns status 0 and finite states on
    a small constant input; two roll-outs after reset are bit-identical
    (Assumption 5 in its strongest form); telemetry labels and units agree.
    """
    assert plant.dt > 0, f"dt must be > 0, got {plant.dt}"
    assert len(plant.telemetry_labels) == len(plant.telemetry_units), "telemetry labels/units differ in length"

    def rollout():
        x0 = np.asarray(plant.reset(), dtype=float)
        assert x0.shape == (3,), f"reset() must return shape (3,), got {x0.shape}"
        assert np.all(np.isfinite(x0)), f"reset() returned a non-finite state {x0}"
        step, handle, params = plant.kernel()
        xs = np.empty((n_steps, 3))
        telem = np.zeros((n_steps, len(plant.telemetry_labels)))
        x = np.empty(3)
        for n in range(n_steps):
            status = step(handle, params, u, n, x, telem)
            assert status == 0, f"step {n} returned status {status}: {plant.status_message(status)}"
            xs[n] = x
        assert np.all(np.isfinite(xs)), "non-finite state during roll-out"
        return x0, xs, telem

    a = rollout()
    b = rollout()
    for name, p, q in zip(("initial state", "states", "telemetry"), a, b):
        assert np.array_equal(p, q), f"two roll-outs after reset differ in {name}: max diff {np.max(np.abs(p - q))}"
