"""The cached fast paths of the JSBSim step (the recipe is :mod:`ailc.kernels.jit`'s): the trial loop of the
native step (:func:`jsbsim_bridge.kernel.step_native`) with the AILC, and the same behind the
scenario's sensor and actuator models (the disturbed step around the native one, and its loop).
Imported by the plant when it hands out its kernel (numba), so they are registered before a trial
flies. The undisturbed loop inlines the controller and the step (below: not for the calls, for the
reference counting a call brings); the disturbed one calls them. The loops are compiled without
numba's reference counting (:data:`ailc.kernels.jit.LOOP_OPTIONS` says why).
"""

from __future__ import annotations

import numba as nb

from ailc.kernels import jit
from ailc.kernels.ailc import controller_step
from ailc.kernels.disturbed import actuate, compose, observe
from ailc.kernels.loop import fly_trial, no_io, no_post, sample_step
from jsbsim_bridge.kernel import step_native

__all__ = ["disturbed_native_step"]

#: the controller inlined into the undisturbed loop (numba IR inlining): a call to the separately
#: compiled kernel counts the references of every array it takes out of its records (atomic
#: operations, ~0.3 us a sample), which the loop compiled without reference counting avoids
_controller_inline = nb.njit(inline="always")(controller_step.py_func)
_step_inline = nb.njit(inline="always")(step_native.py_func)  # (it takes its arrays out of a tuple)


@nb.njit(cache=True, inline="always")
def _sample_ailc(ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last):
    return sample_step(
        _step_inline,
        no_post,
        _controller_inline,
        ph,
        pp,
        ch,
        cp,
        readings,
        x,
        t,
        yr,
        yr_dot,
        max_abs_u,
        trace,
        telem,
        n,
        last,
    )


@nb.njit(**jit.LOOP_OPTIONS)
def _fly_ailc(ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem):
    return fly_trial(
        _sample_ailc, no_io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem
    )


@nb.njit(cache=True)
def disturbed_native_step(handle, params, u, n, x, telem):
    """The disturbed step around the native one (:func:`ailc.kernels.disturbed.compose`)."""
    return compose(actuate, step_native, observe, handle, params, u, n, x, telem)


@nb.njit(**jit.LOOP_OPTIONS)
def _sample_disturbed_ailc(ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last):
    return sample_step(
        disturbed_native_step,
        no_post,
        controller_step,
        ph,
        pp,
        ch,
        cp,
        readings,
        x,
        t,
        yr,
        yr_dot,
        max_abs_u,
        trace,
        telem,
        n,
        last,
    )


@nb.njit(**jit.LOOP_OPTIONS)
def _fly_disturbed_ailc(ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem):
    return fly_trial(
        _sample_disturbed_ailc, no_io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem
    )


jit.guard(_sample_ailc, _fly_ailc, disturbed_native_step, _sample_disturbed_ailc, _fly_disturbed_ailc)
jit.register_loop(step_native, controller_step, _fly_ailc, compile_s=30.0)
jit.register_step("disturbed", step_native, disturbed_native_step)
jit.register_loop(disturbed_native_step, controller_step, _fly_disturbed_ailc)
