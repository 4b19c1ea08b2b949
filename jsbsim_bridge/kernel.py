"""The per-sample step of the JSBSim plant: elevator limiting, PI autothrottle, one fdm.run().

:func:`make_kernel` returns the plant's :class:`~ailc.kernels.types.Kernel` (its arrays' slots are
:mod:`jsbsim_bridge.layout`). Its step is
compiled whole, JSBSim included (:func:`step_native`: the property I/O and ``Run()`` through
JSBSim's C++ entry points, :mod:`jsbsim_bridge.native`), so that the trial loop runs
compiled end to end; where those entry points cannot be reached it is a
:class:`~ailc.kernels.types.SplitStep` instead, the same arithmetic compiled
(:func:`step_pre`, :func:`step_post`) and the property I/O and ``fdm.run()`` in Python
(a closure over the property nodes). Both give the same samples bit for bit (tests). Per sample it

1. (pre) limits the nose-up deviation ``u`` (rad) from the trimmed elevator to the profile's
   position limits, then to its rate limit, and computes ``fcs/elevator-cmd-norm`` through
   the inverse of the model's elevator mapping (the trim stays in
   ``fcs/pitch-trim-cmd-norm``); runs the PI autothrottle (Assumption 1) from the airspeed
   measured after the previous sample, with conditional-integration anti-windup;
2. (io) writes the elevator command and every engine's ``fcs/throttle-cmd-norm[i]`` (and the
   gust), calls ``fdm.run()`` once (one JSBSim time step = one sample) and reads what the
   next stage needs: gamma, alpha, q, V_T, altitude, theta, the elevator position;
3. (post) writes the measured state ``x = (gamma, alpha - alpha_trim, q)`` (rad, rad,
   rad/s) and telemetry row ``n`` (:data:`TELEMETRY_LABELS`, :data:`TELEMETRY_UNITS`), and
   returns 0 or an envelope status from :mod:`jsbsim_bridge.envelope`.
"""

from __future__ import annotations

import math

import jsbsim
import numba as nb
import numpy as np

from ailc.core.units import FT
from ailc.kernels import jit
from ailc.kernels.types import Kernel, SplitStep
from jsbsim_bridge import envelope, native
from jsbsim_bridge.envelope import STATUS_BAD_INPUT, STATUS_FDM_STOPPED
from jsbsim_bridge.layout import (
    H_DEFLECTION,
    H_ELEVATOR,
    H_INTEGRAL,
    H_OFFENDING,
    H_SATURATED,
    H_SIN_GAMMA,
    H_THROTTLE,
    H_VT,
    I_ELEVATOR,
    I_FDM,
    I_GUST,
    I_READ,
    I_THROTTLE,
    P_A_HI,
    P_A_LO,
    P_ALPHA_TRIM,
    P_CMD_TRIM,
    P_DT,
    P_H_MIN_FT,
    P_INV_NEG,
    P_INV_POS,
    P_KFF,
    P_KI,
    P_KP,
    P_MAX_CHANGE,
    P_MIN_AGL,
    P_NORM_TRIM,
    P_POS_TRIM,
    P_SIGN,
    P_SIN_GAMMA0,
    P_TERRAIN_FT,
    P_THR0,
    P_U_MAX,
    P_U_MIN,
    P_V0,
    P_V_HI,
    P_V_LO,
    READ,
    READINGS0,
    NativeHandle,
    TrialState,
)

__all__ = ["make_kernel", "step_pre", "step_post", "step_native", "NATIVE"]

#: True: the native step where the C++ objects can be reached (False: always the Python I/O; for
#: benchmarks and the tests that compare the two)
NATIVE = True

#: the envelope's classification (:func:`jsbsim_bridge.envelope.classify_scalars`), compiled
classify_scalars = nb.njit(cache=True)(envelope.classify_scalars)


@nb.njit(cache=True)
def step_pre(h, p, u, n, x, telem):
    """Stage 1 of the module docstring: the elevator command and the throttle into h."""
    saturated = 0.0
    if not p[P_U_MIN] <= u <= p[P_U_MAX]:
        if u > p[P_U_MAX]:
            u = p[P_U_MAX]
        elif u < p[P_U_MIN]:
            u = p[P_U_MIN]
        else:
            return STATUS_BAD_INPUT
        saturated = 1.0
    change = u - h[H_DEFLECTION]
    if change > p[P_MAX_CHANGE]:
        u = h[H_DEFLECTION] + p[P_MAX_CHANGE]
        saturated = 1.0
    elif change < -p[P_MAX_CHANGE]:
        u = h[H_DEFLECTION] - p[P_MAX_CHANGE]
        saturated = 1.0
    h[H_DEFLECTION] = u
    pos = p[P_CMD_TRIM] + p[P_SIGN] * u
    h[H_ELEVATOR] = (pos * p[P_INV_NEG] if pos < 0.0 else pos * p[P_INV_POS]) - p[P_NORM_TRIM]
    h[H_SATURATED] = saturated
    # PI autothrottle with conditional integration (no windup while clipped)
    error = p[P_V0] - h[H_VT]
    thr = (
        p[P_THR0] + p[P_KP] * error + p[P_KI] * h[H_INTEGRAL] + p[P_KFF] * (h[H_SIN_GAMMA] - p[P_SIN_GAMMA0])
    )
    dt = p[P_DT]
    if thr > 1.0:
        thr = 1.0
        if error < 0.0:
            h[H_INTEGRAL] += error * dt
    elif thr < 0.0:
        thr = 0.0
        if error > 0.0:
            h[H_INTEGRAL] += error * dt
    else:
        h[H_INTEGRAL] += error * dt
    h[H_THROTTLE] = thr
    return 0


@nb.njit(cache=True)
def step_post(h, p, r, n, x, telem):
    """Stage 3 of the module docstring from the readings ``r`` (:data:`READINGS0`)."""
    ran, g, a, q, vt_fps, h_ft, theta, pos = r
    if ran == 0.0:
        return STATUS_FDM_STOPPED
    v = vt_fps * FT
    x[0] = g
    x[1] = a - p[P_ALPHA_TRIM]
    x[2] = q
    telem[n, 0] = v
    telem[n, 1] = h_ft * FT
    telem[n, 2] = theta
    telem[n, 3] = h[H_THROTTLE]
    telem[n, 4] = p[P_SIGN] * (pos - p[P_POS_TRIM])
    telem[n, 5] = h[H_SATURATED]
    h[H_VT] = v
    if p[P_KFF] != 0.0:
        h[H_SIN_GAMMA] = math.sin(g)
    if (
        p[P_A_LO] <= a <= p[P_A_HI]
        and p[P_V_LO] <= v <= p[P_V_HI]
        and h_ft >= p[P_H_MIN_FT]
        and g == g
        and q == q
    ):
        return 0
    code, h[H_OFFENDING] = classify_scalars(
        g, a, q, v, (h_ft - p[P_TERRAIN_FT]) * FT, p[P_A_HI], p[P_A_LO], p[P_MIN_AGL], p[P_V_LO], p[P_V_HI]
    )
    return code


@nb.njit(cache=True)
def step_native(handle, p, u, n, x, telem):
    """The whole step through JSBSim's C++ entry points: ``handle`` is a
    :class:`~jsbsim_bridge.layout.NativeHandle` (h, the C++ pointers, the gust per sample)."""
    h, io, gust = handle.h, handle.io, handle.gust
    status = step_pre(h, p, u, n, x, telem)
    if status != 0:
        return status
    if io[I_FDM] == 0:
        return STATUS_FDM_STOPPED
    native.set_double(io[I_ELEVATOR], h[H_ELEVATOR])
    for i in range(I_THROTTLE, io.shape[0]):
        native.set_double(io[i], h[H_THROTTLE])
    if io[I_GUST] != 0:
        native.set_double(io[I_GUST], gust[n] if n < gust.shape[0] else 0.0)
    if native.run(io[I_FDM]) == 0:
        return STATUS_FDM_STOPPED
    r = I_READ
    readings = (
        1.0,
        native.get_double(io[r]),
        native.get_double(io[r + 1]),
        native.get_double(io[r + 2]),
        native.get_double(io[r + 3]),
        native.get_double(io[r + 4]),
        native.get_double(io[r + 5]),
        native.get_double(io[r + 6]),
    )
    return step_post(h, p, readings, n, x, telem)


def make_kernel(
    fdm: jsbsim.FGFDMExec,
    p: np.ndarray,
    state: TrialState,
    n_engines: int,
    gust_down_fps: list[float] | None = None,
) -> Kernel:
    """The kernel of ``fdm`` with the constants ``p`` (:func:`jsbsim_bridge.layout.kernel_params`),
    advancing ``state``, driving ``n_engines`` throttles; ``gust_down_fps`` (per sample, ft/s, +
    down) is written to ``atmosphere/gust-down-fps`` before each ``fdm.run()``."""
    pm = fdm.get_property_manager()
    throttles = tuple(f"fcs/throttle-cmd-norm[{i}]" for i in range(n_engines))
    gust_path = "atmosphere/gust-down-fps"
    if NATIVE:
        io = _native_io(fdm, pm, throttles, gust_path if gust_down_fps is not None else None)
        if io is not None:
            state.io = io
            gust = np.asarray(gust_down_fps if gust_down_fps is not None else (), dtype=float)
            return Kernel(step_native, NativeHandle(state.h, io, gust), p)
    return Kernel(
        SplitStep(  # type: ignore[arg-type]  # (mypy#9858: it misses a NamedTuple's __call__)
            step_pre, _python_io(fdm, pm, state, throttles, gust_path, gust_down_fps), step_post, READINGS0
        ),
        state.h,
        p,
    )


def _native_io(fdm, pm, throttles: tuple[str, ...], gust_path: str | None) -> np.ndarray | None:
    """The C++ pointers of :func:`step_native` (slots ``I_*``; no gust: 0), or None when one of
    them cannot be reached."""
    node = native.node_pointer
    io = np.array(
        [
            native.fdm_pointer(fdm),
            node(pm.get_node("fcs/elevator-cmd-norm")),
            node(pm.get_node(gust_path)) if gust_path else 0,
            *(node(pm.get_node(path)) for path in READ + throttles),
        ],
        dtype=np.intp,
    )
    needed = io if gust_path else np.delete(io, I_GUST)
    return io if needed.all() else None


def _python_io(
    fdm, pm, state: TrialState, throttles: tuple[str, ...], gust_path: str, gust_down_fps: list[float] | None
):
    """The I/O stage of the :class:`~ailc.plants.base.SplitStep` (Python calls of the jsbsim API)."""
    run = fdm.run
    gamma_of, alpha_of, q_of, vt_fps_of, h_ft_of, theta_of, pos_of = (
        pm.get_node(path).get_double_value for path in READ
    )
    set_elevator = pm.get_node("fcs/elevator-cmd-norm").set_double_value
    set_gust = pm.get_node(gust_path).set_double_value if gust_down_fps is not None else None
    n_gust = 0 if gust_down_fps is None else len(gust_down_fps)
    gusts: list[float] = [] if gust_down_fps is None else gust_down_fps  # (read only with set_gust)
    set_throttles = tuple(pm.get_node(path).set_double_value for path in throttles)
    hv = memoryview(state.h)  # Python reads a memoryview's floats faster than numpy's
    stopped = (0.0,) * len(READINGS0)

    def io(n: int) -> tuple:
        set_elevator(hv[H_ELEVATOR])
        thr = hv[H_THROTTLE]
        for set_throttle in set_throttles:
            set_throttle(thr)
        if set_gust is not None:
            set_gust(gusts[n] if n < n_gust else 0.0)
        if not run():
            return stopped
        return (1.0, gamma_of(), alpha_of(), q_of(), vt_fps_of(), h_ft_of(), theta_of(), pos_of())

    return io


jit.guard(classify_scalars, step_pre, step_post, step_native)
