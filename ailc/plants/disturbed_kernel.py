"""The kernel of :class:`ailc.plants.disturbed.Disturbed` (its stages are described there): the
actuator and sensor models around the inner plant's step, compiled around a compiled step (or
the compiled halves of a :class:`~ailc.plants.base.SplitStep`), plain Python around a Python
one. Imported when a trial flies (numba), not when the plant is built.

The composition (:func:`compose`: actuate, the inner step, observe) is written once and takes its
stages as arguments. Around a compiled step it is compiled in each process (a closure over the
step, which numba cannot cache), except around a step with a cached specialisation: a module-level
function that names its kernels as globals (:data:`reduced_step`, around the reduced model's;
another package registers its own, :func:`register_step`; jsbsim_bridge.kernel), so that the trial
loop around it can be cached too (:func:`ailc.trial.register_loop`; here with the AILC controller, as
ailc.trial's loop of the undisturbed reduced model, but the controller not inlined: compile time).
"""

from __future__ import annotations

import functools

import numba as nb

from .. import trial
from ..control.ailc_kernel import controller_step
from . import disturbed, reduced_kernel
from .base import SplitStep
from .disturbed import _sense
from .reduced_kernel import _reduced_step

__all__ = ["disturbed_step", "compose", "actuate", "observe", "register_step", "reduced_step"]

sense = nb.njit(cache=True, inline="always")(_sense)


@nb.njit(cache=True, inline="always")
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


@nb.njit(cache=True, inline="always")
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
    state (into the handle's slot when a sensor model is on, else into ``x``), ``last``
    (:func:`observe`: the measured state into ``x``); returns the inner step's status."""
    u = first(handle, params, u, n, telem)
    status = inner(handle[0], params[0], u, n, handle[4] if params[11] >= 0 else x, telem)
    last(handle, params, n, x)
    return status


def _bound(join, first, inner, last):
    """The step (handle, params, u, n, x, telem) of ``join`` (:func:`compose`) with its stages."""
    def step(handle, params, u, n, x, telem):
        return join(first, inner, last, handle, params, u, n, x, telem)
    return step


@nb.njit(cache=True)
def reduced_step(handle, params, u, n, x, telem):
    """The disturbed step around the reduced model's (cached: names its kernels as globals)."""
    return compose(actuate, _reduced_step, observe, handle, params, u, n, x, telem)


_SPECIALISED = {_reduced_step: reduced_step}


def register_step(inner_step, step) -> None:
    """Use ``step``, a cached specialisation of :func:`compose` between :func:`actuate` and
    :func:`observe` around the compiled ``inner_step``, as the disturbed step around it."""
    _SPECIALISED[inner_step] = step


def disturbed_step(inner_step):
    """The step of :class:`Disturbed` around ``inner_step``: its cached specialisation if it has one,
    else compiled if ``inner_step`` is, a :class:`~ailc.plants.base.SplitStep` with compiled halves
    around a split one's, else Python."""
    return _SPECIALISED.get(inner_step) or _generic(inner_step)


@functools.lru_cache(maxsize=None)
def _generic(inner_step):
    """The step around ``inner_step`` without a specialisation (:func:`disturbed_step`)."""
    split = isinstance(inner_step, SplitStep)
    compiled = isinstance(inner_step.pre if split else inner_step, nb.core.dispatcher.Dispatcher)
    stages = (compose, actuate, observe, no_actuate, no_observe)     # (in Python, observe calls the
                                                                      # compiled sense: cached)
    join, first, last, none_first, none_last = stages if compiled else (f.py_func for f in stages)
    wrap = nb.njit if compiled else (lambda f: f)
    if not split:
        return wrap(_bound(join, first, inner_step, last))
    return SplitStep(wrap(_bound(join, first, inner_step.pre, none_last)), inner_step.io,
                     wrap(_bound(join, none_first, inner_step.post, last)), inner_step.readings0)


@nb.njit(cache=True)
def _sample_reduced_ailc(ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last):
    return trial.sample_step(reduced_step, trial.no_post, controller_step, ph, pp, ch, cp, readings, x, t, yr,
                             yr_dot, max_abs_u, trace, telem, n, last)


@nb.njit(cache=True)
def _fly_reduced_ailc(ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem):
    return trial.fly_trial(_sample_reduced_ailc, trial.no_io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt,
                           max_abs_u, trace, telem)


#: the modules whose code every cached disturbed step compiles in, besides its inner step's
SOURCES = (disturbed,)
trial.drop_stale(observe, *SOURCES)
trial.drop_stale(reduced_step, *SOURCES, reduced_kernel)
for _d in (_sample_reduced_ailc, _fly_reduced_ailc):
    trial.drop_stale(_d, *trial.KERNEL_SOURCES, trial, *SOURCES, reduced_kernel)
trial.register_loop(reduced_step, controller_step, _fly_reduced_ailc)
