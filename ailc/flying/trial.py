"""The one per-sample trial loop, shared by every plant and every controller.

Its compiled template is :mod:`ailc.kernels.loop`: a sample is one call of a *sample function*
(:func:`sample_function` makes it from the plant's and the controller's kernels): it ends the
previous sample (the plant's ``post``), runs the controller, checks u and starts this sample (the
plant's ``pre``, for a compiled plant its whole step); between two such calls the loop runs the
plant's simulator I/O, if it has any (:class:`ailc.kernels.types.SplitStep`).

- A compiled plant (the reduced model; JSBSim through its C++ entry points): the loop runs
  compiled end to end; for the kernels a package declared a cached specialisation of
  (:func:`ailc.kernels.jit.cached_loop`), that one (no compilation in a new process).
- A plant with a :class:`~ailc.kernels.types.SplitStep` (JSBSim where its C++ objects cannot
  be reached): the loop runs as plain Python (``fly_trial.py_func``) and makes one compiled
  call per sample, through the compiled function's entry point, then the I/O.
- Any other Python step: the same loop and sample function as plain Python.

:class:`SampledTrial` is the campaign's trial flier for ``time.mode: sampled``
(:class:`ailc.kernels.types.TrialFlier`; the continuous one is
:class:`ailc.flying.continuous.ContinuousTrial`).
This module and the kernels it names import numba; they are imported when a trial flies (the
campaign loop), never by building a plant or a controller (``ailc validate``).
"""

from __future__ import annotations

import functools

import numba as nb
import numpy as np

from ailc.kernels import jit
from ailc.kernels.loop import fly_trial, no_io, no_post, sample_step
from ailc.kernels.types import STATE_LABELS, STATUS_OK, STOP_U, Flight, SplitStep

__all__ = ["SampledTrial", "fly", "sample_function", "stop_reason"]


@functools.lru_cache(maxsize=None)
def _compiled_sample(pre, post, ctl_step):
    @nb.njit
    def sample(ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last):
        return sample_step(
            pre, post, ctl_step, ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last
        )

    return sample


#: seconds compiling a trial loop that is not cached usually takes (in every process)
UNCACHED_COMPILE_S = 5.0


@functools.lru_cache(maxsize=None)
def _compiled_loop(sample, name: str):
    """:func:`~ailc.kernels.loop.fly_trial` compiled for ``sample`` (in each process: not cached),
    called as the cached specialisations are; ``name`` says which when it compiles."""

    @nb.njit
    def loop(ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem):
        return fly_trial(sample, no_io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem)

    jit.describe(loop, name, UNCACHED_COMPILE_S)
    return loop


@functools.lru_cache(maxsize=None)
def _python_sample(pre, post, ctl_step):
    def sample(ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last):
        return sample_step.py_func(
            pre, post, ctl_step, ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last
        )

    return sample


def sample_function(plant_step, ctl_step):
    """(sample, io, readings0, compiled_loop) for a plant step and a controller step (see the
    module docstring); compiled_loop is a compiled :func:`~ailc.kernels.loop.fly_trial` or None
    (use its py_func)."""
    if isinstance(plant_step, SplitStep) and jit.is_compiled(plant_step.pre) and jit.is_compiled(ctl_step):
        return (
            _compiled_sample(plant_step.pre, plant_step.post, ctl_step),
            plant_step.io,
            plant_step.readings0,
            None,
        )
    if jit.is_compiled(plant_step) and jit.is_compiled(ctl_step):
        sample = _compiled_sample(plant_step, no_post, ctl_step)
        return (
            sample,
            no_io,
            (0.0,),
            (
                jit.cached_loop(plant_step, ctl_step)
                or _compiled_loop(sample, jit.loop_name(plant_step, ctl_step))
            ),
        )
    return _python_sample(plant_step, no_post.py_func, ctl_step), no_io.py_func, (0.0,), None


def fly(
    plant_kernel,
    ctl_kernel,
    x: np.ndarray,
    ref: np.ndarray,
    dt: float,
    max_abs_u: float,
    trace: np.ndarray,
    telem: np.ndarray,
) -> tuple[int, int]:
    """Fly one trial from the measured state ``x`` (3,) of a plant just reset, on the plant's and
    the controller's kernels; ``ref`` (N, 2) holds y_r, y_r_dot at t = n dt; ``dt`` (s) the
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
    if jit.is_compiled(sample):
        sample = jit.entry_point(
            sample, ph, pp, ch, cp, readings, x, 0.0, 0.0, 0.0, max_abs_u, trace, telem, 0, False
        )
    done, code = fly_trial.py_func(
        sample, io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem
    )
    return int(done), int(code)


def stop_reason(plant, code: int, last: np.ndarray, labels, max_abs_u: float, max_abs_x) -> str:
    """Why a sampled trial stopped, from its ``last`` trace row (columns ``labels``); "" when
    ``code`` is 0; a positive code is the plant's own (:meth:`Plant.status_message`)."""
    if code == STATUS_OK:
        return ""
    if code == STOP_U:
        for i, name in enumerate(STATE_LABELS):
            v = last[labels.index(f"x{i + 1}")]
            if not abs(v) <= max_abs_x[i]:
                return (
                    f"|{name}| = {abs(v):.4g} left the divergence bound {max_abs_x[i]:g} "
                    f"(or is not finite) at t = {last[0]:.4f} s"
                )
        return (
            f"|u| = {abs(last[labels.index('u')]):.4g} rad exceeds the divergence bound "
            f"{max_abs_u:g} rad (or is not finite)"
        )
    return plant.status_message(code)


class SampledTrial:
    """The trial flier of ``time.mode: sampled`` (:class:`ailc.kernels.types.TrialFlier`): reset
    the plant, fly the controller on both kernels (:func:`fly`), say why it stopped."""

    def __call__(
        self,
        plant,
        controller,
        ref: np.ndarray,
        max_abs_u: float,
        max_abs_x,
        trace: np.ndarray,
        telem: np.ndarray,
    ) -> Flight:
        x0 = np.asarray(plant.reset(), dtype=float)
        controller.set_state_bounds(max_abs_x)
        done, code = fly(
            plant.kernel(), controller.kernel(), x0.copy(), ref, plant.dt, max_abs_u, trace, telem
        )
        return Flight(
            done,
            code,
            x0,
            stop_reason(plant, code, trace[done - 1], controller.trace_labels, max_abs_u, max_abs_x),
        )
