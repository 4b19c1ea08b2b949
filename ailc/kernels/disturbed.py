"""The kernel of :class:`ailc.plants.disturbed.Disturbed` (its stages are described there): the
actuator and sensor models around the inner plant's step, compiled around a compiled step (or
the compiled halves of a :class:`~ailc.kernels.types.SplitStep`), plain Python around a Python
one. Imported when a trial flies (numba), not when the plant is built.

The composition (:func:`compose`: actuate, the inner step, observe) is written once and takes its
stages as arguments; its handle and params are :class:`~ailc.plants.disturbed.DisturbedHandle`
and :class:`~ailc.plants.disturbed.DisturbedParams`. Around a compiled step it is compiled in
each process (a closure over the step, which numba cannot cache), except around a step with a
cached specialisation: a module-level function that names its kernels as globals, declared by
the inner step's package (``ailc.kernels.fastpaths`` around the reduced model's, ``jsbsim_bridge.fastpaths``
around JSBSim's native one) and registered with :func:`ailc.kernels.jit.register_step` under "disturbed".
"""

from __future__ import annotations

import functools

import numba as nb

from ailc.kernels import jit, sensing
from ailc.kernels.types import SplitStep

__all__ = ["disturbed_step", "compose", "actuate", "observe", "sense"]

#: the sensor's reading of one channel (:func:`ailc.kernels.sensing.sense`), compiled
sense = nb.njit(cache=True, inline="always")(sensing.sense)


@nb.njit(cache=True, inline="always")
def actuate(handle, params, u, n, telem):
    """Stage 1 (and the telemetry of the true state before the sample); returns the applied u."""
    if params.c_gust >= 0:  # (numba does not check bounds: guard every index)
        telem[n, params.c_gust] = params.gust[n] if n < params.gust.shape[0] else 0.0
    if params.c_u >= 0:
        m = params.d_u + 1
        handle.ring_u[n % m] = u
        lag = handle.lag
        lag[0] = params.a_lag * lag[0] + (1.0 - params.a_lag) * handle.ring_u[(n - params.d_u) % m]
        u = params.gain * lag[0]
        telem[n, params.c_u] = u
    c_x, truex = params.c_x, handle.truex
    if c_x >= 0:
        telem[n, c_x], telem[n, c_x + 1], telem[n, c_x + 2] = truex[0], truex[1], truex[2]
    return u


@nb.njit(cache=True, inline="always")
def observe(handle, params, n, x):
    """Stage 3: the state the controller sees at sample n + 1 into x (when a sensor model is on)."""
    if params.c_x < 0:
        return
    ring_x, truex, noise = handle.ring_x, handle.truex, params.noise
    m = params.d_x + 1
    j = (n + 1) % m
    ring_x[j, 0], ring_x[j, 1], ring_x[j, 2] = truex[0], truex[1], truex[2]
    i = (n + 1 - params.d_x) % m  # a slot not yet written holds the reset state
    drawn = n + 1 < noise.shape[0]
    for c in range(3):
        x[c] = sense(ring_x[i, c], params.bias[c], noise[n + 1, c] if drawn else 0.0, params.quantum[c])


@nb.njit(cache=True, inline="always")
def no_actuate(handle, params, u, n, telem):
    """The first stage of the ``post`` half of a split step (u is the simulator's readings)."""
    return u


@nb.njit(cache=True, inline="always")
def no_observe(handle, params, n, x):
    """The last stage of the ``pre`` half of a split step."""
    return


@nb.njit(inline="always")
def compose(first, inner, last, handle, params, u, n, x, telem):
    """``first`` (:func:`actuate`), the inner plant's step (or half step) ``inner`` writing the true
    state (into the handle's ``truex`` when a sensor model is on, else into ``x``), ``last``
    (:func:`observe`: the measured state into ``x``); returns the inner step's status."""
    u = first(handle, params, u, n, telem)
    status = inner(handle.inner, params.inner, u, n, handle.truex if params.c_x >= 0 else x, telem)
    last(handle, params, n, x)
    return status


def _bound(join, first, inner, last):
    """The step (handle, params, u, n, x, telem) of ``join`` (:func:`compose`) with its stages."""

    def step(handle, params, u, n, x, telem):
        return join(first, inner, last, handle, params, u, n, x, telem)

    return step


def disturbed_step(inner_step):
    """The step of :class:`Disturbed` around ``inner_step``: its cached specialisation if its
    package declared one, else compiled if ``inner_step`` is, a :class:`~ailc.kernels.types.SplitStep`
    with compiled halves around a split one's, else Python."""
    return jit.cached_step("disturbed", inner_step) or _generic(inner_step)


@functools.lru_cache(maxsize=None)
def _generic(inner_step):
    """The step around ``inner_step`` without a specialisation (:func:`disturbed_step`)."""
    split = isinstance(inner_step, SplitStep)
    compiled = jit.is_compiled(inner_step.pre if split else inner_step)
    stages = (compose, actuate, observe, no_actuate, no_observe)  # (in Python, observe calls the
    # compiled sense: cached)
    join, first, last, none_first, none_last = stages if compiled else (f.py_func for f in stages)
    wrap = nb.njit if compiled else (lambda f: f)
    if not split:
        return wrap(_bound(join, first, inner_step, last))
    return SplitStep(
        wrap(_bound(join, first, inner_step.pre, none_last)),
        inner_step.io,
        wrap(_bound(join, none_first, inner_step.post, last)),
        inner_step.readings0,
    )


jit.guard(sense, actuate, observe, no_actuate, no_observe)
