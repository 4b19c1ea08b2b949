"""Envelope exits: the status codes a JSBSim step returns, and their explanation in words.

:func:`classify_scalars` is plain Python, read by the trim check; the compiled step compiles the
same function (:mod:`jsbsim_bridge.kernel`), so that building a plant imports no numba.
"""

from __future__ import annotations

import math

from jsbsim_bridge.profile import Envelope

__all__ = [
    "STATUS_OK",
    "STATUS_NOT_FINITE",
    "STATUS_ALPHA_HIGH",
    "STATUS_ALPHA_LOW",
    "STATUS_TOO_LOW",
    "STATUS_SLOW",
    "STATUS_FAST",
    "STATUS_BAD_INPUT",
    "STATUS_FDM_STOPPED",
    "classify_exit",
    "classify_scalars",
    "exit_message",
]

STATUS_OK = 0
STATUS_NOT_FINITE = 1  # gamma, alpha, q or VT is NaN or infinite
STATUS_ALPHA_HIGH = 2  # alpha above envelope.alpha_max_rad
STATUS_ALPHA_LOW = 3  # alpha below envelope.alpha_min_rad
STATUS_TOO_LOW = 4  # height above ground below envelope.min_agl_m
STATUS_SLOW = 5  # true airspeed below envelope.speed_min_mps
STATUS_FAST = 6  # true airspeed above envelope.speed_max_mps
STATUS_BAD_INPUT = 7  # u is NaN (the step was not flown)
STATUS_FDM_STOPPED = 8  # fdm.run() returned False (the simulation terminated)


def classify_exit(
    env: Envelope, gamma: float, alpha: float, q: float, vt: float, agl: float
) -> tuple[int, float]:
    """Return (status, offending value) for a sample (rad, rad, rad/s, m/s, m); (0, nan) if inside."""
    code, value = classify_scalars(
        gamma,
        alpha,
        q,
        vt,
        agl,
        env.alpha_max_rad,
        env.alpha_min_rad,
        env.min_agl_m,
        env.speed_min_mps,
        env.speed_max_mps,
    )
    return int(code), float(value)


def classify_scalars(gamma, alpha, q, vt, agl, alpha_max, alpha_min, min_agl, speed_min, speed_max):
    """:func:`classify_exit` with the envelope's bounds (rad, rad, m, m/s, m/s) as numbers (compiled
    in the step)."""
    if not (
        math.isfinite(gamma)
        and math.isfinite(alpha)
        and math.isfinite(q)
        and math.isfinite(vt)
        and math.isfinite(agl)
    ):
        return STATUS_NOT_FINITE, math.nan
    if alpha > alpha_max:
        return STATUS_ALPHA_HIGH, alpha
    if alpha < alpha_min:
        return STATUS_ALPHA_LOW, alpha
    if agl < min_agl:
        return STATUS_TOO_LOW, agl
    if vt < speed_min:
        return STATUS_SLOW, vt
    if vt > speed_max:
        return STATUS_FAST, vt
    return STATUS_OK, math.nan


_MESSAGES = {
    STATUS_OK: "inside the envelope",
    STATUS_NOT_FINITE: "JSBSim's state became NaN or infinite",
    STATUS_ALPHA_HIGH: "alpha {v:.3f} rad above the envelope's {e.alpha_max_rad:.3f} rad",
    STATUS_ALPHA_LOW: "alpha {v:.3f} rad below the envelope's {e.alpha_min_rad:.3f} rad",
    STATUS_TOO_LOW: "height above ground {v:.0f} m below the envelope's {e.min_agl_m:.0f} m",
    STATUS_SLOW: "true airspeed {v:.1f} m/s below the envelope's {e.speed_min_mps:.1f} m/s",
    STATUS_FAST: "true airspeed {v:.1f} m/s above the envelope's {e.speed_max_mps:.1f} m/s",
    STATUS_BAD_INPUT: "the elevator input u was NaN (the step was not flown)",
    STATUS_FDM_STOPPED: "JSBSim stopped the simulation (fdm.run() returned False)",
}


def exit_message(code: int, value: float, env: Envelope) -> str:
    """Explain status ``code``; ``value`` is the offending value kept from the step."""
    text = _MESSAGES.get(code)
    return text.format(v=value, e=env) if text else f"unknown JSBSim plant status {code}"
