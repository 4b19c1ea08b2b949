"""The one per-sample trial loop, shared by every plant and every controller.

:func:`fly_trial` is written once. For a plant whose kernel is compiled (the reduced model)
it runs compiled end to end; for a Python plant (JSBSim) the same function runs as plain
Python (``fly_trial.py_func``) and calls the compiled controller once per sample.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["fly_trial", "run_trial", "STOP_NONE", "STOP_U"]

#: stop codes returned by fly_trial (a positive code is the plant's own status)
STOP_NONE = 0
STOP_U = -1          # u non-finite or beyond its bound (a controller returns NaN for a state beyond
                     # its bounds)


# Not cached: numba's cache cannot hold a function that takes other compiled functions as
# arguments (a later process adding a signature fails on the stale index). Compiling it
# costs about half a second per process; everything it calls is cached.
@nb.njit
def fly_trial(plant_step, plant_handle, plant_params, ctl_step, ctl_handle, ctl_params,
              x, yr, yr_dot, dt, max_abs_u, trace, telem):
    """Fly one trial of ``len(yr)`` samples. Returns (samples completed, stop code).

    plant_* and ctl_* : the plant's and the controller's kernels
    (:class:`ailc.plants.base.Kernel`); x : measured initial state (3,), updated in place;
    yr, yr_dot : the reference at t = n dt (arrays, or lists in the Python loop);
    max_abs_u (rad): divergence bound on u; trace : (N, len(controller.trace_labels));
    telem : (N, n_telemetry). The sample that breaks a bound is recorded in trace, then the
    loop stops.
    """
    n_samples = len(yr)
    for n in range(n_samples):
        u = ctl_step(ctl_handle, ctl_params, x, n * dt, yr[n], yr_dot[n], trace, n)
        if not abs(u) <= max_abs_u:            # also catches NaN
            return n + 1, STOP_U
        status = plant_step(plant_handle, plant_params, u, n, x, telem)
        if status != 0:
            return n + 1, status
    return n_samples, STOP_NONE


def run_trial(plant, controller, ref: np.ndarray, max_abs_u: float, max_abs_x, trace: np.ndarray,
              telem: np.ndarray) -> tuple[int, int, np.ndarray]:
    """Reset ``plant`` and fly one trial with ``controller`` (already prepared by begin_trial).

    ``ref`` is (N, 2): yr, yr_dot at t = n dt. A measured state beyond ``max_abs_x`` stops
    the trial (the controller refuses it). Returns (samples completed, stop code, measured
    initial state).
    """
    x0 = np.asarray(plant.reset(), dtype=float)
    x = x0.copy()
    p, c = plant.kernel(), controller.kernel()
    controller.set_state_bounds(max_abs_x)
    yr, yr_dot = np.ascontiguousarray(ref[:, 0]), np.ascontiguousarray(ref[:, 1])
    if plant.jit:
        loop = fly_trial
    else:   # the same loop as plain Python: Python floats index and dispatch faster than numpy scalars
        loop, yr, yr_dot = fly_trial.py_func, yr.tolist(), yr_dot.tolist()
    done, code = loop(p.step, p.handle, p.params, c.step, c.handle, c.params, x, yr, yr_dot, plant.dt,
                      float(max_abs_u), trace, telem)
    return int(done), int(code), x0
