"""The cached fast paths of the kernels ``ailc`` ships (the recipe is :mod:`ailc.kernels.jit`'s): the
trial loop of the reduced model with the AILC, and the same behind the scenario's sensor and
actuator models (the disturbed step around the reduced model's, and its loop). Imported by the
reduced model and by the disturbed wrapper when they hand out their kernel (numba), so the loop
is registered before a trial flies; another package declares its own (``jsbsim_bridge.fastpaths``).

The kernels are inlined into the undisturbed loop (numba IR inlining): the calls between
compiled functions cost ~20% of a reduced-model sample (benchmarks/bench.py: 1.25x its floor
inlined, ~1.5x not), but compiling the inlined loop costs ~40 s of CPU once per change of a
kernel file (then cached) instead of ~4 s. :data:`INLINE` = False trades the speed for the
compile time. The disturbed loop does not inline the controller (compile time).

The loops are compiled without numba's reference counting (:data:`ailc.kernels.jit.LOOP_OPTIONS`
says why).
"""

from __future__ import annotations

import numba as nb

from ailc.kernels import jit
from ailc.kernels.ailc import controller_step
from ailc.kernels.disturbed import actuate, compose, observe
from ailc.kernels.loop import fly_trial, no_io, no_post, sample_step
from ailc.kernels.reduced import reduced_step

__all__ = ["INLINE", "disturbed_reduced_step"]

INLINE = True
_controller_inline = nb.njit(inline="always")(controller_step.py_func) if INLINE else controller_step
_reduced_inline = nb.njit(inline="always")(reduced_step.py_func) if INLINE else reduced_step


@nb.njit(cache=True, inline="always")
def _sample_reduced_ailc(ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last):
    return sample_step(
        _reduced_inline,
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
def _fly_reduced_ailc(ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem):
    return fly_trial(
        _sample_reduced_ailc, no_io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem
    )


@nb.njit(cache=True)
def disturbed_reduced_step(handle, params, u, n, x, telem):
    """The disturbed step around the reduced model's (:func:`ailc.kernels.disturbed.compose`)."""
    return compose(actuate, reduced_step, observe, handle, params, u, n, x, telem)


@nb.njit(**jit.LOOP_OPTIONS)
def _sample_disturbed_reduced_ailc(
    ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last
):
    return sample_step(
        disturbed_reduced_step,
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
def _fly_disturbed_reduced_ailc(ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem):
    return fly_trial(
        _sample_disturbed_reduced_ailc,
        no_io,
        ph,
        pp,
        ch,
        cp,
        readings,
        x,
        yr,
        yr_dot,
        dt,
        max_abs_u,
        trace,
        telem,
    )


jit.guard(
    _sample_reduced_ailc,
    _fly_reduced_ailc,
    disturbed_reduced_step,
    _sample_disturbed_reduced_ailc,
    _fly_disturbed_reduced_ailc,
)
jit.register_loop(reduced_step, controller_step, _fly_reduced_ailc, compile_s=40.0 if INLINE else 5.0)
jit.register_step("disturbed", reduced_step, disturbed_reduced_step)
jit.register_loop(disturbed_reduced_step, controller_step, _fly_disturbed_reduced_ailc, compile_s=16.0)
