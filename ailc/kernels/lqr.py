"""The compiled LQR law (:mod:`ailc.controllers.lqr`; its slots :mod:`ailc.kernels.lqr_layout`) and its
reference feed-forward
(:mod:`ailc.controllers.linear_design`), shared by the ``lqr`` and ``pd_ilc`` kernels. Imported when a
trial flies (numba), not when a controller is built.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ailc.kernels import jit
from ailc.kernels.controller import sample_head
from ailc.kernels.lqr_layout import (
    G_DT,
    G_INV_LA,
    G_KA,
    G_KG,
    G_KI,
    G_KQ,
    M_AR_PREV,
    M_FIRST,
    M_X1,
    M_X2,
    M_X3,
    M_XI,
)

__all__ = ["reference_states", "lqr_feedback", "lqr_step"]


@nb.njit(cache=True, inline="always")
def reference_states(yr_dot, inv_la, prev_alpha_r, first, dt):
    """(alpha_r, q_r) of the model's feed-forward (module docstring); inv_la = 0 turns it off."""
    alpha_r = yr_dot * inv_la
    alpha_r_dot = 0.0 if first else (alpha_r - prev_alpha_r) / dt
    q_r = (yr_dot + alpha_r_dot) if inv_la != 0.0 else 0.0
    return alpha_r, q_r


@nb.njit(cache=True, inline="always")
def lqr_feedback(mem, gains, x, yr, yr_dot):
    """The LQR law for one sample: returns (u, z1, alpha_r, q_r, xi) and advances the
    integrator and the feed-forward's difference (rad, rad, rad, rad/s, rad s)."""
    dt = gains[G_DT]
    alpha_r, q_r = reference_states(yr_dot, gains[G_INV_LA], mem[M_AR_PREV], mem[M_FIRST] != 0.0, dt)
    z1 = x[0] - yr
    xi = mem[M_XI]
    u = -(gains[G_KG] * z1 + gains[G_KA] * (x[1] - alpha_r) + gains[G_KQ] * (x[2] - q_r) + gains[G_KI] * xi)
    mem[M_XI] = xi + dt * z1
    mem[M_AR_PREV] = alpha_r
    mem[M_FIRST] = 0.0
    return u, z1, alpha_r, q_r, xi


@nb.njit(cache=True)
def lqr_step(mem, gains, x, t, yr, yr_dot, trace, n):
    """One sample of the LQR controller (the contract's step); returns u (rad)."""
    if not sample_head(trace, n, t, x, yr, mem[M_X1], mem[M_X2], mem[M_X3]):
        return np.nan
    u, z1, alpha_r, q_r, xi = lqr_feedback(mem, gains, x, yr, yr_dot)
    trace[n, 5], trace[n, 6], trace[n, 7], trace[n, 8], trace[n, 9] = z1, u, alpha_r, q_r, xi
    return u


jit.guard(reference_states, lqr_feedback, lqr_step)
