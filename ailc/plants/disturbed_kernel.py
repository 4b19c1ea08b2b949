"""The kernel of :class:`ailc.plants.disturbed.Disturbed` (its stages are described there): the
actuator and sensor models around the inner plant's step, compiled around a compiled step (or
the compiled halves of a :class:`~ailc.plants.base.SplitStep`), plain Python around a Python
one. Imported when a trial flies (numba), not when the plant is built.
"""

from __future__ import annotations

import functools

import numba as nb

from .base import SplitStep
from .disturbed import _sense

__all__ = ["disturbed_step"]


@functools.lru_cache(maxsize=None)
def _stages(compiled: bool):
    """(actuate, observe): stages 1 and 3 of the module docstring, compiled or plain Python."""
    sense = nb.njit(cache=True, inline="always")(_sense) if compiled else _sense

    def actuate(handle, params, u, n, telem):
        """Stage 1 (and the telemetry of the true state before the sample); returns the applied u."""
        inner_handle, ring_u, lag, ring_x, truex = handle
        inner_params, gust, c_gust, d_u, a_lag, gain, c_u, noise, bias, quantum, d_x, c_x = params
        if c_gust >= 0:                  # (numba does not check bounds: guard every index)
            telem[n, c_gust] = gust[n] if n < gust.shape[0] else 0.0
        if c_u >= 0:
            m = d_u + 1
            ring_u[n % m] = u
            lag[0] = a_lag * lag[0] + (1.0 - a_lag) * ring_u[(n - d_u) % m]
            u = gain * lag[0]
            telem[n, c_u] = u
        if c_x >= 0:
            telem[n, c_x], telem[n, c_x + 1], telem[n, c_x + 2] = truex[0], truex[1], truex[2]
        return u

    def observe(handle, params, n, x):
        """Stage 3: the state the controller sees at sample n + 1 into x (when a sensor model is on)."""
        inner_handle, ring_u, lag, ring_x, truex = handle
        inner_params, gust, c_gust, d_u, a_lag, gain, c_u, noise, bias, quantum, d_x, c_x = params
        if c_x < 0:
            return
        m = d_x + 1
        j = (n + 1) % m
        ring_x[j, 0], ring_x[j, 1], ring_x[j, 2] = truex[0], truex[1], truex[2]
        i = (n + 1 - d_x) % m            # a slot not yet written holds the reset state
        drawn = n + 1 < noise.shape[0]
        for c in range(3):
            x[c] = sense(ring_x[i, c], bias[c], noise[n + 1, c] if drawn else 0.0, quantum[c])

    if compiled:
        return nb.njit(inline="always")(actuate), nb.njit(inline="always")(observe)
    return actuate, observe


@functools.lru_cache(maxsize=None)
def disturbed_step(inner_step):
    """The step of :class:`Disturbed` around ``inner_step``: compiled if that is, a
    :class:`~ailc.plants.base.SplitStep` with compiled halves around a split one's, else Python."""
    split = isinstance(inner_step, SplitStep)
    compiled = isinstance(inner_step.pre if split else inner_step, nb.core.dispatcher.Dispatcher)
    actuate, observe = _stages(compiled)

    def step(handle, params, u, n, x, telem):
        u = actuate(handle, params, u, n, telem)
        status = inner_step(handle[0], params[0], u, n, handle[4] if params[11] >= 0 else x, telem)
        observe(handle, params, n, x)
        return status

    if not split:
        return nb.njit(step) if compiled else step
    inner_pre, inner_post = inner_step.pre, inner_step.post

    def pre(handle, params, u, n, x, telem):
        u = actuate(handle, params, u, n, telem)
        return inner_pre(handle[0], params[0], u, n, handle[4] if params[11] >= 0 else x, telem)

    def post(handle, params, readings, n, x, telem):
        status = inner_post(handle[0], params[0], readings, n, handle[4] if params[11] >= 0 else x, telem)
        observe(handle, params, n, x)
        return status

    wrap = nb.njit if compiled else (lambda f: f)
    return SplitStep(wrap(pre), inner_step.io, wrap(post), inner_step.readings0)
