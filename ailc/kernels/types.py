"""The types a trial is flown with, below every plant, controller and loop: :class:`Kernel`,
:class:`SplitStep`, the state labels, the one status space of a trial and :class:`Flight`,
what flying a trial returns (sampled, :mod:`ailc.flying.trial`, or continuous, :mod:`ailc.flying.continuous`).
This module imports nothing of the project.
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple, Protocol

import numpy as np

__all__ = [
    "Kernel",
    "SplitStep",
    "STATE_LABELS",
    "Flight",
    "TrialFlier",
    "STATUS_OK",
    "STOP_U",
    "STOP_BOUND",
    "STOP_SOLVER",
]

#: Labels of the measured state vector, in order; units rad, rad, rad/s.
STATE_LABELS = ("gamma", "alpha", "q")

# The one status space of a trial. 0: the sample (or trial) went on; > 0: the plant's own status
# (explained by Plant.status_message); < 0: the trial loop's own stops.
STATUS_OK = 0
#: u non-finite or beyond its bound (a controller returns NaN for a state beyond its bounds)
STOP_U = -1
#: continuous time: a divergence bound (u, a state, or not finite) crossed, located by the solver
STOP_BOUND = -2
#: continuous time: the integrator failed (its step size collapsed)
STOP_SOLVER = -3


class Kernel(NamedTuple):
    """A per-sample function and its arguments: ``step(handle, params, ...)``.

    ``handle`` is the mutable state the step advances, ``params`` its constants. Plants and
    controllers both hand their kernel to the one trial loop (:func:`ailc.flying.trial.fly`).
    """

    step: Callable[..., Any]
    handle: Any
    params: Any


class SplitStep(NamedTuple):
    """A plant step split around its simulator I/O; calling it is the complete step.

    ``pre(handle, params, u, n, x, telem) -> int`` (compiled) starts sample n with u held
    (leaves what the I/O sends in ``handle``); ``io(n) -> readings`` (Python) talks to the
    simulator and returns a tuple of floats (``readings0`` has its type);
    ``post(handle, params, readings, n, x, telem) -> int`` (compiled) ends sample n: the
    measured state into x, telemetry row n, the status. A non-zero status from ``pre`` skips
    the I/O and ``post``.
    """

    pre: Callable[..., int]
    io: Callable[[int], tuple]
    post: Callable[..., int]
    readings0: tuple

    def __call__(self, handle, params, u, n, x, telem) -> int:
        status = self.pre(handle, params, u, n, x, telem)
        if status != 0:
            return status
        return self.post(handle, params, self.io(n), n, x, telem)


class Flight(NamedTuple):
    """One trial flown: ``samples`` trace rows written (the last one shows the stop, if any),
    ``code`` in the status space above (0: it ran to the end), ``x0`` the measured initial
    state (rad, rad, rad/s), ``reason`` why it stopped in words ("" when it did not)."""

    samples: int
    code: int
    x0: np.ndarray
    reason: str = ""


class TrialFlier(Protocol):
    """How a campaign flies one trial (the sampled loop, :class:`ailc.flying.trial.SampledTrial`, or the
    continuous one, :class:`ailc.flying.continuous.ContinuousTrial`): reset ``plant``, fly ``controller``
    (prepared by its begin_trial) along ``ref`` (N, 2: y_r, y_r_dot at t = n dt, rad, rad/s) and
    write ``trace`` and ``telem``; a |u| over ``max_abs_u`` (rad) or a measured state over
    ``max_abs_x`` stops it."""

    def __call__(
        self,
        plant,
        controller,
        ref: np.ndarray,
        max_abs_u: float,
        max_abs_x,
        trace: np.ndarray,
        telem: np.ndarray,
    ) -> Flight: ...
