"""The compiled part of the Controller contract (:mod:`ailc.controllers.base`): :func:`sample_head`,
which every controller kernel calls first. Imported when a trial flies (numba), not when a
controller is built.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ailc.kernels import jit

__all__ = ["sample_head"]


@nb.njit(cache=True, inline="always")
def sample_head(trace, n, t, x, yr, max_x1, max_x2, max_x3):
    """Rules 1 and 2: write (t, x, yr) into trace row n; return False (the row NaN
    elsewhere) when |x_i| exceeds its bound or is NaN, True when the controller may act."""
    if not (abs(x[0]) <= max_x1 and abs(x[1]) <= max_x2 and abs(x[2]) <= max_x3):
        trace[n, :] = np.nan
        ok = False
    else:
        ok = True
    trace[n, 0], trace[n, 1], trace[n, 2], trace[n, 3], trace[n, 4] = t, x[0], x[1], x[2], yr
    return ok


jit.guard(sample_head)
