"""The one per-sample trial loop, shared by every plant and every controller.

:func:`fly_trial` is written once. A sample is one call of a *sample function* (made by
:func:`sample_step` from the plant's and the controller's kernels): it ends the previous
sample (the plant's ``post``), runs the controller, checks u and starts this sample (the
plant's ``pre``, for a compiled plant its whole step); between two such calls the loop runs
the plant's simulator I/O, if it has any (:class:`ailc.plants.base.SplitStep`).

- A compiled plant (the reduced model; JSBSim through its C++ entry points): the loop runs
  compiled end to end; for the plant and controller kernels the project ships, a cached
  specialisation is used (no compilation in a new process; :func:`register_loop`).
- A plant with a :class:`~ailc.plants.base.SplitStep` (JSBSim where its C++ objects cannot
  be reached): the loop runs as plain Python (``fly_trial.py_func``) and makes one compiled
  call per sample, through the compiled function's entry point (the Python dispatcher costs
  ~0.3 us a call), then the I/O.
- Any other Python step: the same loop and sample function as plain Python.

This module and the kernels it names import numba; they are imported when a trial flies (the
campaign loop), never by building a plant or a controller (``ailc validate``).
"""

from __future__ import annotations

import functools
import os

import numba as nb
import numpy as np

from . import laws, rbf_kernel
from .control import ailc_kernel, ailc_layout, base_kernel
from .control.ailc_kernel import controller_step
from .plants import reduced_kernel
from .plants.base import SplitStep
from .plants.reduced_kernel import _reduced_step

__all__ = ["fly_trial", "run_trial", "fly", "sample_step", "sample_function", "register_loop",
           "drop_stale", "KERNEL_SOURCES", "STOP_NONE", "STOP_U"]

#: stop codes returned by fly_trial (a positive code is the plant's own status)
STOP_NONE = 0
STOP_U = -1          # u non-finite or beyond its bound (a controller returns NaN for a state beyond
                     # its bounds)


@nb.njit(cache=True)
def no_post(handle, params, readings, n, x, telem):
    """The ``post`` of a plant whose step does it all (nothing left to do)."""
    return 0


@nb.njit(cache=True)
def no_io(n):
    """The I/O of a plant that has none (readings: one unused float)."""
    return (0.0,)


@nb.njit(inline="always")
def sample_step(pre, post, ctl_step, ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem,
                n, last):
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
    if not abs(u) <= max_abs_u:            # also catches NaN
        return STOP_U, n + 1
    status = pre(ph, pp, u, n, x, telem)
    if status != 0:
        return status, n + 1
    return 0, n + 1


@nb.njit(inline="always")     # inlined into the cached specialisations below
def fly_trial(sample, io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem):
    """Fly one trial of ``len(yr)`` samples. Returns (samples completed, stop code).

    ``sample``: the sample function (:func:`sample_function`) of the plant kernel (ph, pp)
    and the controller kernel (ch, cp) (:class:`ailc.plants.base.Kernel`); ``io``: the plant's
    I/O (:func:`no_io` when none) and ``readings`` the type of what it returns; x : measured
    initial state (3,), updated in place; yr, yr_dot : the reference at t = n dt (arrays, or
    lists in the Python loop); max_abs_u (rad): divergence bound on u; trace : (N,
    len(controller.trace_labels)); telem : (N, n_telemetry). The sample that breaks a bound
    is recorded in trace, then the loop stops.
    """
    n_samples = len(yr)
    for n in range(n_samples):
        code, done = sample(ph, pp, ch, cp, readings, x, n * dt, yr[n], yr_dot[n], max_abs_u, trace, telem,
                            n, False)
        if code != 0:
            return done, code
        readings = io(n)
    code, done = sample(ph, pp, ch, cp, readings, x, n_samples * dt, 0.0, 0.0, max_abs_u, trace, telem,
                        n_samples, True)
    return n_samples, code


@functools.lru_cache(maxsize=None)
def _compiled_sample(pre, post, ctl_step):
    @nb.njit
    def sample(ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last):
        return sample_step(pre, post, ctl_step, ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace,
                           telem, n, last)
    return sample


@functools.lru_cache(maxsize=None)
def _compiled_loop(sample):
    """:func:`fly_trial` compiled for ``sample`` (in each process: not cached), called as the cached
    specialisations are."""
    @nb.njit
    def loop(ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem):
        return fly_trial(sample, no_io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem)
    return loop


@functools.lru_cache(maxsize=None)
def _python_sample(pre, post, ctl_step):
    def sample(ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last):
        return sample_step.py_func(pre, post, ctl_step, ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u,
                                   trace, telem, n, last)
    return sample


# Cached specialisations for the kernels the project ships: numba cannot cache a function that
# takes compiled functions as arguments, so these name them as globals (one line each, the loop
# and the sample function are the ones above). Numba checks only a cached function's own file:
# :func:`drop_stale` below recompiles them when a file they compile in is newer. Another package
# registers its own (:func:`register_loop`; jsbsim_bridge.kernel).
# The kernels are inlined into them (numba IR inlining): the calls between compiled functions cost
# ~20% of a reduced-model sample (benchmarks/bench.py: 1.25x its floor inlined, ~1.5x not), but
# compiling the inlined loop costs ~40 s of CPU once per change of a kernel file (then cached)
# instead of ~4 s. INLINE = False trades the speed for the compile time.
INLINE = True
_controller_inline = nb.njit(inline="always")(controller_step.py_func) if INLINE else controller_step
_reduced_inline = nb.njit(inline="always")(_reduced_step.py_func) if INLINE else _reduced_step


@nb.njit(cache=True, inline="always")
def _sample_reduced_ailc(ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last):
    return sample_step(_reduced_inline, no_post, _controller_inline, ph, pp, ch, cp, readings, x, t, yr,
                       yr_dot, max_abs_u, trace, telem, n, last)


@nb.njit(cache=True)
def _fly_reduced_ailc(ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem):
    return fly_trial(_sample_reduced_ailc, no_io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u,
                     trace, telem)


_CACHED = {(_reduced_step, controller_step): _fly_reduced_ailc}


def register_loop(plant_step, ctl_step, loop) -> None:
    """Fly trials of the kernel steps ``plant_step`` and ``ctl_step`` with ``loop``, a cached
    specialisation of :func:`fly_trial` for them (called as ``loop(ph, pp, ch, cp, readings, x, yr,
    yr_dot, dt, max_abs_u, trace, telem)``, the arguments of :func:`fly_trial` after ``io``)."""
    _CACHED[(plant_step, ctl_step)] = loop


def drop_stale(dispatcher, *modules) -> None:
    """Drop ``dispatcher``'s numba cache when one of ``modules`` (whose code it compiles in) is newer
    than the cache's index: numba itself checks only the file that defines the function."""
    try:
        index = dispatcher._cache._cache_file._index_path
        if os.path.exists(index) and os.path.getmtime(index) < max(os.path.getmtime(m.__file__)
                                                                    for m in modules):
            dispatcher._cache.flush()
    except (AttributeError, OSError):       # (numba's internals moved: then its own check only)
        pass


#: the modules whose code a specialisation with the AILC controller compiles in (with the plant's):
#: the laws, the networks, sample_head, the slots of mem and lay, the controller's kernel
KERNEL_SOURCES = (laws, rbf_kernel, base_kernel, ailc_layout, ailc_kernel)
drop_stale(controller_step, laws, rbf_kernel, base_kernel, ailc_layout)
for _d in (_sample_reduced_ailc, _fly_reduced_ailc):
    drop_stale(_d, *KERNEL_SOURCES, reduced_kernel)


def _compiled(f) -> bool:
    return isinstance(f, nb.core.dispatcher.Dispatcher)


def entry_point(dispatcher, *args):
    """The compiled entry point of ``dispatcher`` for ``args`` (compiling it if need be): the
    same machine code, called without the dispatcher's type matching."""
    sig = tuple(nb.typeof(a) for a in args)
    dispatcher.compile(sig)
    return dispatcher.overloads[sig].entry_point


def sample_function(plant_step, ctl_step):
    """(sample, io, readings0, compiled_loop) for a plant step and a controller step (see the
    module docstring); compiled_loop is a compiled :func:`fly_trial` or None (use its py_func)."""
    if isinstance(plant_step, SplitStep) and _compiled(plant_step.pre) and _compiled(ctl_step):
        return _compiled_sample(plant_step.pre, plant_step.post, ctl_step), plant_step.io, \
            plant_step.readings0, None
    if _compiled(plant_step) and _compiled(ctl_step):
        sample = _compiled_sample(plant_step, no_post, ctl_step)
        return sample, no_io, (0.0,), _CACHED.get((plant_step, ctl_step)) or _compiled_loop(sample)
    return _python_sample(plant_step, no_post.py_func, ctl_step), no_io.py_func, (0.0,), None


def run_trial(plant, controller, ref: np.ndarray, max_abs_u: float, max_abs_x, trace: np.ndarray,
              telem: np.ndarray) -> tuple[int, int, np.ndarray]:
    """Reset ``plant`` and fly one trial with ``controller`` (already prepared by begin_trial).

    ``ref`` is (N, 2): yr, yr_dot at t = n dt. A measured state beyond ``max_abs_x`` stops
    the trial (the controller refuses it). Returns (samples completed, stop code, measured
    initial state).
    """
    x0 = np.asarray(plant.reset(), dtype=float)
    controller.set_state_bounds(max_abs_x)
    done, code = fly(plant.kernel(), controller.kernel(), x0.copy(), ref, plant.dt, max_abs_u, trace, telem)
    return done, code, x0


def fly(plant_kernel, ctl_kernel, x: np.ndarray, ref: np.ndarray, dt: float, max_abs_u: float,
        trace: np.ndarray, telem: np.ndarray) -> tuple[int, int]:
    """Fly one trial from the measured state ``x`` (3,) of a plant just reset, on the plant's and
    the controller's kernels (what :func:`run_trial` does after the reset); ``dt`` (s) the
    sample period. Returns (samples completed, stop code)."""
    (pstep, ph, pp), (cstep, ch, cp) = plant_kernel, ctl_kernel
    yr, yr_dot = np.ascontiguousarray(ref[:, 0]), np.ascontiguousarray(ref[:, 1])
    sample, io, readings, loop = sample_function(pstep, cstep)
    max_abs_u = float(max_abs_u)
    if loop is not None:
        done, code = loop(ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem)
        return int(done), int(code)
    # the loop as plain Python: Python floats index and dispatch faster than numpy scalars
    yr, yr_dot = yr.tolist(), yr_dot.tolist()
    if _compiled(sample):
        sample = entry_point(sample, ph, pp, ch, cp, readings, x, 0.0, 0.0, 0.0, max_abs_u, trace, telem, 0,
                             False)
    done, code = fly_trial.py_func(sample, io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace,
                                   telem)
    return int(done), int(code)
