"""The per-sample step of the JSBSim plant: elevator limiting, PI autothrottle, one fdm.run().

:func:`make_step` returns ``step(state, params, u, n, x, telem) -> int`` (the
:mod:`ailc.plant` kernel contract) as a closure over cached property nodes and
precomputed constants, because its Python overhead beyond ``fdm.run()`` is what a JSBSim
trial costs on top of JSBSim itself. Per sample it

1. limits the nose-up deviation ``u`` (rad) from the trimmed elevator to the profile's
   position limits, then to its rate limit, and writes ``fcs/elevator-cmd-norm`` through
   the inverse of the model's elevator mapping (the trim stays in
   ``fcs/pitch-trim-cmd-norm``);
2. runs the PI autothrottle (Assumption 1) on every engine's ``fcs/throttle-cmd-norm[i]``
   from the airspeed measured after the previous sample, with conditional-integration
   anti-windup;
3. calls ``fdm.run()`` once (one JSBSim time step = one sample);
4. writes the measured state ``x = (gamma, alpha - alpha_trim, q)`` (rad, rad, rad/s) and
   telemetry row ``n`` (:data:`TELEMETRY_LABELS`, :data:`TELEMETRY_UNITS`), and returns 0
   or an envelope status from :mod:`jsbsim_bridge.envelope`.

``x`` and ``telem`` must be C-contiguous float64 arrays; they are written through flat
memoryviews (cheaper than numpy indexing), made once per array.
"""

from __future__ import annotations

import math
from typing import Callable

import jsbsim
import numpy as np

from .envelope import STATUS_BAD_INPUT, STATUS_FDM_STOPPED, classify_exit
from .fdm import TrimPoint
from .profile import AircraftProfile

__all__ = ["TELEMETRY_LABELS", "TELEMETRY_UNITS", "TrialState", "make_step"]

#: telemetry columns: true airspeed, altitude above sea level, pitch attitude, throttle
#: command (all engines), applied nose-up elevator deviation from trim (read back from
#: fcs/elevator-pos-rad), 1.0 when the elevator limiter clipped u (position or rate)
TELEMETRY_LABELS = ("VT", "altitude", "theta", "throttle", "elevator", "saturated")
TELEMETRY_UNITS = ("m/s", "m", "rad", "1", "rad", "1")

FT = 0.3048  # m per ft


def _flat(a: np.ndarray, width: int | None = None) -> memoryview:
    """A flat float64 memoryview of ``a`` (C-contiguous float64, at least ``width`` columns if
    given: a wrapper may add its own after the plant's)."""
    if a.dtype != np.float64 or not a.flags.c_contiguous or (width is not None and a.shape[-1] < width):
        raise TypeError("expected a C-contiguous float64 array"
                        f"{'' if width is None else f' with at least {width} columns'}, "
                        f"got dtype {a.dtype}, shape {a.shape}")
    return memoryview(a).cast("B").cast("d")


class TrialState:
    """Per-trial state of the step (the kernel's ``handle``); :meth:`start` resets it."""

    __slots__ = ("integral", "deflection", "vt", "sin_gamma", "offending", "x", "x_flat", "telem",
                 "telem_flat", "telem_width")

    def start(self, trim: TrimPoint) -> None:
        """Start a trial at ``trim``: integrator 0 (m), deflection 0 (rad), no arrays bound."""
        self.integral = 0.0                      # integral of (V0 - V) dt, m
        self.deflection = 0.0                    # last applied nose-up deviation, rad
        self.vt = trim.VT_mps                    # airspeed after the previous sample, m/s
        self.sin_gamma = math.sin(trim.gamma_rad)
        self.offending = math.nan                # the value behind the last non-zero status
        self.x = self.x_flat = self.telem = self.telem_flat = None


def make_step(fdm: jsbsim.FGFDMExec, profile: AircraftProfile, trim: TrimPoint,
              dt: float, gust_down_fps: list[float] | None = None) -> Callable[..., int]:
    """Build the step closure for ``fdm`` trimmed at ``trim`` (sample period ``dt``, s);
    ``gust_down_fps`` (per sample, ft/s, + down) is written to ``atmosphere/gust-down-fps``
    before each ``fdm.run()``."""
    # Long: one closure over locals, because every attribute or global lookup in the step
    # costs on each of the ~10^5 samples of a campaign (measured: ~1.3 us per step today).
    pm = fdm.get_property_manager()

    def getter(path: str):
        return pm.get_node(path).get_double_value

    def setter(path: str):
        return pm.get_node(path).set_double_value

    run = fdm.run
    gamma_of, alpha_of, q_of = (getter("flight-path/gamma-rad"), getter("aero/alpha-rad"),
                                getter("velocities/q-rad_sec"))
    vt_fps_of, h_ft_of = getter("velocities/vt-fps"), getter("position/h-sl-ft")
    theta_of, pos_of = getter("attitude/theta-rad"), getter("fcs/elevator-pos-rad")
    set_elevator = setter("fcs/elevator-cmd-norm")
    set_gust = setter("atmosphere/gust-down-fps") if gust_down_fps is not None else None
    n_gust = 0 if gust_down_fps is None else len(gust_down_fps)
    set_throttles = tuple(setter(f"fcs/throttle-cmd-norm[{i}]") for i in range(len(trim.throttles)))

    # Elevator: u is the nose-up deviation from the trimmed deflection up0 (rad).
    el = profile.elevator
    sign = float(el.sign)
    pos_trim, norm_trim = trim.elevator_pos_rad, trim.pitch_trim_norm
    up0 = sign * pos_trim
    u_max = el.nose_up_limit_rad - up0
    u_min = -el.nose_down_limit_rad - up0
    max_change = math.inf if el.rate_limit_radps is None else el.rate_limit_radps * dt
    inv_neg, inv_pos = 1.0 / el.rad_per_norm_neg, 1.0 / el.rad_per_norm_pos

    # Autothrottle.
    at = profile.autothrottle
    v0, thr0, kp, ki, kff = trim.VT_mps, trim.throttles[0], at.kp, at.ki, at.k_sin_gamma
    sin_gamma0 = math.sin(trim.gamma_rad)

    # Envelope and measurement.
    env = profile.envelope
    a_lo, a_hi, v_lo, v_hi = env.alpha_min_rad, env.alpha_max_rad, env.speed_min_mps, env.speed_max_mps
    # JSBSim's default ground is flat (a constant terrain elevation), so the height above
    # ground is h-sl minus the terrain elevation found at trim: one property read fewer.
    terrain_ft = (trim.altitude_m - trim.agl_m) / FT
    h_min_ft = terrain_ft + env.min_agl_m / FT
    alpha_trim = trim.alpha_rad
    width = len(TELEMETRY_LABELS)

    def step(st: TrialState, params, u: float, n: int, x: np.ndarray, telem: np.ndarray) -> int:
        # Long: the four stages of the module docstring inline, for the reason above.
        if x is not st.x:
            st.x, st.x_flat = x, _flat(x)
        if telem is not st.telem:
            st.telem, st.telem_flat, st.telem_width = telem, _flat(telem, width), telem.shape[1]

        # 1. elevator: position limits, then rate limit, then the inverse mapping
        saturated = 0.0
        if not u_min <= u <= u_max:
            if u > u_max:
                u = u_max
            elif u < u_min:
                u = u_min
            else:
                return STATUS_BAD_INPUT
            saturated = 1.0
        change = u - st.deflection
        if change > max_change:
            u = st.deflection + max_change
            saturated = 1.0
        elif change < -max_change:
            u = st.deflection - max_change
            saturated = 1.0
        st.deflection = u
        pos = pos_trim + sign * u
        set_elevator((pos * inv_neg if pos < 0.0 else pos * inv_pos) - norm_trim)

        # 2. PI autothrottle with conditional integration (no windup while clipped)
        error = v0 - st.vt
        thr = thr0 + kp * error + ki * st.integral + kff * (st.sin_gamma - sin_gamma0)
        if thr > 1.0:
            thr = 1.0
            if error < 0.0:
                st.integral += error * dt
        elif thr < 0.0:
            thr = 0.0
            if error > 0.0:
                st.integral += error * dt
        else:
            st.integral += error * dt
        for set_throttle in set_throttles:
            set_throttle(thr)

        # 3. one JSBSim step (in the trial's gust, if any)
        if set_gust is not None:
            set_gust(gust_down_fps[n] if n < n_gust else 0.0)
        if not run():
            return STATUS_FDM_STOPPED

        # 4. measurement, telemetry, envelope
        g, a, q, v = gamma_of(), alpha_of(), q_of(), vt_fps_of() * FT
        xf = st.x_flat
        xf[0] = g
        xf[1] = a - alpha_trim
        xf[2] = q
        tf, k = st.telem_flat, st.telem_width * n
        tf[k] = v
        h_ft = h_ft_of()
        tf[k + 1] = h_ft * FT
        tf[k + 2] = theta_of()
        tf[k + 3] = thr
        tf[k + 4] = sign * (pos_of() - pos_trim)
        tf[k + 5] = saturated
        st.vt = v
        if kff:
            st.sin_gamma = math.sin(g)
        if a_lo <= a <= a_hi and v_lo <= v <= v_hi and h_ft >= h_min_ft and g == g and q == q:
            return 0
        code, st.offending = classify_exit(env, g, a, q, v, (h_ft - terrain_ft) * FT)
        return code

    return step
