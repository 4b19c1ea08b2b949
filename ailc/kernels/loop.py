"""The compiled template of the one trial loop (:mod:`ailc.flying.trial` drives it): one sample
function per sample (:func:`sample_step`: the plant's ``post``, the controller, the u check, the
plant's ``pre``) and the loop over the trial's samples (:func:`fly_trial`). Both are inlined
into the loop compiled for a plant and a controller (cached where a package declares it:
:mod:`ailc.kernels.jit`, ``ailc.kernels.fastpaths``). Imported when a trial flies (numba), not when a plant or
a controller is built.
"""

from __future__ import annotations

import numba as nb

from ailc.kernels.types import STOP_U

__all__ = ["no_post", "no_io", "sample_step", "fly_trial"]


@nb.njit(cache=True)
def no_post(handle, params, readings, n, x, telem):
    """The ``post`` of a plant whose step does it all (nothing left to do)."""
    return 0


@nb.njit(cache=True)
def no_io(n):
    """The I/O of a plant that has none (readings: one unused float)."""
    return (0.0,)


@nb.njit(inline="always")
def sample_step(
    pre, post, ctl_step, ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last
):
    """End sample n-1 (``post`` on its ``readings``; not for n = 0), then, unless ``last``, the
    controller at sample n, the u check and ``pre`` of sample n. Returns (stop code, samples
    completed): code 0 to go on; samples completed counts the sample whose trace row shows the stop.
    """
    if n > 0:
        status = post(ph, pp, readings, n - 1, x, telem)
        if status != 0:
            return status, n
    if last:
        return 0, n
    u = ctl_step(ch, cp, x, t, yr, yr_dot, trace, n)
    if not abs(u) <= max_abs_u:  # also catches NaN
        return STOP_U, n + 1
    status = pre(ph, pp, u, n, x, telem)
    if status != 0:
        return status, n + 1
    return 0, n + 1


@nb.njit(inline="always")
def fly_trial(sample, io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem):
    """Fly one trial of ``len(yr)`` samples. Returns (samples completed, stop code).

    ``sample``: the sample function (:func:`ailc.flying.trial.sample_function`) of the plant kernel (ph,
    pp) and the controller kernel (ch, cp) (:class:`ailc.kernels.types.Kernel`); ``io``: the
    plant's I/O (:func:`no_io` when none) and ``readings`` the type of what it returns; x :
    measured initial state (3,), updated in place; yr, yr_dot : the reference at t = n dt
    (arrays, or lists in the Python loop); max_abs_u (rad): divergence bound on u; trace : (N,
    len(controller.trace_labels)); telem : (N, n_telemetry). The sample that breaks a bound is
    recorded in trace, then the loop stops.
    """
    n_samples = len(yr)
    for n in range(n_samples):
        code, done = sample(
            ph, pp, ch, cp, readings, x, n * dt, yr[n], yr_dot[n], max_abs_u, trace, telem, n, False
        )
        if code != 0:
            return done, code
        readings = io(n)
    code, done = sample(
        ph, pp, ch, cp, readings, x, n_samples * dt, 0.0, 0.0, max_abs_u, trace, telem, n_samples, True
    )
    return n_samples, code
