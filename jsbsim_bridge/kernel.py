"""The per-sample step of the JSBSim plant: elevator limiting, PI autothrottle, one fdm.run().

:func:`make_kernel` returns the plant's :class:`~ailc.plants.base.Kernel`. Its step is
compiled whole, JSBSim included (:func:`step_native`: the property I/O and ``Run()`` through
JSBSim's C++ entry points, :mod:`jsbsim_bridge.native`), so that the trial loop runs
compiled end to end; where those entry points cannot be reached it is a
:class:`~ailc.plants.base.SplitStep` instead, the same arithmetic compiled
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

from ailc import trial
from ailc.control.ailc_kernel import controller_step
from ailc.plants import disturbed_kernel
from ailc.plants.base import Kernel, SplitStep

from . import envelope, native
from .envelope import STATUS_BAD_INPUT, STATUS_FDM_STOPPED, classify_scalars
from .fdm import TrimPoint
from .profile import AircraftProfile

__all__ = ["TELEMETRY_LABELS", "TELEMETRY_UNITS", "TrialState", "make_kernel", "step_pre", "step_post",
           "step_native", "NATIVE"]

#: telemetry columns: true airspeed, altitude above sea level, pitch attitude, throttle
#: command (all engines), applied nose-up elevator deviation from trim (read back from
#: fcs/elevator-pos-rad), 1.0 when the elevator limiter clipped u (position or rate)
TELEMETRY_LABELS = ("VT", "altitude", "theta", "throttle", "elevator", "saturated")
TELEMETRY_UNITS = ("m/s", "m", "rad", "1", "rad", "1")

FT = 0.3048  # m per ft

# Slots of the per-trial state (the kernel's handle, a float array): the integral of
# (V0 - V) dt (m), the last applied nose-up deviation (rad), the airspeed after the previous
# sample (m/s), sin gamma after it, the value behind the last non-zero status, and what pre
# hands the I/O: the elevator command (norm), the throttle, 1.0 when u was limited.
H_INTEGRAL, H_DEFLECTION, H_VT, H_SIN_GAMMA, H_OFFENDING, H_ELEVATOR, H_THROTTLE, H_SATURATED = range(8)
N_H = 8
# Slots of the constants (the kernel's params, a float array).
(P_U_MIN, P_U_MAX, P_MAX_CHANGE, P_SIGN, P_POS_TRIM, P_CMD_TRIM, P_NORM_TRIM, P_INV_NEG, P_INV_POS,
 P_V0, P_THR0, P_KP, P_KI, P_KFF, P_SIN_GAMMA0, P_DT, P_ALPHA_TRIM, P_A_LO, P_A_HI, P_V_LO, P_V_HI,
 P_H_MIN_FT, P_TERRAIN_FT, P_MIN_AGL) = range(24)
N_P = 24
#: what io returns (readings0 has the type): 1.0 when fdm.run() went on, gamma (rad), alpha
#: (rad), q (rad/s), V_T (ft/s), h-sl (ft), theta (rad), elevator position (rad)
READINGS0 = (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
#: the properties read after each fdm.run(), in the order of READINGS0 after its first entry
READ = ("flight-path/gamma-rad", "aero/alpha-rad", "velocities/q-rad_sec", "velocities/vt-fps",
        "position/h-sl-ft", "attitude/theta-rad", "fcs/elevator-pos-rad")
# Slots of the C++ pointers of the native step (TrialState.io): the FGFDMExec (0 once the plant is
# closed), the elevator command, the gust (0: no gust), the READ nodes, then one throttle per engine.
I_FDM, I_ELEVATOR, I_GUST, I_READ = 0, 1, 2, 3
I_THROTTLE = I_READ + len(READ)
#: True: the native step where the C++ objects can be reached (False: always the Python I/O; for
#: benchmarks and the tests that compare the two)
NATIVE = True


class TrialState:
    """Per-trial state of the step (the kernel's handle is its array ``h``); :meth:`start` resets it."""

    __slots__ = ("h", "io")

    def __init__(self):
        self.h = np.zeros(N_H)
        self.io = np.zeros(0, dtype=np.intp)    # the native step's C++ pointers (make_kernel)

    def release(self) -> None:
        """Zero the C++ pointers before their FDM goes: a kernel flown afterwards stops at once
        (``STATUS_FDM_STOPPED``) instead of reaching freed memory."""
        self.io[:] = 0

    def start(self, trim: TrimPoint) -> None:
        """Start a trial at ``trim``: integrator 0 (m), deflection 0 (rad), V_T and gamma of the trim."""
        self.h[:] = 0.0
        self.h[H_VT] = trim.VT_mps
        self.h[H_SIN_GAMMA] = math.sin(trim.gamma_rad)
        self.h[H_OFFENDING] = math.nan

    @property
    def offending(self) -> float:
        """The value behind the last non-zero status."""
        return float(self.h[H_OFFENDING])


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
    thr = (p[P_THR0] + p[P_KP] * error + p[P_KI] * h[H_INTEGRAL]
           + p[P_KFF] * (h[H_SIN_GAMMA] - p[P_SIN_GAMMA0]))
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
    if (p[P_A_LO] <= a <= p[P_A_HI] and p[P_V_LO] <= v <= p[P_V_HI] and h_ft >= p[P_H_MIN_FT] and g == g
            and q == q):
        return 0
    code, h[H_OFFENDING] = classify_scalars(g, a, q, v, (h_ft - p[P_TERRAIN_FT]) * FT, p[P_A_HI], p[P_A_LO],
                                            p[P_MIN_AGL], p[P_V_LO], p[P_V_HI])
    return code


@nb.njit(cache=True)
def step_native(handle, p, u, n, x, telem):
    """The whole step through JSBSim's C++ entry points: ``handle`` is (h, the C++ pointers
    ``TrialState.io``, the gust per sample in ft/s + down)."""
    h, io, gust = handle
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
    readings = (1.0, native.get_double(io[r]), native.get_double(io[r + 1]), native.get_double(io[r + 2]),
                native.get_double(io[r + 3]), native.get_double(io[r + 4]), native.get_double(io[r + 5]),
                native.get_double(io[r + 6]))
    return step_post(h, p, readings, n, x, telem)


def make_kernel(fdm: jsbsim.FGFDMExec, profile: AircraftProfile, trim: TrimPoint, dt: float,
                state: TrialState, gust_down_fps: list[float] | None = None) -> Kernel:
    """The kernel for ``fdm`` trimmed at ``trim`` (sample period ``dt``, s), advancing ``state``;
    ``gust_down_fps`` (per sample, ft/s, + down) is written to ``atmosphere/gust-down-fps``
    before each ``fdm.run()``."""
    pm = fdm.get_property_manager()
    el, at, env = profile.elevator, profile.autothrottle, profile.envelope
    sign = float(el.sign)
    pos_trim = trim.elevator_pos_rad
    up0 = sign * pos_trim
    # JSBSim's default ground is flat (a constant terrain elevation), so the height above
    # ground is h-sl minus the terrain elevation found at trim: one property read fewer.
    terrain_ft = (trim.altitude_m - trim.agl_m) / FT
    p = np.empty(N_P)
    p[P_U_MIN], p[P_U_MAX] = -el.nose_down_limit_rad - up0, el.nose_up_limit_rad - up0
    p[P_MAX_CHANGE] = math.inf if el.rate_limit_radps is None else el.rate_limit_radps * dt
    p[P_SIGN], p[P_POS_TRIM], p[P_NORM_TRIM] = sign, pos_trim, trim.pitch_trim_norm
    p[P_CMD_TRIM] = pos_trim - el.bias_rad          # the mapped position (an actuator adds its bias)
    p[P_INV_NEG], p[P_INV_POS] = 1.0 / el.rad_per_norm_neg, 1.0 / el.rad_per_norm_pos
    p[P_V0], p[P_THR0] = trim.VT_mps, trim.throttles[0]
    p[P_KP], p[P_KI], p[P_KFF] = at.kp, at.ki, at.k_sin_gamma
    p[P_SIN_GAMMA0], p[P_DT], p[P_ALPHA_TRIM] = math.sin(trim.gamma_rad), dt, trim.alpha_rad
    p[P_A_LO], p[P_A_HI], p[P_V_LO], p[P_V_HI] = (env.alpha_min_rad, env.alpha_max_rad, env.speed_min_mps,
                                                  env.speed_max_mps)
    p[P_H_MIN_FT], p[P_TERRAIN_FT], p[P_MIN_AGL] = terrain_ft + env.min_agl_m / FT, terrain_ft, env.min_agl_m

    throttles = tuple(f"fcs/throttle-cmd-norm[{i}]" for i in range(len(trim.throttles)))
    gust_path = "atmosphere/gust-down-fps"
    if NATIVE:
        io = _native_io(fdm, pm, throttles, gust_path if gust_down_fps is not None else None)
        if io is not None:
            state.io = io
            gust = np.asarray(gust_down_fps if gust_down_fps is not None else (), dtype=float)
            return Kernel(step_native, (state.h, io, gust), p)
    return Kernel(SplitStep(step_pre, _python_io(fdm, pm, state, throttles, gust_path, gust_down_fps),
                            step_post, READINGS0), state.h, p)


def _native_io(fdm, pm, throttles: tuple[str, ...], gust_path: str | None) -> np.ndarray | None:
    """The C++ pointers of :func:`step_native` (slots ``I_*``; no gust: 0), or None when one of
    them cannot be reached."""
    node = native.node_pointer
    io = np.array([native.fdm_pointer(fdm), node(pm.get_node("fcs/elevator-cmd-norm")),
                   node(pm.get_node(gust_path)) if gust_path else 0,
                   *(node(pm.get_node(path)) for path in READ + throttles)], dtype=np.intp)
    needed = io if gust_path else np.delete(io, I_GUST)
    return io if needed.all() else None


def _python_io(fdm, pm, state: TrialState, throttles: tuple[str, ...], gust_path: str,
               gust_down_fps: list[float] | None):
    """The I/O stage of the :class:`~ailc.plants.base.SplitStep` (Python calls of the jsbsim API)."""
    run = fdm.run
    gamma_of, alpha_of, q_of, vt_fps_of, h_ft_of, theta_of, pos_of = (pm.get_node(path).get_double_value
                                                                      for path in READ)
    set_elevator = pm.get_node("fcs/elevator-cmd-norm").set_double_value
    set_gust = pm.get_node(gust_path).set_double_value if gust_down_fps is not None else None
    n_gust = 0 if gust_down_fps is None else len(gust_down_fps)
    set_throttles = tuple(pm.get_node(path).set_double_value for path in throttles)
    hv = memoryview(state.h)             # Python reads a memoryview's floats faster than numpy's
    stopped = (0.0,) * len(READINGS0)

    def io(n: int) -> tuple:
        set_elevator(hv[H_ELEVATOR])
        thr = hv[H_THROTTLE]
        for set_throttle in set_throttles:
            set_throttle(thr)
        if set_gust is not None:
            set_gust(gust_down_fps[n] if n < n_gust else 0.0)
        if not run():
            return stopped
        return (1.0, gamma_of(), alpha_of(), q_of(), vt_fps_of(), h_ft_of(), theta_of(), pos_of())

    return io


# The trial loop of this step with the AILC controller, cached (as ailc.trial's reduced-model one;
# not inlined: a JSBSim step costs microseconds, the calls between compiled functions nanoseconds).
@nb.njit(cache=True)
def _sample_ailc(ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last):
    return trial.sample_step(step_native, trial.no_post, controller_step, ph, pp, ch, cp, readings, x, t, yr,
                             yr_dot, max_abs_u, trace, telem, n, last)


@nb.njit(cache=True)
def _fly_ailc(ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem):
    return trial.fly_trial(_sample_ailc, trial.no_io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u,
                           trace, telem)


for _d in (step_native, _sample_ailc, _fly_ailc):
    trial.drop_stale(_d, *trial.KERNEL_SOURCES, trial, native, envelope)
trial.register_loop(step_native, controller_step, _fly_ailc)


# The same behind the scenario's sensor and actuator models (ailc.plants.disturbed): the disturbed step
# around this one and its trial loop, cached, registered with disturbed_kernel and trial.
@nb.njit(cache=True)
def _disturbed_native(handle, params, u, n, x, telem):
    return disturbed_kernel.compose(disturbed_kernel.actuate, step_native, disturbed_kernel.observe, handle,
                                    params, u, n, x, telem)


@nb.njit(cache=True)
def _sample_disturbed_ailc(ph, pp, ch, cp, readings, x, t, yr, yr_dot, max_abs_u, trace, telem, n, last):
    return trial.sample_step(_disturbed_native, trial.no_post, controller_step, ph, pp, ch, cp, readings, x,
                             t, yr, yr_dot, max_abs_u, trace, telem, n, last)


@nb.njit(cache=True)
def _fly_disturbed_ailc(ph, pp, ch, cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem):
    return trial.fly_trial(_sample_disturbed_ailc, trial.no_io, ph, pp, ch, cp, readings, x, yr, yr_dot, dt,
                           max_abs_u, trace, telem)


for _d in (_disturbed_native, _sample_disturbed_ailc, _fly_disturbed_ailc):
    trial.drop_stale(_d, *trial.KERNEL_SOURCES, trial, native, envelope, disturbed_kernel,
                     *disturbed_kernel.SOURCES)
disturbed_kernel.register_step(step_native, _disturbed_native)
trial.register_loop(_disturbed_native, controller_step, _fly_disturbed_ailc)
