"""The kernel of :class:`ailc.plants.wrappers.InputMeter`: the inner plant's step with the count of
samples whose u lies outside the range, compiled around a compiled step. Imported when a trial
flies (numba), not when the plant is built.
"""

from __future__ import annotations

import functools

import numba as nb

from ailc.kernels import jit

__all__ = ["meter_step"]


@functools.lru_cache(maxsize=None)
def meter_step(inner_step):
    """The metered step around ``inner_step``: compiled if ``inner_step`` is a numba function."""

    def step(handle, params, u, n, x, telem):
        beyond = u < params.lo or u > params.hi
        if beyond and params.clip:
            u = params.lo if u < params.lo else params.hi
        status = inner_step(handle, params.inner, u, n, x, telem)
        telem[n, params.col] = 1.0 if beyond else 0.0
        return status

    return nb.njit(step) if jit.is_compiled(inner_step) else step
