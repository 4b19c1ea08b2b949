"""The compiled step of the classical autopilot (:mod:`ailc.controllers.pid`; its slots
:mod:`ailc.kernels.lqr_layout`): a PI on gamma with a pitch-rate damper, limited to the
elevator's travel with conditional integration. Imported when a trial flies (numba), not when a
controller is built.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ailc.kernels import jit
from ailc.kernels.controller import sample_head
from ailc.kernels.lqr import reference_states
from ailc.kernels.lqr_layout import (
    M_AR_PREV,
    M_FIRST,
    M_QR_PREV,
    M_X1,
    M_X2,
    M_X3,
    M_XI,
    P_DT,
    P_FF_A,
    P_FF_Q,
    P_FF_QD,
    P_HI,
    P_INV_LA,
    P_KI,
    P_KP,
    P_KQ,
    P_LO,
)

__all__ = ["pid_law", "pid_step"]


@nb.njit(cache=True, inline="always")
def pid_law(mem, gains, x, yr, yr_dot):
    """One sample of the law (:mod:`ailc.controllers.pid`): returns (u, u_lin, u_ff, z1, q_r, xi)
    (rad, rad, rad, rad, rad/s, rad s) and advances the integrator (unless u_lin is beyond the
    travel and the error would drive it further) and the feed-forward's differences."""
    dt = gains[P_DT]
    first = mem[M_FIRST] != 0.0
    alpha_r, q_r = reference_states(yr_dot, gains[P_INV_LA], mem[M_AR_PREV], first, dt)
    q_r_dot = 0.0 if first else (q_r - mem[M_QR_PREV]) / dt
    u_ff = gains[P_FF_QD] * q_r_dot + gains[P_FF_A] * alpha_r + gains[P_FF_Q] * q_r
    z1 = x[0] - yr
    xi = mem[M_XI]
    u_lin = u_ff - (gains[P_KP] * z1 + gains[P_KI] * xi + gains[P_KQ] * (x[2] - q_r))
    lo, hi = gains[P_LO], gains[P_HI]
    u = min(max(u_lin, lo), hi)
    push = -gains[P_KI] * z1  # the direction in which integrating moves u
    if not ((u_lin > hi and push > 0.0) or (u_lin < lo and push < 0.0)):
        mem[M_XI] = xi + dt * z1
    mem[M_AR_PREV] = alpha_r
    mem[M_QR_PREV] = q_r
    mem[M_FIRST] = 0.0
    return u, u_lin, u_ff, z1, q_r, xi


@nb.njit(cache=True)
def pid_step(mem, gains, x, t, yr, yr_dot, trace, n):
    """One sample of the pid controller (the contract's step); returns u (rad)."""
    if not sample_head(trace, n, t, x, yr, mem[M_X1], mem[M_X2], mem[M_X3]):
        return np.nan
    u, u_lin, u_ff, z1, q_r, xi = pid_law(mem, gains, x, yr, yr_dot)
    trace[n, 5], trace[n, 6], trace[n, 7], trace[n, 8], trace[n, 9], trace[n, 10] = (
        z1,
        u,
        u_lin,
        u_ff,
        q_r,
        xi,
    )
    return u


jit.guard(pid_law, pid_step)
