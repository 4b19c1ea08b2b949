"""The layout of the JSBSim step's arrays (plain constants and numpy, no numba): the slots of
its per-trial state and constants, the properties it reads, the C++ pointers of the native step,
the per-trial state object and the constants array of a trimmed plant (:func:`kernel_params`).
Shared by the plant (:mod:`jsbsim_bridge.plant`, which fills them) and its compiled step
(:mod:`jsbsim_bridge.kernel`, which reads them), so that building a plant imports no numba.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ailc.core.units import FT
from jsbsim_bridge.fdm import TrimPoint
from jsbsim_bridge.profile import AircraftProfile

__all__ = [
    "TELEMETRY_LABELS",
    "TELEMETRY_UNITS",
    "TrialState",
    "NativeHandle",
    "kernel_params",
    "READ",
    "READINGS0",
]

#: telemetry columns: true airspeed, altitude above sea level, pitch attitude, throttle
#: command (all engines), applied nose-up elevator deviation from trim (read back from
#: fcs/elevator-pos-rad), 1.0 when the elevator limiter clipped u (position or rate)
TELEMETRY_LABELS = ("VT", "altitude", "theta", "throttle", "elevator", "saturated")
TELEMETRY_UNITS = ("m/s", "m", "rad", "1", "rad", "1")

# Slots of the per-trial state (the kernel's handle, a float array): the integral of
# (V0 - V) dt (m), the last applied nose-up deviation (rad), the airspeed after the previous
# sample (m/s), sin gamma after it, the value behind the last non-zero status, and what pre
# hands the I/O: the elevator command (norm), the throttle, 1.0 when u was limited.
H_INTEGRAL, H_DEFLECTION, H_VT, H_SIN_GAMMA, H_OFFENDING, H_ELEVATOR, H_THROTTLE, H_SATURATED = range(8)
N_H = 8
# Slots of the constants (the kernel's params, a float array).
(
    P_U_MIN,
    P_U_MAX,
    P_MAX_CHANGE,
    P_SIGN,
    P_POS_TRIM,
    P_CMD_TRIM,
    P_NORM_TRIM,
    P_INV_NEG,
    P_INV_POS,
    P_V0,
    P_THR0,
    P_KP,
    P_KI,
    P_KFF,
    P_SIN_GAMMA0,
    P_DT,
    P_ALPHA_TRIM,
    P_A_LO,
    P_A_HI,
    P_V_LO,
    P_V_HI,
    P_H_MIN_FT,
    P_TERRAIN_FT,
    P_MIN_AGL,
) = range(24)
N_P = 24
#: what io returns (readings0 has the type): 1.0 when fdm.run() went on, gamma (rad), alpha
#: (rad), q (rad/s), V_T (ft/s), h-sl (ft), theta (rad), elevator position (rad)
READINGS0 = (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
#: the properties read after each fdm.run(), in the order of READINGS0 after its first entry
READ = (
    "flight-path/gamma-rad",
    "aero/alpha-rad",
    "velocities/q-rad_sec",
    "velocities/vt-fps",
    "position/h-sl-ft",
    "attitude/theta-rad",
    "fcs/elevator-pos-rad",
)
# Slots of the C++ pointers of the native step (TrialState.io): the FGFDMExec (0 once the plant is
# closed), the elevator command, the gust (0: no gust), the READ nodes, then one throttle per engine.
I_FDM, I_ELEVATOR, I_GUST, I_READ = 0, 1, 2, 3
I_THROTTLE = I_READ + len(READ)


class TrialState:
    """Per-trial state of the step (the kernel's handle is its array ``h``); :meth:`start` resets it."""

    __slots__ = ("h", "io")

    def __init__(self):
        self.h = np.zeros(N_H)
        self.io = np.zeros(0, dtype=np.intp)  # the native step's C++ pointers (make_kernel)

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


class NativeHandle(NamedTuple):
    """What the native step advances: the per-trial state ``h`` (H_* slots), the C++ pointers
    ``io`` (I_* slots) and the gust per sample (ft/s, + down; empty: none)."""

    h: np.ndarray
    io: np.ndarray
    gust: np.ndarray


def kernel_params(profile: AircraftProfile, trim: TrimPoint, dt: float) -> np.ndarray:
    """The step's constants (P_* slots) for ``profile`` trimmed at ``trim``, sample period ``dt`` (s)."""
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
    p[P_CMD_TRIM] = pos_trim - el.bias_rad  # the mapped position (an actuator adds its bias)
    p[P_INV_NEG], p[P_INV_POS] = 1.0 / el.rad_per_norm_neg, 1.0 / el.rad_per_norm_pos
    p[P_V0], p[P_THR0] = trim.VT_mps, trim.throttles[0]
    p[P_KP], p[P_KI], p[P_KFF] = at.kp, at.ki, at.k_sin_gamma
    p[P_SIN_GAMMA0], p[P_DT], p[P_ALPHA_TRIM] = math.sin(trim.gamma_rad), dt, trim.alpha_rad
    p[P_A_LO], p[P_A_HI], p[P_V_LO], p[P_V_HI] = (
        env.alpha_min_rad,
        env.alpha_max_rad,
        env.speed_min_mps,
        env.speed_max_mps,
    )
    p[P_H_MIN_FT], p[P_TERRAIN_FT], p[P_MIN_AGL] = terrain_ft + env.min_agl_m / FT, terrain_ft, env.min_agl_m
    return p
