"""The one per-sample trial loop, shared by every plant.

:func:`fly_trial` is written once. For a plant whose kernel is compiled (the reduced
model) it runs compiled end to end; for a Python plant (JSBSim) the same function runs as
plain Python (``fly_trial.py_func``) and calls the compiled controller once per sample.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .controller import controller_step

__all__ = ["fly_trial", "run_trial", "STOP_U", "STOP_STATE"]

#: stop codes returned by fly_trial (a positive code is the plant's own status)
STOP_NONE = 0
STOP_U = -1          # u non-finite or beyond its bound
STOP_STATE = -2      # a state non-finite or beyond its bound (state index = -2 - code)


@nb.njit(cache=True)
def fly_trial(step, handle, params, x, mem, lay, ref, dt, max_abs_u, max_abs_x, trace, telem):
    """Fly one trial of ``ref.shape[0]`` samples. Returns (samples completed, stop code).

    x : measured initial state (3,), updated in place; ref : (N, 2) yr, yr_dot at t = n dt;
    max_abs_u (rad), max_abs_x (3,): divergence bounds; trace : (N, len(TRACE_LABELS));
    telem : (N, n_telemetry). The sample that breaks a bound is recorded in trace, then the
    loop stops.
    """
    for n in range(ref.shape[0]):
        u = controller_step(mem, lay, x, n * dt, ref[n, 0], ref[n, 1], trace, n)
        if not abs(u) <= max_abs_u:            # also catches NaN
            return n + 1, STOP_U
        status = step(handle, params, u, n, x, telem)
        if status != 0:
            return n + 1, status
        for i in range(3):
            if not abs(x[i]) <= max_abs_x[i]:
                return n + 1, STOP_STATE - i
    return ref.shape[0], STOP_NONE


def run_trial(plant, controller, ref: np.ndarray, max_abs_u: float, max_abs_x, trace: np.ndarray,
              telem: np.ndarray) -> tuple[int, int, np.ndarray]:
    """Reset ``plant`` and fly one trial with ``controller`` (already prepared by begin_trial).

    Returns (samples completed, stop code, measured initial state).
    """
    x0 = np.asarray(plant.reset(), dtype=float)
    x = x0.copy()
    step, handle, params = plant.kernel()
    _, mem, lay = controller.kernel()
    loop = fly_trial if plant.jit else fly_trial.py_func
    done, code = loop(step, handle, params, x, mem, lay, ref, plant.dt, float(max_abs_u),
                      np.asarray(max_abs_x, dtype=float), trace, telem)
    return int(done), int(code), x0
